"""One declarative parameter schema: each parameter's facts stated once.

A :class:`Param` holds the name, kind (real, int, bool, choice, str, array), unit, default,
bounds (each end open or closed), a one-line doc and the source of its bound; a
:class:`ParamTable` is the set of parameters of one component, declared beside the
component that uses them (``AnnularPlate``'s in ``modal/plate.py``, ``ContactLine``'s in
``components/contact.py``, ...). Everything else is derived from the tables:

* the component's validation (:meth:`ParamTable.check`), with the one-line
  :class:`~brakesqueal.errors.ParameterError` naming key, value and allowed range;
* the scenario files' type checks (:meth:`Param.coerce`: a bool is not a number, NaN and
  inf are refused) and ranges (``brakesqueal.scenario``);
* the FMUs' ``unit`` / ``min`` / ``max`` / ``start`` (:meth:`Param.fmi_bounds`);
* the parameter tables of ``scenarios/README.md`` (:func:`markdown_table`).
"""
from __future__ import annotations

import math
import sys
from dataclasses import dataclass, replace
from typing import Any, Iterator

from .errors import (
    DENSITY_RANGE,
    LENGTH_RANGE,
    YOUNGS_MODULUS_RANGE,
    ParameterError,
    check_choice,
    check_count,
    check_nonnegative,
    check_positive,
    check_range,
)

__all__ = ["Param", "ParamTable", "KINDS", "markdown_table", "length", "youngs_modulus", "density", "poisson_ratio",
           "max_frequency"]

KINDS = ("real", "int", "bool", "choice", "str", "array")


@dataclass(frozen=True)
class Param:
    """One parameter.

    ``lo`` / ``hi`` bound a real, an int or every element of an array (``lo_open`` /
    ``hi_open``: that end excluded); ``sign`` ('positive' or 'nonnegative') states the sign
    rule the component checks first, with its own message ("must be > 0 m"), before the
    range; ``choices`` are the labels of a choice; ``length`` the fixed size of an array
    (None: any); ``source`` says where the bound comes from.
    """

    name: str
    default: Any
    unit: str = "-"
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False
    hi_open: bool = False
    kind: str = "real"
    doc: str = ""
    source: str = ""
    sign: str = ""
    choices: tuple = ()
    length: int | None = None

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"Param {self.name}: kind {self.kind!r} is not one of {KINDS}")
        if self.sign not in ("", "positive", "nonnegative"):
            raise ValueError(f"Param {self.name}: sign {self.sign!r}")

    @property
    def _unit_text(self) -> str:
        return "" if self.unit in ("-", "1") else self.unit

    @property
    def bounded(self) -> bool:
        return math.isfinite(self.lo) or math.isfinite(self.hi)

    def check(self, value: Any, key: str | None = None) -> Any:
        """``value`` validated (a real as float) or :class:`ParameterError` naming ``key``.

        Parameters
        ----------
        value : any
            The value to check.
        key : str, optional
            The name in the error (default: :attr:`name`).

        Returns
        -------
        any
            The value (reals as float, arrays as tuple).
        """
        key = key or self.name
        if self.kind == "real":
            return self._check_real(key, value)
        if self.kind == "int":
            return check_count(key, value, int(self.lo), int(self.hi))
        if self.kind == "bool":
            if not isinstance(value, bool):
                raise ParameterError(key, value, "must be true or false")
            return value
        if self.kind == "choice":
            return check_choice(key, value, tuple(self.choices))
        if self.kind == "str":
            if not isinstance(value, str):
                raise ParameterError(key, value, "must be a string")
            return value
        values = tuple(value)
        if self.length is not None and len(values) != self.length:
            raise ParameterError(key, value, f"needs {self.length} values")
        return tuple(self._check_real(f"{key}[{k}]", v) for k, v in enumerate(values))

    def _check_real(self, key: str, value: Any) -> float:
        if self.sign == "positive":
            x = check_positive(key, value, self._unit_text)
        elif self.sign == "nonnegative":
            x = check_nonnegative(key, value, self._unit_text)
        else:
            x = None
        if self.bounded or x is None:
            x = check_range(key, value, self.lo, self.hi, lo_open=self.lo_open, hi_open=self.hi_open,
                            unit=self._unit_text)
        return x

    def coerce(self, key: str, value: Any) -> Any:
        """The TOML value ``value`` of scenario key ``key`` as this parameter's type (range not
        checked): a bool is not a number, an int not a bool, NaN and inf are refused."""
        if self.kind == "bool":
            if not isinstance(value, bool):
                raise ParameterError(key, value, "must be true or false")
            return value
        if self.kind == "int":
            if isinstance(value, bool) or not isinstance(value, int):
                raise ParameterError(key, value, "must be an integer")
            return value
        if self.kind == "real":
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(key, value, "must be a number")
            if not math.isfinite(value):
                raise ParameterError(key, value, "must be a finite number (not nan or inf)")
            return float(value)
        if self.kind in ("str", "choice"):
            if not isinstance(value, str):
                raise ParameterError(key, value, "must be a string")
            return value
        if not isinstance(value, list):
            raise ParameterError(key, value, "must be an array")
        for v in value:
            if isinstance(v, float) and not math.isfinite(v):
                raise ParameterError(key, value, "must hold finite numbers (not nan or inf)")
        return tuple(value)

    def fmi_bounds(self) -> tuple:
        """(min, max) of the FMU variable (None: unbounded): an open end moves to the next
        double inside (the next integer for an int; above 0: the smallest normal double,
        which :func:`~brakesqueal.errors.check_positive` also requires); a choice is coded
        1..n."""
        if self.kind == "choice":
            return 1, len(self.choices)
        if self.kind not in ("real", "int", "array"):
            return None, None
        lo, hi = self.lo, self.hi
        if self.sign == "positive" and not lo > 0.0:
            lo, lo_open = 0.0, True
        elif self.sign == "nonnegative" and not lo >= 0.0:
            lo, lo_open = 0.0, False
        else:
            lo_open = self.lo_open
        lo = lo if math.isfinite(lo) else None
        hi = hi if math.isfinite(hi) else None
        integer = self.kind == "int"
        if lo is not None:
            lo = (math.floor(lo) + 1 if lo_open else math.ceil(lo)) if integer else (_above(lo) if lo_open else lo)
        if hi is not None:
            hi = (math.ceil(hi) - 1 if self.hi_open else math.floor(hi)) if integer else \
                (math.nextafter(hi, -math.inf) if self.hi_open else hi)
        return lo, hi

    def range_text(self) -> str:
        """The allowed values in words, as the tables of ``scenarios/README.md`` print them."""
        if self.kind == "choice":
            return ", ".join(f"`{c}`" for c in self.choices)
        if self.kind in ("bool", "str"):
            return {"bool": "true / false", "str": "text"}[self.kind]
        if self.kind == "array" and not self.bounded and not self.sign:
            return "array"
        lo, hi, lo_open = self.lo, self.hi, self.lo_open
        if self.sign == "positive" and not lo > 0.0:
            lo, lo_open = 0.0, True
        elif self.sign == "nonnegative" and not lo >= 0.0:
            lo, lo_open = 0.0, False
        if not math.isfinite(lo) and not math.isfinite(hi):
            return "any finite"
        left = "(" if lo_open or not math.isfinite(lo) else "["
        right = ")" if self.hi_open or not math.isfinite(hi) else "]"
        return f"{left}{_g(lo)}, {_g(hi)}{right}"


