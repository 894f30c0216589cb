"""FMU ``BrakePin``: the modal pin in its chuck (thesis eqs. 4.5, 5.2; Sec. 4.2.2, 7.2) with
forces at the N_c contact points of its tip and the static load N at the chuck.
Thin: variables only; all numbers come from ``brakesqueal.components.fmu_units.PinUnit``."""

from __future__ import annotations

import _fmi2
import numpy as np

_fmi2.drop_stale_modules()
from _fmi2 import Fmi2Slave  # noqa: E402 (after dropping stale cached modules)

from brakesqueal._defaults import defaults_of
from brakesqueal.components.fmu_units import PinUnit
from brakesqueal.scenario import SECTIONS, ContactSpec, LoadSpec, PinSpec, parse_scenario

_SPEC = (
    "length",
    "width",
    "depth",
    "youngs_modulus",
    "density",
    "poisson_ratio",
    "elements",
    "max_frequency",
    "other_damping_ratio",
    "carriage_mass",
    "modal_file",
)
_PAIRS = ("frequencies_y", "frequencies_z", "damping_y", "damping_z")
MODE_SLOTS = 32  # modal coordinates exposed (beam pin below 20 kHz: 13, as the thesis' FE pin)
# start values: the scenario defaults, which are the components' (brakesqueal.scenario)
PIN, CONTACT = defaults_of(PinSpec), defaults_of(ContactSpec)


