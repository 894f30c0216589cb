"""Contact stiffness and damping from modal tests of the pin-on-disc system at rest
(thesis Sec. 7.3, Table 7.1, Figs. 7.10-7.12).

The thesis' procedure (Sec. 7.3, bullet list) and how it is done here:

1. *Measured data*: :data:`TABLE_7_1`, per static load 9.8 ... 98 N the natural frequency
   and damping of the (2,0) cosine and (3,0) cosine dominated modes of the combined
   system, pin inclined at 8 deg, disc not rotating. Stored in the package data file
   ``brakesqueal/data/table7_1.csv`` (values as printed in the thesis).
2. *Model frequencies over (k_n, k_t)*: :func:`iso_frequency_grid`. The linear model is
   eq. (4.18) with mu = 0 (no sliding: the disc is at rest) and no contact damping,
       M q'' + C0 q' + (K0 + k_n Gw + k_t H) q = 0,  Gw = Wn^T S Wn,  H = Vt^T S Vt
   (:mod:`brakesqueal.analysis.affine`). The frequency is the *undamped* natural
   frequency sqrt(eig(M^-1 K)) / 2 pi. The measured peaks are damped frequencies; with
   zeta < 1 % the difference, 1 - sqrt(1 - zeta^2) < 5e-5 (< 0.1 Hz), is below the
   table's 0.5 Hz resolution.
3. *Intersection of the iso-frequency curves* f_(2,0)c(k_n, k_t) = f20 and
   f_(3,0)c(k_n, k_t) = f30 (Fig. 7.10): :func:`identify_stiffness`, root finding in
   (ln k_n, ln k_t) from grid-based starts.
4. *Damping*: :func:`identify_damping`, (c_n, c_t) such that the damping ratios of the two
   modes (complex eigenvalues of the damped model at the identified k_n, k_t; the pin's
   and disc's modal damping C0 included) equal the measured ones. Table 7.1's
   "structural damping (% critical damping)" is taken as the viscous damping ratio
   zeta = -Re(lambda) / |lambda| (0.353 % -> zeta = 0.00353); were it a loss factor
   eta, zeta would be eta / 2.
5. :func:`identify_table` runs 3 and 4 for every load;
   :func:`brakesqueal.reports.identify_plots.plot_iso_frequency` (Fig. 7.10) and
   :func:`~brakesqueal.reports.identify_plots.plot_identified` (Figs. 7.11-7.12) draw the results.

Which mode is "the (2,0)c mode"
-------------------------------
At each (k_n, k_t) the mode selected for a disc coordinate, e.g. "(2,0)c", is the one in
whose displacement eigenvector x (model coordinates, unit modal masses) that coordinate
has the largest share |x_j|^2 / sum_k |x_k|^2. When a pin mode crosses the disc mode
(e.g. the pin's first y-bending mode, which k_t stiffens from ~420 Hz past the (2,0)
pair), the two veer and exchange their shapes; the selection then switches from one
branch to the other where the two shares are equal. The selected frequency is
continuous except on those switch lines, where it jumps (by up to the veering gap). An
iso-frequency level inside a jump has no exact solution near the switch; the root finder
then stops on the switch line with a non-zero residual and the result says so
(``at_mode_switch``). ``FrequencyGrid.mode_index`` (position of the selected mode in the
frequency-sorted list) shows the switch lines; the selected share (< 0.5 means the mode
is not really "dominated" by that coordinate) is reported everywhere.

Failures are results, not exceptions: when the two curves do not intersect in the
searched range, :func:`identify_stiffness` returns the closest point by the stated rule of
:mod:`.identify_closest` (the second mode met exactly, the smallest first-mode misfit along
its iso-curve), the residuals in Hz and a message; likewise
:func:`identify_damping` when no non-negative (c_n, c_t) matches.

Thesis results for comparison (Sec. 7.3, last paragraph; the per-load values of Figs.
7.11-7.12 are not in the text): :data:`THESIS_RANGES`.

Caveat for the default scenario (``scenarios/fig5_5_tuned.toml``): its Kirchhoff disc has
the (2,0) pair at 1156 Hz, while the thesis' updated FE disc matched the measured (2,0)
mode to 1 %; at the thesis' k_n, k_t the model's (2,0)c mode is at 1214-1237 Hz, not
1343-1439 Hz, so the identification on that model cannot reproduce the thesis' values
(:func:`required_disc_frequencies` quantifies the disc frequencies that would be needed).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize

from ..errors import ParameterError, check_positive
from .identify_closest import closest_meeting_second
from .identify_damping import DampingIdentification, identify_damping, required_disc_frequencies
from .identify_model import (  # noqa: F401
    DEFAULT_MODES,
    THESIS_RANGES,
    ContactEigenproblem,
    FrequencyGrid,
    _axis,
    _problem,
    iso_frequency_grid,
)
from .identify_table import TABLE_7_1, Table71Row, load_table7_1

__all__ = ["Table71Row", "load_table7_1", "TABLE_7_1", "THESIS_RANGES", "DEFAULT_MODES",
           "ContactEigenproblem", "FrequencyGrid", "iso_frequency_grid", "StiffnessIdentification",
           "identify_stiffness", "DampingIdentification", "identify_damping", "IdentificationRow",
           "required_disc_frequencies", "identify_table", "format_table"]



# --------------------------------------------------------------------------------------
# stiffness
# --------------------------------------------------------------------------------------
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
        return {"status": self.status, "normal_stiffness_per_length": self.kn,
                "tangential_stiffness_per_length": self.kt, "modes": list(self.modes),
                "targets_hz": list(self.targets_hz), "frequencies_hz": list(self.frequencies_hz),
                "residuals_hz": list(self.residuals_hz), "shares": list(self.shares),
                "at_search_bound": self.at_search_bound, "at_mode_switch": self.at_mode_switch,
                "solutions": [list(s) for s in self.solutions], "search_range": self.search_range,
                "closest_rule": self.closest_rule, "message": self.message}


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
    return iso_frequency_grid(system, _log_grid(kn_range, points, "kn_range"),
                              _log_grid(kt_range, points, "kt_range"), modes,
                              inclination_deg=inclination_deg, location=location)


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
    starts = [np.array([0.5 * (ukn[a] + ukn[a + 1]), 0.5 * (ukt[b] + ukt[b + 1])])
              for a, b in zip(ia[order], ib[order])]
    best = np.unravel_index(np.argmin(np.maximum(np.abs(r0), np.abs(r1))), r0.shape)
    starts.append(np.array([ukn[best[0]], ukt[best[1]]]))
    return starts, int(cand.sum())


def identify_stiffness(system, f20: float, f30: float, *, modes=DEFAULT_MODES, grid: FrequencyGrid | None = None,
                       kn_range=(1e8, 1e11), kt_range=(1e6, 1e10), points: int = 49, prefer=None,
                       rtol: float = 1e-9, max_starts: int = 12, inclination_deg=None,
                       location=None) -> StiffnessIdentification:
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
    prob = g.problem
    ukn, ukt = np.log(g.kn), np.log(g.kt)
    lo, hi = np.array([ukn[0], ukt[0]]), np.array([ukn[-1], ukt[-1]])
    R = g.frequency_hz / targets[:, None, None] - 1.0
    starts, n_cells = _starts(R, ukn, ukt, max_starts)
    pref = None
    if prefer is not None:
        pref = np.log([check_positive("prefer[0]", prefer[0]), check_positive("prefer[1]", prefer[1])])
        starts.insert(0, np.clip(pref, lo, hi))

    def fun(u):
        return prob.frequencies(math.exp(u[0]), math.exp(u[1])) / targets - 1.0

    ends, roots = _local_solutions(fun, starts, lo, hi, rtol)

    def shares_at(u):
        return prob.undamped(math.exp(u[0]), math.exp(u[1]))[1]

    rule = "intersection"
    if roots:
        if pref is not None:
            x = min(roots, key=lambda y: float(np.sum((y - pref) ** 2)))
        else:
            x = max(roots, key=lambda y: float(np.min(shares_at(y))))
    else:
        x = closest_meeting_second(prob, targets, lo, hi, ukt)
        rule = "second_met" if x is not None else "least_squares"
        if x is None:
            x = min(ends, key=lambda e: e[1])[0]
    kn, kt = float(math.exp(x[0])), float(math.exp(x[1]))
    f, share, _, _ = prob.undamped(kn, kt)
    res = f - targets
    on_bound = bool(np.any(np.abs(x - lo) < 1e-9) or np.any(np.abs(x - hi) < 1e-9))
    jumps = _frequency_jumps(prob, x)
    switch = bool(np.any(jumps > 1e-4 * targets))
    intersects = bool(roots)
    names = tuple(g.modes)
    rng = {"kn": [float(g.kn[0]), float(g.kn[-1])], "kt": [float(g.kt[0]), float(g.kt[-1])],
           "grid_points": [int(g.kn.size), int(g.kt.size)], "sign_change_cells": n_cells}
    msg = _stiffness_message(g, names, kn, kt, f, targets, res, share, roots, pref, on_bound, switch, jumps, n_cells)
    if rule == "second_met":
        msg += (f"; closest point by the stated rule: {names[1]} met exactly, k_t where |{names[0]} misfit| is "
                f"smallest along that iso-curve")
    elif rule == "least_squares":
        msg += f"; the {names[1]} iso-curve does not cross the search box: least-squares closest point"
    return StiffnessIdentification(kn, kt, intersects, names, tuple(map(float, targets)), tuple(map(float, f)),
                                   tuple(map(float, res)), tuple(map(float, share)), on_bound, switch,
                                   tuple((float(math.exp(y[0])), float(math.exp(y[1]))) for y in roots),
                                   rng, msg, g, rule)


def _local_solutions(fun, starts, lo, hi, rtol):
    """(ends, roots): bounded least squares in (ln k_n, ln k_t) from every start, each end
    with its largest |relative residual| (the last start, the best grid node, is kept as
    it is), and the distinct ends with residuals <= rtol."""
    ends = []
    for x0 in starts:
        x0 = np.clip(x0, lo, hi)
        try:
            sol = optimize.least_squares(fun, x0, bounds=(lo, hi), method="trf", xtol=1e-15, ftol=1e-15,
                                         gtol=1e-15, max_nfev=200, diff_step=1e-7)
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
        msg = (f"iso-frequency curves intersect at k_n = {kn:.4g}, k_t = {kt:.4g} N/m^2 "
               f"(|residual| <= {np.max(np.abs(res)):.2g} Hz)")
        if len(roots) > 1:
            msg += f"; {len(roots)} distinct intersections found, " + \
                ("nearest the preferred point returned" if pref is not None else
                 "the one with the most clearly dominated modes returned")
        if np.min(share) < 0.5:
            msg += f"; note: share of {names[int(np.argmin(share))]} in its mode only {np.min(share):.2f}"
        if switch:
            msg += f"; note: next to a mode-identity switch (frequency jump {np.max(jumps):.1f} Hz)"
    else:
        parts = [f"{m}: model {fm:.2f} Hz vs target {ft:.2f} Hz ({r:+.2f} Hz)"
                 for m, fm, ft, r in zip(names, f, targets, res)]
        msg = (f"NO INTERSECTION of the iso-frequency curves in k_n [{g.kn[0]:.3g}, {g.kn[-1]:.3g}], "
               f"k_t [{g.kt[0]:.3g}, {g.kt[-1]:.3g}] N/m^2 ({n_cells} grid cells with both residuals "
               f"changing sign); closest point k_n = {kn:.4g}, k_t = {kt:.4g} N/m^2: " + "; ".join(parts))
        if on_bound:
            msg += "; the closest point is on the search-box boundary (the curves may meet outside it)"
        if switch:
            msg += (f"; it lies on a mode-identity switch (frequency jump {np.max(jumps):.1f} Hz): the "
                    "target is inside the veering gap")
    return msg


# --------------------------------------------------------------------------------------
# a whole table
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class IdentificationRow:
    """One load of :func:`identify_table`. ``ok``: the stiffness curves intersect and the
    damping matches. If they do not intersect, the damping is identified at the closest
    stiffness point (``damping_at_closest_point``), for information only."""

    static_load: float
    measured: Table71Row
    stiffness: StiffnessIdentification
    damping: DampingIdentification

    @property
    def ok(self) -> bool:
        return self.stiffness.intersects and self.damping.matched

    @property
    def damping_at_closest_point(self) -> bool:
        return not self.stiffness.intersects

    def as_dict(self) -> dict:
        return {"static_load_N": self.static_load, "ok": self.ok,
                "measured": {"f20_hz": self.measured.f20_hz, "zeta20": self.measured.zeta20,
                             "f30_hz": self.measured.f30_hz, "zeta30": self.measured.zeta30},
                "stiffness": self.stiffness.as_dict(), "damping": self.damping.as_dict(),
                "damping_at_closest_point": self.damping_at_closest_point}


def identify_table(system, table=TABLE_7_1, *, modes=DEFAULT_MODES, grid: FrequencyGrid | None = None,
                   kn_range=(1e8, 1e11), kt_range=(1e6, 1e10), points: int = 49, continuation: bool = True,
                   rtol: float = 1e-9, inclination_deg=None, location=None) -> list[IdentificationRow]:
    """:func:`identify_stiffness` then :func:`identify_damping` for every row of
    ``table`` (:class:`Table71Row` s, default :data:`TABLE_7_1`), on one grid built once.
    ``continuation``: when a load has several intersections, prefer the one nearest the
    previous load's (loads in table order).

    Parameters
    ----------
    system : PinOnDisc, AffineContactModel or ContactEigenproblem
        The model.
    table : sequence of Table71Row
        Loads [N], frequencies [Hz] and damping [% critical] (default: Table 7.1).
    modes, grid, kn_range, kt_range, points, rtol, inclination_deg, location
        As :func:`identify_stiffness`.
    continuation : bool
        Prefer the intersection nearest the previous load's.

    Returns
    -------
    list of IdentificationRow
        Per load: the measured row, the stiffness and the damping identification.

    Raises
    ------
    ParameterError
        An empty table or a row that is not a Table71Row.
    """
    rows = list(table)
    if not rows or not all(isinstance(r, Table71Row) for r in rows):
        raise ParameterError("table", type(table).__name__, "must be a non-empty sequence of Table71Row")
    prob = _problem(system, modes, inclination_deg, location)
    g = _grid_for(prob, prob.modes, grid, kn_range, kt_range, points, None, None)
    out, prev = [], None
    for r in rows:
        st = identify_stiffness(prob, r.f20_hz, r.f30_hz, modes=prob.modes, grid=g, rtol=rtol,
                                prefer=prev if continuation else None)
        if st.intersects:
            prev = (st.kn, st.kt)
        dm = identify_damping(prob, st.kn, st.kt, r.zeta20, r.zeta30, modes=prob.modes, rtol=rtol)
        out.append(IdentificationRow(r.static_load, r, st, dm))
    return out


def format_table(rows: list[IdentificationRow]) -> str:
    """Text table of :func:`identify_table` results with the thesis' ranges.

    Parameters
    ----------
    rows : list of IdentificationRow
        Results of :func:`identify_table`.

    Returns
    -------
    str
        One line per load (k [GN/m^2], c [kN s/m^2], status, residuals [Hz], shares) and the
        thesis ranges of Sec. 7.3.
    """
    lo = THESIS_RANGES
    head = (f"{'load':>6} {'k_n':>8} {'k_t':>8} {'c_n':>8} {'c_t':>8}  {'stiffness':<16}{'res20':>8}{'res30':>8}"
            f"  {'shares':<11} {'damping':<9}\n"
            f"{'[N]':>6} {'[GN/m2]':>8} {'[GN/m2]':>8} {'[kNs/m2]':>8} {'[kNs/m2]':>8}  {'':<16}{'[Hz]':>8}"
            f"{'[Hz]':>8}")
    lines = [head]
    for r in rows:
        s, d = r.stiffness, r.damping
        lines.append(f"{r.static_load:6.1f} {s.kn / 1e9:8.4f} {s.kt / 1e9:8.4f} {d.cn / 1e3:8.3f} {d.ct / 1e3:8.3f}  "
                     f"{s.status + ('*' if s.at_mode_switch else '') + ('^' if s.at_search_bound else ''):<16}"
                     f"{s.residuals_hz[0]:8.2f}{s.residuals_hz[1]:8.2f}  "
                     f"{s.shares[0]:.2f}/{s.shares[1]:.2f}   {d.status:<9}")
    kn_, kt_ = lo["normal_stiffness_per_length"], lo["tangential_stiffness_per_length"]
    cn_, ct_ = lo["normal_damping_per_length"], lo["tangential_damping_per_length"]
    lines.append(f"thesis (Sec. 7.3): k_n {kn_[0] / 1e9:g}-{kn_[1] / 1e9:g} GN/m^2, k_t {kt_[0] / 1e9:g}-"
                 f"{kt_[1] / 1e9:g} GN/m^2, c_n {cn_[0] / 1e3:g}-{cn_[1] / 1e3:g} kNs/m^2, c_t "
                 f"{ct_[0] / 1e3:g}-{ct_[1] / 1e3:g} kNs/m^2")
    lines.append("* closest point on a mode-identity switch; ^ closest point on the search-box boundary; "
                 "damping of a no_intersection row is at the closest (non-matching) stiffness")
    return "\n".join(lines)
