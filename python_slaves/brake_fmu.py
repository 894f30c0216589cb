"""FMU ``PinOnDiscBrake``: the whole squealing pin-on-disc brake (thesis eq. 5.3 with
unilateral contact, Ch. 4-5) as one unit with a slow interface for a vehicle model (1-10 ms
steps): disc speed and normal load in; friction torque, squeal flag, frequency and level,
contact loss out. The stiff disc-pin-contact loop runs inside at its own adaptive step.
Thin: variables only; all numbers come from ``brakesqueal.assembly.brake.BrakeUnit``."""

from __future__ import annotations

import math

import _fmi2

_fmi2.drop_stale_modules()
from _fmi2 import Fmi2Slave  # noqa: E402 (after dropping stale cached modules)
from pythonfmu import Fmi2Causality, Fmi2Variability, Real  # noqa: E402
from pythonfmu.variables import Boolean, Integer, String  # noqa: E402

from brakesqueal._defaults import defaults_of
from brakesqueal.assembly.brake import BRAKE_PARAMS, BrakeOptions, BrakeUnit
from brakesqueal.components.disc import MistuningMass
from brakesqueal.components.drive import RPM, STATIC_LOAD
from brakesqueal.errors import ParameterError
from brakesqueal.scenario import ContactSpec, DiscSpec, DriveSpec, MistuningSpec, PinSpec, parse_scenario

MASS_SLOTS = 12  # mistuning masses, as the BrakeDisc FMU
DISC, PIN, CONTACT, OPTIONS = (
    defaults_of(DiscSpec),
    defaults_of(PinSpec),
    defaults_of(ContactSpec),
    defaults_of(BrakeOptions),
)
_TYPES = {float: Real, int: Integer, bool: Boolean, str: String}

_DISC = (
    ("outer_radius", "Disc outer radius a [m]"),
    ("inner_radius", "Disc inner (clamped) radius b [m]"),
    ("thickness", "Disc thickness h [m]"),
    ("youngs_modulus", "Disc Young's modulus E (default: calibrated effective modulus) [Pa]"),
    ("density", "Disc density rho [kg/m^3]"),
    ("poisson_ratio", "Disc Poisson's ratio nu [-]"),
    ("max_frequency", "Disc modes up to this natural frequency are kept [Hz]"),
    ("damping_ratio", "Modal damping ratio of every disc mode [-]"),
    ("tangential_coupling", "Include the disc's in-plane surface motion at the contact [-]"),
    ("modal_file", "UFF 2411/55 modal data file of the disc; empty: Kirchhoff plate [-]"),
)
_PIN = (
    ("length", "Pin length from the chuck to the tip face [m]"),
    ("width", "Pin cross-section width, sliding direction y [m]"),
    ("depth", "Pin cross-section depth, radial direction z (contact line length) [m]"),
    ("youngs_modulus", "Pin Young's modulus E [Pa]"),
    ("density", "Pin density rho [kg/m^3]"),
    ("poisson_ratio", "Pin Poisson's ratio nu [-]"),
    ("elements", "Timoshenko beam elements of the pin [-]"),
    ("max_frequency", "Pin modes up to this natural frequency are kept [Hz]"),
    ("other_damping_ratio", "Damping ratio of the unmeasured pin modes [-]"),
    ("carriage_mass", "Axially sliding mass behind the pin (chuck, platform) [kg]"),
    ("modal_file", "UFF 2411/55 modal data file of the pin; empty: beam model [-]"),
)
_PIN_PAIRS = (
    ("frequencies_y", "Measured pin bending mode {h} in the sliding direction y [Hz]"),
    ("frequencies_z", "Measured pin bending mode {h} in the radial direction z [Hz]"),
    ("damping_y", "Damping ratio of pin y bending mode {h} [-]"),
    ("damping_z", "Damping ratio of pin z bending mode {h} [-]"),
)
_CONTACT = (
    ("radius", "Radius of the middle of the contact line (default: calibrated) [m]"),
    ("normal_stiffness_per_length", "Normal contact stiffness k_n per length [N/m^2]"),
    ("tangential_stiffness_per_length", "Tangential contact stiffness k_t per length [N/m^2]"),
    ("normal_damping_per_length", "Normal contact damping c_n per length [N s/m^2]"),
    ("tangential_damping_per_length", "Tangential contact damping c_t per length [N s/m^2]"),
    ("inclination_deg", "Pin inclination alpha, > 0 leaning, < 0 digging [deg]"),
    ("min_reference_speed", "Floor of the reference speed V0 = max(|Omega| r, .) [m/s]"),
)
_INTERNAL = (
    ("max_step", "Largest internal step of the pin-on-disc solver [s]"),
    ("rtol", "Relative tolerance of the internal step control [-]"),
    (
        "sample_interval",
        "Internal sample interval of level, torque and frequency; the communication step must be a multiple of it [s]",
    ),
    ("window", "Sliding window of the squeal criterion and the squeal frequency (zero crossings) [s]"),
    ("squeal_threshold", "Level threshold of the squeal criterion (1e-3 m/s = 120 dB re 1e-9 m/s) [m/s]"),
    (
        "hold_speed",
        "Below this disc speed a step the solver cannot take (near rest) holds the brake: "
        "disc stuck, torque held while it turns, the static value at rest [rad/s]",
    ),
    (
        "communication_step",
        "The master's communication step if declared (0: not declared), checked at "
        "initialization: a positive multiple of sample_interval; every doStep step "
        "must be one (FMI 2.0 does not tell the FMU the step in advance) [s]",
    ),
)
_OUTPUTS = (
    (
        "friction_torque",
        0.0,
        "Friction torque on the disc, sum of mu P r over the nodes, opposing a "
        "positive rotation; mean over the last step [N m]",
    ),
    ("normal_force", 0.0, "Total normal contact force (sum over nodes) [N]"),
    ("friction_force", 0.0, "Total friction force on the pin (sum over nodes) [N]"),
    ("friction_coefficient", 0.0, "Friction coefficient at the contact centre [-]"),
    ("relative_velocity", 0.0, "Sliding velocity of the disc relative to the pin at the contact centre [m/s]"),
    ("vibration_level", 0.0, "RMS disc out-of-plane velocity at the contact centre over the last step [m/s]"),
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
    ("contact_loss", False, "A contact node out of contact at a sample of the last step [-]"),
    ("contact_loss_fraction", 0.0, "Fraction of the last step's samples with a node out of contact [-]"),
    ("disc_normal_velocity", 0.0, "Disc out-of-plane velocity at the contact centre [m/s]"),
    ("internal_steps", 0, "Internal solver steps since the start [-]"),
    (
        "held",
        False,
        "Internal integration ended near rest (below hold_speed): disc stuck, torque held "
        "while it turns, static equilibrium's at rest, vibration 0 [-]",
    ),
)


