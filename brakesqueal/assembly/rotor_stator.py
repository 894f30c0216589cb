"""Rotating disc + stationary mass-spring-dashpot subsystem (thesis Ch. 2).

Stationary frame, eqs. (2.11)-(2.14), model ``"contact"`` (the default, eq. 2.1):
    A q'' + B q' + C q = 0,   A = I + m psi,  B = E + c psi,  C = F + J + k psi,
    psi = Phi Phi^T,  Phi = disc mode shapes at the subsystem point (eq. 2.10).
E, F + J (and any modal damping of the disc) come from
:meth:`brakesqueal.components.disc.Disc.structural_matrices` (E = 2 Omega G, J = -n^2 Omega^2).
The mass m moves with the disc point; spring and dashpot are grounded (no extra DOF).

Model ``"sprung"`` (the alternative reading, for comparison only): a mass m on a
spring k / dashpot c attached to the disc point, with its own coordinate y:
    [I 0; 0 m] [q; y]'' + [E + c psi, -c Phi; -c Phi^T, c] [q; y]'
        + [F + J + k psi, -k Phi; -k Phi^T, k] [q; y] = 0.

The travelling-wave content of the modes and the observer's sidebands (Secs. 2.3.1.2, 2.3.4):
:mod:`brakesqueal.assembly.rotor_stator_waves` (its names re-exported here).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg, optimize

from .._linalg import dominant_index, first_order
from ..components.disc import Disc
from ..components.subsystem import StationarySubsystem
from ..errors import check_choice, check_finite, check_nonnegative, check_positive
from .rotor_stator_waves import classify_wave, observer_sidebands, wave_content

__all__ = [
    "rotor_stator_matrices",
    "eigen",
    "RotorStatorModes",
    "wave_content",
    "classify_wave",
    "stiffness_sweep",
    "SweepResult",
    "pure_wave_stiffness",
    "impulse_response",
    "spectrum",
    "observer_sidebands",
    "MODELS",
]

MODELS = ("contact", "sprung")


def _phi(disc: Disc, sub: StationarySubsystem) -> np.ndarray:
    sub.check_on(disc)
    return disc.normal_shapes(np.array([sub.radius]), np.array([sub.angle]))[0]


def rotor_stator_matrices(
    disc: Disc, subsystem: StationarySubsystem | None, speed: float = 0.0, model: str = "contact"
):
    """(M, C, K) of the combined system in the stationary frame at disc speed ``speed``
    [rad/s]. ``model="contact"``: eqs. (2.11)-(2.14), disc coordinates only:
    M = I + m psi, C = E + c psi, K = F + J + k psi, psi = Phi Phi^T (eq. 2.10).
    ``model="sprung"``: one more coordinate (the subsystem mass), module docstring.

    Parameters
    ----------
    disc : Disc
        The modal disc (its structural matrices at ``speed``: eqs. 2.6-2.8).
    subsystem : StationarySubsystem or None
        Mass m [kg], dashpot c [N s/m] and spring k [N/m] at a disc point; None: the free disc.
    speed : float
        Disc speed Omega [rad/s].
    model : {"contact", "sprung"}
        The reading of the subsystem (MODELS).

    Returns
    -------
    (numpy.ndarray, numpy.ndarray, numpy.ndarray)
        M, C, K, each (N, N) with N the disc's modes (+1 for the sprung model's mass).

    Raises
    ------
    ParameterError
        A non-finite speed, an unknown model, a subsystem point off the disc, or no mass in the
        sprung model.
    """
    check_finite("speed", speed)
    check_choice("subsystem.model", model, MODELS)
    M, C, K = disc.structural_matrices(speed)
    if subsystem is None:
        return M, C, K
    phi = _phi(disc, subsystem)
    psi = np.outer(phi, phi)
    m, c, k = subsystem.mass, subsystem.damping, subsystem.stiffness
    if model == "contact":
        return M + m * psi, C + c * psi, K + k * psi
    check_positive("subsystem.mass", m, "kg (the sprung model needs a mass)")
    N = disc.n_modes
    Ms = np.zeros((N + 1, N + 1))
    Cs = np.zeros_like(Ms)
    Ks = np.zeros_like(Ms)
    Ms[:N, :N], Ms[N, N] = M, m
    for big, small, val in ((Cs, C, c), (Ks, K, k)):
        big[:N, :N] = small + val * psi
        big[:N, N] = big[N, :N] = -val * phi
        big[N, N] = val
    return Ms, Cs, Ks


@dataclass(frozen=True, eq=False)
class RotorStatorModes:
    """Modes with positive frequency, ascending: ``frequencies_hz`` (imag(lambda)/2pi),
    ``real_parts`` (real(lambda) [1/s]), ``vectors`` (coordinates x columns, the disc's
    modal coordinates first, then the subsystem's in the sprung model; each column
    scaled to unit norm of its disc part with its largest disc entry real > 0)."""

    frequencies_hz: np.ndarray
    real_parts: np.ndarray
    vectors: np.ndarray
    speed: float
    model: str
    n_disc: int

    @property
    def disc_vectors(self) -> np.ndarray:
        return self.vectors[: self.n_disc]

    def nearest(self, frequency_hz: float) -> int:
        """Index of the mode whose frequency is nearest ``frequency_hz``."""
        return int(np.argmin(np.abs(self.frequencies_hz - frequency_hz)))


def _state_eig(M, C, K):
    A = first_order(M, C, K)
    lam, V = linalg.eig(A)
    return lam, V, A


def eigen(
    disc: Disc, subsystem: StationarySubsystem | None, speed: float = 0.0, model: str = "contact"
) -> RotorStatorModes:
    """Complex modes of the combined system (state-space eigenproblem of eq. 2.11), those with
    positive frequency, ascending; each vector scaled to unit norm of its disc part with its
    largest disc entry real > 0.

    Parameters
    ----------
    disc : Disc
        The modal disc.
    subsystem : StationarySubsystem or None
        The stationary subsystem (None: the free disc, eq. 2.17).
    speed : float
        Disc speed Omega [rad/s].
    model : {"contact", "sprung"}
        The reading of the subsystem.

    Returns
    -------
    RotorStatorModes
        Frequencies [Hz], real parts [1/s] and vectors of the modes.
    """
    M, C, K = rotor_stator_matrices(disc, subsystem, speed, model)
    N = M.shape[0]
    lam, V, _ = _state_eig(M, C, K)
    scale = max(np.max(np.abs(lam.imag)), 1.0)
    keep = lam.imag > 1e-9 * scale
    lam, V = lam[keep], V[:N, keep]
    order = np.argsort(lam.imag)
    lam, V = lam[order], V[:, order]
    nd = disc.n_modes
    for j in range(V.shape[1]):
        v = V[:, j] / np.linalg.norm(V[:nd, j])
        i = dominant_index(v[:nd])
        V[:, j] = v * np.exp(-1j * np.angle(v[i]))
    return RotorStatorModes(lam.imag / (2 * np.pi), lam.real, V, float(speed), model, nd)


# sweeps -----------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class SweepResult:
    """Modes against subsystem stiffness: arrays (len(stiffness), n_modes);
    ``wave_index`` the travelling-wave index of the ``n``-ND content (nan if n is None)."""

    stiffness: np.ndarray
    frequencies_hz: np.ndarray
    real_parts: np.ndarray
    wave_index: np.ndarray
    n: int | None


def stiffness_sweep(
    disc: Disc, subsystem: StationarySubsystem, speed: float, stiffnesses, n: int | None = None, model: str = "contact"
) -> SweepResult:
    """Combined-system frequencies against the subsystem stiffness (Figs. 2.5, 2.7, 2.8).

    Parameters
    ----------
    disc : Disc
        The modal disc.
    subsystem : StationarySubsystem
        The subsystem; its stiffness is replaced by each of ``stiffnesses``.
    speed : float
        Disc speed Omega [rad/s].
    stiffnesses : array_like
        Subsystem stiffnesses k [N/m], >= 0.
    n : int, optional
        Number of nodal diameters whose travelling-wave index is recorded (None: not computed).
    model : {"contact", "sprung"}
        The reading of the subsystem.

    Returns
    -------
    SweepResult
        Frequencies [Hz], real parts [1/s] and wave indices, (len(stiffnesses), modes), cut to
        the smallest number of modes found.
    """
    ks = np.asarray(stiffnesses, float)
    for k in ks:
        check_nonnegative("subsystem.stiffness", k, "N/m")
    fr, re, wi = [], [], []
    for k in ks:
        md = eigen(disc, subsystem.with_stiffness(float(k)), speed, model)
        fr.append(md.frequencies_hz)
        re.append(md.real_parts)
        if n is None:
            wi.append(np.full(md.frequencies_hz.shape, np.nan))
        else:
            wi.append([classify_wave(disc, md.vectors[:, j], n)[1] for j in range(md.vectors.shape[1])])
    width = min(len(f) for f in fr)
    cut = lambda rows: np.array([np.asarray(r)[:width] for r in rows])  # noqa: E731
    return SweepResult(ks, cut(fr), cut(re), cut(wi), n)


def _pure_defect(disc, subsystem, speed, k, n, m, direction, model):
    """1 - max over modes of |wave amplitude of pair (n, m)|^2 / |q_disc|^2: 0 when one
    combined mode is exactly the free disc's pure (n, m) travelling wave."""
    md = eigen(disc, subsystem.with_stiffness(k), speed, model)
    index = {(a, b, c): i for i, (a, b, c) in enumerate(zip(disc.n, disc.m, disc.kind))}
    ic, is_ = index[(n, m, 1)], index[(n, m, -1)]
    q = md.disc_vectors
    sgn = 1j if direction == "forward" else -1j
    amp = np.abs((q[ic] + sgn * q[is_]) / 2) ** 2 * 2  # = 1 for a unit pure wave
    j = int(np.argmax(amp))
    return 1.0 - float(amp[j]), md.frequencies_hz[j]


