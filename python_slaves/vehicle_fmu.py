"""FMU ``BrakeVehicle``: a longitudinal quarter-vehicle braked by the disc torque (a braking
stop for the ``PinOnDiscBrake`` FMU): m dv/dt = -g T / R, disc speed g v / R, brake load
from a piecewise-linear profile. Thin: numbers from ``brakesqueal.components.vehicle``."""

from __future__ import annotations

import _fmi2

_fmi2.drop_stale_modules()
from _fmi2 import Fmi2Slave  # noqa: E402 (after dropping stale cached modules)

from brakesqueal._defaults import defaults_of
from brakesqueal.components.vehicle import LOAD_POINTS, VEHICLE_PARAMS, QuarterVehicle, VehicleState
from brakesqueal.schema import Param, ParamTable

V = defaults_of(QuarterVehicle)

# how many points of the load profile are used (the FMU holds LOAD_POINTS slots)
PROFILE_POINTS = Param(
    "load_profile_points", 1, kind="int", lo=1, hi=LOAD_POINTS, doc="Points of the load profile used"
)


class BrakeVehicle(Fmi2Slave):
    """Quarter-vehicle; parameters as the [vehicle] section of a stop scenario."""

    description = "Longitudinal quarter-vehicle braked by a disc torque; brake load profile"
    input_ranges = QuarterVehicle.INPUT_RANGES  # min / max of the inputs: the component's
    schema_tables = (VEHICLE_PARAMS, ParamTable("", (PROFILE_POINTS,)))  # min / max of the parameters: the schema

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        p = "parameter"
        self.scalar("mass", p, V["mass"], "Vehicle mass on the braked wheel [kg]")
        self.scalar("wheel_radius", p, V["wheel_radius"], "Wheel rolling radius R [m]")
        self.scalar("initial_speed", p, V["initial_speed"], "Vehicle speed at t = 0 [m/s]")
        self.scalar("gear_ratio", p, V["gear_ratio"], "Disc speed / wheel speed g [-]")
        # the load profile as Reals and an Integer (a String parameter is not settable in every
        # master: fmpy.simulate_ssp sets Reals and Integers only)
        self.scalar(
            "load_profile_points",
            p,
            len(V["load_profile"]),
            f"Points of the piecewise-linear brake load profile used (1..{LOAD_POINTS}) [-]",
        )
        self.array(
            "load_profile_time",
            LOAD_POINTS,
            p,
            "Time of load-profile point {h}, from 0, increasing; points from load_profile_points on unused [s]",
        )
        self.array("load_profile_load", LOAD_POINTS, p, "Brake normal load at load-profile point {h} [N]")
        for k, (t, n) in enumerate(V["load_profile"]):
            self._arrays["load_profile_time"][k], self._arrays["load_profile_load"][k] = t, n
        self.scalar("friction_torque", "input", 0.0, "Brake friction torque on the disc, opposing rotation [N m]")
        for name, text in (
            ("vehicle_speed", "Vehicle speed v [m/s]"),
            ("distance", "Distance travelled [m]"),
            ("vehicle_acceleration", "Vehicle acceleration dv/dt [m/s^2]"),
            ("wheel_speed", "Wheel speed v / R [rad/s]"),
            ("disc_speed", "Disc speed g v / R [rad/s]"),
            ("disc_acceleration", "Disc angular acceleration g dv/dt / R [rad/s^2]"),
            ("normal_load", "Brake normal load N(t) [N]"),
            ("normal_load_rate", "dN/dt of the load profile [N/s]"),
        ):
            deps = ("friction_torque",) if name in ("vehicle_acceleration", "disc_acceleration") else ()
            self.scalar(name, "output", 0.0, text, depends_on=deps)
        self.state = None

    def _build(self):
        n = PROFILE_POINTS.check(self.load_profile_points)
        a = self._arrays
        pts = tuple(zip(a["load_profile_time"][:n].tolist(), a["load_profile_load"][:n].tolist()))
        name = f"load_profile_time/load_profile_load[0..{n - 1}]"
        return self.parse(
            lambda: QuarterVehicle(self.mass, self.wheel_radius, self.initial_speed, self.gear_ratio, pts),
            rename={"vehicle.load_profile": name},
        )

    def _start(self) -> None:
        self.state = VehicleState.start(self.unit)
        self.state.t = self._time
        self._publish()

    def _publish(self) -> None:
        veh, st = self.unit, self.state
        self.vehicle_speed, self.distance = st.v, st.x
        self.vehicle_acceleration = st.acceleration(self.friction_torque)
        self.wheel_speed = st.v / veh.wheel_radius
        self.disc_speed = veh.disc_speed(st.v)
        self.disc_acceleration = veh.disc_speed(self.vehicle_acceleration)
        self.normal_load, self.normal_load_rate = veh.load(st.t), veh.load_rate(st.t)

    def get_real(self, vrs):
        if self.state is not None and not self._in_init:
            self._publish()  # the accelerations follow the torque input at once
        return super().get_real(vrs)

    def _internal_state(self) -> dict:
        st = self.state
        return {"time": self._time, "vehicle": None if st is None else [st.t, st.v, st.x]}

    def _restore_internal_state(self, state: dict) -> None:
        self._time = state.get("time", 0.0)
        if state.get("vehicle") is not None and self.state is not None:
            self.state.t, self.state.v, self.state.x = state["vehicle"]

    def do_step(self, current_time, step_size):
        return self.guarded(
            lambda: (self.state.step(step_size, self.friction_torque), self._publish()), current_time, step_size
        )
