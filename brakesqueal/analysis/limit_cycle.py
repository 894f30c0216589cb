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
from dataclasses import dataclass

import numpy as np

from ..assembly.pin_on_disc import PinOnDisc
from ..errors import NumericalError
from .continuation import HBProblem, continue_branch
from .harmonic_balance import HBLayout, newton, samples_for
from .hb_contact import CondensedContact
from .limit_cycle_parts import (
    FLOQUET_TOL,
    HopfPoint,
    LimitCycleOptions,
    PeriodicSolution,
    disc_velocity,
    find_hopf,
    floquet_multipliers,
    least_stable_mode,
    length_scale,
    problem_for,
    start_direction,
    static_state,
)

__all__ = [
    "LimitCycleOptions",
    "HopfPoint",
    "PeriodicSolution",
    "LimitCycle",
    "static_state",
    "least_stable_mode",
    "find_hopf",
    "floquet_multipliers",
    "disc_velocity",
    "solve_at",
    "limit_cycle",
    "length_scale",
    "problem_for",
    "start_direction",
    "harmonic_homotopy",
    "harmonic_step",
    "FLOQUET_TOL",
    "describing_start",
]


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
    branch: tuple  # (kappa, frequency_hz, max |Y_1|) of the branch from the Hopf point (empty: describing start)
    wall_time_s: float
    levels: tuple = ()  # the PeriodicSolution of every level of the convergence check


def solve_at(
    cc: CondensedContact, sol: PeriodicSolution, harmonics: int, options: LimitCycleOptions
) -> PeriodicSolution:
    """Newton at fixed parameter with ``harmonics`` (solution ``sol`` cut or padded as start).

    Parameters
    ----------
    cc : CondensedContact
        The condensed model.
    sol : PeriodicSolution
        The start.
    harmonics : int
        Harmonics of the result (samples: ``options.samples_per_harmonic`` each).
    options : LimitCycleOptions
        Harmonics, samples and tolerances.

    Returns
    -------
    PeriodicSolution
        The converged solution.
    """
    lay = sol.layout.resized(harmonics, samples_for(harmonics, options.samples_per_harmonic))
    x0 = sol.layout.convert(sol.x, lay)
    x, w, res, _ = newton(x0, sol.omega, lay, cc.receptance, cc.law, length_scale(cc), tol=options.continuation.tol)
    return PeriodicSolution(lay, x, w, sol.parameter, res)


def describing_start(cc: CondensedContact, hopf: HopfPoint, layout: HBLayout, tol: float = 1e-8):
    """The one-harmonic cycle at the model's friction by Newton from a describing-function
    estimate: the mode's shape at the Hopf point with the amplitude at which the slip velocity of
    the most slipping node reaches the sliding speed V0 = Omega r (V_min = 0: the cycle of a pin
    that nearly sticks grows until the slip reaches the steep part of the friction law, where the
    friction force's fundamental stops feeding it).

    Parameters
    ----------
    cc : CondensedContact
        The condensed model at the model's friction.
    hopf : HopfPoint
        The Hopf point in the friction scale (its mode shape and static state).
    layout : HBLayout
        One-harmonic layout (phase coordinate of the mode's largest component).
    tol : float
        Newton's tolerance (residual norm / length scale).

    Returns
    -------
    PeriodicSolution or None
        The cycle, or None where Newton fails or converges to the static state (a fundamental
        below a tenth of the estimate's): then the branch in the friction scale is needed.
    """
    x0, d = start_direction(hopf, layout)
    D = layout.to_complex(d)[1]
    slip = np.abs(hopf.omega * (cc.Uv @ D[cc.rn :]))  # slip velocity amplitude per node for Y_1 = D
    amp = 0.5 * float(np.min(cc.force_law.reference_speed(cc.speed) / np.maximum(slip, 1e-300)))
    Y = layout.to_complex(x0)
    Y[1] = amp * D
    try:
        x, w, res, _ = newton(layout.to_real(Y), hopf.omega, layout, cc.receptance, cc.law, length_scale(cc), tol=tol)
    except NumericalError:
        return None
    if float(np.max(np.abs(layout.to_complex(x)[1]))) < 0.1 * amp:
        return None
    return PeriodicSolution(layout, x, w, 1.0, res)


