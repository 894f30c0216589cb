"""The ``[study]`` table of a scenario: schema, validation and display helpers.

Every bad key is a ParameterError naming ``study.key``, its value and what is allowed;
the schema is documented in ``scenarios/README.md``, section "[study]".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...analysis.affine import ALIASES, PARAMETERS
from ...components.contact import CONTACT_LOCATIONS
from ...errors import ParameterError
from ...reports.labels import DISPLAY, axis_label, display

__all__ = ["StudySpec", "AxisSpec", "parse_study", "DISPLAY", "STUDY_KEYS", "display", "axis_label"]

KINDS = ("map", "sweep")
#: allowed keys per kind
STUDY_KEYS = {
    "map": ("kind", "x", "x_range", "y", "y_range", "band_hz", "fixed", "x_slices", "y_slices", "slice_count"),
    "sweep": ("kind", "x", "x_range", "band_hz", "fixed", "locations"),
}
_ALL_KEYS = tuple(sorted(set(STUDY_KEYS["map"]) | set(STUDY_KEYS["sweep"])))
MAX_COUNT = {"map": 1001, "sweep": 20001}
DEFAULT_SLICE_COUNT = 201
MIN_SHARE = 0.05  # dominant components: shares >= 5 % (as cea)


# --------------------------------------------------------------------------------------
# specification
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class AxisSpec:
    """One swept parameter: ``count`` equally spaced values from ``start`` to ``stop``."""

    name: str  # canonical parameter name
    start: float
    stop: float
    count: int

    @property
    def values(self) -> np.ndarray:
        return np.linspace(self.start, self.stop, self.count)

    def as_dict(self) -> dict:
        return {
            "name": self.name,
            "start": self.start,
            "stop": self.stop,
            "count": self.count,
            "unit": PARAMETERS[self.name][0],
        }


@dataclass(frozen=True)
class StudySpec:
    """A validated ``[study]`` table. ``fixed``: sorted (parameter, value) pairs;
    ``locations``: empty = the scenario's contact location; ``x_slices`` / ``y_slices``
    (maps): values of x (y) at which a sweep along y (x) of ``slice_count`` points is run."""

    kind: str
    x: AxisSpec
    y: AxisSpec | None = None
    band_hz: tuple[float, float] | None = None
    fixed: tuple[tuple[str, float], ...] = ()
    locations: tuple[str, ...] = ()
    x_slices: tuple[float, ...] = ()
    y_slices: tuple[float, ...] = ()
    slice_count: int = DEFAULT_SLICE_COUNT

    @property
    def fixed_dict(self) -> dict:
        return dict(self.fixed)

    def as_dict(self) -> dict:
        out: dict[str, Any] = {"kind": self.kind, "x": self.x.as_dict()}
        if self.y is not None:
            out["y"] = self.y.as_dict()
        out["band_hz"] = None if self.band_hz is None else list(self.band_hz)
        out["fixed"] = self.fixed_dict
        if self.kind == "sweep":
            out["locations"] = list(self.locations)
        else:
            out.update(x_slices=list(self.x_slices), y_slices=list(self.y_slices), slice_count=self.slice_count)
        return out


def _allowed_names() -> str:
    return ", ".join(PARAMETERS) + " (or " + ", ".join(ALIASES) + ")"


def _number(key: str, value: Any, what: str = "must be a finite number") -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(key, value, what)
    v = float(value)
    if not math.isfinite(v):
        raise ParameterError(key, value, "must be finite (not nan or inf)")
    return v


def _param_name(key: str, value: Any) -> str:
    if not isinstance(value, str):
        raise ParameterError(key, value, "must be a parameter name: " + _allowed_names())
    name = ALIASES.get(value, value)
    if name not in PARAMETERS:
        raise ParameterError(key, value, "unknown parameter; allowed: " + _allowed_names())
    return name


def _bounds_text(name: str) -> str:
    unit, lo, hi = PARAMETERS[name]
    rng = f">= {lo:g}" if hi == math.inf else f"in [{lo:g}, {hi:g}]"
    return f"{rng} {unit}".rstrip(" -")


def _in_bounds(key: str, name: str, v: float, value: Any) -> float:
    _, lo, hi = PARAMETERS[name]
    if v < lo or v > hi:
        raise ParameterError(key, value, f"{name} must be {_bounds_text(name)}")
    return v


def _axis(table: dict, key: str, kind: str) -> AxisSpec:
    if key not in table:
        raise ParameterError(
            f"study.{key}", None, f"is required for kind = {kind!r}: a parameter name, " + _allowed_names()
        )
    name = _param_name(f"study.{key}", table[key])
    rkey = f"study.{key}_range"
    if rkey[6:] not in table:
        raise ParameterError(rkey, None, f"is required with study.{key}: [start, stop, count]")
    rng = table[rkey[6:]]
    if not isinstance(rng, list) or len(rng) != 3:
        raise ParameterError(rkey, rng, "must be an array [start, stop, count]")
    start = _number(rkey, rng[0], "start must be a finite number")
    stop = _number(rkey, rng[1], "stop must be a finite number")
    count = rng[2]
    if isinstance(count, bool) or not isinstance(count, int):
        raise ParameterError(rkey, rng, "count (third entry) must be an integer >= 2")
    if count < 2:
        raise ParameterError(rkey, rng, "count (third entry) must be >= 2")
    if count > MAX_COUNT[kind]:
        raise ParameterError(rkey, rng, f"count (third entry) must be <= {MAX_COUNT[kind]} for kind = {kind!r}")
    if not stop > start:
        raise ParameterError(rkey, rng, "must have start < stop (inverted or empty range)")
    _in_bounds(rkey, name, start, rng)
    _in_bounds(rkey, name, stop, rng)
    return AxisSpec(name, start, stop, count)


def _slices(table: dict, key: str, axis: AxisSpec) -> tuple[float, ...]:
    if key not in table:
        return ()
    raw = table[key]
    full = f"study.{key}"
    if not isinstance(raw, list):
        raise ParameterError(full, raw, f"must be an array of {axis.name} values")
    out = []
    for v in raw:
        x = _number(full, v, f"must hold finite numbers ({axis.name} values)")
        if x < axis.start or x > axis.stop:
            raise ParameterError(
                full, raw, f"values must lie in the range of {axis.name}, [{axis.start:g}, {axis.stop:g}]"
            )
        out.append(x)
    if len(set(out)) != len(out):
        raise ParameterError(full, raw, "values must be distinct")
    return tuple(out)


def _band(raw) -> tuple[float, float]:
    """``study.band_hz`` = [lo, hi] in Hz, 0 <= lo < hi."""
    if not isinstance(raw, list) or len(raw) != 2:
        raise ParameterError("study.band_hz", raw, "must be an array [lo, hi] in Hz, 0 <= lo < hi")
    lo = _number("study.band_hz", raw[0], "must hold two finite numbers [lo, hi] in Hz")
    hi = _number("study.band_hz", raw[1], "must hold two finite numbers [lo, hi] in Hz")
    if lo < 0 or not hi > lo:
        raise ParameterError("study.band_hz", raw, "must satisfy 0 <= lo < hi (inverted or empty band)")
    return (lo, hi)


def _fixed(raw, x: AxisSpec, y: AxisSpec | None) -> dict[str, float]:
    """``study.fixed``: {parameter (name or alias): value}, none of them swept."""
    if not isinstance(raw, dict):
        raise ParameterError("study.fixed", raw, "must be a table {parameter = value}; parameters: " + _allowed_names())
    fixed: dict[str, float] = {}
    for k, v in raw.items():
        full = f"study.fixed.{k}"
        if k == "location":
            raise ParameterError(
                full,
                v,
                "the contact location is not a fixed value: set [contact].location, or study.locations for a sweep",
            )
        name = _param_name(full, k)
        if name in (x.name, None if y is None else y.name):
            raise ParameterError(
                full, v, f"{name} is swept (study.{'x' if name == x.name else 'y'}); it cannot also be fixed"
            )
        if name in fixed:
            raise ParameterError(full, v, f"{name} is given twice (name and alias)")
        fixed[name] = _in_bounds(full, name, _number(full, v), v)
    return fixed


def _locations(raw) -> tuple[str, ...]:
    """``study.locations``: distinct contact locations."""
    if not isinstance(raw, list) or not raw:
        raise ParameterError(
            "study.locations", raw, "must be a non-empty array of " + " / ".join(map(repr, CONTACT_LOCATIONS))
        )
    for v in raw:
        if v not in CONTACT_LOCATIONS:
            raise ParameterError(
                "study.locations", raw, "entries must be one of " + ", ".join(map(repr, CONTACT_LOCATIONS))
            )
    if len(set(raw)) != len(raw):
        raise ParameterError("study.locations", raw, "entries must be distinct")
    return tuple(raw)


def parse_study(table: Any) -> StudySpec:
    """Validate a ``[study]`` table (a dict from TOML) into a :class:`StudySpec`.

    Refused, by name (``study.key``): a missing or unknown kind, unknown keys (or keys of
    the other kind), unknown parameter names, ranges that are not [start, stop, count]
    with start < stop, integer count in [2, max], values outside a parameter's allowed
    range, nan / inf anywhere, a band that is not 0 <= lo < hi, fixed values for a swept
    parameter, slices outside the axis range, unknown or repeated locations.

    Parameters
    ----------
    table : dict
        The ``[study]`` table.

    Returns
    -------
    StudySpec

    Raises
    ------
    ParameterError
        Any of the faults listed above, naming the key.
    """
    if not isinstance(table, dict) or not table:
        raise ParameterError(
            "study",
            table if isinstance(table, dict) else repr(table),
            "the scenario needs a [study] table with at least kind, x and x_range",
        )
    kind = table.get("kind")
    if kind not in KINDS:
        raise ParameterError("study.kind", kind, "must be one of " + ", ".join(map(repr, KINDS)))
    for key, value in table.items():
        if key not in STUDY_KEYS[kind]:
            if key in _ALL_KEYS:
                other = "map" if kind == "sweep" else "sweep"
                raise ParameterError(
                    f"study.{key}",
                    value,
                    f"applies only to kind = {other!r}; allowed for kind = {kind!r}: " + ", ".join(STUDY_KEYS[kind]),
                )
            raise ParameterError(
                f"study.{key}", value, f"unknown key; allowed for kind = {kind!r}: " + ", ".join(STUDY_KEYS[kind])
            )
    x = _axis(table, "x", kind)
    y = None
    if kind == "map":
        y = _axis(table, "y", kind)
        if y.name == x.name:
            raise ParameterError("study.y", table["y"], f"must differ from study.x ({x.name})")
        if x.count * y.count > 250_000:
            raise ParameterError(
                "study.y_range", table["y_range"], f"the map would have {x.count * y.count} points; at most 250000"
            )
    band = _band(table["band_hz"]) if "band_hz" in table else None
    fixed = _fixed(table["fixed"], x, y) if "fixed" in table else {}
    locations = _locations(table["locations"]) if "locations" in table else ()
    slice_count = DEFAULT_SLICE_COUNT
    if "slice_count" in table:
        sc = table["slice_count"]
        if isinstance(sc, bool) or not isinstance(sc, int) or not 2 <= sc <= MAX_COUNT["sweep"]:
            raise ParameterError("study.slice_count", sc, f"must be an integer in [2, {MAX_COUNT['sweep']}]")
        slice_count = sc
    x_slices = _slices(table, "x_slices", x) if kind == "map" else ()
    y_slices = _slices(table, "y_slices", y) if kind == "map" else ()
    return StudySpec(kind, x, y, band, tuple(sorted(fixed.items())), locations, x_slices, y_slices, slice_count)


# --------------------------------------------------------------------------------------
# computation helpers
# --------------------------------------------------------------------------------------
