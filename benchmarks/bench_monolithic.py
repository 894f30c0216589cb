"""Benchmark of the exponential nonlinear solver against scipy's integrators, in one process.

Default scenario (thesis Fig. 5.5) from the static equilibrium at rest, first 0.5 s (start
transient, build-up, limit cycle), all runs from the same start:

  reference  exponential solver, tight: h0 = 2.5 us, force tolerance 1e-4 (cross-checked against
             scipy LSODA rtol 1e-9 over 0.3 s: docs/exponential_solver.md)
  expon.     the exponential solver at its defaults (what `brakesqueal run` does)
  RK45       scipy solve_ivp RK45 at the thesis' setting (ode45, rtol 1e-5, atol 1e-8)
  LSODA      the previous default of `brakesqueal run`: LSODA + analytic Jacobian, rtol 1e-7
The scipy runs step the solver objects under a CPU-time budget; a run that does not reach the
end is compared with the exponential solver's time to the same simulated time. Speed-ups are
ratios of process CPU time (time.process_time: the wall time of runs made one after the other
depends on what else runs on the machine; both are printed); errors of the exponential run
against the reference: squeal frequency, limit-cycle amplitude (squeal_metrics).
Then one full revolution at 4 rev/min (15 s) of the tuned disc and of the disc with one 40 g
mass (Fig. 5.10), exponential solver, 20 kHz samples. ``matvec_us``: one 88 x 88 matrix-vector product
through numpy (best of five repeats), a yardstick of the machine's speed, so that runs on
machines (or at loads) of different speed can be compared.

    .venv/bin/python benchmarks/bench_monolithic.py [--window S] [--budget S] [--no-revolutions]
"""

from __future__ import annotations

import argparse
import sys
import time
import timeit
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.integrate import LSODA, RK45

from brakesqueal.analysis.signals import squeal_metrics
from brakesqueal.assembly.monolithic import SimulationOptions, simulate
from brakesqueal.assembly.stepper import StepperOptions
from brakesqueal.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "fig5_5_tuned.toml"
MISTUNED = ROOT / "scenarios" / "fig5_10_mistuned_40g.toml"


def run_exponential(system, stop, settings: StepperOptions, fs=100e3, x0=None):
    opts = SimulationOptions(stop_time=stop, sample_rate=fs, solver="exponential", exponential=settings, progress=True)
    c0, t0 = time.process_time(), time.perf_counter()
    res = simulate(system, opts, x0)
    return res, time.perf_counter() - t0, time.process_time() - c0


def run_scipy(system, cls, stop, budget, x0, **tol):
    """Step a scipy solver object from x0 towards ``stop`` within ``budget`` CPU seconds; returns
    (simulated time reached, wall time, rhs calls, CPU time)."""
    calls = [0]

    def rhs(t, x):
        calls[0] += 1
        return system.rhs(t, x)

    t0, c0 = time.perf_counter(), time.process_time()
    solver = cls(rhs, 0.0, x0, stop, **tol)
    while solver.status == "running" and time.process_time() - c0 < budget:
        solver.step()
        if solver.status == "failed" or not np.all(np.isfinite(solver.y)):
            break
    return float(solver.t), time.perf_counter() - t0, calls[0], time.process_time() - c0


def matvec_us(n2: int = 88) -> float:
    """Best time of one n2 x n2 matrix-vector product through numpy [us]."""
    rng = np.random.default_rng(0)
    a, x = rng.standard_normal((n2, n2)), rng.standard_normal(n2)
    return 1e6 * min(timeit.repeat(lambda: a @ x, number=20000, repeat=5)) / 20000


