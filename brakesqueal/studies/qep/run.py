"""``brakesqueal qep FILE --out DIR``: complex eigenvalue analysis of a model given by its
system matrices (:mod:`brakesqueal.analysis.qep`) over one speed or a speed range.

Methods: 'dense' (all eigenvalues; :func:`~brakesqueal.analysis.qep.dense_modes`), 'band'
(sparse shift-invert, the modes in a band; :func:`~brakesqueal.analysis.qep_sparse.band_modes`),
'projection' (on ``n_modes`` undamped modes of (K1, M), its error measured against the band
solve at the first speed) and 'auto' (dense up to ``dense_max_dofs``, else band). With a band,
the modes reported are those with F0 <= f <= F1 and |zeta| <= zeta_max (every method).

Writes atomically into DIR: qep.json (settings, solver facts, every mode per speed, tracks),
modes.csv (one row per mode and speed: track, frequency, growth rate, damping ratio, unstable,
MAC to the track's previous point) and stability_map.png (real part and frequency against
speed, unstable points marked).
"""

from __future__ import annotations

import csv
import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..._io import atomic_folder, json_default
from ...analysis.qep import QepModes, SpeedMatrices, backward_errors, dense_modes
from ...analysis.qep_sparse import BandSettings, band_modes, compare_modes, project, projection_basis
from ...analysis.qep_tracking import track_modes
from ...errors import ParameterError, check_count
from ...reports.qep_plots import plot_stability_map

__all__ = ["QepSettings", "run_qep", "solve_speeds"]

METHODS = ("auto", "dense", "band", "projection")


@dataclass(frozen=True)
class QepSettings:
    """Speeds [rad/s], band [Hz] or None, method (module docstring) and solver settings."""

    speeds: tuple[float, ...]
    band: tuple[float, float] | None = None
    method: str = "auto"
    n_modes: int = 0
    zeta_max: float = 0.1
    nev: int = 24
    mac_min: float = 0.8
    neutral_tol: float = 1e-9
    dense_max_dofs: int = 600

    def __post_init__(self):
        if self.method not in METHODS:
            raise ParameterError("--method", self.method, "must be one of " + ", ".join(METHODS))
        if not self.speeds or not all(np.isfinite(self.speeds)):
            raise ParameterError("--speed", self.speeds, "needs at least one finite speed [rad/s]")
        if self.band is not None:
            BandSettings(self.band[0], self.band[1], self.zeta_max, self.nev)  # checks the band
        if self.method == "projection":
            check_count("--modes", self.n_modes, 1, 10**7)
            if self.band is None:
                raise ParameterError("--band", None, "the projection method needs a band (its error is measured there)")

    def resolved(self, n: int) -> str:
        """The method for a model of n DOFs."""
        if self.method != "auto":
            method = self.method
        else:
            method = "dense" if n <= self.dense_max_dofs else "band"
        if method == "band" and self.band is None:
            raise ParameterError(
                "--band", None, f"a model of {n} DOFs is solved in a band (F0 F1 [Hz]); give one (or --method dense)"
            )
        return method


def _in_band(modes: QepModes, st: QepSettings) -> QepModes:
    if st.band is None:
        return modes
    z = modes.eigenvalues
    w0, w1 = 2 * np.pi * st.band[0], 2 * np.pi * st.band[1]
    keep = (z.imag >= w0) & (z.imag <= w1) & (np.abs(z.real) <= st.zeta_max * np.abs(z))
    vec = None if modes.vectors is None else modes.vectors[:, keep]
    return QepModes(modes.speed, z[keep], vec, modes.neutral_tol)


def _projection(sm: SpeedMatrices, st: QepSettings, progress) -> tuple[list[QepModes], dict]:
    t0 = time.perf_counter()
    freqs, Phi = projection_basis(sm, st.n_modes)
    red = project(sm, Phi)
    info = {
        "n_modes": st.n_modes,
        "highest_mode_hz": float(freqs[-1]),
        "basis_s": time.perf_counter() - t0,
        "basis": "lowest undamped modes of (K1 sym, M)",
    }
    out, eta_max = [], 0.0
    for w in st.speeds:
        m = _in_band(dense_modes(*red.at(w), w, neutral_tol=st.neutral_tol), st)
        X = Phi @ m.vectors
        if m.eigenvalues.size:
            eta_max = max(eta_max, float(backward_errors(*sm.at(w), m.eigenvalues, X).max()))
        out.append(QepModes(w, m.eigenvalues, X, m.neutral_tol))
    info["max_backward_error_full_model"] = eta_max
    w = st.speeds[0]
    ref, band_info = band_modes(
        *sm.at(w),
        BandSettings(st.band[0], st.band[1], st.zeta_max, st.nev),
        w,
        vectors=False,
        neutral_tol=st.neutral_tol,
        progress=progress,
    )
    info["error_against_full_band_solve"] = {
        "speed_rad_per_s": w,
        **compare_modes(ref, out[0]),
        "band_solve_shifts": band_info["n_shifts"],
    }
    return out, info


