"""Scenario files (TOML): declarative description of one study, validated strictly.

Every section maps onto a frozen dataclass; unknown sections or keys, wrong types,
NaN/inf and out-of-range values are refused with a :class:`ParameterError` naming
``section.key``, the value and what is allowed. Schema: ``scenarios/README.md``.
"""
from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._defaults import defaults_of
from ..assembly.monolithic import SimulationOptions
from ..assembly.stepper import StepperOptions
from ..assembly.pin_on_disc import PinOnDisc
from ..components.contact import CONTACT_LOCATIONS, ContactLine
from ..components.disc import Disc, MistuningMass
from ..components.drive import STATIC_LOAD, ConstantSpeed, SpeedProfile
from ..components.friction import FRICTION_LAWS, STATIC_COEFFICIENT, ThesisFriction, check_law, make_friction_law
from ..components.pin import Pin, PinClampTargets
from ..components.subsystem import StationarySubsystem
from ..errors import ParameterError, check_choice, check_positive
from ..fe.solid import PinModel
from ..modal.beam import BeamSection
from ..modal.data import ModalData
from ..modal.plate import AnnularPlate
from .scenario_ranges import check_scenario_ranges, check_static_support

__all__ = ["read_toml", "Scenario", "DiscSpec", "PinSpec", "ContactSpec", "LoadSpec", "DriveSpec",
           "SimulationSpec", "load_scenario", "parse_scenario"]


# Defaults: declared once by the component that owns each quantity, read from there.
_PLATE = defaults_of(AnnularPlate)
_DISC = defaults_of(Disc.from_plate)
_BEAM = defaults_of(BeamSection)
_CLAMP = defaults_of(PinClampTargets)
_PIN = defaults_of(Pin.from_beam)
_CONTACT = defaults_of(ContactLine)
_SYSTEM = defaults_of(PinOnDisc)
_SUBSYSTEM = defaults_of(StationarySubsystem)
_OPTIONS = defaults_of(SimulationOptions)
_FAST = defaults_of(StepperOptions)
_FE_PIN = defaults_of(PinModel)
DISC_MODELS = ("kirchhoff", "fe")
PIN_MODELS = ("beam", "fe")


@dataclass(frozen=True)
class MistuningSpec:
    mass: float
    radius: float
    angle_deg: float = math.degrees(defaults_of(MistuningMass)["angle"])


@dataclass(frozen=True)
class DiscSpec:
    """[disc]: Kirchhoff plate (defaults: :class:`AnnularPlate`, :meth:`Disc.from_plate`) or a
    UFF modal file."""

    outer_radius: float = _PLATE["outer_radius"]
    inner_radius: float = _PLATE["inner_radius"]
    thickness: float = _PLATE["thickness"]
    youngs_modulus: float = _PLATE["youngs_modulus"]
    density: float = _PLATE["density"]
    poisson_ratio: float = _PLATE["poisson_ratio"]
    max_frequency: float = _DISC["max_frequency"]
    damping_ratio: float = _DISC["damping_ratio"]
    tangential_coupling: bool = _SYSTEM["disc_tangential_coupling"]
    modal_file: str = ""
    model: str = "kirchhoff"  # or "fe": the thesis' Ch. 4 FE disc (brakesqueal.fe.ch4)
    mistuning: tuple = ()


@dataclass(frozen=True)
class PinSpec:
    """[pin]: Timoshenko beam with calibrated clamp (defaults: :class:`BeamSection`,
    :class:`PinClampTargets`, :meth:`Pin.from_beam`) or a UFF file."""

    length: float = _BEAM["length"]
    width: float = _BEAM["width"]
    depth: float = _BEAM["depth"]
    youngs_modulus: float = _BEAM["youngs_modulus"]
    density: float = _BEAM["density"]
    poisson_ratio: float = _BEAM["poisson_ratio"]
    elements: int = _BEAM["elements"]
    max_frequency: float = _PIN["max_frequency"]
    frequencies_y: tuple = _CLAMP["frequencies_y"]
    frequencies_z: tuple = _CLAMP["frequencies_z"]
    damping_y: tuple = _CLAMP["damping_y"]
    damping_z: tuple = _CLAMP["damping_z"]
    other_damping_ratio: float = _CLAMP["other_damping_ratio"]
    carriage_mass: float = _PIN["carriage_mass"]
    modal_file: str = ""
    model: str = "beam"  # or "fe": the thesis' Ch. 4 FE pin (brakesqueal.fe.ch4)
    chuck_length: float = _FE_PIN["chuck_length"]  # FE pin only: jaw lines inside the chuck [m]


