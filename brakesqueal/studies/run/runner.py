"""Run a scenario end to end: build, integrate, analyse, write results and plots.

Outputs in the chosen folder (written to a temporary folder first and moved into
place when complete, so an interrupted or failed run leaves nothing half-written):
  summary.json      headline numbers + parameters + solver statistics
  timeseries.csv    channels of :data:`brakesqueal.assembly.monolithic.CHANNELS`, units in the header
  scenario.json     the validated scenario (all defaults filled in)
  fig5_5.png        plots after thesis Fig. 5.5
  spectrogram.png   disc response and spectrogram after Fig. 5.6 / 5.11
  ldv_circular_scan.png  spectrum a 10 Hz circular-scanning LDV sees, after Fig. 5.8 / 7.13
  ldv_line_scan_ods.png  radial ODS from a straight-line scan (eqs. 7.1-7.7), after Fig. 7.14
"""

from __future__ import annotations

import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..._io import atomic_folder, json_default
from ...analysis.signals import LIMIT_CYCLE_SHARE, squeal_metrics
from ...assembly.monolithic import SimulationResult, simulate
from ...assembly.pin_on_disc import PinOnDisc
from ...components.pin import clamp_report
from ...errors import NumericalError, ParameterError, RunStopped
from ...reports.plots import (
    plot_fig5_5,
    plot_ldv_spectrum,
    plot_line_scan_ods,
    plot_spectrogram,
    run_title,
)
from ...scenario import Scenario
from .status import modal_inputs, stopped_message, write_stopped, write_timeseries
from .summary import (
    _frequency_summary,
    _limit_cycle,
    _run_state,
    _squeal,
    linear_model_summary,
    sliding_summary,
)

__all__ = [
    "run_scenario",
    "write_results",
    "linear_model_summary",
    "write_timeseries",
    "ldv_circular_scan",
    "ldv_line_scan",
    "sliding_summary",
    "LIMIT_CYCLE_SHARE",
]

_MIN_SAMPLES = 2000  # below this a run is too short for the spectral and envelope analysis


def ldv_circular_scan(
    system: PinOnDisc,
    result: SimulationResult,
    f_squeal: float,
    scan_hz: float = 10.0,
    radius: float | None = None,
    measured: np.ndarray | None = None,
):
    """What a circular-scanning LDV (thesis Sec. 5.4.1, 7.4.1: 10 Hz scan, same direction as
    the disc) sees over the last scan revolution of the run: returns (times, signal, report)
    or None when the run is shorter than two revolutions. Default radius: 0.9 a.
    ``measured``: the vibrometer's own signal on ``result.t`` (co-simulation LDV FMU).

    Parameters
    ----------
    system : PinOnDisc
        The model.
    result : SimulationResult
        The run.
    f_squeal : float
        Squeal frequency [Hz].
    scan_hz : float
        Scan frequency [Hz].
    radius : float or None
        Scan radius [m] (None: 0.9 a).
    measured : ndarray or None
        The vibrometer's signal on ``result.t`` [m/s] (None: sampled from the model).

    Returns
    -------
    (ndarray, ndarray, dict) or None
        Times [s], LDV signal [m/s] and the report (dominant nodal diameters, sideband
        frequencies [Hz] and amplitudes [m/s]); None for a run shorter than two scan periods.
    """
    from ...analysis.ods import nd_content
    from ...components.ldv import LDV, CircularScan

    t = result.t
    period = 1.0 / scan_hz
    if t[-1] - t[0] < 2 * period:
        return None
    radius = 0.9 * system.disc.outer_radius if radius is None else radius
    fs = 1.0 / (t[1] - t[0])
    ldv = LDV(CircularScan.from_frequency(radius, scan_hz), sample_rate=fs, disc=system.disc)
    tail = t >= t[-1] - period
    v = ldv.sample(t[tail], (t, result.qd[:, : system.nd]), system.disc) if measured is None else measured[tail]
    nd = nd_content(t[tail], v, scan_hz, n_max=8, f_centre=f_squeal)
    n = nd.dominant_n
    sb = nd.sidebands
    lower, upper = sb.at(-n), sb.at(n)
    report = {
        "radius_m": radius,
        "scan_hz": scan_hz,
        "window_s": [float(t[tail][0]), float(t[-1])],
        "dominant_nodal_diameters": int(n),
        "sideband_spacing_hz": float(nd.spacing_hz),
        "sideband_frequencies_hz": [float(f_squeal - n * scan_hz), float(f_squeal + n * scan_hz)],
        "sideband_amplitudes_m_per_s": [float(abs(lower)), float(abs(upper))],
        "height_ratio": float(abs(lower) / abs(upper)) if abs(upper) > 0 else None,
    }
    return t[tail], v, report