def _homotopy(system: PinOnDisc, options: LimitCycleOptions):
    """Steps 1-3 of the module notes: the Hopf point in kappa and the one-harmonic cycle at
    kappa = 1, by :func:`describing_start` or else by the branch from the Hopf point; returns
    (hopf, solution at kappa = 1, branch rows (empty without the branch), unstable modes)."""
    cc1 = CondensedContact(system)
    build = cc1.scaled
    lam, _, unstable = least_stable_mode(cc1, static_state(cc1))
    if unstable == 0:
        raise NumericalError("the static sliding state is stable (CEA: no unstable mode): no limit cycle grows from it")
    hopf = find_hopf(build, 0.0, 1.0, lam.imag)
    c = int(np.argmax(np.abs(hopf.shape)))
    lay = HBLayout(cc1.m, 1, options.homotopy_samples, c)
    direct = describing_start(cc1, hopf, lay, options.continuation.tol) if options.describing_start else None
    if direct is not None:
        return hopf, direct, (), unstable
    prob = problem_for(build, lay, length_scale(cc1), hopf.omega, 0.05)
    x0, d = start_direction(hopf, lay)
    u0 = prob.pack(x0, hopf.omega, hopf.parameter)
    t0 = np.r_[d[prob.free] / np.linalg.norm(d[prob.free]), 0.0, 0.0]
    pts = continue_branch(prob, u0, t0, (0.0, 1.0), options.continuation)
    rows = tuple((p.p, p.omega / 2 / np.pi, float(np.max(np.abs(lay.to_complex(p.x)[1])))) for p in pts)
    if len(pts) < 2 or pts[-1].p < 1.0:
        raise NumericalError(
            f"the branch from the Hopf point (kappa = {hopf.parameter:.6g}) ended at kappa = "
            f"{pts[-1].p if pts else hopf.parameter:.6g} before reaching the model's friction"
        )
    a, b = pts[-2], pts[-1]
    w = (1.0 - a.p) / (b.p - a.p)
    x, om, res, _ = newton(
        a.x + w * (b.x - a.x),
        a.omega + w * (b.omega - a.omega),
        lay,
        cc1.receptance,
        cc1.law,
        prob.scale,
        tol=options.continuation.tol,
    )
    return hopf, PeriodicSolution(lay, x, om, 1.0, res), rows, unstable


def harmonic_homotopy(
    cc: CondensedContact, sol: PeriodicSolution, harmonics: int, options: LimitCycleOptions
) -> PeriodicSolution:
    """:func:`harmonic_step` from the solution's harmonics to ``harmonics``; where that path
    turns back (a fold in the weight), by way of the level halfway (recursively).

    Parameters
    ----------
    cc : CondensedContact
        The condensed model.
    sol : PeriodicSolution
        The solution at fewer harmonics.
    harmonics : int
        Harmonics of the result.
    options : LimitCycleOptions
        Harmonics, samples and tolerances.

    Returns
    -------
    PeriodicSolution
        The solution with ``harmonics``.
    """
    h = sol.layout.harmonics
    try:
        return harmonic_step(cc, sol, harmonics, options)
    except NumericalError:
        mid = (h + harmonics) // 2
        if mid <= h or mid >= harmonics:
            raise
        return harmonic_homotopy(cc, harmonic_homotopy(cc, sol, mid, options), harmonics, options)