@dataclass(frozen=True)
class ContactSpec:
    """[contact] and [contact.friction] (defaults: :class:`ContactLine`; ``friction`` empty:
    the law's own defaults)."""

    nodes: int = _CONTACT["nodes"]
    radius: float = _CONTACT["radius"]
    normal_stiffness_per_length: float = _CONTACT["normal_stiffness_per_length"]
    tangential_stiffness_per_length: float = _CONTACT["tangential_stiffness_per_length"]
    normal_damping_per_length: float = _CONTACT["normal_damping_per_length"]
    tangential_damping_per_length: float = _CONTACT["tangential_damping_per_length"]
    inclination_deg: float = _CONTACT["inclination_deg"]
    location: str = _CONTACT["location"]
    friction_law: str = _CONTACT["friction"].name
    friction: dict = field(default_factory=dict)
    min_reference_speed: float = _CONTACT["min_reference_speed"]
    unilateral: bool = _CONTACT["unilateral"]
    damping_onset: float = _CONTACT["damping_onset"]


@dataclass(frozen=True)
class SubsystemSpec:
    """[subsystem]: stationary mass-spring-damper on the disc (Ch. 2; defaults:
    :class:`StationarySubsystem`)."""

    mass: float = _SUBSYSTEM["mass"]
    stiffness: float = _SUBSYSTEM["stiffness"]
    damping: float = _SUBSYSTEM["damping"]
    radius: float = _SUBSYSTEM["radius"]
    angle_deg: float = math.degrees(_SUBSYSTEM["angle"])


@dataclass(frozen=True)
class LoadSpec:
    """[load] (default: :data:`brakesqueal.components.drive.STATIC_LOAD`)."""

    static_load: float = STATIC_LOAD


@dataclass(frozen=True)
class DriveSpec:
    """[drive]: constant ``speed_rpm``, or ``profile = [[t, rpm], ...]`` (piecewise linear)."""

    speed_rpm: float = defaults_of(ConstantSpeed)["speed_rpm"]
    profile: tuple = ()


