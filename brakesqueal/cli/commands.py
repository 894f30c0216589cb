"""The handlers of the ``brakesqueal`` subcommands that run, co-simulate, build and study (table
and parser: :mod:`brakesqueal.cli`; the analysis handlers are in :mod:`.analysis`): each takes the
parsed arguments, prints its report and returns the exit status."""

from __future__ import annotations

import json
import sys

__all__ = [
    "cmd_run",
    "cmd_build_fmus",
    "cmd_export_ssp",
    "cmd_cosim",
    "cmd_limit_cycle",
    "cmd_study",
    "cmd_identify",
    "cmd_rotor_stator",
    "cmd_fe_modes",
    "cmd_stop",
]


def cmd_run(args) -> int:
    """``brakesqueal run FILE --out DIR``: the monolithic reference run of a scenario
    (:func:`~brakesqueal.studies.run.runner.run_scenario`); prints the squeal frequency [Hz], growth
    rate [1/s], limit-cycle amplitude [m/s] (disc velocity at the contact centre), contact loss,
    wall time [s] and the CEA's least stable mode.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``file`` (scenario TOML), ``out`` (output folder),
        ``quiet`` (no progress bar), ``resume`` (continue from the checkpoint in ``out``).

    Returns
    -------
    int
        Exit status: 0, or 130 when interrupted (partial results written).
    """
    from ..scenario import load_scenario
    from ..studies.run.runner import run_scenario

    sc = load_scenario(args.file)
    summary = run_scenario(sc, args.out, progress=not args.quiet, resume=args.resume)
    keys = ("squeal_frequency_hz", "growth_rate_per_s", "limit_cycle_amplitude", "contact_lost", "wall_time_s")
    lin = summary["linear_model"]
    print(f"scenario {sc.name}: results in {args.out}")
    for k in keys:
        print(f"  {k:24s} {summary[k]}")
    print(f"  linear model (CEA)       {lin['frequency_hz']:.1f} Hz, Re(lambda) = {lin['growth_rate_per_s']:.2f} 1/s")
    if summary["contact_lost"] and summary.get("separation_modelled"):
        print(
            f"  contact lost at t = {summary['contact_lost_time_s']:.6g} s (unilateral contact: the pin "
            f"separates and lands again); out of contact {100 * summary['fraction_out_of_contact']:.1f} % "
            f"of the run"
        )
    elif summary["contact_lost"]:
        print(
            f"brakesqueal: warning: contact lost at t = {summary['contact_lost_time_s']:.6g} s; the bilateral "
            "model (contact.unilateral = false) carries tension from there and is invalid (thesis Sec. "
            "5.4.1); no limit-cycle amplitude is reported",
            file=sys.stderr,
        )
    if summary["interrupted"]:
        hint = " (checkpoint kept: continue with --resume)" if sc.simulation.checkpoint or args.resume else ""
        print(
            f"brakesqueal: interrupted at t = {summary['simulated_time_s']:.6g} s; partial results written{hint}",
            file=sys.stderr,
        )
        return 130
    return 0


def cmd_build_fmus(args) -> int:
    """``brakesqueal build-fmus [--out DIR] [--force] [--fmi 2|3]``: build the FMUs when missing
    or stale (:func:`~brakesqueal.cosim.build.build_fmus`,
    :func:`~brakesqueal.cosim.build_fmi3.build_fmus_fmi3`); prints each FMU's path.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``out`` (FMU folder or None for the default),
        ``force`` (rebuild even when up to date), ``fmi`` (2 or 3; absent: 2).

    Returns
    -------
    int
        Exit status: 0.
    """
    from ..cosim.build import build_fmus, is_stale
    from ..cosim.build_fmi3 import build_fmus_fmi3, is_stale_fmi3

    build, stale_of = (build_fmus_fmi3, is_stale_fmi3) if getattr(args, "fmi", 2) == 3 else (build_fmus, is_stale)
    stale = args.force or stale_of(args.out)
    paths = build(args.out, force=args.force)
    for name, path in paths.items():
        print(f"  {name:18s} {path}")
    print("built" if stale else "up to date")
    return 0


