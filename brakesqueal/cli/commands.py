"""The handlers of the ``brakesqueal`` subcommands (table and parser: :mod:`brakesqueal.cli`):
each takes the parsed arguments, prints its report and returns the exit status."""
from __future__ import annotations

import json
import sys
from pathlib import Path

__all__ = ["cmd_run", "cmd_build_fmus", "cmd_export_ssp", "cmd_cosim", "cmd_modes", "cmd_export", "cmd_linearize",
           "cmd_cea", "cmd_limit_cycle", "cmd_study", "cmd_identify", "cmd_energy", "cmd_rotor_stator", "cmd_fe_modes", "cmd_stop"]


def cmd_run(args) -> int:
    from ..studies.runner import run_scenario
    from ..scenario import load_scenario

    sc = load_scenario(args.file)
    summary = run_scenario(sc, args.out, progress=not args.quiet, resume=args.resume)
    keys = ("squeal_frequency_hz", "growth_rate_per_s", "limit_cycle_amplitude", "contact_lost", "wall_time_s")
    lin = summary["linear_model"]
    print(f"scenario {sc.name}: results in {args.out}")
    for k in keys:
        print(f"  {k:24s} {summary[k]}")
    print(f"  linear model (CEA)       {lin['frequency_hz']:.1f} Hz, Re(lambda) = {lin['growth_rate_per_s']:.2f} 1/s")
    if summary["contact_lost"] and summary.get("separation_modelled"):
        print(f"  contact lost at t = {summary['contact_lost_time_s']:.6g} s (unilateral contact: the pin "
              f"separates and lands again); out of contact {100 * summary['fraction_out_of_contact']:.1f} % "
              f"of the run")
    elif summary["contact_lost"]:
        print(f"brakesqueal: warning: contact lost at t = {summary['contact_lost_time_s']:.6g} s; the bilateral "
              "model (contact.unilateral = false) carries tension from there and is invalid (thesis Sec. "
              "5.4.1); no limit-cycle amplitude is reported", file=sys.stderr)
    if summary["interrupted"]:
        hint = " (checkpoint kept: continue with --resume)" if sc.simulation.checkpoint or args.resume else ""
        print(f"brakesqueal: interrupted at t = {summary['simulated_time_s']:.6g} s; partial results written{hint}",
              file=sys.stderr)
        return 130
    return 0


def cmd_build_fmus(args) -> int:
    from ..cosim.build import build_fmus, is_stale

    stale = args.force or is_stale(args.out)
    paths = build_fmus(args.out, force=args.force)
    for name, path in paths.items():
        print(f"  {name:18s} {path}")
    print("built" if stale else "up to date")
    return 0


def cmd_export_ssp(args) -> int:
    from ..cosim.ssp_export import export_ssp
    from ..scenario import load_scenario

    sc = load_scenario(args.file)
    from ..cosim.ssp_export import DEFAULT_STEP
    step = DEFAULT_STEP[args.interface] if args.step is None else args.step
    path = export_ssp(sc, args.out, args.fmus, version=args.version, step_size=step, interface=args.interface)
    print(f"SSP {args.version} package of {sc.name} (6 FMU instances, {args.interface} contact, initial state "
          f"'{sc.simulation.initial_state}', every parameter, step {step:g} s): {path}")
    return 0


