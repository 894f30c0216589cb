"""Benchmark of the harmonic-balance limit cycle against the time integration (same process).

Default scenario (``scenarios/fig5_5_tuned.toml``). Measured:

* ``ti_s``: the exponential solver from the scenario's start to ``--ti-stop`` s of simulated time (the
  build-up reaches the limit cycle's amplitude within 1 % by ~0.15 s; 0.2 s by default), wall time
  of ``simulate``;
* ``hb_s``: one limit cycle by HB from scratch (CEA, Hopf point, one-harmonic branch, harmonic
  homotopy, convergence check, Floquet multipliers), ``limit_cycle``;
* ``hb_point_s``: one limit cycle warm-started on a continuation (the speed branch's time per
  point without its amplitude and Floquet multipliers; ``hb_point_floquet_s`` with them);
* ``continuation_s``: a continuation in the drive speed of ``--points`` points at the first
  harmonic level (H = 8, whose cycle is within the accuracy targets: ``point_*_error_pct``),
  ``--points // 2`` each way from the scenario's speed within 0.5..40 rev/min (``points``
  counts both and the start; ``speed_min_rpm``, ``speed_max_rpm`` the range they cover);
* errors of the HB cycle against the time integration run 0.5 s (frequency, fundamental amplitude
  of the disc's out-of-plane velocity at the contact), and the harmonics used.

    .venv/bin/python benchmarks/bench_limit_cycle.py [--points 40] [--ti-stop 0.2]

Ends with ``RESULT hb_s=... hb_point_s=... hb_point_floquet_s=... ti_s=... ratio_scratch=...
ratio_point=... continuation_s=... points=... speed_min_rpm=... speed_max_rpm=...
frequency_error_pct=... amplitude_error_pct=... point_frequency_error_pct=...
point_amplitude_error_pct=... harmonics=...`` (ratio = ti_s / hb time: above 1 the HB is faster).
"""
from __future__ import annotations

import argparse
import os
import time
from dataclasses import replace
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from brakesqueal.analysis.continuation import ContinuationOptions  # noqa: E402
from brakesqueal.analysis.limit_cycle import LimitCycleOptions, limit_cycle  # noqa: E402
from brakesqueal.analysis.limit_cycle_branch import continue_limit_cycle  # noqa: E402
from brakesqueal.assembly.monolithic import simulate  # noqa: E402
from brakesqueal.scenario import load_scenario  # noqa: E402
from brakesqueal.studies.run.limit_cycle_study import time_integration_cycle  # noqa: E402

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "fig5_5_tuned.toml"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=40)
    ap.add_argument("--ti-stop", type=float, default=0.2)
    args = ap.parse_args()
    sc = load_scenario(SCENARIO)
    system = sc.build_system()
    t0 = time.perf_counter()
    simulate(system, replace(sc.simulation_options(False), stop_time=args.ti_stop))
    ti_s = time.perf_counter() - t0
    print(f"time integration to {args.ti_stop:g} s: {ti_s:.3f} s wall")
    t0 = time.perf_counter()
    lc = limit_cycle(system)
    hb_s = time.perf_counter() - t0
    print(f"HB from scratch: {hb_s:.2f} s, H = {lc.solution.layout.harmonics}, {lc.frequency_hz:.4f} Hz, "
          f"amplitude {lc.amplitude:.6g} m/s; levels {[(r[0], round(r[5], 2)) for r in lc.convergence]}")
    ref = time_integration_cycle(system, sc)
    f_err = 100 * (lc.frequency_hz / ref["frequency_hz"] - 1)
    a_err = 100 * (lc.amplitude / ref["fundamental_amplitude"] - 1)
    print(f"against the exponential solver run {ref['stop_time_s']:g} s: frequency {f_err:+.5f} %, "
          f"amplitude {a_err:+.4f} %")
    f8, a8 = lc.convergence[0][2], lc.convergence[0][3]
    pf_err, pa_err = 100 * (f8 / ref["frequency_hz"] - 1), 100 * (a8 / ref["fundamental_amplitude"] - 1)
    print(f"first level H = {lc.convergence[0][0]} (the branch's): frequency {pf_err:+.5f} %, "
          f"amplitude {pa_err:+.4f} %")
    half = max(args.points // 2, 1)
    opts = LimitCycleOptions(continuation=ContinuationOptions(step=0.05, max_step=2.0, max_points=half))
    t0 = time.perf_counter()
    br = continue_limit_cycle(system, lc.levels[0], "speed_rpm", (0.5, 40.0), opts, floquet_samples=64)
    cont_s = time.perf_counter() - t0
    n = len(br.points)
    p = [q.parameter for q in br.points]
    print(f"continuation in speed: {n} points, {min(p):.3g}..{max(p):.3g} rev/min, {cont_s:.2f} s "
          f"({br.floquet_time_s:.2f} s of it amplitudes and Floquet multipliers), H = {br.harmonics}; "
          f"stable points {sum(q.stable for q in br.points)}")
    point_s, point_fl_s = (cont_s - br.floquet_time_s) / n, cont_s / n
    print(f"ratios (time integration / HB): from scratch {ti_s / hb_s:.4f}, per continuation point "
          f"{ti_s / point_s:.3f} ({ti_s / point_fl_s:.3f} with the Floquet multipliers)")
    print(f"RESULT hb_s={hb_s:.3f} hb_point_s={point_s:.4f} hb_point_floquet_s={point_fl_s:.4f} ti_s={ti_s:.3f} "
          f"ratio_scratch={ti_s / hb_s:.4f} ratio_point={ti_s / point_s:.3f} continuation_s={cont_s:.2f} points={n} "
          f"speed_min_rpm={min(p):.3f} speed_max_rpm={max(p):.3f} frequency_error_pct={f_err:.5f} "
          f"amplitude_error_pct={a_err:.4f} point_frequency_error_pct={pf_err:.5f} "
          f"point_amplitude_error_pct={pa_err:.4f} harmonics={lc.solution.layout.harmonics}")


if __name__ == "__main__":
    main()
