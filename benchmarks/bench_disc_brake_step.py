"""Cost of the nonlinear step (eq. 5.3, unilateral contact, exponential kernel) against the number of
contact nodes, in one process.

Models: the thesis pin (Fig. 5.5 case, tuned disc, 4 rev/min) with its contact line divided into
N nodes (the same stiffness and damping per length: the same contact, finer), N = 13 (the rig,
the baseline), 26, 52, 104, 208; and, with ``--two-faces``, the same pins as two bodies on the
two disc faces (2 N nodes, a disc-brake-like clamp; kernel builds beyond the default's 32 nodes
are made as needed). Each run: from the static equilibrium, ``--window`` seconds (start
transient, build-up, limit cycle) at the solver defaults, advanced in 1 ms intervals; CPU time
(time.process_time), accepted steps and Newton iterations. Printed: CPU time per simulated
second and per step (also over the second half of the window alone: the limit
cycle, "late"), its ratio to the 13-node run, the slope of the step cost against N
(least squares: the cost per node) and the limit cycle's RMS disc velocity at the contact centre
over the last 0.05 s against the 13-node one (the contact's discretisation changes it a little).

Then the generic disc brake (scenarios/disc_brake_generic.toml: two FE pads, area contact, its
static clamp at 1 MPa) at pad meshes of 2 x 4 .. 6 x 12 elements (30 .. 182 friction-face nodes
on both pads), ``--brake-window`` seconds from the static clamp with a 1 mm/s pad velocity,
solver defaults: CPU time per simulated second and per step, against the 13-node rig's step. The
pads' flexible modes give the friction inputs a rank above the low-rank solve's MAXR, and the
squeal's contact separation keeps nodes switching: the full Newton on the nodal unknowns
(factorisation ~ nodes^3) runs at every step there.

    .venv/bin/python benchmarks/bench_disc_brake_step.py [--window S] [--nodes 13,26,...] [--two-faces]
        [--brake-window S] [--meshes 2x4,4x8,...]
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from brakesqueal.assembly.nodal_brake import NodalBrake, NodeSet
from brakesqueal.assembly.stepper import PinOnDiscStepper
from brakesqueal.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "fig5_5_tuned.toml"
BRAKE = ROOT / "scenarios" / "disc_brake_generic.toml"


def run_brake(mesh: str, window: float, dt: float = 1e-3) -> dict:
    """The generic disc brake with pads of ``mesh`` = 'RxT' elements, from the sliding clamp."""
    from brakesqueal.scenario.disc_brake import load_disc_brake_scenario

    sc = load_disc_brake_scenario(BRAKE)
    nr, nt = (int(x) for x in mesh.split("x"))
    system = sc.build(pads=sc.build_pads(radial_elements=nr, angular_elements=nt))
    st = PinOnDiscStepper(system)
    st.set_state(system.sliding_initial_state(1e-3))
    c0 = time.process_time()
    for _ in range(int(round(window / dt))):
        st.advance(dt)
    cpu = time.process_time() - c0
    return {
        "mesh": mesh,
        "nodes": int(system.radii.size),
        "cpu": cpu,
        "steps": st.stats["steps"],
        "n": system.n,
        "build": f"{st.sizes.maxnc} nodes / {st.sizes.maxm} unknowns",
        "low_rank": int(st.model.friction_rank),
    }


def build(nodes: int, two_faces: bool):
    """The pin-on-disc with ``nodes`` contact nodes (or two such pins on the two faces)."""
    sc = load_scenario(SCENARIO)
    system = replace(sc, contact=replace(sc.contact, nodes=nodes)).build_system()
    if not two_faces:
        return system
    pin = NodalBrake.from_pin_on_disc(system)
    ns = pin.node_sets[0]
    other = NodeSet(ns.radius, np.full(nodes, np.pi), -np.ones(nodes), ns.kn, ns.cn, ns.kt, ns.ct)
    return NodalBrake(pin.disc, pin.bodies * 2, (ns, other), pin.contact, pin.static_load, pin.drive)


def run(system, window: float, dt: float = 1e-3) -> dict:
    st = PinOnDiscStepper(system)
    st.set_state(np.concatenate([system.static_equilibrium(), np.zeros(system.n)]))
    row = system.phi_dn[system.centre]
    k = int(round(window / dt))
    v = np.empty(k)
    c0, t0 = time.process_time(), time.perf_counter()
    for i in range(k):
        if i == k // 2:
            c_half, steps_half = time.process_time(), st.stats["steps"]
        st.advance(dt)
        v[i] = st.x[system.n : system.n + system.nd] @ row
    cpu, wall = time.process_time() - c0, time.perf_counter() - t0
    tail = v[-int(round(0.05 / dt)) :]
    return {
        "nodes": int(system.radii.size),
        "cpu": cpu,
        "wall": wall,
        "steps": st.stats["steps"],
        "newton": st.stats["newton_iterations"],
        "rms": float(np.sqrt(np.mean(tail * tail))),
        "build": f"{st.sizes.maxnc} nodes / {st.sizes.maxm} unknowns",
        "us_step_late": 1e6 * (time.process_time() - c_half) / (st.stats["steps"] - steps_half),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--window", type=float, default=0.2, help="simulated seconds per run (default 0.2)")
    ap.add_argument("--nodes", default="13,26,52,104,208", help="node counts per pin (first: the baseline)")
    ap.add_argument("--two-faces", action="store_true", help="two pins on the two disc faces")
    ap.add_argument("--brake-window", type=float, default=0.02, help="simulated seconds per disc-brake run")
    ap.add_argument("--meshes", default="2x4,3x6,4x8,6x12", help="pad meshes of the generic brake ('' : none)")
    a = ap.parse_args(argv)
    counts = [int(x) for x in a.nodes.split(",")]
    rows = [run(build(n, a.two_faces), a.window) for n in counts]
    base = rows[0]
    print(
        f"{'nodes':>6} {'build':>26} {'cpu/sim s':>10} {'us/step':>8} {'late':>6} {'ratio':>6} {'steps':>7} "
        f"{'newton/step':>11} {'rms dev %':>9}"
    )
    for r in rows:
        r["us_step"] = 1e6 * r["cpu"] / r["steps"]
        r["ratio"] = r["cpu"] / base["cpu"]
        r["dev"] = 100.0 * (r["rms"] / base["rms"] - 1.0)
        print(
            f"{r['nodes']:>6} {r['build']:>26} {r['cpu'] / a.window:>10.3f} {r['us_step']:>8.2f} "
            f"{r['us_step_late']:>6.2f} "
            f"{r['ratio']:>6.2f} {r['steps']:>7} {r['newton'] / r['steps']:>11.2f} {r['dev']:>9.2f}"
        )
    nodes = np.array([r["nodes"] for r in rows], float)
    slope, icept = np.polyfit(nodes, [r["us_step"] for r in rows], 1)
    late, late0 = np.polyfit(nodes, [r["us_step_late"] for r in rows], 1)
    print(
        f"step cost ~ {icept:.2f} us + {slope * 1e3:.1f} ns x nodes over the window, {late0:.2f} us + "
        f"{late * 1e3:.1f} ns x nodes over its second half (least squares over {len(rows)} runs)"
    )
    tag = "two_faces_" if a.two_faces else ""
    fields = [f"{tag}base_nodes={base['nodes']}", f"{tag}base_cpu_s={base['cpu']:.3f}"]
    fields += [f"{tag}ratio_{r['nodes']}={r['ratio']:.2f}" for r in rows[1:]]
    last = rows[-1]
    fields += [
        f"{tag}ns_per_node_step={slope * 1e3:.1f}",
        f"{tag}ns_per_node_step_late={late * 1e3:.1f}",
        f"{tag}us_per_step_{last['nodes']}={last['us_step']:.2f}",
        f"{tag}rms_dev_{last['nodes']}_pct={last['dev']:.2f}",
    ]
    brakes = [run_brake(m, a.brake_window) for m in a.meshes.split(",") if m]
    if brakes:
        print(f"\ngeneric disc brake, {a.brake_window:g} s from the sliding clamp:")
        print(
            f"{'mesh':>6} {'nodes':>6} {'modes':>6} {'build':>26} {'cpu/sim s':>10} {'us/step':>8} "
            f"{'x rig step':>10} {'low rank':>8}"
        )
    for r in brakes:
        r["us_step"] = 1e6 * r["cpu"] / r["steps"]
        print(
            f"{r['mesh']:>6} {r['nodes']:>6} {r['n']:>6} {r['build']:>26} {r['cpu'] / a.brake_window:>10.2f} "
            f"{r['us_step']:>8.1f} {r['us_step'] / base['us_step']:>10.1f} {r['low_rank']:>8}"
        )
        fields.append(f"brake_us_per_step_{r['nodes']}={r['us_step']:.1f}")
    if len(brakes) > 1:
        k = np.polyfit(np.log([r["nodes"] for r in brakes]), np.log([r["us_step"] for r in brakes]), 1)[0]
        print(f"disc-brake step cost ~ nodes^{k:.2f} (log-log least squares)")
        fields.append(f"brake_cost_exponent={k:.2f}")
    print("RESULT " + " ".join(fields))
    return 0


if __name__ == "__main__":
    sys.exit(main())