def cmd_cosim(args) -> int:
    from ..cosim.master import CosimOptions
    from ..studies.cosim_runner import run_cosim
    from ..scenario import load_scenario

    sc = load_scenario(args.file)
    opts = CosimOptions(method=args.method, step=args.step, hold=args.hold, stop_time=args.stop_time,
                        progress=not args.quiet, fmu_dir=args.fmus)
    s = run_cosim(sc, args.out, opts, compare=not args.no_compare)
    c = s["cosimulation"]
    print(f"scenario {sc.name} co-simulated through 5 FMUs ({c['method']}, H = {c['communication_step_s']:g} s): "
          f"results in {args.out}")
    for k in ("squeal_frequency_hz", "growth_rate_per_s", "limit_cycle_amplitude", "contact_lost", "wall_time_s"):
        print(f"  {k:24s} {s[k]}")
    lm = c["linear_model_from_fmus"]
    print(f"  linear model from FMUs   {lm['frequency_hz']:.1f} Hz, Re(lambda) = {lm['growth_rate_per_s']:.2f} 1/s")
    print(f"  FMU calls                {sum(c['fmu_calls'].values())}, coupling residual max {c['coupling_residual_max']}")
    a = s.get("agreement_with_monolithic")
    if a:
        print("  agreement with the monolithic reference (co-simulation - reference, % of reference):")
        print(f"    squeal frequency {_pct(a['squeal_frequency_pct'], '+.3f')} %, growth rate "
              f"{_pct(a['growth_rate_pct'], '+.2f')} %, limit-cycle amplitude "
              f"{_pct(a['limit_cycle_amplitude_pct'], '+.2f')} %, disc velocity signal max difference "
              f"{a['disc_velocity_max_difference_pct']:.2f} % of its peak")
    if s["interrupted"]:
        print(f"brakesqueal: interrupted at t = {s['simulated_time_s']:.6g} s; partial results written", file=sys.stderr)
        return 130
    return 0


def _modes(sc) -> dict:
    from ..components.pin import clamp_report

    out = {}
    out["disc"] = {"source": "file" if "disc" in sc.present else "defaults", "modes": sc.build_disc().modal_table()}
    pin = sc.build_pin()
    out["pin"] = {"source": "file" if "pin" in sc.present else "defaults", "modes": pin.modal_table()}
    if pin.clamp_fits:
        out["pin"]["clamp"] = clamp_report(pin.clamp_fits)
    return out


def _pct(value, spec: str) -> str:
    """A percentage, or 'n/a' where a run was too short to give the number."""
    return "n/a" if value is None else format(value, spec)


def cmd_modes(args) -> int:
    from ..scenario import load_scenario

    tables = _modes(load_scenario(args.file))
    if args.json:
        print(json.dumps(tables, indent=2))
        return 0
    for comp, tab in tables.items():
        print(f"{comp} ({tab['source']}): {len(tab['modes'])} modes")
        for row in tab["modes"]:
            label = f"({row['n']},{row['m']}) {row['kind']}" if comp == "disc" else f"{row['mode']:2d} {row['kind']}"
            print(f"  {label:22s} {row['frequency_hz']:10.1f} Hz  zeta = {row['damping_ratio']:.3f}")
    return 0


def cmd_export(args) -> int:
    from ..modal.uff import write_uff
    from ..scenario import load_scenario

    sc = load_scenario(args.file)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    system = sc.build_system()
    write_uff(out / "disc.uff", system.disc.to_modal_data())
    pts = system.pin.contact_points(system.zeta, sc.contact.location, sc.contact.inclination_deg)
    write_uff(out / "pin.uff", system.pin.to_modal_data(pts))
    print(f"wrote {out / 'disc.uff'} and {out / 'pin.uff'}")
    return 0


def _mu_arg(args):
    from ..errors import check_nonnegative

    return None if args.mu is None else check_nonnegative("--mu", args.mu)


def _model_note(report: dict) -> str:
    if "friction_coefficient_source" not in report:  # rotor/stator: no friction
        return "no friction"
    src = report["friction_coefficient_source"]
    return (f"mu = {report['friction_coefficient']:.7g} ({src}), friction slope "
            f"{'included' if report['friction_slope_included'] else 'not included'}, disc speed "
            f"{report['speed_rad_per_s']:.4g} rad/s")


