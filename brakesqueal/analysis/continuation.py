"""Pseudo-arclength continuation of harmonic-balance solutions in one parameter.

Unknowns u = [x_free / L, omega / omega_ref, p / p_ref] (x_free: the Fourier vector without
the phase-fixed entry Im Y_1[c]; L the length scale of y). Predictor: the unit tangent t
(null vector of the extended Jacobian [dR/du], oriented along the previous one); corrector:
Newton on R(u) = 0 and t . (u - u_pred) = 0 (Keller's pseudo-arclength condition), as chord
iterations on the factorised extended Jacobian of the previous point (refreshed where they
contract slowly). The step grows when the corrector needs few iterations and halves when it
fails; where it collapses, larger steps (:data:`JUMP_STEPS`) with a damped Newton are tried
before the branch ends. dR/dp by a forward difference (one residual a Jacobian). Folds in p are where the tangent's
p-component changes sign; the sign of det [dR/du; t^T] changing without a fold marks a
branch point.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy import linalg

from ..errors import NumericalError, ParameterError, check_count, check_positive
from .harmonic_balance import HBLayout, residual_and_jacobian

__all__ = [
    "ContinuationOptions",
    "HBProblem",
    "BranchPoint",
    "continue_branch",
    "CHORD_CONTRACTION",
    "JUMP_STEPS",
    "PARAMETER_STEP",
    "CHORD_GIVE_UP",
]

#: the corrector's factorised Jacobian is refreshed where an iteration reduces the residual by
#: less than this factor (a chord iteration contracts by ~0.01-0.1 from a good predictor)
CHORD_CONTRACTION = 0.3

#: where the step has fallen below the smallest, these multiples of the first step are tried
#: from the last point, with the damped corrector, before the branch ends (to step over a point
#: where the extended Jacobian is nearly singular or the sampled residual nearly non-smooth)
JUMP_STEPS = (0.25, 1.0)

#: relative step of the forward difference dR/dp (about the square root of the round-off)
PARAMETER_STEP = 1e-7

#: the chord corrector gives up at this many Newton steps (on a fresh Jacobian) that increase the
#: residual (the speed branch of docs/limit_cycle.md: a quarter fewer Jacobians for the same points)
CHORD_GIVE_UP = 2


@dataclass(frozen=True)
class ContinuationOptions:
    """Step control of :func:`continue_branch` (scaled arc length, module notes)."""

    step: float = 0.02
    min_step: float = 1e-5
    max_step: float = 0.2
    max_points: int = 200
    tol: float = 1e-8  # corrector: residual norm / L
    max_iter: int = 10
    target_iter: int = 6  # fewer (chord) iterations grow the step by 1.5

    def __post_init__(self):
        for k in ("step", "min_step", "max_step", "tol"):
            check_positive(f"continuation.{k}", getattr(self, k))
        check_count("continuation.max_points", self.max_points, 1, 100000)
        check_count("continuation.max_iter", self.max_iter, 1, 1000)


@dataclass(eq=False)
class HBProblem:
    """A harmonic-balance problem in parameter p: ``build(p)`` -> (receptance, force law)."""

    layout: HBLayout
    build: Callable
    scale: float  # L [units of y]
    omega_ref: float
    p_ref: float
    _cache: dict = field(default_factory=dict)

    def model(self, p: float):
        if p not in self._cache:
            if len(self._cache) > 4:
                self._cache.pop(next(iter(self._cache)))
            self._cache[p] = self.build(p)
        return self._cache[p]

    @property
    def free(self) -> np.ndarray:
        f = np.ones(self.layout.size, bool)
        f[self.layout.phase_index] = False
        return f

    def unpack(self, u: np.ndarray):
        """u -> (x, omega, p)."""
        x = np.zeros(self.layout.size)
        x[self.free] = u[:-2] * self.scale
        return x, u[-2] * self.omega_ref, u[-1] * self.p_ref

    def pack(self, x, omega, p) -> np.ndarray:
        return np.concatenate([x[self.free] / self.scale, [omega / self.omega_ref, p / self.p_ref]])

    def residual(self, u: np.ndarray, jacobian: bool = True):
        """(R / L, dR/du / L) at u; dR/dp by a forward difference (step :data:`PARAMETER_STEP`
        p_ref: one residual a Jacobian; its error, ~1e-7 relative, changes the corrector's rate,
        not the solution)."""
        x, w, p = self.unpack(u)
        rec, law = self.model(p)
        if not jacobian:
            return residual_and_jacobian(x, w, self.layout, rec, law, False) / self.scale
        R, Jx, Rw = residual_and_jacobian(x, w, self.layout, rec, law)
        h = PARAMETER_STEP * self.p_ref
        Rh = residual_and_jacobian(x, w, self.layout, *self.model(p + h), False)
        return _scaled(R, Jx[:, self.free], Rw, (Rh - R) / h, self)


def _scaled(R, Jf, Rw, Rp, prob: HBProblem):
    """(R / L, [dR/dx_free, dR/domega omega_ref / L, dR/dp p_ref / L]) (x_free measured in L)."""
    L = prob.scale
    return R / L, np.column_stack([Jf, Rw * prob.omega_ref / L, Rp * prob.p_ref / L])


@dataclass(frozen=True)
class BranchPoint:
    """One converged periodic solution of a branch."""

    x: np.ndarray
    omega: float
    p: float
    tangent_dp: float  # p-component of the unit tangent (sign change: fold)
    det_sign: float  # sign of det [dR/du; t^T]
    iterations: int
    residual: float


def _tangent(J: np.ndarray, t_prev: np.ndarray) -> tuple[np.ndarray, float]:
    """(unit null vector t of J (n x n+1) oriented along t_prev, sign of det [J; t]) from one LU
    of [J; t_prev]: det [J; v] is linear in v and zero on J's row space, so it is c (v . t) and
    has the same sign for t_prev as for t (t . t_prev > 0)."""
    lu, piv = linalg.lu_factor(np.vstack([J, t_prev]))
    t = linalg.lu_solve((lu, piv), np.r_[np.zeros(J.shape[0]), 1.0])
    swaps = int(np.sum(piv != np.arange(piv.size)))
    sign = float(np.prod(np.sign(np.diag(lu)))) * (-1.0) ** swaps
    return t / np.linalg.norm(t), sign


def _chord(prob: HBProblem, u_pred: np.ndarray, t: np.ndarray, opt: ContinuationOptions, J0: np.ndarray | None = None):
    """Chord Newton on [R(u); t . (u - u_pred)] = 0: the extended Jacobian (``J0``, the previous
    point's, else at u_pred) factorised once and refreshed at the iterate where the residual
    falls by less than :data:`CHORD_CONTRACTION`; (u, iterations, residual, dR/du at u) or None.
    It gives up where a second step on a fresh Jacobian (a Newton step) increases the residual:
    the predictor is outside Newton's basin, and a shorter step is cheaper than more iterations."""
    u = u_pred.copy()
    R, J = (prob.residual(u, False), J0) if J0 is not None else prob.residual(u)
    lu = linalg.lu_factor(np.vstack([J, t]))
    prev, fresh, worse = np.inf, J0 is None, 0
    for it in range(opt.max_iter + 1):
        res = float(np.linalg.norm(R))
        worse += fresh and res > prev
        if not np.isfinite(res) or it == opt.max_iter and res >= opt.tol or worse >= CHORD_GIVE_UP:
            return None
        if res < opt.tol and it > 0:
            R, J = prob.residual(u)
            return u, it, float(np.linalg.norm(R)), J
        fresh = res > CHORD_CONTRACTION * prev
        if fresh:
            R, J = prob.residual(u)
            lu = linalg.lu_factor(np.vstack([J, t]))
        du = linalg.lu_solve(lu, -np.r_[R, t @ (u - u_pred)])
        u, prev = u + du, res
        R = prob.residual(u, False)
    return None


def _damped(prob: HBProblem, u_pred: np.ndarray, t: np.ndarray, opt: ContinuationOptions):
    """Newton with backtracking (residuals only on the trial steps) on the same system, 2
    ``max_iter`` iterations at most: the fallback where the chord iterations cycle (a node's slip
    crossing the steep part of the friction law makes the sampled residual nearly non-smooth)."""
    u = u_pred.copy()
    R, J = prob.residual(u)
    F = np.r_[R, 0.0]
    for it in range(1, 2 * opt.max_iter + 1):
        du = np.linalg.solve(np.vstack([J, t]), -F)
        step, res = 1.0, float(np.linalg.norm(F))
        for _ in range(12):
            ut = u + step * du
            Ft = np.r_[prob.residual(ut, False), t @ (ut - u_pred)]
            if np.linalg.norm(Ft) < (1.0 - 0.25 * step) * res:
                break
            step *= 0.5
        u = ut
        R, J = prob.residual(u)
        F = np.r_[R, t @ (u - u_pred)]
        if np.linalg.norm(F) < opt.tol:
            return u, it, float(np.linalg.norm(R)), J
    return None


def _correct(
    prob: HBProblem,
    u_pred: np.ndarray,
    t: np.ndarray,
    opt: ContinuationOptions,
    J0: np.ndarray | None = None,
    damped: bool = False,
):
    """The corrector: :func:`_chord`, else (with ``damped``) :func:`_damped`; None where it fails."""
    tries = [lambda: _chord(prob, u_pred, t, opt, J0)] + ([lambda: _damped(prob, u_pred, t, opt)] if damped else [])
    for attempt in tries:
        try:
            out = attempt()
        except (NumericalError, ParameterError, linalg.LinAlgError, ValueError):
            out = None  # diverged, singular, or the parameter left the model's range
        if out is not None:
            return out
    return None


def continue_branch(
    prob: HBProblem,
    u0: np.ndarray,
    t0: np.ndarray,
    p_bounds: tuple[float, float],
    options: ContinuationOptions = ContinuationOptions(),
    stop: Callable[[np.ndarray], bool] | None = None,
) -> list[BranchPoint]:
    """Follow the branch from u0 by pseudo-arclength steps (module notes).

    Parameters
    ----------
    prob : HBProblem
        The problem in its parameter p.
    u0 : ndarray
        Start: a solution, or the bifurcation point the branch leaves (scaled unknowns).
    t0 : ndarray
        Direction of the first step (normalised here).
    p_bounds : tuple of float
        The branch ends where p leaves this interval (the first point outside is kept).
    options : ContinuationOptions
        Step control.
    stop : callable, optional
        ``stop(u)`` -> True ends the branch after the point u.

    Returns
    -------
    list of BranchPoint
        The converged points in order (u0 itself not included).
    """
    lo, hi = sorted(p_bounds)
    t, u, ds = t0 / np.linalg.norm(t0), u0.copy(), options.step
    points: list[BranchPoint] = []
    first, J, jumps, jumping = True, None, [], False
    while len(points) < options.max_points:
        out = _correct(prob, u + ds * t, t, options, J, damped=jumping)
        if (
            out is None
            or np.linalg.norm(out[0] - u - ds * t) > ds
            or (first and np.linalg.norm(out[0] - u0) < 0.1 * ds)
        ):  # a jump to another branch
            ds *= 0.5
            if ds < options.min_step and jumps:  # past a singular or nearly non-smooth point
                ds, jumping = jumps.pop(0), True
            elif ds < options.min_step:
                break
            continue
        u_new, it, res, J_new = out
        t_new, sign = _tangent(J_new, t)
        x, w, p = prob.unpack(u_new)
        points.append(BranchPoint(x, w, p, float(t_new[-1]), sign, it, res))
        u, t, first, J = u_new, t_new, False, J_new
        jumps, jumping = [f * options.step for f in JUMP_STEPS], False
        if not lo <= p <= hi or (stop is not None and stop(u)):
            break
        if it <= options.target_iter:
            ds = min(1.5 * ds, options.max_step)
    return points
