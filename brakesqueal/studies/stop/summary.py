"""What a braking stop writes: ``stop.csv`` (the time series of :data:`COLUMNS`) and the
headline numbers of ``summary.json`` (where squeal starts, its frequency and level against
speed, contact loss, real-time factor of the brake FMU).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ...assembly.brake import squeal_criterion
from ...components.drive import RPM
from .pair import COLUMNS
from .spec import VehicleSpec

__all__ = ["write_csv", "summarise_stop"]


def write_csv(path: Path, cols: dict) -> None:
    """``stop.csv``: one row per communication point, the columns of :data:`COLUMNS` with their
    units in the header.

    Parameters
    ----------
    path : Path
        The file to write.
    cols : dict
        {name: array} with every column of :data:`COLUMNS`.
    """
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([f"{name} [{unit}]" for name, unit in COLUMNS])
        for row in zip(*(cols[name] for name, _ in COLUMNS)):
            w.writerow([f"{x:.9g}" for x in row])


def summarise_stop(result: dict, v: VehicleSpec, bin_rpm: float = 5.0) -> dict:
    """Headline numbers of a stop (``summary.json``): where squeal starts and ends (time and disc
    speed; also from where on the contact is kept), its frequency range and level, contact
    loss, the stopping time and distance, the table by disc speed, and the real-time factor of
    the brake FMU (simulated time / wall time of its doStep calls, and the same per CPU second).

    Parameters
    ----------
    result : dict
        A run of :func:`~brakesqueal.studies.stop.pair.run_pair` (its columns and timings).
    v : VehicleSpec
        The vehicle of the run (echoed in the summary).
    bin_rpm : float
        Width of the disc-speed bins of ``by_speed`` [rev/min].

    Returns
    -------
    dict
        The summary (JSON-ready; None where an event did not occur).
    """
    c = result["columns"]
    t, rpm = c["time"], c["disc_speed"] / RPM
    squeal, lost = c["squeal"] > 0.5, c["contact_loss"] > 0.5
    k_lost = np.flatnonzero(lost)
    clean = squeal & (np.arange(t.size) > (k_lost[-1] if k_lost.size else -1))  # squeal, contact kept from then on
    rest = np.flatnonzero(c["vehicle_speed"] <= 0.0)
    f_sq = c["squeal_frequency"][squeal & (c["squeal_frequency"] > 0)]

    def first(mask):
        return _at(mask, t, rpm, 0)

    def last(mask):
        return _at(mask, t, rpm, -1)

    bins = _by_speed(c, t, rpm, squeal, bin_rpm)
    simulated = float(t[-1])
    return {
        "communication_step_s": result["communication_step_s"],
        "simulated_s": simulated,
        "initial_disc_speed_rpm": float(rpm[0]),
        "stop_time_s": float(t[rest[0]]) if rest.size else None,
        "stopping_distance_m": float(c["distance"][rest[0]]) if rest.size else float(c["distance"][-1]),
        "squeal_start_time_s": first(squeal)[0],
        "squeal_start_speed_rpm": first(squeal)[1],
        "squeal_in_contact_from_time_s": first(clean)[0],
        "squeal_in_contact_from_speed_rpm": first(clean)[1],
        "squeal_end_time_s": last(squeal)[0],
        "squeal_end_speed_rpm": last(squeal)[1],
        "contact_loss_first_time_s": first(lost)[0],
        "contact_loss_last_time_s": last(lost)[0],
        "contact_loss_last_speed_rpm": last(lost)[1],
        "contact_loss_time_fraction": float(np.mean(lost)),
        "squeal_present": bool(squeal.any()),
        "squeal_criterion": squeal_criterion(),
        "squeal_frequency_min_hz": float(f_sq.min()) if f_sq.size else None,
        "squeal_frequency_max_hz": float(f_sq.max()) if f_sq.size else None,
        "vibration_level_max_db": float(c["vibration_level_db"].max()),
        "held_from_time_s": first(c["held"] > 0.5)[0],
        "held_from_speed_rpm": first(c["held"] > 0.5)[1],
        "by_speed": bins,
        "internal_steps": int(c["internal_steps"][-1]),
        "brake_wall_s": result["brake_wall_s"],
        "realtime_factor": simulated / result["brake_wall_s"],
        # the same per CPU second of those calls: what a core of its own would give
        "brake_cpu_s": result.get("brake_cpu_s"),
        "realtime_factor_cpu": simulated / result["brake_cpu_s"] if result.get("brake_cpu_s") else None,
        "wall_s": result["wall_s"],
        "process_cpu_s": result["cpu_s"],
        "vehicle": {
            "mass_kg": v.mass,
            "wheel_radius_m": v.wheel_radius,
            "initial_speed_m_per_s": v.initial_speed,
            "gear_ratio": v.gear_ratio,
            "load_profile": [list(map(float, p)) for p in v.load_profile],
        },
    }


def _at(mask: np.ndarray, t: np.ndarray, rpm: np.ndarray, k: int) -> tuple:
    """(time, disc speed) of the first (k = 0) or last (k = -1) sample where ``mask`` holds."""
    hits = np.flatnonzero(mask)
    return (float(t[hits[k]]), float(rpm[hits[k]])) if hits.size else (None, None)


def _by_speed(c: dict, t: np.ndarray, rpm: np.ndarray, squeal: np.ndarray, bin_rpm: float) -> list[dict]:
    """The stop's table by disc speed: per bin of ``bin_rpm`` the time span, squeal fraction,
    mean vibration level, squeal frequency, contact loss and friction torque."""
    bins = []
    edges = np.arange(0.0, max(rpm.max(), bin_rpm) + bin_rpm, bin_rpm)
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (rpm > lo) & (rpm <= hi) & (t > 0)
        if sel.any():
            f = c["squeal_frequency"][sel & squeal]
            bins.append(
                {
                    "disc_speed_rpm": [float(lo), float(hi)],
                    "time_s": [float(t[sel].min()), float(t[sel].max())],
                    "squeal_fraction": float(np.mean(squeal[sel])),
                    "vibration_level_db_mean": float(np.mean(c["vibration_level_db"][sel])),
                    "vibration_level_mean_m_per_s": float(np.mean(c["vibration_level"][sel])),
                    "squeal_frequency_mean_hz": float(np.mean(f)) if f.size else None,
                    "contact_loss_fraction": float(np.mean(c["contact_loss_fraction"][sel])),
                    "friction_torque_mean_Nm": float(np.mean(c["friction_torque"][sel])),
                }
            )
    return bins
