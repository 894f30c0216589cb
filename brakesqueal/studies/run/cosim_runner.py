"""``brakesqueal cosim FILE``: a scenario through the FMUs, written like ``brakesqueal run``,
with its agreement with the monolithic reference (the same scenario integrated by
:func:`brakesqueal.assembly.monolithic.simulate`) and ``coupling.csv``: per communication
step the coupling residual max |f1 - g(y1)| / max |f0| (empty for the explicit methods)
and the number of body steps taken (predictor, correctors, adaptive sub-steps)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ...analysis.signals import squeal_metrics
from ...assembly.monolithic import SimulationResult, simulate
from ...cosim.master import CosimOptions, CosimResult, cosimulate
from ...errors import NumericalError, RunStopped
from ...scenario import Scenario
from .runner import write_results
from .status import stopped_message, write_stopped

__all__ = ["run_cosim", "agreement", "as_simulation_result"]


def as_simulation_result(r: CosimResult, separation_modelled: bool = False) -> SimulationResult:
    """A co-simulation result as a :class:`SimulationResult` (no Jacobian counts).

    Parameters
    ----------
    r : CosimResult
        The co-simulation's samples and channels.
    separation_modelled : bool
        The friction-interface FMU's contact is unilateral (a node that lifts off carries
        nothing), so a run that loses contact stays valid, as the monolithic runs say it.

    Returns
    -------
    SimulationResult
    """
    return SimulationResult(
        r.t,
        r.q,
        r.qd,
        r.channels,
        0,
        0,
        r.wall_time_s,
        r.interrupted,
        r.contact_lost,
        r.contact_lost_time,
        bool(separation_modelled),
    )


def agreement(cosim: dict, reference: dict, t_ref: np.ndarray, v_ref: np.ndarray, t: np.ndarray, v: np.ndarray) -> dict:
    """Relative differences [%] of the headline numbers and of the disc velocity signal
    (max over the run, relative to the reference's maximum); None where either run has no
    value (too short for a growth rate or a limit cycle).

    Parameters
    ----------
    cosim, reference : dict
        squeal_frequency_hz [Hz], growth_rate_per_s [1/s] and limit_cycle_amplitude (or None) of
        the co-simulation and of the monolithic reference.
    t_ref, v_ref : ndarray
        Time [s] and disc normal velocity [m/s] of the reference.
    t, v : ndarray
        Time [s] and disc normal velocity [m/s] of the co-simulation.

    Returns
    -------
    dict
        The relative differences [%] (None where a value is missing) and the reference's values.
    """

    def pct(a, b):
        if a is None or b is None:  # a run too short for a growth rate or a limit cycle
            return None
        return float(100.0 * (a - b) / abs(b)) if b else float("nan")

    vi = np.interp(t, t_ref, v_ref)
    return {
        "squeal_frequency_pct": pct(cosim["squeal_frequency_hz"], reference["squeal_frequency_hz"]),
        "growth_rate_pct": pct(cosim["growth_rate_per_s"], reference["growth_rate_per_s"]),
        "limit_cycle_amplitude_pct": pct(cosim["limit_cycle_amplitude"], reference["limit_cycle_amplitude"]),
        "disc_velocity_max_difference_pct": float(100.0 * np.max(np.abs(v - vi)) / np.max(np.abs(v_ref))),
        "reference": {k: reference[k] for k in ("squeal_frequency_hz", "growth_rate_per_s", "limit_cycle_amplitude")},
    }


def run_cosim(
    scenario: Scenario, out_dir: str | Path, options: CosimOptions = CosimOptions(), compare: bool = True
) -> dict:
    """Co-simulate, compare (optionally) and write; returns the summary.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    out_dir : str or Path
        The results folder.
    options : CosimOptions
        Method, communication step [s], hold, tolerance and progress of the co-simulation.
    compare : bool
        Also run the monolithic model and report the agreement.

    Returns
    -------
    dict
        The summary (also written to the folder).

    Raises
    ------
    NumericalError
        The co-simulation diverged (the samples up to the last good one are written).
    """
    t_start = time.perf_counter()
    r = cosimulate(scenario, options)
    system = scenario.build_system()
    res = as_simulation_result(r, separation_modelled=bool(system.contact.unilateral))
    if r.diverged:  # numerical trouble: the samples up to the last good one, status 'diverged'
        stop = RunStopped("diverged", r.failure_time, r.state_norm, r.diverged, res, float(r.t[-1]))
        write_stopped(
            scenario,
            system,
            res,
            out_dir,
            {
                "method": f"co-simulation ({options.method})",
                "communication_step_s": options.step,
                "fmu_calls": r.fmu_calls,
            },
            t_start,
            stop,
        )
        raise NumericalError(stopped_message(stop, out_dir)) from stop
    extra = {"cosimulation": _cosim_info(r, options)}
    if compare:
        extra["agreement_with_monolithic"] = _compare(scenario, system, r, options.progress)
    solver = {
        "method": f"co-simulation ({options.method})",
        "communication_step_s": options.step,
        "interrupted": r.interrupted,
    }
    return write_results(
        scenario, system, res, out_dir, solver, t_start, extra, r.ldv, {"coupling.csv": _coupling_csv(r, options.step)}
    )


def _cosim_info(r: CosimResult, options: CosimOptions) -> dict:
    """The summary's ``cosimulation`` entry: method and step, FMU calls and steps, body steps per
    communication step, the coupling residual's maximum and 99th percentile, the loop's wall
    time and the linear model identified from the FMUs."""
    finite = r.residual[np.isfinite(r.residual)]
    return {
        "method": options.method,
        "communication_step_s": options.step,
        "hold": options.hold,
        "newton_tolerance": options.tolerance,
        "fmu_calls": r.fmu_calls,
        "fmu_steps": r.fmu_steps,
        "body_steps_per_communication_step": float(np.mean(r.iterations)) if r.iterations.size else None,
        "coupling_residual_max": float(finite.max()) if finite.size else None,
        "coupling_residual_p99": float(np.percentile(finite, 99)) if finite.size else None,
        "adaptive_substeps": r.substeps,
        "loop_wall_time_s": r.wall_time_s,
        "linear_model_from_fmus": {
            "frequency_hz": r.linear_model_frequency_hz,
            "growth_rate_per_s": r.linear_model_growth_rate,
        },
    }


def _compare(scenario: Scenario, system, r: CosimResult, progress: bool) -> dict:
    """The same scenario integrated by the monolithic model, and the co-simulation's
    :func:`agreement` with it (with the reference's wall time)."""
    ref = simulate(
        system,
        scenario.simulation_options(progress),
        system.sliding_initial_state() if scenario.simulation.initial_state == "sliding" else None,
    )
    m = squeal_metrics(ref.channels["time"], ref.channels["disc_normal_velocity"])
    mine = squeal_metrics(r.channels["time"], r.channels["disc_normal_velocity"])
    reference = {
        "squeal_frequency_hz": m.squeal_frequency_hz,
        "growth_rate_per_s": m.growth_rate_per_s,
        "limit_cycle_amplitude": m.limit_cycle_amplitude,
    }
    cos = {
        "squeal_frequency_hz": mine.squeal_frequency_hz,
        "growth_rate_per_s": mine.growth_rate_per_s,
        "limit_cycle_amplitude": mine.limit_cycle_amplitude,
    }
    out = agreement(
        cos, reference, ref.t, ref.channels["disc_normal_velocity"], r.t, r.channels["disc_normal_velocity"]
    )
    out["reference_wall_time_s"] = ref.wall_time_s
    return out


def _coupling_csv(r: CosimResult, step: float):
    """The writer of ``coupling.csv``: per communication step its end time, the coupling
    residual and the body steps taken."""

    def coupling_csv(path):
        k = np.arange(r.residual.size)
        np.savetxt(
            path,
            np.column_stack([(k + 1) * step, r.residual, r.iterations]),
            delimiter=",",
            header="time [s],coupling_residual [-],body_steps [-]",
            comments="",
            fmt=["%.9e", "%.3e", "%d"],
        )

    return coupling_csv
