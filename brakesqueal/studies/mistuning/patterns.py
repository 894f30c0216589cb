"""Mass patterns for the mistuning search (thesis Sec. 5.4.2): every assignment of the mass
values to the candidate positions (one per rotation class for equally spaced positions), their
ranking by the linear screen's worst growth rate g (:mod:`.screen`) with the scans that cannot
enter the top ``keep`` stopped early, and the continuous refinement of the best ones by COBYLA
(scipy.optimize, a local method).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize

from ...errors import ParameterError
from .screen import FrozenAngleScreen, WorstCase

__all__ = ["Ranked", "enumerate_patterns", "rotation_period", "exhaustive_search", "refine_pattern", "MAX_PRODUCT"]

_TWO_PI = 2.0 * np.pi  # one revolution [rad]

MAX_PRODUCT = 2_000_000  # largest len(masses) ** positions enumerated before filtering


def _equally_spaced(positions: np.ndarray) -> bool:
    n = positions.size
    if n < 2:
        return False
    d = np.diff(np.sort(positions % _TWO_PI))
    return bool(np.allclose(d, _TWO_PI / n, atol=1e-9))


def enumerate_patterns(values, n_positions: int, mass_bound: float, equally_spaced: bool) -> list[tuple]:
    """Every assignment of a mass from ``values`` to each position with total <= ``mass_bound``
    (all-zero left out); for equally spaced positions one per rotation class (the worst case
    over a revolution does not depend on which slot a pattern starts at).

    Parameters
    ----------
    values : iterable of float
        Allowed masses per position [kg].
    n_positions : int
        Number of positions.
    mass_bound : float
        Largest total mass [kg].
    equally_spaced : bool
        The positions are equally spaced on a circle (one pattern per rotation class).

    Returns
    -------
    list of tuple
        The patterns (masses per position [kg]).

    Raises
    ------
    ParameterError
        More than MAX_PRODUCT assignments.
    """
    values = sorted(set(float(v) for v in values))
    if len(values) ** n_positions > MAX_PRODUCT:
        raise ParameterError(
            "mistuning_search.masses",
            values,
            f"{len(values)}^{n_positions} assignments to "
            f"{n_positions} positions: at most {MAX_PRODUCT} are enumerated; use fewer "
            "positions or mass values",
        )
    out, seen = [], set()
    for p in itertools.product(values, repeat=n_positions):
        if sum(p) > mass_bound * (1 + 1e-12) or not any(v > 0 for v in p):
            continue
        key = min(p[k:] + p[:k] for k in range(n_positions)) if equally_spaced else p
        if key not in seen:
            seen.add(key)
            out.append(key)
    return out


def rotation_period(pattern, equally_spaced: bool) -> int:
    """Smallest slot shift that maps the pattern onto itself (n if none or not equally spaced).

    Parameters
    ----------
    pattern : tuple of float
        Masses per position [kg].
    equally_spaced : bool
        The positions are equally spaced.

    Returns
    -------
    int
    """
    n = len(pattern)
    if equally_spaced:
        for k in range(1, n):
            if n % k == 0 and tuple(pattern[k:] + pattern[:k]) == tuple(pattern):
                return k
    return n


@dataclass(frozen=True)
class Ranked:
    """One screened pattern: masses per position [kg], total [kg], worst case (complete) or the
    running maximum at which the scan stopped (``complete`` False: worst >= that value)."""

    masses: tuple
    total_mass: float
    worst: WorstCase
    complete: bool
    source: str = "exhaustive"
    extra: dict = field(default_factory=dict)

    def key(self, stable_growth_rate: float) -> tuple:
        g = self.worst.growth_rate_per_s
        return (not self.complete, max(g, stable_growth_rate), self.total_mass, g)


def _grid_for(screen: FrozenAngleScreen, pattern, grid: np.ndarray, equally_spaced: bool) -> np.ndarray:
    per = rotation_period(pattern, equally_spaced)
    span = _TWO_PI * per / len(pattern)
    sub = grid[grid < span - 1e-12]
    return sub if sub.size else grid


def exhaustive_search(
    screen: FrozenAngleScreen, patterns, grid, stable_growth_rate: float, keep: int, progress=None
) -> list[Ranked]:
    """Rank ``patterns`` by (worst growth clipped at ``stable_growth_rate``, total mass).
    Patterns are scanned heaviest first; a scan stops once its running maximum exceeds the
    ``keep``-th best clipped worst case (it cannot enter the top ``keep``), and a pattern
    heavier than ``keep`` stable ones already found is skipped.

    Parameters
    ----------
    screen : FrozenAngleScreen
        The linear screen.
    patterns : iterable of tuple
        Mass patterns [kg].
    grid : array_like
        Rotation angles of the scan [rad].
    stable_growth_rate : float
        Growth rate counted as stable [1/s].
    keep : int
        Size of the ranking that must be exact.
    progress : callable or None
        ``progress(done, total)``.

    Returns
    -------
    list of Ranked
        By (clipped worst growth rate, total mass).
    """
    grid = np.atleast_1d(np.asarray(grid, float))
    es = _equally_spaced(screen.positions)
    order = sorted(patterns, key=lambda p: -sum(p))
    done: list[Ranked] = []
    for n, p in enumerate(order):
        top = sorted((r for r in done if r.complete), key=lambda r: r.key(stable_growth_rate))[:keep]
        cutoff = np.inf
        if len(top) == keep:
            kth = top[-1]
            cutoff = max(kth.worst.growth_rate_per_s, stable_growth_rate)
            if cutoff <= stable_growth_rate and sum(p) > kth.total_mass:
                continue
        m = np.asarray(p, float)
        g, complete, wc = screen.bounded_worst(m, _grid_for(screen, p, grid, es), cutoff)
        done.append(Ranked(tuple(p), float(sum(p)), wc, complete))
        if progress is not None:
            progress(n + 1, len(order))
    return sorted(done, key=lambda r: r.key(stable_growth_rate))


def refine_pattern(
    screen: FrozenAngleScreen,
    seed: Ranked,
    grid,
    stable_growth_rate: float,
    max_mass: float,
    mass_bound: float,
    iterations: int,
) -> Ranked:
    """Continuous refinement of ``seed`` by COBYLA (scipy.optimize) over masses in
    [0, max_mass] per position with total <= mass_bound: a stable seed is made lighter while its
    worst case stays <= ``stable_growth_rate``; an unstable one has its worst case minimised.
    The result is the best point COBYLA visited (COBYLA may end slightly infeasible), checked
    with the refined worst case; the seed itself when no visited point improves on it.

    Parameters
    ----------
    screen : FrozenAngleScreen
        The linear screen.
    seed : Ranked
        The start pattern.
    grid : array_like
        Rotation angles of the scan [rad].
    stable_growth_rate : float
        Growth rate counted as stable [1/s].
    max_mass, mass_bound : float
        Largest mass per position and largest total mass [kg].
    iterations : int
        COBYLA's iteration limit.

    Returns
    -------
    Ranked
        The refined pattern, or ``seed``.
    """
    grid = np.atleast_1d(np.asarray(grid, float))
    stable = seed.complete and seed.worst.growth_rate_per_s <= stable_growth_rate
    pts, res = _cobyla_points(
        screen, np.asarray(seed.masses, float), grid, stable, stable_growth_rate, max_mass, mass_bound, iterations
    )
    for x, _ in pts[:5]:
        dropped = np.where(x < 0.01 * max_mass, 0.0, x)  # leftovers below 1 % of max_mass: no mass there
        for cand in (dropped, x) if np.any(dropped != x) else (x,):
            wc = screen.worst_case(cand, grid, refine=True)
            better = (
                wc.growth_rate_per_s <= stable_growth_rate
                if stable
                else wc.growth_rate_per_s < seed.worst.growth_rate_per_s
            )
            if better and (not stable or np.sum(cand) < seed.total_mass):
                return Ranked(
                    tuple(float(v) for v in cand),
                    float(np.sum(cand)),
                    wc,
                    True,
                    "continuous",
                    {
                        "seed": list(seed.masses),
                        "seed_source": seed.source,
                        "cobyla_evaluations": int(res.nfev),
                        "objective": "total mass with worst growth <= stable_growth_rate"
                        if stable
                        else "worst growth rate",
                    },
                )
    return seed


def _cobyla_points(
    screen: FrozenAngleScreen,
    x0: np.ndarray,
    grid: np.ndarray,
    stable: bool,
    stable_growth_rate: float,
    max_mass: float,
    mass_bound: float,
    iterations: int,
):
    """COBYLA from ``x0`` (:func:`refine_pattern`: the total mass with the worst growth rate
    <= ``stable_growth_rate`` as a constraint for a stable seed, else the worst growth rate);
    returns the points it visited within the mass bound, best first (stable: the feasible
    ones by total mass; unstable: by worst growth rate), as (masses, worst growth rate), and
    COBYLA's result."""
    seen: dict[tuple, float] = {}

    def worst(x):
        xc = np.clip(x, 0.0, max_mass)
        key = tuple(xc)
        if key not in seen:
            seen[key] = screen.worst_case(xc, grid).growth_rate_per_s
        return seen[key]

    cons = [
        {"type": "ineq", "fun": lambda x: x},
        {"type": "ineq", "fun": lambda x: max_mass - x},
        {"type": "ineq", "fun": lambda x: mass_bound - np.sum(x)},
    ]
    if stable:
        cons.append({"type": "ineq", "fun": lambda x: stable_growth_rate - worst(x)})
        fun = np.sum
    else:
        fun = worst
    res = optimize.minimize(
        fun,
        x0,
        method="COBYLA",
        constraints=cons,
        options={"rhobeg": 0.2 * max_mass, "maxiter": int(iterations), "tol": 1e-4 * max_mass},
    )
    worst(res.x)
    pts = [(np.array(k), g) for k, g in seen.items() if sum(k) <= mass_bound * (1 + 1e-12)]
    if stable:
        pts = sorted(((x, g) for x, g in pts if g <= stable_growth_rate), key=lambda p: float(np.sum(p[0])))
    else:
        pts = sorted(pts, key=lambda p: p[1])
    return pts, res
