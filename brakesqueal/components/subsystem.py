"""A stationary mass-spring-dashpot "subsystem" touching a rotating disc (thesis Ch. 2).

Thesis eq. (2.1): the subsystem at (r0, theta_S) exerts on the disc the point force
    f = -(m w'' + c w' + k w),   w = disc displacement at (r0, theta_S),
i.e. the mass m moves with the disc point (the two stay in contact, assumption 4 of
Sec. 2.2.1) and the spring k and dashpot c connect that point to the ground. It adds
no degree of freedom; projected on the disc modes it gives m psi, c psi, k psi with
psi = Phi Phi^T (eqs. 2.9-2.14). Its "natural frequency" is sqrt(k / m); at that
frequency its dynamic stiffness k - m omega^2 (+ i omega c) vanishes for c = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_finite
from ..schema import Param, ParamTable

__all__ = ["StationarySubsystem", "SUBSYSTEM_PARAMS"]

# the stationary subsystem's parameters (the thesis' Ch. 2 case: m = 1 kg, c = 0, r0 = a, theta_S = 0;
# the upper bounds are scope guards); the angle is given in degrees in a scenario file
SUBSYSTEM_PARAMS = ParamTable(
    "subsystem",
    (
        Param("mass", 1.0, "kg", 0.0, 1e6, sign="nonnegative", doc="Mass m", source="scope guard"),
        Param(
            "stiffness",
            0.0,
            "N/m",
            0.0,
            1e15,
            sign="nonnegative",
            doc="Stiffness k (thesis: 0 to 8e9 N/m)",
            source="scope guard",
        ),
        Param("damping", 0.0, "N s/m", 0.0, 1e9, sign="nonnegative", doc="Damping c", source="scope guard"),
        Param("radius", 0.179, "m", sign="positive", doc="Radius r0 of the point on the disc"),
        Param(
            "angle_deg",
            0.0,
            "deg",
            -720.0,
            720.0,
            doc="Angle theta_S, stationary frame, anticlockwise",
            source="two turns either way (scope guard)",
        ),
    ),
)
_S = SUBSYSTEM_PARAMS.defaults()


@dataclass(frozen=True)
class StationarySubsystem:
    """Stationary point subsystem: mass [kg], stiffness [N/m], damping [N s/m] at
    ``radius`` [m] and ``angle`` [rad] (stationary frame, anticlockwise = direction of
    rotation). Thesis case: m = 1 kg, c = 0, k in [0, 8e9] N/m, r0 = a, theta_S = 0."""

    mass: float = _S["mass"]  # (SUBSYSTEM_PARAMS)
    stiffness: float = _S["stiffness"]
    damping: float = _S["damping"]
    radius: float = _S["radius"]
    angle: float = float(np.radians(_S["angle_deg"]))

    def __post_init__(self) -> None:
        SUBSYSTEM_PARAMS.check_fields(self, ("mass", "stiffness", "damping", "radius"))
        check_finite("subsystem.angle", self.angle)

    @property
    def natural_frequency(self) -> float:
        """sqrt(k / m) [rad/s] (inf for m = 0 and k > 0, 0 for k = 0)."""
        if self.mass == 0.0:
            return float("inf") if self.stiffness > 0 else 0.0
        return float(np.sqrt(self.stiffness / self.mass))

    def with_stiffness(self, stiffness: float) -> "StationarySubsystem":
        return StationarySubsystem(self.mass, stiffness, self.damping, self.radius, self.angle)

    def check_on(self, disc) -> "StationarySubsystem":
        """Raise :class:`ParameterError` unless the point lies on ``disc`` (b <= r0 <= a)."""
        lo, hi = disc.inner_radius, disc.outer_radius
        if not (lo - 1e-12 <= self.radius <= hi + 1e-12):
            raise ParameterError("subsystem.radius", self.radius, f"must lie on the disc, in [{lo:g}, {hi:g}] m")
        return self
