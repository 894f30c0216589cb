"""The ``[[axis]]`` tables of a sweep file (format: :mod:`.spec`): one swept scenario key with
grid values (``range = [start, stop, count]`` or ``values = [...]``) or, for the random and
Saltelli designs, a distribution with its two parameters (normal: mean, std; uniform: low,
high; lognormal: median, sigma, the standard deviation of ln x), sampled by its inverse CDF.
"""

from __future__ import annotations

import itertools
import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...errors import ParameterError
from .keys import VIRTUAL_KEYS

__all__ = ["Axis", "DISTRIBUTIONS"]

DISTRIBUTIONS = {"normal": ("mean", "std"), "uniform": ("low", "high"), "lognormal": ("median", "sigma")}
_KEY = re.compile(r"^[a-z_]+(\[\d+\])?(\.[a-z_][a-z0-9_]*)+$")


@dataclass(frozen=True)
class Axis:
    """One swept key: grid ``values``, or a ``distribution`` with its two ``params``."""

    key: str
    values: tuple = ()
    distribution: str = ""
    params: tuple[float, float] = (0.0, 0.0)

    @property
    def is_grid(self) -> bool:
        return not self.distribution

    @property
    def numeric(self) -> bool:
        return not self.is_grid or all(isinstance(v, (int, float)) for v in self.values)

    def central(self):
        """The value at which the key is checked on the base scenario."""
        if self.is_grid:
            return self.values[0]
        a, b = self.params
        return {"normal": a, "uniform": 0.5 * (a + b), "lognormal": a}[self.distribution]

    def from_unit(self, u: np.ndarray) -> np.ndarray:
        """Inverse CDF: samples of the distribution from uniforms u in (0, 1)."""
        from scipy import stats

        a, b = self.params
        if self.distribution == "normal":
            return a + b * stats.norm.ppf(u)
        if self.distribution == "uniform":
            return a + (b - a) * u
        return a * np.exp(b * stats.norm.ppf(u))

    def as_dict(self) -> dict:
        if self.is_grid:
            return {"key": self.key, "values": list(self.values)}
        names = DISTRIBUTIONS[self.distribution]
        return {"key": self.key, "distribution": self.distribution, names[0]: self.params[0], names[1]: self.params[1]}


def _number(key: str, value, what: str = "must be a finite number") -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(key, value, what)
    return float(value)


def _int(key: str, value, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise ParameterError(key, value, f"must be an integer in [{lo}, {hi}]")
    return value


def _grid_values(key: str, table: dict) -> tuple:
    if "values" in table:
        vals = table["values"]
        if not isinstance(vals, list) or not vals:
            raise ParameterError(f"{key}.values", vals, "must be a non-empty array of numbers or strings")
        if all(isinstance(v, str) for v in vals):
            return tuple(vals)
        return tuple(
            v if isinstance(v, int) else _number(f"{key}.values", v, "must hold finite numbers (or only strings)")
            for v in vals
        )
    rng = table["range"]
    if not isinstance(rng, list) or len(rng) != 3:
        raise ParameterError(f"{key}.range", rng, "must be an array [start, stop, count]")
    a = _number(f"{key}.range", rng[0], "start must be a finite number")
    b = _number(f"{key}.range", rng[1], "stop must be a finite number")
    n = rng[2]
    if isinstance(n, bool) or not isinstance(n, int) or n < 2:
        raise ParameterError(f"{key}.range", rng, "count (third entry) must be an integer >= 2")
    if not b > a:
        raise ParameterError(f"{key}.range", rng, "must have start < stop")
    return tuple(float(v) for v in np.linspace(a, b, n))


def _axis(i: int, table: Any, design: str) -> Axis:
    name = f"axis[{i}]"
    if not isinstance(table, dict):
        raise ParameterError(name, table, "must be a table [[axis]] with key and a range, values or distribution")
    grid_keys = {"key", "range", "values"}
    rand_keys = {"key", "distribution", *itertools.chain(*DISTRIBUTIONS.values())}
    allowed = grid_keys if design == "grid" else rand_keys
    for k, v in table.items():
        if k not in allowed:
            raise ParameterError(
                f"{name}.{k}", v, f"unknown key for design = {design!r}; allowed: " + ", ".join(sorted(allowed))
            )
    key = table.get("key")
    if not isinstance(key, str) or not _KEY.match(key):
        raise ParameterError(
            f"{name}.key",
            key,
            "must be a dotted scenario key, e.g. 'load.static_load', "
            "'contact.friction.dynamic_coefficient', 'disc.mistuning[0].angle_deg'",
        )
    if key.startswith("modal.") and key not in VIRTUAL_KEYS:
        raise ParameterError(f"{name}.key", key, "modal keys: " + ", ".join(VIRTUAL_KEYS[1:]))
    if design == "grid":
        if ("range" in table) == ("values" in table):
            raise ParameterError(
                name, key, "a grid axis needs exactly one of range = [start, stop, count] or values = [...]"
            )
        return Axis(key, _grid_values(name, table))
    dist = table.get("distribution")
    if dist not in DISTRIBUTIONS:
        raise ParameterError(f"{name}.distribution", dist, "must be one of " + ", ".join(map(repr, DISTRIBUTIONS)))
    p = DISTRIBUTIONS[dist]
    for k in table:
        if k not in ("key", "distribution") + p:
            raise ParameterError(f"{name}.{k}", table[k], f"not a parameter of {dist!r}; it takes " + ", ".join(p))
    vals = []
    for k in p:
        if k not in table:
            raise ParameterError(f"{name}.{k}", None, f"is required for distribution = {dist!r} (" + ", ".join(p) + ")")
        vals.append(_number(f"{name}.{k}", table[k]))
    a, b = vals
    if dist == "uniform" and not b > a:
        raise ParameterError(f"{name}.high", b, f"must be > low ({a:g})")
    if dist in ("normal", "lognormal") and not b > 0:
        raise ParameterError(f"{name}.{p[1]}", b, "must be > 0")
    if dist == "lognormal" and not a > 0:
        raise ParameterError(f"{name}.median", a, "must be > 0")
    return Axis(key, (), dist, (a, b))
