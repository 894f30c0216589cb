"""The (k_n, k_t) eigenproblem of the pin-on-disc system at rest used by the contact
identification (thesis Sec. 7.3): modes picked by their dominant disc coordinate."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import linalg

from .._linalg import first_order, mac
from ..assembly.pin_on_disc import PinOnDisc
from ..errors import ParameterError, check_positive, check_range
from .affine import AffineContactModel

__all__ = ["DEFAULT_MODES", "THESIS_RANGES", "ContactEigenproblem", "FrequencyGrid", "iso_frequency_grid"]

DEFAULT_MODES = ("(2,0)c", "(3,0)c")

#: thesis Sec. 7.3 (summary paragraph), static load 9.8 ... 98 N: (low, high) per parameter
THESIS_RANGES = {
    "normal_stiffness_per_length": (2.3e9, 2.9e9),  # N/m^2
    "tangential_stiffness_per_length": (0.43e9, 0.58e9),  # N/m^2
    "normal_damping_per_length": (15e3, 19e3),  # N s/m^2
    "tangential_damping_per_length": (0.7e3, 2.1e3),  # N s/m^2
}


# --------------------------------------------------------------------------------------
# the model at rest, in the contact parameters
# --------------------------------------------------------------------------------------
def _affine(system) -> AffineContactModel:
    if isinstance(system, PinOnDisc):
        return AffineContactModel.from_system(system, 0.0)
    if isinstance(system, AffineContactModel):
        if system.speed != 0.0:
            raise ParameterError("system.speed", system.speed, "must be 0: the modal tests are at rest")
        return system
    raise ParameterError(
        "system",
        type(system).__name__,
        "must be a PinOnDisc, an AffineContactModel or a ContactEigenproblem (a scenario's: Scenario.build_system())",
    )


def _offdiag(A):
    return (A - np.diag(np.diag(A))) != 0.0


class ContactEigenproblem:
    """Eq. (4.18) at mu = 0, disc at rest, as a function of the four contact parameters:
        M q'' + (C0 + c_n Gw + c_t H) q' + (K0 + k_n Gw + k_t H) q = 0.

    ``modes`` names the coordinates whose dominated modes are followed ("(2,0)c" or
    "disc (2,0)c", "pin bending_y 2"). Coordinates without any contact or structural
    coupling to the others (the disc sine modes: a nodal diameter on the contact line)
    are independent single-DOF oscillators and are dropped exactly (named ones are kept).
    Build once and pass it to the functions below instead of the system to save the
    set-up."""

    def __init__(self, system, modes=DEFAULT_MODES, *, inclination_deg=None, location=None):
        model = _affine(system)
        self.model = model
        self.modes = tuple(str(m) for m in modes)
        if not self.modes:
            raise ParameterError("modes", modes, "must name at least one coordinate, e.g. '(2,0)c'")
        alpha = (
            model.parameters["inclination_deg"]
            if inclination_deg is None
            else check_range("inclination_deg", inclination_deg, -89.0, 89.0)
        )
        loc = model.location if location is None else location
        self.inclination_deg, self.location = float(alpha), loc
        Wn, Vt = model.shapes(alpha, loc)
        Gw, _, H = model.basis(Wn, Vt)
        M, C0, K0 = model.mass, model.damping, model.stiffness
        labels = list(model.dof_labels)
        named = []
        for m in self.modes:
            hits = [i for i, lab in enumerate(labels) if lab == m or lab == f"disc {m}"]
            if len(hits) != 1:
                raise ParameterError("modes", m, "must name one model coordinate; available: " + ", ".join(labels))
            named.append(hits[0])
        keep = np.any(Wn != 0.0, axis=0) | np.any(Vt != 0.0, axis=0)
        keep[named] = True
        link = _offdiag(M) | _offdiag(C0) | _offdiag(K0) | _offdiag(Gw) | _offdiag(H)
        link = link | link.T
        while True:
            grown = keep | np.any(link[keep], axis=0)
            if np.array_equal(grown, keep):
                break
            keep = grown
        idx = np.flatnonzero(keep)
        sub = np.ix_(idx, idx)
        self.M, self.C0, self.K0, self.Gw, self.H = M[sub], C0[sub], K0[sub], Gw[sub], H[sub]
        self.labels = tuple(labels[i] for i in idx)
        self.kept = idx
        self.named = np.array([int(np.flatnonzero(idx == j)[0]) for j in named])
        self.n = idx.size
        for key, A in (("mass", self.M), ("stiffness", self.K0)):
            if np.abs(A - A.T).max() > 1e-12 * max(np.abs(A).max(), 1e-300):
                raise ParameterError(
                    f"system.{key}",
                    "not symmetric",
                    "the model at rest must have symmetric M and K0 (no rotation terms)",
                )
        if np.array_equal(self.M, np.eye(self.n)):
            self._Linv = None
        else:
            L = np.linalg.cholesky(self.M)
            self._Linv = linalg.solve_triangular(L, np.eye(self.n), lower=True)

    def with_modal_frequencies(self, frequencies: dict) -> "ContactEigenproblem":
        """A copy in which the named coordinates' own natural frequencies (without contact)
        are replaced, ``{"(2,0)c": 1250.0}`` [Hz]: their modal stiffness becomes
        (2 pi f)^2 times their modal mass, shapes unchanged (a model-updating what-if).
        Only for coordinates with no structural coupling (diagonal rows of M and K0)."""
        import copy

        new = copy.copy(self)
        new.K0 = self.K0.copy()
        for name, f in frequencies.items():
            hits = [i for i, lab in enumerate(self.labels) if lab == name or lab == f"disc {name}"]
            if len(hits) != 1:
                raise ParameterError(
                    "frequencies", name, "must name one coordinate of the model: " + ", ".join(self.labels)
                )
            j = hits[0]
            f = check_positive(f"frequencies[{name!r}]", f, "Hz")
            for key, A in (("mass", self.M), ("stiffness", self.K0)):
                if np.any(np.delete(A[j], j) != 0.0):
                    raise ParameterError(
                        f"frequencies[{name!r}]",
                        f,
                        f"coordinate {name} is coupled in the "
                        f"structural {key} matrix; its own frequency is not one number",
                    )
            new.K0[j, j] = (2 * np.pi * f) ** 2 * self.M[j, j]
        return new

    def compatible(self, modes, inclination_deg, location) -> bool:
        return (
            tuple(modes) == self.modes
            and (inclination_deg is None or float(inclination_deg) == self.inclination_deg)
            and (location is None or location == self.location)
        )

    # undamped ---------------------------------------------------------------------------
    def _undamped_full(self, kn, kt):
        K = self.K0 + kn * self.Gw + kt * self.H
        if self._Linv is not None:
            K = self._Linv @ K @ self._Linv.T
        w, Y = linalg.eigh(K, driver="evr", check_finite=False)
        X = Y if self._Linv is None else self._Linv.T @ Y
        sh = X**2 / np.sum(X**2, axis=0)[None, :]
        rows = sh[self.named]  # (n_named, n_modes)
        k = np.argmax(rows, axis=1)
        return w, X, rows, k

    def undamped(self, kn: float, kt: float):
        """(frequency [Hz], share, runner-up share, mode index) per named coordinate at
        (k_n, k_t): undamped natural frequency of the mode with the coordinate's largest
        share, that share, the coordinate's largest share in any other mode, and the
        mode's position in the frequency-sorted list."""
        w, _, rows, k = self._undamped_full(kn, kt)
        top = rows[np.arange(len(k)), k]
        rest = rows.copy()
        rest[np.arange(len(k)), k] = -1.0
        second = rest.max(axis=1) if rows.shape[1] > 1 else np.zeros(len(k))
        f = np.sqrt(np.clip(w[k], 0.0, None)) / (2 * np.pi)
        return f, top, second, k

    def log_sensitivities(self, kn: float, kt: float):
        """(frequency [Hz], d ln f / d ln k_n, d ln f / d ln k_t) of the named modes at
        (k_n, k_t): the eigenvalue derivative of a mass-normalised mode x,
        d omega^2 / d k_n = x^T Gw x, d omega^2 / d k_t = x^T H x (the stiffness is affine
        in k_n, k_t: K0 + k_n Gw + k_t H, eq. 4.18), of the mode selected as in
        :meth:`undamped`."""
        w, X, _, k = self._undamped_full(kn, kt)
        x = X[:, k]
        wk = np.clip(w[k], 1e-300, None)
        dn = 0.5 * kn * np.einsum("im,ij,jm->m", x, self.Gw, x) / wk
        dt = 0.5 * kt * np.einsum("im,ij,jm->m", x, self.H, x) / wk
        return np.sqrt(wk) / (2 * np.pi), dn, dt

    def frequencies(self, kn: float, kt: float) -> np.ndarray:
        """Undamped frequencies [Hz] of the named modes at (k_n, k_t)."""
        return self.undamped(kn, kt)[0]

    # damped -----------------------------------------------------------------------------
    def damped(self, kn: float, kt: float, cn: float, ct: float):
        """(frequency [Hz], damping ratio, share, MAC) per named coordinate: the complex
        eigenvalue lambda (Im > 0) of the damped model whose displacement eigenvector is
        closest (largest MAC) to the undamped mode selected at (k_n, k_t) by the largest
        share, i.e. the same physical mode whose frequency is matched; frequency
        Im(lambda) / 2 pi, damping ratio -Re(lambda) / |lambda|, the named coordinate's
        share in it and the MAC (1 for identical shapes)."""
        n = self.n
        _, Xu, _, ku = self._undamped_full(kn, kt)
        xu = Xu[:, ku]  # (n, n_named)
        K = self.K0 + kn * self.Gw + kt * self.H
        C = self.C0 + cn * self.Gw + ct * self.H
        lam, V = linalg.eig(first_order(self.M, C, K), check_finite=False)
        osc = np.flatnonzero(lam.imag > 0.0)
        X = V[:n, osc]
        w = np.sum(np.abs(X) ** 2, axis=0)
        macs = mac(xu, X)
        k = np.argmax(macs, axis=1)
        z = lam[osc[k]]
        share = np.abs(X[self.named, k]) ** 2 / w[k]
        return z.imag / (2 * np.pi), -z.real / np.abs(z), share, macs[np.arange(len(k)), k]


