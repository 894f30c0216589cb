"""Scenario files (TOML): parsed and validated strictly, from the parameter tables.

Every section maps onto a frozen dataclass (:mod:`brakesqueal.scenario.spec`); unknown
sections or keys, wrong types (a bool is not a number), NaN / inf and out-of-range values
are refused with a :class:`~brakesqueal.errors.ParameterError` naming ``section.key``, the
value and what is allowed: types and ranges come from each key's
:class:`~brakesqueal.schema.Param` (:data:`~brakesqueal.scenario.spec.SECTIONS`), the
cross-checks that need several keys are done here. Schema: ``scenarios/README.md``.
"""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path
from typing import Any

from ..components.contact import ContactLine
from ..components.disc import MISTUNING_PARAMS
from ..errors import ParameterError
from ..fe.geometry import PinModel
from ..modal.plate import AnnularPlate
from ..schema import Param, ParamTable
from .ranges import check_scenario_ranges
from .spec import _SPECS, SECTIONS, MistuningSpec, Scenario

__all__ = ["read_toml", "load_scenario", "parse_scenario", "check_value", "parse_section"]

_TOP = ParamTable(
    "",
    (
        Param("name", "scenario", kind="str", doc="Name of the scenario"),
        Param("description", "", kind="str", doc="What it computes"),
    ),
)
# a [[disc.mistuning]] item: finite numbers here, the ranges checked by MistuningMass (MISTUNING_PARAMS) at build
_MISTUNING = ParamTable(
    "disc.mistuning",
    (
        Param("mass", None, MISTUNING_PARAMS["mass"].unit),
        Param("radius", None, MISTUNING_PARAMS["radius"].unit),
        Param("angle_deg", MistuningSpec.angle_deg, "deg"),
    ),
)
_KINDS = {bool: "bool", int: "int", float: "real", str: "str", tuple: "array", list: "array"}


def check_value(key: str, value: Any, default: Any) -> Any:
    """``value`` of key ``key`` coerced to the type of ``default`` (a study's own keys).

    Parameters
    ----------
    key : str
        The key, named in the error.
    value : any
        The TOML value.
    default : any
        The key's default, which gives its type.

    Returns
    -------
    any
        The value (an int as float where the default is a float, a list as tuple).
    """
    kind = _KINDS.get(type(default))
    if kind is None:
        return value
    return Param(key, default, kind=kind).coerce(key, value)


def parse_section(name: str, cls, table: Any, nested: dict | None = None, params: ParamTable | None = None):
    """The dataclass ``cls`` from TOML table ``table`` of section ``name``: unknown keys refused,
    every value coerced to its key's type; with ``params`` (the section's parameter table)
    also each real's, integer's and choice's range checked.

    Parameters
    ----------
    name : str
        Section name (prefix of the keys in errors).
    cls : type
        Frozen dataclass with one field per key.
    table : any
        The parsed TOML table.
    nested : dict, optional
        key -> parser ``f(full_key, value)`` for keys holding tables.
    params : ParamTable, optional
        Types and ranges; default: the types of ``cls``'s defaults.

    Returns
    -------
    object
        ``cls(**values)``.

    Raises
    ------
    ParameterError
        Not a table, an unknown key or a bad value.
    """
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
        if params is not None and key in params:
            p = params[key]
            kwargs[key] = p.coerce(full, value)
            if p.kind in ("real", "int", "choice"):  # arrays: checked by their components
                kwargs[key] = p.check(kwargs[key], full)
            continue
        f = fields[key]
        if f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        else:  # required field: the annotation gives the type
            default = {"float": 0.0, "int": 0, "str": "", "bool": False}[str(f.type)]
        kwargs[key] = check_value(full, value, default)
    return cls(**kwargs)


def _mistuning(key: str, value: Any) -> tuple:
    if not isinstance(value, list):
        raise ParameterError(key, value, "must be an array of tables [[disc.mistuning]]")
    out = []
    for i, item in enumerate(value):
        if not (isinstance(item, dict) and {"mass", "radius"} <= set(item)):
            raise ParameterError(f"{key}[{i}]", item, "needs mass [kg] and radius [m] (angle_deg optional)")
        out.append(parse_section(f"{key}[{i}]", MistuningSpec, item, params=_MISTUNING))
    return tuple(out)


