"""FMU ``PredictiveFrictionInterface``: the pin-disc line contact (thesis eqs. 4.7-4.17, 5.3-5.5)
for a plain fixed-step master. It carries linear copies of the disc and the pin (their
parameters, as ``disc.*`` / ``pin.*``), takes the bodies' modal states q[k], dq[k] as inputs,
and at every step integrates the stiff disc-pin-contact loop over the *next* communication
step (sub-stepped, implicit) and outputs its mean nodal forces: what the bodies hold over
that step under a Jacobi master (libcosim). Thin: numbers from
``brakesqueal.components.predictive_contact.PredictiveContact``."""

from __future__ import annotations

import _fmi2
import numpy as np

_fmi2.drop_stale_modules()
from _fmi2 import Fmi2Slave  # noqa: E402 (after dropping stale cached modules)

from brakesqueal._defaults import defaults_of
from brakesqueal.components.fmu_units import DiscUnit, FrictionInterfaceUnit, PinUnit
from brakesqueal.components.predictive_contact import SUBSTEP, PredictiveContact
from brakesqueal.errors import ParameterError
from brakesqueal.scenario import SECTIONS, ContactSpec, DiscSpec, LoadSpec, PinSpec, parse_scenario

DISC_SLOTS, PIN_SLOTS = 64, 32  # the BrakeDisc and BrakePin FMUs' modal-coordinate slots
C, D, P = defaults_of(ContactSpec), defaults_of(DiscSpec), defaults_of(PinSpec)
_CONTACT = (
    ("radius", "Radius of the middle of the contact line [m]"),
    ("normal_stiffness_per_length", "Normal contact stiffness k_n per length [N/m^2]"),
    ("tangential_stiffness_per_length", "Tangential contact stiffness k_t per length [N/m^2]"),
    ("normal_damping_per_length", "Normal contact damping c_n per length [N s/m^2]"),
    ("tangential_damping_per_length", "Tangential contact damping c_t per length [N s/m^2]"),
    ("inclination_deg", "Pin inclination alpha, > 0 leaning, < 0 digging [deg]"),
    ("min_reference_speed", "Floor of the reference speed V0 = max(|Omega| r, .) [m/s]"),
)
_CHOSEN = ("location", "friction_law")  # Integer codes (metadata.CHOICES), as in BrakePin / FrictionInterface
_DISC = (
    ("outer_radius", "m"),
    ("inner_radius", "m"),
    ("thickness", "m"),
    ("youngs_modulus", "Pa"),
    ("density", "kg/m^3"),
    ("poisson_ratio", "-"),
    ("max_frequency", "Hz"),
    ("damping_ratio", "-"),
    ("tangential_coupling", "-"),
    ("modal_file", "-"),
)
_PIN = (
    ("length", "m"),
    ("width", "m"),
    ("depth", "m"),
    ("youngs_modulus", "Pa"),
    ("density", "kg/m^3"),
    ("poisson_ratio", "-"),
    ("elements", "-"),
    ("max_frequency", "Hz"),
    ("other_damping_ratio", "-"),
    ("carriage_mass", "kg"),
    ("modal_file", "-"),
)
_PIN_PAIRS = (("frequencies_y", "Hz"), ("frequencies_z", "Hz"), ("damping_y", "-"), ("damping_z", "-"))
_TOTALS = (
    ("normal_force", "Total normal contact force at the end of the predicted step", "N"),
    ("friction_force", "Total friction force on the pin at the end of the predicted step", "N"),
    ("friction_coefficient", "Friction coefficient at the contact centre, end of the predicted step", "-"),
    ("relative_velocity", "Sliding velocity at the contact centre, end of the predicted step", "m/s"),
    ("min_node_normal_force", "Smallest nodal normal force of the spring-damper law", "N"),
    ("nodes_in_contact", "Number of contact nodes carrying force", "-"),
)


