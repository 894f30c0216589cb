"""FMU ``DiscBrake``: a disc brake (modal disc, two FE pads on a floating caliper, unilateral area
contact; eq. 5.3 with the pads' modes) as one unit with a slow interface for a vehicle model
(1-10 ms steps): wheel speed and brake pressure (or piston force) in; friction torque, squeal
flag, frequency and level, contact loss out. The stiff disc-pad-contact loop runs inside on the
exponential kernel at its own adaptive step. Thin: variables only; all numbers come from
``brakesqueal.assembly.disc_brake_unit.DiscBrakeUnit`` and the disc-brake scenario schema."""

from __future__ import annotations

import _fmi2

_fmi2.drop_stale_modules()
from _fmi2 import Fmi2Slave  # noqa: E402 (after dropping stale cached modules)
from pythonfmu import Fmi2Causality, Fmi2Variability, Real  # noqa: E402
from pythonfmu.variables import Boolean, Integer, String  # noqa: E402

from brakesqueal._defaults import defaults_of
from brakesqueal.assembly.brake import BRAKE_PARAMS, BrakeOptions
from brakesqueal.assembly.disc_brake_unit import DiscBrakeUnit
from brakesqueal.components.drive import RPM
from brakesqueal.errors import NumericalError, ParameterError
from brakesqueal.scenario.disc_brake import SECTIONS, parse_disc_brake_scenario

OPTIONS = defaults_of(BrakeOptions)
_TYPES = {float: Real, int: Integer, bool: Boolean, str: String}
# the scenario sections that are FMU parameters (``section.key``; the materials as
# ``pad.friction_material.key`` / ``pad.backplate_material.key``); [drive] is the wheel-speed input
_SECTIONS = ("disc", "pad", "support", "contact", "load")
_MATERIALS = ("friction_material", "backplate_material")
_INTERNAL = (
    ("max_step", "Largest internal step of the disc-brake solver [s]"),
    ("rtol", "Relative tolerance of the internal step control [-]"),
    (
        "sample_interval",
        "Internal sample interval of level, torque and frequency; the communication step must be a multiple of it [s]",
    ),
    ("window", "Sliding window of the squeal criterion and the squeal frequency (zero crossings) [s]"),
    ("squeal_threshold", "Level threshold of the squeal criterion (1e-3 m/s = 120 dB re 1e-9 m/s) [m/s]"),
    (
        "hold_speed",
        "Below this wheel speed a step the solver cannot take (near rest) holds the brake: "
        "disc stuck, torque held while it turns, the static value at rest [rad/s]",
    ),
    (
        "communication_step",
        "The master's communication step if declared (0: not declared), checked at "
        "initialization: a positive multiple of sample_interval [s]",
    ),
)
_INPUTS = (
    ("wheel_speed", 0.0, "Wheel (disc) speed Omega, anticlockwise [rad/s]"),
    ("wheel_acceleration", 0.0, "dOmega/dt over the step (speed linear over it) [rad/s^2]"),
    ("brake_pressure", 0.0, "Brake pressure p on the piston; clamp force = p x piston area + piston_force [Pa]"),
    ("brake_pressure_rate", 0.0, "dp/dt over the step (pressure linear over it) [Pa/s]"),
    ("piston_force", 0.0, "Piston force added to the pressure's (clamp force = p x piston area + piston_force) [N]"),
    ("piston_force_rate", 0.0, "d(piston_force)/dt over the step [N/s]"),
    ("friction_scale", 1.0, "Friction-level scale factor on mu [-]"),
)
_OUTPUTS = (
    (
        "friction_torque",
        0.0,
        "Friction torque on the disc, sum of mu P r over the nodes of both pads, "
        "opposing a positive rotation; mean over the last step [N m]",
    ),
    ("normal_force", 0.0, "Total normal contact force (sum over the nodes of both pads) [N]"),
    ("friction_force", 0.0, "Total friction force on the pads (sum over nodes) [N]"),
    ("friction_coefficient", 0.0, "Friction coefficient at the first pad's centre node [-]"),
    ("relative_velocity", 0.0, "Sliding velocity at the first pad's centre node [m/s]"),
    ("vibration_level", 0.0, "RMS disc out-of-plane velocity at the first pad's centre node over the last step [m/s]"),
    ("vibration_level_db", 0.0, "Vibration level in dB re 1e-9 m/s [dB]"),
    (
        "squeal",
        False,
        "Squeal present over the last window: the level of each of its 4 quarters at "
        "least squeal_threshold and the last at most 6 dB below the first [-]",
    ),
    (
        "squeal_frequency",
        0.0,
        "Squeal frequency: mean period of the disc velocity's zero crossings over "
        "the last window (0: no squeal or no clear oscillation) [Hz]",
    ),
    ("contact_loss", False, "A node in contact at the static clamp out of contact at a sample of the last step [-]"),
    ("contact_loss_fraction", 0.0, "Fraction of the last step's samples with such a node [-]"),
    ("disc_normal_velocity", 0.0, "Disc out-of-plane velocity at the first pad's centre node [m/s]"),
    ("internal_steps", 0, "Internal solver steps since the start [-]"),
    (
        "held",
        False,
        "Internal integration ended near rest (below hold_speed): disc stuck, torque held "
        "while it turns, static equilibrium's at rest, vibration 0 [-]",
    ),
)