@dataclass(frozen=True)
class SimulationSpec:
    """[simulation] (defaults: :class:`SimulationOptions`)."""

    stop_time: float = _OPTIONS["stop_time"]
    sample_rate: float = _OPTIONS["sample_rate"]
    method: str = _OPTIONS["method"]
    rtol: float = _OPTIONS["rtol"]
    atol_displacement: float = _OPTIONS["atol_displacement"]
    atol_velocity: float = _OPTIONS["atol_velocity"]
    chunks: int = _OPTIONS["chunks"]
    on_contact_loss: str = _OPTIONS["on_contact_loss"]
    initial_state: str = "rest"  # 'rest': static equilibrium, disc at rest (Sec. 5.4.1)
    solver: str = _OPTIONS["solver"]
    max_step: float = _FAST["max_step"]  # fast solver: largest internal step [s]
    min_step: float = _FAST["min_step"]  # fast solver: the force-error control refines down to this step [s]
    force_rtol: float = _FAST["rtol"]  # fast solver: tolerance on the nodal forces per step
    force_atol: float = _FAST["atol"]  # [N]
    checkpoint: bool = False  # fast solver: save a checkpoint in the output folder after every chunk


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
    study: dict = field(default_factory=dict)  # [study] table, validated by brakesqueal.studies.study
    frf: dict = field(default_factory=dict)  # [frf] table, validated by brakesqueal.studies.frf_study
    updating: dict = field(default_factory=dict)  # [updating] table, validated by brakesqueal.studies.frf_study

    # builders -------------------------------------------------------------------------
    def _path(self, rel: str) -> Path:
        p = Path(rel)
        return p if p.is_absolute() else Path(self.base_dir) / p

    def build_disc(self) -> Disc:
        d = self.disc
        masses = tuple(MistuningMass(m.mass, m.radius, math.radians(m.angle_deg)) for m in d.mistuning)
        if d.model == "fe":
            from ..fe.ch4 import fe_disc_data
            data = fe_disc_data(d.outer_radius, d.inner_radius, d.thickness, d.youngs_modulus, d.density,
                                d.poisson_ratio, d.max_frequency)
            data = ModalData(data.frequencies_hz, np.full(data.n_modes, d.damping_ratio), data.point_ids,
                             data.point_coords, data.shapes, data.mode_n, data.mode_m, data.mode_kind,
                             data.name, data.description)
            return Disc.from_modal_data(data, d.thickness, masses)
        if d.modal_file:
            from ..modal.uff import read_uff
            data = read_uff(self._path(d.modal_file), name="disc")
            sel = data.frequencies_hz <= d.max_frequency
            _some_mode("disc", d.max_frequency, data.frequencies_hz)
            return Disc.from_modal_data(data.subset(sel), d.thickness, masses)
        plate = AnnularPlate(d.outer_radius, d.inner_radius, d.thickness, d.youngs_modulus, d.density,
                             d.poisson_ratio)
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
        section = BeamSection(p.length, p.width, p.depth, p.youngs_modulus, p.density, p.poisson_ratio,
                              p.elements)
        targets = PinClampTargets(tuple(p.frequencies_y), tuple(p.frequencies_z), tuple(p.damping_y),
                                  tuple(p.damping_z), p.other_damping_ratio)
        return Pin.from_beam(section, targets, p.carriage_mass, p.max_frequency)

    def _build_fe_pin(self) -> Pin:
        """The Ch. 4 FE pin (:func:`brakesqueal.fe.ch4.fe_pin_data`), damped as the beam pin: the
        first two modes of each bending family by ``damping_y`` / ``damping_z``, the rest by
        ``other_damping_ratio``."""
        from ..fe.ch4 import fe_pin_data
        p = self.pin
        data, family = fe_pin_data(p.length, p.width, p.depth, p.youngs_modulus, p.density, p.poisson_ratio,
                                   p.max_frequency, p.chuck_length)
        zeta = np.full(data.n_modes, p.other_damping_ratio)
        seen = {"bending_y": 0, "bending_z": 0}
        for k, fam in enumerate(family):
            if fam in seen and seen[fam] < 2:
                zeta[k] = (p.damping_y if fam == "bending_y" else p.damping_z)[seen[fam]]
                seen[fam] += 1
        data = ModalData(data.frequencies_hz, zeta, data.point_ids, data.point_coords, data.shapes, data.mode_n,
                         data.mode_m, data.mode_kind, data.name, data.description)
        return Pin.from_modal_data(data, p.length, p.width, p.depth, family=family)

    def build_friction(self):
        c = self.contact
        params = dict(c.friction)
        if c.friction_law == "thesis" and "peak_velocity" in params:
            keys = {"static_coefficient", "dynamic_coefficient", "peak_velocity", "alpha", "eta"}
            extra = sorted(set(params) - keys)
            if extra:
                raise ParameterError(f"contact.friction.{extra[0]}", params[extra[0]],
                                     "with peak_velocity only static_coefficient, dynamic_coefficient, "
                                     "peak_velocity, alpha, eta are allowed")
            return check_law(ThesisFriction.from_static(
                params.get("static_coefficient", STATIC_COEFFICIENT),
                params.get("dynamic_coefficient", ThesisFriction.dynamic_coefficient),
                params["peak_velocity"], params.get("alpha"), params.get("eta")))
        return make_friction_law(c.friction_law, **params)

    def build_contact(self) -> ContactLine:
        c = self.contact
        return ContactLine(c.nodes, c.normal_stiffness_per_length, c.tangential_stiffness_per_length,
                           c.normal_damping_per_length, c.tangential_damping_per_length, c.inclination_deg,
                           c.radius, c.location, self.build_friction(), c.min_reference_speed, c.unilateral,
                           c.damping_onset)

    def build_system(self) -> PinOnDisc:
        check_static_support(self)
        return PinOnDisc(self.build_disc(), self.build_pin(), self.build_contact(), self.load.static_load,
                         self.build_drive(), self.disc.tangential_coupling)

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
        fast = StepperOptions(max_step=s.max_step, min_step=s.min_step, rtol=s.force_rtol, atol=s.force_atol)
        return SimulationOptions(s.stop_time, s.sample_rate, s.method, s.rtol, s.atol_displacement,
                                 s.atol_velocity, s.chunks, np.inf, s.on_contact_loss, progress, s.solver, fast)

    def as_dict(self) -> dict:
        out = {"name": self.name, "description": self.description}
        for sec in _SECTIONS:
            out[sec] = _jsonable(dataclasses.asdict(getattr(self, sec)))
        return out


