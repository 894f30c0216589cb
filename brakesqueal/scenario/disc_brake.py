"""Disc-brake scenario files (TOML): a modal disc, two FE pads on a floating caliper, area contact.

Sections (unknown sections and keys refused, every value checked against its parameter table):

* ``[disc]``: the Kirchhoff plate (DISC_PARAMS) and ``tangential_coupling``;
* ``[pad]``: the sector the pad's grid spans, thicknesses, mesh, modes, damping (PAD_PARAMS),
  optionally ``outline = [x0, y0, x1, y1, ...]`` (a polygon in the disc plane [m] that cuts the
  sector's grid: the elements whose centre lies inside are kept), with
  ``[pad.friction_material]`` and ``[pad.backplate_material]`` (MATERIAL_PARAMS); or a supplier's
  pads: ``modal_file_outboard`` and ``modal_file_inboard`` (UFF 2411 + 55 in the disc frame, in
  place; relative to the scenario file; points found from the geometry, see
  ``Pad.from_modal_data_in_place``; the mesh keys then unused, ``friction_thickness`` and
  ``max_frequency`` used);
* ``[support]``: piston, fingers, abutments (SUPPORT_PARAMS);
* ``[contact]``: per-area coefficients (AREA_CONTACT_PARAMS), ``friction_law`` and
  ``[contact.friction]``;
* ``[load]``: hydraulic ``pressure`` [Pa] (clamp force = pressure x piston area);
* ``[drive]``: ``speed_rpm``;
* ``[analysis]``: what the ``disc-brake`` command computes (ANALYSIS_PARAMS).

Keys may carry a ``source`` text only as TOML comments; the scenario states its sources there.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..assembly.disc_brake import DiscBrake
from ..components.disc import DISC_PARAMS, Disc
from ..components.drive import DRIVE_PARAMS, RPM, ConstantSpeed
from ..components.friction import FRICTION_LAWS, make_friction_law
from ..components.pad import MATERIAL_PARAMS, PAD_PARAMS, SUPPORT_PARAMS, Pad, caliper_supports
from ..components.pad_contact import AREA_CONTACT_PARAMS, AreaContact
from ..errors import ParameterError
from ..fe.geometry import Material
from ..fe.pad3d import PAD_FE_PARAMS, PadMesh
from ..modal.plate import PLATE_PARAMS, AnnularPlate
from ..modal.uff import read_uff
from ..schema import Param, ParamTable
from .parse import parse_section, read_toml

__all__ = ["DiscBrakeScenario", "load_disc_brake_scenario", "parse_disc_brake_scenario", "SECTIONS", "ANALYSIS_PARAMS"]

MAX_MAP_POINTS = 400  # points along one map axis (scope guard: a 400 x 400 map is ~1e5 eigen-solutions)
ANALYSIS_PARAMS = ParamTable(
    "analysis",
    (
        Param(
            "mu",
            0.0,
            "-",
            0.0,
            10.0,
            doc="Friction coefficient of the CEA (0: mu(V = 1) of the friction law)",
            source="MU_MAX (components/friction.py)",
        ),
        Param("rotation", True, kind="bool", doc="Include the disc's rotation terms at the drive speed"),
        Param("with_friction_slope", False, kind="bool", doc="Include the friction law's P0 dmu/dV term"),
        Param("mu_range", (0.0, 0.8, 41), kind="array", length=3, doc="[lo, hi, count] of the mu axis of the maps"),
        Param(
            "pressure_range",
            (0.2e6, 4e6, 20),
            kind="array",
            length=3,
            doc="[lo, hi, count] of the pressure axis [Pa] of the pressure x mu map",
        ),
        Param(
            "stiffness_scales",
            (0.25, 4.0, 17),
            kind="array",
            length=3,
            doc="[lo, hi, count] (log-spaced) of the factor on the contact stiffness per area (stiffness x mu map)",
        ),
        Param(
            "pad_modulus_scales",
            (0.5, 2.0, 5),
            kind="array",
            length=3,
            doc="[lo, hi, count] (log-spaced) of the factor on the friction material's Young's modulus "
            "(pad stiffness x mu map; the pads' FE solved again at each)",
        ),
        Param(
            "plot_modes",
            4,
            kind="int",
            lo=0,
            hi=20,
            doc="Unstable modes drawn (largest growth rate first)",
            source="scope guard",
        ),
        Param("band_hz", (0.0, 12000.0), kind="array", length=2, doc="Frequency band of the lock-in plot [Hz]"),
    ),
)
SECTIONS = {
    "disc": DISC_PARAMS
    + ParamTable(
        "disc",
        (
            Param(
                "tangential_coupling",
                True,
                kind="bool",
                doc="In-plane surface motion of the disc faces (Kirchhoff thickness rotation) at the contact",
            ),
        ),
    ),
    "pad": PAD_PARAMS,
    "material": MATERIAL_PARAMS,
    "support": SUPPORT_PARAMS,
    "contact": AREA_CONTACT_PARAMS
    + ParamTable(
        "contact",
        (Param("friction_law", "constant", kind="choice", choices=tuple(FRICTION_LAWS), doc="Friction law mu(V)"),),
    ),
    "load": ParamTable(
        "load",
        (
            Param(
                "pressure",
                1e6,
                "Pa",
                0.0,
                1e8,
                doc="Hydraulic brake pressure",
                sign="nonnegative",
                source="scope guard: 1000 bar",
            ),
        ),
    ),
    "drive": DRIVE_PARAMS.select("speed_rpm"),
    "analysis": ANALYSIS_PARAMS,
}


def _section_class(name: str, table: ParamTable, extra: tuple = ()):
    fields = [(p.name, object, field(default=p.default)) for p in table] + list(extra)
    cls = dataclasses.make_dataclass(f"DiscBrake{name.capitalize()}Spec", fields, frozen=True)
    cls.__module__ = __name__
    return cls


_CLASSES = {
    sec: _section_class(
        sec,
        t,
        (("friction", object, field(default_factory=dict)),)
        if sec == "contact"
        else (
            ("friction_material", object, field(default_factory=dict)),
            ("backplate_material", object, field(default_factory=dict)),
            ("outline", object, field(default=())),
            ("modal_file_outboard", object, field(default="")),
            ("modal_file_inboard", object, field(default="")),
        )
        if sec == "pad"
        else (),
    )
    for sec, t in SECTIONS.items()
    if sec != "material"
}


def _material(key: str, value) -> dict:
    spec = parse_section(key, _section_class("material", MATERIAL_PARAMS), value, params=MATERIAL_PARAMS)
    return dataclasses.asdict(spec)


def _text(key: str, value) -> str:
    if not isinstance(value, str):
        raise ParameterError(key, value, "must be a string (a file path)")
    return value


def _outline(key: str, value) -> tuple:
    """[pad] outline = [x0, y0, x1, y1, ...] [m]: finite numbers (the polygon checked by PadMesh)."""
    if not isinstance(value, list):
        raise ParameterError(key, value, "must be an array [x0, y0, x1, y1, ...] of polygon vertices [m]")
    number = Param("outline", 0.0)
    return tuple(number.coerce(f"{key}[{k}]", v) for k, v in enumerate(value))


def _friction(key: str, value) -> dict:
    if not isinstance(value, dict):
        raise ParameterError(key, value, "must be a table of friction-law parameters")
    number = Param("friction", 0.0)
    return {k: number.coerce(f"{key}.{k}", v) for k, v in value.items()}


@dataclass(frozen=True)
class DiscBrakeScenario:
    """A validated disc-brake scenario; :meth:`build` makes the :class:`DiscBrake`."""

    name: str
    description: str
    sections: dict
    base_dir: str = "."  # folder that relative modal-file paths start from

    def get(self, section: str):
        return self.sections[section]

    @property
    def piston_area(self) -> float:
        return math.pi * 0.25 * self.get("support").piston_diameter ** 2

    def clamp_force(self, pressure: float | None = None) -> float:
        """Clamp force [N] = pressure [Pa] x piston area."""
        p = self.get("load").pressure if pressure is None else pressure
        return float(p) * self.piston_area

    def build_disc(self) -> Disc:
        d = self.get("disc")
        plate = AnnularPlate(*(getattr(d, k) for k in PLATE_PARAMS.names))
        return Disc.from_plate(plate, d.max_frequency, d.damping_ratio)

    def build_pads(
        self,
        radial_elements: int | None = None,
        angular_elements: int | None = None,
        max_frequency: float | None = None,
        modulus_scale: float = 1.0,
    ) -> tuple[Pad, Pad]:
        """(outboard, inboard) FE pads; the mesh density, truncation and a factor on the friction
        material's Young's modulus may be given (studies)."""
        p = self.get("pad")
        if p.modal_file_outboard:
            return self._pads_from_files()
        geo = {k: getattr(p, k) for k in PAD_FE_PARAMS.names}
        if radial_elements is not None:
            geo["radial_elements"] = radial_elements
        if angular_elements is not None:
            geo["angular_elements"] = angular_elements
        mesh = PadMesh(**geo, outline=tuple(p.outline))
        fm, bp = Material(**p.friction_material), Material(**p.backplate_material)
        fm = Material(fm.youngs_modulus * modulus_scale, fm.density, fm.poisson_ratio)
        inboard, outboard = caliper_supports(dataclasses.asdict(self.get("support")))
        fmax = p.max_frequency if max_frequency is None else max_frequency
        out = Pad.from_fe(mesh, fm, bp, outboard, 1, p.n_modes, fmax, p.damping_ratio, name="outboard")
        inn = Pad.from_fe(mesh, fm, bp, inboard, -1, p.n_modes, fmax, p.damping_ratio, name="inboard")
        return out, inn

    def _pads_from_files(self) -> tuple[Pad, Pad]:
        """(outboard, inboard) from the supplier's UFF files (modes up to [pad] max_frequency), the
        points found from the geometry (Pad.from_modal_data_in_place), springs from [support]."""
        p, h = self.get("pad"), self.get("disc").thickness
        inboard, outboard = caliper_supports(dataclasses.asdict(self.get("support")))
        pads = []
        for key, face, sup, nm in (
            ("modal_file_outboard", 1, outboard, "outboard"),
            ("modal_file_inboard", -1, inboard, "inboard"),
        ):
            path = Path(getattr(p, key))
            data = read_uff(path if path.is_absolute() else Path(self.base_dir) / path)
            keep = data.frequencies_hz <= p.max_frequency
            if not keep.any():
                raise ParameterError("pad.max_frequency", p.max_frequency, f"keeps no mode of {path}")
            pads.append(Pad.from_modal_data_in_place(data.subset(keep), face, h, p.friction_thickness, sup, name=nm))
        return pads[0], pads[1]

    def build_contact(self) -> AreaContact:
        c = self.get("contact")
        law = make_friction_law(c.friction_law, **c.friction)
        vals = {k: getattr(c, k) for k in AREA_CONTACT_PARAMS.names}
        return AreaContact(friction=law, **vals)

    def build(self, pads=None, disc: Disc | None = None) -> DiscBrake:
        """The :class:`DiscBrake` of the file (``pads``, ``disc``: prebuilt ones, e.g. of a study)."""
        pads = self.build_pads() if pads is None else pads
        disc = self.build_disc() if disc is None else disc
        return DiscBrake(
            disc,
            pads,
            self.build_contact(),
            self.clamp_force(),
            ConstantSpeed(self.get("drive").speed_rpm),
            self.get("disc").tangential_coupling,
        )

    @property
    def speed(self) -> float:
        return self.get("drive").speed_rpm * RPM

    def axis(self, key: str, log: bool = False) -> np.ndarray:
        """An [analysis] axis [lo, hi, count] as values."""
        lo, hi, cnt = getattr(self.get("analysis"), key)
        if not (float(cnt).is_integer() and 1 <= cnt <= MAX_MAP_POINTS) or not 0 <= lo <= hi or (log and lo <= 0):
            raise ParameterError(
                f"analysis.{key}",
                (lo, hi, cnt),
                f"must be [lo, hi, count] with 0 {'<' if log else '<='} lo <= hi and an integer "
                f"count in [1, {MAX_MAP_POINTS}]",
            )
        return np.geomspace(lo, hi, int(cnt)) if log else np.linspace(lo, hi, int(cnt))


def parse_disc_brake_scenario(data: dict, base_dir: str = ".") -> DiscBrakeScenario:
    """Validate a parsed TOML document (module docstring).

    Parameters
    ----------
    data : dict
        The document.
    base_dir : str
        Folder that relative modal-file paths start from.

    Returns
    -------
    DiscBrakeScenario
    """
    allowed = set(_CLASSES) | {"name", "description"}
    for key in data:
        if key not in allowed:
            raise ParameterError(key, data[key], "unknown section or key; allowed: " + ", ".join(sorted(allowed)))
    nested = {
        "contact": {"friction": _friction},
        "pad": {
            "friction_material": _material,
            "backplate_material": _material,
            "outline": _outline,
            "modal_file_outboard": _text,
            "modal_file_inboard": _text,
        },
    }
    secs = {
        sec: parse_section(sec, cls, data.get(sec, {}), nested.get(sec), SECTIONS[sec]) for sec, cls in _CLASSES.items()
    }
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise ParameterError(key, data[key], "must be a string")
    sc = DiscBrakeScenario(data.get("name", "disc_brake"), data.get("description", ""), secs, base_dir)
    if bool(secs["pad"].modal_file_outboard) != bool(secs["pad"].modal_file_inboard):
        raise ParameterError(
            "pad.modal_file_inboard",
            secs["pad"].modal_file_inboard,
            "give both modal_file_outboard and modal_file_inboard, or neither (FE pads)",
        )
    sc.build_contact()  # friction-law parameters checked now
    for key in ("mu_range", "pressure_range"):
        sc.axis(key)
    sc.axis("stiffness_scales", log=True)
    sc.axis("pad_modulus_scales", log=True)
    d, p = secs["disc"], secs["pad"]
    if p.inner_radius < d.inner_radius or p.outer_radius > d.outer_radius:
        raise ParameterError(
            "pad.outer_radius",
            p.outer_radius,
            f"the pad [{p.inner_radius:g}, {p.outer_radius:g}] m must lie on the disc "
            f"[{d.inner_radius:g}, {d.outer_radius:g}] m",
        )
    return sc


def load_disc_brake_scenario(path) -> DiscBrakeScenario:
    """Read and validate a disc-brake scenario file.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    DiscBrakeScenario
    """
    return parse_disc_brake_scenario(read_toml(path), str(Path(path).parent))