def cmd_export_ssp(args) -> int:
    """``brakesqueal export-ssp FILE --out PACKAGE.ssp``: the scenario's delivered SSP package
    (:func:`~brakesqueal.cosim.ssp_export.export_ssp`).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``file`` (scenario TOML), ``out`` (the ``.ssp`` to
        write), ``fmus`` (FMU folder or None), ``version`` ("1.0" or "2.0"), ``interface``
        ("direct" or "predictive"), ``step`` (libcosim's fixed step [s] or None for the
        interface's default).

    Returns
    -------
    int
        Exit status: 0.
    """
    from ..cosim.ssp_export import export_ssp
    from ..scenario import load_scenario

    sc = load_scenario(args.file)
    from ..cosim.ssp_export import DEFAULT_STEP

    step = DEFAULT_STEP[args.interface] if args.step is None else args.step
    path = export_ssp(sc, args.out, args.fmus, version=args.version, step_size=step, interface=args.interface)
    print(
        f"SSP {args.version} package of {sc.name} (6 FMU instances, {args.interface} contact, initial state "
        f"'{sc.simulation.initial_state}', every parameter, step {step:g} s): {path}"
    )
    return 0


def cmd_cosim(args) -> int:
    """``brakesqueal cosim FILE --out DIR``: the scenario through the five rig FMUs under the fmpy
    master (:func:`~brakesqueal.studies.run.cosim_runner.run_cosim`), compared with the monolithic
    reference; prints the outputs of ``run``, the FMU calls, the coupling residual and the
    differences from the reference [% of the reference].

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``file``, ``out``, ``method`` (jacobi, gauss_seidel
        or implicit), ``step`` (communication step [s]), ``hold`` (foh or zoh), ``stop_time``
        ([s] or None), ``quiet``, ``fmus`` (FMU folder or None), ``no_compare`` (skip the reference).

    Returns
    -------
    int
        Exit status: 0, or 130 when interrupted (partial results written).
    """
    from ..cosim.master import CosimOptions
    from ..scenario import load_scenario
    from ..studies.run.cosim_runner import run_cosim

    sc = load_scenario(args.file)
    opts = CosimOptions(
        method=args.method,
        step=args.step,
        hold=args.hold,
        stop_time=args.stop_time,
        progress=not args.quiet,
        fmu_dir=args.fmus,
    )
    s = run_cosim(sc, args.out, opts, compare=not args.no_compare)
    c = s["cosimulation"]
    print(
        f"scenario {sc.name} co-simulated through 5 FMUs ({c['method']}, H = {c['communication_step_s']:g} s): "
        f"results in {args.out}"
    )
    for k in ("squeal_frequency_hz", "growth_rate_per_s", "limit_cycle_amplitude", "contact_lost", "wall_time_s"):
        print(f"  {k:24s} {s[k]}")
    lm = c["linear_model_from_fmus"]
    print(f"  linear model from FMUs   {lm['frequency_hz']:.1f} Hz, Re(lambda) = {lm['growth_rate_per_s']:.2f} 1/s")
    print(
        f"  FMU calls                {sum(c['fmu_calls'].values())}, coupling residual max {c['coupling_residual_max']}"
    )
    a = s.get("agreement_with_monolithic")
    if a:
        print("  agreement with the monolithic reference (co-simulation - reference, % of reference):")
        print(
            f"    squeal frequency {_pct(a['squeal_frequency_pct'], '+.3f')} %, growth rate "
            f"{_pct(a['growth_rate_pct'], '+.2f')} %, limit-cycle amplitude "
            f"{_pct(a['limit_cycle_amplitude_pct'], '+.2f')} %, disc velocity signal max difference "
            f"{a['disc_velocity_max_difference_pct']:.2f} % of its peak"
        )
    if s["interrupted"]:
        print(
            f"brakesqueal: interrupted at t = {s['simulated_time_s']:.6g} s; partial results written", file=sys.stderr
        )
        return 130
    return 0


def _pct(value, spec: str) -> str:
    """A percentage, or 'n/a' where a run was too short to give the number."""
    return "n/a" if value is None else format(value, spec)