def ldv_line_scan(
    system: PinOnDisc,
    result: SimulationResult,
    f_squeal: float,
    scan_hz: float = 20.0,
    order: int = 6,
    window_s: float = 0.1,
    measured: np.ndarray | None = None,
):
    """Straight-line sinusoidal LDV scan along the radius at the pin (theta = 0), eqs. 7.1-7.7,
    over the last ``window_s`` of the run: the polynomial ODS (order ``order``) from the
    sidebands, against the ODS taken directly from the model (least-squares phasor of the
    disc velocity at f_squeal on the same window). Returns (report, curves) or None.

    Parameters
    ----------
    system : PinOnDisc
        The model.
    result : SimulationResult
        The run.
    f_squeal : float
        Squeal frequency [Hz].
    scan_hz : float
        Scan frequency [Hz].
    order : int
        Polynomial order of the ODS.
    window_s : float
        Analysis window at the end of the run [s].
    measured : ndarray or None
        The vibrometer's signal on ``result.t`` [m/s] (None: sampled from the model).

    Returns
    -------
    (dict, tuple) or None
        The report (radius range [m], relative error, sideband mismatch) and the curves
        (r [m], model and fitted real / imaginary ODS); None for a run shorter than two windows.
    """
    from ...analysis.ods import line_scan_ods
    from ...components.ldv import LDV, LineScan

    t = result.t
    if t[-1] - t[0] < 2 * window_s:
        return None
    r0, r1 = (
        system.disc.inner_radius + 0.1 * (system.disc.outer_radius - system.disc.inner_radius),
        system.disc.outer_radius * 0.99,
    )
    scan = LineScan.radial(r0, r1, 0.0, scan_hz)
    ldv = LDV(scan, sample_rate=1.0 / (t[1] - t[0]), disc=system.disc)
    sel = t >= t[-1] - window_s
    qd = result.qd[:, : system.nd]
    v = ldv.sample(t[sel], (t, qd), system.disc) if measured is None else measured[sel]
    ods = line_scan_ods(t[sel], v, f_squeal, scan_hz, order)
    w = 2 * np.pi * f_squeal
    basis = np.column_stack([np.cos(w * t[sel]), np.sin(w * t[sel])])
    coef, *_ = np.linalg.lstsq(basis, qd[sel], rcond=None)  # modal velocity phasors (2, nd)
    x = np.linspace(-1.0, 1.0, 61)
    r, th = scan.position_of(x)
    phi = system.disc.normal_shapes(r, th)
    true_r, true_i = phi @ coef[0], phi @ coef[1]
    fit_r, fit_i = ods.evaluate(x)
    scale = float(np.max(np.hypot(true_r, true_i)))
    err = float(np.max(np.hypot(fit_r - true_r, fit_i - true_i)) / scale)
    report = {
        "radius_range_m": [float(r0), float(r1)],
        "scan_hz": scan_hz,
        "polynomial_order": order,
        "max_error_relative": err,
        "sideband_mismatch": float(ods.mismatch),
    }
    return report, (r, true_r, true_i, fit_r, fit_i)


