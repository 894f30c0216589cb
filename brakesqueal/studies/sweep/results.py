"""What a sweep's points tell an engineer: squeal propensity, distributions, sensitivity, maps.

* **Squeal propensity**: p = k / n, the fraction of the finished points (status 'ok'; for a
  Saltelli design those of the independent blocks A and B only) that squeal (an unstable mode in the band; nonlinear:
  a limit cycle of at least the squeal amplitude in the band), with two 95 % intervals for a binomial proportion:
  Wilson's score interval (centre (k + z^2/2) / (n + z^2), half-width z sqrt(k (n - k) / n + z^2 / 4) / (n + z^2))
  and the exact Clopper-Pearson interval (beta quantiles B(a/2; k, n - k + 1),
  B(1 - a/2; k + 1, n - k)).
* **Distributions** of the growth rate and frequency of the least stable mode in the band
  (mean, standard deviation, 5 / 50 / 95 % quantiles), over every finished point (each row of a
  Saltelli design is a draw of the joint distribution; only the intervals need independence).
* **Sensitivity**: Spearman's rank correlation rho of the growth rate (nonlinear: also the
  limit-cycle amplitude) with each numeric axis, with its p-value (scipy.stats.spearmanr); for a
  Saltelli design also Sobol indices from the blocks A, B, AB_i (f_A, f_B, f_ABi; V = Var[f_A, f_B]):
  first order S_i = mean((f_B - f0) (f_ABi - f_A)) / V (Saltelli et al. 2010; f0 = mean of f_A,
  f_B: the same expectation, a far smaller variance when the mean is large against the spread), total
  S_Ti = mean((f_A - f_ABi)^2) / (2 V) (Jansen 1999), with bootstrap 95 % intervals over the
  base rows (rows with a failed or missing value in any block are dropped).
* **Maps**: on a grid, the columns reshaped to the grid (NaN where a point failed).
"""

from __future__ import annotations

import math

import numpy as np

from .spec import SweepSpec

__all__ = [
    "wilson_interval",
    "clopper_pearson_interval",
    "propensity",
    "describe",
    "spearman",
    "sobol_indices",
    "grid_array",
    "column",
    "analyse",
    "LEVEL",
]

LEVEL = 0.95


def wilson_interval(k: int, n: int, level: float = LEVEL) -> tuple[float, float]:
    """Wilson's score interval of a binomial proportion k / n (module docstring).

    Parameters
    ----------
    k, n : int
        Successes and trials.
    level : float
        Confidence level [-].

    Returns
    -------
    (float, float)
        The interval (0, 1) for n = 0.
    """
    from scipy import stats

    if n == 0:
        return (0.0, 1.0)
    z = float(stats.norm.ppf(0.5 + level / 2))
    centre = (k + z * z / 2) / (n + z * z)
    half = z * math.sqrt(k * (n - k) / n + z * z / 4) / (n + z * z)
    return (max(0.0, centre - half), min(1.0, centre + half))