def cmd_study(args) -> int:
    """``brakesqueal study FILE --out DIR``: the parameter study of the file's ``[study]`` table
    (:func:`~brakesqueal.studies.study.run.run_study`; the table is checked before the system is
    built); prints its headline.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``file``, ``out``, ``quiet`` (no progress lines).

    Returns
    -------
    int
        Exit status: 0.
    """
    from ..scenario import load_scenario
    from ..studies.study.run import headline, parse_study, run_study

    sc = load_scenario(args.file)
    parse_study(sc.study)  # refuse a bad [study] table before the system is built
    progress = None if args.quiet else (lambda msg: print(f"  {msg}", file=sys.stderr, flush=True))
    summary = run_study(sc, args.out, progress=progress)
    print(f"study {sc.name}: results in {args.out} ({summary['wall_time_s']:.1f} s)")
    for line in headline(summary):
        print(f"  {line}")
    return 0


def cmd_identify(args) -> int:
    """``brakesqueal identify FILE --out DIR``: contact stiffness and damping identified from the
    frequencies of thesis Table 7.1 (Sec. 7.3), with the iso-frequency plots (Fig. 7.10) and
    the identified parameters against load (Figs. 7.11-7.12); the folder is written atomically.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``file`` (scenario TOML), ``out`` (output folder).

    Returns
    -------
    int
        Exit status: 0.
    """
    from .._io import atomic_folder, json_default
    from ..analysis.identify import TABLE_7_1, THESIS_RANGES, format_table, identify_table
    from ..reports.identify_plots import plot_identified, plot_iso_frequency
    from ..scenario import load_scenario

    sc = load_scenario(args.file)
    system = sc.build_system()
    rows = identify_table(system, TABLE_7_1)
    with atomic_folder(args.out) as tmp:
        report = {
            "scenario": sc.name,
            "source": "thesis Table 7.1 (Sec. 7.3)",
            "thesis_ranges": THESIS_RANGES,
            "rows": [r.as_dict() for r in rows],
        }
        (tmp / "identification.json").write_text(json.dumps(report, indent=2, default=json_default))
        (tmp / "identification.txt").write_text(format_table(rows) + "\n")
        for r in rows:
            if r.static_load in (9.8, 49.0, 98.0):  # Fig. 7.10 is drawn for 49 N
                plot_iso_frequency(
                    r.stiffness,
                    tmp / f"fig7_10_{r.static_load:g}N.png",
                    title=f"{sc.name}: iso-frequency curves at {r.static_load:g} N",
                )
        plot_identified(rows, tmp / "fig7_11_12.png", title=f"{sc.name}: identified contact parameters")
    print(format_table(rows))
    ok = sum(r.stiffness.intersects for r in rows)
    print(f"{ok} of {len(rows)} loads identified; results in {args.out}")
    return 0


def cmd_rotor_stator(args) -> int:
    """``brakesqueal rotor-stator FILE --out DIR [--n N]``: the Ch. 2 rotor / stator report
    (:func:`~brakesqueal.reports.rotor_stator.run_rotor_stator`); prints the subsystem stiffness
    [GN/m] and frequency [Hz] of each pure travelling wave of ``n`` nodal diameters.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``file`` (a scenario with ``[disc]``, ``[subsystem]``,
        ``[drive]`` and no ``[pin]`` / ``[contact]``), ``out``, ``n`` (nodal diameters).

    Returns
    -------
    int
        Exit status: 0; ParameterError for a scenario that is not a rotor / stator one.
    """
    from ..errors import ParameterError
    from ..reports.rotor_stator import run_rotor_stator
    from ..scenario import load_scenario

    sc = load_scenario(args.file)
    if not sc.is_rotor_stator:
        raise ParameterError("scenario", args.file, "must hold [disc], [subsystem] and [drive] and no [pin]/[contact]")
    rep = run_rotor_stator(sc, args.out, n=args.n)
    for d, p in rep["pure_wave_stiffness"].items():
        print(
            f"pure {d} {rep['n']}ND wave at k = {p['stiffness_N_per_m'] / 1e9:.4f} GN/m "
            f"({p['frequency_hz']:.1f} Hz, defect {p['defect']:.1e})"
        )
    print(f"results in {args.out}")
    return 0