def pure_wave_stiffness(
    disc: Disc,
    subsystem: StationarySubsystem,
    speed: float,
    n: int,
    direction: str = "forward",
    m: int = 0,
    bracket=(0.0, 8e9),
    n_grid: int = 81,
    model: str = "contact",
):
    """Stiffness [N/m] at which a combined mode is the pure (n, m) ``direction`` travelling
    wave of the free rotating disc (Sec. 2.3.3, Figs. 2.8-2.9).

    Scans ``bracket`` on ``n_grid`` points, then refines the best point with a bounded
    scalar minimisation of the defect (1 - share of that wave in the mode, 0 = pure).

    Parameters
    ----------
    disc : Disc
        The modal disc.
    subsystem : StationarySubsystem
        The subsystem whose stiffness is varied.
    speed : float
        Disc speed Omega [rad/s].
    n : int
        Number of nodal diameters of the wave.
    direction : {"forward", "backward"}
        The travelling direction of the wave.
    m : int
        Number of nodal circles of the wave.
    bracket : (float, float)
        Stiffness range scanned [N/m].
    n_grid : int
        Points of the scan.
    model : {"contact", "sprung"}
        The reading of the subsystem.

    Returns
    -------
    (float, float, float)
        The stiffness [N/m], the defect [-] there and the frequency [Hz] of that mode.
    """
    check_choice("direction", direction, ("forward", "backward"))
    ks = np.linspace(bracket[0], bracket[1], n_grid)
    d = [_pure_defect(disc, subsystem, speed, k, n, m, direction, model)[0] for k in ks]
    i = int(np.argmin(d))
    lo, hi = ks[max(i - 1, 0)], ks[min(i + 1, n_grid - 1)]
    res = optimize.minimize_scalar(
        lambda k: _pure_defect(disc, subsystem, speed, k, n, m, direction, model)[0],
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-7 * max(hi, 1.0)},
    )
    defect, f = _pure_defect(disc, subsystem, speed, res.x, n, m, direction, model)
    return float(res.x), defect, float(f)


