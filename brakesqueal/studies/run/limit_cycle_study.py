"""``brakesqueal limit-cycle FILE --out DIR``: the scenario's limit cycle by harmonic balance.

Outputs (written to a temporary folder and moved into place when complete):
  summary.json       squeal_frequency_hz, limit_cycle_amplitude (the run summary's names: the
                     fundamental amplitude of the disc's out-of-plane velocity at the contact),
                     harmonics used, residual, the convergence table, stability, the Hopf point,
                     the comparison with the time integration and the branch's special points
  orbit.png          one period of the disc velocity at the contact: HB against the time integration
  branch.json/.csv   with ``--continue NAME --range LO HI``: the branch through the scenario's cycle
                     (parameter, frequency, amplitude, stability; BRANCH_HARMONICS harmonics)
  branch_from_hopf.json/.csv  when that branch does not reach the static state: the branch
                     leaving it at the Hopf point (one harmonic)
  bifurcation.png    both branches, stable solid, unstable dashed
"""
from __future__ import annotations

import csv
import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..._io import atomic_folder, json_default
from ...analysis.hb_contact import CondensedContact
from ...analysis.limit_cycle import LimitCycle, LimitCycleOptions, disc_velocity, limit_cycle
from ...analysis.limit_cycle_branch import PARAMETERS, Branch, continue_from_hopf, continue_limit_cycle
from ...analysis.signals import dominant_frequency, fit_periodic, squeal_metrics
from ...assembly.monolithic import simulate
from ...assembly.pin_on_disc import PinOnDisc
from ...errors import NumericalError, ParameterError, check_choice
from ...scenario import Scenario

__all__ = ["run_limit_cycle", "time_integration_cycle", "lc_summary", "REFERENCE_STOP_TIME_S"]

#: simulated time of the reference time integration [s]: the default scenario's build-up ends by
#: ~0.15 s; the last 20 % of 0.5 s (0.1 s, 265 periods) are periodic to the fit's resolution
REFERENCE_STOP_TIME_S = 0.5
#: harmonics of a continued branch (docs/limit_cycle.md: on the default scenario frequency within
#: 3e-5 and amplitude within 0.4 % of the converged cycle, and the mu_d branch reaches the Hopf
#: point; at 16 it stalls where a node's reversal appears)
BRANCH_HARMONICS = 8


def time_integration_cycle(system: PinOnDisc, scenario: Scenario, stop_time: float = REFERENCE_STOP_TIME_S) -> dict:
    """The exponential solver's limit cycle (run ``stop_time`` from the scenario's start): frequency and
    Fourier fit of the disc velocity over the last 20 % (the run summary's window), the run
    summary's envelope amplitude, one period of samples and the wall time."""
    opts = replace(scenario.simulation_options(False), stop_time=max(stop_time, scenario.simulation.stop_time))
    x0 = system.sliding_initial_state() if scenario.simulation.initial_state == "sliding" else None
    t0 = time.perf_counter()
    res = simulate(system, opts, x0)
    wall = time.perf_counter() - t0
    t, v = res.channels["time"], res.channels["disc_normal_velocity"]
    n0 = int(0.8 * t.size)
    f, V = fit_periodic(t[n0:], v[n0:], dominant_frequency(t[n0:], v[n0:]))
    period = t >= t[-1] - 1.0 / f  # the last period's samples
    return {"frequency_hz": f, "fundamental_amplitude": 2 * float(abs(V[1])),
            "envelope_amplitude": squeal_metrics(t, v).limit_cycle_amplitude, "harmonics": V,
            "period_t": t[period] - t[period][0], "period_v": v[period], "wall_time_s": wall,
            "stop_time_s": float(opts.stop_time)}


def lc_summary(lc: LimitCycle) -> dict:
    """The summary entries of a limit cycle."""
    sol = lc.solution
    return {"squeal_frequency_hz": lc.frequency_hz, "limit_cycle_amplitude": lc.amplitude,
            "peak_velocity_m_per_s": lc.peak_velocity, "harmonics_used": sol.layout.harmonics,
            "samples_per_period": sol.layout.samples, "residual": sol.residual,
            "convergence": [dict(zip(("harmonics", "samples", "frequency_hz", "amplitude", "residual", "wall_s"), r))
                            for r in lc.convergence],
            "stable": lc.stable, "largest_floquet_multiplier": float(np.abs(lc.multipliers[0])),
            "trivial_multiplier_error": lc.trivial_multiplier_error,
            "hopf_friction_scale": lc.hopf.parameter, "hopf_frequency_hz": lc.hopf.omega / 2 / np.pi,
            "unstable_modes_of_static_state": lc.unstable_modes, "hb_wall_time_s": lc.wall_time_s}


