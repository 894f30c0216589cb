"""Stated ranges of the scenario keys that no component owns (issue 14 item 1).

The bodies, the contact, the friction laws and the drive check their own keys (their
constructors; those checks also give the FMUs' min / max). Here: the [simulation] and [load]
keys, the [subsystem] keys and the cross-checks that need several sections, plus the memory
estimate of a run's output before it is allocated. Every refusal is the one-line
:class:`~brakesqueal.errors.ParameterError` naming key, value and range.
"""
from __future__ import annotations

from ..components.drive import LOAD_RANGE
from ..errors import LENGTH_RANGE, ParameterError, check_count, check_memory, check_positive, check_range

__all__ = ["SIMULATION_RANGES", "LOAD_RANGE", "SUBSYSTEM_RANGES", "BYTES_PER_SAMPLE", "check_scenario_ranges",
           "check_static_support"]

# key -> (lo, hi, lo_open, unit); scope guards where physics gives only a sign
SIMULATION_RANGES = {
    "stop_time": (0.0, 1e5, True, "s"),  # a day and more of simulated time
    "sample_rate": (0.0, 1e9, True, "Hz"),
    "rtol": (1e-14, 1.0, False, ""),  # below 1e-14 no integrator resolves a double
    "atol_displacement": (0.0, 1.0, True, ""),
    "atol_velocity": (0.0, 1e3, True, ""),
    "max_step": (0.0, 1.0, True, "s"),
    "min_step": (0.0, 1.0, True, "s"),
    "force_rtol": (0.0, 1.0, True, ""),
    "force_atol": (0.0, 1e6, True, "N"),
}
MAX_CHUNKS = 10**6
# [subsystem] (Ch. 2 rotor/stator): key -> (lo, hi, unit)
SUBSYSTEM_RANGES = {"mass": (0.0, 1e6, "kg"), "stiffness": (0.0, 1e15, "N/m"), "damping": (0.0, 1e9, "N s/m"),
                    "angle_deg": (-720.0, 720.0, "deg")}
# output of a run per sample: time, q and q' of every mode and the contact channels; 200 doubles
# is below the default model's (44 modes, 13 nodes), so the estimate errs low
BYTES_PER_SAMPLE = 8 * 200


def check_scenario_ranges(sc) -> None:
    """Refuse a :class:`~brakesqueal.studies.scenario.Scenario` whose [simulation], [load] or
    [subsystem] keys leave their ranges, or whose run output would not fit in memory."""
    s = sc.simulation
    for key, (lo, hi, lo_open, unit) in SIMULATION_RANGES.items():
        check_range(f"simulation.{key}", getattr(s, key), lo, hi, lo_open=lo_open, unit=unit)
    check_count("simulation.chunks", s.chunks, 1, MAX_CHUNKS)
    samples = s.stop_time * s.sample_rate + 1.0
    check_memory("simulation.sample_rate", s.sample_rate, samples * BYTES_PER_SAMPLE,
                 f"simulation.stop_time x simulation.sample_rate = {samples:.3g} output samples is too many")
    check_range("load.static_load", sc.load.static_load, *LOAD_RANGE, unit="N")
    for key in ("length", "width", "depth"):  # before the cross-check of the contact line on the disc
        check_positive(f"pin.{key}", getattr(sc.pin, key), "m")
        check_range(f"pin.{key}", getattr(sc.pin, key), *LENGTH_RANGE, unit="m")
    sub = sc.subsystem
    for key, (lo, hi, unit) in SUBSYSTEM_RANGES.items():
        check_range(f"subsystem.{key}", getattr(sub, key), lo, hi, unit=unit)
    if sub.radius <= 0.0:
        raise ParameterError("subsystem.radius", sub.radius, "must be > 0 m")


def check_static_support(sc) -> None:
    """Refuse a whole pin-on-disc system without static equilibrium: the pin slides freely on its
    carriage, so under a static load the contact needs normal stiffness (checked when the
    system is built; a contact alone, e.g. the FrictionInterface FMU, may have k_n = 0)."""
    if sc.contact.normal_stiffness_per_length == 0.0 and sc.load.static_load > 0.0:
        raise ParameterError("contact.normal_stiffness_per_length", sc.contact.normal_stiffness_per_length,
                             f"must be > 0 N/m^2 under load.static_load = {sc.load.static_load:g} N (the pin "
                             f"slides freely on its carriage: without contact stiffness there is no static "
                             f"equilibrium)")
