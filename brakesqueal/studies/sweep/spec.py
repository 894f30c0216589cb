"""Sweep files (TOML): a base scenario, axes over any scenario key, a design and a per-point analysis.

A sweep file is strict like a scenario file (every bad key is a one-line
:class:`~brakesqueal.errors.ParameterError` naming it, its value and what is allowed)::

    name = "sweep_..."                  # optional
    description = "..."                 # optional
    base = "fig5_5_tuned.toml"          # the base scenario, relative to this file
    analysis = "cea"                    # or "nonlinear", or "limit_cycle" (harmonic balance)
    design = "grid"                     # "grid" (Cartesian product), "random" or "saltelli"
    samples = 200                       # random: points; saltelli: base samples N (N (d + 2) points)
    seed = 1                            # random / saltelli
    band_hz = [2000.0, 3500.0]          # squeal band (default: all frequencies > 0)
    chunk_size = 8                      # points per Dask task (default: 8 cea, 1 nonlinear)
    [set.simulation]                    # optional: scenario keys overriding the base (deep merge)
    stop_time = 0.1
    [cea]                               # optional: rotation = true (disc rotation terms at the drive speed),
                                        # min_growth_rate = 0.0 (1/s: a mode squeals above it)
    [nonlinear]                         # optional: squeal_threshold = 1e-3 (m/s RMS: squeal_present's level)
    [limit_cycle]                       # optional: squeal_threshold as [nonlinear]; harmonics = 8 and
                                        # max_harmonics = 16 (the convergence check's levels)
    [[axis]]
    key = "disc.mistuning[0].angle_deg" # any scenario key, dotted (module docstring of points)
    range = [0.0, 360.0, 73]            # grid: range = [start, stop, count] or values = [...]
    # random / saltelli: distribution = "normal" (mean, std), "uniform" (low, high),
    # "lognormal" (median, sigma: the standard deviation of ln x)

Keys beyond the scenario's own (:data:`VIRTUAL_KEYS`): ``disc.mistuning.rotation_deg`` turns
every mistuning mass by the angle (the frozen rotation angle of thesis Sec. 5.4.2);
``modal.disc_frequency_scale`` and ``modal.pin_frequency_scale`` multiply the natural
frequencies of the disc's or the pin's modal model (shapes and damping ratios kept).
Every axis key is checked on the base scenario at the axis's central value, by the scenario
loader itself (so its message names the key and what is allowed). The keys are set on a scenario
document by :mod:`brakesqueal.studies.sweep.keys` (:func:`set_key`, :func:`scenario_data_at`,
re-exported here); the ``[[axis]]`` tables by :mod:`.axes` (:class:`Axis`, re-exported here).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...assembly.brake import SQUEAL_THRESHOLD
from ...errors import ParameterError
from ...scenario import parse_scenario, read_toml
from .axes import DISTRIBUTIONS, Axis, _axis, _int, _number
from .keys import VIRTUAL_KEYS, _merge, scenario_data_at, set_key

__all__ = [
    "SweepSpec",
    "Axis",
    "parse_sweep",
    "load_sweep",
    "set_key",
    "scenario_data_at",
    "VIRTUAL_KEYS",
    "ANALYSES",
    "DESIGNS",
    "DISTRIBUTIONS",
]

ANALYSES = ("cea", "nonlinear", "limit_cycle")
DESIGNS = ("grid", "random", "saltelli")
TOP_KEYS = (
    "name",
    "description",
    "base",
    "analysis",
    "design",
    "samples",
    "seed",
    "band_hz",
    "chunk_size",
    "set",
    "cea",
    "nonlinear",
    "limit_cycle",
    "axis",
)
ANALYSIS_KEYS = {
    "cea": ("rotation", "min_growth_rate"),
    "nonlinear": ("squeal_threshold",),
    "limit_cycle": ("squeal_threshold", "harmonics", "max_harmonics"),
}
MAX_POINTS = 1_000_000


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep file. ``base_data``: the base scenario document with ``set`` merged
    (a plain dict, sent to the workers); ``base_dir``: its folder (relative paths inside)."""

    name: str
    description: str
    base: str
    base_data: dict
    base_dir: str
    analysis: str
    design: str
    axes: tuple[Axis, ...]
    samples: int = 0
    seed: int = 0
    band_hz: tuple[float, float] = (0.0, math.inf)
    chunk_size: int = 8
    options: tuple[tuple[str, Any], ...] = ()

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(a.key for a in self.axes)

    @property
    def option_dict(self) -> dict:
        return dict(self.options)

    @property
    def grid_shape(self) -> tuple[int, ...]:
        return tuple(len(a.values) for a in self.axes) if self.design == "grid" else ()

    @property
    def n_points(self) -> int:
        if self.design == "grid":
            return math.prod(self.grid_shape)
        return self.samples * (len(self.axes) + 2 if self.design == "saltelli" else 1)

    def as_dict(self) -> dict:
        return {
            "name": self.name,
            "description": self.description,
            "base": self.base,
            "analysis": self.analysis,
            "design": self.design,
            "samples": self.samples,
            "seed": self.seed,
            "band_hz": [self.band_hz[0], None if math.isinf(self.band_hz[1]) else self.band_hz[1]],
            "chunk_size": self.chunk_size,
            "options": self.option_dict,
            "axes": [a.as_dict() for a in self.axes],
            "base_scenario": self.base_data,
        }

    def fingerprint(self) -> str:
        """Hash of what decides the points and their results (not the chunk size)."""
        d = self.as_dict()
        d.pop("chunk_size")
        d.pop("description")
        return hashlib.sha256(json.dumps(d, sort_keys=True, default=str).encode()).hexdigest()[:16]

    def points(self) -> list[dict]:
        """Every point of the design, in order: {axis key: value} (point id = list index)."""
        if self.design == "grid":
            return [dict(zip(self.keys, combo)) for combo in itertools.product(*(a.values for a in self.axes))]
        rng = np.random.default_rng(self.seed)
        d = len(self.axes)
        if self.design == "random":
            u = rng.random((self.samples, d))
            cols = [a.from_unit(u[:, i]) for i, a in enumerate(self.axes)]
        else:  # Saltelli: blocks A, B, AB_1 ... AB_d of N rows each (AB_i: A with column i of B)
            u = rng.random((self.samples, 2 * d))
            A, B = u[:, :d], u[:, d:]
            blocks = [A, B] + [np.where(np.arange(d) == i, B, A) for i in range(d)]
            u = np.vstack(blocks)
            cols = [a.from_unit(u[:, i]) for i, a in enumerate(self.axes)]
        return [{k: float(c[j]) for k, c in zip(self.keys, cols)} for j in range(len(cols[0]))]


