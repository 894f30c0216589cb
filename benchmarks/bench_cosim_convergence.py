"""Convergence study of the co-simulation: the default squeal scenario (Fig. 5.5
case) through the five FMUs, at several communication steps H with each coupling method,
against the monolithic reference run in the same process (LSODA, rtol 1e-7, analytic
Jacobian) and the CEA eigenvalue of the same scenario.

The run starts from the steady sliding equilibrium (``initial_state = "sliding"``, 1e-6 m/s
pin-tip perturbation): from there the build-up grows at the linearised rate (the monolithic
model matches the CEA eigenvalue to 0.5 %), so the growth rate can be judged against the
eigenvalue; it then saturates into the limit cycle by ~0.2 s. Metrics, as ``brakesqueal
run`` computes them (``analysis.signals.squeal_metrics`` on the disc velocity at the
contact centre): squeal frequency error against the monolithic run, growth-rate error
against the CEA eigenvalue, limit-cycle amplitude error against the monolithic run, FMU
calls and wall time. "Accurate" = frequency within 0.2 %, growth within 5 %, amplitude
within 3 % (the goal).

libcosim: the same scenario exported as an SSP package (``cosim.ssp_export``:
initial state, every parameter) and run by libcosim from the package: its plain fixed-step
master (``libcosim``, step H) and its ECCO algorithm (``ecco``: energy-conservation-based
step control with power bonds on every contact node's force / velocity pairs; rows by
ECCO tolerance, H = the mean step it took); and ``libcosim_predictive``: the fixed-step master
with the PredictiveFrictionInterface package (``cosim.predictive_system``: the stiff loop inside the
interface), the formulation a plain master carries at 10 us.

A window shorter than ~0.25 s (e.g. ``--stop-time 0.1``, the stored record with the
libcosim rows, docs/cosim_convergence_0p1s.json) holds the build-up only: the growth rate is
judged as before, but "amplitude" is then the envelope at the end of the window, which any
growth-rate error e moves by about e * lambda * T (0.7 % of 70 1/s over 0.1 s: 5 %).

Usage: ``python benchmarks/bench_cosim_convergence.py [--stop-time 0.5] [--quick]``.
Writes ``benchmarks/results/cosim_convergence.json`` (updated after every run) and
``.png``; prints a table and ends with one ``RESULT`` line. ``--report --record
docs/cosim_convergence.json`` re-plots a stored record (signed errors) without running.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

from brakesqueal.analysis.signals import squeal_metrics
from brakesqueal.assembly.monolithic import simulate
from brakesqueal.cosim.master import CosimOptions, cosimulate
from brakesqueal.cosim.ssp_export import export_ssp
from brakesqueal.cosim.ssp_run import EccoSettings, run_libcosim
from brakesqueal.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results"
GRID = {
    "jacobi": (0.5e-6, 1e-6, 2e-6, 5e-6),
    "gauss_seidel": (1e-6, 2e-6, 5e-6),
    "implicit": (5e-6, 10e-6, 20e-6, 25e-6, 50e-6),
}
QUICK = {"jacobi": (1e-6, 5e-6), "gauss_seidel": (2e-6,), "implicit": (25e-6, 50e-6)}
# libcosim from the SSP: fixed steps [s]; ECCO: relative = absolute power tolerance, steps 0.1-10 us
# libcosim_predictive: libcosim's fixed-step master with the PredictiveFrictionInterface package
LIBCOSIM = {
    "libcosim": (1e-6, 2e-6, 5e-6, 10e-6),
    "ecco": (1e-4, 1e-6, 1e-8),
    "libcosim_predictive": (10e-6, 20e-6, 50e-6),
}
LIBCOSIM_QUICK = {"libcosim": (5e-6, 10e-6), "ecco": (1e-6,), "libcosim_predictive": (10e-6,)}
PER_STEP = {
    "jacobi": 0.2e-3,
    "gauss_seidel": 0.3e-3,
    "implicit": 1.5e-3,
    "libcosim": 7e-3,
    "ecco": 7e-3,
    "libcosim_predictive": 30e-3,
}  # [s] per communication step, measured
METHODS = ("jacobi", "gauss_seidel", "implicit", "libcosim", "ecco", "libcosim_predictive")
GOAL = {"frequency_pct": 0.2, "growth_pct": 5.0, "amplitude_pct": 3.0}  # accuracy goal of the co-simulation


def _metrics(t, v):
    m = squeal_metrics(t, v)
    return {
        "frequency_hz": m.squeal_frequency_hz,
        "growth_per_s": m.growth_rate_per_s,
        "amplitude": m.limit_cycle_amplitude,
    }


def _pct(a, b):
    return None if a is None or b is None else float(100.0 * (a - b) / abs(b))


def _grid(args, record: dict, path: Path) -> dict:
    """The runs to do, {method: steps}: the default grid, or ``--runs`` less those already in the
    record (merged from the existing record at ``path`` and the ``--seed-record``)."""
    grid = dict(QUICK if args.quick else GRID)
    if not args.no_libcosim:
        grid.update(LIBCOSIM_QUICK if args.quick else LIBCOSIM)
    if not args.runs:
        return grid
    old = json.loads(path.read_text()) if path.is_file() else {}
    if old.get("stop_time_s") == args.stop_time:
        record["runs"] = [r for r in old.get("runs", []) if not r.get("skipped")]
    grid = {}
    for item in args.runs.split(","):
        method, h = item.split(":")
        grid.setdefault(method, ())
        grid[method] += (float(h),)
    if args.seed_record:  # its rows where neither the existing record nor --runs has one
        seed = json.loads(args.seed_record.read_text())
        have = {(r["method"], r["step_s"]) for r in record["runs"]} | {(m, h) for m, hs in grid.items() for h in hs}
        if seed.get("stop_time_s") == args.stop_time:
            record["runs"] += [
                r for r in seed["runs"] if not r.get("skipped") and (r["method"], r["step_s"]) not in have
            ]
    done = {(r["method"], r["step_s"]) for r in record["runs"]}
    return {m: tuple(h for h in hs if (m, h) not in done) for m, hs in grid.items()}


def _one_run(sc, method: str, h: float, stop: float, packages: dict):
    """(row, t, v) of one run: libcosim / ECCO from the SSP package (exported once per interface
    kind into ``packages``) or our master."""
    if method in ("libcosim", "ecco", "libcosim_predictive"):
        kind = "predictive" if method == "libcosim_predictive" else "direct"
        if kind not in packages:
            packages[kind] = export_ssp(
                sc, OUT / f"cosim_convergence_{kind}.ssp", ROOT / "fmus", with_ldv=False, interface=kind
            )
        return _libcosim_run(packages[kind], method, h, stop)
    w0 = time.perf_counter()
    r = cosimulate(sc, CosimOptions(method=method, step=h, progress=False, with_ldv=False, fmu_dir=str(ROOT / "fmus")))
    wall = time.perf_counter() - w0
    row = {
        "method": method,
        "step_s": h,
        "wall_time_s": wall,
        "cpu_time_s": r.cpu_time_s,
        "fmu_calls": int(sum(r.fmu_calls.values())),
        "substeps": r.substeps,
        "calls_per_step": r.loop_calls / max(r.steps, 1),
        "cpu_per_step_ms": 1e3 * r.cpu_time_s / max(r.steps, 1),
        "diverged": r.diverged or None,
    }
    return row, r.t, r.channels["disc_normal_velocity"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stop-time", type=float, default=0.5)
    ap.add_argument("--quick", action="store_true", help="fewer steps (for a look, not the record)")
    ap.add_argument("--no-libcosim", action="store_true", help="only our master's methods")
    ap.add_argument("--max-wall", type=float, default=900.0, help="skip a run projected to take longer [s]")
    ap.add_argument("--report", action="store_true", help="only print the table, plot and RESULT of the record")
    ap.add_argument(
        "--record",
        type=Path,
        default=OUT / "cosim_convergence.json",
        help="record to report on with --report (e.g. docs/cosim_convergence.json); the plot goes next to it",
    )
    ap.add_argument(
        "--runs",
        help="only these runs, e.g. 'jacobi:5e-7,implicit:2e-5'; merged into the existing record (same stop time)",
    )
    ap.add_argument(
        "--seed-record",
        type=Path,
        help="with --runs: the other runs taken from this stored record "
        "(e.g. docs/cosim_convergence.json, same stop time) where the existing record has none "
        "(the runs of --runs are run)",
    )
    args = ap.parse_args(argv)
    path = OUT / "cosim_convergence.json"
    if args.report:
        path = args.record
        record = json.loads(path.read_text())
        for row in sorted(record["runs"], key=lambda r: (r["method"], r["step_s"])):
            if "skipped" not in row:
                print(_line(row))
        return _summarise(record, path)
    sc = load_scenario(ROOT / "scenarios" / "fig5_5_tuned.toml")
    sc = dataclasses.replace(
        sc, simulation=dataclasses.replace(sc.simulation, initial_state="sliding", stop_time=args.stop_time)
    )
    OUT.mkdir(parents=True, exist_ok=True)
    record = {"scenario": "fig5_5_tuned, initial_state = sliding", "stop_time_s": args.stop_time, "runs": []}
    record["reference"] = _reference(sc)
    grid = _grid(args, record, path)
    packages = {}
    for method, steps in grid.items():
        for h in steps:
            n_steps = args.stop_time / (h if method != "ecco" else 2e-6)  # ECCO: about 2 us measured
            per_step = PER_STEP[method]  # measured
            if n_steps * per_step > args.max_wall:
                row = {"method": method, "step_s": h, "skipped": f"projected {n_steps * per_step:.0f} s"}
                record["runs"].append(row)
                print(f"{method:13s} H = {h * 1e6:5.1f} us: skipped ({row['skipped']})")
                continue
            row, t, v = _one_run(sc, method, h, args.stop_time, packages)
            _judge(row, t, v, record["reference"])
            record["runs"].append(row)
            path.write_text(json.dumps(record, indent=2))
            print(_line(row), flush=True)
    return _summarise(record, path)


def _reference(sc) -> dict:
    """The monolithic run of ``sc`` and the CEA eigenvalue: their metrics, wall time, RHS calls."""
    system = sc.build_system()
    t0 = time.perf_counter()
    ref = simulate(system, sc.simulation_options(progress=False), system.sliding_initial_state())
    ref_wall = time.perf_counter() - t0
    rm = _metrics(ref.t, ref.channels["disc_normal_velocity"])
    lam, _ = system.eigenvalues(float(system.contact.friction.mu(np.array(1.0))), speed=system.drive.speed(0.0))
    cea = lam[np.argmax(lam.real)]

    def fmt(x, spec):  # a short run has no growth rate or limit cycle
        return "n/a" if x is None else format(x, spec)

    print(
        f"monolithic: {fmt(rm['frequency_hz'], '.2f')} Hz, growth {fmt(rm['growth_per_s'], '.2f')} 1/s "
        f"(CEA {cea.real:.2f}), amplitude {fmt(rm['amplitude'], '.5f')} m/s, {ref_wall:.1f} s, {ref.nfev} RHS calls"
    )
    return {
        **rm,
        "wall_time_s": ref_wall,
        "rhs_calls": ref.nfev,
        "cea_growth_per_s": float(cea.real),
        "cea_frequency_hz": float(abs(cea.imag) / 2 / np.pi),
        "growth_vs_cea_pct": _pct(rm["growth_per_s"], float(cea.real)),
    }


def _judge(row: dict, t, v, ref: dict) -> None:
    """Add the run's metrics, their errors in % and ``accurate`` (all three within GOAL) to ``row``."""
    if not row["diverged"] and t.size > 1000:  # 0.1 s at 50 us: 2001 samples
        m = _metrics(t, v)
        row.update(m)
        row["frequency_pct"] = _pct(m["frequency_hz"], ref["frequency_hz"])
        row["growth_pct"] = _pct(m["growth_per_s"], ref["cea_growth_per_s"])
        row["amplitude_pct"] = _pct(m["amplitude"], ref["amplitude"])
        row["accurate"] = all(row[k] is not None and abs(row[k]) <= v for k, v in GOAL.items())
    else:
        row["accurate"] = False


