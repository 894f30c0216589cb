"""Continuation of the pin-on-disc limit cycle in one model parameter (harmonic balance).

From a converged :class:`~.limit_cycle.PeriodicSolution` at the model's parameters the branch
is followed both ways by pseudo-arclength continuation (:mod:`.continuation`) until the
parameter leaves its bounds or the orbit shrinks onto the static state (the Hopf point, where
the branch leaves the static solution). Per point: frequency, the fundamental amplitude of the
disc's out-of-plane velocity at the contact, the Floquet multipliers (stable: all but the
trivial one inside the unit circle). Marked on the branch: folds (the tangent's parameter
component changes sign), branch points (the sign of the extended Jacobian's determinant
changes without a fold), and where the motion is not periodic: a complex pair of multipliers
leaving the unit circle (Neimark-Sacker: a torus, quasi-periodic motion), a multiplier below -1
(period doubling) or a second unstable mode of the static state.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from ..assembly.pin_on_disc import PinOnDisc
from ..components.drive import ConstantSpeed
from ..errors import NumericalError, ParameterError, check_choice
from .continuation import BranchPoint, continue_branch
from .harmonic_balance import HBLayout, newton, samples_for
from .hb_contact import CondensedContact
from .limit_cycle import (
    FLOQUET_TOL,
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
    "PARAMETERS",
    "with_parameter",
    "parameter_value",
    "BranchSolution",
    "Branch",
    "continue_limit_cycle",
    "continue_from_hopf",
]

#: a branch has reached the static state (the Hopf point) when its fundamental falls below this
#: fraction of the start's; the Hopf point is then located on the linearisation
SHRUNK = 0.05

#: continuation parameters and their units
PARAMETERS = {"mu_d": "-", "speed_rpm": "rev/min", "k_n": "N/m^2", "static_load": "N", "inclination_deg": "deg"}


def with_parameter(system: PinOnDisc, name: str, value: float) -> PinOnDisc:
    """The model with one parameter changed: the friction law's ``dynamic_coefficient`` (mu_d),
    the drive speed, the normal contact stiffness per length, the static load or the pin's
    inclination.

    Parameters
    ----------
    system : PinOnDisc
        The model.
    name : str
        A key of :data:`PARAMETERS`.
    value : float
        The new value (in the unit of :data:`PARAMETERS`).

    Returns
    -------
    PinOnDisc
        The model with the parameter changed.
    """
    check_choice("parameter", name, tuple(PARAMETERS))
    c = system.contact
    disc, pin, load, drive = system.disc, system.pin, system.static_load, system.drive
    if name == "mu_d":
        if not hasattr(c.friction, "dynamic_coefficient"):
            raise ParameterError(
                "parameter", name, f"needs a friction law with a dynamic coefficient, not {c.friction.name!r}"
            )
        c = replace(c, friction=replace(c.friction, dynamic_coefficient=float(value)))
    elif name == "speed_rpm":
        drive = ConstantSpeed(float(value))
    elif name == "k_n":
        c = replace(c, normal_stiffness_per_length=float(value))
    elif name == "static_load":
        load = float(value)
    else:
        c = replace(c, inclination_deg=float(value))
    return PinOnDisc(disc, pin, c, load, drive, system.disc_tangential_coupling)


def parameter_value(system: PinOnDisc, name: str) -> float:
    """The model's value of a continuation parameter.

    Parameters
    ----------
    system : PinOnDisc
        The model.
    name : str
        A key of :data:`PARAMETERS`.

    Returns
    -------
    float
        The value (in the unit of :data:`PARAMETERS`).
    """
    check_choice("parameter", name, tuple(PARAMETERS))
    return float(
        {
            "mu_d": lambda: system.contact.friction.dynamic_coefficient,
            "speed_rpm": lambda: system.drive.speed(0.0) * 60 / (2 * np.pi),
            "k_n": lambda: system.contact.normal_stiffness_per_length,
            "static_load": lambda: system.static_load,
            "inclination_deg": lambda: system.contact.inclination_deg,
        }[name]()
    )


@dataclass(frozen=True)
class BranchSolution:
    """One point of a branch."""

    parameter: float
    frequency_hz: float
    amplitude: float  # fundamental amplitude of the disc's out-of-plane velocity at the contact [m/s]
    stable: bool
    max_multiplier: float  # largest |Floquet multiplier| but the trivial one
    flag: str  # '' periodic; 'neimark_sacker', 'period_doubling', 'fold_or_branch' (a multiplier leaving)
    tangent_dp: float
    det_sign: float
    residual: float

    def as_dict(self) -> dict:
        return {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class Branch:
    """A continued branch with its special points (parameter values)."""

    parameter: str
    points: tuple[BranchSolution, ...]
    folds: tuple[float, ...]
    branch_points: tuple[float, ...]
    stability_changes: tuple[float, ...]
    hopf: float | None  # the static state's stability boundary where the branch shrinks onto it
    hopf_frequency_hz: float | None
    notes: tuple[str, ...]
    harmonics: int
    wall_time_s: float
    floquet_time_s: float = 0.0  # of wall_time_s, spent on the points' amplitudes and Floquet multipliers
    samples: int = 0  # AFT samples a period


def _builder(system: PinOnDisc, name: str):
    """p -> CondensedContact; friction parameters keep the receptance and change the force law."""
    if name == "mu_d":
        base = CondensedContact(system)
        friction = with_parameter(system, name, parameter_value(system, name)).contact.friction
        return lambda p: base.with_friction(replace(friction, dynamic_coefficient=float(p)))
    if name == "speed_rpm":  # the structural matrices at the speed; disc and pin kept
        base = CondensedContact(system)
        return lambda p: base.at_speed(ConstantSpeed(float(p)).speed(0.0))
    return lambda p: CondensedContact(with_parameter(system, name, p), direct=True)


def _classify(mult: np.ndarray) -> str:
    """The way the leading multiplier leaves the unit circle ('' inside)."""
    if mult.size == 0 or abs(mult[0]) <= 1.0 + FLOQUET_TOL:
        return ""
    m = mult[0]
    if abs(m.imag) > 1e-6 * abs(m):
        return "neimark_sacker"
    return "period_doubling" if m.real < 0 else "fold_or_branch"


def _point(build, pt: BranchPoint, layout, samples: int) -> BranchSolution:
    cc = build(pt.p)
    sol = PeriodicSolution(layout, pt.x, pt.omega, pt.p, pt.residual)
    V, _ = disc_velocity(cc, sol)
    mult, _ = floquet_multipliers(cc, sol, samples)
    top = float(np.abs(mult[0])) if mult.size else 0.0
    return BranchSolution(
        pt.p,
        pt.omega / 2 / np.pi,
        2 * float(abs(V[1])),
        top <= 1.0 + FLOQUET_TOL,
        top,
        _classify(mult),
        pt.tangent_dp,
        pt.det_sign,
        pt.residual,
    )


def continue_limit_cycle(
    system: PinOnDisc,
    start: PeriodicSolution,
    name: str,
    bounds: tuple[float, float],
    options: LimitCycleOptions = LimitCycleOptions(),
    floquet_samples: int = 256,
) -> Branch:
    """The branch through ``start`` (a solution at the model's parameters) in parameter ``name``
    within ``bounds``, both ways (module notes), at ``options.branch_samples_per_harmonic``
    samples a harmonic.

    Parameters
    ----------
    system : PinOnDisc
        The model.
    start : PeriodicSolution
        A periodic solution at the model's parameters (its harmonics are the branch's).
    name : str
        A key of :data:`PARAMETERS`.
    bounds : tuple of float
        The parameter's range (must contain the model's value).
    options : LimitCycleOptions
        Samples and the continuation's step control.
    floquet_samples : int
        Intervals of the monodromy product per point.

    Returns
    -------
    Branch
        The points in parameter order along the branch and its special points.
    """
    t_start = time.perf_counter()
    p0 = parameter_value(system, name)
    lo, hi = sorted(float(b) for b in bounds)
    if not lo <= p0 <= hi:
        raise ParameterError(f"{name} bounds", [lo, hi], f"must contain the model's value {p0:g}")
    build = _builder(system, name)
    cc0 = build(p0)
    H = start.layout.harmonics
    lay = start.layout.resized(H, max(start.layout.samples, samples_for(H, options.branch_samples_per_harmonic)))
    prob = problem_for(build, lay, length_scale(cc0), start.omega, max(abs(p0), 1e-12))
    x, w, res, _ = newton(
        start.layout.convert(start.x, lay),
        start.omega,
        lay,
        cc0.receptance,
        cc0.law,
        prob.scale,
        tol=options.continuation.tol,
    )
    u0 = prob.pack(x, w, p0)
    amp0 = float(np.max(np.abs(lay.to_complex(x)[1])))
    shrunk = lambda u: float(np.max(np.abs(lay.to_complex(prob.unpack(u)[0])[1]))) < SHRUNK * amp0  # noqa: E731
    sides = _both_sides(prob, u0, (lo, hi), options, shrunk)
    here = BranchPoint(x, w, p0, 0.0, 0.0, 0, res)
    # the lower side was followed against the upper side's orientation: its tangent and the
    # determinant's sign (the tangent is its last row) flip
    down = [replace(q, tangent_dp=-q.tangent_dp, det_sign=-q.det_sign) for q in sides[0][::-1]]
    pts = down + [here] + sides[1]
    t_floquet = time.perf_counter()
    sols = [_point(build, pt, lay, floquet_samples) for pt in pts]
    t_floquet = time.perf_counter() - t_floquet
    hopf, f_hopf = _hopf_at_end(build, sides, lay, start.omega, shrunk, prob)
    return Branch(
        name,
        tuple(sols),
        _sign_changes(sols, "tangent_dp"),
        _branch_points(sols),
        _stability_changes(sols),
        hopf,
        f_hopf,
        _notes(build, sols, p0),
        lay.harmonics,
        time.perf_counter() - t_start,
        t_floquet,
        lay.samples,
    )


def continue_from_hopf(
    system: PinOnDisc,
    name: str,
    bounds: tuple[float, float],
    omega: float,
    options: LimitCycleOptions = LimitCycleOptions(),
    harmonics: int = 1,
    floquet_samples: int = 256,
) -> Branch:
    """The branch that leaves the static state at the Hopf point of the mode at ~``omega`` in
    parameter ``name`` (bracketed by ``bounds``), continued with ``harmonics`` until the parameter
    leaves the bounds (the one-harmonic default follows the branch through the folds near the
    Hopf point, where the motion is close to harmonic; docs/limit_cycle.md).

    Parameters
    ----------
    system : PinOnDisc
        The model.
    name : str
        A key of :data:`PARAMETERS`.
    bounds : tuple of float
        Bracket of the Hopf point and the branch's range.
    omega : float
        Angular frequency of the mode [rad/s].
    options : LimitCycleOptions
        Samples and the continuation's step control.
    harmonics : int
        Harmonics of the branch.
    floquet_samples : int
        Intervals of the monodromy product per point.

    Returns
    -------
    Branch
        The points from the Hopf point on and the special points.
    """
    t_start = time.perf_counter()
    lo, hi = sorted(float(b) for b in bounds)
    build = _builder(system, name)
    hopf = find_hopf(build, lo, hi, omega)
    cc = build(hopf.parameter)
    c = int(np.argmax(np.abs(hopf.shape)))
    lay = HBLayout(
        cc.m, harmonics, max(samples_for(harmonics, options.samples_per_harmonic), options.homotopy_samples), c
    )
    prob = problem_for(build, lay, length_scale(cc), hopf.omega, max(abs(hopf.parameter), 1e-12))
    x0, d = start_direction(hopf, lay)
    u0 = prob.pack(x0, hopf.omega, hopf.parameter)
    t0 = np.r_[d[prob.free] / np.linalg.norm(d[prob.free]), 0.0, 0.0]
    pts = continue_branch(prob, u0, t0, (lo, hi), options.continuation, stop=_ReturnGuard(prob))
    t_floquet = time.perf_counter()
    sols = [_point(build, pt, lay, floquet_samples) for pt in pts]
    t_floquet = time.perf_counter() - t_floquet
    return Branch(
        name,
        tuple(sols),
        _sign_changes(sols, "tangent_dp"),
        _branch_points(sols),
        _stability_changes(sols),
        hopf.parameter,
        hopf.omega / 2 / np.pi,
        _notes(build, sols, parameter_value(system, name)),
        harmonics,
        time.perf_counter() - t_start,
        t_floquet,
        lay.samples,
    )


def _both_sides(prob, u0, bounds, options, stop) -> list:
    """The branch from the solution u0 with the parameter falling and rising: [down, up]."""
    _, J = prob.residual(u0)
    sides = []
    for sign in (-1.0, 1.0):
        e = np.zeros(u0.size)
        e[-1] = 1.0
        t0 = np.linalg.solve(np.vstack([J, sign * e]), e)  # the tangent with dp = sign
        sides.append(continue_branch(prob, u0, t0, bounds, options.continuation, stop=stop))
    return sides


class _ReturnGuard:
    """Stop a branch from a Hopf point when it comes back to the static state (its fundamental
    below a tenth of the largest reached after having grown tenfold): a closed loop."""

    def __init__(self, prob):
        self.prob, self.first, self.top = prob, None, 0.0

    def __call__(self, u) -> bool:
        a = float(np.max(np.abs(self.prob.layout.to_complex(self.prob.unpack(u)[0])[1])))
        self.first = a if self.first is None else self.first
        self.top = max(self.top, a)
        return self.top > 10 * self.first and a < 0.1 * self.top


def _hopf_at_end(build, sides, lay, omega, shrunk, prob):
    """The Hopf point (by the static state's linearisation) bracketed by the last two points of a
    side whose orbit shrank onto the static state, or (None, None)."""
    for side in sides:
        if len(side) >= 2 and shrunk(prob.pack(side[-1].x, side[-1].omega, side[-1].p)):
            a, b = side[-2].p, side[-1].p
            span = max(abs(b - a), 1e-9 * max(abs(a), 1.0))
            for k in range(1, 40):
                lo, hi = min(a, b) - k * span, max(a, b) + k * span
                try:
                    h = find_hopf(build, lo, hi, side[-1].omega)
                    return h.parameter, h.omega / 2 / np.pi
                except NumericalError:  # no sign change yet: widen the bracket
                    continue
    return None, None


def _sign_changes(sols, key) -> tuple[float, ...]:
    out = []
    for a, b in zip(sols[:-1], sols[1:]):
        va, vb = getattr(a, key), getattr(b, key)
        if va * vb < 0:
            out.append(0.5 * (a.parameter + b.parameter))
    return tuple(out)


def _branch_points(sols) -> tuple[float, ...]:
    """Sign changes of det [dR/du; t^T] between neighbours (the start point carries none)."""
    out = []
    prev = None
    for s in sols:
        if s.det_sign == 0.0:
            continue
        if prev is not None and s.det_sign != prev.det_sign:
            out.append(0.5 * (prev.parameter + s.parameter))
        prev = s
    return tuple(out)


def _stability_changes(sols) -> tuple[float, ...]:
    return tuple(0.5 * (a.parameter + b.parameter) for a, b in zip(sols[:-1], sols[1:]) if a.stable != b.stable)


def _notes(build, sols, p0) -> tuple[str, ...]:
    """Where the motion is not periodic (module notes)."""
    notes = []
    cc = build(p0)
    n_unstable = least_stable_mode(cc, static_state(cc))[2]
    if n_unstable > 1:
        notes.append(f"{n_unstable} unstable modes of the static state at {p0:g}: the motion may be quasi-periodic")
    seen = set()
    for s in sols:
        if s.flag and s.flag not in seen:
            seen.add(s.flag)
            notes.append(
                f"first {s.flag} at {s.parameter:.6g} (|multiplier| {s.max_multiplier:.4f}): the motion "
                "near there is not periodic"
            )
    return tuple(notes)
