"""The handlers of the analysis subcommands of ``brakesqueal`` (table and parser:
:mod:`brakesqueal.cli`): modal tables, matrix export, linearisation, CEA, the quadratic
eigenvalue problem over speed and the energy diagnosis. Each takes the parsed arguments,
prints its report and returns the exit status."""
from __future__ import annotations

import json
import sys
from pathlib import Path

__all__ = ["cmd_modes", "cmd_export", "cmd_linearize", "cmd_cea", "cmd_qep", "cmd_energy"]


def _modes(sc) -> dict:
    from ..components.pin import clamp_report

    out = {}
    out["disc"] = {"source": "file" if "disc" in sc.present else "defaults", "modes": sc.build_disc().modal_table()}
    pin = sc.build_pin()
    out["pin"] = {"source": "file" if "pin" in sc.present else "defaults", "modes": pin.modal_table()}
    if pin.clamp_fits:
        out["pin"]["clamp"] = clamp_report(pin.clamp_fits)
    return out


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
    from ..analysis.cea import cea_report, coordinate_labels
    from ..assembly.export import check_model_path, export_linear_model
    from ..assembly.linear import linear_model
    from ..assembly.speed_matrices import reassembly_error, speed_matrices
    from ..errors import NumericalError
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
    mats = speed_matrices(system, report["friction_coefficient"], with_friction_slope=args.friction_slope)
    err = reassembly_error(system, mats, report["friction_coefficient"], with_friction_slope=args.friction_slope)
    if err > 1e-12:  # the split must reassemble the linear model to round-off
        raise NumericalError(f"linearize: the speed matrices reassemble the linear model only to {err:.3g}")
    extra["speed_matrices_reassembly_error"] = err
    path = export_linear_model(args.out, ss, extra, param="--out", speed_matrices=mats)
    print(f"wrote {path}: {len(ss.states)} states, {len(ss.inputs)} input(s), {len(ss.outputs)} outputs")
    print(f"  speed matrices {', '.join(k for k in mats if k != 'speed_rad_per_s')} at unit speed "
          f"(reassembled at {mats['speed_rad_per_s']:.4g} rad/s to {err:.1e})")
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
        from ..studies.run.status import modal_inputs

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


def _qep_speeds(args, notes: dict) -> tuple:
    import numpy as np

    from ..errors import ParameterError, check_count, check_finite

    if args.speed is not None and args.speed_range is not None:
        raise ParameterError("--speed", args.speed, "give --speed or --speed-range, not both")
    if args.speed_range is not None:
        w0, w1 = (check_finite("--speed-range", v) for v in args.speed_range[:2])
        n = args.speed_range[2]
        count = check_count("--speed-range N", int(n) if float(n).is_integer() else n, 1, 100000)
        if not w1 >= w0:
            raise ParameterError("--speed-range", args.speed_range, "needs W0 <= W1")
        return tuple(float(v) for v in np.linspace(w0, w1, count))
    if args.speed is not None:
        return (check_finite("--speed", args.speed),)
    if "speed_rad_per_s" in notes:
        return (notes["speed_rad_per_s"],)
    raise ParameterError("--speed", None, "the file gives no speed: give --speed W or --speed-range W0 W1 N [rad/s]")


def cmd_qep(args) -> int:
    from ..studies.qep.files import load_speed_matrices
    from ..studies.qep.run import QepSettings, run_qep

    band = None if args.band is None else (float(args.band[0]), float(args.band[1]))
    sm = load_speed_matrices(args.file, mass_check=not args.no_mass_check)
    st = QepSettings(_qep_speeds(args, sm.notes), band, args.method, args.modes or 0, args.zeta_max, args.nev)
    progress = None if args.json else (lambda msg: print(f"  {msg}", file=sys.stderr, flush=True))
    report = run_qep(sm, st, args.out, progress=progress)
    if args.json:
        print(json.dumps(report, indent=1, allow_nan=False))
        return 0
    print(f"{args.file}: {report['n_dofs']} DOFs, matrices {', '.join(report['matrices'])}; method "
          f"{report['solver']['method']}, {len(st.speeds)} speed(s), {report['solver']['wall_time_s']:.2f} s")
    print(f"  {len(report['modes'])} modes in {report['n_tracks']} tracks, {report['unstable_count']} unstable")
    if report["most_unstable"]:
        m = report["most_unstable"]
        print(f"  most unstable: {m['frequency_hz']:.2f} Hz, Re = {m['real_part_per_s']:+.4g} 1/s at "
              f"W = {m['speed_rad_per_s']:.4g} rad/s")
    proj = report["solver"].get("projection")
    if proj:
        e = proj["error_against_full_band_solve"]
        print(f"  projection on {proj['n_modes']} modes (to {proj['highest_mode_hz']:.0f} Hz): frequency error "
              f"{e.get('max_frequency_error_pct', float('nan')):.2g} %, "
              f"real part {e.get('max_real_part_error_per_s', float('nan')):.3g} 1/s")
    print(f"results in {args.out}")
    return 0