def harmonic_step(
    cc: CondensedContact, sol: PeriodicSolution, harmonics: int, options: LimitCycleOptions
) -> PeriodicSolution:
    """From a solution with h harmonics to ``harmonics``: arc-length continuation in the weight
    lambda of the harmonics k > h (:attr:`.Receptance.higher_harmonic_weight`) from 0 (those
    harmonics zero, the others solve the h-harmonic balance) to 1 (the model), then Newton at
    lambda = 1.

    Parameters
    ----------
    cc : CondensedContact
        The condensed model.
    sol : PeriodicSolution
        The solution at fewer harmonics h.
    harmonics : int
        Harmonics of the result.
    options : LimitCycleOptions
        Harmonics, samples and tolerances.

    Returns
    -------
    PeriodicSolution
        The solution with ``harmonics``.

    Raises
    ------
    NumericalError
        Where the weight's path ends before 1.
    """
    lay = sol.layout.resized(harmonics, samples_for(harmonics, options.samples_per_harmonic))
    scale, h = length_scale(cc), sol.layout.harmonics
    prob = HBProblem(lay, lambda lam: (cc.receptance.weighted(lam, h), cc.law), scale, sol.omega, 1.0)
    x, om, _, _ = newton(
        sol.layout.convert(sol.x, lay),
        sol.omega,
        lay,
        cc.receptance.weighted(0.0, h),
        cc.law,
        scale,
        tol=options.continuation.tol,
    )
    u0 = prob.pack(x, om, 0.0)
    e = np.zeros(u0.size)
    e[-1] = 1.0
    _, J = prob.residual(u0)
    t0 = np.linalg.solve(np.vstack([J, e]), e)
    # lambda may dip below 0 on the way (a fold near the start): only reaching 1 ends the path
    pts = continue_branch(prob, u0, t0 / np.linalg.norm(t0), (-1.0, 1.0), options.continuation)
    if not pts or pts[-1].p < 1.0:
        raise NumericalError(
            f"the harmonic homotopy to {harmonics} harmonics ended at weight "
            f"{pts[-1].p if pts else 0.0:.4g} before reaching 1"
        )
    a, b = (pts[-2], pts[-1]) if len(pts) > 1 else (PeriodicSolution(lay, x, om, 0.0, 0.0), pts[-1])
    w = (1.0 - a.p) / (b.p - a.p) if b.p != a.p else 1.0
    xs, oms, res, _ = newton(
        a.x + w * (b.x - a.x),
        a.omega + w * (b.omega - a.omega),
        lay,
        cc.receptance,
        cc.law,
        scale,
        tol=options.continuation.tol,
    )
    return PeriodicSolution(lay, xs, oms, sol.parameter, res)


def limit_cycle(system: PinOnDisc, options: LimitCycleOptions = LimitCycleOptions()) -> LimitCycle:
    """The limit cycle of ``system`` at its parameters (module notes), harmonics by the
    convergence check, stability by Floquet multipliers.

    Parameters
    ----------
    system : PinOnDisc
        The model (constant drive speed, tuned disc).
    options : LimitCycleOptions
        Harmonics, samples and tolerances.

    Returns
    -------
    LimitCycle
        The cycle, its convergence table, Floquet multipliers and the Hopf point it grew from.

    Raises
    ------
    NumericalError
        Where the static state is stable or a homotopy fails.
    """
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
        if (
            prev is not None
            and abs(f - prev[0]) <= options.frequency_tol * f
            and abs(amp - prev[1]) <= options.amplitude_tol * amp
        ):
            break
        if 2 * H > options.max_harmonics:
            break
        prev, H = (f, amp), 2 * H
    mult, err = floquet_multipliers(cc, sol, options.floquet_samples)
    stable = bool(np.all(np.abs(mult) <= 1.0 + FLOQUET_TOL))
    return LimitCycle(
        sol,
        f,
        amp,
        float(np.max(np.abs(v))),
        mult,
        err,
        stable,
        hopf,
        tuple(table),
        unstable,
        rows,
        time.perf_counter() - start,
        tuple(levels),
    )
