"""Benchmark of the monolithic integrator against the thesis' ode45 setting and LSODA.

All runs happen in this one process, on the default scenario (thesis Fig. 5.5), from the
static equilibrium with zero velocity, over 0-0.12 s: the start transient and the growth
into the friction-limited limit cycle. The ODE is stiff where the relative velocity is near
zero (the friction law acts as a ~1e6 Ns/m damper there): briefly at the start, then in
every cycle from about 0.03 s on.

  reference  simulate(): BDF + analytic Jacobian, rtol 1e-9, atol 1e-3 x the defaults
  project    simulate() with its defaults (BDF + analytic Jacobian, rtol 1e-6)
  RK45       the thesis' ode45 setting (rtol 1e-5, atol 1e-8), no Jacobian
  LSODA      rtol 1e-6 and the project's atol, no Jacobian (finite differences)

The baselines step scipy's solver objects (the same loop solve_ivp runs) under a
wall-time budget, so a run that is too slow stops cleanly and reports how far it got.
RHS calls are counted by a wrapper (this includes finite-difference Jacobian calls,
which solve_ivp's nfev leaves out for BDF/Radau but LSODA's counter includes).

    .venv/bin/python benchmarks/bench_monolithic.py [--quick] [--budget S]
"""
from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy.integrate import LSODA, RK45
from tqdm import tqdm

from brakesqueal.assembly.monolithic import SimulationOptions, simulate
from brakesqueal.studies.scenario import load_scenario

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "fig5_5_tuned.toml"
BAR = "{desc:<10}{percentage:3.0f}%|{bar}| {n:.4f}/{total:.4f} s(sim) [{elapsed}{postfix}]"


class Counted:
    """The system with a counting ``rhs``; everything else is delegated. Records the wall
    time at which each new largest t was first evaluated (cost to reach a simulated time)."""

    def __init__(self, system):
        self._system, self.calls = system, 0
        self._t_max, self._start = -np.inf, time.perf_counter()
        self.trace_t, self.trace_wall = [], []

    def __getattr__(self, name):
        return getattr(self._system, name)

    def rhs(self, t, x):
        self.calls += 1
        if t > self._t_max:
            self._t_max = t
            self.trace_t.append(t)
            self.trace_wall.append(time.perf_counter() - self._start)
        return self._system.rhs(t, x)

    def wall_at(self, t: float) -> float:
        return float(np.interp(t, self.trace_t, self.trace_wall))


@dataclass
class Run:
    name: str
    setting: str
    t: np.ndarray  # sample times reached
    x: np.ndarray  # (samples, 2n) states on those samples
    wall: float
    reached: float
    counter: Counted
    nfev: int
    njev: int
    note: str = ""


def run_project(name, setting, system, options, x0) -> Run:
    counted = Counted(system)
    res = simulate(counted, options, x0)
    if res.interrupted:
        raise KeyboardInterrupt
    x = np.hstack([res.q, res.qd])
    return Run(name, setting, res.t, x, res.wall_time_s, float(res.t[-1]), counted, res.nfev, res.njev)


def run_stepping(name, setting, solver_cls, system, x0, t_grid, budget, **tol) -> Run:
    """Step ``solver_cls`` to t_grid[-1] (as solve_ivp does), sampling on t_grid by dense
    output; stop when the wall time exceeds ``budget`` or the solver fails."""
    counted = Counted(system)
    start = time.perf_counter()
    solver = solver_cls(counted.rhs, 0.0, x0, t_grid[-1], **tol)
    xs, k, note = [x0], 1, ""
    with tqdm(total=t_grid[-1], desc=name, bar_format=BAR, postfix="") as bar:
        while solver.status == "running":
            if time.perf_counter() - start > budget:
                note = f"stopped: wall-time budget {budget:g} s"
                break
            message = solver.step()
            if solver.status == "failed" or not np.all(np.isfinite(solver.y)):
                note = f"failed at t = {solver.t:.6g} s: {message or 'non-finite state'}"
                break
            if k < t_grid.size and t_grid[k] <= solver.t:
                j = int(np.searchsorted(t_grid, solver.t, side="right"))
                xs.extend(solver.dense_output()(t_grid[k:j]).T)
                k = j
            if solver.t - bar.n > 1e-4 * t_grid[-1]:
                bar.set_postfix_str(f"{counted.calls:,} rhs", refresh=False)
                bar.update(solver.t - bar.n)
    wall = time.perf_counter() - start
    return Run(name, setting, t_grid[:k], np.array(xs), wall, float(solver.t), counted,
               solver.nfev, solver.njev, note)


