"""The limit cycle of the pin-on-disc model (eq. 5.3) by harmonic balance, started from the CEA.

Steps (docs/limit_cycle.md):

1. the static sliding state (friction at V = 1) and its linearisation (eq. 5.3's Jacobian with
   the friction slope and the rotation terms: the CEA of the operating point); its least stable
   mode is the one the limit cycle grows from;
2. the Hopf point of that mode in the friction scale kappa (mu(V) -> kappa mu(V)): where its
   real part crosses zero, kappa_H in (0, 1) (no friction: the model is dissipative);
3. arc-length continuation of the periodic branch from the Hopf point (direction: the mode's
   contact-coordinate shape) to kappa = 1 with a few harmonics;
4. at kappa = 1 the harmonics are doubled until frequency and amplitude change by less than
   the tolerances (the convergence check, reported);
5. stability by Floquet multipliers: the monodromy matrix of the full first-order model
   linearised along the orbit, a product of matrix exponentials over the period's samples.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize

from ..assembly.pin_on_disc import PinOnDisc
from ..errors import NumericalError, check_count, check_positive
from .continuation import ContinuationOptions, HBProblem, continue_branch
from .harmonic_balance import HBLayout, floquet, newton, samples_for
from .hb_contact import CondensedContact

__all__ = ["LimitCycleOptions", "HopfPoint", "PeriodicSolution", "LimitCycle", "static_state", "least_stable_mode",
           "find_hopf", "floquet_multipliers", "disc_velocity", "solve_at", "limit_cycle", "length_scale",
           "problem_for", "start_direction", "harmonic_homotopy", "harmonic_step"]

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
    frequency_tol: float = 1e-4  # relative change of the frequency from H to 2H accepted
    amplitude_tol: float = 2e-3  # relative change of the amplitude from H to 2H accepted
    floquet_samples: int = 512  # samples a period of the monodromy product
    continuation: ContinuationOptions = field(default_factory=lambda: ContinuationOptions(
        step=0.05, max_step=2.0, max_points=400))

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


@dataclass(frozen=True)
class LimitCycle:
    """The limit cycle at the model's parameters and how it was found."""

    solution: PeriodicSolution
    frequency_hz: float
    amplitude: float  # fundamental amplitude of the disc's out-of-plane velocity at the contact [m/s]
    peak_velocity: float  # max |v_n| over the period [m/s]
    multipliers: np.ndarray  # Floquet multipliers, the trivial one removed, by modulus
    trivial_multiplier_error: float
    stable: bool
    hopf: HopfPoint
    convergence: tuple  # rows (harmonics, samples, frequency_hz, amplitude, residual, wall_s)
    unstable_modes: int
    branch: tuple  # (kappa, frequency_hz, max |Y_1|) of the homotopy from the Hopf point
    wall_time_s: float
    levels: tuple = ()  # the PeriodicSolution of every level of the convergence check


def static_state(cc: CondensedContact) -> np.ndarray:
    """y0 of the static sliding state: y0 + G(0) g(y0, 0) = y_st (Newton)."""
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
    """(eigenvalue, contact-coordinate shape, number of unstable modes) of the linearisation at
    y0; the mode nearest i ``near`` (tracking) or the one of largest real part."""
    A = cc.jacobian_rows(y0[None], np.zeros((1, cc.m)))[0]
    lam, V = np.linalg.eig(A)
    pos = lam.imag > 1e-6 * np.abs(lam)
    scale = np.maximum(np.abs(lam), 1.0)
    unstable = int(np.sum(pos & (lam.real > 1e-9 * scale)))
    idx = np.nonzero(pos)[0]
    i = idx[np.argmin(np.abs(lam[idx] - 1j * near))] if near is not None else idx[np.argmax(lam[idx].real)]
    shape = cc.B @ V[:cc.M.shape[0], i]
    return lam[i], shape, unstable


def find_hopf(build, lo: float, hi: float, omega: float) -> HopfPoint:
    """Hopf point of the mode at angular frequency ~``omega`` for a parameter in [lo, hi]
    (``build(p)`` -> CondensedContact; the mode's real part must change sign on the bracket)."""

    def growth(p):
        cc = build(p)
        return least_stable_mode(cc, static_state(cc), omega)[0].real

    glo, ghi = growth(lo), growth(hi)
    if glo * ghi > 0:
        raise NumericalError(f"no Hopf point of the {omega / 2 / np.pi:.1f} Hz mode between {lo:g} and {hi:g} "
                             f"(real parts {glo:.4g}, {ghi:.4g} 1/s)")
    p = optimize.brentq(growth, lo, hi, xtol=1e-12 * max(abs(lo), abs(hi), 1.0), rtol=1e-13)
    cc = build(p)
    y0 = static_state(cc)
    lam, shape, _ = least_stable_mode(cc, y0, omega)
    return HopfPoint(float(p), float(lam.imag), shape, y0)


