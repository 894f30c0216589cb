"""Building blocks of the pin-on-disc limit cycle by harmonic balance (:mod:`.limit_cycle`):
options, the Hopf point and periodic solutions, the static sliding state and its linearisation
(the CEA with the friction slope), the Hopf search, the unknowns' scale and the continuation
problem of a parameter family, the start of a branch at a Hopf point, the disc velocity at the
contact and the Floquet multipliers of an orbit.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import optimize

from ..errors import NumericalError, check_count, check_positive
from .continuation import ContinuationOptions, HBProblem
from .harmonic_balance import HBLayout, floquet
from .hb_contact import CondensedContact

__all__ = [
    "FLOQUET_TOL",
    "LimitCycleOptions",
    "HopfPoint",
    "PeriodicSolution",
    "static_state",
    "least_stable_mode",
    "find_hopf",
    "length_scale",
    "problem_for",
    "start_direction",
    "disc_velocity",
    "floquet_multipliers",
]

#: a Floquet multiplier counts as outside the unit circle above 1 + this (the trivial multiplier
#: of the autonomous orbit is met to ~1e-6 at 512 samples on the default scenario)
FLOQUET_TOL = 1e-3


@dataclass(frozen=True)
class LimitCycleOptions:
    """Harmonics, samples and tolerances of :func:`limit_cycle`."""

    harmonics: int = 8  # the first level of the convergence check (reached by the harmonic homotopy)
    max_harmonics: int = 64  # the convergence check stops here
    samples_per_harmonic: int = 64  # AFT samples a period per harmonic (a power of two at least)
    homotopy_samples: int = 256  # samples a period of the one-harmonic branch from the Hopf point
    # AFT samples a period per harmonic of a continued branch (continue_limit_cycle): the folds
    # of the default model's speed branch at H = 8 are followed at 256, skipped at 64 and 128
    # (docs/limit_cycle.md, Limits)
    branch_samples_per_harmonic: int = 256
    # the one-harmonic cycle at the model's friction by Newton from a describing-function
    # estimate (limit_cycle.describing_start) before the branch from the Hopf point
    describing_start: bool = True
    frequency_tol: float = 1e-4  # relative change of the frequency from H to 2H accepted
    amplitude_tol: float = 2e-3  # relative change of the amplitude from H to 2H accepted
    floquet_samples: int = 512  # samples a period of the monodromy product
    continuation: ContinuationOptions = field(
        default_factory=lambda: ContinuationOptions(step=0.05, max_step=2.0, max_points=400)
    )

    def __post_init__(self):
        check_count("limit_cycle.harmonics", self.harmonics, 1, 4096)
        check_count("limit_cycle.max_harmonics", self.max_harmonics, self.harmonics, 4096)
        check_count("limit_cycle.samples_per_harmonic", self.samples_per_harmonic, 4, 1024)
        check_count("limit_cycle.homotopy_samples", self.homotopy_samples, 8, 65536)
        check_count("limit_cycle.branch_samples_per_harmonic", self.branch_samples_per_harmonic, 4, 4096)
        check_positive("limit_cycle.frequency_tol", self.frequency_tol)
        check_positive("limit_cycle.amplitude_tol", self.amplitude_tol)
        check_count("limit_cycle.floquet_samples", self.floquet_samples, 16, 65536)


@dataclass(frozen=True)
class HopfPoint:
    """Where the static sliding state loses stability: parameter, angular frequency, the mode's
    contact-coordinate shape (m, complex) and the static state y0 there."""

    parameter: float
    omega: float
    shape: np.ndarray
    static: np.ndarray


@dataclass(frozen=True)
class PeriodicSolution:
    """A harmonic-balance solution: Fourier vector x in ``layout``, angular frequency, parameter."""

    layout: HBLayout
    x: np.ndarray
    omega: float
    parameter: float
    residual: float

    @property
    def Y(self) -> np.ndarray:
        return self.layout.to_complex(self.x)


def static_state(cc: CondensedContact) -> np.ndarray:
    """y0 of the static sliding state: y0 + G(0) g(y0, 0) = y_st (Newton).

    Parameters
    ----------
    cc : CondensedContact
        The condensed model.

    Returns
    -------
    ndarray
        y0 (m,) in the contact coordinates.

    Raises
    ------
    NumericalError
        Without convergence in 50 iterations.
    """
    rec = cc.receptance
    y = rec.static.copy()
    zero = np.zeros((1, cc.m))
    for _ in range(50):
        g, gy, _ = cc.forces(y[None], zero)
        R = y + rec.static_gain @ g[0] - rec.static
        if np.linalg.norm(R) <= 1e-13 * np.linalg.norm(rec.static):
            return y
        y = y - np.linalg.solve(np.eye(cc.m) + rec.static_gain @ gy[0], R)
    raise NumericalError("static sliding state: Newton did not converge")


def least_stable_mode(cc: CondensedContact, y0: np.ndarray, near: float | None = None):
    """The least stable (or tracked) mode of the linearisation at y0 (the CEA with the friction slope).

    Parameters
    ----------
    cc : CondensedContact
        The condensed model.
    y0 : ndarray
        Static state (m,).
    near : float, optional
        Angular frequency [rad/s]: the mode nearest i ``near`` (tracking); None: the mode of
        largest real part.

    Returns
    -------
    tuple
        (eigenvalue [1/s], contact-coordinate shape (m, complex), number of unstable modes).
    """
    A = cc.jacobian_rows(y0[None], np.zeros((1, cc.m)))[0]
    lam, V = np.linalg.eig(A)
    pos = lam.imag > 1e-6 * np.abs(lam)
    scale = np.maximum(np.abs(lam), 1.0)
    unstable = int(np.sum(pos & (lam.real > 1e-9 * scale)))
    idx = np.nonzero(pos)[0]
    i = idx[np.argmin(np.abs(lam[idx] - 1j * near))] if near is not None else idx[np.argmax(lam[idx].real)]
    shape = cc.B @ V[: cc.M.shape[0], i]
    return lam[i], shape, unstable


def find_hopf(build, lo: float, hi: float, omega: float) -> HopfPoint:
    """Hopf point of the mode at angular frequency ~``omega``: brentq on its real part.

    Parameters
    ----------
    build : callable
        ``build(p)`` -> CondensedContact at parameter p.
    lo, hi : float
        Bracket of p; the mode's real part must change sign on it.
    omega : float
        Angular frequency of the mode tracked [rad/s].

    Returns
    -------
    HopfPoint
        Parameter, frequency, mode shape and static state at the crossing.

    Raises
    ------
    NumericalError
        Where the real part has the same sign at both ends.
    """

    def growth(p):
        cc = build(p)
        return least_stable_mode(cc, static_state(cc), omega)[0].real

    glo, ghi = growth(lo), growth(hi)
    if glo * ghi > 0:
        raise NumericalError(
            f"no Hopf point of the {omega / 2 / np.pi:.1f} Hz mode between {lo:g} and {hi:g} "
            f"(real parts {glo:.4g}, {ghi:.4g} 1/s)"
        )
    p = optimize.brentq(growth, lo, hi, xtol=1e-12 * max(abs(lo), abs(hi), 1.0), rtol=1e-13)
    cc = build(p)
    y0 = static_state(cc)
    lam, shape, _ = least_stable_mode(cc, y0, omega)
    return HopfPoint(float(p), float(lam.imag), shape, y0)


def length_scale(cc: CondensedContact) -> float:
    """The static compression of the most compressed node [m] (the unknowns' unit).

    Parameters
    ----------
    cc : CondensedContact
        The condensed model.

    Returns
    -------
    float
        Length scale L [m].
    """
    return float(np.max(np.abs(cc.Un @ cc.receptance.static[: cc.rn])))


def problem_for(build, layout: HBLayout, scale: float, omega: float, p_ref: float) -> HBProblem:
    """The continuation problem of ``build(p)`` -> CondensedContact.

    Parameters
    ----------
    build : callable
        ``build(p)`` -> CondensedContact at parameter p.
    layout : HBLayout
        Coordinates, harmonics, samples.
    scale : float
        Length scale L of the unknowns [m].
    omega : float
        Reference angular frequency [rad/s].
    p_ref : float
        Reference value of the parameter (its unit in the arc length).

    Returns
    -------
    HBProblem
        The problem of :func:`.continuation.continue_branch`.
    """

    def model(p):
        cc = build(p)
        return cc.receptance, cc.law

    return HBProblem(layout, model, scale, omega, p_ref)


def start_direction(hopf: HopfPoint, layout: HBLayout) -> tuple[np.ndarray, np.ndarray]:
    """The start of a branch from a Hopf point in the real layout.

    Parameters
    ----------
    hopf : HopfPoint
        The Hopf point.
    layout : HBLayout
        The branch's layout (phase coordinate c).

    Returns
    -------
    tuple of ndarray
        (x: the static state, direction: the mode's shape in Y_1 with Im Y_1[c] = 0 and
        |Y_1[c]| = 1).
    """
    H, m = layout.harmonics, layout.m
    Y = np.zeros((H + 1, m), complex)
    Y[0] = hopf.static
    D = np.zeros_like(Y)
    c = layout.phase_coordinate
    D[1] = hopf.shape * np.exp(-1j * np.angle(hopf.shape[c])) / np.abs(hopf.shape[c])
    return layout.to_real(Y), layout.to_real(D)


def disc_velocity(cc: CondensedContact, sol: PeriodicSolution, samples: int | None = None):
    """The disc's out-of-plane velocity at the contact centre (the run summary's channel
    ``disc_normal_velocity``) on a periodic solution.

    Parameters
    ----------
    cc : CondensedContact
        The condensed model.
    sol : PeriodicSolution
        The periodic solution.
    samples : int, optional
        Samples of the period returned (default: the solution's).

    Returns
    -------
    tuple of ndarray
        (V_k (H + 1,) Fourier coefficients, samples v_n (N,)) [m/s].
    """
    N = samples or sol.layout.samples
    Q = cc.modal_response(sol.Y, sol.omega, sol.layout.samples)
    s = cc.system
    k = np.arange(Q.shape[0])
    V = 1j * k * sol.omega * (Q[:, : s.nd] @ s.phi_dn[s.centre])
    return V, np.fft.irfft(V, N) * N


def floquet_multipliers(cc: CondensedContact, sol: PeriodicSolution, samples: int):
    """Floquet multipliers of the full model along the orbit (:func:`.harmonic_balance.floquet`).

    Parameters
    ----------
    cc : CondensedContact
        The condensed model.
    sol : PeriodicSolution
        The orbit.
    samples : int
        Intervals of the monodromy product.

    Returns
    -------
    tuple
        (multipliers by decreasing modulus without the trivial one, |trivial multiplier - 1|).
    """
    return floquet(cc.jacobian_rows, sol.Y, sol.omega, samples)
