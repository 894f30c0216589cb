"""Longitudinal quarter-vehicle for a braking stop (the ``BrakeVehicle`` FMU, ``brakesqueal stop``).

One mass m on one wheel of radius R on a level road, braked by the disc torque T through a
gear ratio g (disc speed Omega = g v / R, wheel torque g T):

    m dv/dt = -g T / R,   v >= 0 (the vehicle stays at rest once stopped),

integrated per communication step with T held (the brake's mean torque over the previous
step). The brake normal load N(t) is a piecewise-linear profile through (t, N) points,
held after the last one. Not from the thesis (its rig is driven at a prescribed speed,
Sec. 6.2.4); it gives the thesis' observation, squeal towards the end of a stop (Ch. 1,
Sec. 2.1), a vehicle to happen in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import FINITE, ParameterError
from ..schema import Param, ParamTable

__all__ = ["QuarterVehicle", "VehicleState", "LOAD_POINTS", "VEHICLE_PARAMS"]

LOAD_POINTS = 8  # most points of a load profile (the BrakeVehicle FMU's parameter slots)


# the quarter vehicle's parameters (not a thesis model: a braking stop for the brake FMU)
VEHICLE_PARAMS = ParamTable(
    "vehicle",
    (
        Param("mass", 16.0, "kg", sign="positive", doc="Vehicle mass on the braked wheel"),
        Param("wheel_radius", 0.3, "m", sign="positive", doc="Wheel rolling radius R"),
        Param(
            "initial_speed",
            1.885,
            "m/s",
            sign="nonnegative",
            doc="Vehicle speed at t = 0 (60 rev/min of the disc at R = 0.3 m, g = 1)",
        ),
        Param("gear_ratio", 1.0, "-", sign="positive", doc="Disc speed / wheel speed g"),
    ),
)
_V = VEHICLE_PARAMS.defaults()


@dataclass(frozen=True)
class QuarterVehicle:
    """Mass [kg], wheel radius [m], initial speed [m/s], gear ratio disc/wheel [-], load
    profile ((t [s], N [N]), ...) with increasing times from 0."""

    # valid range of the input (a class attribute, not a field): any finite brake torque [N m]
    # (negative when the disc turns backwards)
    INPUT_RANGES = {"friction_torque": FINITE}

    mass: float = _V["mass"]  # (VEHICLE_PARAMS)
    wheel_radius: float = _V["wheel_radius"]
    initial_speed: float = _V["initial_speed"]
    gear_ratio: float = _V["gear_ratio"]
    load_profile: tuple = ((0.0, 98.0),)

    def __post_init__(self):
        VEHICLE_PARAMS.check_fields(self)
        pts = self.load_profile
        if not pts or not all(isinstance(p, (tuple, list)) and len(p) == 2 for p in pts):
            raise ParameterError("vehicle.load_profile", list(pts), "must be [[t_s, N], ...] with at least one point")
        if len(pts) > LOAD_POINTS:
            raise ParameterError("vehicle.load_profile", list(pts), f"must have at most {LOAD_POINTS} points")
        t = np.array([float(p[0]) for p in pts])
        load = np.array([float(p[1]) for p in pts])
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(load))):
            raise ParameterError("vehicle.load_profile", list(pts), "must hold finite numbers")
        if t[0] != 0.0 or np.any(np.diff(t) <= 0):
            raise ParameterError("vehicle.load_profile", list(pts), "times must start at 0 and increase")
        if np.any(load < 0):
            raise ParameterError("vehicle.load_profile", list(pts), "loads must be >= 0 N")

    def _profile(self):
        return (np.array([float(p[0]) for p in self.load_profile]), np.array([float(p[1]) for p in self.load_profile]))

    def load(self, t: float) -> float:
        """N(t) [N] (held after the last point)."""
        tt, nn = self._profile()
        return float(np.interp(t, tt, nn))

    def load_rate(self, t: float) -> float:
        """dN/dt [N/s] on the segment that starts at or before t (0 after the last point)."""
        tt, nn = self._profile()
        k = int(np.searchsorted(tt, t, side="right")) - 1
        if k < 0 or k >= tt.size - 1:
            return 0.0
        return float((nn[k + 1] - nn[k]) / (tt[k + 1] - tt[k]))

    def disc_speed(self, v: float) -> float:
        """Omega = g v / R [rad/s]."""
        return self.gear_ratio * v / self.wheel_radius

    def deceleration(self, torque: float) -> float:
        """g T / (m R) [m/s^2] for a disc torque T [N m] opposing the rotation."""
        return self.gear_ratio * torque / (self.mass * self.wheel_radius)


@dataclass
class VehicleState:
    """Time [s], speed [m/s], distance [m]; advanced by :meth:`step`."""

    vehicle: QuarterVehicle
    t: float = 0.0
    v: float = 0.0
    x: float = 0.0

    @classmethod
    def start(cls, vehicle: QuarterVehicle) -> "VehicleState":
        return cls(vehicle, 0.0, float(vehicle.initial_speed), 0.0)

    def step(self, h: float, torque: float) -> None:
        """Advance by h [s] with the disc torque T [N m] held; v is clipped at rest
        (exact stopping instant inside the step)."""
        a = self.vehicle.deceleration(torque) if self.v > 0.0 else 0.0
        if a > 0.0 and self.v - a * h <= 0.0:
            tau = self.v / a
            self.x += 0.5 * self.v * tau
            self.v = 0.0
        else:
            self.x += self.v * h - 0.5 * a * h * h
            self.v = max(self.v - a * h, 0.0)
        self.t += h

    def acceleration(self, torque: float) -> float:
        """dv/dt [m/s^2] now (0 at rest)."""
        return -self.vehicle.deceleration(torque) if self.v > 0.0 else 0.0
