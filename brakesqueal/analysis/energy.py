"""Energy flow of the complex modes of the linear pin-on-disc model (thesis Sec. 4.4.2).

For one complex mode (eigenvalue lambda = sigma + i omega, omega > 0, eigenvector phi of q)
of the linear model (eq. 4.18, constant mu) this module gives, at every contact node h, the
complex amplitudes of each non-conservative force and of the displacement in its direction
(Fig. 4.15, 4.19), the relative phase shift of the force (Fig. 4.16, 4.18, 4.20) and the
work it does per cycle, and the net work of all non-conservative forces (Fig. 4.21 b). The
model, :class:`LinearContactModel`, is in :mod:`brakesqueal.analysis.linear_contact` (re-exported
here with :func:`with_changes` and :func:`as_linear_model`).

Forces and their displacements (per node h; delta = Wn q, s = Vt q = v_d - v_p)
------------------------------------------------------------------------------
=====================  ===================================  =====================
name                   force F_h (positive along ...)        displacement x_h
=====================  ===================================  =====================
``friction_pin``       + mu P_h  (sliding direction t)        v_p,h = -(Vt_pin q_p)_h
``friction_disc``      - mu P_h  (sliding direction t)        v_d,h = (Vt_disc q_d)_h
``normal_damper``      - c_n,h delta_h'  (opposes compression) delta_h
``tangential_damper``  - c_t,h s_h'  (opposes the slip)        s_h
=====================  ===================================  =====================

with P_h = k_n,h delta_h + c_n,h delta_h' the normal force. The friction force includes the
part mu k_n delta proportional to displacement: it is non-symmetric (circulatory) and does
work, so it is counted as friction, not as a spring. The generalised forces are
Q = -Vt^T mu P (friction on both bodies), -Wn^T c_n delta', -Vt^T c_t s', and the power of each
pair is F_h x_h' (e.g. mu P (v_p' - v_d') for the two friction forces together, as in
:meth:`PinOnDisc.power`). Two global (not per node) terms complete the non-conservative
forces of the structure: ``structural_damping`` (-C_s q' with the modal/disc damping; the
skew, gyroscopic part of C_s does no work) and ``structural_circulatory`` (-K_skew q, the
skew part of the structural stiffness: rotating damping, zero at speed 0).

Definitions
-----------
A mode is the real motion q(t) = Re(phi e^(lambda t)); every force and displacement is
Re(F e^(lambda t)), Re(x e^(lambda t)) with F, x the complex amplitudes above.

* Relative phase shift: arg(F conj(x)) in (-180, 180] deg (phase of the force minus phase
  of the displacement, thesis Sec. 4.4.2). Positive = the force leads = it feeds energy into
  the vibration (Fig. 4.16 a). NaN where the displacement is zero (e.g. ``friction_disc``
  when the disc has no tangential motion at the contact).

* Work per cycle (``work``, the one used for every total and for the net work): the work
  done over one period T = 2 pi / omega on the envelope-normalised motion,

      W = int_0^T e^(-2 sigma t) F(t) x'(t) dt = (T/2) Re(F conj(lambda x))
        = pi Im(conj(x) F) + (pi sigma / omega) Re(conj(x) F).

  Justification: the power F(t) x'(t) of a mode is e^(2 sigma t) times (a constant plus a
  term at 2 omega); the weighting e^(-2 sigma t) removes the growth, the 2 omega term then
  integrates to zero exactly, so W does not depend on where the cycle starts and no O(sigma/
  omega) error is left. The plain work over one period of the growing motion does depend
  on the start (through the 2 omega term, relative size O(sigma/omega)), and the harmonic
  work of Fig. 4.16 (``harmonic_work`` = pi Im(conj(x) F), motion taken as harmonic at
  omega) drops the sigma term. Both coincide with W for sigma = 0, i.e. at the stability
  boundary, which is where the sign of the net work matters. The phase rule "leading =
  positive work" is exact for ``harmonic_work``; for ``work`` the sign threshold on the
  phase moves by atan(sigma/omega).

* Mean (modal) energy: with the symmetric conservative stiffness
  K_c = sym(K_s) + Wn^T k_n Wn + Vt^T k_t Vt (structure plus contact springs; the friction
  stiffness mu Vt^T k_n Wn is excluded, see above) the mechanical energy is
  E(t) = 1/2 q'^T M q' + 1/2 q^T K_c q = e^(2 sigma t) (E_bar + term at 2 omega) with

      E_bar = 1/4 (|lambda|^2 phi^H M phi + phi^H K_c phi).

  Eigenvectors are scaled to E_bar = 1 J, so every work is in J per J of mean energy
  (the mode's loss factor is -W_net / (2 pi E_bar)).

Energy balance identity
-----------------------
M q'' + C q' + K q = 0 with C = C_s + Wn^T c_n Wn + mu Vt^T c_n Wn + Vt^T c_t Vt and
K = K_s + Wn^T k_n Wn + mu Vt^T k_n Wn + Vt^T k_t Vt, so M q'' + K_c q = Q_nc with

    Q_nc = -C q' - (K_skew + mu Vt^T k_n Wn) q
         = -C_s q' - K_skew q - Wn^T c_n delta' - Vt^T c_t s' - Vt^T mu P,

the sum of the non-conservative forces above. Hence (M, K_c symmetric)
dE/dt = q'^T (M q'' + K_c q) = q'^T Q_nc: the rate of change of the mechanical energy is the
power of the non-conservative forces. For the mode both sides are e^(2 sigma t) times a
constant plus e^(2 sigma t) times terms in e^(+-2 i omega t); these functions are linearly
independent, so the constants agree: 2 sigma E_bar = (1/2) Re(conj(lambda phi)^T Q_nc amplitude)
= W_net / T. Therefore

    W_net = sum of ``work`` over all forces and nodes = 2 Re(lambda) T E_bar,

exactly: the net work has the sign of Re(lambda), and it changes sign at the same mu as
Re(lambda) (thesis Fig. 4.21: mu = 0.1106 for its mode 14).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._linalg import dominant_index, mac
from ..errors import NumericalError, ParameterError
from .linear_contact import LinearContactModel, as_linear_model, with_changes

__all__ = [
    "FORCES",
    "LinearContactModel",
    "ForceWork",
    "ModeEnergy",
    "mode_energy",
    "modes_energy",
    "select_mode",
    "dominant_components",
    "with_changes",
    "as_linear_model",
]

FORCES = ("friction_pin", "friction_disc", "normal_damper", "tangential_damper")


# one mode -------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class ForceWork:
    """One non-conservative force at every node: complex amplitudes (for the mode scaled
    to 1 J mean energy), relative phase [deg], work per cycle [J] (module docstring)."""

    force: np.ndarray
    displacement: np.ndarray
    phase_deg: np.ndarray
    work: np.ndarray
    harmonic_work: np.ndarray

    @property
    def total(self) -> float:
        """Work per cycle summed over the nodes [J]."""
        return float(np.sum(self.work))


@dataclass(frozen=True, eq=False)
class ModeEnergy:
    """Energy flow of one complex mode at friction coefficient ``mu``."""

    mu: float
    eigenvalue: complex
    phi: np.ndarray  # q-eigenvector scaled to mean energy 1 J
    mean_energy: float  # E_bar of phi [J] (1 by construction)
    forces: dict  # name -> ForceWork, names FORCES
    structural_damping: float  # work per cycle of -C_s q' [J]
    structural_circulatory: float  # work per cycle of -K_skew q [J]
    structural_harmonic: tuple = (0.0, 0.0)  # the two above with the harmonic definition

    @property
    def frequency_hz(self) -> float:
        return float(self.eigenvalue.imag / (2 * np.pi))

    @property
    def growth_rate(self) -> float:
        """Re(lambda) [1/s]."""
        return float(self.eigenvalue.real)

    @property
    def period(self) -> float:
        return float(2 * np.pi / self.eigenvalue.imag)

    @property
    def totals(self) -> dict:
        """Work per cycle of every force summed over the nodes, with the global terms."""
        out = {k: f.total for k, f in self.forces.items()}
        out["structural_damping"] = self.structural_damping
        out["structural_circulatory"] = self.structural_circulatory
        return out

    @property
    def net_work(self) -> float:
        """Net work per cycle of all non-conservative forces [J] (sum of :attr:`totals`)."""
        return float(sum(self.totals.values()))

    @property
    def net_work_harmonic(self) -> float:
        """Net work with the harmonic definition pi Im(conj(x) F) of every force (Fig. 4.16)."""
        return float(sum(np.sum(f.harmonic_work) for f in self.forces.values()) + sum(self.structural_harmonic))

    @property
    def energy_balance(self) -> float:
        """2 Re(lambda) T E_bar [J]: equals :attr:`net_work` (module docstring)."""
        return float(2 * self.eigenvalue.real * self.period * self.mean_energy)

    @property
    def loss_factor(self) -> float:
        """-W_net / (2 pi E_bar) (= -2 sigma / omega)."""
        return float(-self.net_work / (2 * np.pi * self.mean_energy))

    def phase(self, name: str, node: int | None = None):
        """Relative phase shift [deg] of force ``name`` (all nodes, or one node)."""
        p = self.forces[name].phase_deg
        return p if node is None else float(p[node])


def _wrap_deg(z: np.ndarray) -> np.ndarray:
    d = np.degrees(np.angle(z))
    d = np.where(d <= -180.0, d + 360.0, d)
    return np.where(np.abs(z) > 0, d, np.nan)


def _force_work(F, x, lam, T):
    Fx = F * np.conj(x)
    work = 0.5 * T * np.real(F * np.conj(lam * x))
    return ForceWork(F, x, _wrap_deg(Fx), work, np.pi * np.imag(Fx))


def mode_energy(model, mu: float, eigenvalue: complex, phi: np.ndarray, speed: float = 0.0) -> ModeEnergy:
    """Energy flow of the mode (eigenvalue, q-eigenvector phi) of ``model`` (a
    :class:`LinearContactModel` or a :class:`PinOnDisc`) at friction coefficient mu.

    Parameters
    ----------
    model : LinearContactModel or PinOnDisc
        The linear model (eq. 4.18 at constant mu).
    mu : float
        Friction coefficient [-].
    eigenvalue : complex
        The mode's eigenvalue lambda [1/s], Im > 0.
    phi : ndarray, shape (n,)
        The mode's q-eigenvector.
    speed : float
        Disc speed [rad/s] (PinOnDisc only).

    Returns
    -------
    ModeEnergy
        phi scaled to mean energy 1 J, the work per cycle [J] and phase [deg] of every
        non-conservative force.

    Raises
    ------
    ParameterError
        Im(eigenvalue) <= 0.
    NumericalError
        A non-positive mean energy.
    """
    m = as_linear_model(model, speed)
    lam = complex(eigenvalue)
    if lam.imag <= 0:
        raise ParameterError("eigenvalue", lam, "must have Im > 0 (an oscillating mode, positive frequency)")
    phi = np.asarray(phi, complex)
    Kc = m.conservative_stiffness()
    e = 0.25 * (abs(lam) ** 2 * np.real(np.conj(phi) @ m.M @ phi) + np.real(np.conj(phi) @ Kc @ phi))
    if not e > 0:
        raise NumericalError(f"mode at {lam}: non-positive mean energy {e} (K_c not positive definite?)")
    phi = phi / np.sqrt(e)
    k = dominant_index(phi)
    phi = phi * np.exp(-1j * np.angle(phi[k]))  # largest coordinate real positive
    Ebar = 0.25 * (abs(lam) ** 2 * np.real(np.conj(phi) @ m.M @ phi) + np.real(np.conj(phi) @ Kc @ phi))
    T = 2 * np.pi / lam.imag
    nd = m.nd
    delta = m.Wn @ phi
    slip = m.Vt @ phi
    v_d = m.Vt[:, :nd] @ phi[:nd]
    v_p = -(m.Vt[:, nd:] @ phi[nd:])
    P = (m.kn + lam * m.cn) * delta
    forces = {
        "friction_pin": _force_work(mu * P, v_p, lam, T),
        "friction_disc": _force_work(-mu * P, v_d, lam, T),
        "normal_damper": _force_work(-lam * m.cn * delta, delta, lam, T),
        "tangential_damper": _force_work(-lam * m.ct * slip, slip, lam, T),
    }
    vel = lam * phi
    f_sd = -(m.C @ vel)  # generalised force amplitudes of the global terms
    f_sc = -(0.5 * (m.K - m.K.T)) @ phi
    w_sd, w_sc = (0.5 * T * float(np.real(np.vdot(vel, f))) for f in (f_sd, f_sc))
    h_sd, h_sc = (np.pi * float(np.imag(np.vdot(phi, f))) for f in (f_sd, f_sc))
    return ModeEnergy(float(mu), lam, phi, float(Ebar), forces, w_sd, w_sc, (h_sd, h_sc))


def modes_energy(model, mu: float, speed: float = 0.0) -> list[ModeEnergy]:
    """:func:`mode_energy` of every oscillating mode at mu (ascending frequency).

    Parameters
    ----------
    model : LinearContactModel or PinOnDisc
        The linear model.
    mu : float
        Friction coefficient [-].
    speed : float
        Disc speed [rad/s] (PinOnDisc only).

    Returns
    -------
    list of ModeEnergy
    """
    m = as_linear_model(model, speed)
    lam, vec = m.modes(mu)
    return [mode_energy(m, mu, l, vec[:, j]) for j, l in enumerate(lam)]


def select_mode(
    model, mu: float, frequency_hz: float | None = None, reference: np.ndarray | None = None, speed: float = 0.0
):
    """(eigenvalue, phi) of the mode at mu: the best MAC with ``reference`` if given, else
    the nearest in frequency to ``frequency_hz``.

    Parameters
    ----------
    model : LinearContactModel or PinOnDisc
        The linear model.
    mu : float
        Friction coefficient [-].
    frequency_hz : float or None
        Target frequency [Hz].
    reference : ndarray or None, shape (n,)
        Reference eigenvector (takes precedence over ``frequency_hz``).
    speed : float
        Disc speed [rad/s] (PinOnDisc only).

    Returns
    -------
    eigenvalue : complex
        lambda [1/s].
    phi : ndarray, shape (n,)
        The q-eigenvector.

    Raises
    ------
    ParameterError
        Neither ``frequency_hz`` nor ``reference`` given.
    """
    m = as_linear_model(model, speed)
    lam, vec = m.modes(mu)
    if reference is not None:
        j = int(np.argmax(mac(np.asarray(reference)[:, None], vec)[0]))
    elif frequency_hz is not None:
        j = int(np.argmin(np.abs(lam.imag / (2 * np.pi) - frequency_hz)))
    else:
        raise ParameterError("select_mode", None, "give frequency_hz or reference")
    return lam[j], vec[:, j]


def dominant_components(model, phi: np.ndarray, count: int = 4, speed: float = 0.0) -> list[tuple[str, float]]:
    """The ``count`` coordinates with the largest share |phi_j|^2 / |phi|^2 (kinetic-energy
    share for the mass-normalised modal coordinates), with their labels.

    Parameters
    ----------
    model : LinearContactModel or PinOnDisc
        The linear model (for the coordinate labels).
    phi : ndarray, shape (n,)
        The mode's q-eigenvector.
    count : int
        Number of coordinates returned.
    speed : float
        Disc speed [rad/s] (PinOnDisc only).

    Returns
    -------
    list of (str, float)
        Label and share [-] of each coordinate, largest first.
    """
    m = as_linear_model(model, speed)
    w = np.abs(np.asarray(phi)) ** 2
    w = w / w.sum()
    order = np.argsort(w)[::-1][:count]
    labels = m.labels if len(m.labels) == m.n else tuple(f"q{j}" for j in range(m.n))
    return [(labels[j], float(w[j])) for j in order]
