"""Benchmark: sweeps on Dask, on LocalClusters of 1 and 2 worker processes in one run.

cea        a Monte Carlo of ``--cea-samples`` points (default 2000) around the default scenario,
           the axes of scenarios/sweep_mc_friction_stiffness.toml (friction coefficient normal,
           k_n and c_n uniform over the Sec. 7.3 ranges), random design, CEA per point
nonlinear  a 4 x 4 grid of speed (1-24 rev/min) x static load (40-130 N), nonlinear model with the
           exponential solver, ``--stop-time`` (default 0.1 s) from the static equilibrium per point

Each cluster is started and warmed up first (every worker builds the base system once; the
warm-up is reported, not counted); the rates are points over the wall time of the evaluation.
``scaling_2_workers`` = CEA rate on 2 workers / on 1 (goal >= 1.8: on a loaded machine it
measures the cores the run got, so the load average before and after is printed as well, and
the CPU time per point measured inside the workers). ``worker_memory_mb``: the largest resident
set of a worker after its runs. Ends with one line: RESULT name=value ...
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from brakesqueal.studies.sweep.run import BLAS_ENV, run_sweep
from brakesqueal.studies.sweep.spec import parse_sweep
from brakesqueal.studies.sweep.store import SweepStore

SCEN = Path(__file__).resolve().parents[1] / "scenarios"
MC_AXES = [
    {"key": "contact.friction.dynamic_coefficient", "distribution": "normal", "mean": 0.15, "std": 0.015},
    {"key": "contact.normal_stiffness_per_length", "distribution": "uniform", "low": 2.3e9, "high": 2.9e9},
    {"key": "contact.normal_damping_per_length", "distribution": "uniform", "low": 15e3, "high": 19e3},
]


def _specs(samples: int, stop_time: float):
    cea = parse_sweep(
        {
            "name": "bench_cea",
            "base": "fig5_5_tuned.toml",
            "analysis": "cea",
            "design": "random",
            "samples": samples,
            "seed": 11,
            "band_hz": [2000.0, 3500.0],
            "chunk_size": 16,
            "axis": MC_AXES,
        },
        str(SCEN),
    )
    nonlinear = parse_sweep(
        {
            "name": "bench_nonlinear",
            "base": "fig5_5_tuned.toml",
            "analysis": "nonlinear",
            "band_hz": [2000.0, 3500.0],
            "chunk_size": 1,
            "set": {"simulation": {"stop_time": stop_time, "sample_rate": 50000.0, "chunks": 4}},
            "axis": [
                {"key": "drive.speed_rpm", "values": [1.0, 4.0, 12.0, 24.0]},
                {"key": "load.static_load", "values": [40.0, 70.0, 98.0, 130.0]},
            ],
        },
        str(SCEN),
    )
    return cea, nonlinear


def _rss_mb() -> float:
    import psutil

    return psutil.Process().memory_info().rss / 2**20


def _run(spec, address: str, folder: Path) -> dict:
    s = run_sweep(spec, folder, scheduler=address, progress=False, plots=False)
    table = SweepStore(folder / "points", spec).read()
    cpu = np.array([c for c in table.column("cpu_s").to_pylist() if c is not None])
    n = s["points_stored"]
    if s["points_failed"]:
        print(f"  {spec.name}: {s['points_failed']} points failed, e.g. {s['errors_first'][:2]}", flush=True)
    return {
        "points": n,
        "failed": s["points_failed"],
        "wall_s": s["timings_s"]["evaluate_s"],
        "rate": n / s["timings_s"]["evaluate_s"],
        "cpu_per_point_s": float(cpu.mean()),
    }


def bench(workers: int, specs, tmp: Path) -> dict:
    from distributed import Client, LocalCluster

    from brakesqueal.studies.sweep.points import warm_up
    from brakesqueal.studies.sweep.run import payload_of

    t0 = time.perf_counter()
    cluster = LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0", env=BLAS_ENV
    )
    client = Client(cluster)
    try:
        client.run(warm_up, payload_of(specs[0]))
        t_warm = time.perf_counter() - t0
        out = {"warm_up_s": t_warm}
        for name, spec in zip(("cea", "nonlinear"), specs):
            out[name] = _run(spec, cluster.scheduler_address, tmp / f"{name}_{workers}")
        out["worker_memory_mb"] = max(client.run(_rss_mb).values())
    finally:
        client.close()
        cluster.close()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cea-samples", type=int, default=2000, help="Monte Carlo points (default 2000)")
    ap.add_argument("--stop-time", type=float, default=0.1, help="simulated time per nonlinear point [s]")
    args = ap.parse_args()
    specs = _specs(args.cea_samples, args.stop_time)
    load0 = os.getloadavg()
    res = {}
    with tempfile.TemporaryDirectory(prefix="bench_sweep.") as tmp:
        for w in (1, 2):
            res[w] = bench(w, specs, Path(tmp))
            r = res[w]
            print(
                f"{w} worker(s): warm-up {r['warm_up_s']:.1f} s; cea {r['cea']['points']} points in "
                f"{r['cea']['wall_s']:.1f} s = {r['cea']['rate']:.2f} /s "
                f"({1e3 * r['cea']['cpu_per_point_s']:.1f} ms CPU "
                f"per point); nonlinear {r['nonlinear']['points']} points in {r['nonlinear']['wall_s']:.1f} s = "
                f"{r['nonlinear']['rate']:.3f} /s ({r['nonlinear']['cpu_per_point_s']:.2f} s CPU per point, "
                f"{r['cea']['failed'] + r['nonlinear']['failed']} failed); "
                f"worker memory {r['worker_memory_mb']:.0f} MB",
                flush=True,
            )
    load1 = os.getloadavg()
    scaling = res[2]["cea"]["rate"] / res[1]["cea"]["rate"]
    nl_scaling = res[2]["nonlinear"]["rate"] / res[1]["nonlinear"]["rate"]
    print(f"load average (1 min) {load0[0]:.1f} before, {load1[0]:.1f} after, on {os.cpu_count()} cores")
    print(
        f"RESULT cea_points_per_s={res[2]['cea']['rate']:.2f} scaling_2_workers={scaling:.2f} "
        f"worker_memory_mb={max(r['worker_memory_mb'] for r in res.values()):.0f} "
        f"cea_points_per_s_1_worker={res[1]['cea']['rate']:.2f} "
        f"nonlinear_points_per_s={res[2]['nonlinear']['rate']:.3f} "
        f"nonlinear_scaling_2_workers={nl_scaling:.2f} cea_samples={args.cea_samples} "
        f"load_before={load0[0]:.1f} load_after={load1[0]:.1f}"
    )


if __name__ == "__main__":
    main()