def _friction_table(key: str, value: Any) -> dict:
    if not isinstance(value, dict):
        raise ParameterError(key, value, "must be a table of friction-law parameters")
    number = Param("friction", 0.0)
    for k, v in value.items():
        try:
            number.coerce(f"{key}.{k}", v)
        except ParameterError:
            raise ParameterError(f"{key}.{k}", v, "must be a finite number") from None
    return {k: float(v) for k, v in value.items()}


def parse_scenario(data: dict, base_dir: str = ".") -> Scenario:
    """Validate a parsed TOML document and build a :class:`~brakesqueal.scenario.spec.Scenario`.

    Parameters
    ----------
    data : dict
        The TOML document (``tomllib.load``) or an equivalent dict.
    base_dir : str
        Folder that relative modal-file paths start from.

    Returns
    -------
    Scenario
        The validated scenario.

    Raises
    ------
    ParameterError
        An unknown section or key, a section that is not a table, or a bad value.
    """
    allowed = set(_SPECS) | {"name", "description", "study", "frf", "updating"}
    for key in data:
        if key not in allowed:
            raise ParameterError(key, data[key], "unknown section or key; allowed: " + ", ".join(sorted(allowed)))
    kwargs: dict[str, Any] = {"present": tuple(k for k in _SPECS if k in data), "base_dir": base_dir}
    for key in ("name", "description"):
        if key in data:
            kwargs[key] = _TOP[key].coerce(key, data[key])
    for raw in ("study", "frf", "updating"):  # validated by their own studies
        if raw in data:
            if not isinstance(data[raw], dict):
                raise ParameterError(raw, data[raw], "must be a table")
            kwargs[raw] = dict(data[raw])
    nested = {"disc": {"mistuning": _mistuning}, "contact": {"friction": _friction_table}}
    for sec, cls in _SPECS.items():
        if sec in data:
            kwargs[sec] = parse_section(sec, cls, data[sec], nested.get(sec), SECTIONS[sec])
    sc = Scenario(**kwargs)
    _validate(sc)
    return sc


def _validate(sc: Scenario) -> None:
    """Cross-checks that need more than one key, done before anything is built."""
    for body, spec in (("disc", sc.disc), ("pin", sc.pin)):
        if spec.model == "fe" and spec.modal_file:
            raise ParameterError(
                f"{body}.modal_file",
                spec.modal_file,
                f"must be empty with {body}.model = 'fe' (the FE model is computed, not read)",
            )
    if sc.pin.model == "fe":
        PinModel(sc.pin.length, sc.pin.width, sc.pin.depth, sc.pin.chuck_length)
    for key in ("frequencies_y", "frequencies_z", "damping_y", "damping_z"):
        v = getattr(sc.pin, key)
        if len(v) != 2 or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            raise ParameterError(f"pin.{key}", list(v), "must be an array of two numbers")
    check_scenario_ranges(sc)
    sc.build_friction()
    sc.simulation_options(progress=False)
    sc.build_drive()
    if sc.is_rotor_stator:
        sc.build_subsystem()
        return
    if not sc.disc.modal_file:  # the contact line must lie on the plate (file discs: checked at build)
        AnnularPlate(
            sc.disc.outer_radius,
            sc.disc.inner_radius,
            sc.disc.thickness,
            sc.disc.youngs_modulus,
            sc.disc.density,
            sc.disc.poisson_ratio,
        )
        ContactLine(sc.contact.nodes, radius=sc.contact.radius).node_radii(
            sc.pin.depth, sc.disc.inner_radius, sc.disc.outer_radius
        )


def read_toml(path: str | Path) -> dict:
    """The parsed TOML document of a scenario file (a missing file or broken TOML refused).

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    dict
        The document.

    Raises
    ------
    ParameterError
        No such file, or not valid TOML.
    """
    path = Path(path)
    if not path.is_file():
        raise ParameterError("scenario", str(path), "must be an existing TOML file")
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("scenario", str(path), f"is not valid TOML ({exc})") from None


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario TOML file.

    Parameters
    ----------
    path : str or Path
        The scenario file.

    Returns
    -------
    Scenario
        The validated scenario (relative paths start at the file's folder).
    """
    return parse_scenario(read_toml(path), str(Path(path).parent))
