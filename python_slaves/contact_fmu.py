"""FMU ``FrictionInterface``: the N_c-node line contact between pin and disc with its
friction law (thesis eqs. 4.7-4.17, 5.3-5.5). No state: forces follow the inputs at once
(direct feedthrough). Also outputs its tangent (friction coefficient and friction damping
per node) for interface-Jacobian coupling. Thin: numbers from
``brakesqueal.components.fmu_units.FrictionInterfaceUnit``."""

from __future__ import annotations

import _fmi2
import numpy as np

_fmi2.drop_stale_modules()
from _fmi2 import Fmi2Slave  # noqa: E402 (after dropping stale cached modules)

from brakesqueal._defaults import defaults_of
from brakesqueal.components.fmu_units import FrictionInterfaceUnit
from brakesqueal.scenario import SECTIONS, ContactSpec, PinSpec, parse_scenario

_SPEC = (
    "radius",
    "normal_stiffness_per_length",
    "tangential_stiffness_per_length",
    "normal_damping_per_length",
    "tangential_damping_per_length",
    "inclination_deg",
    "friction_law",
    "min_reference_speed",
)
_MOTIONS = (
    ("disc.w", "Disc out-of-plane displacement", "m"),
    ("disc.dw", "Disc out-of-plane velocity", "m/s"),
    ("disc.v", "Disc surface theta-displacement", "m"),
    ("disc.dv", "Disc surface theta-velocity", "m/s"),
    ("pin.u_x", "Pin displacement along x", "m"),
    ("pin.du_x", "Pin velocity along x", "m/s"),
    ("pin.u_y", "Pin displacement along y", "m"),
    ("pin.du_y", "Pin velocity along y", "m/s"),
)
# start values: the scenario defaults, which are the components' (brakesqueal.scenario); the
# friction parameters friction.<law>.<parameter>: every law's own defaults (brakesqueal.components.friction)
C = defaults_of(ContactSpec)