_SECTIONS = {"disc": DiscSpec, "pin": PinSpec, "contact": ContactSpec, "load": LoadSpec,
             "drive": DriveSpec, "simulation": SimulationSpec, "subsystem": SubsystemSpec}


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    return obj


def _check_value(key: str, value: Any, default: Any) -> Any:
    """Coerce ``value`` to the type of ``default`` or raise ParameterError."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ParameterError(key, value, "must be true or false")
        return value
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(key, value, "must be an integer")
        return value
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(key, value, "must be a number")
        if not math.isfinite(value):
            raise ParameterError(key, value, "must be a finite number (not nan or inf)")
        return float(value)
    if isinstance(default, str):
        if not isinstance(value, str):
            raise ParameterError(key, value, "must be a string")
        return value
    if isinstance(default, tuple):
        if not isinstance(value, list):
            raise ParameterError(key, value, "must be an array")
        for v in value:
            if isinstance(v, float) and not math.isfinite(v):
                raise ParameterError(key, value, "must hold finite numbers (not nan or inf)")
        return tuple(value)
    return value


def _section(name: str, cls, table: Any, nested: dict | None = None):
    if not isinstance(table, dict):
        raise ParameterError(name, table, "must be a table")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    kwargs = {}
    for key, value in table.items():
        full = f"{name}.{key}"
        if key not in fields:
            raise ParameterError(full, value, "unknown key; allowed: " + ", ".join(sorted(fields)))
        if nested and key in nested:
            kwargs[key] = nested[key](full, value)
            continue
        f = fields[key]
        if f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        else:  # required field: the annotation gives the type
            default = {"float": 0.0, "int": 0, "str": "", "bool": False}[str(f.type)]
        kwargs[key] = _check_value(full, value, default)
    return cls(**kwargs)


def _mistuning(key: str, value: Any) -> tuple:
    if not isinstance(value, list):
        raise ParameterError(key, value, "must be an array of tables [[disc.mistuning]]")
    out = []
    for i, item in enumerate(value):
        spec = _section(f"{key}[{i}]", MistuningSpec, item) if isinstance(item, dict) and \
            {"mass", "radius"} <= set(item) else None
        if spec is None:
            raise ParameterError(f"{key}[{i}]", item, "needs mass [kg] and radius [m] (angle_deg optional)")
        out.append(spec)
    return tuple(out)


def _friction_table(key: str, value: Any) -> dict:
    if not isinstance(value, dict):
        raise ParameterError(key, value, "must be a table of friction-law parameters")
    for k, v in value.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ParameterError(f"{key}.{k}", v, "must be a finite number")
    return {k: float(v) for k, v in value.items()}


def parse_scenario(data: dict, base_dir: str = ".") -> Scenario:
    """Validate a parsed TOML document and build a :class:`Scenario`."""
    allowed = set(_SECTIONS) | {"name", "description", "study", "frf", "updating"}
    for key in data:
        if key not in allowed:
            raise ParameterError(key, data[key], "unknown section or key; allowed: " + ", ".join(sorted(allowed)))
    kwargs: dict[str, Any] = {"present": tuple(k for k in _SECTIONS if k in data), "base_dir": base_dir}
    for key in ("name", "description"):
        if key in data:
            kwargs[key] = _check_value(key, data[key], "")
    for raw in ("study", "frf", "updating"):  # validated by their own studies
        if raw in data:
            if not isinstance(data[raw], dict):
                raise ParameterError(raw, data[raw], "must be a table")
            kwargs[raw] = dict(data[raw])
    nested = {"disc": {"mistuning": _mistuning}, "contact": {"friction": _friction_table}}
    for sec, cls in _SECTIONS.items():
        if sec in data:
            kwargs[sec] = _section(sec, cls, data[sec], nested.get(sec))
    sc = Scenario(**kwargs)
    _validate(sc)
    return sc


def _validate(sc: Scenario) -> None:
    """Cross-checks that need more than one key, done before anything is built."""
    check_choice("contact.friction_law", sc.contact.friction_law, tuple(FRICTION_LAWS))
    check_choice("contact.location", sc.contact.location, CONTACT_LOCATIONS)
    check_choice("simulation.initial_state", sc.simulation.initial_state, ("rest", "sliding"))
    check_choice("disc.model", sc.disc.model, DISC_MODELS)
    check_choice("pin.model", sc.pin.model, PIN_MODELS)
    for body, spec in (("disc", sc.disc), ("pin", sc.pin)):
        if spec.model == "fe" and spec.modal_file:
            raise ParameterError(f"{body}.modal_file", spec.modal_file,
                                 f"must be empty with {body}.model = 'fe' (the FE model is computed, not read)")
    if sc.pin.model == "fe":
        PinModel(sc.pin.length, sc.pin.width, sc.pin.depth, sc.pin.chuck_length)
    for key in ("frequencies_y", "frequencies_z", "damping_y", "damping_z"):
        v = getattr(sc.pin, key)
        if len(v) != 2 or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            raise ParameterError(f"pin.{key}", list(v), "must be an array of two numbers")
    check_positive("simulation.chunks", sc.simulation.chunks)
    check_scenario_ranges(sc)
    sc.build_friction()
    sc.simulation_options(progress=False)
    sc.build_drive()
    if sc.is_rotor_stator:
        sc.build_subsystem()
        return
    if not sc.disc.modal_file:  # the contact line must lie on the plate (file discs: checked at build)
        AnnularPlate(sc.disc.outer_radius, sc.disc.inner_radius, sc.disc.thickness, sc.disc.youngs_modulus,
                     sc.disc.density, sc.disc.poisson_ratio)
        ContactLine(sc.contact.nodes, radius=sc.contact.radius).node_radii(
            sc.pin.depth, sc.disc.inner_radius, sc.disc.outer_radius)


def _some_mode(body: str, max_frequency: float, frequencies_hz) -> None:
    """Refuse a modal file with no mode at or below ``max_frequency`` (an empty model)."""
    f = np.asarray(frequencies_hz, float)
    if not np.any(f <= max_frequency):
        low = f"{np.min(f):.6g} Hz" if f.size else "none"
        raise ParameterError(f"{body}.max_frequency", max_frequency,
                             f"no mode of {body}.modal_file lies at or below it (lowest: {low}); must be >= the "
                             f"lowest mode")


def read_toml(path: str | Path) -> dict:
    """The parsed TOML document of a scenario file (a missing file or broken TOML refused)."""
    path = Path(path)
    if not path.is_file():
        raise ParameterError("scenario", str(path), "must be an existing TOML file")
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("scenario", str(path), f"is not valid TOML ({exc})") from None


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario TOML file."""
    return parse_scenario(read_toml(path), str(Path(path).parent))
