"""One point of a sweep: the scenario at the point, its CEA or its nonlinear run, one result row.

Runs inside a Dask worker (or in-process for a serial run). Per point the base document gets
the point's keys (:func:`~brakesqueal.studies.sweep.keys.scenario_data_at`), the scenario
loader validates it, and the system is assembled from a disc and a pin taken from this
process's cache (:data:`_CACHE`: built once per worker and distinct [disc] / [pin] tables;
the first build of a plate disc costs seconds, a cached one nothing), so a point costs an
assembly plus its analysis.

``cea``: the linear model of eq. (4.18) at mu = mu(V = 1) of the point's friction law plus the
disc's rotation terms at its drive speed (``rotation = false``: without), mistuning masses at
their (frozen) angles, as :func:`brakesqueal.analysis.cea.cea`; stored: the least stable mode
in the band (``growth_rate_per_s`` = max Re(lambda), ``frequency_hz``, dominant components),
the count of unstable modes in the band (unstable iff Re(lambda) > 1e-9 |lambda| and
Re(lambda) > ``min_growth_rate``, default 0: the rotating disc's decoupled modes sit at
Re ~ 1e-3 1/s) and every mode in the band (frequency, growth rate, largest component).

``nonlinear``: eq. (5.3) with the scenario's solver (the exponential one by default) from its initial
state over its stop time; stored: squeal frequency, limit-cycle amplitude (none without
squeal), envelope growth rate (:func:`brakesqueal.analysis.signals.squeal_metrics`), the
vibration level of the limit-cycle window [dB re 1e-9 m/s], contact loss and its time, the
fraction of the run out of contact, plus the point's CEA as above. A point squeals by the one
criterion of every run summary (:func:`brakesqueal.assembly.brake.squeal_present` over the
limit-cycle window, threshold ``squeal_threshold``, default 1e-3 m/s = 120 dB) with its squeal
frequency in the band.

``limit_cycle``: the limit cycle by harmonic balance (:func:`brakesqueal.analysis.limit_cycle.
limit_cycle`, harmonics ``harmonics`` .. ``max_harmonics`` of the convergence check) in the
nonlinear columns: squeal frequency, limit-cycle amplitude (the fundamental of the disc's
velocity), the RMS level of the period, contact loss (a node's force negative on the orbit); a
point whose static state is stable has no cycle (no squeal, no amplitude).

A point that raises is returned as a row with ``status = 'error'`` and the one-line error.
"""

from __future__ import annotations

import copy
import math
import os
import socket
import time
from dataclasses import replace

import numpy as np

from ..._threads import blas_threads
from ...analysis.cea import cea, coordinate_labels
from ...analysis.signals import LIMIT_CYCLE_SHARE, squeal_metrics
from ...assembly.brake import level_db, squeal_present
from ...assembly.monolithic import simulate
from ...assembly.pin_on_disc import PinOnDisc
from ...components.disc import MistuningMass
from ...errors import BrakeSquealError, check_positive
from ...scenario import Scenario, parse_scenario
from .keys import scenario_data_at

__all__ = [
    "evaluate_points",
    "warm_up",
    "limit_cycle_row",
    "CEA_COLUMNS",
    "NONLINEAR_COLUMNS",
    "POINT_ERRORS",
    "worker_id",
]

#: what a failing point may raise and still be recorded (anything else is a bug of the sweep)
POINT_ERRORS = (
    BrakeSquealError,
    ArithmeticError,
    ValueError,
    LookupError,
    TypeError,
    RuntimeError,
    np.linalg.LinAlgError,
    MemoryError,
)

#: result columns (name, kind) of the two analyses; kinds: f float, i int, b bool, s string, lf / ls lists
CEA_COLUMNS = (
    ("growth_rate_per_s", "f"),
    ("frequency_hz", "f"),
    ("squeal", "b"),
    ("unstable_modes_in_band", "i"),
    ("max_growth_rate_per_s", "f"),
    ("mode_components", "s"),
    ("band_frequency_hz", "lf"),
    ("band_growth_rate_per_s", "lf"),
    ("band_mode_label", "ls"),
)
NONLINEAR_COLUMNS = CEA_COLUMNS + (
    ("squeal_frequency_hz", "f"),
    ("limit_cycle_amplitude", "f"),
    ("vibration_level_db", "f"),
    ("envelope_growth_rate_per_s", "f"),
    ("contact_lost", "b"),
    ("contact_lost_time_s", "f"),
    ("fraction_out_of_contact", "f"),
    ("model_valid", "b"),
)

_CACHE: dict = {}
_CACHE_MAX = 32


