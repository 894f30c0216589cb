"""Rig drive: the disc speed Omega(t) seen by the disc and the contact.

The nonlinear model needs Omega, dOmega/dt and the rotation angle phi(t) (for the
mistuning masses). Two prescribed profiles: a constant speed, and a piecewise-linear
speed through given (time, speed) points, which covers ramps, a braking stop down to rest
and a reversal of direction (Sec. 6.2.4: the same inclination then digs instead of leans).
Motor and belt dynamics are a later extension.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_range
from ..schema import Param, ParamTable

__all__ = [
    "ConstantSpeed",
    "SpeedProfile",
    "RPM",
    "STATIC_LOAD",
    "MAX_SPEED_RPM",
    "MAX_PROFILE_TIME",
    "SPEED_RANGE",
    "LOAD_RANGE",
    "DRIVE_PARAMS",
    "LOAD_PARAMS",
]

RPM = 2.0 * np.pi / 60.0  # rad/s per rev/min
# static load N on the pin [N]: the rig's dead weight (Sec. 6.2.3), 98 N in thesis Fig. 5.5
STATIC_LOAD = 98.0
# stated range of a disc speed [rev/min]: below the burst speed of a grey cast iron brake disc of
# the thesis' size (hoop stress (3 + nu) / 4 rho Omega^2 a^2 at the bore reaches a tensile strength
# of 250 MPa at about 13000 rev/min for a = 0.15 m, rho = 7200 kg/m^3), several times a car's
# wheel speed at 300 km/h (about 2600 rev/min on a 0.3 m tyre)
MAX_SPEED_RPM = 1e4
# the disc speed Omega as an input of the disc, the contact and the brake [rad/s] (either direction)
SPEED_RANGE = (-MAX_SPEED_RPM * RPM, MAX_SPEED_RPM * RPM)
# static (normal) load on the pin [N]: up to a hundred-tonne dead weight (scope guard); a pulling
# load (< 0) would lift the pin off the disc, which the static equilibrium does not model
LOAD_RANGE = (0.0, 1e6)
# longest profile time [s]: a day
MAX_PROFILE_TIME = 86400.0
# the drive's parameters (thesis Fig. 5.5: 4 rev/min)
DRIVE_PARAMS = ParamTable(
    "drive",
    (
        Param(
            "speed_rpm",
            4.0,
            "rev/min",
            0.0,
            MAX_SPEED_RPM,
            sign="positive",
            doc="Constant disc speed Omega",
            source="MAX_SPEED_RPM: below the burst speed of a cast iron disc",
        ),
        Param(
            "profile",
            (),
            kind="array",
            doc="Instead of `speed_rpm`: `[[t0, rpm0], [t1, rpm1], ...]` [s, rev/min], "
            f"piecewise linear, t0 = 0 (times increasing, <= {MAX_PROFILE_TIME:g} s; speeds within "
            f"+-{MAX_SPEED_RPM:g} rev/min), constant after the last point; ramps, a braking stop to rest, a reversal "
            "(negative speeds: the same inclination then digs, Sec. 6.2.4)",
        ),
    ),
)
LOAD_PARAMS = ParamTable(
    "load",
    (
        Param(
            "static_load",
            STATIC_LOAD,
            "N",
            *LOAD_RANGE,
            sign="nonnegative",
            doc="Static load N on the pin",
            source="LOAD_RANGE: up to a hundred-tonne dead weight; a pulling load is not modelled",
        ),
    ),
)


@dataclass(frozen=True)
class ConstantSpeed:
    """Omega(t) = speed_rpm * 2 pi / 60 for t >= 0 (anticlockwise, > 0)."""

    speed_rpm: float = DRIVE_PARAMS.default("speed_rpm")  # (DRIVE_PARAMS)

    def __post_init__(self):
        DRIVE_PARAMS.check_fields(self, ("speed_rpm",))

    def speed(self, t: float) -> float:
        """Omega [rad/s]."""
        return self.speed_rpm * RPM

    def acceleration(self, t: float) -> float:
        """dOmega/dt [rad/s^2]."""
        return 0.0

    def angle(self, t: float) -> float:
        """Rotation angle since t = 0 [rad]."""
        return self.speed_rpm * RPM * t

    @property
    def is_constant(self) -> bool:
        return True


@dataclass(frozen=True)
class SpeedProfile:
    """Omega(t) linear between the points (times [s], speeds [rev/min]), constant outside.

    Times must increase strictly from 0; speeds may change sign (reversal). The angle is
    the exact integral of the piecewise-linear speed.
    """

    times: tuple
    speeds_rpm: tuple

    def __post_init__(self):
        t = np.array([check_range("drive.profile.time", v, 0.0, MAX_PROFILE_TIME, unit="s") for v in self.times])
        w = np.array(
            [
                check_range("drive.profile.speed_rpm", v, -MAX_SPEED_RPM, MAX_SPEED_RPM, unit="rev/min")
                for v in self.speeds_rpm
            ]
        )
        if t.size < 2 or t.size != w.size:
            raise ParameterError(
                "drive.profile", list(zip(self.times, self.speeds_rpm)), "needs at least two [time, speed_rpm] points"
            )
        if t[0] != 0.0 or np.any(np.diff(t) <= 0):
            raise ParameterError("drive.profile", self.times, "times must start at 0 and increase strictly")
        object.__setattr__(self, "_t", t)
        object.__setattr__(self, "_w", w * RPM)
        seg = 0.5 * (self._w[1:] + self._w[:-1]) * np.diff(t)
        object.__setattr__(self, "_phi", np.concatenate([[0.0], np.cumsum(seg)]))

    def _segment(self, t: float) -> int:
        return int(np.clip(np.searchsorted(self._t, t, side="right") - 1, 0, self._t.size - 2))

    def speed(self, t: float) -> float:
        return float(np.interp(t, self._t, self._w))

    def acceleration(self, t: float) -> float:
        if t < self._t[0] or t >= self._t[-1]:
            return 0.0
        k = self._segment(t)
        return float((self._w[k + 1] - self._w[k]) / (self._t[k + 1] - self._t[k]))

    def angle(self, t: float) -> float:
        if t >= self._t[-1]:
            return float(self._phi[-1] + self._w[-1] * (t - self._t[-1]))
        if t <= 0.0:
            return float(self._w[0] * t)
        k = self._segment(t)
        dt = t - self._t[k]
        a = (self._w[k + 1] - self._w[k]) / (self._t[k + 1] - self._t[k])
        return float(self._phi[k] + self._w[k] * dt + 0.5 * a * dt * dt)

    @property
    def is_constant(self) -> bool:
        return False