def cmd_linearize(args) -> int:
    from ..analysis.cea import coordinate_labels, cea_report
    from ..assembly.export import check_model_path, export_linear_model
    from ..assembly.linear import linear_model
    from ..scenario import load_scenario

    check_model_path(args.out, "--out", must_exist=False)  # refuse a bad path before the build
    mu = _mu_arg(args)
    sc = load_scenario(args.file)
    system = sc.build_system()
    report = cea_report(system, mu, with_friction_slope=args.friction_slope)
    ss = linear_model(system, report["friction_coefficient"], with_friction_slope=args.friction_slope)
    least = report["least_stable"]
    extra = {
        "scenario_name": sc.name, "scenario_file": str(Path(args.file).resolve()), "scenario": sc.as_dict(),
        "model": report["model"], "friction_coefficient": report["friction_coefficient"],
        "friction_coefficient_source": report["friction_coefficient_source"],
        "friction_slope_included": report["friction_slope_included"],
        "speed_rad_per_s": report["speed_rad_per_s"], "n_disc_modes": system.nd, "n_pin_modes": system.np_,
        "contact_nodes": system.contact.nodes, "coordinate_labels": coordinate_labels(system),
        "unstable_count": report["unstable_count"],
        "least_stable_frequency_hz": least["frequency_hz"], "least_stable_real_part_per_s": least["real_part_per_s"],
    }
    path = export_linear_model(args.out, ss, extra, param="--out")
    print(f"wrote {path}: {len(ss.states)} states, {len(ss.inputs)} input(s), {len(ss.outputs)} outputs")
    print(f"  {_model_note(report)}")
    print(f"  least stable mode {least['frequency_hz']:.1f} Hz, Re(lambda) = {least['real_part_per_s']:+.4g} 1/s; "
          f"{report['unstable_count']} unstable")
    return 0


def cmd_cea(args) -> int:
    from ..analysis.cea import cea_report
    from ..scenario import load_scenario

    mu = _mu_arg(args)
    if args.no_rotation and args.friction_slope:
        from ..errors import ParameterError
        raise ParameterError("--friction-slope", True, "cannot be combined with --no-rotation (the slope term "
                             "refers to the sliding speed)")
    sc = load_scenario(args.file)
    if sc.is_rotor_stator:  # Ch. 2: disc + stationary subsystem, eqs. (2.11)-(2.14)
        from ..assembly.rotor_stator import rotor_stator_matrices

        disc = sc.build_disc()
        speed = 0.0 if args.no_rotation else sc.build_drive().speed(0.0)
        report = cea_report(rotor_stator_matrices(disc, sc.build_subsystem(), speed),
                            labels=[f"disc {lab}" for lab in disc.labels])
        report["model"] = f"rotor/stator (thesis eqs. 2.11-2.14), disc speed {speed:.4g} rad/s"
    else:
        from ..studies.run_status import modal_inputs

        system = sc.build_system()
        report = cea_report(system, mu, with_friction_slope=args.friction_slope, rotation=not args.no_rotation)
        report["modal_inputs"] = modal_inputs(sc, system)  # what entered the model
    report = {"scenario": sc.name, **report}
    if args.json:
        print(json.dumps(report, indent=2, allow_nan=False))
        return 0
    print(f"scenario {sc.name}: CEA of the linear model, {report['model']}")
    for name, src in report.get("modal_inputs", {}).items():
        lo, hi = src["frequency_range_hz"]
        print(f"  {name}: {src['modes_used']} modes, {lo:.1f}-{hi:.1f} Hz, from {src['modal_file'] or src['source']}")
    print(f"  {_model_note(report)}; {report['n_states']} states, {report['n_modes']} modes, "
          f"{report['unstable_count']} unstable (Re > {report['neutral_tolerance']:g} |lambda|)")
    print(f"  {'freq [Hz]':>10s} {'Re [1/s]':>12s} {'zeta':>9s}  {'stable':6s}  dominant components (share)")
    for md in report["modes"]:
        comps = ", ".join(f"{c['body'] + ' ' if c.get('body') else ''}{c['name']} {100 * c['share']:.0f}%"
                          for c in md["components"])
        print(f"  {md['frequency_hz']:10.1f} {md['real_part_per_s']:+12.4g} {md['damping_ratio']:9.5f}  "
              f"{'yes' if md['stable'] else 'NO':6s}  {comps}")
    return 0