def length_scale(cc: CondensedContact) -> float:
    """The static compression of the most compressed node [m] (the unknowns' unit)."""
    return float(np.max(np.abs(cc.Un @ cc.receptance.static[:cc.rn])))


def problem_for(build, layout: HBLayout, scale: float, omega: float, p_ref: float) -> HBProblem:
    """The continuation problem of ``build(p)`` -> CondensedContact."""

    def model(p):
        cc = build(p)
        return cc.receptance, cc.law

    return HBProblem(layout, model, scale, omega, p_ref)


def start_direction(hopf: HopfPoint, layout: HBLayout) -> tuple[np.ndarray, np.ndarray]:
    """(x at the Hopf point: the static state, unit direction: the mode's shape in Y_1 with
    Im Y_1[c] = 0) in the real layout."""
    H, m = layout.harmonics, layout.m
    Y = np.zeros((H + 1, m), complex)
    Y[0] = hopf.static
    D = np.zeros_like(Y)
    c = layout.phase_coordinate
    D[1] = hopf.shape * np.exp(-1j * np.angle(hopf.shape[c])) / np.abs(hopf.shape[c])
    return layout.to_real(Y), layout.to_real(D)


def disc_velocity(cc: CondensedContact, sol: PeriodicSolution, samples: int | None = None):
    """(V_k (H + 1,) Fourier coefficients, samples v_n(t_n)) of the disc's out-of-plane velocity
    at the contact centre (the run summary's channel ``disc_normal_velocity``)."""
    N = samples or sol.layout.samples
    Q = cc.modal_response(sol.Y, sol.omega, sol.layout.samples)
    s = cc.system
    k = np.arange(Q.shape[0])
    V = 1j * k * sol.omega * (Q[:, :s.nd] @ s.phi_dn[s.centre])
    return V, np.fft.irfft(V, N) * N


def floquet_multipliers(cc: CondensedContact, sol: PeriodicSolution, samples: int):
    """Floquet multipliers of the full model along the orbit (:func:`.harmonic_balance.floquet`)."""
    return floquet(cc.jacobian_rows, sol.Y, sol.omega, samples)


def solve_at(cc: CondensedContact, sol: PeriodicSolution, harmonics: int,
             options: LimitCycleOptions) -> PeriodicSolution:
    """Newton at fixed parameter with ``harmonics`` (solution ``sol`` cut or padded as start)."""
    lay = sol.layout.resized(harmonics, samples_for(harmonics, options.samples_per_harmonic))
    x0 = sol.layout.convert(sol.x, lay)
    x, w, res, _ = newton(x0, sol.omega, lay, cc.receptance, cc.law, length_scale(cc), tol=options.continuation.tol)
    return PeriodicSolution(lay, x, w, sol.parameter, res)


def _homotopy(system: PinOnDisc, options: LimitCycleOptions):
    """Steps 1-3 of the module notes: the Hopf point in kappa and the branch up to kappa = 1;
    returns (hopf, solution at kappa = 1 with ``options.harmonics``, branch rows, unstable modes)."""
    cc1 = CondensedContact(system)
    build = cc1.scaled
    lam, _, unstable = least_stable_mode(cc1, static_state(cc1))
    if unstable == 0:
        raise NumericalError("the static sliding state is stable (CEA: no unstable mode): no limit cycle "
                             "grows from it")
    hopf = find_hopf(build, 0.0, 1.0, lam.imag)
    c = int(np.argmax(np.abs(hopf.shape)))
    lay = HBLayout(cc1.m, 1, options.homotopy_samples, c)
    prob = problem_for(build, lay, length_scale(cc1), hopf.omega, 0.05)
    x0, d = start_direction(hopf, lay)
    u0 = prob.pack(x0, hopf.omega, hopf.parameter)
    t0 = np.r_[d[prob.free] / np.linalg.norm(d[prob.free]), 0.0, 0.0]
    pts = continue_branch(prob, u0, t0, (0.0, 1.0), options.continuation)
    rows = tuple((p.p, p.omega / 2 / np.pi, float(np.max(np.abs(lay.to_complex(p.x)[1])))) for p in pts)
    if len(pts) < 2 or pts[-1].p < 1.0:
        raise NumericalError(f"the branch from the Hopf point (kappa = {hopf.parameter:.6g}) ended at kappa = "
                             f"{pts[-1].p if pts else hopf.parameter:.6g} before reaching the model's friction")
    a, b = pts[-2], pts[-1]
    w = (1.0 - a.p) / (b.p - a.p)
    x, om, res, _ = newton(a.x + w * (b.x - a.x), a.omega + w * (b.omega - a.omega), lay, cc1.receptance,
                           cc1.law, prob.scale, tol=options.continuation.tol)
    return hopf, PeriodicSolution(lay, x, om, 1.0, res), rows, unstable


