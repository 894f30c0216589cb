"""FMU ``BrakeDisc``: the rotating, optionally mistuned modal disc (thesis eqs. 2.5-2.8,
5.3, Appendix C) with forces at the N_c contact nodes and two vibrometer probe points.
Thin: variables only; all numbers come from ``brakesqueal.components.fmu_units.DiscUnit``."""

from __future__ import annotations

import math

import _fmi2
import numpy as np

_fmi2.drop_stale_modules()
from _fmi2 import Fmi2Slave  # noqa: E402 (after dropping stale cached modules)

from brakesqueal._defaults import defaults_of
from brakesqueal.components.disc import MistuningMass
from brakesqueal.components.fmu_units import DiscUnit
from brakesqueal.components.ldv import rig_scan_radii
from brakesqueal.scenario import SECTIONS, ContactSpec, DiscSpec, MistuningSpec, PinSpec, parse_scenario

MASS_SLOTS = 12  # mistuning masses: up to twelve (thesis Sec. 5.4.2), unused slots mass = 0
PROBES = 2  # vibrometer probe points (e.g. one circular and one line scan)
MODE_SLOTS = 64  # modal coordinates exposed (Kirchhoff disc below 20 kHz: 31; 3D FE disc: 56)
# start values: the scenario defaults, which are the components' (brakesqueal.scenario)
DISC, CONTACT, PIN = defaults_of(DiscSpec), defaults_of(ContactSpec), defaults_of(PinSpec)


