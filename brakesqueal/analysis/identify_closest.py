"""The closest point of two iso-frequency curves that do not intersect (thesis Sec. 7.3,
Fig. 7.10), by a stated rule with bracketed 1-D roots only.

Where f_a(k_n, k_t) = f_a* and f_b(k_n, k_t) = f_b* have no common point, a least-squares
"closest point" of the two relative residuals lies where the Jacobian of the map
(ln k_n, ln k_t) -> (ln f_a, ln f_b) is singular (J^T r = 0 with r != 0): on a fold, where
both frequencies depend on the same combination of ln k_n and ln k_t. There the
optimiser's end point is set by round-off. The rule used instead:

1. the second named mode (default (3,0)c, the squeal-relevant one, thesis Sec. 7.3) is met
   exactly: for a given ln k_t, ln k_n(k_t) is the root of f_b / f_b* - 1 (Brent's method
   over the whole k_n search range);
2. along that curve, the point with the smallest |f_a - f_a*|: a curve end (a k_t bound,
   or where the curve leaves the k_n range: Brent on the k_n bound's residual), a jump of
   f_a across a mode-identity switch line (Brent on the sign change of f_a - f_a*; the
   side with the smaller misfit, 2e-13 in ln k_t from the switch) or a
   stationary point of f_a along the curve, i.e. a root of the Jacobian determinant
       D = (d ln f_a / d ln k_n)(d ln f_b / d ln k_t) - (d ln f_a / d ln k_t)(d ln f_b / d ln k_n)
   (the two iso-curves are tangent), with the derivatives from the eigenvalue
   sensitivities (:meth:`~.identify_model.ContactEigenproblem.log_sensitivities`), bracketed
   by its sign changes on the grid's k_t axis and refined by Brent's method.

Ties (|misfit| equal to 1e-12 relative) go to the lowest k_t.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import optimize

__all__ = ["closest_meeting_second"]

_MET = 1e-9  # relative residual below which the second mode counts as met
_XTOL = 1e-13  # [ln k] Brent's absolute tolerance: 1e-13 relative in k (round-off is ~1e-16)


def _second_met(ra, rb, jac, lo, hi, axis, xtol):
    """Generic rule of the module docstring in coordinates (x0, x1): ``rb(x0, x1)`` relative
    residual of the second mode (met), ``ra`` signed misfit of the first, ``jac(x0, x1)``
    the 2 x 2 Jacobian of (first, second) (any row scaling), brackets on ``axis`` (x1)."""

    def brent(fun, a, b):
        return optimize.brentq(fun, a, b, xtol=xtol, rtol=4 * np.finfo(float).eps, maxiter=200)

    def x0_of(x1):
        a, b = rb(lo[0], x1), rb(hi[0], x1)
        if a * b > 0:
            return None
        if a == 0.0 or b == 0.0:
            return lo[0] if a == 0.0 else hi[0]
        x0 = brent(lambda u: rb(u, x1), lo[0], hi[0])
        return x0 if abs(rb(x0, x1)) <= _MET else None  # else a jump (mode switch) straddles the target

    def det(x1):
        x0 = x0_of(x1)
        if x0 is None:  # the curve left the x0 range between two nodes on it: no stationary point used
            return math.nan
        J = jac(x0, x1)
        return J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]

    nodes = [x0_of(t) for t in axis]
    cands = [np.array([u, t]) for u, t in ((nodes[0], axis[0]), (nodes[-1], axis[-1])) if u is not None]
    for i in range(axis.size - 1):
        a, b, ta, tb = nodes[i], nodes[i + 1], axis[i], axis[i + 1]
        if (a is None) != (b is None):  # the curve leaves the x0 range between the two nodes
            for edge in (lo[0], hi[0]):
                if rb(edge, ta) * rb(edge, tb) < 0:
                    cands.append(np.array([edge, brent(lambda t, e=edge: rb(e, t), ta, tb)]))
            continue
        if a is None:
            continue
        if ra(a, ta) * ra(b, tb) < 0:  # a jump of the first mode's selection (an intersection would be a root)
            try:
                t0 = brent(lambda t: ra(x0_of(t), t), ta, tb)
            except (ValueError, TypeError):
                t0 = None
            for t in () if t0 is None else (max(t0 - 2 * xtol, ta), min(t0 + 2 * xtol, tb)):
                u = x0_of(t)
                if u is not None:
                    cands.append(np.array([u, t]))
        if det(ta) * det(tb) < 0:
            try:
                t0 = brent(det, ta, tb)
            except ValueError:  # nan inside the bracket
                continue
            cands.append(np.array([x0_of(t0), t0]))
    if not cands:
        return None
    scored = sorted(cands, key=lambda x: x[1])
    best = min(abs(ra(*x)) for x in scored)
    return next(x for x in scored if abs(ra(*x)) <= best * (1 + 1e-12) + 1e-300)


def closest_meeting_second(prob, targets, lo, hi, ukt):
    """(ln k_n, ln k_t) of the rule of the module docstring, or None where the second
    mode's iso-curve does not cross the search box.

    Parameters
    ----------
    prob : ContactEigenproblem
        The model (:mod:`.identify_model`).
    targets : array of 2 floats
        Target frequencies [Hz] of the two named modes.
    lo, hi : arrays of 2 floats
        Search box in (ln k_n, ln k_t).
    ukt : 1-D array
        ln k_t values (the grid's axis) on which sign changes bracket the roots.

    Returns
    -------
    numpy.ndarray or None
    """

    def rb(un, ut):
        return prob.frequencies(math.exp(un), math.exp(ut))[1] / targets[1] - 1.0

    def ra(un, ut):
        return prob.frequencies(math.exp(un), math.exp(ut))[0] - targets[0]

    def jac(un, ut):
        _, dn, dt = prob.log_sensitivities(math.exp(un), math.exp(ut))
        return np.array([[dn[0], dt[0]], [dn[1], dt[1]]])

    axis = np.unique(np.clip(np.concatenate([[lo[1]], ukt, [hi[1]]]), lo[1], hi[1]))
    return _second_met(ra, rb, jac, lo, hi, axis, _XTOL)