def harmonic_homotopy(cc: CondensedContact, sol: PeriodicSolution, harmonics: int,
                      options: LimitCycleOptions) -> PeriodicSolution:
    """:func:`harmonic_step` from the solution's harmonics to ``harmonics``; where that path
    turns back (a fold in the weight), by way of the level halfway (recursively)."""
    h = sol.layout.harmonics
    try:
        return harmonic_step(cc, sol, harmonics, options)
    except NumericalError:
        mid = (h + harmonics) // 2
        if mid <= h or mid >= harmonics:
            raise
        return harmonic_homotopy(cc, harmonic_homotopy(cc, sol, mid, options), harmonics, options)


def harmonic_step(cc: CondensedContact, sol: PeriodicSolution, harmonics: int,
                  options: LimitCycleOptions) -> PeriodicSolution:
    """From a solution with h harmonics to ``harmonics``: arc-length continuation in the weight
    lambda of the harmonics k > h (:attr:`.Receptance.higher_harmonic_weight`) from 0 (those
    harmonics zero, the others solve the h-harmonic balance) to 1 (the model), then Newton at
    lambda = 1."""
    lay = sol.layout.resized(harmonics, samples_for(harmonics, options.samples_per_harmonic))
    scale, h = length_scale(cc), sol.layout.harmonics
    prob = HBProblem(lay, lambda lam: (cc.receptance.weighted(lam, h), cc.law), scale, sol.omega, 1.0)
    x, om, _, _ = newton(sol.layout.convert(sol.x, lay), sol.omega, lay, cc.receptance.weighted(0.0, h), cc.law,
                         scale, tol=options.continuation.tol)
    u0 = prob.pack(x, om, 0.0)
    e = np.zeros(u0.size)
    e[-1] = 1.0
    _, J = prob.residual(u0)
    t0 = np.linalg.solve(np.vstack([J, e]), e)
    # lambda may dip below 0 on the way (a fold near the start): only reaching 1 ends the path
    pts = continue_branch(prob, u0, t0 / np.linalg.norm(t0), (-1.0, 1.0), options.continuation)
    if not pts or pts[-1].p < 1.0:
        raise NumericalError(f"the harmonic homotopy to {harmonics} harmonics ended at weight "
                             f"{pts[-1].p if pts else 0.0:.4g} before reaching 1")
    a, b = (pts[-2], pts[-1]) if len(pts) > 1 else (PeriodicSolution(lay, x, om, 0.0, 0.0), pts[-1])
    w = (1.0 - a.p) / (b.p - a.p) if b.p != a.p else 1.0
    xs, oms, res, _ = newton(a.x + w * (b.x - a.x), a.omega + w * (b.omega - a.omega), lay, cc.receptance,
                             cc.law, scale, tol=options.continuation.tol)
    return PeriodicSolution(lay, xs, oms, sol.parameter, res)


def limit_cycle(system: PinOnDisc, options: LimitCycleOptions = LimitCycleOptions()) -> LimitCycle:
    """The limit cycle of ``system`` at its parameters (module notes), harmonics by the
    convergence check, stability by Floquet multipliers."""
    start = time.perf_counter()
    hopf, sol, rows, unstable = _homotopy(system, options)
    cc = CondensedContact(system)
    table, prev, H, levels = [], None, options.harmonics, []
    while True:
        t0 = time.perf_counter()
        sol = harmonic_homotopy(cc, sol, H, options)
        levels.append(sol)
        V, v = disc_velocity(cc, sol)
        f, amp = sol.omega / 2 / np.pi, 2 * float(abs(V[1]))
        table.append((H, sol.layout.samples, f, amp, sol.residual, time.perf_counter() - t0))
        if prev is not None and abs(f - prev[0]) <= options.frequency_tol * f and \
                abs(amp - prev[1]) <= options.amplitude_tol * amp:
            break
        if 2 * H > options.max_harmonics:
            break
        prev, H = (f, amp), 2 * H
    mult, err = floquet_multipliers(cc, sol, options.floquet_samples)
    stable = bool(np.all(np.abs(mult) <= 1.0 + FLOQUET_TOL))
    return LimitCycle(sol, f, amp, float(np.max(np.abs(v))), mult, err, stable, hopf, tuple(table), unstable,
                      rows, time.perf_counter() - start, tuple(levels))