def _problem(system, modes, inclination_deg, location) -> ContactEigenproblem:
    if isinstance(system, ContactEigenproblem):
        if system.compatible(modes, inclination_deg, location):
            return system
        return ContactEigenproblem(
            system.model,
            modes,
            inclination_deg=inclination_deg if inclination_deg is not None else system.inclination_deg,
            location=location or system.location,
        )
    return ContactEigenproblem(system, modes, inclination_deg=inclination_deg, location=location)


# --------------------------------------------------------------------------------------
# iso-frequency grid
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FrequencyGrid:
    """Undamped frequencies of the named modes over a (k_n, k_t) grid, arrays
    (n_modes, n_kn, n_kt): ``frequency_hz``, ``share`` (the named coordinate's share in
    the selected mode), ``runner_up`` (its largest share in any other mode),
    ``mode_index`` (position of the selected mode in the frequency-sorted list; a change
    between neighbours marks a mode-identity switch)."""

    kn: np.ndarray
    kt: np.ndarray
    modes: tuple
    frequency_hz: np.ndarray
    share: np.ndarray
    runner_up: np.ndarray
    mode_index: np.ndarray
    problem: ContactEigenproblem = field(repr=False, compare=False)

    def frequency(self, mode: str) -> np.ndarray:
        """(n_kn, n_kt) frequencies of one named mode."""
        return self.frequency_hz[self.modes.index(mode)]