def _schema() -> dict:
    """FMU parameter name -> its Param of the disc-brake scenario schema."""
    out = {}
    for sec in _SECTIONS:
        for p in SECTIONS[sec]:
            if p.kind != "choice":
                out[f"{sec}.{p.name}"] = p
    for mat in _MATERIALS:
        for p in SECTIONS["material"]:
            out[f"pad.{mat}.{p.name}"] = p
    return out


class DiscBrake(Fmi2Slave):
    """Disc brake; parameters as the [disc], [pad], [support], [contact], [load] sections of a
    disc-brake scenario file (names ``section.key``; start values: the schema's defaults) and
    the internal solver settings."""

    description = "Disc brake (modal disc, two FE pads, unilateral area contact) with squeal outputs"
    input_ranges = DiscBrakeUnit.INPUT_RANGES  # min / max of the inputs: the component's
    schema_tables = (BRAKE_PARAMS,)  # min / max of the internal settings; the scenario keys: schema_of
    schema_of = _schema()

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for name, param in self.schema_of.items():
            unit = param.unit or "-"
            self.param(name, param.default, f"{param.doc or name} [{unit}]")
        self.choice(
            "contact.friction_law",
            SECTIONS["contact"]["friction_law"].default,
            "FrictionLaw",
            "Friction law mu(V): constant, smoothed Coulomb, Stribeck (1.5), Pilipchuk-Ibrahim (1.6), thesis (5.5)",
        )
        self.friction_parameters("contact.")
        for key, text in _INTERNAL:
            self.param(key, OPTIONS[key], text)
        self.choice(
            "initial_state",
            OPTIONS["initial_state"],
            "InitialState",
            "Start: rest (static clamp) or sliding (static clamp with a small pad velocity)",
        )
        for name, default, text in _INPUTS:
            self.scalar(name, "input", default, text)
        for name, default, text in _OUTPUTS:
            self.scalar(name, "output", default, text)
        self.brake = None

    def param(self, name: str, default, description: str) -> None:
        """A parameter named ``section.key`` (not an object path: registered flat)."""
        default = type(default)(default) if not isinstance(default, bool) else bool(default)
        setattr(self, name, default)
        self._scalar_names.append(name)
        self.register_variable(
            _TYPES[type(default)](
                name,
                causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed,
                description=description,
                getter=lambda n=name: getattr(self, n),
                setter=lambda v, n=name: setattr(self, n, v),
            ),
            nested=False,
        )

    def _scenario(self) -> dict:
        data = {sec: {} for sec in _SECTIONS}
        for name in self.schema_of:
            parts = name.split(".")
            table = data[parts[0]]
            if len(parts) == 3:
                table = table.setdefault(parts[1], {})
            table[parts[-1]] = getattr(self, name)
        law = getattr(self, "contact.friction_law")
        data["contact"]["friction_law"] = law
        data["contact"]["friction"] = self.selected_friction(law, "contact.")[0]
        data["drive"] = {"speed_rpm": max(abs(float(self.wheel_speed)) / RPM, 1e-3)}
        return {"name": "fmu", **data}

    def named(self, fn):
        """``fn()``; a ParameterError is re-raised under this FMU's variable name (the scenario
        key itself; a friction-law parameter as ``contact.friction.<law>.<key>``)."""
        rename = self.selected_friction(getattr(self, "contact.friction_law"), "contact.")[1]
        try:
            return fn()
        except ParameterError as exc:
            raise ParameterError(rename.get(exc.name, exc.name), exc.value, exc.allowed) from None

    def _build(self):
        sc = self.named(lambda: parse_disc_brake_scenario(self._scenario()))
        options = self.named(
            lambda: BrakeOptions(**{k: getattr(self, k) for k, _ in _INTERNAL}, initial_state=self.initial_state)
        )
        return sc, options

    def _start(self) -> None:
        sc, options = self.unit
        try:
            system = self.named(sc.build)
        except NumericalError as exc:  # the static clamp has no solution: refused like a parameter
            raise ValueError(f"disc-brake model: {exc}") from None
        self.brake = DiscBrakeUnit(
            system,
            sc.piston_area,
            options,
            speed=float(self.wheel_speed),
            pressure=float(self.brake_pressure),
            force=float(self.piston_force),
            friction_scale=float(self.friction_scale),
        )
        self._publish()

    def _publish(self) -> None:
        for key, value in self.brake.outputs.__dict__.items():
            setattr(self, key, value)

    def _internal_state(self) -> dict:
        return {"time": self._time, "brake": self.brake.get_state() if self.brake is not None else None}

    def _restore_internal_state(self, state: dict) -> None:
        self._time = state.get("time", 0.0)
        if state.get("brake") is not None and self.brake is not None:
            self.brake.restore(state["brake"])

    def do_step(self, current_time, step_size):
        def work():
            self.brake.friction_scale = float(self.friction_scale)
            self.brake.step_inputs(
                step_size,
                float(self.wheel_speed),
                float(self.wheel_acceleration),
                float(self.brake_pressure),
                float(self.brake_pressure_rate),
                float(self.piston_force),
                float(self.piston_force_rate),
            )
            self._publish()

        return self.guarded(work, current_time, step_size)