def cmd_study(args) -> int:
    from ..scenario import load_scenario
    from ..studies.study import headline, parse_study, run_study

    sc = load_scenario(args.file)
    parse_study(sc.study)  # refuse a bad [study] table before the system is built
    progress = None if args.quiet else (lambda msg: print(f"  {msg}", file=sys.stderr, flush=True))
    summary = run_study(sc, args.out, progress=progress)
    print(f"study {sc.name}: results in {args.out} ({summary['wall_time_s']:.1f} s)")
    for line in headline(summary):
        print(f"  {line}")
    return 0


def cmd_identify(args) -> int:
    from .._io import atomic_folder, json_default
    from ..analysis.identify import TABLE_7_1, THESIS_RANGES, format_table, identify_table
    from ..reports.identify_plots import plot_identified, plot_iso_frequency
    from ..scenario import load_scenario

    sc = load_scenario(args.file)
    system = sc.build_system()
    rows = identify_table(system, TABLE_7_1)
    with atomic_folder(args.out) as tmp:
        report = {"scenario": sc.name, "source": "thesis Table 7.1 (Sec. 7.3)", "thesis_ranges": THESIS_RANGES,
                  "rows": [r.as_dict() for r in rows]}
        (tmp / "identification.json").write_text(json.dumps(report, indent=2, default=json_default))
        (tmp / "identification.txt").write_text(format_table(rows) + "\n")
        for r in rows:
            if r.static_load in (9.8, 49.0, 98.0):  # Fig. 7.10 is drawn for 49 N
                plot_iso_frequency(r.stiffness, tmp / f"fig7_10_{r.static_load:g}N.png",
                                   title=f"{sc.name}: iso-frequency curves at {r.static_load:g} N")
        plot_identified(rows, tmp / "fig7_11_12.png", title=f"{sc.name}: identified contact parameters")
    print(format_table(rows))
    ok = sum(r.stiffness.intersects for r in rows)
    print(f"{ok} of {len(rows)} loads identified; results in {args.out}")
    return 0


def cmd_energy(args) -> int:
    import numpy as np

    from ..analysis.energy import LinearContactModel
    from ..analysis.energy_tracking import track_mode, work_sign_change
    from ..reports.energy_plots import plot_energy_track
    from ..errors import ParameterError, check_positive
    from ..scenario import load_scenario

    parts = args.mu.split(":")
    try:
        lo, hi, count = float(parts[0]), float(parts[1]), int(parts[2])
    except (ValueError, IndexError):
        raise ParameterError("--mu", args.mu, "must be START:STOP:COUNT, e.g. 0:0.5:101") from None
    if not (0.0 <= lo < hi) or count < 3 or not np.isfinite(hi):
        raise ParameterError("--mu", args.mu, "needs 0 <= START < STOP and COUNT >= 3")
    freq = check_positive("--frequency", args.frequency, "Hz")
    sc = load_scenario(args.file)
    model = LinearContactModel.from_system(sc.build_system())
    track = track_mode(model, np.linspace(lo, hi, count), frequency_hz=freq)
    crossings = work_sign_change(track)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    plot_energy_track(track, out / "energy.png", crossings=crossings,
                      title=f"{sc.name}: mode near {freq:g} Hz (after thesis Fig. 4.20-4.21)")
    report = {"scenario": sc.name, "frequency_hz_at_start": freq, "mu": track.mu.tolist(),
              "real_part_per_s": track.eigenvalue.real.tolist(),
              "frequency_hz": (np.abs(track.eigenvalue.imag) / (2 * np.pi)).tolist(),
              "net_work_per_cycle_J_per_J": track.net_work.tolist(),
              "work_sign_changes": [{"mu": c.mu, "direction": c.direction,
                                     "frequency_hz": abs(c.eigenvalue.imag) / (2 * np.pi)} for c in crossings]}
    (out / "energy.json").write_text(json.dumps(report, indent=2))
    for c in crossings:
        kind = "feeds energy (unstable)" if c.direction > 0 else "dissipates (stable)"
        print(f"net work changes sign at mu = {c.mu:.6f} ({abs(c.eigenvalue.imag) / (2 * np.pi):.1f} Hz); above it the mode {kind}")
    if not crossings:
        print("the net work does not change sign over this range")
    print(f"results in {out}")
    return 0