def cmd_fe_modes(args) -> int:
    """``brakesqueal fe-modes MODEL --out DIR``: the 3D FE modal model of a thesis disc, tophat or
    the Ch. 4 disc and pin (Tables 3.1-3.4; :func:`~brakesqueal.studies.model.fe_report.run_fe_modes`).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``model`` (table3.1 ... table3.4 or ch4), ``out``.

    Returns
    -------
    int
        Exit status: 0.
    """
    from ..studies.model.fe_report import run_fe_modes

    summary = run_fe_modes(args.model, args.out)
    print({k: v for k, v in summary.items() if k not in ("families", "pin_on_disc")})
    print(f"results in {args.out}")
    return 0


def cmd_stop(args) -> int:
    """``brakesqueal stop FILE --out DIR``: the braking stop, the PinOnDiscBrake FMU in the
    quarter-vehicle FMU under fmpy (:func:`~brakesqueal.studies.stop.run.run_stop_to`); prints the
    stop time [s], squeal onset time [s] and speed [rev/min], the squeal frequency range [Hz],
    the real-time factor and the times spent [s].

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``file`` (scenario TOML with ``[vehicle]``), ``out``,
        ``fmus`` (FMU folder or None), ``quiet``.

    Returns
    -------
    int
        Exit status: 0.
    """
    from ..studies.stop.run import load_stop, run_stop_to

    sc, vehicle = load_stop(args.file)
    s = run_stop_to(sc, vehicle, args.out, args.fmus, progress=not args.quiet)
    for k in (
        "stop_time_s",
        "squeal_start_time_s",
        "squeal_start_speed_rpm",
        "squeal_in_contact_from_speed_rpm",
        "contact_loss_last_speed_rpm",
        "squeal_frequency_min_hz",
        "squeal_frequency_max_hz",
        "realtime_factor",
        "brake_wall_s",
        "process_cpu_s",
    ):
        print(f"  {k:36s} {s[k]}")
    print(f"results in {args.out}")
    return 0


def cmd_limit_cycle(args) -> int:
    """``brakesqueal limit-cycle FILE --out DIR [--continue NAME --range LO HI]``: the limit cycle
    by harmonic balance (:func:`~brakesqueal.studies.run.limit_cycle_study.run_limit_cycle`), and
    with ``--continue`` its branch in one parameter; prints the frequency [Hz], amplitude,
    harmonics used, residual, stability and the differences from the time integration [%].

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``file``, ``out``, ``parameter`` (the continuation parameter or
        None), ``range`` ((lo, hi) in the parameter's unit, or None), ``harmonics`` (first
        level of the harmonics' convergence check), ``no_compare`` (skip the time integration).

    Returns
    -------
    int
        Exit status: 0.
    """
    from dataclasses import replace

    from ..analysis.limit_cycle import LimitCycleOptions
    from ..scenario import load_scenario
    from ..studies.run.limit_cycle_study import run_limit_cycle

    sc = load_scenario(args.file)
    opts = LimitCycleOptions()
    opts = replace(opts, harmonics=args.harmonics, max_harmonics=max(opts.max_harmonics, args.harmonics))
    s = run_limit_cycle(
        sc,
        args.out,
        args.parameter,
        tuple(args.range) if args.range else None,
        compare=not args.no_compare,
        options=opts,
    )
    print(f"limit cycle {sc.name} (harmonic balance): results in {args.out}")
    for k in ("squeal_frequency_hz", "limit_cycle_amplitude", "harmonics_used", "residual", "stable", "hb_wall_time_s"):
        print(f"  {k:24s} {s[k]}")
    ti = s.get("time_integration")
    if ti:
        print(
            f"  against the time integration: frequency {ti['frequency_error_pct']:+.4f} %, amplitude "
            f"{ti['amplitude_error_pct']:+.3f} % (fundamental of the disc velocity)"
        )
    br = s.get("branch")
    if br:
        print(f"  branch in {br['parameter']}: {br['points']} points, Hopf point {br['hopf']}, folds {br['folds']}")
        for note in br["notes"]:
            print(f"    {note}")
    return 0
