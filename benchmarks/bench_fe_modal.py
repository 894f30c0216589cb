"""Benchmark: the Ch. 4 disc in full 3D hex20 against its Fourier reduction; the Table 3.1 disc.

full3d  = the thesis' Ch. 4 disc mesh, 16 x 120 x 4 hex20, bore clamped, E 212 GPa
          (brakesqueal.fe.disc3d): vectorised assembly, shift-invert block Krylov on the
          fastest installed factorisation (``FAST_SOLVER``), 56 eigenpairs to 20 kHz, canonical
          double modes; compared mode by mode (order, rank) with
fourier = the Fourier reduction of the same cross-section (the baseline, same process).
table31 = the first 40 modes of Table 3.1 by the Fourier path (thesis mesh 10 x 120 x 4).
``--backends``: factor time, one 16-vector block solve and the process' peak RSS of each
installed backend on the Ch. 4 matrix, each in a fresh subprocess (its own VmHWM; Linux), (superlu only with
``--with-superlu``: ~100 s and ~6.7 GB). ``--plain-circ N``: also the plain path (scipy eigsh
with its default SuperLU) on a 10 x N x 4 Table 3.1 ring.
Peak memory = the process' maximum resident set size after the phase (full3d runs first).
Ends with one line: RESULT name=value ...
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time

import numpy as np

from brakesqueal.fe.disc3d import FAST_SOLVER, compare_with_fourier, solve_disc_3d
from brakesqueal.fe.eigen import available_backends
from brakesqueal.fe.fourier import solve_fourier
from brakesqueal.fe.geometry import CH4_DISC, DISC_CH4, STEEL_CH3, TABLE_3_1_DISC, AnnularDisc, disc_section
from brakesqueal.fe.solid import revolve, solve_solid
from brakesqueal.fe.tables import thesis_table

_BACKEND_PROBE = """
import json, sys, time
import numpy as np
from brakesqueal.fe.eigen import factorize
from brakesqueal.fe.geometry import CH4_DISC, DISC_CH4, disc_section
from brakesqueal.fe.solid import revolve
m = revolve(disc_section(CH4_DISC), DISC_CH4)
free = np.setdiff1d(np.arange(m.n_dofs), m.fixed)
A = (m.K[free][:, free] + (2 * np.pi * 10.0) ** 2 * m.M[free][:, free]).tocsr()
del m
t = time.perf_counter(); solve = factorize(A, sys.argv[1]); tf = time.perf_counter() - t
B = np.random.default_rng(0).standard_normal((A.shape[0], 16))
t = time.perf_counter(); X = solve(B); ts = time.perf_counter() - t
res = float(np.linalg.norm(A @ X - B) / np.linalg.norm(B))
hwm = [l for l in open("/proc/self/status") if l.startswith("VmHWM")][0].split()[1]
print(json.dumps({"factor_s": tf, "block16_s": ts, "residual": res, "peak_rss_mb": int(hwm) / 1024}))
"""


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _backends(with_superlu: bool) -> None:
    for b in available_backends():
        if b == "superlu" and not with_superlu:
            continue
        out = subprocess.run([sys.executable, "-c", _BACKEND_PROBE, b], capture_output=True, text=True, check=True)
        r = json.loads(out.stdout.strip().splitlines()[-1])
        print(
            f"backend {b:8s}: factor {r['factor_s']:.1f} s, 16-vector block solve {r['block16_s']:.2f} s, "
            f"residual {r['residual']:.1e}, peak RSS {r['peak_rss_mb']:.0f} MB"
        )


def _plain(circ: int) -> str:
    d = AnnularDisc(circumferential_elements=circ)
    t0 = time.perf_counter()
    model = revolve(disc_section(d), STEEL_CH3)
    same = solve_fourier(disc_section(d), STEEL_CH3, n_modes=40)
    n_eig = int(np.sum(same.multiplicity()))
    plain = solve_solid(model, n_eig)
    t = time.perf_counter() - t0
    gap = np.max(np.abs(plain.frequencies_hz / np.repeat(same.frequencies_hz, same.multiplicity())[:n_eig] - 1)) * 100
    print(
        f"plain: Table 3.1 ring 10x{circ}x4 ({model.n_dofs} DOFs), scipy eigsh + SuperLU, {n_eig} eigenpairs "
        f"in {t:.1f} s; gap to the Fourier path {gap:.2f} %"
    )
    return f" plain_circ={circ} plain_s={t:.1f} plain_gap_pct={gap:.2f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--backends", action="store_true", help="measure each installed factorisation backend")
    ap.add_argument("--with-superlu", action="store_true", help="include scipy's SuperLU in --backends")
    ap.add_argument("--plain-circ", type=int, default=0, help="also the plain 3D path on a 10 x N x 4 ring")
    args = ap.parse_args()

    t0 = time.perf_counter()
    three = solve_disc_3d(CH4_DISC, DISC_CH4, 56, FAST_SOLVER)
    t_3d = time.perf_counter() - t0
    rss_3d = _rss_mb()
    n_dofs = three.modes.model.n_dofs
    t0 = time.perf_counter()
    four = solve_fourier(disc_section(CH4_DISC), DISC_CH4, max_frequency=20000.0)
    t_four = time.perf_counter() - t0
    order, rank, ref, diff = compare_with_fourier(three, four)
    worst = int(np.argmax(np.abs(diff)))
    c4 = np.abs(diff) / ((order + 1) * 2 * np.pi / 120) ** 4
    backend = available_backends()[-1] if FAST_SOLVER.backend == "auto" else FAST_SOLVER.backend
    print(
        f"full3d : Ch. 4 disc 16x120x4 hex20, {n_dofs} DOFs, {three.order.size} eigenpairs "
        f"(< {three.modes.frequencies_hz.max():.1f} Hz) in {t_3d:.1f} s, peak RSS {rss_3d:.0f} MB "
        f"({backend}, block {FAST_SOLVER.block})"
    )
    print(f"fourier: the same section, {int(np.sum(four.multiplicity()))} eigenpairs below 20 kHz in {t_four:.2f} s")
    print(
        f"largest difference {diff[worst] * 100:.4f} % at order {order[worst]} rank {rank[worst]} "
        f"({ref[worst]:.2f} Hz); |diff| / ((n + 1) dtheta)^4 in [{c4.min():.4f}, {c4.max():.4f}]"
    )
    t0 = time.perf_counter()
    ref31 = np.array([r["frequency_hz"] for r in thesis_table("3.1")])
    fast = solve_fourier(disc_section(TABLE_3_1_DISC), STEEL_CH3, n_modes=40)
    t_31 = time.perf_counter() - t0
    err31 = np.max(np.abs(fast.frequencies_hz / ref31 - 1)) * 100
    print(f"table31: Fourier path, 40 modes in {t_31:.2f} s, worst error vs Table 3.1 {err31:.3f} %")
    if args.backends:
        _backends(args.with_superlu)
    extra = _plain(args.plain_circ) if args.plain_circ else ""
    print(
        f"RESULT full3d_dofs={n_dofs} full3d_modes={three.order.size} full3d_s={t_3d:.1f} "
        f"full3d_peak_rss_mb={rss_3d:.0f} full3d_backend={backend} fourier_s={t_four:.2f} "
        f"full3d_over_fourier={t_3d / t_four:.0f} max_diff_to_fourier_pct={np.abs(diff).max() * 100:.4f} "
        f"table31_s={t_31:.2f} table31_worst_error_pct={err31:.3f}{extra}"
    )


if __name__ == "__main__":
    main()