# --------------------------------------------------------------------------------------
# parsing
# --------------------------------------------------------------------------------------
def _options(data: dict, analysis: str) -> dict:
    for other in ANALYSES:
        if other != analysis and other in data:
            raise ParameterError(other, data[other], f"applies only to analysis = {other!r}")
    table = data.get(analysis, {})
    if not isinstance(table, dict):
        raise ParameterError(analysis, table, "must be a table")
    out = {"rotation": True, "min_growth_rate": 0.0} if analysis == "cea" else {"squeal_threshold": SQUEAL_THRESHOLD}
    if analysis == "limit_cycle":
        out.update(harmonics=8, max_harmonics=16)
    for k, v in table.items():
        if k not in ANALYSIS_KEYS[analysis]:
            raise ParameterError(f"{analysis}.{k}", v, "unknown key; allowed: " + ", ".join(ANALYSIS_KEYS[analysis]))
        if k == "rotation":
            if not isinstance(v, bool):
                raise ParameterError("cea.rotation", v, "must be true or false")
            out[k] = v
        elif k == "min_growth_rate":
            if _number("cea.min_growth_rate", v) < 0:
                raise ParameterError("cea.min_growth_rate", v, "must be >= 0 1/s")
            out[k] = float(v)
        elif k in ("harmonics", "max_harmonics"):
            out[k] = _int(f"limit_cycle.{k}", v, 1, 512)
        elif _number(f"{analysis}.{k}", v) <= 0:
            raise ParameterError(f"{analysis}.{k}", v, "must be > 0 m/s")
        else:
            out[k] = float(v)
    return out


def _band(raw) -> tuple[float, float]:
    if not isinstance(raw, list) or len(raw) != 2:
        raise ParameterError("band_hz", raw, "must be an array [lo, hi] in Hz, 0 <= lo < hi")
    lo, hi = (_number("band_hz", v, "must hold two finite numbers [lo, hi] in Hz") for v in raw)
    if lo < 0 or not hi > lo:
        raise ParameterError("band_hz", raw, "must satisfy 0 <= lo < hi")
    return lo, hi


def _check_keys(spec: SweepSpec) -> None:
    """Every axis key at its central value must give a valid scenario (checked by the scenario loader)."""
    point = {a.key: a.central() for a in spec.axes}
    for i, a in enumerate(spec.axes):
        try:
            parse_scenario(scenario_data_at(spec.base_data, {a.key: point[a.key]}), spec.base_dir)
        except ParameterError as exc:
            raise ParameterError(
                f"axis[{i}].key", a.key, f"not a valid key of the base scenario here ({exc})"
            ) from None


