"""The disc-brake CEA study of a scenario file (``brakesqueal disc-brake FILE --out DIR``).

Writes into DIR (atomically: nothing half-written on an error):
* ``summary.json``: the brake (modes, nodes, clamp, pressures), the CEA report (every mode with
  its dominant coordinates and body participation, the unstable ones by growth rate), the map
  axes and the timings;
* ``modes.csv`` (all modes), ``map_pressure_mu.csv``, ``map_stiffness_mu.csv`` (contact stiffness)
  and ``map_pad_modulus_mu.csv`` (friction material's modulus, the pads' FE solved again per
  factor): largest real part, unstable count, frequency of the least stable mode per point;
  ``lock_in.csv``;
* ``mode_shapes.png`` (the ``plot_modes`` least stable unstable modes on the disc and both pads),
  ``pressure.png`` (static pressure), ``map_pressure_mu.png``, ``map_stiffness_mu.png``,
  ``map_pad_modulus_mu.png``, ``lock_in.png``.
"""

from __future__ import annotations

import csv
import json
import time
from pathlib import Path

import numpy as np

from ..._io import atomic_folder, json_default
from ...analysis.disc_brake import brake_cea, brake_mode_vectors, growth_map, growth_over_mu, mode_shapes, mu_sweep
from ...reports.disc_brake_plots import plot_growth_map, plot_lock_in, plot_mode_shapes, plot_pressure
from ...scenario.disc_brake import DiscBrakeScenario

__all__ = ["run_disc_brake"]


def _write_map(path: Path, gmap: dict, key: str, scale: float, unit: str) -> None:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([f"{key}_{unit}", "mu", "max_real_part_per_s", "unstable_count", "frequency_hz"])
        for i, v in enumerate(gmap[gmap["parameter"]]):
            for j, m in enumerate(gmap["mu"]):
                w.writerow(
                    [
                        f"{v * scale:.6g}",
                        f"{m:.6g}",
                        f"{gmap['max_real_part_per_s'][i, j]:.6g}",
                        int(gmap["unstable_count"][i, j]),
                        f"{gmap['frequency_hz'][i, j]:.6g}",
                    ]
                )


def _write_modes(path: Path, report: dict) -> None:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        bodies = list(report["modes"][0]["participation"]) if report["modes"] else []
        w.writerow(
            ["frequency_hz", "real_part_per_s", "damping_ratio", "stable", "dominant"]
            + [f"participation_{b}" for b in bodies]
        )
        for m in report["modes"]:
            w.writerow(
                [
                    f"{m['frequency_hz']:.6g}",
                    f"{m['real_part_per_s']:.6g}",
                    f"{m['damping_ratio']:.6g}",
                    m["stable"],
                    " ".join(c["name"] for c in m["components"][:3]),
                ]
                + [f"{m['participation'][b]:.4f}" for b in bodies]
            )


def _shapes(brake, report, mu, rotation, count):
    lam, X = brake_mode_vectors(brake, mu, rotation=rotation)
    shapes, titles = [], []
    for m in report["unstable_modes"][:count]:
        z = complex(m["real_part_per_s"], m["angular_frequency_rad_per_s"])
        k = int(np.argmin(np.abs(lam - z)))
        shapes.append(mode_shapes(brake, X[:, k]))
        part = ", ".join(f"{b} {100 * s:.0f}%" for b, s in m["participation"].items())
        titles.append(f"{m['frequency_hz']:.0f} Hz, Re = {m['real_part_per_s']:.1f}/s ({part})")
    return shapes, titles


def _modulus_map(sc: DiscBrakeScenario, mus: np.ndarray, scales: np.ndarray, rotation: bool) -> dict:
    """Growth map over mu x the friction material's modulus factor (pads solved again per factor)."""
    rows = [
        growth_over_mu(sc.build(pads=sc.build_pads(modulus_scale=float(f))), mus, rotation=rotation) for f in scales
    ]
    re, cnt, fq = (np.array([r[k] for r in rows]) for k in range(3))
    return {
        "mu": mus,
        "pad_modulus_scale": scales,
        "parameter": "pad_modulus_scale",
        "max_real_part_per_s": re,
        "unstable_count": cnt.astype(int),
        "frequency_hz": fq,
    }