def _range(flag: str, text: str, lo_min: float = 0.0):
    """np.linspace of a START:STOP:COUNT option."""
    import numpy as np

    from ..errors import ParameterError

    parts = text.split(":")
    try:
        lo, hi, count = float(parts[0]), float(parts[1]), int(parts[2])
    except (ValueError, IndexError):
        raise ParameterError(flag, text, "must be START:STOP:COUNT, e.g. 0:0.5:101") from None
    if not (lo_min <= lo < hi) or count < 3 or not np.isfinite(hi) or len(parts) != 3:
        raise ParameterError(flag, text, f"needs {lo_min:g} <= START < STOP and COUNT >= 3")
    return np.linspace(lo, hi, count)


def _unstable_edges(track, rel: float = 1e-6) -> list:
    """(value, +1 / -1) midway between the grid points where the track turns unstable / stable."""
    import numpy as np

    unstable = track.eigenvalue.real > rel * np.abs(track.eigenvalue)
    k = np.flatnonzero(unstable[1:] != unstable[:-1])
    return [(float(0.5 * (track.x[i] + track.x[i + 1])), 1 if unstable[i + 1] else -1) for i in k]


def _energy_kn(args, sc, model, out: Path) -> int:
    """``brakesqueal energy --kn``: modes over k_n at a fixed mu (Fig. 4.17-4.18)."""

    from ..analysis.energy_tracking import track_mode_kn
    from ..errors import ParameterError, check_positive, check_range
    from ..reports.energy_plots import plot_phase_tracks

    kns = _range("--kn", args.kn)
    try:
        mu = float(args.mu)
    except ValueError:
        raise ParameterError("--mu", args.mu, "must be one value with --kn") from None
    check_range("--mu", mu, 0.0, 10.0)
    try:
        freqs = [check_positive("--frequency", float(f), "Hz") for f in args.frequency.split(",")]
    except ValueError:
        raise ParameterError("--frequency", args.frequency, "must be a comma list of frequencies [Hz]") from None
    kn_ref = check_positive("contact.normal_stiffness_per_length", sc.contact.normal_stiffness_per_length, "N/m^2")
    tracks = [track_mode_kn(model, kns, mu, kn_ref, f) for f in freqs]
    # an undamped model's stable modes have Re(lambda) = 0 up to round-off: unstable where it
    # exceeds 1e-6 |lambda|; events between grid points (half a step of resolution)
    events = {f: _unstable_edges(tr) for f, tr in zip(freqs, tracks)}
    out.mkdir(parents=True, exist_ok=True)
    plot_phase_tracks(tracks, out / "fig4_17_18_kn.png", crossings=[x for e in events.values() for x, _ in e],
                      title=f"{sc.name}: modes over k_n at mu = {mu:g} (after thesis Fig. 4.17-4.18)")
    h = model.nodes // 2
    report = {"scenario": sc.name, "mu": mu, "node": h, "tracks": [
        {"frequency_hz_at_start": f, "normal_stiffness_per_length": tr.x.tolist(),
         "real_part_per_s": tr.eigenvalue.real.tolist(), "frequency_hz": tr.frequency_hz.tolist(),
         "phase_friction_pin_deg": tr.phases["friction_pin"][:, h].tolist(),
         "phase_friction_disc_deg": tr.phases["friction_disc"][:, h].tolist(),
         "work_friction_pin": tr.totals["friction_pin"].tolist(),
         "work_friction_disc": tr.totals["friction_disc"].tolist(),
         "instability_edges": [{"normal_stiffness_per_length": x, "direction": d} for x, d in events[f]]}
        for f, tr in zip(freqs, tracks)]}
    (out / "energy_kn.json").write_text(json.dumps(report, indent=2))
    step = (kns[1] - kns[0]) / 2e9
    for f in freqs:
        for x, d in events[f]:
            print(f"mode from {f:g} Hz: {'unstable' if d > 0 else 'stable'} above k_n = {x / 1e9:.4f} "
                  f"+- {step:.4f} GN/m^2")
    print(f"results in {out}")
    return 0


def cmd_energy(args) -> int:
    import numpy as np

    from ..analysis.energy import LinearContactModel
    from ..analysis.energy_tracking import track_mode, work_sign_change
    from ..errors import ParameterError, check_positive
    from ..reports.energy_plots import plot_energy_track
    from ..scenario import load_scenario

    sc = load_scenario(args.file)
    out = Path(args.out)
    if args.kn:
        return _energy_kn(args, sc, LinearContactModel.from_system(sc.build_system()), out)
    mus = _range("--mu", args.mu)
    try:
        freq = check_positive("--frequency", float(args.frequency), "Hz")
    except ValueError:
        raise ParameterError("--frequency", args.frequency, "must be a frequency [Hz]") from None
    model = LinearContactModel.from_system(sc.build_system())
    track = track_mode(model, mus, frequency_hz=freq)
    crossings = work_sign_change(track)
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
        print(f"net work changes sign at mu = {c.mu:.6f} ({abs(c.eigenvalue.imag) / (2 * np.pi):.1f} Hz); "
              f"above it the mode {kind}")
    if not crossings:
        print("the net work does not change sign over this range")
    print(f"results in {out}")
    return 0
