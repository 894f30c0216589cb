"""The ``[vehicle]`` section of a stop file: the quarter vehicle, its load profile, the
communication step and the end of the run (``docs/braking_stop.md``).

A stop file is a scenario file (disc, pin, contact as usual) plus ``[vehicle]`` (mass,
wheel_radius, initial_speed, gear_ratio, load_profile [[t, N], ...], communication_step,
stop_time), validated as strictly as the other sections: an unknown key or a bad value is a
:class:`~brakesqueal.errors.ParameterError` naming ``vehicle.<key>``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

from ...components.vehicle import QuarterVehicle
from ...errors import ParameterError, check_positive
from ...scenario import Scenario, check_value, parse_scenario, read_toml

__all__ = ["VehicleSpec", "parse_stop", "load_stop", "vehicle_parameters"]

_DEFAULT = QuarterVehicle()


@dataclass(frozen=True)
class VehicleSpec:
    """[vehicle] of a stop scenario (defaults: :class:`QuarterVehicle`)."""

    mass: float = _DEFAULT.mass
    wheel_radius: float = _DEFAULT.wheel_radius
    initial_speed: float = _DEFAULT.initial_speed
    gear_ratio: float = _DEFAULT.gear_ratio
    load_profile: tuple = _DEFAULT.load_profile
    communication_step: float = 1e-3  # [s]
    stop_time: float = 6.0  # end of the run [s]

    def __post_init__(self):
        check_positive("vehicle.communication_step", self.communication_step, "s")
        check_positive("vehicle.stop_time", self.stop_time, "s")
        self.vehicle()

    def vehicle(self) -> QuarterVehicle:
        return QuarterVehicle(
            self.mass,
            self.wheel_radius,
            self.initial_speed,
            self.gear_ratio,
            tuple(tuple(p) if isinstance(p, list) else p for p in self.load_profile),
        )


def parse_stop(data: dict, base_dir: str = ".") -> tuple[Scenario, VehicleSpec]:
    """The scenario and the vehicle of a stop file's parsed TOML document.

    Parameters
    ----------
    data : dict
        The document: a scenario's sections plus ``[vehicle]``.
    base_dir : str
        Folder that the document's relative paths (modal files) are relative to.

    Returns
    -------
    tuple of (Scenario, VehicleSpec)
        The scenario without ``[vehicle]``, validated, and the vehicle.

    Raises
    ------
    ParameterError
        No ``[vehicle]`` table, an unknown key in it, or a bad value anywhere.
    """
    data = dict(data)
    if "vehicle" not in data:
        raise ParameterError("vehicle", None, "a stop scenario needs a [vehicle] section")
    table = data.pop("vehicle")
    if not isinstance(table, dict):
        raise ParameterError("vehicle", table, "must be a table")
    known = {f.name: f.default for f in fields(VehicleSpec)}
    for key in table:
        if key not in known:
            raise ParameterError(f"vehicle.{key}", table[key], "unknown key; allowed: " + ", ".join(sorted(known)))
    values = {k: check_value(f"vehicle.{k}", v, known[k]) for k, v in table.items()}
    return parse_scenario(data, base_dir), VehicleSpec(**values)


def load_stop(path: str | Path) -> tuple[Scenario, VehicleSpec]:
    """A stop file read and validated (:func:`parse_stop`).

    Parameters
    ----------
    path : str or Path
        The stop file (TOML); its relative paths are relative to its folder.

    Returns
    -------
    tuple of (Scenario, VehicleSpec)
        The scenario and the vehicle.
    """
    path = Path(path)
    return parse_stop(read_toml(path), str(path.parent))


def vehicle_parameters(v: VehicleSpec) -> dict:
    """The BrakeVehicle FMU's parameter values of a vehicle.

    Parameters
    ----------
    v : VehicleSpec
        The vehicle.

    Returns
    -------
    dict
        FMU variable name -> value (mass, wheel radius, initial speed, gear ratio and the load
        profile's points as ``load_profile_time[k]`` / ``load_profile_load[k]``).
    """
    return {
        "mass": v.mass,
        "wheel_radius": v.wheel_radius,
        "initial_speed": v.initial_speed,
        "gear_ratio": v.gear_ratio,
        "load_profile_points": len(v.load_profile),
        **{f"load_profile_time[{k}]": float(t) for k, (t, _) in enumerate(v.load_profile)},
        **{f"load_profile_load[{k}]": float(n) for k, (_, n) in enumerate(v.load_profile)},
    }