def errors(run: Run, ref: Run, system) -> tuple[float, float, float]:
    """(max error of the disc normal velocity at the contact centre relative to its max
    amplitude, final displacement error, final velocity error) in %, over the common span;
    the final-state errors are relative to the largest excursion of the reference."""
    m = run.t.size
    if m < 2:
        return (np.nan,) * 3
    n, row = system.n, system.phi_dn[system.centre]
    v, v_ref = run.x[:m, n:n + system.nd] @ row, ref.x[:m, n:n + system.nd] @ row
    e_v = 100 * np.max(np.abs(v - v_ref)) / np.max(np.abs(v_ref))
    dx, x_ref = run.x[m - 1] - ref.x[m - 1], ref.x[:m] - ref.x[0]
    e_q = 100 * np.linalg.norm(dx[:n]) / np.max(np.linalg.norm(x_ref[:, :n], axis=1))
    e_qd = 100 * np.linalg.norm(dx[n:]) / np.max(np.linalg.norm(x_ref[:, n:], axis=1))
    return e_v, e_q, e_qd


def report(runs: list[Run], ref: Run, project: Run, system, stop_time: float) -> dict:
    head = (f"{'run':<10}{'setting':<36}{'reached':>9}{'wall':>9}{'wall/sim':>10}{'proj@t':>8}"
            f"{'RHS calls':>12}{'nfev':>11}{'njev':>7}{'v_n err':>9}{'q(T) err':>10}{'qd(T) err':>10}")
    units = f"{'':<46}{'[s]':>9}{'[s]':>9}{'[s/s]':>10}{'[s]':>8}{'':>30}{'[%]':>9}{'[%]':>10}{'[%]':>10}"
    print("\n" + head + "\n" + units + "\n" + "-" * len(head))
    out = {}
    for r in runs:
        e = errors(r, ref, system) if r is not ref else (0.0, 0.0, 0.0)
        out[r.name] = e
        print(f"{r.name:<10}{r.setting:<36}{r.reached:>9.4f}{r.wall:>9.1f}{r.wall / r.reached:>10.0f}"
              f"{project.counter.wall_at(r.reached):>8.1f}{r.counter.calls:>12,}{r.nfev:>11,}{r.njev:>7,}"
              f"{e[0]:>9.2g}{e[1]:>10.2g}{e[2]:>10.2g}")
    print("-" * len(head))
    print("reached: simulated time reached; wall/sim: wall time per simulated second; proj@t: wall time\n"
          "the project run needed to reach the same t; RHS calls: counted by a wrapper (incl. finite-\n"
          "difference Jacobians); nfev/njev: the solver's own counters; errors vs the reference over\n"
          "the common span: v_n = disc out-of-plane velocity at the contact centre (max error / max\n"
          "amplitude), q(T), qd(T) = final state (error norm / largest excursion of the reference).")
    for r in (r for r in runs if r is not ref and r is not project):
        same = project.counter.wall_at(r.reached)
        print(f"{r.name}: reached t = {r.reached:.4f} s of {stop_time:g} s in {r.wall:.1f} s "
              f"({r.note or 'within the budget'}); the project needed {same:.1f} s to reach that t "
              f"({r.wall / same:.1f}x like for like).")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="short smoke run (0.03 s window)")
    ap.add_argument("--budget", type=float, default=None,
                    help="wall-time budget per baseline [s] (default 120, --quick 20)")
    args = ap.parse_args(argv)
    stop_time = 0.03 if args.quick else 0.12
    budget = args.budget if args.budget is not None else (20.0 if args.quick else 120.0)

    system = load_scenario(SCENARIO).build_system()
    x0 = np.concatenate([system.static_equilibrium(), np.zeros(system.n)])
    default = SimulationOptions(stop_time=stop_time)
    tight = replace(default, rtol=1e-9, atol_displacement=1e-3 * default.atol_displacement,
                    atol_velocity=1e-3 * default.atol_velocity)
    atol = np.concatenate([np.full(system.n, default.atol_displacement),
                           np.full(system.n, default.atol_velocity)])
    print(f"scenario {SCENARIO.name}: {2 * system.n} states, window 0-{stop_time:g} s, "
          f"baseline budget {budget:g} s")

    ref = run_project("reference", "BDF+jac rtol 1e-9, atol 1e-3 x default", system, tight, x0)
    project = run_project("project", "BDF+jac rtol 1e-6 (simulate defaults)", system, default, x0)
    rk45 = run_stepping("RK45", "RK45 rtol 1e-5 atol 1e-8 (ode45, 5.3)", RK45, system, x0, ref.t,
                        budget, rtol=1e-5, atol=1e-8)
    lsoda = run_stepping("LSODA", "LSODA rtol 1e-6, default atol, FD jac", LSODA, system, x0, ref.t,
                         budget, rtol=1e-6, atol=atol)

    err = report([ref, project, rk45, lsoda], ref, project, system, stop_time)
    rate = project.wall / project.reached
    print(f"RESULT project_wall_s={project.wall:.2f} rk45_wall_s={rk45.wall:.2f} "
          f"rk45_reached_s={rk45.reached:.5f} lsoda_wall_s={lsoda.wall:.2f} "
          f"lsoda_reached_s={lsoda.reached:.5f} speedup_vs_rk45={rk45.wall / rk45.reached / rate:.1f} "
          f"speedup_vs_lsoda={lsoda.wall / lsoda.reached / rate:.1f} "
          f"project_error_pct={err['project'][0]:.3g} project_rhs_calls={project.counter.calls}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:
        print("\ninterrupted: no RESULT", file=sys.stderr)
        sys.exit(130)