def solve_speeds(sm: SpeedMatrices, st: QepSettings, progress=None) -> tuple[list[QepModes], dict]:
    """Modes at each speed of ``st`` by its method; (results, solver facts).

    Parameters
    ----------
    sm : SpeedMatrices
        The model.
    st : QepSettings
        Speeds, band and method.
    progress : callable or None
        Called with a line per speed / shift.

    Returns
    -------
    (list of QepModes, dict)

    Raises
    ------
    ParameterError
        A speed <= 0 for a model with DR.
    """
    if sm.needs_positive_speed() and min(st.speeds) <= 0:
        raise ParameterError("--speed", min(st.speeds), "must be > 0 rad/s: the model has DR (enters as DR / W)")
    method = st.resolved(sm.n)
    t0 = time.perf_counter()
    info: dict = {"method": method}
    if method == "projection":
        results, info["projection"] = _projection(sm, st, progress)
    else:
        results, facts = [], []
        for w in st.speeds:
            if method == "dense":
                results.append(_in_band(dense_modes(*sm.at(w), w, neutral_tol=st.neutral_tol), st))
            else:
                bs = BandSettings(st.band[0], st.band[1], st.zeta_max, st.nev)
                res, fact = band_modes(*sm.at(w), bs, w, neutral_tol=st.neutral_tol)
                results.append(res)
                facts.append({k: v for k, v in fact.items() if k != "shifts"} | {"speed_rad_per_s": w})
            if progress is not None and method != "dense":
                progress(f"speed {w:.6g} rad/s: {results[-1].eigenvalues.size} modes")
        if facts:
            info["band_solves"] = facts
    info["wall_time_s"] = time.perf_counter() - t0
    return results, info


def _rows(results: list[QepModes], tracks) -> list[dict]:
    where = {}
    for tr in tracks:
        for s, j, m in tr.points:
            where[(s, j)] = (tr.number, m)
    rows = []
    for s, res in enumerate(results):
        for j, row in enumerate(res.rows()):
            t, m = where[(s, j)]
            rows.append(
                {
                    "speed_rad_per_s": row["speed_rad_per_s"],
                    "track": t,
                    **{k: row[k] for k in ("frequency_hz", "real_part_per_s", "damping_ratio", "unstable")},
                    "mac_to_previous": None if np.isnan(m) else m,
                }
            )
    return rows


def run_qep(sm: SpeedMatrices, st: QepSettings, out, progress=None) -> dict:
    """Solve, track and write DIR (module docstring); returns the report (qep.json's content).

    Parameters
    ----------
    sm : SpeedMatrices
        The model.
    st : QepSettings
        Speeds, band and method.
    out : str or Path
        Output folder (replaced atomically).
    progress : callable or None
        Progress lines.

    Returns
    -------
    dict
    """
    results, info = solve_speeds(sm, st, progress)
    tracks = track_modes(results, st.mac_min)
    rows = _rows(results, tracks)
    unstable = [r for r in rows if r["unstable"]]
    report = {
        "source": sm.source,
        "n_dofs": sm.n,
        "matrices": list(sm.present()),
        "file": sm.notes,
        "settings": asdict(st),
        "solver": info,
        "sort_rule": "per speed by frequency, then real part; one mode per conjugate pair (Im >= 0)",
        "stability_rule": "unstable iff Re(lambda) > neutral_tol |lambda|",
        "tracking": f"MAC of the eigenvectors between consecutive speeds, Hungarian assignment, MAC >= {st.mac_min}",
        "n_tracks": len(tracks),
        "unstable_count": len(unstable),
        "most_unstable": max(unstable, key=lambda r: r["real_part_per_s"]) if unstable else None,
        "modes": rows,
    }
    with atomic_folder(out) as tmp:
        tmp = Path(tmp)
        (tmp / "qep.json").write_text(json.dumps(report, indent=1, default=json_default, allow_nan=False))
        with open(tmp / "modes.csv", "w", newline="") as fh:
            wr = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else ["speed_rad_per_s"])
            wr.writeheader()
            wr.writerows(rows)
        plot_stability_map(
            rows, tmp / "stability_map.png", title=f"{Path(sm.source).name}: {sm.n} DOFs, {info['method']}"
        )
    return report
