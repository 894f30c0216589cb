"""Benchmark of the disc-brake CEA (scenarios/disc_brake_generic.toml): model build against
eigen-solve, in this one process.

  build      disc (Kirchhoff plate roots, first call), the two FE pads (hex20 assembly, ARPACK shift-invert,
             Rayleigh-Ritz), the DiscBrake (contact rows, static active-set solve)
  project    brakesqueal.analysis.disc_brake.brake_cea: cea() on (M, C, K) (scipy eig, dominant
             coordinates) plus the eigenvectors for the body participation
  baseline   scipy.linalg.eig of the dense first-order state matrix (eigenvalues + vectors),
             and numpy.linalg.eigvals (eigenvalues only, what the maps use per point)
  map        growth_map over mu x clamp force: per-point cost (static state solved per force)

Wall times are medians of ``--repeat`` runs; the machine may be shared (``uptime`` printed).

    .venv/bin/python benchmarks/bench_disc_brake_cea.py [--mesh NR NT] [--repeat 3]

Last line: ``RESULT build_s=... pads_s=... assembly_s=... cea_s=... eig_s=... eigvals_s=...
cea_over_eig=... build_over_eig=... map_point_s=... states=... nodes=...``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

import numpy as np
from scipy import linalg

from brakesqueal._linalg import first_order
from brakesqueal.analysis.disc_brake import brake_cea, growth_map
from brakesqueal.scenario.disc_brake import load_disc_brake_scenario

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "disc_brake_generic.toml"


def timed(fn, repeat: int):
    walls, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - t0)
    return out, statistics.median(walls)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mesh", nargs=2, type=int, default=None, help="pad elements (radial, angular)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    sc = load_disc_brake_scenario(SCENARIO)
    mesh = tuple(args.mesh) if args.mesh else (None, None)
    disc, t_disc = timed(sc.build_disc, 1)  # once: the plate's roots are cached after the first call
    pads, t_pads = timed(lambda: sc.build_pads(*mesh), args.repeat)
    brake, t_asm = timed(lambda: sc.build(pads=pads, disc=disc), args.repeat)
    mu = float(brake.contact.friction.mu(np.array(1.0)))
    A = first_order(*brake.linear_matrices(mu, brake.drive.speed(0.0)))
    report, t_cea = timed(lambda: brake_cea(brake), args.repeat)
    _, t_eig = timed(lambda: linalg.eig(A), args.repeat)
    _, t_vals = timed(lambda: np.linalg.eigvals(A), args.repeat)
    mus, forces = np.linspace(0.0, 0.8, 9), brake.static_load * np.array([0.5, 1.0, 2.0])
    _, t_map = timed(lambda: growth_map(brake, mus, "clamp_force", forces), 1)
    build = t_disc + t_pads + t_asm
    per_point = t_map / (mus.size * forces.size)
    print(f"load: {os.getloadavg()[0]:.2f} (1-min average, the machine may be shared)")
    print(
        f"model: {brake.nd} disc + {brake.np_} pad modes, {2 * brake.n} states, {brake.n_nodes} contact nodes "
        f"({int(brake.active.sum())} active); {report['unstable_count']} unstable at mu = {mu:g}"
    )
    print(f"build  disc {t_disc:.3f} s, pads {t_pads:.3f} s, assembly + static {t_asm:.3f} s = {build:.3f} s")
    print(
        f"eigen  brake_cea {t_cea:.4f} s, scipy eig {t_eig:.4f} s (ratio {t_cea / t_eig:.2f}), "
        f"eigvals {t_vals:.4f} s; build / eig = {build / t_eig:.1f}"
    )
    print(f"map    {per_point * 1e3:.2f} ms per point ({mus.size} x {forces.size})")
    print(
        f"RESULT build_s={build:.4g} pads_s={t_pads:.4g} assembly_s={t_asm:.4g} cea_s={t_cea:.4g} "
        f"eig_s={t_eig:.4g} eigvals_s={t_vals:.4g} cea_over_eig={t_cea / t_eig:.3g} "
        f"build_over_eig={build / t_eig:.3g} map_point_s={per_point:.4g} states={2 * brake.n} "
        f"nodes={brake.n_nodes}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