def _phase_aligned(lc_v: np.ndarray, ti_t: np.ndarray, ti_v: np.ndarray, f: float):
    """The HB period (N samples) resampled at the TI's period times, shifted to the TI's phase
    by the fundamental's angle."""
    N = lc_v.size
    Vk = np.fft.rfft(lc_v) / N
    ph_ti = np.angle(np.sum(ti_v * np.exp(-2j * np.pi * f * ti_t)))
    shift = ph_ti - np.angle(Vk[1])
    k = np.arange(Vk.size)
    Vs = Vk * np.exp(1j * k * shift)
    return np.real(np.exp(2j * np.pi * f * np.outer(ti_t, k)) @ (Vs * np.where(k == 0, 1.0, 2.0)))


def run_limit_cycle(scenario: Scenario, out_dir: str | Path, parameter: str | None = None,
                    bounds: tuple[float, float] | None = None, compare: bool = True,
                    options: LimitCycleOptions = LimitCycleOptions()) -> dict:
    """Compute, compare and write the limit cycle of ``scenario`` (module notes); returns the summary."""
    from ...reports.limit_cycle_plots import plot_bifurcation, plot_orbit
    if parameter is not None:
        check_choice("parameter", parameter, tuple(PARAMETERS))
        if bounds is None or len(bounds) != 2 or not bounds[0] < bounds[1]:
            raise ParameterError("range", bounds, "must be two increasing values LO HI")
    t0 = time.perf_counter()
    system = scenario.build_system()
    lc = limit_cycle(system, options)
    cc = CondensedContact(system)
    summary = {"scenario": scenario.name, "method": "harmonic balance (AFT), condensed to the contact coordinates",
               **lc_summary(lc)}
    ti = time_integration_cycle(system, scenario) if compare else None
    if ti is not None:
        summary["time_integration"] = {
            "frequency_hz": ti["frequency_hz"], "fundamental_amplitude": ti["fundamental_amplitude"],
            "envelope_amplitude": ti["envelope_amplitude"], "stop_time_s": ti["stop_time_s"],
            "wall_time_s": ti["wall_time_s"],
            "frequency_error_pct": 100 * (lc.frequency_hz / ti["frequency_hz"] - 1),
            "amplitude_error_pct": 100 * (lc.amplitude / ti["fundamental_amplitude"] - 1),
            "amplitude_vs_envelope_pct": 100 * (lc.amplitude / ti["envelope_amplitude"] - 1)}
    branch = None
    if parameter is not None:
        # the branch at the level of BRANCH_HARMONICS (or the nearest below): the first level's
        # orbit is too coarse for the Floquet multipliers in the sticking phase (docs)
        fit = [s for s in lc.levels if s.layout.harmonics <= BRANCH_HARMONICS] or [lc.solution]
        start = fit[-1]
        branch = continue_limit_cycle(system, start, parameter, tuple(bounds), options)
        summary["branch"] = _branch_summary(branch)
        from_hopf = None
        if branch.hopf is None:  # the branch did not reach the static state: start one at the Hopf point
            try:
                from_hopf = continue_from_hopf(system, parameter, tuple(bounds), lc.hopf.omega, options)
                summary["branch_from_hopf"] = _branch_summary(from_hopf)
            except NumericalError as exc:  # no Hopf point of the mode within the bounds
                summary["branch_from_hopf"] = {"error": str(exc)}
    summary["wall_time_s"] = time.perf_counter() - t0
    _, v = disc_velocity(cc, lc.solution, 1024)
    with atomic_folder(out_dir) as tmp:
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2, default=json_default))
        hb_t = np.arange(v.size) / v.size / lc.frequency_hz
        ti_curve = None
        if ti is not None:
            ti_curve = (ti["period_t"], ti["period_v"], _phase_aligned(v, ti["period_t"], ti["period_v"],
                                                                       lc.frequency_hz))
        plot_orbit(tmp / "orbit.png", hb_t, v, ti_curve, summary, scenario.name)
        if branch is not None:
            _write_branch(tmp, branch, "branch")
            if from_hopf is not None:
                _write_branch(tmp, from_hopf, "branch_from_hopf")
            plot_bifurcation(tmp / "bifurcation.png", [b for b in (branch, from_hopf) if b is not None],
                             PARAMETERS[branch.parameter], scenario.name)
    return summary


def _branch_summary(br: Branch) -> dict:
    return {"parameter": br.parameter, "points": len(br.points), "harmonics": br.harmonics, "folds": list(br.folds),
            "branch_points": list(br.branch_points), "stability_changes": list(br.stability_changes),
            "hopf": br.hopf, "hopf_frequency_hz": br.hopf_frequency_hz, "notes": list(br.notes),
            "wall_time_s": br.wall_time_s}


def _write_branch(folder: Path, br: Branch, stem: str) -> None:
    rows = [p.as_dict() for p in br.points]
    (folder / f"{stem}.json").write_text(json.dumps({**_branch_summary(br), "branch": rows}, indent=2,
                                                    default=json_default))
    with open(folder / f"{stem}.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([f"{br.parameter} [{PARAMETERS[br.parameter]}]", "frequency_hz [Hz]", "amplitude [m/s]",
                    "stable", "max_multiplier [-]", "flag", "residual [-]"])
        for p in br.points:
            w.writerow([p.parameter, p.frequency_hz, p.amplitude, p.stable, p.max_multiplier, p.flag, p.residual])