def run_scenario(scenario: Scenario, out_dir: str | Path, progress: bool = True, resume: bool = False) -> dict:
    """Run ``scenario`` and write its results to ``out_dir``; returns the summary. With
    ``[simulation] checkpoint = true`` or ``resume`` the exponential solver keeps a checkpoint in the
    folder ``<out_dir>.checkpoint`` beside ``out_dir`` (the results folder is written whole at
    the end) and ``resume`` continues an interrupted run from it.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    out_dir : str or Path
        The results folder (written whole at the end).
    progress : bool
        Print the solver's progress.
    resume : bool
        Continue an interrupted run from its checkpoint.

    Returns
    -------
    dict
        The summary (also ``summary.json``).

    Raises
    ------
    ParameterError
        A stop time too short for the analysis (before any work).
    NumericalError
        The run stopped on numerical trouble (the samples up to the last good one are written)
        or is too short to analyse.
    """
    t_start = time.perf_counter()
    sim = scenario.simulation
    if int(round(sim.stop_time * sim.sample_rate)) + 1 < _MIN_SAMPLES:  # refused before any work
        raise ParameterError(
            "simulation.stop_time",
            sim.stop_time,
            f"gives {int(round(sim.stop_time * sim.sample_rate)) + 1} samples at sample_rate = "
            f"{sim.sample_rate:g} Hz; the run's analysis needs {_MIN_SAMPLES}: must be >= "
            f"{(_MIN_SAMPLES - 1) / sim.sample_rate:.6g} s",
        )
    system = scenario.build_system()
    options = scenario.simulation_options(progress)
    if scenario.simulation.checkpoint or resume:
        out = Path(out_dir)
        options = replace(options, checkpoint_dir=str(out.with_name(out.name + ".checkpoint")), resume=resume)
    x0 = None
    if scenario.simulation.initial_state == "sliding":
        x0 = system.sliding_initial_state()
    try:
        result, stop = simulate(system, options, x0), None
    except RunStopped as exc:  # numerical trouble: the samples up to the last good one
        result, stop = exc.partial, exc
    if options.solver == "exponential":
        settings = options.exponential
        solver = {
            "solver": "exponential",
            "max_step_s": settings.max_step,
            "force_rtol": settings.rtol,
            **result.solver_stats,
        }
    else:
        solver = {
            "solver": "scipy",
            "method": options.method,
            "rtol": options.rtol,
            "nfev": result.nfev,
            "njev": result.njev,
        }
    solver.update(integration_wall_time_s=result.wall_time_s, interrupted=result.interrupted)
    if stop is not None:
        write_stopped(scenario, system, result, out_dir, solver, t_start, stop)
        raise NumericalError(stopped_message(stop, out_dir)) from stop
    return write_results(scenario, system, result, out_dir, solver, t_start)


def _check_length(result: SimulationResult) -> None:
    """Refuse a run too short to analyse (before anything is written)."""
    ch = result.channels
    if ch["time"].size < _MIN_SAMPLES:
        why = (
            "interrupted"
            if result.interrupted
            else "contact lost"
            if result.contact_lost and not result.separation_modelled
            else "its stop time"
        )
        raise NumericalError(
            f"the run stopped at t = {ch['time'][-1]:.4g} s with {ch['time'].size} samples "
            f"({why}); too short to analyse (needs {_MIN_SAMPLES}), nothing written"
        )


def _write_plots(tmp: Path, result: SimulationResult, summary: dict, metrics, scans: tuple, title: str) -> None:
    """The run's figures into the folder ``tmp``; ``scans``: the circular and line LDV scans (or None)."""
    circ, line = scans
    shown = {**summary, "squeal_frequency_hz": metrics.squeal_frequency_hz}  # the plots centre on it
    plot_fig5_5(result, shown, tmp / "fig5_5.png", title=title)
    plot_spectrogram(result, shown, tmp / "spectrogram.png", title=title)
    if circ is not None:
        plot_ldv_spectrum(circ[0], circ[1], shown, tmp / "ldv_circular_scan.png", title=title)
    if line is not None:
        plot_line_scan_ods(line[1], summary, tmp / "ldv_line_scan_ods.png", title=title)