def metrics(system, res):
    v = res.qd[:, : system.nd] @ system.phi_dn[system.centre]
    return squeal_metrics(res.t, v)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--window", type=float, default=0.5, help="simulated window [s] (default 0.5)")
    ap.add_argument("--budget", type=float, default=300.0, help="CPU-time budget per scipy run [s]")
    ap.add_argument("--no-revolutions", action="store_true", help="skip the two 15 s revolutions")
    args = ap.parse_args(argv)
    sc = load_scenario(SCENARIO)
    system = sc.build_system()
    x0 = np.concatenate([system.static_equilibrium(), np.zeros(system.n)])
    T = args.window

    ref, ref_wall, _ = run_exponential(
        system, T, StepperOptions(max_step=2.5e-6, min_step=2.5e-6 / 64, rtol=1e-4, atol=1e-4)
    )
    expo, expo_wall, expo_cpu = run_exponential(system, T, StepperOptions())
    m_ref, m_expo = metrics(system, ref), metrics(system, expo)
    err_f = 100 * (m_expo.squeal_frequency_hz / m_ref.squeal_frequency_hz - 1)
    err_a = 100 * (m_expo.limit_cycle_amplitude / m_ref.limit_cycle_amplitude - 1)
    rate = expo_cpu / T
    n = system.n
    atol = np.concatenate([np.full(n, 1e-13), np.full(n, 1e-10)])
    rk_t, rk_wall, rk_calls, rk_cpu = run_scipy(system, RK45, T, args.budget, x0, rtol=1e-5, atol=1e-8)
    ls_t, ls_wall, ls_calls, ls_cpu = run_scipy(
        system, LSODA, T, args.budget, x0, rtol=1e-7, atol=atol, jac=system.jacobian
    )

    # like for like: the exponential solver's wall time to the simulated time each scipy run reached
    def expo_to(t_end):
        t_end = np.floor(t_end * 1e5) / 1e5
        return run_exponential(system, t_end, StepperOptions())[2] / t_end if t_end > 0 else np.nan

    sp_rk = (rk_cpu / rk_t) / (rate if rk_t >= T else expo_to(rk_t))
    sp_ls = (ls_cpu / ls_t) / (rate if ls_t >= T else expo_to(ls_t))
    print(f"\nwindow 0-{T:g} s from rest, {2 * n} states")
    print(f"{'run':<10}{'reached [s]':>12}{'wall [s]':>10}{'CPU [s]':>10}{'CPU/sim':>10}{'rhs calls':>12}")
    print(f"{'reference':<10}{T:>12.4f}{ref_wall:>10.1f}{'':>10}{'':>10}{'':>12}")
    print(
        f"{'expon.':<10}{T:>12.4f}{expo_wall:>10.1f}{expo_cpu:>10.1f}{rate:>10.1f}{'':>12}   "
        f"({expo.solver_stats['steps']} steps)"
    )
    print(f"{'RK45':<10}{rk_t:>12.4f}{rk_wall:>10.1f}{rk_cpu:>10.1f}{rk_cpu / max(rk_t, 1e-12):>10.1f}{rk_calls:>12,}")
    print(f"{'LSODA':<10}{ls_t:>12.4f}{ls_wall:>10.1f}{ls_cpu:>10.1f}{ls_cpu / max(ls_t, 1e-12):>10.1f}{ls_calls:>12,}")
    print(
        f"exponential vs reference: frequency {err_f:+.4f} %, limit-cycle amplitude {err_a:+.3f} % "
        f"({m_expo.squeal_frequency_hz:.3f} Hz, {m_expo.limit_cycle_amplitude:.6f} m/s)"
    )
    rev_wall = mis_wall = rev_cpu = mis_cpu = float("nan")
    if not args.no_revolutions:
        rev_stop = 60.0 / sc.drive.speed_rpm
        _, rev_wall, rev_cpu = run_exponential(system, rev_stop, StepperOptions(), fs=20e3)
        print(f"one revolution, tuned ({rev_stop:g} s): {rev_wall:.1f} s wall, {rev_cpu:.1f} s CPU")
        mis = load_scenario(MISTUNED)
        mis = replace(mis, simulation=replace(mis.simulation, stop_time=rev_stop))
        _, mis_wall, mis_cpu = run_exponential(mis.build_system(), rev_stop, StepperOptions(), fs=20e3)
        print(f"one revolution, 40 g mass ({rev_stop:g} s): {mis_wall:.1f} s wall, {mis_cpu:.1f} s CPU")
    mv = matvec_us(2 * n)
    print(f"one {2 * n}-state matrix-vector product (numpy): {mv:.2f} us")
    print(
        f"RESULT exponential_wall_s={expo_wall:.2f} exponential_cpu_s={expo_cpu:.2f} speedup_vs_rk45={sp_rk:.1f} "
        f"speedup_vs_lsoda={sp_ls:.1f} project_error_pct={err_a:.3g} frequency_error_pct={err_f:.3g} "
        f"rk45_reached_s={rk_t:.4f} lsoda_reached_s={ls_t:.4f} revolution_wall_s={rev_wall:.1f} "
        f"mistuned_revolution_wall_s={mis_wall:.1f} revolution_cpu_s={rev_cpu:.1f} "
        f"mistuned_revolution_cpu_s={mis_cpu:.1f} matvec_us={mv:.2f}"
    )
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:
        print("\ninterrupted: no RESULT", file=sys.stderr)
        sys.exit(130)
