"""The ``[mistuning_search]`` section of a scenario file (strict, like the rest of the file;
``scenarios/README.md``, "[mistuning_search]"): candidate positions and mass values, the bound
on the total added mass, the speeds and angles of the linear screen, the refinement and the
confirmation runs (thesis Sec. 5.4.2). The search itself: :mod:`.search`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import ParameterError, check_nonnegative, check_positive
from ...scenario import Scenario, check_value, parse_scenario, read_toml

__all__ = ["MistuningSearchSpec", "parse_mistuning_search", "load_mistuning_search", "THESIS_FIG5_16"]

#: the thesis' Fig. 5.16 pattern: twelve masses at the rim, 30 deg apart, 25 g / 26 g alternating
THESIS_FIG5_16 = (tuple(30.0 * k for k in range(12)), tuple([0.025, 0.026] * 6))


@dataclass(frozen=True)
class MistuningSearchSpec:
    """[mistuning_search]; angles from the pin at rotation angle 0, anticlockwise [deg]."""

    radius: float = 0.150  # radius of the candidate positions [m] (the thesis disc's rim)
    positions_deg: tuple = tuple(30.0 * k for k in range(12))
    masses: tuple = (0.0, 0.025)  # mass values per position [kg] (0: no mass)
    mass_bound: float = 0.31  # bound on the total added mass [kg]
    speed_range_rpm: tuple = (1.0, 24.0)
    speed_points: int = 3  # speeds, geometrically spaced over the range
    angle_step_deg: float = 10.0  # frozen-angle grid over the revolution
    with_friction_slope: bool = True  # P0 dmu/dV / (Omega r) in the linear model
    stable_growth_rate: float = 0.1  # [1/s]
    keep: int = 20  # patterns fully screened and ranked
    refine: int = 1  # best patterns refined with continuous masses (0: none)
    refine_iterations: int = 40
    max_mass: float = 0.0  # per position in the refinement [kg] (0: the largest of masses)
    plot_patterns: int = 3
    plot_step_deg: float = 2.5
    confirm: int = 2  # best patterns confirmed by the nonlinear model (0: none)
    confirm_time: float = 0.3  # [s]
    confirm_speed_rpm: float = 4.0
    confirm_tuned: bool = True  # also run the tuned disc the same way (the build-up to compare)

    def __post_init__(self):
        pos, ms = self.positions_deg, self.masses
        if not pos or not all(_is_number(p) and 0.0 <= p < 360.0 for p in pos) or len(set(pos)) != len(pos):
            raise ParameterError("mistuning_search.positions_deg", list(pos), "must be distinct angles in [0, 360) deg")
        if not ms or not all(_is_number(m) and m >= 0.0 for m in ms) or max(ms) <= 0.0:
            raise ParameterError("mistuning_search.masses", list(ms), "must be masses >= 0 kg, at least one > 0")
        sr = self.speed_range_rpm
        if len(sr) != 2 or not all(_is_number(v) for v in sr) or not 0.0 < sr[0] <= sr[1]:
            raise ParameterError(
                "mistuning_search.speed_range_rpm", list(sr), "must be [low, high] rev/min, 0 < low <= high"
            )
        for key in (
            "radius",
            "mass_bound",
            "angle_step_deg",
            "refine_iterations",
            "plot_step_deg",
            "confirm_time",
            "confirm_speed_rpm",
            "speed_points",
            "keep",
        ):
            check_positive(f"mistuning_search.{key}", getattr(self, key))
        for key in ("stable_growth_rate", "refine", "max_mass", "plot_patterns", "confirm"):
            check_nonnegative(f"mistuning_search.{key}", getattr(self, key))
        if self.angle_step_deg > 90.0 or self.plot_step_deg > 90.0:
            raise ParameterError("mistuning_search.angle_step_deg", self.angle_step_deg, "must be <= 90 deg")

    @property
    def speeds_rpm(self) -> np.ndarray:
        lo, hi = self.speed_range_rpm
        return np.geomspace(lo, hi, self.speed_points) if lo < hi else np.array([float(lo)])

    @property
    def grid(self) -> np.ndarray:
        return np.deg2rad(np.arange(0.0, 360.0 - 1e-9, self.angle_step_deg))

    def as_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(self).items()}


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def parse_mistuning_search(table: Any) -> MistuningSearchSpec:
    """Validate a ``[mistuning_search]`` table (unknown keys refused by name).

    Parameters
    ----------
    table : dict
        The ``[mistuning_search]`` table.

    Returns
    -------
    MistuningSearchSpec

    Raises
    ------
    ParameterError
        Not a table, an unknown key or a bad value.
    """
    if not isinstance(table, dict):
        raise ParameterError("mistuning_search", table, "must be a table")
    known = {f.name: f.default for f in dataclasses.fields(MistuningSearchSpec)}
    for key in table:
        if key not in known:
            raise ParameterError(
                f"mistuning_search.{key}", table[key], "unknown key; allowed: " + ", ".join(sorted(known))
            )
    values = {k: check_value(f"mistuning_search.{k}", v, known[k]) for k, v in table.items()}
    return MistuningSearchSpec(**values)


def load_mistuning_search(path: str | Path) -> tuple[Scenario, MistuningSearchSpec]:
    """(scenario, spec) of a scenario file with a ``[mistuning_search]`` section (required).

    Parameters
    ----------
    path : str or Path
        The scenario file.

    Returns
    -------
    scenario : Scenario
    spec : MistuningSearchSpec

    Raises
    ------
    ParameterError
        No ``[mistuning_search]`` section, or a bad scenario or section.
    """
    path = Path(path)
    data = read_toml(path)
    if "mistuning_search" not in data:
        raise ParameterError("mistuning_search", None, "a mistuning-search file needs a [mistuning_search] section")
    spec = parse_mistuning_search(data.pop("mistuning_search"))
    return parse_scenario(data, str(path.parent)), spec