class BrakeDisc(Fmi2Slave):
    """Modal disc; parameters as the [disc] section of a scenario file."""

    description = "Rotating modal disc (Kirchhoff plate or UFF modal file), optional mistuning masses"
    input_ranges = DiscUnit.INPUT_RANGES  # min / max of the inputs: the component's
    # min / max of the parameters: the schema (brakesqueal.schema) of the [disc] keys and of the two the disc
    # takes from the contact and the pin
    schema_tables = (SECTIONS["disc"],)
    schema_of = {"contact_radius": SECTIONS["contact"]["radius"], "contact_face_length": SECTIONS["pin"]["depth"]}

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._register_parameters()
        self.modal_state(MODE_SLOTS, "disc")
        self._register_inputs()
        self._register_outputs()
        self.compliance_parameters()
        self._probes_dirty = True

    def _register_parameters(self) -> None:
        """The [disc] parameters, the mistuning mass slots and the two contact keys the disc takes."""
        p = "parameter"
        self.scalar("outer_radius", p, DISC["outer_radius"], "Disc outer radius a [m]")
        self.scalar("inner_radius", p, DISC["inner_radius"], "Disc inner (clamped) radius b [m]")
        self.scalar("thickness", p, DISC["thickness"], "Disc thickness h [m]")
        self.scalar(
            "youngs_modulus",
            p,
            DISC["youngs_modulus"],
            "Young's modulus E (default: calibrated effective modulus of the plate) [Pa]",
        )
        self.scalar("density", p, DISC["density"], "Density rho [kg/m^3]")
        self.scalar("poisson_ratio", p, DISC["poisson_ratio"], "Poisson's ratio nu [-]")
        self.scalar("max_frequency", p, DISC["max_frequency"], "Modes up to this natural frequency are kept [Hz]")
        self.scalar("damping_ratio", p, DISC["damping_ratio"], "Modal damping ratio of every disc mode [-]")
        self.scalar(
            "tangential_coupling",
            p,
            DISC["tangential_coupling"],
            "Include the disc's in-plane surface motion at the contact (plate rotation) [-]",
        )
        self.scalar(
            "modal_file",
            p,
            DISC["modal_file"],
            "UFF 2411/55 modal data file (supplier data); empty: Kirchhoff plate [-]",
        )
        self.array("mistuning_mass", MASS_SLOTS, p, "Mistuning point mass {h} (0: none) [kg]")
        self.array(
            "mistuning_radius",
            MASS_SLOTS,
            p,
            "Radius of mistuning mass {h}, used when its mass is not 0 "
            "(start: a placeholder on the disc, no model default) [m]",
            start=0.14,
        )
        self.array(
            "mistuning_angle_deg",
            MASS_SLOTS,
            p,
            "Angle of mistuning mass {h} from the pin at t = 0 [deg]",
            start=defaults_of(MistuningSpec)["angle_deg"],
        )
        self.scalar(
            "contact_radius", p, CONTACT["radius"], "Radius of the middle of the contact line (default: calibrated) [m]"
        )
        self.scalar("contact_face_length", p, PIN["depth"], "Length of the contact line (pin face depth) [m]")

    def _register_inputs(self) -> None:
        """The nodal forces (first-order hold), the disc's speed, acceleration and angle, and the
        probe points."""
        nc = self.nodes
        self.array("f_n", nc, "input", "Force on the disc along w at contact node {h} [N]")
        self.array("f_t", nc, "input", "Force on the disc along the surface theta-direction at node {h} [N]")
        self.interpolated("f_n")  # first-order hold: fmi2SetRealInputDerivatives
        self.interpolated("f_t")
        self.scalar("speed", "input", 0.0, "Disc speed Omega, anticlockwise [rad/s]")
        self.scalar("acceleration", "input", 0.0, "Disc angular acceleration dOmega/dt [rad/s^2]")
        self.scalar("angle", "input", 0.0, "Disc rotation angle since t = 0 [rad]")
        self.array(
            "probe_radius",
            PROBES,
            "input",
            "Radius of probe point {h} (vibrometer beam; start: the "
            "circular scan's radius on the default disc, 0.9 a) [m]",
            start=rig_scan_radii(DISC["inner_radius"], DISC["outer_radius"])[0],
        )
        self.array("probe_angle", PROBES, "input", "Stationary-frame angle of probe point {h} [rad]")

    def _register_outputs(self) -> None:
        """The disc's motion at the contact nodes and the probe points, and the mode count."""
        nc = self.nodes
        forces = tuple(self.inputs_of("f_n", "f_t"))
        self.array("w", nc, "output", "Disc out-of-plane displacement at contact node {h} [m]", forces)
        self.array("dw", nc, "output", "Disc out-of-plane velocity at contact node {h} [m/s]")
        self.array("v", nc, "output", "Disc surface theta-displacement at contact node {h} [m]", forces)
        self.array("dv", nc, "output", "Disc surface theta-velocity at contact node {h} [m/s]")
        probes = tuple(self.inputs_of("probe_radius", "probe_angle"))
        self.array("probe_velocity", PROBES, "output", "Out-of-plane velocity at probe point {h} [m/s]", probes)
        self.array(
            "probe_displacement", PROBES, "output", "Out-of-plane displacement at probe point {h} [m]", probes + forces
        )
        self.scalar(
            "disc_normal_displacement",
            "output",
            0.0,
            "Disc out-of-plane displacement at the contact centre, towards the pin [m]",
            forces,
        )
        self.scalar("disc_normal_velocity", "output", 0.0, "Disc out-of-plane velocity at the contact centre [m/s]")
        self.scalar("n_modes", "output", 0, "Number of disc modes in the model [-]")

    def _build(self):
        a = self._arrays
        masses = [
            {"mass": float(m), "radius": float(r), "angle_deg": float(g)}
            for m, r, g in zip(a["mistuning_mass"], a["mistuning_radius"], a["mistuning_angle_deg"])
            if m != 0.0
        ]
        disc = {
            k: getattr(self, k)
            for k in (
                "outer_radius",
                "inner_radius",
                "thickness",
                "youngs_modulus",
                "density",
                "poisson_ratio",
                "max_frequency",
                "damping_ratio",
                "tangential_coupling",
                "modal_file",
            )
        }
        for k, m in enumerate(a["mistuning_mass"]):
            if m != 0.0:  # validate each used slot under its own variable names
                self.parse(
                    lambda k=k, m=m: MistuningMass(
                        float(m), float(a["mistuning_radius"][k]), math.radians(float(a["mistuning_angle_deg"][k]))
                    ),
                    None,
                    {
                        "disc.mistuning.mass": f"mistuning_mass[{k}]",
                        "disc.mistuning.radius": f"mistuning_radius[{k}]",
                        "disc.mistuning.angle": f"mistuning_angle_deg[{k}]",
                    },
                )
        disc["mistuning"] = masses
        sc = self.parse(
            parse_scenario,
            {
                "disc": disc,
                "contact": {"radius": self.contact_radius, "nodes": self.nodes},
                "pin": {"depth": self.contact_face_length},
            },
            {
                "contact.radius": "contact_radius",
                "pin.depth": "contact_face_length",
                "disc.mistuning": "mistuning_mass",
            },
        )
        built = self.parse(sc.build_disc, None, {"contact.radius": "contact_radius"})
        radii = self.parse(
            lambda: sc.build_contact().node_radii(self.contact_face_length, built.inner_radius, built.outer_radius),
            None,
            {"contact.radius": "contact_radius"},
        )
        return DiscUnit(built, radii, self.tangential_coupling)

    def _inputs(self):
        a = self._arrays
        return np.concatenate([a["f_n"], a["f_t"]]), np.concatenate([self._rates["f_n"], self._rates["f_t"]])

    def _publish(self) -> None:
        a, u = self._arrays, self.unit
        nc = self.nodes
        y = u.outputs()
        a["w"][:], a["dw"][:], a["v"][:], a["dv"][:] = y[:nc], y[nc : 2 * nc], y[2 * nc : 3 * nc], y[3 * nc :]
        self.disc_normal_displacement = float(a["w"][nc // 2])
        self.disc_normal_velocity = float(a["dw"][nc // 2])
        self._publish_probes()
        self.n_modes = int(u.n)
        self.publish_modal_state(u.x)

    def set_real(self, vrs, values):
        super().set_real(vrs, values)
        self._probes_dirty = True

    def _publish_probes(self) -> None:
        a = self._arrays
        # probe_radius = 0 after initialization: no beam yet (a master that zeroes connected inputs at
        # t = 0, e.g. fmpy.simulate_ssp), probe outputs 0; an off-disc radius is refused as before
        off = (a["probe_radius"] == 0.0) & (not self._in_init)
        radius = np.where(off, self.unit.disc.outer_radius, a["probe_radius"])
        disp, vel = self.unit.probe(radius, a["probe_angle"])
        a["probe_displacement"][:], a["probe_velocity"][:] = np.where(off, 0.0, disp), np.where(off, 0.0, vel)
        self._probes_dirty = False

    def get_real(self, vrs):
        if self._probes_dirty and not self._in_init and self.unit is not None:
            self._publish_probes()
        return super().get_real(vrs)

    def _state_space(self):
        from brakesqueal.assembly.linear import StateSpace

        u, nc = self.unit, self.nodes
        A, B = u.state_space(self.speed, self.acceleration, self.angle)
        C = u.output_matrix()
        labels = u.disc.labels
        outs = [f"{k}[{h}]" for k in ("w", "dw", "v", "dv") for h in range(nc)]
        return StateSpace(
            A,
            B,
            C,
            np.zeros((C.shape[0], B.shape[1])),
            tuple([f"q{lab}" for lab in labels] + [f"dq{lab}" for lab in labels]),
            tuple(f"{k}[{h}]" for k in ("f_n", "f_t") for h in range(nc)),
            tuple(outs),
            ("m kg^0.5",) * u.n + ("m/s kg^0.5",) * u.n,
            ("N",) * (2 * nc),
            (("m",) * nc + ("m/s",) * nc) * 2,
            name=self.instance_name,
            parameters={"speed_rad_per_s": float(self.speed)},
        )

    provides_directional_derivative = True

    def _directional(self, unknown, seed):
        """Step compliance (fmi2GetDirectionalDerivative): DiscUnit.step from a zero state."""
        return self.step_compliance(
            unknown,
            seed,
            self.inputs_of("f_n", "f_t"),
            lambda h, u0, du: self.unit.step(self._time, h, u0, du, self.speed, self.acceleration, self.angle),
        )

    def do_step(self, current_time, step_size):
        u0, du = self._inputs()
        return self.guarded(
            lambda: (
                self.unit.step(current_time, step_size, u0, du, self.speed, self.acceleration, self.angle),
                self._publish(),
            ),
            current_time,
            step_size,
        )