def _axis(name, values, positive=False):
    try:
        v = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise ParameterError(name, values, "must be a 1-D sequence of numbers [N/m^2]") from None
    if v.ndim != 1 or v.size < 1 or not np.all(np.isfinite(v)):
        raise ParameterError(name, values, "must be a non-empty 1-D sequence of finite numbers [N/m^2]")
    if np.any(v < 0) or (positive and np.any(v <= 0)):
        raise ParameterError(name, values, "must be > 0 (log-space search)" if positive else "must be >= 0")
    if v.size > 1 and not np.all(np.diff(v) > 0):
        raise ParameterError(name, values, "must be strictly increasing")
    return v


def iso_frequency_grid(
    system, kn_values, kt_values, modes=DEFAULT_MODES, *, inclination_deg=None, location=None
) -> FrequencyGrid:
    """Frequencies of the modes dominated by the named coordinates for mu = 0 and no
    contact damping over the grid ``kn_values`` x ``kt_values`` [N/m^2] (module docstring:
    model, frequency definition, mode selection by largest share). ``system``: a
    PinOnDisc, AffineContactModel (speed 0) or ContactEigenproblem.

    Parameters
    ----------
    system : PinOnDisc, AffineContactModel or ContactEigenproblem
        The model.
    kn_values, kt_values : array_like
        Strictly increasing contact stiffness per length k_n, k_t [N/m^2], >= 0.
    modes : tuple of str
        The disc coordinates whose modes are followed, e.g. ('(2,0)c', '(3,0)c').
    inclination_deg : float or None
        Contact-line inclination alpha [deg] (None: the model's).
    location : str or None
        'corner' or 'neutral_axis' (None: the model's).

    Returns
    -------
    FrequencyGrid
        Frequencies [Hz], shares, runner-up shares and mode indices, shape (modes, k_n, k_t).

    Raises
    ------
    ParameterError
        An axis with a negative value or not strictly increasing.
    """
    prob = _problem(system, modes, inclination_deg, location)
    kn = _axis("kn_values", kn_values)
    kt = _axis("kt_values", kt_values)
    shape = (len(prob.modes), kn.size, kt.size)
    F, S, R = np.empty(shape), np.empty(shape), np.empty(shape)
    I = np.empty(shape, dtype=int)
    for a, x in enumerate(kn):
        for b, y in enumerate(kt):
            F[:, a, b], S[:, a, b], R[:, a, b], I[:, a, b] = prob.undamped(x, y)
    return FrequencyGrid(kn, kt, prob.modes, F, S, R, I, prob)
