"""The handlers of the analysis subcommands of ``brakesqueal`` (table and parser:
:mod:`brakesqueal.cli`): modal tables, matrix export, linearisation, CEA, the quadratic
eigenvalue problem over speed (the energy diagnosis: :mod:`.energy`). Each takes the parsed
arguments, prints its report and returns the exit status."""

from __future__ import annotations

import json
import sys
from pathlib import Path

__all__ = ["cmd_modes", "cmd_export", "cmd_linearize", "cmd_cea", "cmd_qep"]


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
    """``brakesqueal modes FILE [--json]``: the modal tables of the scenario's disc and pin
    (frequency [Hz] and damping ratio of each mode; the pin's clamp fit where it has one).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``file`` (scenario TOML), ``json`` (print the tables as
        JSON).

    Returns
    -------
    int
        Exit status: 0.
    """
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
    """``brakesqueal export-modes FILE --out DIR``: the disc's and the pin's modal models as UFF
    files (datasets 2411 + 55; the pin's at its contact points), ``disc.uff`` and ``pin.uff``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``file`` (scenario TOML), ``out`` (output folder,
        created when missing).

    Returns
    -------
    int
        Exit status: 0.
    """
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
    return (
        f"mu = {report['friction_coefficient']:.7g} ({src}), friction slope "
        f"{'included' if report['friction_slope_included'] else 'not included'}, disc speed "
        f"{report['speed_rad_per_s']:.4g} rad/s"
    )


def cmd_linearize(args) -> int:
    """``brakesqueal linearize FILE --out PATH``: the linear model (state space and M, Cd, K) with
    the speed matrices D1, DR, DG, K1, KR, KGEO, KW at unit speed, as ``.mat`` or ``.npz``; the
    split is checked to reassemble the linear model at the scenario's speed to 1e-12.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``file`` (scenario TOML), ``out`` (``.mat`` or ``.npz``,
        checked before the build), ``mu`` (friction coefficient or None for mu(V = 1)),
        ``friction_slope`` (include the P0 dmu/dV term).

    Returns
    -------
    int
        Exit status: 0; NumericalError when the speed matrices do not reassemble the model.
    """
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
        "scenario_name": sc.name,
        "scenario_file": str(Path(args.file).resolve()),
        "scenario": sc.as_dict(),
        "model": report["model"],
        "friction_coefficient": report["friction_coefficient"],
        "friction_coefficient_source": report["friction_coefficient_source"],
        "friction_slope_included": report["friction_slope_included"],
        "speed_rad_per_s": report["speed_rad_per_s"],
        "n_disc_modes": system.nd,
        "n_pin_modes": system.np_,
        "contact_nodes": system.contact.nodes,
        "coordinate_labels": coordinate_labels(system),
        "unstable_count": report["unstable_count"],
        "least_stable_frequency_hz": least["frequency_hz"],
        "least_stable_real_part_per_s": least["real_part_per_s"],
    }
    mats = speed_matrices(system, report["friction_coefficient"], with_friction_slope=args.friction_slope)
    err = reassembly_error(system, mats, report["friction_coefficient"], with_friction_slope=args.friction_slope)
    if err > 1e-12:  # the split must reassemble the linear model to round-off
        raise NumericalError(f"linearize: the speed matrices reassemble the linear model only to {err:.3g}")
    extra["speed_matrices_reassembly_error"] = err
    path = export_linear_model(args.out, ss, extra, param="--out", speed_matrices=mats)
    print(f"wrote {path}: {len(ss.states)} states, {len(ss.inputs)} input(s), {len(ss.outputs)} outputs")
    print(
        f"  speed matrices {', '.join(k for k in mats if k != 'speed_rad_per_s')} at unit speed "
        f"(reassembled at {mats['speed_rad_per_s']:.4g} rad/s to {err:.1e})"
    )
    print(f"  {_model_note(report)}")
    print(
        f"  least stable mode {least['frequency_hz']:.1f} Hz, Re(lambda) = {least['real_part_per_s']:+.4g} 1/s; "
        f"{report['unstable_count']} unstable"
    )
    return 0