def cmd_rotor_stator(args) -> int:
    from ..errors import ParameterError
    from ..reports.rotor_stator import run_rotor_stator
    from ..scenario import load_scenario

    sc = load_scenario(args.file)
    if not sc.is_rotor_stator:
        raise ParameterError("scenario", args.file, "must hold [disc], [subsystem] and [drive] and no [pin]/[contact]")
    rep = run_rotor_stator(sc, args.out, n=args.n)
    for d, p in rep["pure_wave_stiffness"].items():
        print(f"pure {d} {rep['n']}ND wave at k = {p['stiffness_N_per_m'] / 1e9:.4f} GN/m "
              f"({p['frequency_hz']:.1f} Hz, defect {p['defect']:.1e})")
    print(f"results in {args.out}")
    return 0


def cmd_fe_modes(args) -> int:
    from ..studies.fe_report import run_fe_modes

    summary = run_fe_modes(args.model, args.out)
    print({k: v for k, v in summary.items() if k not in ("families", "pin_on_disc")})
    print(f"results in {args.out}")
    return 0


def cmd_stop(args) -> int:
    from ..studies.stop import load_stop, run_stop_to

    sc, vehicle = load_stop(args.file)
    s = run_stop_to(sc, vehicle, args.out, args.fmus, progress=not args.quiet)
    for k in ("stop_time_s", "squeal_start_time_s", "squeal_start_speed_rpm", "squeal_in_contact_from_speed_rpm",
              "contact_loss_last_speed_rpm", "squeal_frequency_min_hz", "squeal_frequency_max_hz", "realtime_factor",
              "brake_wall_s", "process_cpu_s"):
        print(f"  {k:36s} {s[k]}")
    print(f"results in {args.out}")
    return 0


def cmd_limit_cycle(args) -> int:
    """``brakesqueal limit-cycle FILE --out DIR [--continue NAME --range LO HI]``."""
    from dataclasses import replace

    from ..analysis.limit_cycle import LimitCycleOptions
    from ..studies.limit_cycle_study import run_limit_cycle
    from ..scenario import load_scenario

    sc = load_scenario(args.file)
    opts = LimitCycleOptions()
    opts = replace(opts, harmonics=args.harmonics, max_harmonics=max(opts.max_harmonics, args.harmonics))
    s = run_limit_cycle(sc, args.out, args.parameter, tuple(args.range) if args.range else None,
                        compare=not args.no_compare, options=opts)
    print(f"limit cycle {sc.name} (harmonic balance): results in {args.out}")
    for k in ("squeal_frequency_hz", "limit_cycle_amplitude", "harmonics_used", "residual", "stable", "hb_wall_time_s"):
        print(f"  {k:24s} {s[k]}")
    ti = s.get("time_integration")
    if ti:
        print(f"  against the time integration: frequency {ti['frequency_error_pct']:+.4f} %, amplitude "
              f"{ti['amplitude_error_pct']:+.3f} % (fundamental of the disc velocity)")
    br = s.get("branch")
    if br:
        print(f"  branch in {br['parameter']}: {br['points']} points, Hopf point {br['hopf']}, folds {br['folds']}")
        for note in br["notes"]:
            print(f"    {note}")
    return 0