class PredictiveFrictionInterface(Fmi2Slave):
    """Contact + friction law with the bodies' linear copies; parameters as the [contact],
    [disc] and [pin] sections of a scenario file."""

    caps = {"pin.elements": _fmi2.PIN_ELEMENTS}  # the pin's build time (_fmi2.PIN_ELEMENTS)

    description = "Pin-disc line contact for a plain fixed-step master (stiff loop integrated inside)"
    input_ranges = PredictiveContact.INPUT_RANGES  # min / max of the inputs: the component's
    schema_tables = (SECTIONS["contact"],)  # min / max of the parameters: the schema (disc.*, pin.*: their keys)
    schema_of = {"face_length": SECTIONS["pin"]["depth"], "substep": SUBSTEP}

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        nc, p = self.nodes, "parameter"
        for key, text in _CONTACT:
            self.scalar(key, p, C[key], text)
        self.choice(
            "location",
            C["location"],
            "ContactLocation",
            "Contact line on the pin tip, corner or neutral axis (Fig. 4.22)",
        )
        self.choice(
            "friction_law",
            C["friction_law"],
            "FrictionLaw",
            "Friction law mu(V): constant, smoothed Coulomb, Stribeck (1.5), Pilipchuk-Ibrahim (1.6), "
            "thesis (5.5, Fig. 5.3-5.4)",
        )
        self.friction_parameters(tunable=False)  # fixed: a change would rebuild the copies mid-run
        self.scalar("face_length", p, P["depth"], "Length of the contact line across the pin face [m]")
        self.scalar("substep", p, 1.25e-6, "Internal sub-step of the contact loop (at most; H / n) [s]")
        for key, unit in _DISC:
            self.param(f"disc.{key}", D[key], f"Disc {key.replace('_', ' ')} (scenario [disc] {key}) [{unit}]")
        for key, unit in _PIN:
            self.param(f"pin.{key}", P[key], f"Pin {key.replace('_', ' ')} (scenario [pin] {key}) [{unit}]")
        for key, unit in _PIN_PAIRS:
            self.array(f"pin.{key}", 2, p, f"Pin {key.replace('_', ' ')} {{h}} (scenario [pin]) [{unit}]")
            self._arrays[f"pin.{key}"][:] = P[key]
        for body, slots in (("disc", DISC_SLOTS), ("pin", PIN_SLOTS)):
            self.array(f"{body}.q", slots, "input", f"Modal displacement {{h}} of the {body} [m kg^0.5]")
            self.array(f"{body}.dq", slots, "input", f"Modal velocity {{h}} of the {body} [m/s kg^0.5]")
        self.scalar("speed", "input", 0.0, "Disc speed Omega [rad/s]")
        self.scalar("static_load", "input", defaults_of(LoadSpec)["static_load"], "Static load N on the pin [N]")
        deps = tuple(self.inputs_of("disc.q", "disc.dq", "pin.q", "pin.dq", "speed", "static_load"))
        for name, text in (
            ("f_n", "on the disc along w"),
            ("f_t", "on the disc along theta"),
            ("f_x", "on the pin along x"),
            ("f_y", "on the pin along y"),
        ):
            self.array(name, nc, "output", f"Contact force {text} at node {{h}}, mean over the next step [N]", deps)
        for name, text, unit in _TOTALS:
            self.scalar(name, "output", 0.0, f"{text} [{unit}]", depends_on=deps)

    def param(self, name: str, default, description: str) -> None:
        """A parameter named ``section.key`` (registered flat, as in PinOnDiscBrake)."""
        from pythonfmu import Fmi2Causality, Fmi2Variability, Real
        from pythonfmu.variables import Boolean, Integer, String

        setattr(self, name, default)
        self._scalar_names.append(name)
        cls = {float: Real, int: Integer, bool: Boolean, str: String}[type(default)]
        self.register_variable(
            cls(
                name,
                causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed,
                description=description,
                getter=lambda n=name: getattr(self, n),
                setter=lambda v, n=name: setattr(self, n, v),
            ),
            nested=False,
        )

    def parse(self, fn, arg=None, rename=None):
        """As the base class; the bodies' parameters keep their section (``disc.thickness``)."""
        keep = {
            f"{body}.{k}": f"{body}.{k}"
            for body, keys in (("disc", _DISC), ("pin", _PIN + _PIN_PAIRS))
            for k, _ in keys
        }
        return super().parse(fn, arg, {**keep, **(rename or {})})

    def _contact_spec(self) -> tuple[dict, dict]:
        contact = {k: getattr(self, k) for k, _ in _CONTACT + tuple((k, "") for k in _CHOSEN)}
        contact["nodes"] = self.nodes
        contact["friction"], rename = self.selected_friction(self.friction_law)
        return contact, rename

    def _build(self):
        contact, rename = self._contact_spec()
        disc = {k: getattr(self, f"disc.{k}") for k, _ in _DISC}
        pin = {k: getattr(self, f"pin.{k}") for k, _ in _PIN}
        pin.update({k: self._arrays[f"pin.{k}"].tolist() for k, _ in _PIN_PAIRS})
        if pin["depth"] != self.face_length:
            raise ParameterError("face_length", self.face_length, f"must equal pin.depth = {pin['depth']!r} m")
        sc = self.parse(parse_scenario, {"contact": contact, "disc": disc, "pin": pin}, rename)
        s = self.parse(sc.build_system, None, rename)
        disc_unit = DiscUnit(s.disc, s.radii, s.disc_tangential_coupling)
        pin_unit = PinUnit(
            s.pin, s.pin.contact_points(s.zeta, s.contact.location, s.contact.inclination_deg), s.contact.alpha
        )
        if disc_unit.n > DISC_SLOTS or pin_unit.n > PIN_SLOTS:
            raise ParameterError(
                "disc.max_frequency",
                disc["max_frequency"],
                f"gives more modes than the {DISC_SLOTS} / {PIN_SLOTS} slots of disc / pin",
            )
        return self.parse(
            lambda: PredictiveContact(
                disc_unit, pin_unit, FrictionInterfaceUnit(s.contact, s.pin.depth), substep=self.substep
            ),
            None,
            rename,
        )

    def _states(self):
        a, u = self._arrays, self.unit
        nd, n_p = u.disc.n, u.pin.n
        return (
            np.concatenate([a["disc.q"][:nd], a["disc.dq"][:nd]]),
            np.concatenate([a["pin.q"][:n_p], a["pin.dq"][:n_p]]),
        )

    def _publish(self, forces: np.ndarray, state: np.ndarray) -> None:
        a, u = self._arrays, self.unit
        a["f_n"][:], a["f_t"][:], a["f_x"][:], a["f_y"][:] = np.split(forces, 4)
        A, B, Cm = u._system(self.speed)
        out = u.contact.evaluate(Cm @ state, self.speed)
        for key, _, _ in _TOTALS:
            setattr(self, key, out[key])

    def _start(self) -> None:
        """The force the bodies hold over the first step: the contact at the initial inputs."""
        xd, xp = self._states()
        x = np.concatenate([xd, xp])
        A, B, Cm = self.unit._system(self.speed)
        self.unit.committed = self.unit.contact.evaluate(Cm @ x, self.speed)["forces"]
        self._publish(self.unit.committed, x)

    # a sub-step costs ~10-50 ms (Newton on the nodes, splits): 200 (250 us at the default substep, 25
    # of its 10 us SSP steps) keep a call within seconds
    max_internal_steps = 200

    def internal_step(self) -> float:
        return self.unit.substep if self.unit is not None else 0.0

    def do_step(self, current_time, step_size):
        def work():
            xd, xp = self._states()
            f = self.unit.advance(xd, xp, step_size, self.speed, self.static_load)
            self._publish(f, self.unit.last["state"])

        return self.guarded(work, current_time, step_size)

    def _internal_state(self) -> dict:
        c = self.unit.committed.tolist() if self.unit is not None else None
        return {"time": self._time, "committed": c}

    def _restore_internal_state(self, state: dict) -> None:
        self._time = state.get("time", 0.0)
        if self.unit is not None and state.get("committed") is not None:
            self.unit.committed = np.array(state["committed"], float)