def _design(data: dict) -> tuple[str, str, int, int]:
    """(analysis, design, samples, seed) of a sweep document; samples and seed 0 for a grid."""
    analysis, design = data.get("analysis", "cea"), data.get("design", "grid")
    if analysis not in ANALYSES:
        raise ParameterError("analysis", analysis, "must be one of " + ", ".join(map(repr, ANALYSES)))
    if design not in DESIGNS:
        raise ParameterError("design", design, "must be one of " + ", ".join(map(repr, DESIGNS)))
    if design == "grid" and ("samples" in data or "seed" in data):
        key = "samples" if "samples" in data else "seed"
        raise ParameterError(key, data[key], "applies only to design = 'random' or 'saltelli'")
    samples = seed = 0
    if design != "grid":
        if "samples" not in data:
            raise ParameterError("samples", None, f"is required for design = {design!r}")
        samples = _int("samples", data["samples"], 2, MAX_POINTS)
        seed = _int("seed", data.get("seed", 0), 0, 2**63 - 1)
    return analysis, design, samples, seed


def _axes(data: dict, design: str, samples: int) -> tuple[Axis, ...]:
    """The document's ``[[axis]]`` tables: distinct keys, at most :data:`MAX_POINTS` points."""
    raw_axes = data.get("axis")
    if not isinstance(raw_axes, list) or not raw_axes:
        raise ParameterError("axis", raw_axes, "needs at least one [[axis]] table")
    axes = tuple(_axis(i, t, design) for i, t in enumerate(raw_axes))
    keys = [a.key for a in axes]
    if len(set(keys)) != len(keys):
        raise ParameterError("axis", keys, "keys must be distinct")
    n = (
        math.prod(len(a.values) for a in axes)
        if design == "grid"
        else samples * (len(axes) + 2 if design == "saltelli" else 1)
    )
    if n > MAX_POINTS:
        raise ParameterError(
            "axis" if design == "grid" else "samples", n, f"the design has {n} points; at most {MAX_POINTS}"
        )
    return axes


def parse_sweep(data: dict, base_dir: str = ".") -> SweepSpec:
    """Validate a parsed sweep document (module docstring) into a :class:`SweepSpec`.

    Parameters
    ----------
    data : dict
        The parsed sweep file.
    base_dir : str
        Folder of the sweep file.

    Returns
    -------
    SweepSpec

    Raises
    ------
    ParameterError
        An unknown key, a missing base, a bad design, axis, option or override.
    """
    for k, v in data.items():
        if k not in TOP_KEYS:
            raise ParameterError(k, v, "unknown key; allowed: " + ", ".join(TOP_KEYS))
    for k in ("name", "description"):
        if k in data and not isinstance(data[k], str):
            raise ParameterError(k, data[k], "must be a string")
    base = data.get("base")
    if not isinstance(base, str) or not base:
        raise ParameterError("base", base, "is required: the base scenario file, relative to the sweep file")
    base_path = Path(base) if Path(base).is_absolute() else Path(base_dir) / base
    if not base_path.is_file():
        raise ParameterError("base", base, "must name an existing scenario file (relative to the sweep file)")
    analysis, design, samples, seed = _design(data)
    axes = _axes(data, design, samples)
    set_table = data.get("set", {})
    if not isinstance(set_table, dict):
        raise ParameterError("set", set_table, "must be a table of scenario sections to override")
    base_data = _merge(read_toml(base_path), set_table)
    base_dir_s = str(base_path.parent)
    try:
        parse_scenario(base_data, base_dir_s)
    except ParameterError as exc:
        raise ParameterError("set", set_table, f"the base scenario with these overrides is invalid ({exc})") from None
    options = _options(data, analysis)
    band = _band(data["band_hz"]) if "band_hz" in data else (0.0, math.inf)
    chunk = _int("chunk_size", data.get("chunk_size", 8 if analysis == "cea" else 1), 1, 10_000)
    spec = SweepSpec(
        data.get("name", base_path.stem + "_sweep"),
        data.get("description", ""),
        base,
        base_data,
        base_dir_s,
        analysis,
        design,
        axes,
        samples,
        seed,
        band,
        chunk,
        tuple(sorted(options.items())),
    )
    _check_keys(spec)
    return spec


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and validate a sweep file.

    Parameters
    ----------
    path : str or Path
        The sweep file.

    Returns
    -------
    SweepSpec
    """
    path = Path(path)
    return parse_sweep(read_toml(path), str(path.parent))