def _libcosim_run(package: Path, method: str, h: float, stop: float):
    """(row, t, v) of one libcosim run of the package: fixed step h, or ECCO at tolerance h."""
    if method != "ecco":
        r = run_libcosim(
            package, stop, ("disc.disc_normal_velocity",), step=h, max_abs={"disc.disc_normal_velocity": 1.0}
        )
        row = {"method": method, "step_s": h}
    else:
        r = run_libcosim(
            package,
            stop,
            ("disc.disc_normal_velocity",),
            algorithm="ecco",
            ecco=EccoSettings(step=1e-6, min_step=1e-7, max_step=1e-5, abs_tolerance=h, rel_tolerance=h),
            max_abs={"disc.disc_normal_velocity": 1.0},
        )
        row = {"method": method, "step_s": r.mean_step, "ecco_tolerance": h}
    row.update(
        {
            "wall_time_s": r.wall_time_s,
            "cpu_time_s": r.cpu_time_s,
            "fmu_calls": None,
            "macro_steps": r.steps,
            "diverged": r.diverged or None,
        }
    )
    return row, r.t, r.values["disc.disc_normal_velocity"]


def _summarise(record: dict, path: Path) -> int:
    ref_wall = record["reference"]["wall_time_s"]
    methods = METHODS
    best = {
        m: max([r["step_s"] for r in record["runs"] if r["method"] == m and r.get("accurate")], default=None)
        for m in methods
    }
    imp = [r for r in record["runs"] if r["method"] == "implicit" and r.get("accurate")]
    # the implicit run at the largest accurate step (the one of the step ratio)
    fastest = max(imp, key=lambda r: r["step_s"]) if imp else None
    j_small = min(
        [r["step_s"] for r in record["runs"] if r["method"] == "jacobi" and "skipped" not in r],
        default=GRID["jacobi"][0],
    )
    record["runs"] = [
        r
        for r in record["runs"]
        if "skipped" not in r
        or not any(
            q["method"] == r["method"] and q["step_s"] == r["step_s"] and "skipped" not in q for q in record["runs"]
        )
    ]
    ratio = (best["implicit"] / (best["jacobi"] or j_small)) if best["implicit"] else 0.0
    record["summary"] = {
        "largest_accurate_step_s": best,
        "step_ratio_implicit_over_jacobi": ratio,
        "jacobi_accurate_at_any_tested_step": best["jacobi"] is not None,
        "implicit_wall_time_s_at_largest_accurate_step": next(
            (r["wall_time_s"] for r in imp if r["step_s"] == best["implicit"]), None
        ),
    }
    path.write_text(json.dumps(record, indent=2))
    _plot(record, path.with_suffix(".png"))
    print(
        f"largest accurate step: {best}; implicit / jacobi step ratio >= {ratio:.0f}"
        + ("" if best["jacobi"] else f" (jacobi accurate at no tested step; ratio taken against {j_small:g} s)")
    )
    print(
        "RESULT "
        + " ".join(
            [
                f"reference_s={ref_wall:.1f}",
                f"implicit_best_step_us={(best['implicit'] or 0) * 1e6:.1f}",
                f"jacobi_best_step_us={(best['jacobi'] or 0) * 1e6:.1f}",
                f"step_ratio={ratio:.1f}",
                f"implicit_wall_s={fastest['wall_time_s'] if fastest else float('nan'):.1f}",
                f"implicit_cpu_s={(fastest or {}).get('cpu_time_s') or float('nan'):.1f}",
                f"implicit_calls_per_step={(fastest or {}).get('calls_per_step') or float('nan'):.1f}",
                f"implicit_cpu_per_step_ms={(fastest or {}).get('cpu_per_step_ms') or float('nan'):.2f}",
                f"implicit_frequency_err_pct={fastest['frequency_pct'] if fastest else float('nan'):.3f}",
                f"implicit_growth_err_pct={fastest['growth_pct'] if fastest else float('nan'):.2f}",
                f"implicit_amplitude_err_pct={fastest['amplitude_pct'] if fastest else float('nan'):.2f}",
                f"libcosim_best_step_us={(best['libcosim'] or 0) * 1e6:.1f}",
                f"ecco_best_mean_step_us={(best['ecco'] or 0) * 1e6:.2f}",
                f"libcosim_predictive_best_step_us={(best['libcosim_predictive'] or 0) * 1e6:.1f}",
            ]
        )
    )
    return 0


