"""The headline numbers of a run's ``summary.json`` (:func:`brakesqueal.studies.run.runner.write_results`):
the least stable mode of the linear model (eq. 4.18), squeal (the one criterion,
:func:`brakesqueal.assembly.brake.squeal_present`, over the limit-cycle window), the squeal
frequency's range and its cycles per disc revolution (Sec. 5.4.2), the limit cycle, contact
and sliding (pin speed against the disc's, sliding reversals, eq. 5.4).
"""

from __future__ import annotations

import numpy as np

from ...analysis.signals import LIMIT_CYCLE_SHARE
from ...assembly.brake import squeal_criterion, squeal_levels_db, squeal_present
from ...assembly.monolithic import SimulationResult
from ...assembly.pin_on_disc import PinOnDisc
from ...reports.plots import frequency_track

__all__ = ["linear_model_summary", "sliding_summary", "LIMIT_CYCLE_SHARE"]


def linear_model_summary(system: PinOnDisc, mu: float) -> dict:
    """Least stable eigenvalue of the linear model (eq. 4.18) at friction coefficient mu.

    Parameters
    ----------
    system : PinOnDisc
        The model.
    mu : float
        Friction coefficient [-].

    Returns
    -------
    dict
        friction_coefficient, growth_rate_per_s [1/s] and frequency_hz [Hz] of the least stable
        mode, and the unstable modes (most unstable first).
    """
    lam, _ = system.eigenvalues(mu)
    pos = lam[lam.imag > 0]
    k = int(np.argmax(pos.real))
    unstable = pos[pos.real > 1e-9 * np.abs(pos)]  # neutral modes are unstable only by round-off
    return {
        "friction_coefficient": float(mu),
        "growth_rate_per_s": float(pos[k].real),
        "frequency_hz": float(pos[k].imag / (2 * np.pi)),
        "unstable_modes": [
            {"frequency_hz": float(v.imag / (2 * np.pi)), "growth_rate_per_s": float(v.real)}
            for v in sorted(unstable, key=lambda z: -z.real)
        ],
    }


def sliding_summary(ch: dict) -> dict:
    """Pin speed against the disc speed, sliding reversals and the smallest friction force,
    over the whole run and over the limit-cycle window (last :data:`LIMIT_CYCLE_SHARE` of
    the samples). ``pin_speed_ratio`` = V_pin / V_disc at the contact centre, taken where
    |V_disc| >= 1 % of its maximum (None if the disc never moves); a reversal is
    V_rel V_disc < 0 (the pin overtakes the disc, eq. 5.4: the friction changes sign).

    Parameters
    ----------
    ch : dict
        The run's channels (time [s], disc_surface_speed and pin_tangential_velocity [m/s],
        relative_velocity [m/s], friction_force [N]).

    Returns
    -------
    dict
        Speed ratios [-], reversal flags and times [s], smallest friction forces [N].
    """
    t, v0, vp = ch["time"], ch["disc_surface_speed"], ch["pin_tangential_velocity"]
    rel, ff = ch["relative_velocity"], ch["friction_force"]
    n0 = int((1.0 - LIMIT_CYCLE_SHARE) * t.size)
    moving = (np.abs(v0) >= 0.01 * float(np.max(np.abs(v0)))) & (v0 != 0)
    ratio = np.where(moving, vp / np.where(moving, v0, 1.0), -np.inf)
    i, j = int(np.argmax(ratio)), int(np.argmin(ff))
    reversed_ = np.flatnonzero(rel * np.sign(v0) < 0)
    finite = lambda x: float(x) if np.isfinite(x) else None  # noqa: E731
    return {
        "limit_cycle_window_s": [float(t[n0]), float(t[-1])],
        "pin_speed_ratio_max": finite(ratio[i]),
        "pin_speed_ratio_max_time_s": float(t[i]) if moving.any() else None,
        "pin_speed_ratio_max_limit_cycle": finite(np.max(ratio[n0:])),
        "velocity_reversal": bool(reversed_.size),
        "velocity_reversal_first_time_s": float(t[reversed_[0]]) if reversed_.size else None,
        "velocity_reversal_total_time_s": float(reversed_.size * (t[1] - t[0])),
        "velocity_reversal_limit_cycle": bool(np.any(reversed_ >= n0)),
        "friction_force_min_N": float(ff[j]),
        "friction_force_min_time_s": float(t[j]),
        "friction_force_min_limit_cycle_N": float(np.min(ff[n0:])),
    }