def write_results(
    scenario: Scenario,
    system: PinOnDisc,
    result: SimulationResult,
    out_dir: str | Path,
    solver: dict,
    t_start: float,
    extra: dict | None = None,
    ldv: dict | None = None,
    extra_files: dict | None = None,
) -> dict:
    """Analyse a run (monolithic or co-simulated) and write the folder described in the
    module docstring; ``ldv`` may hold measured signals 'ldv_circular' / 'ldv_line' on
    ``result.t`` (the vibrometer FMUs); ``extra`` is merged into the summary;
    ``extra_files`` maps file names to writers ``f(path)`` run inside the output folder.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    system : PinOnDisc
        Its system.
    result : SimulationResult
        The run.
    out_dir : str or Path
        The results folder (replaced atomically).
    solver : dict
        Solver facts for the summary.
    t_start : float
        ``time.perf_counter()`` at the start of the run [s].
    extra : dict or None
        Merged into the summary.
    ldv : dict or None
        Measured 'ldv_circular' / 'ldv_line' signals [m/s].
    extra_files : dict or None
        File name to writer ``f(path)``.

    Returns
    -------
    dict
        The summary written to ``summary.json``.

    Raises
    ------
    NumericalError
        Too few samples to analyse (nothing written).
    """
    out_dir = Path(out_dir)
    ldv = ldv or {}
    ch = result.channels
    _check_length(result)
    metrics = squeal_metrics(ch["time"], ch["disc_normal_velocity"])
    circ = ldv_circular_scan(system, result, metrics.squeal_frequency_hz, measured=ldv.get("ldv_circular"))
    line = ldv_line_scan(system, result, metrics.squeal_frequency_hz, measured=ldv.get("ldv_line"))
    summary = _summary(scenario, system, result, metrics, solver, (circ, line))
    summary.update(extra or {})
    with atomic_folder(out_dir) as tmp:
        write_timeseries(tmp / "timeseries.csv", result)
        (tmp / "scenario.json").write_text(json.dumps(scenario.as_dict(), indent=2))
        _write_plots(tmp, result, summary, metrics, (circ, line), run_title(scenario.name, system))
        for name, writer in (extra_files or {}).items():
            writer(tmp / name)
        summary["wall_time_s"] = time.perf_counter() - t_start
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2, default=json_default))
    return summary


def _summary(
    scenario: Scenario, system: PinOnDisc, result: SimulationResult, metrics, solver: dict, scans: tuple
) -> dict:
    """The run's summary (the module docstring's ``summary.json`` without the wall time): squeal,
    frequencies, growth, limit cycle, contact and sliding, the linear model at mu(V = 1), the
    modal inputs, the vibrometer scans (``scans``: circular, line), solver and system."""
    ch = result.channels
    circ, line = scans
    linear = linear_model_summary(system, float(system.contact.friction.mu(np.array(1.0))))  # at V = 1
    squeal = _squeal(ch, metrics)
    present = squeal["squeal_present"]
    return {
        "scenario": scenario.name,
        "status": "interrupted" if result.interrupted else "completed",
        **squeal,
        **_frequency_summary(ch, metrics, system, present),
        "growth_rate_per_s": metrics.growth_rate_per_s,
        "growth_window_s": metrics.growth_window_s,
        "growth_fit_start_amplitude": metrics.growth_fit_start_amplitude,
        **_limit_cycle(metrics, result, present),
        "limit_cycle_amplitude_unit": "m/s (disc out-of-plane velocity at the contact centre)",
        **_run_state(result, system.contact.nodes),
        **sliding_summary(ch),
        "linear_model": linear,
        "modal_inputs": modal_inputs(scenario, system),
        "ldv_circular_scan": None if circ is None else circ[2],
        "ldv_line_scan": None if line is None else line[0],
        "wall_time_s": None,
        "solver": solver,
        "system": system.describe(),
        "pin_clamp": clamp_report(system.pin.clamp_fits),
    }
