"""Benchmark of the vehicle-level brake FMU in a braking stop.

The stop of ``scenarios/braking_stop.toml``: the PinOnDiscBrake FMU (thesis Fig. 5.5 brake)
in the BrakeVehicle FMU under the fmpy master of ``brakesqueal.studies.stop.run``, 1 ms
communication step, from 60 rev/min of the disc to rest (about 5 s) and on to the file's
stop time. Measured: the wall time of the brake FMU's doStep calls (the real-time factor is
simulated seconds per wall second of those) and their process CPU time (``realtime_factor_cpu``:
per CPU second, what the brake gives with a core to itself), the wall time and the process CPU
time of the whole run (FMU set-up, both FMUs, the master), the internal steps. Goal: real-time
factor >= 1; the CPU times say how much of the wall time other processes added.

    .venv/bin/python benchmarks/bench_brake_stop.py [--stop-time S] [--fmus DIR] [--with-10ms]

Ends with ``RESULT stop_wall_s=... realtime_factor=... brake_wall_s=... process_cpu_s=...
simulated_s=... internal_steps=... brake_cpu_s=... realtime_factor_cpu=...``. ``--with-10ms``
runs the same stop at a 10 ms communication step as well and adds ``stop_wall_10ms_s``,
``realtime_factor_10ms``, ``process_cpu_10ms_s``, ``internal_steps_10ms``: not by default, since
it costs as much as the 1 ms run (the brake's work is its internal steps, which the
communication step hardly changes).
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from brakesqueal.studies.stop.run import load_stop, run_stop, summarise_stop

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "braking_stop.toml"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stop-time", type=float, help="simulate this long [s] (default: the file's stop_time)")
    ap.add_argument("--fmus", default=None, help="FMU folder (default: the checkout's fmus/; built there if stale)")
    ap.add_argument("--with-10ms", action="store_true", help="also run the stop at a 10 ms communication step")
    args = ap.parse_args()
    sc, vehicle = load_stop(SCENARIO)
    result = run_stop(sc, vehicle, args.fmus, progress=True, stop_time=args.stop_time)
    s = summarise_stop(result, vehicle)
    extra = ""
    if args.with_10ms:
        coarse = replace(vehicle, communication_step=1e-2)
        s10 = summarise_stop(run_stop(sc, coarse, args.fmus, progress=True, stop_time=args.stop_time), coarse)
        print(
            f"10 ms step: at rest at t = {s10['stop_time_s']} s; squeal from {s10['squeal_start_time_s']} s; "
            f"brake FMU wall {s10['brake_wall_s']:.1f} s, process CPU {s10['process_cpu_s']:.1f} s"
        )
        extra = (
            f" stop_wall_10ms_s={s10['wall_s']:.1f} realtime_factor_10ms={s10['realtime_factor']:.4f}"
            f" process_cpu_10ms_s={s10['process_cpu_s']:.1f} internal_steps_10ms={s10['internal_steps']}"
        )
    print(
        f"stop from {s['initial_disc_speed_rpm']:.1f} rev/min: at rest at t = {s['stop_time_s']} s; "
        f"squeal from {s['squeal_start_time_s']} s ({s['squeal_start_speed_rpm']} rev/min); "
        f"contact lost until {s['contact_loss_last_time_s']} s ({s['contact_loss_last_speed_rpm']} rev/min)"
    )
    print(
        f"simulated {s['simulated_s']:.3f} s: brake FMU wall {s['brake_wall_s']:.1f} s "
        f"(CPU {s['brake_cpu_s']:.1f} s), run wall {s['wall_s']:.1f} s, "
        f"process CPU {s['process_cpu_s']:.1f} s, {s['internal_steps']} internal steps"
    )
    print(
        f"RESULT stop_wall_s={s['wall_s']:.1f} realtime_factor={s['realtime_factor']:.4f} "
        f"brake_wall_s={s['brake_wall_s']:.1f} process_cpu_s={s['process_cpu_s']:.1f} "
        f"simulated_s={s['simulated_s']:.3f} internal_steps={s['internal_steps']} "
        f"brake_cpu_s={s['brake_cpu_s']:.2f} realtime_factor_cpu={s['realtime_factor_cpu']:.4f}{extra}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