class FrictionInterface(Fmi2Slave):
    """Contact line + friction law; parameters as the [contact] section of a scenario file."""

    description = "Pin-disc line contact: normal / tangential springs and dampers, friction mu(V)"
    input_ranges = FrictionInterfaceUnit.INPUT_RANGES  # min / max of the inputs: the component's
    schema_tables = (SECTIONS["contact"],)  # min / max of the parameters: the schema
    schema_of = {"face_length": SECTIONS["pin"]["depth"]}

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._register_parameters()
        self._register_inputs_outputs()
        self._dirty = True

    def _register_parameters(self) -> None:
        """The [contact] parameters, the pin face length, the friction law and its parameters."""
        p = "parameter"
        self.scalar(
            "radius", p, C["radius"], "Radius of the middle of the contact line (default: calibrated) [m]", tunable=True
        )
        self.scalar(
            "face_length",
            p,
            defaults_of(PinSpec)["depth"],
            "Length of the contact line across the pin face (pin depth) [m]",
        )
        self.scalar(
            "normal_stiffness_per_length",
            p,
            C["normal_stiffness_per_length"],
            "Normal contact stiffness k_n per length [N/m^2]",
            tunable=True,
        )
        self.scalar(
            "tangential_stiffness_per_length",
            p,
            C["tangential_stiffness_per_length"],
            "Tangential contact stiffness k_t per length [N/m^2]",
            tunable=True,
        )
        self.scalar(
            "normal_damping_per_length",
            p,
            C["normal_damping_per_length"],
            "Normal contact damping c_n per length [N s/m^2]",
            tunable=True,
        )
        self.scalar(
            "tangential_damping_per_length",
            p,
            C["tangential_damping_per_length"],
            "Tangential contact damping c_t per length [N s/m^2]",
            tunable=True,
        )
        self.scalar("inclination_deg", p, C["inclination_deg"], "Pin inclination alpha, > 0 leaning, < 0 digging [deg]")
        self.choice(
            "friction_law",
            C["friction_law"],
            "FrictionLaw",
            "Friction law mu(V): constant, smoothed Coulomb, Stribeck (1.5), Pilipchuk-Ibrahim (1.6), "
            "thesis (5.5, Fig. 5.3-5.4)",
            tunable=True,
        )
        self.friction_parameters()
        self.scalar(
            "min_reference_speed",
            p,
            C["min_reference_speed"],
            "Floor of the reference speed V0 = max(|Omega| r, .) [m/s]",
            tunable=True,
        )
        self.scalar(
            "linearization_file",
            p,
            "",
            "If set, the linearization D = d forces / d motions at the inputs held at the end of "
            "initialization is written there (.mat or .npz) [-]",
        )

    def _register_inputs_outputs(self) -> None:
        """The nodal motions and the speed in; the nodal forces, the tangent and the totals out
        (every output depends on every input: direct feedthrough)."""
        nc = self.nodes
        motions = []
        for name, text, unit in _MOTIONS:
            self.array(name, nc, "input", f"{text} at contact node {{h}} [{unit}]")
            motions.append(name)
        self.scalar("speed", "input", 0.0, "Disc speed Omega [rad/s]")
        deps = tuple(self.inputs_of(*motions, "speed"))
        self.array("f_n", nc, "output", "Contact force on the disc along w at node {h} [N]", deps)
        self.array("f_t", nc, "output", "Contact force on the disc along theta at node {h} [N]", deps)
        self.array("f_x", nc, "output", "Contact force on the pin along x at node {h} [N]", deps)
        self.array("f_y", nc, "output", "Contact force on the pin along y at node {h} [N]", deps)
        self.array("mu", nc, "output", "Friction coefficient at node {h} [-]", deps)
        self.array(
            "friction_damping",
            nc,
            "output",
            "Tangent d(mu P)/d(slip velocity) = P dmu/dV / V0 at node {h} [N s/m]",
            deps,
        )
        for name, text, unit in (
            ("normal_force", "Total normal contact force (sum over nodes)", "N"),
            ("friction_force", "Total friction force on the pin (sum over nodes)", "N"),
            ("friction_coefficient", "Friction coefficient at the contact centre", "-"),
            ("relative_velocity", "Sliding velocity of the disc relative to the pin at the contact centre", "m/s"),
            ("disc_surface_speed", "Disc surface speed Omega r at the contact centre", "m/s"),
            (
                "min_node_normal_force",
                "Smallest nodal normal force of the spring-damper law (negative: tension, or a node out of contact)",
                "N",
            ),
            ("nodes_in_contact", "Number of contact nodes carrying force", "-"),
        ):
            self.scalar(name, "output", 0.0, f"{text} [{unit}]", depends_on=deps)

    def _build(self):
        contact = {k: getattr(self, k) for k in _SPEC}
        contact["nodes"] = self.nodes
        contact["friction"], rename = self.selected_friction(self.friction_law)
        sc = self.parse(
            parse_scenario,
            {"contact": contact, "pin": {"depth": self.face_length}},
            {**rename, "pin.depth": "face_length"},
        )
        built = self.parse(sc.build_contact, None, rename)
        return FrictionInterfaceUnit(built, self.face_length)

    def set_real(self, vrs, values):
        super().set_real(vrs, values)
        self._dirty = True

    def _evaluate(self) -> None:
        if self._check_parameters():
            return
        a, nc = self._arrays, self.nodes
        motions = np.concatenate([a[name] for name, _, _ in _MOTIONS])
        out = self.unit.evaluate(motions, self.speed)
        f = out["forces"]
        a["f_n"][:], a["f_t"][:], a["f_x"][:], a["f_y"][:] = f[:nc], f[nc : 2 * nc], f[2 * nc : 3 * nc], f[3 * nc :]
        a["mu"][:], a["friction_damping"][:] = out["mu"], out["friction_damping"]
        for key in (
            "normal_force",
            "friction_force",
            "friction_coefficient",
            "relative_velocity",
            "disc_surface_speed",
            "min_node_normal_force",
            "nodes_in_contact",
        ):
            setattr(self, key, out[key])
        self._dirty = False

    def get_real(self, vrs):
        if self._dirty:
            self._evaluate()
        return super().get_real(vrs)

    def _start(self) -> None:
        self._evaluate()
        if self.linearization_file:
            from brakesqueal.assembly.export import export_linear_model
            from brakesqueal.assembly.linear import StateSpace

            a, nc = self._arrays, self.nodes
            D = self.unit.jacobian(a["mu"].copy(), a["friction_damping"].copy())
            inputs = tuple(f"{name}[{h}]" for name, _, _ in _MOTIONS for h in range(nc))
            outs = tuple(f"{k}[{h}]" for k in ("f_n", "f_t", "f_x", "f_y") for h in range(nc))
            units = tuple(u for _, _, u in _MOTIONS for _h in range(nc))
            ss = StateSpace(
                np.zeros((0, 0)),
                np.zeros((0, D.shape[1])),
                np.zeros((D.shape[0], 0)),
                D,
                (),
                inputs,
                outs,
                (),
                units,
                ("N",) * D.shape[0],
                name=self.instance_name,
                parameters={
                    "speed_rad_per_s": float(self.speed),
                    "mu": a["mu"].tolist(),
                    "friction_damping_Ns_per_m": a["friction_damping"].tolist(),
                },
            )
            self.parse(lambda: export_linear_model(self.linearization_file, ss, param="linearization_file"))

    provides_directional_derivative = True

    def _directional(self, unknown, seed):
        """Interface tangent (fmi2GetDirectionalDerivative): d forces / d motions at the
        current inputs, FrictionInterfaceUnit.jacobian (analytic)."""
        if self._dirty:
            self._evaluate()
        a = self._arrays
        s = self.input_seed(seed, self.inputs_of(*(name for name, _, _ in _MOTIONS)))
        forces = self.inputs_of("f_n", "f_t", "f_x", "f_y")
        names = [self._name_of(vr) for vr in unknown]
        bad = [n for n in names if n not in forces]
        if bad:
            raise ValueError(f"unknown variable {bad[0]} has no analytic tangent (only the forces f_n, f_t, f_x, f_y)")
        motions = np.concatenate([a[name] for name, _, _ in _MOTIONS])
        J = self.unit.jacobian(a["mu"].copy(), a["friction_damping"].copy(), motions)
        return J[[forces.index(n) for n in names]] @ s

    def do_step(self, current_time, step_size):
        self._time = current_time + step_size
        self._dirty = True
        return True

    def _restore_internal_state(self, state):
        super()._restore_internal_state(state)
        self._dirty = True
