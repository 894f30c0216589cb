"""Benchmark: the first 40 modes of the Table 3.1 disc (10 x 120 x 4 hex20, clamped bore).

fast  = Fourier path (one 10 x 4 Q8 cross-section per Fourier order, dense eigh), thesis mesh;
plain = straightforward full 3D scikit-fem hex20 + scipy eigsh shift-invert (default SuperLU),
        run in the same process on a coarser ring (``--plain-circ`` elements around, default
        30, i.e. a quarter of the 157k DOFs) because the thesis mesh needs ~9 min and ~11 GB
        (not run by this benchmark).
Peak memory = the process' maximum resident set size after each phase (fast runs first).
Ends with one line: RESULT name=value ...
"""
from __future__ import annotations

import argparse
import resource
import time

import numpy as np

from brakesqueal.fe.fourier import solve_fourier
from brakesqueal.fe.geometry import STEEL_CH3, TABLE_3_1_DISC, AnnularDisc, disc_section
from brakesqueal.fe.solid import revolve, solve_solid
from brakesqueal.fe.tables import thesis_table


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--plain-circ", type=int, default=30, help="elements around for the plain 3D run")
    args = ap.parse_args()
    ref = np.array([r["frequency_hz"] for r in thesis_table("3.1")])

    t0 = time.perf_counter()
    fast = solve_fourier(disc_section(TABLE_3_1_DISC), STEEL_CH3, n_modes=40)
    t_fast = time.perf_counter() - t0
    rss_fast = _rss_mb()
    err_fast = np.max(np.abs(fast.frequencies_hz / ref - 1)) * 100

    d = AnnularDisc(circumferential_elements=args.plain_circ)
    t0 = time.perf_counter()
    model = revolve(disc_section(d), STEEL_CH3)
    n_eig = int(np.sum(fast.multiplicity()))  # 40 distinct modes = this many 3D eigenpairs
    plain = solve_solid(model, n_eig)
    t_plain = time.perf_counter() - t0
    rss_plain = _rss_mb()
    same_mesh = solve_fourier(disc_section(d), STEEL_CH3, n_modes=40)
    f_same = np.repeat(same_mesh.frequencies_hz, same_mesh.multiplicity())[:n_eig]
    gap = np.max(np.abs(plain.frequencies_hz / f_same - 1)) * 100
    print(f"fast : Fourier path, thesis mesh 10x120x4, 40 modes in {t_fast:.2f} s, peak RSS {rss_fast:.0f} MB, "
          f"worst error vs Table 3.1 {err_fast:.3f} %")
    print(f"plain: full 3D hex20, 10x{args.plain_circ}x4 ({model.n_dofs} DOFs), {n_eig} eigenpairs in "
          f"{t_plain:.1f} s, peak RSS {rss_plain:.0f} MB; max gap to the Fourier path on the same mesh "
          f"{gap:.2f} % (theta interpolation)")
    print(f"RESULT fast_s={t_fast:.2f} fast_peak_rss_mb={rss_fast:.0f} fast_worst_error_pct={err_fast:.3f} "
          f"plain_circ={args.plain_circ} plain_dofs={model.n_dofs} plain_s={t_plain:.1f} "
          f"plain_peak_rss_mb={rss_plain:.0f} plain_vs_fourier_gap_pct={gap:.2f} "
          f"speedup_vs_coarse_plain={t_plain / t_fast:.0f}")


if __name__ == "__main__":
    main()
