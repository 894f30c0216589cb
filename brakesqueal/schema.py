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

from dataclasses import dataclass, replace
from typing import Any, Iterator

from .errors import DENSITY_RANGE, LENGTH_RANGE, YOUNGS_MODULUS_RANGE
from .schema_param import KINDS, Param

__all__ = [
    "Param",
    "ParamTable",
    "KINDS",
    "markdown_table",
    "length",
    "youngs_modulus",
    "density",
    "poisson_ratio",
    "max_frequency",
]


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
        return ParamTable(
            self.section, tuple(replace(p, default=defaults[p.name]) if p.name in defaults else p for p in self.params)
        )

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
    return Param(
        name,
        default,
        "m",
        *LENGTH_RANGE,
        doc=doc,
        sign="positive",
        source="errors.LENGTH_RANGE (double range of E h^3, 1 / le^3)",
    )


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
    return Param(
        "youngs_modulus",
        default,
        "Pa",
        *YOUNGS_MODULUS_RANGE,
        doc=doc,
        sign="positive",
        source="errors.YOUNGS_MODULUS_RANGE (rubber to diamond)",
    )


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
    return Param(
        "density",
        default,
        "kg/m^3",
        *DENSITY_RANGE,
        doc=doc,
        sign="positive",
        source="errors.DENSITY_RANGE (aerogel to osmium)",
    )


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
    return Param(
        "poisson_ratio",
        default,
        "-",
        -1.0,
        0.5,
        True,
        True,
        doc=doc,
        source="isotropic elasticity: positive definite strain energy",
    )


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
    return Param(
        "max_frequency",
        default,
        "Hz",
        0.0,
        hi,
        lo_open=True,
        doc=doc,
        sign="positive",
        source="scope guard: (2 pi f)^2 inside double range",
    )


def _default_text(p: Param) -> str:
    d = p.default
    if isinstance(d, dict):
        return "law defaults"
    if d is None:
        return "required"
    if p.kind == "bool":
        return "true" if d else "false"
    if p.kind in ("str", "choice"):
        return f'`"{d}"`' if d else '`""`'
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
