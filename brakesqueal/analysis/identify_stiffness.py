"""Contact stiffness (k_n, k_t) from the two measured natural frequencies of one static load
(thesis Sec. 7.3, step 3 of :mod:`brakesqueal.analysis.identify`): the intersection of the
iso-frequency curves f_(2,0)c(k_n, k_t) = f20 and f_(3,0)c(k_n, k_t) = f30 (Fig. 7.10),
found by root finding in (ln k_n, ln k_t) from grid-based starts; when the curves do not
intersect, the closest point by the rule of :mod:`brakesqueal.analysis.identify_closest`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize

from ..errors import ParameterError, check_positive
from .identify_closest import closest_meeting_second
from .identify_model import DEFAULT_MODES, FrequencyGrid, _axis, iso_frequency_grid

__all__ = ["StiffnessIdentification", "identify_stiffness"]


@dataclass(frozen=True)
class StiffnessIdentification:
    """Result of :func:`identify_stiffness`. ``intersects`` is True iff both model
    frequencies equal the targets to ``rtol`` at the returned point; otherwise the point
    is the closest one by ``closest_rule`` ("second_met": :mod:`.identify_closest`;
    "least_squares" where the second mode's iso-curve misses the box) and ``message``
    says why. ``solutions``: all distinct intersections found, (k_n, k_t) each."""

    normal_stiffness_per_length: float
    tangential_stiffness_per_length: float
    intersects: bool
    modes: tuple
    targets_hz: tuple
    frequencies_hz: tuple
    residuals_hz: tuple  # model - target
    shares: tuple
    at_search_bound: bool
    at_mode_switch: bool
    solutions: tuple
    search_range: dict
    message: str
    grid: FrequencyGrid = field(repr=False, compare=False)
    closest_rule: str = "intersection"  # or "second_met", "least_squares" (module identify_closest)

    @property
    def status(self) -> str:
        return "intersection" if self.intersects else "no_intersection"

    @property
    def kn(self) -> float:
        return self.normal_stiffness_per_length

    @property
    def kt(self) -> float:
        return self.tangential_stiffness_per_length

    @property
    def max_residual_hz(self) -> float:
        return float(max(abs(r) for r in self.residuals_hz))

    def as_dict(self) -> dict:
        return {
            "status": self.status,
            "normal_stiffness_per_length": self.kn,
            "tangential_stiffness_per_length": self.kt,
            "modes": list(self.modes),
            "targets_hz": list(self.targets_hz),
            "frequencies_hz": list(self.frequencies_hz),
            "residuals_hz": list(self.residuals_hz),
            "shares": list(self.shares),
            "at_search_bound": self.at_search_bound,
            "at_mode_switch": self.at_mode_switch,
            "solutions": [list(s) for s in self.solutions],
            "search_range": self.search_range,
            "closest_rule": self.closest_rule,
            "message": self.message,
        }


def _log_grid(rng, points, name):
    if not (isinstance(rng, (tuple, list)) and len(rng) == 2):
        raise ParameterError(name, rng, "must be a pair (low, high) [N/m^2]")
    lo, hi = (check_positive(f"{name}[{i}]", v) for i, v in enumerate(rng))
    if not hi > lo:
        raise ParameterError(name, rng, "needs low < high")
    return np.geomspace(lo, hi, int(points))


def _grid_for(system, modes, grid, kn_range, kt_range, points, inclination_deg, location):
    if grid is not None:
        if not isinstance(grid, FrequencyGrid):
            raise ParameterError("grid", type(grid).__name__, "must be a FrequencyGrid (iso_frequency_grid)")
        if tuple(grid.modes) != tuple(modes):
            raise ParameterError("grid.modes", grid.modes, f"must be {tuple(modes)}")
        _axis("grid.kn", grid.kn, positive=True)
        _axis("grid.kt", grid.kt, positive=True)
        if grid.kn.size < 2 or grid.kt.size < 2:
            raise ParameterError("grid", (grid.kn.size, grid.kt.size), "needs >= 2 values per axis")
        return grid
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 3:
        raise ParameterError("points", points, "must be an integer >= 3 (grid values per axis)")
    return iso_frequency_grid(
        system,
        _log_grid(kn_range, points, "kn_range"),
        _log_grid(kt_range, points, "kt_range"),
        modes,
        inclination_deg=inclination_deg,
        location=location,
    )


def _starts(R, ukn, ukt, max_starts):
    """Start points (ln k_n, ln k_t): centres of the grid cells where both residual
    components change sign over the corners, best first, and the best grid node."""
    r0, r1 = R
    c0 = np.stack([r0[:-1, :-1], r0[1:, :-1], r0[:-1, 1:], r0[1:, 1:]])
    c1 = np.stack([r1[:-1, :-1], r1[1:, :-1], r1[:-1, 1:], r1[1:, 1:]])
    cand = (c0.min(0) <= 0) & (c0.max(0) >= 0) & (c1.min(0) <= 0) & (c1.max(0) >= 0)
    score = np.abs(c0).mean(0) + np.abs(c1).mean(0)
    ia, ib = np.nonzero(cand)
    order = np.argsort(score[ia, ib])[:max_starts]
    starts = [
        np.array([0.5 * (ukn[a] + ukn[a + 1]), 0.5 * (ukt[b] + ukt[b + 1])]) for a, b in zip(ia[order], ib[order])
    ]
    best = np.unravel_index(np.argmin(np.maximum(np.abs(r0), np.abs(r1))), r0.shape)
    starts.append(np.array([ukn[best[0]], ukt[best[1]]]))
    return starts, int(cand.sum())


def identify_stiffness(
    system,
    f20: float,
    f30: float,
    *,
    modes=DEFAULT_MODES,
    grid: FrequencyGrid | None = None,
    kn_range=(1e8, 1e11),
    kt_range=(1e6, 1e10),
    points: int = 49,
    prefer=None,
    rtol: float = 1e-9,
    max_starts: int = 12,
    inclination_deg=None,
    location=None,
) -> StiffnessIdentification:
    """(k_n, k_t) [N/m^2] at which the model's frequencies of the two named modes equal
    ``f20`` and ``f30`` [Hz] (the intersection of the iso-frequency curves, Fig. 7.10).

    Search box: ``grid`` (a :func:`iso_frequency_grid` with positive axes, reused e.g.
    for all loads; its model is then the one used) or ``points`` log-spaced values per
    axis over ``kn_range`` x ``kt_range``. Starts: the centres of the grid cells where both relative residuals
    f / f_target - 1 change sign (up to ``max_starts``, best first), the best grid
    node and ``prefer`` (k_n, k_t) if given; from each, bounded least squares in
    (ln k_n, ln k_t) (scipy ``least_squares``, 'trf'). A point is an intersection if both
    |relative residuals| <= ``rtol``. If several distinct intersections are found, the
    one nearest ``prefer`` (in log space) is returned, else the one whose modes are the
    most clearly dominated (largest smaller share); all are in ``solutions``. With no
    intersection the closest point (:mod:`.identify_closest`) is returned with ``intersects = False``, its
    residuals, whether it lies on the search-box boundary (the curves may meet outside)
    or on a mode-identity switch (the level lies in a frequency jump), and a message.

    Parameters
    ----------
    system : PinOnDisc, AffineContactModel or ContactEigenproblem
        The model (a ContactEigenproblem is reused if it fits ``modes`` and the contact).
    f20, f30 : float
        Target frequencies of the two modes [Hz], > 0 (Table 7.1).
    modes : tuple of str
        The two disc coordinates identified by largest share, e.g. ('(2,0)c', '(3,0)c').
    grid : FrequencyGrid or None
        A precomputed :func:`iso_frequency_grid` (None: one over the ranges).
    kn_range, kt_range : (float, float)
        Search box of k_n, k_t [N/m^2].
    points : int
        Log-spaced grid values per axis.
    prefer : (float, float) or None
        Preferred (k_n, k_t) [N/m^2] among several intersections.
    rtol : float
        Largest |relative residual| of an intersection, > 0.
    max_starts : int
        Most local solutions started from sign-change cells.
    inclination_deg : float or None
        Contact-line inclination alpha [deg] (None: the model's).
    location : str or None
        'corner' or 'neutral_axis' (Fig. 4.22; None: the model's).

    Returns
    -------
    StiffnessIdentification
        k_n, k_t [N/m^2], whether the curves intersect, frequencies and residuals [Hz],
        shares, all solutions and a message.

    Raises
    ------
    ParameterError
        Not two modes, or a target, ``rtol`` or ``prefer`` that is not > 0.
    """
    if len(tuple(modes)) != 2:
        raise ParameterError("modes", modes, "must name exactly two coordinates (two unknowns k_n, k_t)")
    targets = np.array([check_positive("f20", f20, "Hz"), check_positive("f30", f30, "Hz")])
    rtol = check_positive("rtol", rtol)
    g = _grid_for(system, modes, grid, kn_range, kt_range, points, inclination_deg, location)
    pref = None
    if prefer is not None:
        pref = np.log([check_positive("prefer[0]", prefer[0]), check_positive("prefer[1]", prefer[1])])
    x, rule, roots, box, n_cells = _search(g, targets, pref, rtol, max_starts)
    return _result(g, x, rule, targets, roots, pref, box, n_cells)


def _search(g, targets, pref, rtol, max_starts):
    """(x, rule, roots, box, sign-change cells) of :func:`identify_stiffness` on the grid ``g``,
    in u = (ln k_n, ln k_t): local solutions from ``pref`` (if given), the sign-change cells and
    the best grid node, then the point chosen by :func:`_choose`."""
    prob = g.problem
    ukn, ukt = np.log(g.kn), np.log(g.kt)
    lo, hi = np.array([ukn[0], ukt[0]]), np.array([ukn[-1], ukt[-1]])
    R = g.frequency_hz / targets[:, None, None] - 1.0
    starts, n_cells = _starts(R, ukn, ukt, max_starts)
    if pref is not None:
        starts.insert(0, np.clip(pref, lo, hi))

    def fun(u):
        return prob.frequencies(math.exp(u[0]), math.exp(u[1])) / targets - 1.0

    ends, roots = _local_solutions(fun, starts, lo, hi, rtol)
    x, rule = _choose(prob, targets, ends, roots, pref, (lo, hi), ukt)
    return x, rule, roots, (lo, hi), n_cells


def _choose(prob, targets, ends, roots, pref, box, ukt):
    """(x, rule): the returned point in (ln k_n, ln k_t) among the intersections ``roots``
    (nearest ``pref``, else the one whose modes are the most clearly dominated), or, with
    none, the closest point by the stated rule of :mod:`.identify_closest` (``'second_met'``)
    or the best least-squares end (``'least_squares'``)."""
    lo, hi = box

    def shares_at(u):
        return prob.undamped(math.exp(u[0]), math.exp(u[1]))[1]

    if roots:
        if pref is not None:
            return min(roots, key=lambda y: float(np.sum((y - pref) ** 2))), "intersection"
        return max(roots, key=lambda y: float(np.min(shares_at(y)))), "intersection"
    x = closest_meeting_second(prob, targets, lo, hi, ukt)
    if x is not None:
        return x, "second_met"
    return min(ends, key=lambda e: e[1])[0], "least_squares"


def _result(g, x, rule, targets, roots, pref, box, n_cells) -> StiffnessIdentification:
    """The :class:`StiffnessIdentification` at the point ``x`` (ln k_n, ln k_t) chosen by ``rule``."""
    lo, hi = box
    prob = g.problem
    kn, kt = float(math.exp(x[0])), float(math.exp(x[1]))
    f, share, _, _ = prob.undamped(kn, kt)
    res = f - targets
    on_bound = bool(np.any(np.abs(x - lo) < 1e-9) or np.any(np.abs(x - hi) < 1e-9))
    jumps = _frequency_jumps(prob, x)
    switch = bool(np.any(jumps > 1e-4 * targets))
    intersects = bool(roots)
    names = tuple(g.modes)
    rng = {
        "kn": [float(g.kn[0]), float(g.kn[-1])],
        "kt": [float(g.kt[0]), float(g.kt[-1])],
        "grid_points": [int(g.kn.size), int(g.kt.size)],
        "sign_change_cells": n_cells,
    }
    msg = _stiffness_message(g, names, kn, kt, f, targets, res, share, roots, pref, on_bound, switch, jumps, n_cells)
    if rule == "second_met":
        msg += (
            f"; closest point by the stated rule: {names[1]} met exactly, k_t where |{names[0]} misfit| is "
            f"smallest along that iso-curve"
        )
    elif rule == "least_squares":
        msg += f"; the {names[1]} iso-curve does not cross the search box: least-squares closest point"
    return StiffnessIdentification(
        kn,
        kt,
        intersects,
        names,
        tuple(map(float, targets)),
        tuple(map(float, f)),
        tuple(map(float, res)),
        tuple(map(float, share)),
        on_bound,
        switch,
        tuple((float(math.exp(y[0])), float(math.exp(y[1]))) for y in roots),
        rng,
        msg,
        g,
        rule,
    )


def _local_solutions(fun, starts, lo, hi, rtol):
    """(ends, roots): bounded least squares in (ln k_n, ln k_t) from every start, each end
    with its largest |relative residual| (the last start, the best grid node, is kept as
    it is), and the distinct ends with residuals <= rtol."""
    ends = []
    for x0 in starts:
        x0 = np.clip(x0, lo, hi)
        try:
            sol = optimize.least_squares(
                fun, x0, bounds=(lo, hi), method="trf", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=200, diff_step=1e-7
            )
            ends.append((sol.x, np.max(np.abs(sol.fun))))
        except ValueError:  # e.g. x0 exactly on a bound in some scipy versions
            continue
    best_node = starts[-1]
    ends.append((best_node, float(np.max(np.abs(fun(best_node))))))
    roots = []
    for x, r in ends:
        if r <= rtol and not any(np.max(np.abs(x - y)) < 1e-6 for y in roots):
            roots.append(x)
    return ends, roots


def _frequency_jumps(prob, x):
    """Largest change of the two frequencies [Hz] under a 1e-6 relative perturbation of
    k_n or k_t at u = (ln k_n, ln k_t) = x: a jump marks a mode-identity switch."""
    jumps = np.zeros(2)
    for d in (np.array([1e-6, 0.0]), np.array([0.0, 1e-6])):
        fa = prob.frequencies(math.exp(x[0] - d[0]), math.exp(x[1] - d[1]))
        fb = prob.frequencies(math.exp(x[0] + d[0]), math.exp(x[1] + d[1]))
        jumps = np.maximum(jumps, np.abs(fb - fa))
    return jumps


def _stiffness_message(g, names, kn, kt, f, targets, res, share, roots, pref, on_bound, switch, jumps, n_cells):
    """The human-readable outcome of :func:`identify_stiffness`."""
    if roots:
        msg = (
            f"iso-frequency curves intersect at k_n = {kn:.4g}, k_t = {kt:.4g} N/m^2 "
            f"(|residual| <= {np.max(np.abs(res)):.2g} Hz)"
        )
        if len(roots) > 1:
            msg += f"; {len(roots)} distinct intersections found, " + (
                "nearest the preferred point returned"
                if pref is not None
                else "the one with the most clearly dominated modes returned"
            )
        if np.min(share) < 0.5:
            msg += f"; note: share of {names[int(np.argmin(share))]} in its mode only {np.min(share):.2f}"
        if switch:
            msg += f"; note: next to a mode-identity switch (frequency jump {np.max(jumps):.1f} Hz)"
    else:
        parts = [
            f"{m}: model {fm:.2f} Hz vs target {ft:.2f} Hz ({r:+.2f} Hz)"
            for m, fm, ft, r in zip(names, f, targets, res)
        ]
        msg = (
            f"NO INTERSECTION of the iso-frequency curves in k_n [{g.kn[0]:.3g}, {g.kn[-1]:.3g}], "
            f"k_t [{g.kt[0]:.3g}, {g.kt[-1]:.3g}] N/m^2 ({n_cells} grid cells with both residuals "
            f"changing sign); closest point k_n = {kn:.4g}, k_t = {kt:.4g} N/m^2: " + "; ".join(parts)
        )
        if on_bound:
            msg += "; the closest point is on the search-box boundary (the curves may meet outside it)"
        if switch:
            msg += (
                f"; it lies on a mode-identity switch (frequency jump {np.max(jumps):.1f} Hz): the "
                "target is inside the veering gap"
            )
    return msg