def cmd_cea(args) -> int:
    """``brakesqueal cea FILE [--json]``: complex eigenvalue analysis of the scenario's linear model
    (eq. 4.18 with the disc rotation terms, eq. 4.18 exactly with ``--no-rotation``; a rotor /
    stator scenario by eqs. 2.11-2.14): frequency [Hz], real part [1/s], damping ratio,
    stability and dominant components of each mode.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``file`` (scenario TOML), ``json`` (print the report as
        JSON), ``mu`` (friction coefficient or None), ``friction_slope`` (include the P0 dmu/dV
        term), ``no_rotation`` (drop the disc rotation terms).

    Returns
    -------
    int
        Exit status: 0; ParameterError for ``--friction-slope`` with ``--no-rotation``.
    """
    from ..analysis.cea import cea_report
    from ..scenario import load_scenario

    mu = _mu_arg(args)
    if args.no_rotation and args.friction_slope:
        from ..errors import ParameterError

        raise ParameterError(
            "--friction-slope",
            True,
            "cannot be combined with --no-rotation (the slope term refers to the sliding speed)",
        )
    sc = load_scenario(args.file)
    if sc.is_rotor_stator:  # Ch. 2: disc + stationary subsystem, eqs. (2.11)-(2.14)
        from ..assembly.rotor_stator import rotor_stator_matrices

        disc = sc.build_disc()
        speed = 0.0 if args.no_rotation else sc.build_drive().speed(0.0)
        report = cea_report(
            rotor_stator_matrices(disc, sc.build_subsystem(), speed), labels=[f"disc {lab}" for lab in disc.labels]
        )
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
    print(
        f"  {_model_note(report)}; {report['n_states']} states, {report['n_modes']} modes, "
        f"{report['unstable_count']} unstable (Re > {report['neutral_tolerance']:g} |lambda|)"
    )
    print(f"  {'freq [Hz]':>10s} {'Re [1/s]':>12s} {'zeta':>9s}  {'stable':6s}  dominant components (share)")
    for md in report["modes"]:
        comps = ", ".join(
            f"{c['body'] + ' ' if c.get('body') else ''}{c['name']} {100 * c['share']:.0f}%" for c in md["components"]
        )
        print(
            f"  {md['frequency_hz']:10.1f} {md['real_part_per_s']:+12.4g} {md['damping_ratio']:9.5f}  "
            f"{'yes' if md['stable'] else 'NO':6s}  {comps}"
        )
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
    """``brakesqueal qep FILE --out DIR``: the quadratic eigenvalue problem
    (lambda^2 M + lambda D(W) + K(W)) x = 0 of a model given by its speed matrices, over the
    disc speeds W [rad/s] (:func:`~brakesqueal.studies.qep.run.run_qep`): dense, sparse band
    or modal projection; prints the modes, tracks and the most unstable mode.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``file`` (.mat, .npz or a folder of .mtx), ``out``,
        ``speed`` (W [rad/s] or None), ``speed_range`` ((W0, W1, N) or None), ``band`` ((F0, F1)
        [Hz] or None), ``method`` (auto, dense, band, projection), ``modes`` (projection: number
        of undamped modes), ``zeta_max`` (band: largest |damping ratio|), ``nev`` (band:
        eigenvalues per shift), ``no_mass_check``, ``json``.

    Returns
    -------
    int
        Exit status: 0.
    """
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
    print(
        f"{args.file}: {report['n_dofs']} DOFs, matrices {', '.join(report['matrices'])}; method "
        f"{report['solver']['method']}, {len(st.speeds)} speed(s), {report['solver']['wall_time_s']:.2f} s"
    )
    print(f"  {len(report['modes'])} modes in {report['n_tracks']} tracks, {report['unstable_count']} unstable")
    if report["most_unstable"]:
        m = report["most_unstable"]
        print(
            f"  most unstable: {m['frequency_hz']:.2f} Hz, Re = {m['real_part_per_s']:+.4g} 1/s at "
            f"W = {m['speed_rad_per_s']:.4g} rad/s"
        )
    proj = report["solver"].get("projection")
    if proj:
        e = proj["error_against_full_band_solve"]
        print(
            f"  projection on {proj['n_modes']} modes (to {proj['highest_mode_hz']:.0f} Hz): frequency error "
            f"{e.get('max_frequency_error_pct', float('nan')):.2g} %, "
            f"real part {e.get('max_real_part_error_per_s', float('nan')):.3g} 1/s"
        )
    print(f"results in {args.out}")
    return 0
