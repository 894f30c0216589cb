"""FMU ``LaserVibrometer``: a point, circular-scan or straight-line-scan laser Doppler
vibrometer (thesis Sec. 2.3.4, 5.4.1, 7.4.1, eqs. 2.16, 7.3). Outputs where its beam
points (to the disc's probe inputs) and the measured velocity (the disc's surface
velocity there plus optional noise). Thin: numbers from
``brakesqueal.components.fmu_units.LDVUnit`` and ``brakesqueal.components.ldv``."""

from __future__ import annotations

import _fmi2

_fmi2.drop_stale_modules()
from _fmi2 import Fmi2Slave  # noqa: E402 (after dropping stale cached modules)

from brakesqueal._defaults import defaults_of
from brakesqueal.components.fmu_units import LDVUnit
from brakesqueal.components.ldv import (
    CIRCULAR_SCAN_HZ,
    LDV_PARAMS,
    CircularScan,
    LineScan,
    PointMeasurement,
    rig_scan_radii,
)
from brakesqueal.cosim.metadata import CHOICES
from brakesqueal.errors import ParameterError, check_choice
from brakesqueal.scenario import DiscSpec

# start values: the circular and line scans of the pin-on-disc system on the default disc
# (brakesqueal.components.ldv.rig_scan_radii); noise and seed: LDVUnit's defaults
_DISC = defaults_of(DiscSpec)
CIRCLE, LINE_START, LINE_END = rig_scan_radii(_DISC["inner_radius"], _DISC["outer_radius"])
_UNIT = defaults_of(LDVUnit)
SCANS = CHOICES["ScanPattern"]  # PointMeasurement, CircularScan, LineScan
# the components' parameter names -> this FMU's variables (errors and bounds name the variable)
_NAMES = {
    "ldv.point.radius": "radius",
    "ldv.point.angle": "angle",
    "ldv.circular.radius": "radius",
    "ldv.circular.scan_hz": "scan_frequency",
    "ldv.circular.speed": "scan_frequency",
    "ldv.circular.start_angle": "angle",
    "ldv.line.start.radius": "line_start_radius",
    "ldv.line.end.radius": "line_end_radius",
    "ldv.line.scan_hz": "scan_frequency",
    "ldv.noise_std": "noise_std",
    "ldv.seed": "seed",
}


class LaserVibrometer(Fmi2Slave):
    """Scanning LDV; scan = 'point', 'circular' or 'line'."""

    description = "Scanning laser Doppler vibrometer: beam position and measured out-of-plane velocity"
    input_ranges = LDVUnit.INPUT_RANGES  # min / max of the inputs: the component's
    schema_tables = (LDV_PARAMS,)  # min / max of the parameters: the schema

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        p = "parameter"
        self.choice(
            "scan", "circular", "ScanPattern", "Scan pattern, point, circular or straight line (Sec. 6.3, eqs. 7.1-7.7)"
        )
        self.scalar("radius", p, CIRCLE, "Point / circular scan radius [m]")
        self.scalar("angle", p, 0.0, "Point angle or circular start angle, stationary frame [rad]")
        self.scalar("scan_frequency", p, CIRCULAR_SCAN_HZ, "Scan frequency, signed for circular (+ with the disc) [Hz]")
        self.scalar("line_start_radius", p, LINE_START, "Straight-line scan: start radius [m]")
        self.scalar("line_end_radius", p, LINE_END, "Straight-line scan: end radius [m]")
        self.scalar("line_angle", p, 0.0, "Straight-line scan: angle of the scanned radius [rad]")
        self.scalar(
            "noise_std", p, _UNIT["noise_std"], "Standard deviation of white measurement noise [m/s]", tunable=True
        )
        self.scalar("seed", p, _UNIT["seed"], "Seed of the noise generator [-]")
        self.scalar("surface_velocity", "input", 0.0, "Disc out-of-plane velocity at the beam point [m/s]")
        self.scalar("beam_radius", "output", CIRCLE, "Radius of the beam point [m]")
        self.scalar("beam_angle", "output", 0.0, "Stationary-frame angle of the beam point [rad]")
        self.scalar(
            "measured_velocity", "output", 0.0, "Measured out-of-plane velocity [m/s]", depends_on=("surface_velocity",)
        )
        self._noise = 0.0

    def _build(self):
        kind = check_choice("scan", self.scan, SCANS)
        if kind == "point":
            config = self.parse(lambda: PointMeasurement(self.radius, self.angle), None, _NAMES)
        elif kind == "circular":
            config = self.parse(
                lambda: CircularScan.from_frequency(self.radius, self.scan_frequency, self.angle), None, _NAMES
            )
        else:
            config = self.parse(
                lambda: LineScan.radial(
                    self.line_start_radius, self.line_end_radius, self.line_angle, self.scan_frequency
                ),
                None,
                _NAMES,
            )
        if self.seed < 0:  # numpy's generator would refuse it without a name
            raise ParameterError("seed", self.seed, "must be >= 0 (seed of numpy's random generator)")
        return self.parse(lambda: LDVUnit(config, self.noise_std, self.seed), None, _NAMES)

    def get_real(self, vrs):
        if not self._check_parameters():
            self.beam_radius, self.beam_angle = self.unit.beam(self._time)
            self.measured_velocity = self.surface_velocity + self._noise
        return super().get_real(vrs)

    def _start(self) -> None:
        self._noise = self.unit.measure(0.0)

    def do_step(self, current_time, step_size):
        self._time = current_time + step_size
        self._noise = self.unit.measure(0.0)
        return True

    def _internal_state(self):
        return {
            **super()._internal_state(),
            "noise": self._noise,
            "rng": self.unit.rng_state() if self.unit is not None else None,
        }

    def _restore_internal_state(self, state):
        super()._restore_internal_state(state)
        self._noise = state.get("noise", 0.0)
        if state.get("rng") is not None and self.unit is not None:
            self.unit.set_rng_state(state["rng"])