def worker_id() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def _cached(kind: str, spec, base_dir: str, build):
    key = (kind, spec, base_dir)
    hit = _CACHE.get(key)
    if hit is None:
        if len(_CACHE) >= _CACHE_MAX:
            _CACHE.clear()
        hit = _CACHE[key] = build()
    return hit


def _scaled(body, scale: float):
    """The modal model with its natural frequencies times ``scale`` (shapes, damping kept)."""
    if scale == 1.0:
        return body
    out = copy.copy(body)
    out.omega = body.omega * scale
    return out


def build_point_system(sc: Scenario, point: dict) -> PinOnDisc:
    """The point's system, disc and pin from the worker cache (module docstring)."""
    tuned = replace(sc.disc, mistuning=())
    disc = _cached("disc", tuned, sc.base_dir, lambda: replace(sc, disc=tuned).build_disc())
    if sc.disc.mistuning:
        disc = disc.with_masses(
            tuple(MistuningMass(m.mass, m.radius, math.radians(m.angle_deg)) for m in sc.disc.mistuning)
        )
    pin = _cached("pin", sc.pin, sc.base_dir, sc.build_pin)
    disc = _scaled(disc, float(point.get("modal.disc_frequency_scale", 1.0)))
    pin = _scaled(pin, float(point.get("modal.pin_frequency_scale", 1.0)))
    return PinOnDisc(disc, pin, sc.build_contact(), sc.load.static_load, sc.build_drive(), sc.disc.tangential_coupling)


def _check_scale(point: dict) -> None:
    for key in ("modal.disc_frequency_scale", "modal.pin_frequency_scale"):
        if key in point:
            check_positive(key, point[key])


def cea_row(system: PinOnDisc, band: tuple[float, float], rotation: bool, min_growth_rate: float = 0.0) -> dict:
    """The CEA columns of one point (module docstring)."""
    mu = float(system.contact.friction.mu(np.array(1.0)))
    speed = float(system.drive.speed(0.0)) if rotation else 0.0
    modes = cea(system.linear_matrices(mu, speed), labels=coordinate_labels(system))
    inband = [m for m in modes if band[0] <= m.frequency_hz <= band[1] and m.frequency_hz > 0]
    worst = max(inband, key=lambda m: m.real_part_per_s) if inband else None
    return {
        "growth_rate_per_s": None if worst is None else worst.real_part_per_s,
        "frequency_hz": None if worst is None else worst.frequency_hz,
        "squeal": any(not m.stable and m.real_part_per_s > min_growth_rate for m in inband),
        "unstable_modes_in_band": sum(not m.stable and m.real_part_per_s > min_growth_rate for m in inband),
        "max_growth_rate_per_s": max(m.real_part_per_s for m in modes),
        "mode_components": None
        if worst is None
        else ", ".join(f"{c.body} {c.name} {100 * c.share:.0f}%" for c in worst.components),
        "band_frequency_hz": [m.frequency_hz for m in inband],
        "band_growth_rate_per_s": [m.real_part_per_s for m in inband],
        "band_mode_label": [f"{m.components[0].body} {m.components[0].name}" for m in inband],
    }


def nonlinear_row(sc: Scenario, system: PinOnDisc, band: tuple[float, float], squeal_threshold: float) -> dict:
    """The nonlinear columns of one point (module docstring); the run's own progress bar is off.
    Squeal as in every run summary: :func:`~brakesqueal.assembly.brake.squeal_present` over
    the limit-cycle window (the last LIMIT_CYCLE_SHARE of the samples) at ``squeal_threshold``,
    with the squeal frequency in the band; no limit-cycle amplitude without squeal or from a
    model that became invalid (a bilateral contact that lost contact)."""
    x0 = system.sliding_initial_state() if sc.simulation.initial_state == "sliding" else None
    result = simulate(system, sc.simulation_options(progress=False), x0)
    ch = result.channels
    m = squeal_metrics(ch["time"], ch["disc_normal_velocity"])
    window = ch["disc_normal_velocity"][int((1.0 - LIMIT_CYCLE_SHARE) * ch["time"].size) :]
    invalid = result.contact_lost and not result.separation_modelled
    present = not invalid and squeal_present(window, squeal_threshold)
    squeals = present and band[0] <= m.squeal_frequency_hz <= band[1]
    return {
        "squeal_frequency_hz": m.squeal_frequency_hz,
        "limit_cycle_amplitude": m.limit_cycle_amplitude if present else None,
        "vibration_level_db": level_db(float(np.sqrt(np.mean(window * window)))) if window.size else None,
        "envelope_growth_rate_per_s": m.growth_rate_per_s,
        "contact_lost": bool(result.contact_lost),
        "contact_lost_time_s": result.contact_lost_time,
        "fraction_out_of_contact": float(np.mean(ch["nodes_in_contact"] == 0)),
        "model_valid": not invalid,
        "squeal": bool(squeals),
    }


