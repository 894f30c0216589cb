"""Mistuning design search (thesis Sec. 5.4.2, Fig. 5.16): mass patterns at
given candidate positions, with a bound on the total added mass, that keep the disc stable
over the whole revolution and speed range. ``brakesqueal mistuning-search FILE --out DIR``.

1. Linear screen (:mod:`.screen`, the patterns: :mod:`.patterns`): frozen-angle CEA over the revolution (why not
   Floquet: that module's docstring); objective g = max over rotation angle and speeds of the
   least stable mode's Re(lambda). A pattern is *stable* when g <= ``stable_growth_rate``.
2. Search: every assignment of a value of ``masses`` to each position with total <=
   ``mass_bound`` (one per rotation class for equally spaced positions), ranked by (g clipped
   at ``stable_growth_rate``, total mass): the lightest stable patterns first, then the
   least unstable; scans that cannot enter the top ``keep`` stop early (``complete`` false).
   The best ``refine`` patterns, and for equally spaced positions the uniform pattern at the
   bound, are refined with continuous masses in [0, max_mass] by COBYLA (scipy.optimize, a
   local method): a stable one made lighter, an unstable one less unstable.
3. Confirmation: the best ``confirm`` patterns through the nonlinear model (eq. 5.3,
   :func:`~brakesqueal.assembly.monolithic.simulate`, exponential solver) from the steady sliding
   equilibrium at ``confirm_speed_rpm`` for ``confirm_time`` s, the masses placed so that the
   run is centred on the pattern's worst angle at that speed: the build-up or its absence.

``[mistuning_search]`` keys (strict, like the rest of the scenario file; scenarios/README.md):
:mod:`.spec`, whose names are importable from here as well.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from ..._io import atomic_folder, json_default
from ...assembly.monolithic import simulate
from ...assembly.pin_on_disc import PinOnDisc
from ...components.disc import MistuningMass
from ...errors import ParameterError
from ...scenario import Scenario
from .patterns import Ranked, _equally_spaced, enumerate_patterns, exhaustive_search, refine_pattern
from .screen import FrozenAngleScreen, rpm_to_rad_per_s
from .spec import THESIS_FIG5_16, MistuningSearchSpec, load_mistuning_search, parse_mistuning_search

__all__ = [
    "MistuningSearchSpec",
    "parse_mistuning_search",
    "load_mistuning_search",
    "run_mistuning_search",
    "search",
    "confirm_pattern",
    "cmd_mistuning_search",
    "THESIS_FIG5_16",
]


# --------------------------------------------------------------------------------------
# confirmation by the nonlinear model
# --------------------------------------------------------------------------------------
def _mistuned(system: PinOnDisc, positions_deg, masses, start_angle: float, speed_rpm: float, radius: float):
    from ...components.drive import ConstantSpeed

    mm = tuple(
        MistuningMass(m, radius, (math.radians(p) + start_angle) % (2 * math.pi))
        for p, m in zip(positions_deg, masses)
        if m > 0
    )
    return PinOnDisc(
        system.disc.with_masses(mm),
        system.pin,
        system.contact,
        system.static_load,
        ConstantSpeed(speed_rpm),
        system.disc_tangential_coupling,
    )


def _rms_envelope(t: np.ndarray, v: np.ndarray, window: float = 5e-3) -> np.ndarray:
    """sqrt(2) x the moving RMS of ``v`` over ``window`` [s] (centred; no band filter, so a
    stable run's ringing disc modes count as much as a growing squeal mode)."""
    n = max(1, int(round(window / float(np.mean(np.diff(t))))))
    return np.sqrt(2.0 * np.convolve(v * v, np.ones(n) / n, mode="same"))


def confirm_pattern(sc: Scenario, spec: MistuningSearchSpec, ranked: Ranked, base: PinOnDisc | None = None) -> dict:
    """One nonlinear run of a pattern (module docstring, step 3) and its summary; ``base``:
    the scenario's system if already built.

    Parameters
    ----------
    sc : Scenario
        The scenario.
    spec : MistuningSearchSpec
        Positions [deg], radius [m], confirm speed [rev/min] and time [s].
    ranked : Ranked
        The pattern (masses per position [kg]).
    base : PinOnDisc or None
        The scenario's system (None: built).

    Returns
    -------
    dict
        Masses [kg], start angle [deg], screen and fitted growth rates [1/s], envelopes [m/s],
        squeal flag, solver statistics and times [s] (``_trace``: time [s], envelope [m/s]).
    """
    base = sc.build_system() if base is None else base
    om = float(rpm_to_rad_per_s(spec.confirm_speed_rpm))
    pos = np.deg2rad(np.asarray(spec.positions_deg, float))
    screen = FrozenAngleScreen(base, pos, spec.radius, [om], spec.with_friction_slope)
    wc = screen.worst_case(np.asarray(ranked.masses), spec.grid, refine=True)
    start = wc.angle - om * spec.confirm_time / 2
    system = _mistuned(base, spec.positions_deg, ranked.masses, start, spec.confirm_speed_rpm, spec.radius)
    opts = dataclasses.replace(
        sc.simulation_options(progress=False), stop_time=spec.confirm_time, sample_rate=20e3, solver="exponential"
    )
    cpu0 = time.process_time()
    r = simulate(system, opts, system.sliding_initial_state())
    cpu = time.process_time() - cpu0
    t, v = r.t, r.channels["disc_normal_velocity"]
    env = _rms_envelope(t, v)
    sel = (t >= 0.1 * spec.confirm_time) & (env < 1e-3) & (env > 0)
    i_end = np.flatnonzero(env >= 1e-3)
    if i_end.size:
        sel &= t < t[i_end[0]]
    rate = float(np.polyfit(t[sel], np.log(env[sel]), 1)[0]) if sel.sum() >= 20 else None
    tail = env[int(0.9 * t.size) :]
    return {
        "pattern": ranked.source if ranked.source == "tuned disc" else "search",
        "masses_kg": list(ranked.masses),
        "total_mass_kg": ranked.total_mass,
        "speed_rpm": spec.confirm_speed_rpm,
        "stop_time_s": spec.confirm_time,
        "initial_state": "sliding (steady sliding equilibrium + 1e-6 m/s pin-tip perturbation)",
        "start_angle_deg": math.degrees(start) % 360.0,
        "centre_angle_deg": math.degrees(wc.angle),
        "screen_growth_rate_per_s": wc.growth_rate_per_s,
        "screen_frequency_hz": wc.frequency_hz,
        "fitted_growth_rate_per_s": rate,
        "envelope": "sqrt(2) x RMS of the disc out-of-plane velocity at the contact over 5 ms windows",
        "growth_fit_window": "t >= 0.1 stop_time, envelope < 1e-3 m/s (linear regime), first rise",
        "final_envelope_m_per_s": float(np.median(tail)),
        "max_envelope_m_per_s": float(env.max()),
        "squeal": bool(np.median(tail) > 1e-3),
        "contact_lost": r.contact_lost,
        "solver": {"solver": "exponential", **r.solver_stats},
        "process_cpu_s": cpu,
        "wall_time_s": r.wall_time_s,
        "_trace": (t, env),
    }


# --------------------------------------------------------------------------------------
# the whole search
# --------------------------------------------------------------------------------------
def _row(r: Ranked, positions_deg, stable_rate: float) -> dict:
    g = r.worst.growth_rate_per_s
    return {
        "masses_kg": list(r.masses),
        "total_mass_kg": r.total_mass,
        "worst_growth_rate_per_s": g,
        "worst_frequency_hz": r.worst.frequency_hz,
        "worst_angle_deg": math.degrees(r.worst.angle) % 360.0,
        "worst_speed_rpm": r.worst.speed * 60 / (2 * math.pi),
        "complete": r.complete,
        "stable": bool(r.complete and g <= stable_rate),
        "source": r.source,
        **r.extra,
    }


def _reference_curves(base: PinOnDisc, spec: MistuningSearchSpec, angles: np.ndarray) -> dict:
    speeds = rpm_to_rad_per_s(spec.speeds_rpm)
    pos, ms = THESIS_FIG5_16
    scr = FrozenAngleScreen(base, np.deg2rad(pos), base.disc.outer_radius, speeds, spec.with_friction_slope)
    out = {}
    for name, m in (("tuned disc", np.zeros(12)), ("thesis Fig. 5.16: 12 x 25/26 g", np.asarray(ms))):
        g, _ = scr.curve(m, angles)
        wc = scr.worst_case(m, spec.grid, refine=True)
        out[name] = {
            "growth": g.max(axis=1),
            "total_mass_kg": float(m.sum()),
            "worst_growth_rate_per_s": wc.growth_rate_per_s,
            "worst_frequency_hz": wc.frequency_hz,
            "worst_angle_deg": math.degrees(wc.angle),
            "worst_speed_rpm": wc.speed * 60 / (2 * math.pi),
        }
    return out


def search(sc: Scenario, spec: MistuningSearchSpec, progress=None, base: PinOnDisc | None = None) -> dict:
    """Screen, rank and refine (steps 1-2): the ranked patterns (top first), the rest, counts.

    Parameters
    ----------
    sc : Scenario
        The scenario.
    spec : MistuningSearchSpec
        The search settings.
    progress : callable or None
        ``progress(done, total)`` of the screen.
    base : PinOnDisc or None
        The scenario's system (None: built).

    Returns
    -------
    dict
        ranked (list of Ranked, top first), rest, screen, base and counts.

    Raises
    ------
    ParameterError
        ``mass_bound`` admits no pattern.
    """
    cpu0 = time.process_time()
    base = sc.build_system() if base is None else base
    pos = np.deg2rad(np.asarray(spec.positions_deg, float))
    speeds = rpm_to_rad_per_s(spec.speeds_rpm)
    screen = FrozenAngleScreen(base, pos, spec.radius, speeds, spec.with_friction_slope)
    es = _equally_spaced(pos)
    patterns = enumerate_patterns(spec.masses, pos.size, spec.mass_bound, es)
    if not patterns:
        raise ParameterError("mistuning_search.mass_bound", spec.mass_bound, "admits no pattern with a mass > 0")
    ranked = exhaustive_search(screen, patterns, spec.grid, spec.stable_growth_rate, spec.keep, progress)
    cpu_screen = time.process_time() - cpu0
    max_mass = spec.max_mass or max(spec.masses)
    seeds = [r for r in ranked[: spec.refine] if r.complete]
    if spec.refine and es:  # and the uniform pattern at the bound (every circumferential harmonic but
        m = np.full(pos.size, min(max_mass, spec.mass_bound / pos.size))  # multiples of n balanced)
        seeds.append(Ranked(tuple(m), float(m.sum()), screen.worst_case(m, spec.grid), True, "uniform seed"))
    refined = [
        refine_pattern(screen, r, spec.grid, spec.stable_growth_rate, max_mass, spec.mass_bound, spec.refine_iterations)
        for r in seeds
    ]
    refined = [r for r in refined if r.source == "continuous"]
    top = sorted(ranked[: spec.keep] + refined, key=lambda r: r.key(spec.stable_growth_rate))
    final = [
        dataclasses.replace(r, worst=screen.worst_case(np.asarray(r.masses), spec.grid, refine=True))
        if r.complete
        else r
        for r in top[: max(spec.plot_patterns, spec.confirm)]
    ]
    top = sorted(final + top[len(final) :], key=lambda r: r.key(spec.stable_growth_rate))
    shown = {r.masses for r in top}
    rest = [r for r in ranked if r.masses not in shown]
    return {
        "ranked": top,
        "rest": rest,
        "screen": screen,
        "base": base,
        "counts": {
            "patterns": len(patterns),
            "complete": sum(r.complete for r in ranked),
            "eigenvalue_problems": screen.evaluations,
            "screen_cpu_s": cpu_screen,
            "total_cpu_s": time.process_time() - cpu0,
            "rotation_classes": es,
        },
    }


def run_mistuning_search(sc: Scenario, spec: MistuningSearchSpec, out_dir: str | Path, progress=None) -> dict:
    """Search, confirm, write ``patterns.csv``, ``mistuning_search.json``, the plots (atomic).

    Parameters
    ----------
    sc : Scenario
        The scenario.
    spec : MistuningSearchSpec
        The search settings.
    out_dir : str or Path
        The results folder (replaced atomically).
    progress : callable or None
        ``progress(done, total)`` of the screen.

    Returns
    -------
    dict
        The summary written to ``mistuning_search.json``.
    """
    from ...reports.mistuning_search_plots import plot_confirm_runs, plot_growth_against_angle

    res = search(sc, spec, progress)
    top: list[Ranked] = res["ranked"]
    angles = np.deg2rad(np.arange(0.0, 360.0 + 1e-9, spec.plot_step_deg))
    curves = {}
    for k, r in enumerate(top[: spec.plot_patterns]):
        g, _ = res["screen"].curve(np.asarray(r.masses), angles)
        curves[f"#{k + 1}: {1000 * r.total_mass:.1f} g"] = {"growth": g.max(axis=1), "masses_kg": list(r.masses)}
    refs = _reference_curves(res["base"], spec, angles)
    confirms = [confirm_pattern(sc, spec, r, res["base"]) for r in top[: spec.confirm] if r.complete]
    if confirms and spec.confirm_tuned:
        tuned = Ranked(tuple(0.0 for _ in spec.positions_deg), 0.0, top[0].worst, True, "tuned disc")
        confirms.append(confirm_pattern(sc, spec, tuned, res["base"]))
    rows = [_row(r, spec.positions_deg, spec.stable_growth_rate) for r in top + res["rest"]]
    summary = {
        "scenario": sc.name,
        "mistuning_search": spec.as_dict(),
        "speeds_rpm": spec.speeds_rpm.tolist(),
        "method": {
            "screen": "frozen-angle CEA (eq. 4.18 + rotation terms + Appendix C masses frozen at "
            "the rotation angle), max Re(lambda) over angle grid and speeds",
            "search": "exhaustive over the discrete masses (rotation classes), early-stopped "
            "scans; COBYLA refinement with continuous masses",
            "confirm": "monolithic nonlinear model (exponential solver) from the sliding equilibrium",
        },
        "counts": res["counts"],
        "ranked": rows[: len(top)],
        "references": {k: {kk: vv for kk, vv in v.items() if kk != "growth"} for k, v in refs.items()},
        "confirm_runs": [{k: v for k, v in c.items() if k != "_trace"} for c in confirms],
    }
    best = rows[0]
    summary["best"] = best
    with atomic_folder(out_dir) as tmp:
        _write_csv(tmp / "patterns.csv", rows, spec.positions_deg)
        (tmp / "mistuning_search.json").write_text(json.dumps(summary, indent=2, default=json_default))
        plot_growth_against_angle(
            tmp / "growth_vs_angle.png",
            np.degrees(angles),
            curves,
            {k: v for k, v in refs.items()},
            spec.stable_growth_rate,
            f"{sc.name}: frozen-angle CEA, worst over {spec.speeds_rpm.round(2).tolist()} rev/min",
        )
        if confirms:
            plot_confirm_runs(
                tmp / "confirm_runs.png",
                [c["_trace"] for c in confirms],
                [
                    f"{c['pattern']}: {1000 * c['total_mass_kg']:.1f} g, screen "
                    f"{c['screen_growth_rate_per_s']:.3g} 1/s, fit {_fmt(c['fitted_growth_rate_per_s'])} 1/s"
                    for c in confirms
                ],
                f"{spec.confirm_speed_rpm:g} rev/min from sliding, centred on each pattern's worst angle",
            )
    return summary


def _fmt(v) -> str:
    return "-" if v is None else f"{v:.3g}"


def _write_csv(path: Path, rows: list[dict], positions_deg) -> None:
    cols = [f"mass_at_{p:g}deg [kg]" for p in positions_deg]
    head = [
        "rank",
        *cols,
        "total_mass [kg]",
        "worst_growth_rate [1/s]",
        "worst_frequency [Hz]",
        "worst_angle [deg]",
        "worst_speed [rpm]",
        "complete",
        "stable",
        "source",
    ]
    lines = [",".join(head)]
    for k, r in enumerate(rows):
        vals = [
            str(k + 1),
            *(f"{m:.6g}" for m in r["masses_kg"]),
            f"{r['total_mass_kg']:.6g}",
            f"{r['worst_growth_rate_per_s']:.6g}",
            f"{r['worst_frequency_hz']:.6g}",
            f"{r['worst_angle_deg']:.4g}",
            f"{r['worst_speed_rpm']:.4g}",
            str(r["complete"]).lower(),
            str(r["stable"]).lower(),
            r["source"],
        ]
        lines.append(",".join(vals))
    path.write_text("\n".join(lines) + "\n")


def cmd_mistuning_search(args) -> int:
    """``brakesqueal mistuning-search FILE --out DIR [--quiet]``.

    Parameters
    ----------
    args : argparse.Namespace
        ``file``, ``out`` and ``quiet``.

    Returns
    -------
    int
        Exit status 0.
    """
    sc, spec = load_mistuning_search(args.file)

    def progress(k, n):
        if k == n or k % 50 == 0:
            print(f"  screened {k}/{n} patterns", file=sys.stderr)

    s = run_mistuning_search(sc, spec, args.out, None if args.quiet else progress)
    c = s["counts"]
    print(
        f"scenario {sc.name}: {c['patterns']} patterns ({c['complete']} fully screened, "
        f"{c['eigenvalue_problems']} eigenvalue problems, {c['total_cpu_s']:.1f} s CPU); results in {args.out}"
    )
    for k, r in enumerate(s["ranked"][:5]):
        g = ", ".join(f"{1000 * m:.1f}" for m in r["masses_kg"])
        print(
            f"  #{k + 1} [{g}] g, total {1000 * r['total_mass_kg']:.1f} g: worst Re(lambda) "
            f"{r['worst_growth_rate_per_s']:.3g} 1/s at {r['worst_angle_deg']:.1f} deg, "
            f"{r['worst_speed_rpm']:.3g} rev/min ({'stable' if r['stable'] else 'unstable'}, {r['source']})"
        )
    for name, ref in s["references"].items():
        print(f"  {name}: worst Re(lambda) {ref['worst_growth_rate_per_s']:.3g} 1/s")
    for c in s["confirm_runs"]:
        print(
            f"  confirm {1000 * c['total_mass_kg']:.1f} g at {c['speed_rpm']:g} rev/min: fitted growth "
            f"{c['fitted_growth_rate_per_s']} 1/s (screen {c['screen_growth_rate_per_s']:.3g}), final envelope "
            f"{c['final_envelope_m_per_s']:.3g} m/s, squeal {c['squeal']}"
        )
    return 0