class BrakePin(Fmi2Slave):
    """Modal pin; parameters as the [pin] section of a scenario file plus the contact
    geometry that decides where the contact points sit (inclination, corner / neutral axis)."""

    caps = {"elements": _fmi2.PIN_ELEMENTS}  # the pin's build time (_fmi2.PIN_ELEMENTS)

    description = "Modal pin (Timoshenko beam with calibrated chuck clamp, or UFF modal file)"
    input_ranges = PinUnit.INPUT_RANGES  # min / max of the inputs: the component's
    schema_tables = (SECTIONS["pin"], SECTIONS["contact"])  # min / max of the parameters: the schema

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        nc = self.nodes
        p = "parameter"
        self.scalar("length", p, PIN["length"], "Pin length from the chuck to the tip face [m]")
        self.scalar("width", p, PIN["width"], "Pin cross-section width, sliding direction y [m]")
        self.scalar("depth", p, PIN["depth"], "Pin cross-section depth, radial direction z (contact line length) [m]")
        self.scalar("youngs_modulus", p, PIN["youngs_modulus"], "Young's modulus E [Pa]")
        self.scalar("density", p, PIN["density"], "Density rho [kg/m^3]")
        self.scalar("poisson_ratio", p, PIN["poisson_ratio"], "Poisson's ratio nu [-]")
        self.scalar("elements", p, PIN["elements"], "Timoshenko beam elements [-]")
        self.scalar("max_frequency", p, PIN["max_frequency"], "Modes up to this natural frequency are kept [Hz]")
        self.array("frequencies_y", 2, p, "Measured bending mode {h} in the sliding direction y [Hz]")
        self.array("frequencies_z", 2, p, "Measured bending mode {h} in the radial direction z [Hz]")
        self.array("damping_y", 2, p, "Damping ratio of y bending mode {h} [-]")
        self.array("damping_z", 2, p, "Damping ratio of z bending mode {h} [-]")
        for name in _PAIRS:
            self._arrays[name][:] = PIN[name]
        self.scalar(
            "other_damping_ratio", p, PIN["other_damping_ratio"], "Damping ratio of the unmeasured pin modes [-]"
        )
        self.scalar(
            "carriage_mass", p, PIN["carriage_mass"], "Axially sliding mass behind the pin (chuck, platform) [kg]"
        )
        self.scalar(
            "modal_file", p, PIN["modal_file"], "UFF 2411/55 modal data file (supplier data); empty: beam model [-]"
        )
        self.scalar(
            "inclination_deg", p, CONTACT["inclination_deg"], "Pin inclination alpha, > 0 leaning, < 0 digging [deg]"
        )
        self.choice(
            "location",
            CONTACT["location"],
            "ContactLocation",
            "Contact line on the pin tip, corner or neutral axis (Fig. 4.22)",
        )
        self.modal_state(MODE_SLOTS, "pin")
        self.array("f_x", nc, "input", "Force on the pin along its axis x at contact node {h} [N]")
        self.array("f_y", nc, "input", "Force on the pin in the sliding direction y at contact node {h} [N]")
        self.interpolated("f_x")  # first-order hold: fmi2SetRealInputDerivatives
        self.interpolated("f_y")
        self.scalar(
            "static_load",
            "input",
            defaults_of(LoadSpec)["static_load"],
            "Static load N on the pin at the chuck, along x [N]",
        )
        forces = tuple(self.inputs_of("f_x", "f_y", "static_load"))
        self.array("u_x", nc, "output", "Pin displacement along x at contact node {h} [m]", forces)
        self.array("du_x", nc, "output", "Pin velocity along x at contact node {h} [m/s]")
        self.array("u_y", nc, "output", "Pin displacement along y at contact node {h} [m]", forces)
        self.array("du_y", nc, "output", "Pin velocity along y at contact node {h} [m/s]")
        self.scalar(
            "pin_tangential_displacement",
            "output",
            0.0,
            "Pin tip displacement in the sliding direction (contact centre) [m]",
            forces,
        )
        self.scalar(
            "pin_tangential_velocity", "output", 0.0, "Pin tip velocity in the sliding direction (contact centre) [m/s]"
        )
        self.scalar("n_modes", "output", 0, "Number of pin modes in the model [-]")
        self.compliance_parameters()

    def _build(self):
        pin = {k: getattr(self, k) for k in _SPEC}
        pin.update({k: self._arrays[k].tolist() for k in _PAIRS})
        sc = self.parse(
            parse_scenario,
            {
                "pin": pin,
                "contact": {"nodes": self.nodes, "location": self.location, "inclination_deg": self.inclination_deg},
            },
        )
        built = self.parse(sc.build_pin)
        contact = self.parse(sc.build_contact)
        pts = self.parse(
            lambda: built.contact_points(contact.node_offsets(built.depth), contact.location, contact.inclination_deg)
        )
        return PinUnit(built, pts, contact.alpha)

    def _inputs(self):
        a = self._arrays
        return (
            np.concatenate([a["f_x"], a["f_y"], [self.static_load]]),
            np.concatenate([self._rates["f_x"], self._rates["f_y"], [0.0]]),
        )

    def _publish(self) -> None:
        a, nc = self._arrays, self.nodes
        y = self.unit.outputs()
        a["u_x"][:], a["du_x"][:], a["u_y"][:], a["du_y"][:] = y[:nc], y[nc : 2 * nc], y[2 * nc : 3 * nc], y[3 * nc :]
        self.pin_tangential_displacement, self.pin_tangential_velocity = self.unit.tip_motion()
        self.n_modes = int(self.unit.n)
        self.publish_modal_state(self.unit.x)

    def _state_space(self):
        from brakesqueal.assembly.linear import StateSpace

        u, nc = self.unit, self.nodes
        A, B = u.state_space()
        C = u.output_matrix()
        outs = [f"{k}[{h}]" for k in ("u_x", "du_x", "u_y", "du_y") for h in range(nc)]
        return StateSpace(
            A,
            B,
            C,
            np.zeros((C.shape[0], B.shape[1])),
            tuple([f"q{k + 1}" for k in range(u.n)] + [f"dq{k + 1}" for k in range(u.n)]),
            tuple([f"{k}[{h}]" for k in ("f_x", "f_y") for h in range(nc)] + ["static_load"]),
            tuple(outs),
            ("m kg^0.5",) * u.n + ("m/s kg^0.5",) * u.n,
            ("N",) * (2 * nc + 1),
            (("m",) * nc + ("m/s",) * nc) * 2,
            name=self.instance_name,
        )

    provides_directional_derivative = True

    def _directional(self, unknown, seed):
        """Step compliance (fmi2GetDirectionalDerivative): PinUnit.step from a zero state."""
        return self.step_compliance(unknown, seed, self.inputs_of("f_x", "f_y", "static_load"), self.unit.step)

    def do_step(self, current_time, step_size):
        u0, du = self._inputs()
        return self.guarded(lambda: (self.unit.step(step_size, u0, du), self._publish()), current_time, step_size)