def clopper_pearson_interval(k: int, n: int, level: float = LEVEL) -> tuple[float, float]:
    """The exact (Clopper-Pearson) interval of a binomial proportion k / n.

    Parameters
    ----------
    k, n : int
        Successes and trials.
    level : float
        Confidence level [-].

    Returns
    -------
    (float, float)
        The interval (0, 1) for n = 0.
    """
    from scipy import stats

    if n == 0:
        return (0.0, 1.0)
    a = 1.0 - level
    lo = 0.0 if k == 0 else float(stats.beta.ppf(a / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(stats.beta.ppf(1 - a / 2, k + 1, n - k))
    return (lo, hi)


def propensity(squeal: np.ndarray) -> dict:
    """Fraction of points that squeal with its 95 % intervals.

    Parameters
    ----------
    squeal : ndarray of bool
        One flag per point.

    Returns
    -------
    dict
        points, squealing, propensity (None without points), level and both intervals.
    """
    n, k = int(squeal.size), int(np.sum(squeal))
    return {
        "points": n,
        "squealing": k,
        "propensity": k / n if n else None,
        "level": LEVEL,
        "wilson_interval": list(wilson_interval(k, n)),
        "clopper_pearson_interval": list(clopper_pearson_interval(k, n)),
    }


def describe(x: np.ndarray) -> dict | None:
    """Count, mean, standard deviation, extremes and 5 / 50 / 95 % quantiles of the finite values.

    Parameters
    ----------
    x : ndarray
        Values (NaN and inf ignored).

    Returns
    -------
    dict or None
        None without a finite value.
    """
    x = x[np.isfinite(x)]
    if x.size == 0:
        return None
    q = np.quantile(x, [0.05, 0.5, 0.95])
    return {
        "count": int(x.size),
        "mean": float(x.mean()),
        "std": float(x.std(ddof=1)) if x.size > 1 else 0.0,
        "min": float(x.min()),
        "q05": float(q[0]),
        "median": float(q[1]),
        "q95": float(q[2]),
        "max": float(x.max()),
    }


def spearman(samples: dict[str, np.ndarray], y: np.ndarray) -> dict:
    """Spearman rho and p-value of y against each sample column (finite pairs, >= 3, not constant).

    Parameters
    ----------
    samples : dict of str to ndarray
        The sampled inputs.
    y : ndarray
        The output.

    Returns
    -------
    dict
        rho, p_value (None if undefined) and pairs per input.
    """
    from scipy import stats

    out = {}
    for key, x in samples.items():
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.sum() < 3 or np.ptp(x[ok]) == 0 or np.ptp(y[ok]) == 0:
            out[key] = {"rho": None, "p_value": None, "pairs": int(ok.sum())}
            continue
        r = stats.spearmanr(x[ok], y[ok])
        out[key] = {"rho": float(r.statistic), "p_value": float(r.pvalue), "pairs": int(ok.sum())}
    return out


def _sobol_point(fA, fB, fAB):
    both = np.concatenate([fA, fB])
    var = np.var(both, ddof=1)
    if not var > 0:
        return np.full(fAB.shape[0], np.nan), np.full(fAB.shape[0], np.nan)
    s1 = np.mean((fB - both.mean())[None, :] * (fAB - fA[None, :]), axis=1) / var
    st = 0.5 * np.mean((fA[None, :] - fAB) ** 2, axis=1) / var
    return s1, st


def sobol_indices(f: np.ndarray, n: int, keys: tuple[str, ...], bootstrap: int = 500, seed: int = 0) -> dict:
    """First-order and total Sobol indices from the Saltelli blocks of ``f`` (module docstring).

    Parameters
    ----------
    f : ndarray, shape ((d + 2) n,)
        Outputs of the Saltelli blocks A, B, AB_1 .. AB_d.
    n : int
        Base samples.
    keys : tuple of str
        The d inputs.
    bootstrap : int
        Bootstrap resamples of the intervals.
    seed : int
        Seed of the bootstrap.

    Returns
    -------
    dict
        base_rows_used and per input first-order and total indices with 95 % intervals (None
        with fewer than 4 complete rows).
    """
    d = len(keys)
    blocks = f.reshape(d + 2, n)
    keep = np.all(np.isfinite(blocks), axis=0)
    fA, fB, fAB = blocks[0, keep], blocks[1, keep], blocks[2:, keep]
    m = int(keep.sum())
    if m < 4:
        return {"base_rows_used": m, "indices": None}
    s1, st = _sobol_point(fA, fB, fAB)
    rng = np.random.default_rng(seed)
    bs1, bst = [], []
    for _ in range(bootstrap):
        j = rng.integers(0, m, m)
        a, b = _sobol_point(fA[j], fB[j], fAB[:, j])
        bs1.append(a)
        bst.append(b)
    lo1, hi1 = np.nanquantile(bs1, [0.025, 0.975], axis=0)
    lot, hit = np.nanquantile(bst, [0.025, 0.975], axis=0)
    return {
        "base_rows_used": m,
        "bootstrap": bootstrap,
        "indices": {
            k: {
                "first_order": float(s1[i]),
                "first_order_interval": [float(lo1[i]), float(hi1[i])],
                "total": float(st[i]),
                "total_interval": [float(lot[i]), float(hit[i])],
            }
            for i, k in enumerate(keys)
        },
    }


def column(table, name: str, ok: np.ndarray | None = None) -> np.ndarray:
    """A numeric column as floats (None -> NaN; rows with status != 'ok' -> NaN).

    Parameters
    ----------
    table : pyarrow.Table
        The stored points.
    name : str
        Column name.
    ok : ndarray of bool or None
        Rows to keep (None: all).

    Returns
    -------
    ndarray
    """
    vals = np.array([np.nan if v is None else float(v) for v in table.column(name).to_pylist()])
    if ok is not None:
        vals[~ok] = np.nan
    return vals


def grid_array(spec: SweepSpec, points: np.ndarray, values: np.ndarray) -> np.ndarray:
    """``values`` of the stored ``points`` on the grid (spec.grid_shape), NaN where missing.

    Parameters
    ----------
    spec : SweepSpec
        A grid sweep.
    points : ndarray of int
        Stored point ids.
    values : ndarray
        Their values.

    Returns
    -------
    ndarray, shape spec.grid_shape
    """
    full = np.full(math.prod(spec.grid_shape), np.nan)
    full[points] = values
    return full.reshape(spec.grid_shape)


def _targets(spec: SweepSpec) -> tuple[str, ...]:
    return ("growth_rate_per_s",) if spec.analysis == "cea" else ("growth_rate_per_s", "limit_cycle_amplitude")


def analyse(spec: SweepSpec, table) -> dict:
    """The summary of a sweep's stored points (module docstring): JSON-able.

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    table : pyarrow.Table
        Its stored points.

    Returns
    -------
    dict
        Counts, squeal propensity, distributions, Spearman rho (and Sobol indices).
    """
    status = np.array(table.column("status").to_pylist(), dtype=object)
    ok = status == "ok"
    errors = [e for e, s in zip(table.column("error").to_pylist(), status) if s != "ok"]
    squeal_all = np.array([bool(v) for v in table.column("squeal").to_pylist()])
    use = ok.copy()
    if spec.design == "saltelli":  # the blocks A and B are independent draws; the AB_i rows repeat their columns
        use &= np.array(table.column("point").to_pylist()) < 2 * spec.samples
    squeal = squeal_all[use]
    out: dict = {
        "points_total": spec.n_points,
        "points_stored": int(table.num_rows),
        "points_ok": int(ok.sum()),
        "points_failed": int((~ok).sum()),
        "errors_first": sorted(set(errors))[:5],
        "band_hz": [spec.band_hz[0], None if math.isinf(spec.band_hz[1]) else spec.band_hz[1]],
        "squeal_propensity": propensity(squeal),
    }
    dist = {k: describe(column(table, k, ok)) for k in ("growth_rate_per_s", "frequency_hz")}
    if spec.analysis != "cea":
        for k in ("squeal_frequency_hz", "limit_cycle_amplitude", "vibration_level_db"):
            dist[k] = describe(column(table, k, ok))
        lost = np.array([bool(v) for v in table.column("contact_lost").to_pylist()])[ok]
        out["contact_lost_points"] = int(lost.sum())
    out["distributions"] = dist
    samples = {a.key: column(table, a.key, ok) for a in spec.axes if a.numeric}
    out["spearman"] = {t: spearman(samples, column(table, t, ok)) for t in _targets(spec)}
    if spec.design == "saltelli":
        points = np.array(table.column("point").to_pylist())
        out["sobol"] = {}
        for t in _targets(spec):
            f = np.full(spec.n_points, np.nan)
            f[points] = column(table, t, ok)
            out["sobol"][t] = sobol_indices(f, spec.samples, spec.keys, seed=spec.seed)
    return out