def run_disc_brake(sc: DiscBrakeScenario, out: str | Path) -> dict:
    """CEA, maps and figures of a disc-brake scenario (module docstring).

    Parameters
    ----------
    sc : DiscBrakeScenario
        The validated scenario.
    out : str or Path
        Output folder (replaced).

    Returns
    -------
    dict
        The summary written to ``summary.json``.
    """
    an = sc.get("analysis")
    t0 = time.perf_counter()
    brake = sc.build()
    t_build = time.perf_counter() - t0
    mu = an.mu if an.mu > 0 else None
    t1 = time.perf_counter()
    report = brake_cea(brake, mu, rotation=an.rotation, with_friction_slope=an.with_friction_slope)
    t_cea = time.perf_counter() - t1
    mus = sc.axis("mu_range")
    pressures = sc.axis("pressure_range")
    scales = sc.axis("stiffness_scales", log=True)
    t2 = time.perf_counter()
    pmap = growth_map(brake, mus, "clamp_force", pressures * sc.piston_area, rotation=an.rotation)
    smap = growth_map(brake, mus, "stiffness_scale", scales, rotation=an.rotation)
    mmap = _modulus_map(sc, mus, sc.axis("pad_modulus_scales", log=True), an.rotation)
    sweep = mu_sweep(brake, mus, rotation=an.rotation, band_hz=tuple(an.band_hz))
    t_maps = time.perf_counter() - t2
    title = (
        f"{sc.name}: p = {sc.get('load').pressure / 1e6:g} MPa (F = {brake.static_load:.0f} N), "
        f"{sc.get('drive').speed_rpm:g} rev/min, {brake.n_nodes} contact nodes, {brake.n} modes"
    )
    summary = {
        "scenario": sc.name,
        "description": sc.description,
        "cea": report,
        "clamp_force_N": brake.static_load,
        "piston_area_m2": sc.piston_area,
        "pressure_map": {
            "pressure_Pa": pressures,
            "mu": mus,
            "unstable_points": int((pmap["unstable_count"] > 0).sum()),
        },
        "stiffness_map": {"scale": scales, "mu": mus, "unstable_points": int((smap["unstable_count"] > 0).sum())},
        "pad_modulus_map": {
            "scale": mmap["pad_modulus_scale"],
            "mu": mus,
            "unstable_points": int((mmap["unstable_count"] > 0).sum()),
        },
        "timings_s": {"build": t_build, "cea": t_cea, "maps": t_maps},
    }
    with atomic_folder(out) as tmp:
        tmp = Path(tmp)
        shapes, titles = _shapes(brake, report, mu, an.rotation, an.plot_modes)
        if shapes:
            plot_mode_shapes(shapes, titles, tmp / "mode_shapes.png", title)
        plot_pressure(brake, tmp / "pressure.png", title)
        plot_growth_map(pmap, tmp / "map_pressure_mu.png", "brake pressure [MPa]", 1.0 / sc.piston_area / 1e6, title)
        plot_growth_map(smap, tmp / "map_stiffness_mu.png", "contact stiffness factor [-]", 1.0, title, log=True)
        plot_growth_map(
            mmap, tmp / "map_pad_modulus_mu.png", "friction material modulus factor [-]", 1.0, title, log=True
        )
        plot_lock_in(sweep, tmp / "lock_in.png", title)
        _write_modes(tmp / "modes.csv", report)
        _write_map(tmp / "map_pressure_mu.csv", pmap, "pressure", 1.0 / sc.piston_area, "Pa")
        _write_map(tmp / "map_stiffness_mu.csv", smap, "stiffness_scale", 1.0, "1")
        _write_map(tmp / "map_pad_modulus_mu.csv", mmap, "pad_modulus_scale", 1.0, "1")
        with (tmp / "lock_in.csv").open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["mu", "frequency_hz", "real_part_per_s"])
            for i, m in enumerate(sweep["mu"]):
                for f, r in zip(sweep["frequency_hz"][i], sweep["real_part_per_s"][i]):
                    if np.isfinite(f):
                        w.writerow([f"{m:.6g}", f"{f:.6g}", f"{r:.6g}"])
        (tmp / "summary.json").write_text(json.dumps(summary, indent=1, default=json_default))
    return summary