def limit_cycle_row(system: PinOnDisc, band: tuple[float, float], opts: dict) -> dict:
    """The nonlinear columns of one point from its limit cycle by harmonic balance (module notes).

    Parameters
    ----------
    system : PinOnDisc
        The point's model.
    band : (float, float)
        Squeal band [Hz].
    opts : dict
        harmonics, max_harmonics and squeal_threshold [m/s RMS].

    Returns
    -------
    dict
        squeal_frequency_hz [Hz], limit_cycle_amplitude [m/s], vibration_level_db [dB],
        contact loss, fraction_out_of_contact, model_valid and squeal.
    """
    from ...analysis.harmonic_balance import to_time
    from ...analysis.hb_contact import CondensedContact
    from ...analysis.limit_cycle import LimitCycleOptions, disc_velocity, least_stable_mode, limit_cycle, static_state

    cc = CondensedContact(system)
    none = {
        "squeal_frequency_hz": None,
        "limit_cycle_amplitude": None,
        "vibration_level_db": None,
        "envelope_growth_rate_per_s": None,
        "contact_lost": False,
        "contact_lost_time_s": None,
        "fraction_out_of_contact": 0.0,
        "model_valid": True,
        "squeal": False,
    }
    if least_stable_mode(cc, static_state(cc))[2] == 0:
        return none
    lc = limit_cycle(
        system,
        LimitCycleOptions(harmonics=opts["harmonics"], max_harmonics=max(opts["harmonics"], opts["max_harmonics"])),
    )
    _, v = disc_velocity(cc, lc.solution)
    rms = float(np.sqrt(np.mean(v * v)))
    y, yd = to_time(lc.solution.Y, lc.solution.omega, lc.solution.layout.samples)
    d, dd, _, _ = cc.nodal(y, yd)
    lost = np.any(system.kn * d + system.cn * dd < 0, axis=1)
    present = rms >= opts["squeal_threshold"]
    return {
        **none,
        "squeal_frequency_hz": lc.frequency_hz,
        "limit_cycle_amplitude": lc.amplitude if present else None,
        "vibration_level_db": level_db(rms),
        "contact_lost": bool(np.any(lost)),
        "fraction_out_of_contact": float(np.mean(lost)),
        "squeal": bool(present and band[0] <= lc.frequency_hz <= band[1]),
    }


def _one(payload: dict, point: dict) -> dict:
    _check_scale(point)
    sc = parse_scenario(scenario_data_at(payload["base_data"], point, payload["integer_keys"]), payload["base_dir"])
    system = build_point_system(sc, point)
    band = tuple(payload["band_hz"])
    opts = payload["options"]
    row = cea_row(system, band, opts.get("rotation", True), opts.get("min_growth_rate", 0.0))
    if payload["analysis"] == "nonlinear":
        row.update(nonlinear_row(sc, system, band, payload["options"]["squeal_threshold"]))
    elif payload["analysis"] == "limit_cycle":
        row.update(limit_cycle_row(system, band, opts))
    return row


@blas_threads(1)
def evaluate_points(payload: dict, points: list[tuple[int, dict]]) -> list[dict]:
    """Result rows of ``points`` [(point id, {key: value})]; ``payload``: base_data, base_dir,
    analysis, band_hz, options, integer_keys (and, for tests only, ``fail_points``: ids that raise).

    Parameters
    ----------
    payload : dict
        The sweep's plain data (:func:`~brakesqueal.studies.sweep.run.payload_of`).
    points : list of (int, dict)
        Point id and {key: value} of each point.

    Returns
    -------
    list of dict
        One row per point (status 'ok' or 'error', cpu_s [s] and the analysis' columns).
    """
    rows = []
    who = worker_id()
    for pid, point in points:
        t0 = time.process_time()
        row = {"point": int(pid), **point, "status": "ok", "error": None, "worker": who}
        try:
            if pid in payload.get("fail_points", ()):
                raise RuntimeError(f"point {pid} fails on purpose (test hook fail_points)")
            row.update(_one(payload, point))
        except POINT_ERRORS as exc:
            row.update(status="error", error=f"{type(exc).__name__}: {exc}".splitlines()[0])
        row["cpu_s"] = time.process_time() - t0
        rows.append(row)
    return rows


def warm_up(payload: dict) -> str:
    """Build the base system once in this process (fills :data:`_CACHE`); returns the worker id.

    Parameters
    ----------
    payload : dict
        The sweep's plain data.

    Returns
    -------
    str
        The worker id.
    """
    with blas_threads(1):
        sc = parse_scenario(payload["base_data"], payload["base_dir"])
        build_point_system(sc, {})
    return worker_id()