def _line(row: dict) -> str:
    if row.get("diverged"):
        return f"{row['method']:13s} H = {row['step_s'] * 1e6:5.1f} us: DIVERGED ({row['diverged'][:90]})"

    def pct(key):
        return f"{row[key]:+.3f}" if row.get(key) is not None else "  n/a"

    return (
        f"{row['method']:13s} H = {row['step_s'] * 1e6:5.2f} us: f {pct('frequency_pct')} %  "
        f"growth {pct('growth_pct')} %  amplitude {pct('amplitude_pct')} %  calls {row['fmu_calls']}  "
        f"{row['wall_time_s']:.1f} s"
        + (f"  ({row['calls_per_step']:.1f} calls a step)" if row.get("calls_per_step") else "")
        + f"{'  ACCURATE' if row['accurate'] else ''}"
    )


def _plot(record: dict, path: Path) -> None:
    """Signed errors against H (symmetric-log axis, the goal as a band), wall time; legend
    entries only for what the record holds (diverged runs only if there are any)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker  # noqa: F401 (symlog tick locator and formatter)

    fig, axes = plt.subplots(1, 4, figsize=(16, 4.2))
    keys = [
        ("frequency_pct", "squeal frequency error vs monolithic [%]", GOAL["frequency_pct"]),
        ("growth_pct", "growth-rate error vs CEA [%]", GOAL["growth_pct"]),
        ("amplitude_pct", "limit-cycle amplitude error vs monolithic [%]", GOAL["amplitude_pct"]),
        ("wall_time_s", "wall time [s]", None),
    ]
    diverged = [r for r in record["runs"] if r.get("diverged")]
    for ax, (key, label, goal) in zip(axes, keys):
        for method, mark in (
            ("jacobi", "o-"),
            ("gauss_seidel", "s-"),
            ("implicit", "^-"),
            ("libcosim", "D--"),
            ("ecco", "v:"),
            ("libcosim_predictive", "P--"),
        ):
            rows = sorted(
                (r for r in record["runs"] if r["method"] == method and r.get(key) is not None),
                key=lambda r: r["step_s"],
            )
            if rows:
                ax.plot([r["step_s"] * 1e6 for r in rows], [r[key] for r in rows], mark, ms=4, label=method)
        for i, r in enumerate(diverged):
            ax.axvline(r["step_s"] * 1e6, color="r", lw=0.6, ls=":", label="diverged" if i == 0 else None)
        ax.set_xscale("log")
        if goal:
            lin = 10.0 ** np.floor(np.log10(goal / 10))  # linear range around 0: a power of ten
            ax.set_yscale("symlog", linthresh=lin, linscale=1.0)
            ax.yaxis.set_major_locator(matplotlib.ticker.SymmetricalLogLocator(base=10, linthresh=lin))
            ax.yaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:+g}" if v else "0"))
            ax.axhspan(-goal, goal, color="g", alpha=0.12, label=f"goal +-{goal:g} %")
            ax.axhline(0.0, color="k", lw=0.5)
        else:
            ax.set_yscale("log")
        ax.set_xlabel("communication step H [us]")
        ax.set_title(label, fontsize=9)
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=7)
    ref = record["reference"]
    fig.suptitle(
        f"Co-simulation of the Fig. 5.5 squeal case through five FMUs, {record['stop_time_s']:g} s from "
        f"the sliding equilibrium (monolithic {ref['frequency_hz'] or 0:.2f} Hz, "
        f"{ref['amplitude'] or 0:.5f} m/s; "
        f"CEA {ref['cea_growth_per_s']:.2f} 1/s)",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