def _cycles_per_revolution(ch: dict, f0: float, system: PinOnDisc) -> float | None:
    """How often the squeal frequency oscillates per disc revolution (Sec. 5.4.2: six times
    for one mass): the dominant frequency of the detrended frequency track (after the first
    10 % of the run, the build-up) times the time of one revolution; None for a changing
    speed, a track shorter than half a revolution or a swing below 1e-4 of the frequency."""
    if not system.drive.is_constant:
        return None
    t_rev = 2 * np.pi / abs(system.drive.speed(0.0))
    sel = ch["time"] >= 0.1 * ch["time"][-1]
    if ch["time"][-1] - ch["time"][sel][0] < 0.5 * t_rev:
        return None
    t, f, _ = frequency_track(ch["time"][sel], ch["disc_normal_velocity"][sel], f0, 0.05)
    if t.size < 8:
        return None
    df = f - np.polyval(np.polyfit(t, f, 1), t)
    if np.ptp(df) < 1e-4 * f0:  # no oscillation (tuned disc: a swing of ~0.01 Hz from sampling)
        return None
    n = 8 * t.size
    spec = np.abs(np.fft.rfft(df, n))
    cyc = np.fft.rfftfreq(n, t[1] - t[0])
    return float(cyc[1 + int(np.argmax(spec[1:]))] * t_rev)


def _limit_cycle(metrics, result: SimulationResult, present: bool) -> dict:
    """The limit cycle as measured, or none without squeal (``present``, :func:`squeal_present`)
    or where the model became invalid: a bilateral contact that lost contact carries tension
    afterwards (eq. 5.3 assumes contact)."""
    invalid = result.contact_lost and not result.separation_modelled
    none = invalid or not present
    return {
        "limit_cycle_amplitude": None if none else metrics.limit_cycle_amplitude,
        "limit_cycle_reached": False if none else metrics.limit_cycle_reached,
        "model_valid": not invalid,
    }


def _squeal(ch: dict, metrics) -> dict:
    """``squeal_present`` (the one criterion, :func:`squeal_present`, over the limit-cycle
    window), the criterion with the window's part levels, and the vibration's dominant
    frequency and envelope there, labelled as such (reported with or without squeal)."""
    n0 = int((1.0 - LIMIT_CYCLE_SHARE) * ch["time"].size)
    v = ch["disc_normal_velocity"][n0:]
    return {
        "squeal_present": squeal_present(v),
        "squeal_criterion": {
            **squeal_criterion(),
            "window_s": [float(ch["time"][n0]), float(ch["time"][-1])],
            "part_levels_db": squeal_levels_db(v),
        },
        "vibration_frequency_hz": metrics.squeal_frequency_hz,
        "vibration_envelope_median_m_per_s": metrics.limit_cycle_amplitude,
    }


def _contact_fractions(ch: dict, nodes: int) -> dict:
    """Fractions of the run with some nodes, and with all nodes, out of contact."""
    on = ch["nodes_in_contact"]
    return {
        "fraction_partly_out_of_contact": float(np.mean(on < nodes)),
        "fraction_out_of_contact": float(np.mean(on == 0)),
    }


def _run_state(result: SimulationResult, nodes: int) -> dict:
    """Contact lost (and when), whether separation is modelled, the fractions out of contact
    (``nodes``: contact nodes), whether the run was interrupted and the time simulated [s]."""
    ch = result.channels
    return {
        "contact_lost": result.contact_lost,
        "contact_lost_time_s": result.contact_lost_time,
        "separation_modelled": result.separation_modelled,
        **_contact_fractions(ch, nodes),
        "interrupted": result.interrupted,
        "simulated_time_s": float(ch["time"][-1]),
    }


def _frequency_summary(ch: dict, metrics, system: PinOnDisc, present: bool) -> dict:
    """The squeal frequency, the range of its track after the build-up (second half of the
    run) and its cycles per revolution; None where there is no squeal."""
    tail = ch["time"] >= ch["time"][-1] * 0.5  # after the build-up
    _, fpk, _ = frequency_track(
        ch["time"][tail],
        ch["disc_normal_velocity"][tail],
        metrics.squeal_frequency_hz,
        min(0.05, 0.125 * ch["time"][-1] * 0.5),
    )
    return {
        "squeal_frequency_hz": metrics.squeal_frequency_hz if present else None,
        "squeal_frequency_range_hz": [float(fpk.min()), float(fpk.max())] if present else None,
        "squeal_frequency_min_hz": float(fpk.min()) if present else None,
        "squeal_frequency_max_hz": float(fpk.max()) if present else None,
        "frequency_cycles_per_revolution": _cycles_per_revolution(ch, metrics.squeal_frequency_hz, system)
        if present
        else None,
    }
