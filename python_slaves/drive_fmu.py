"""FMU ``RigDrive``: the prescribed disc speed of the rig (constant or piecewise linear:
ramps, braking stops, reversal; Sec. 6.2.4) and the dead weight N on the pin (Sec. 6.2.3).
Thin: numbers from ``brakesqueal.components.fmu_units.DriveUnit``."""

from __future__ import annotations

import _fmi2

_fmi2.drop_stale_modules()
from _fmi2 import Fmi2Slave  # noqa: E402 (after dropping stale cached modules)

from brakesqueal._defaults import defaults_of
from brakesqueal.components.fmu_units import DriveUnit
from brakesqueal.errors import ParameterError
from brakesqueal.scenario import SECTIONS, DriveSpec, LoadSpec, parse_scenario

# start values: the scenario defaults, which are the components' (brakesqueal.scenario)
SPEED_RPM, STATIC_LOAD = defaults_of(DriveSpec)["speed_rpm"], defaults_of(LoadSpec)["static_load"]


class RigDrive(Fmi2Slave):
    """Rig drive and loading; parameters as the [drive] and [load] sections."""

    description = "Prescribed disc speed Omega(t) and static load N of the pin-on-disc rig"
    schema_tables = (SECTIONS["drive"], SECTIONS["load"])  # min / max of the parameters: the schema

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.scalar("speed_rpm", "parameter", SPEED_RPM, "Constant disc speed (when no profile is given) [rev/min]")
        self.scalar(
            "profile",
            "parameter",
            "",
            "Piecewise-linear speed 't0 rpm0; t1 rpm1; ...' (times from 0, s; speeds rev/min) [-]",
        )
        self.scalar("static_load", "parameter", STATIC_LOAD, "Static load N (dead weight) on the pin [N]", tunable=True)
        self.scalar("speed", "output", 0.0, "Disc speed Omega, anticlockwise [rad/s]")
        self.scalar("acceleration", "output", 0.0, "Disc angular acceleration dOmega/dt [rad/s^2]")
        self.scalar("angle", "output", 0.0, "Disc rotation angle since t = 0 [rad]")
        self.scalar("load", "output", STATIC_LOAD, "Static load N applied to the pin [N]")

    def _build(self):
        drive = {"speed_rpm": self.speed_rpm}
        if self.profile.strip():
            try:
                drive["profile"] = [[float(x) for x in pt.split()] for pt in self.profile.split(";") if pt.strip()]
            except ValueError:
                raise ParameterError("profile", self.profile, "must read 't0 rpm0; t1 rpm1; ...' (numbers)") from None
        sc = self.parse(parse_scenario, {"drive": drive, "load": {"static_load": self.static_load}})
        return self.parse(lambda: DriveUnit(self.parse(sc.build_drive), sc.load.static_load))

    def _publish(self) -> None:
        self.speed, self.acceleration, self.angle = self.unit.outputs(self._time)
        self.load = float(self.static_load)

    def get_real(self, vrs):
        if not self._check_parameters():
            self._publish()
        return super().get_real(vrs)

    def do_step(self, current_time, step_size):
        self._time = current_time + step_size
        return True
