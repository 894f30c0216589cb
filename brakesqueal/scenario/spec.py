"""The scenario type: one study's disc, pin, contact, load, drive, subsystem and simulation
settings as frozen dataclasses, and the builders of the models they describe.

Each section's keys, types, defaults and ranges come from the parameter tables of the
components that use them (:data:`SECTIONS`; brakesqueal.schema); the keys only a scenario has
(which disc and pin model, a modal file, the friction law) are declared here. Parsing and
validation: :mod:`brakesqueal.scenario.parse`. Schema: ``scenarios/README.md``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._defaults import defaults_of
from ..assembly.monolithic import SimulationOptions
from ..assembly.pin_on_disc import PinOnDisc
from ..assembly.results import SIMULATION_PARAMS
from ..assembly.stepper import StepperOptions
from ..components.contact import CONTACT_PARAMS, ContactLine
from ..components.disc import DISC_PARAMS, MISTUNING_PARAMS, Disc, MistuningMass
from ..components.drive import DRIVE_PARAMS, LOAD_PARAMS, ConstantSpeed, SpeedProfile
from ..components.friction import FRICTION_LAWS, STATIC_COEFFICIENT, ThesisFriction, check_law, make_friction_law
from ..components.pin import PIN_PARAMS, Pin, PinClampTargets
from ..components.subsystem import SUBSYSTEM_PARAMS, StationarySubsystem
from ..errors import ParameterError
from ..fe.geometry import PinModel
from ..modal.beam import BeamSection
from ..modal.data import ModalData
from ..modal.plate import AnnularPlate
from ..schema import Param, ParamTable
from .ranges import check_static_support

__all__ = [
    "Scenario",
    "DiscSpec",
    "PinSpec",
    "ContactSpec",
    "LoadSpec",
    "DriveSpec",
    "SimulationSpec",
    "SubsystemSpec",
    "MistuningSpec",
    "SECTIONS",
    "DISC_MODELS",
    "PIN_MODELS",
]

DISC_MODELS = ("kirchhoff", "fe")
PIN_MODELS = ("beam", "fe")
# every section's keys: the components' tables plus the keys only a scenario has
SECTIONS = {
    "disc": DISC_PARAMS
    + ParamTable(
        "disc",
        (
            Param(
                "tangential_coupling",
                defaults_of(PinOnDisc)["disc_tangential_coupling"],
                kind="bool",
                doc="Include the disc's in-plane surface motion at the contact (plate rotation)",
            ),
            Param(
                "modal_file",
                "",
                kind="str",
                doc="UFF (2411 + 55) modal data instead of the plate; relative to the "
                "scenario file; points on the pin-side surface, modes tagged with n, m, kind (see "
                "`brakesqueal/modal/uff.py`)",
            ),
            Param(
                "model",
                "kirchhoff",
                kind="choice",
                choices=DISC_MODELS,
                doc='`"fe"`: the thesis\' Ch. 4 FE disc instead of the plate (hex20 16 x 4 section, 120 around in '
                "the Fourier reduction, bore clamped; `brakesqueal/fe/ch4.py`) from this table's geometry, material "
                "and `max_frequency`; computed on first use (~5 s) and cached in `$BRAKESQUEAL_CACHE_DIR` (default "
                "`~/.cache/brakesqueal`)",
            ),
            Param(
                "mistuning",
                (),
                kind="array",
                doc="[[disc.mistuning]] point masses: mass [kg], radius [m], angle_deg [deg] (default 180)",
            ),
        ),
    ),
    "pin": PIN_PARAMS
    + ParamTable(
        "pin",
        (
            Param(
                "modal_file",
                "",
                kind="str",
                doc="UFF modal data instead of the beam: x from the chuck (0) to the "
                "tip face (`length`), nodes at the contact points and at the load point (0, 0, 0)",
            ),
            Param(
                "model",
                "beam",
                kind="choice",
                choices=PIN_MODELS,
                doc='`"fe"`: the thesis\' Ch. 4 FE pin (hex20 38 x 6 x 6, normal motion fixed on the four chuck '
                "lines, free axially, no carriage) from `length`, `width`, `depth`, the material and `max_frequency`; "
                "double modes in a fixed canonical form, modes named `bending_y` / `bending_z` / `axial` / `torsion`; "
                "damping as the beam's (`damping_y`, `damping_z`, `other_damping_ratio`); cached as the FE disc",
            ),
            Param(
                "chuck_length",
                defaults_of(PinModel)["chuck_length"],
                "m",
                doc="FE pin only: length of the jaw lines inside the chuck (not in the thesis; "
                "`brakesqueal/fe/solid.py` `PinModel`)",
            ),
        ),
    ),
    "contact": CONTACT_PARAMS
    + ParamTable(
        "contact",
        (
            Param(
                "friction_law",
                ContactLine().friction.name,
                kind="choice",
                choices=tuple(FRICTION_LAWS),
                doc="Friction law mu(V); its parameters in [contact.friction] (default: the law's own)",
            ),
            Param("friction", {}, kind="str", doc="[contact.friction] table: parameters of the friction law"),
        ),
    ),
    "load": LOAD_PARAMS,
    "drive": DRIVE_PARAMS,
    "subsystem": SUBSYSTEM_PARAMS,
    "simulation": SIMULATION_PARAMS,
}
_D = {sec: table.defaults() for sec, table in SECTIONS.items()}


@dataclass(frozen=True)
class MistuningSpec:
    """One [[disc.mistuning]] mass (:data:`~brakesqueal.components.disc.MISTUNING_PARAMS`)."""

    mass: float
    radius: float
    angle_deg: float = math.degrees(MISTUNING_PARAMS.default("angle"))


def _spec(section: str, doc: str, extra: tuple = ()):
    """The frozen dataclass of a section: one field per key of SECTIONS[section], with its default."""

    def default(p: Param):
        d = p.default
        if isinstance(d, dict):
            return field(default_factory=dict)
        return field(default=d)

    cls = dataclasses.make_dataclass(
        section.capitalize() + "Spec",
        [(p.name, object, default(p)) for p in SECTIONS[section]] + list(extra),
        frozen=True,
    )
    cls.__module__, cls.__doc__ = __name__, doc
    return cls


DiscSpec = _spec("disc", "[disc]: Kirchhoff plate, the Ch. 4 FE disc or a UFF modal file.")
PinSpec = _spec("pin", "[pin]: Timoshenko beam with calibrated clamp, the Ch. 4 FE pin or a UFF file.")
ContactSpec = _spec("contact", "[contact] and [contact.friction] (``friction`` empty: the law's own defaults).")
LoadSpec = _spec("load", "[load].")
DriveSpec = _spec("drive", "[drive]: constant ``speed_rpm``, or ``profile = [[t, rpm], ...]`` (piecewise linear).")
SubsystemSpec = _spec("subsystem", "[subsystem]: stationary mass-spring-damper on the disc (Ch. 2).")
SimulationSpec = _spec("simulation", "[simulation].")
_SPECS = {
    "disc": DiscSpec,
    "pin": PinSpec,
    "contact": ContactSpec,
    "load": LoadSpec,
    "drive": DriveSpec,
    "simulation": SimulationSpec,
    "subsystem": SubsystemSpec,
}


@dataclass(frozen=True)
class Scenario:
    """A whole scenario. ``present`` lists the sections the file gave."""

    name: str = "scenario"
    description: str = ""
    disc: DiscSpec = DiscSpec()
    pin: PinSpec = PinSpec()
    contact: ContactSpec = ContactSpec()
    load: LoadSpec = LoadSpec()
    drive: DriveSpec = DriveSpec()
    subsystem: SubsystemSpec = SubsystemSpec()
    simulation: SimulationSpec = SimulationSpec()
    present: tuple = ()
    base_dir: str = "."
    study: dict = field(default_factory=dict)  # [study] table, validated by brakesqueal.studies.study.run
    frf: dict = field(default_factory=dict)  # [frf] table, validated by brakesqueal.studies.frf.spec
    updating: dict = field(default_factory=dict)  # [updating] table, validated by brakesqueal.studies.frf.update

    # builders -------------------------------------------------------------------------
    def _path(self, rel: str) -> Path:
        p = Path(rel)
        return p if p.is_absolute() else Path(self.base_dir) / p

    def build_disc(self) -> Disc:
        d = self.disc
        masses = tuple(MistuningMass(m.mass, m.radius, math.radians(m.angle_deg)) for m in d.mistuning)
        if d.model == "fe":
            from ..fe.ch4 import fe_disc_data

            data = fe_disc_data(
                d.outer_radius,
                d.inner_radius,
                d.thickness,
                d.youngs_modulus,
                d.density,
                d.poisson_ratio,
                d.max_frequency,
            )
            data = ModalData(
                data.frequencies_hz,
                np.full(data.n_modes, d.damping_ratio),
                data.point_ids,
                data.point_coords,
                data.shapes,
                data.mode_n,
                data.mode_m,
                data.mode_kind,
                data.name,
                data.description,
            )
            return Disc.from_modal_data(data, d.thickness, masses)
        if d.modal_file:
            from ..modal.uff import read_uff

            data = read_uff(self._path(d.modal_file), name="disc")
            sel = data.frequencies_hz <= d.max_frequency
            _some_mode("disc", d.max_frequency, data.frequencies_hz)
            return Disc.from_modal_data(data.subset(sel), d.thickness, masses)
        plate = AnnularPlate(d.outer_radius, d.inner_radius, d.thickness, d.youngs_modulus, d.density, d.poisson_ratio)
        return Disc.from_plate(plate, d.max_frequency, d.damping_ratio, masses)

    def build_pin(self) -> Pin:
        p = self.pin
        if p.model == "fe":
            return self._build_fe_pin()
        if p.modal_file:
            from ..modal.uff import read_uff

            data = read_uff(self._path(p.modal_file), name="pin")
            _some_mode("pin", p.max_frequency, data.frequencies_hz)
            data = data.subset(data.frequencies_hz <= p.max_frequency)
            return Pin.from_modal_data(data, p.length, p.width, p.depth)
        section = BeamSection(p.length, p.width, p.depth, p.youngs_modulus, p.density, p.poisson_ratio, p.elements)
        targets = PinClampTargets(
            tuple(p.frequencies_y),
            tuple(p.frequencies_z),
            tuple(p.damping_y),
            tuple(p.damping_z),
            p.other_damping_ratio,
        )
        return Pin.from_beam(section, targets, p.carriage_mass, p.max_frequency)

    def _build_fe_pin(self) -> Pin:
        """The Ch. 4 FE pin (:func:`brakesqueal.fe.ch4.fe_pin_data`), damped as the beam pin: the
        first two modes of each bending family by ``damping_y`` / ``damping_z``, the rest by
        ``other_damping_ratio``."""
        from ..fe.ch4 import fe_pin_data

        p = self.pin
        data, family = fe_pin_data(
            p.length, p.width, p.depth, p.youngs_modulus, p.density, p.poisson_ratio, p.max_frequency, p.chuck_length
        )
        zeta = np.full(data.n_modes, p.other_damping_ratio)
        seen = {"bending_y": 0, "bending_z": 0}
        for k, fam in enumerate(family):
            if fam in seen and seen[fam] < 2:
                zeta[k] = (p.damping_y if fam == "bending_y" else p.damping_z)[seen[fam]]
                seen[fam] += 1
        data = ModalData(
            data.frequencies_hz,
            zeta,
            data.point_ids,
            data.point_coords,
            data.shapes,
            data.mode_n,
            data.mode_m,
            data.mode_kind,
            data.name,
            data.description,
        )
        return Pin.from_modal_data(data, p.length, p.width, p.depth, family=family)

    def build_friction(self):
        c = self.contact
        params = dict(c.friction)
        if c.friction_law == "thesis" and "peak_velocity" in params:
            keys = {"static_coefficient", "dynamic_coefficient", "peak_velocity", "alpha", "eta"}
            extra = sorted(set(params) - keys)
            if extra:
                raise ParameterError(
                    f"contact.friction.{extra[0]}",
                    params[extra[0]],
                    "with peak_velocity only static_coefficient, dynamic_coefficient, "
                    "peak_velocity, alpha, eta are allowed",
                )
            return check_law(
                ThesisFriction.from_static(
                    params.get("static_coefficient", STATIC_COEFFICIENT),
                    params.get("dynamic_coefficient", ThesisFriction.dynamic_coefficient),
                    params["peak_velocity"],
                    params.get("alpha"),
                    params.get("eta"),
                )
            )
        return make_friction_law(c.friction_law, **params)

    def build_contact(self) -> ContactLine:
        c = self.contact
        return ContactLine(
            c.nodes,
            c.normal_stiffness_per_length,
            c.tangential_stiffness_per_length,
            c.normal_damping_per_length,
            c.tangential_damping_per_length,
            c.inclination_deg,
            c.radius,
            c.location,
            self.build_friction(),
            c.min_reference_speed,
            c.unilateral,
            c.damping_onset,
        )

    def build_system(self) -> PinOnDisc:
        check_static_support(self)
        return PinOnDisc(
            self.build_disc(),
            self.build_pin(),
            self.build_contact(),
            self.load.static_load,
            self.build_drive(),
            self.disc.tangential_coupling,
        )

    @property
    def is_rotor_stator(self) -> bool:
        """A Ch. 2 rotor/stator file: [subsystem] given, no [pin] and no [contact]."""
        return "subsystem" in self.present and "pin" not in self.present and "contact" not in self.present

    def build_subsystem(self):
        s = self.subsystem
        return StationarySubsystem(s.mass, s.stiffness, s.damping, s.radius, math.radians(s.angle_deg))

    def build_drive(self):
        if self.drive.profile:
            pts = self.drive.profile
            if not all(isinstance(p, (list, tuple)) and len(p) == 2 for p in pts):
                raise ParameterError("drive.profile", list(pts), "must be an array of [time_s, speed_rpm] pairs")
            return SpeedProfile(tuple(p[0] for p in pts), tuple(p[1] for p in pts))
        return ConstantSpeed(self.drive.speed_rpm)

    def simulation_options(self, progress: bool = True) -> SimulationOptions:
        s = self.simulation
        stepping = StepperOptions(max_step=s.max_step, min_step=s.min_step, rtol=s.force_rtol, atol=s.force_atol)
        return SimulationOptions(
            s.stop_time,
            s.sample_rate,
            s.method,
            s.rtol,
            s.atol_displacement,
            s.atol_velocity,
            s.chunks,
            np.inf,
            s.on_contact_loss,
            progress,
            s.solver,
            stepping,
        )

    def as_dict(self) -> dict:
        out = {"name": self.name, "description": self.description}
        for sec in _SPECS:
            out[sec] = _jsonable(dataclasses.asdict(getattr(self, sec)))
        return out


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    return obj


def _some_mode(body: str, max_frequency: float, frequencies_hz) -> None:
    """Refuse a modal file with no mode at or below ``max_frequency`` (an empty model)."""
    f = np.asarray(frequencies_hz, float)
    if not np.any(f <= max_frequency):
        low = f"{np.min(f):.6g} Hz" if f.size else "none"
        raise ParameterError(
            f"{body}.max_frequency",
            max_frequency,
            f"no mode of {body}.modal_file lies at or below it (lowest: {low}); must be >= the lowest mode",
        )