class PinOnDiscBrake(Fmi2Slave):
    """Pin-on-disc brake; parameters as the [disc], [pin], [contact] sections of a scenario
    file (names ``section.key``) and the internal solver settings."""

    caps = {"pin.elements": _fmi2.PIN_ELEMENTS}  # the pin's build time (_fmi2.PIN_ELEMENTS)

    description = "Pin-on-disc brake (modal disc, modal pin, 13-node friction contact) with squeal outputs"
    input_ranges = BrakeUnit.INPUT_RANGES  # min / max of the inputs: the component's
    schema_tables = (BRAKE_PARAMS,)  # min / max of the parameters: the schema (disc.*, pin.*, contact.*: their keys)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for key, text in _DISC:
            self.param(f"disc.{key}", DISC[key], text)
        self.array("disc.mistuning_mass", MASS_SLOTS, "parameter", "Mistuning point mass {h} (0: none) [kg]")
        self.array(
            "disc.mistuning_radius",
            MASS_SLOTS,
            "parameter",
            "Radius of mistuning mass {h}, used when its mass is not 0 [m]",
            start=0.14,
        )
        self.array(
            "disc.mistuning_angle_deg",
            MASS_SLOTS,
            "parameter",
            "Angle of mistuning mass {h} from the pin at t = 0 [deg]",
            start=defaults_of(MistuningSpec)["angle_deg"],
        )
        for key, text in _PIN:
            self.param(f"pin.{key}", PIN[key], text)
        for key, text in _PIN_PAIRS:
            self.array(f"pin.{key}", 2, "parameter", text)
            self._arrays[f"pin.{key}"][:] = PIN[key]
        for key, text in _CONTACT:
            self.param(f"contact.{key}", CONTACT[key], text)
        self.choice(
            "contact.location",
            CONTACT["location"],
            "ContactLocation",
            "Contact line on the pin tip, corner or neutral axis (Fig. 4.22)",
        )
        self.choice(
            "contact.friction_law",
            CONTACT["friction_law"],
            "FrictionLaw",
            "Friction law mu(V): constant, smoothed Coulomb, Stribeck (1.5), Pilipchuk-Ibrahim (1.6), "
            "thesis (5.5, Fig. 5.3-5.4)",
        )
        self.friction_parameters("contact.")
        for key, text in _INTERNAL:
            self.param(key, OPTIONS[key], text)
        self.choice(
            "initial_state",
            OPTIONS["initial_state"],
            "InitialState",
            "Start: rest (static equilibrium, Sec. 5.4.1) or sliding (steady sliding equilibrium)",
        )
        self.scalar(
            "disc_speed",
            "input",
            defaults_of(DriveSpec)["speed_rpm"] * RPM,
            "Disc speed Omega, anticlockwise (start: 4 rev/min) [rad/s]",
        )
        self.scalar("disc_acceleration", "input", 0.0, "dOmega/dt over the step (speed linear over it) [rad/s^2]")
        self.scalar("normal_load", "input", STATIC_LOAD, "Brake normal load N on the pin [N]")
        self.scalar("normal_load_rate", "input", 0.0, "dN/dt over the step (load linear over it) [N/s]")
        self.scalar("friction_scale", "input", 1.0, "Friction-level scale factor on mu [-]")
        for name, default, text in _OUTPUTS:
            self.scalar(name, "output", default, text)
        self.brake = None

    def param(self, name: str, default, description: str) -> None:
        """A parameter named ``section.key`` (not an object path: registered flat)."""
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

    def _values(self, section: str, keys) -> dict:
        return {k: getattr(self, f"{section}.{k}") for k in keys}

    def _scenario(self) -> dict:
        a = self._arrays
        disc = self._values("disc", [k for k, _ in _DISC])
        masses = []
        for k, m in enumerate(a["disc.mistuning_mass"]):
            if m != 0.0:
                r, g = float(a["disc.mistuning_radius"][k]), float(a["disc.mistuning_angle_deg"][k])
                self.named(
                    lambda m=m, r=r, g=g: MistuningMass(float(m), r, math.radians(g)),
                    {
                        "disc.mistuning.mass": f"disc.mistuning_mass[{k}]",
                        "disc.mistuning.radius": f"disc.mistuning_radius[{k}]",
                        "disc.mistuning.angle": f"disc.mistuning_angle_deg[{k}]",
                    },
                )
                masses.append({"mass": float(m), "radius": r, "angle_deg": g})
        disc["mistuning"] = masses
        pin = self._values("pin", [k for k, _ in _PIN])
        pin.update({k: a[f"pin.{k}"].tolist() for k, _ in _PIN_PAIRS})
        contact = self._values("contact", [k for k, _ in _CONTACT] + ["location", "friction_law"])
        contact["nodes"] = self.nodes
        contact["friction"] = self.selected_friction(contact["friction_law"], "contact.")[0]
        return {"disc": disc, "pin": pin, "contact": contact, "load": {"static_load": STATIC_LOAD}}

    def named(self, fn, rename: dict | None = None):
        """``fn()``; a ParameterError is re-raised under this FMU's variable name (the
        scenario key itself; a friction-law parameter as ``contact.friction.<law>.<key>``)."""
        law = getattr(self, "contact.friction_law")
        rename = {**self.selected_friction(law, "contact.")[1], **(rename or {})}
        try:
            return fn()
        except ParameterError as exc:
            name = rename.get(exc.name) or self.file_variable(exc) or self.variable_of(exc.name) or exc.name
            raise ParameterError(name, exc.value, exc.allowed) from None

    def _build(self):
        sc = self.named(lambda: parse_scenario(self._scenario()), {"disc.mistuning": "disc.mistuning_mass[0]"})
        system = self.named(sc.build_system)
        options = self.named(
            lambda: BrakeOptions(**{k: getattr(self, k) for k, _ in _INTERNAL}, initial_state=self.initial_state)
        )
        return system, options

    def _start(self) -> None:
        system, options = self.unit
        self.brake = BrakeUnit(
            system,
            options,
            speed=float(self.disc_speed),
            load=float(self.normal_load),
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

    def internal_step(self) -> float:
        return self.brake.options.sample_interval if self.brake is not None else 0.0

    def do_step(self, current_time, step_size):
        def work():
            self.brake.friction_scale = float(self.friction_scale)
            self.brake.step(
                step_size,
                float(self.disc_speed),
                float(self.disc_acceleration),
                float(self.normal_load),
                float(self.normal_load_rate),
            )
            self._publish()

        return self.guarded(work, current_time, step_size)