# impulse response -------------------------------------------------------------------
def impulse_response(
    disc: Disc,
    subsystem: StationarySubsystem | None,
    speed: float,
    *,
    force_point=(None, 0.0),
    observer_radius: float | None = None,
    observer_speed: float = 0.0,
    observer_angle: float = 0.0,
    duration: float = 0.5,
    sample_rate: float = 40000.0,
    model: str = "contact",
):
    """Response w(t) [m per N s] to a unit impulse at ``force_point`` = (r, theta_S)
    (r None -> rim), sampled by an observer at ``observer_radius`` (None -> rim) and
    angle observer_angle + observer_speed t (eq. 2.16). Exact modal superposition of the
    state-space solution x(t) = V e^{Lambda t} V^{-1} x(0+), x(0+) = [0, M^-1 f].

    Parameters
    ----------
    disc : Disc
        The modal disc.
    subsystem : StationarySubsystem or None
        The stationary subsystem (None: the free disc).
    speed : float
        Disc speed Omega [rad/s].
    force_point : (float or None, float)
        Radius [m] (None: the outer radius) and stationary angle [rad] of the impulse.
    observer_radius : float, optional
        Radius [m] of the observer (None: the outer radius).
    observer_speed : float
        Observer speed Omega_b [rad/s] (0: a stationary observer, Omega: the disc frame).
    observer_angle : float
        Observer angle at t = 0 [rad].
    duration : float
        Length of the response [s], > 0.
    sample_rate : float
        Samples per second [Hz], > 0.
    model : {"contact", "sprung"}
        The reading of the subsystem.

    Returns
    -------
    t : numpy.ndarray, shape (k,)
        Sample times [s], from 0.
    w : numpy.ndarray, shape (k,)
        Out-of-plane displacement at the observer per unit impulse [m / (N s)].
    """
    check_positive("duration", duration, "s")
    check_positive("sample_rate", sample_rate, "Hz")
    check_finite("observer_speed", observer_speed)
    a = disc.outer_radius
    rf = a if force_point[0] is None else float(force_point[0])
    ro = a if observer_radius is None else float(observer_radius)
    M, C, K = rotor_stator_matrices(disc, subsystem, speed, model)
    N, nd = M.shape[0], disc.n_modes
    f = np.zeros(N)
    f[:nd] = disc.normal_shapes(np.array([rf]), np.array([float(force_point[1])]))[0]
    x0 = np.concatenate([np.zeros(N), np.linalg.solve(M, f)])
    lam, V, _ = _state_eig(M, C, K)
    coef = np.linalg.solve(V, x0)
    t = np.arange(int(round(duration * sample_rate))) / sample_rate
    Vq = V[:nd] * coef[None, :]
    w = np.empty(t.size)
    disc._check_points(np.array([ro]), "observer_radius")
    W = disc._profile(np.array([ro]))[0][:, 0]
    chunk = 4096
    for s in range(0, t.size, chunk):
        tt = t[s : s + chunk]
        q = (Vq @ np.exp(np.outer(lam, tt))).real  # (nd, len(tt))
        cw = disc._angular(observer_angle + observer_speed * tt)[0]  # (nd, len(tt))
        w[s : s + chunk] = np.einsum("j,jt,jt->t", W, cw, q)
    return t, w


def spectrum(t, y, window: str = "hann"):
    """One-sided amplitude spectrum of a uniformly sampled signal, with a Hann window
    (``window="hann"``) or none (``"none"``): |Y| = 2 |rfft(y w)| / sum(w).

    Parameters
    ----------
    t : array_like, shape (k,)
        Sample times [s], uniform (the step is t[1] - t[0]).
    y : array_like, shape (k,)
        The signal (any unit).
    window : {"hann", "none"}
        The window w.

    Returns
    -------
    frequencies : numpy.ndarray, shape (k // 2 + 1,)
        [Hz], from 0.
    amplitude : numpy.ndarray, shape (k // 2 + 1,)
        The amplitude |Y| (the signal's unit; a sinusoid of amplitude a gives ~a at its
        frequency).
    """
    check_choice("window", window, ("hann", "none"))
    y = np.asarray(y, float)
    dt = float(t[1] - t[0])
    win = np.hanning(y.size) if window == "hann" else np.ones(y.size)
    Y = np.fft.rfft(y * win) * 2 / np.sum(win)
    return np.fft.rfftfreq(y.size, dt), np.abs(Y)