def _g(x: float) -> str:
    return "-inf" if x == -math.inf else "inf" if x == math.inf else f"{x:g}"


def _above(x: float) -> float:
    """The smallest double > x that XML readers parse without underflow: next to 0 that is
    the smallest normal double (2.2e-308; the subnormal 5e-324 makes strtod set ERANGE)."""
    return sys.float_info.min if x == 0.0 else math.nextafter(x, math.inf)


@dataclass(frozen=True)
class ParamTable:
    """The parameters of one component; ``section`` prefixes the names in errors
    ('disc' -> 'disc.thickness')."""

    section: str
    params: tuple

    def __post_init__(self):
        names = [p.name for p in self.params]
        if len(set(names)) != len(names):
            raise ValueError(f"ParamTable {self.section}: duplicate names")

    def __iter__(self) -> Iterator[Param]:
        return iter(self.params)

    def __contains__(self, name: str) -> bool:
        return any(p.name == name for p in self.params)

    def __getitem__(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(f"{self.section}.{name}")

    @property
    def names(self) -> tuple:
        return tuple(p.name for p in self.params)

    def default(self, name: str) -> Any:
        """The default of parameter ``name``."""
        return self[name].default

    def defaults(self) -> dict:
        """name -> default of every parameter."""
        return {p.name: p.default for p in self.params}

    def key(self, name: str) -> str:
        return f"{self.section}.{name}" if self.section else name

    def check(self, name: str, value: Any) -> Any:
        """``value`` of parameter ``name`` validated (:meth:`Param.check`), errors naming
        ``section.name``.

        Parameters
        ----------
        name : str
            Parameter name in this table.
        value : any
            The value.

        Returns
        -------
        any
            The validated value.
        """
        return self[name].check(value, self.key(name))

    def check_fields(self, obj: Any, names: tuple | None = None) -> None:
        """Validate the attributes ``names`` (default: all the table's) of ``obj``."""
        for name in names or self.names:
            self.check(name, getattr(obj, name))

    def select(self, *names: str, section: str | None = None) -> "ParamTable":
        """A table of some of these parameters (another ``section`` if given)."""
        return ParamTable(self.section if section is None else section, tuple(self[n] for n in names))

    def with_defaults(self, **defaults: Any) -> "ParamTable":
        """The same table with other defaults."""
        return ParamTable(self.section, tuple(replace(p, default=defaults[p.name]) if p.name in defaults else p
                                              for p in self.params))

    def __add__(self, other: "ParamTable") -> "ParamTable":
        return ParamTable(self.section, self.params + other.params)


# the parameters a plate and a beam share, with the stated ranges of brakesqueal.errors
def length(name: str, default: float, doc: str) -> Param:
    """A body dimension [m]: > 0 and in ``errors.LENGTH_RANGE``.

    Parameters
    ----------
    name : str
        The parameter's key.
    default : float
        Default value [m].
    doc : str
        One-line description.

    Returns
    -------
    Param
    """
    return Param(name, default, "m", *LENGTH_RANGE, doc=doc, sign="positive",
                 source="errors.LENGTH_RANGE (double range of E h^3, 1 / le^3)")


def youngs_modulus(default: float, doc: str = "Young's modulus E") -> Param:
    """Young's modulus [Pa] in ``errors.YOUNGS_MODULUS_RANGE``.

    Parameters
    ----------
    default : float
        Default value [Pa].
    doc : str
        One-line description.

    Returns
    -------
    Param
    """
    return Param("youngs_modulus", default, "Pa", *YOUNGS_MODULUS_RANGE, doc=doc, sign="positive",
                 source="errors.YOUNGS_MODULUS_RANGE (rubber to diamond)")


def density(default: float, doc: str = "Density rho") -> Param:
    """Density [kg/m^3] in ``errors.DENSITY_RANGE``.

    Parameters
    ----------
    default : float
        Default value [kg/m^3].
    doc : str
        One-line description.

    Returns
    -------
    Param
    """
    return Param("density", default, "kg/m^3", *DENSITY_RANGE, doc=doc, sign="positive",
                 source="errors.DENSITY_RANGE (aerogel to osmium)")


def poisson_ratio(default: float, doc: str = "Poisson's ratio nu") -> Param:
    """Poisson's ratio in (-1, 0.5): the range of an isotropic solid.

    Parameters
    ----------
    default : float
        Default value [-].
    doc : str
        One-line description.

    Returns
    -------
    Param
    """
    return Param("poisson_ratio", default, "-", -1.0, 0.5, True, True, doc=doc,
                 source="isotropic elasticity: positive definite strain energy")


def max_frequency(default: float, hi: float, doc: str = "Modes up to this natural frequency are kept") -> Param:
    """The highest natural frequency kept [Hz], in (0, hi].

    Parameters
    ----------
    default : float
        Default value [Hz].
    hi : float
        Upper bound [Hz] (the module's scope guard, e.g. 1e9).
    doc : str
        One-line description.

    Returns
    -------
    Param
    """
    return Param("max_frequency", default, "Hz", 0.0, hi, lo_open=True, doc=doc, sign="positive",
                 source="scope guard: (2 pi f)^2 inside double range")


def _default_text(p: Param) -> str:
    d = p.default
    if isinstance(d, dict):
        return "law defaults"
    if d is None:
        return "required"
    if p.kind == "bool":
        return "true" if d else "false"
    if p.kind in ("str", "choice"):
        return f"`\"{d}\"`" if d else "`\"\"`"
    if p.kind == "array":
        return "[" + ", ".join(f"{v:g}" for v in d) + "]" if all(isinstance(v, (int, float)) for v in d) else "[]"
    return f"{d:g}"


def markdown_table(table: ParamTable) -> str:
    """The Markdown table of ``table`` (key, unit, default, allowed values, meaning), as
    ``scenarios/README.md`` holds it (``tools/scenario_tables.py`` writes it).

    Parameters
    ----------
    table : ParamTable
        The parameters.

    Returns
    -------
    str
        Markdown lines ending in a newline.
    """
    rows = ["| key | default | unit | allowed | meaning |", "|---|---|---|---|---|"]
    for p in table:
        allowed = "table" if isinstance(p.default, dict) else p.range_text()
        rows.append(f"| `{p.name}` | {_default_text(p)} | {p.unit} | {allowed} | {p.doc.replace('|', '/')} |")
    return "\n".join(rows) + "\n"
