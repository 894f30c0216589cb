"""The ``[frf]`` table of a scenario (``scenarios/README.md``, "[frf]"): the quantity, the
frequency grid, the model's configuration, the excitation and response points, the measured
FRFs (:func:`read_measured`: UFF 58 or CSV), the modal extraction and the static loads of
Figs. 7.6 / 7.7. Every bad key is a ParameterError naming ``frf.key``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ...analysis.frf import QUANTITIES, FrfPoint
from ...errors import ParameterError, check_choice, check_nonnegative, check_positive
from ...modal.uff58 import FrfRecord, read_frf_csv, read_uff58
from ...scenario import Scenario, parse_section

__all__ = ["FrfSpec", "PointSpec", "parse_frf", "read_measured"]


@dataclass(frozen=True)
class PointSpec:
    """One point of ``[frf] excitation`` / ``responses`` (see :class:`FrfPoint`)."""

    kind: str = "disc"
    radius: float = 0.0
    angle_deg: float = 0.0
    position: float = -1.0
    direction: str = "z"
    name: str = ""


@dataclass(frozen=True)
class FrfSpec:
    """A validated ``[frf]`` table (defaults: a disc point FRF at the contact radius)."""

    quantity: str = "mobility"
    f_min: float = 10.0
    f_max: float = 7000.0
    step: float = 1.0
    points_per_peak: int = 40
    disc: str = "rest"  # rest | rotating
    pin: str = "contact"  # contact | free
    friction_slope: bool = False
    excitation: tuple = ()
    responses: tuple = ()
    measured_file: str = ""
    extract: str = "none"  # none | model | measured
    extraction_bands: tuple = ()
    max_order: int = 40
    noise: float = 0.0
    loads: tuple = ()
    load_exponents: tuple = (0.0, 0.0, 0.0, 0.0)
    band: tuple = ()


def _points(key, value) -> tuple:
    items = [value] if isinstance(value, dict) else value
    if not isinstance(items, list) or not items:
        raise ParameterError(key, value, "must be a table or an array of tables {kind, radius, angle_deg, ...}")
    out = []
    for i, it in enumerate(items):
        spec = parse_section(f"{key}[{i}]", PointSpec, it)
        out.append(FrfPoint(**dataclasses.asdict(spec)))
    return tuple(out)


def _pair(key, v, lo=0.0):
    if len(v) != 2 or not all(isinstance(x, (int, float)) for x in v) or not lo <= v[0] < v[1]:
        raise ParameterError(key, list(v), f"must be [low, high] with {lo:g} <= low < high [Hz]")
    return tuple(float(x) for x in v)


def parse_frf(sc: Scenario) -> FrfSpec:
    """The scenario's ``[frf]`` table, validated; excitation defaults to the disc at the
    contact radius, theta = 0, responses to the same point (a point FRF).

    Parameters
    ----------
    sc : Scenario
        The scenario with its ``[frf]`` table.

    Returns
    -------
    FrfSpec

    Raises
    ------
    ParameterError
        An unknown key or a value out of range (frequencies in Hz, loads > 0 N).
    """
    table = dict(sc.frf)
    nested = {"excitation": _points, "responses": _points}
    spec = parse_section("frf", FrfSpec, table, nested)
    check_choice("frf.quantity", spec.quantity, tuple(QUANTITIES))
    check_choice("frf.disc", spec.disc, ("rest", "rotating"))
    check_choice("frf.pin", spec.pin, ("contact", "free"))
    check_choice("frf.extract", spec.extract, ("none", "model", "measured"))
    check_nonnegative("frf.f_min", spec.f_min, "Hz")
    check_positive("frf.step", spec.step, "Hz")
    check_positive("frf.max_order", spec.max_order)
    check_nonnegative("frf.noise", spec.noise)
    check_nonnegative("frf.points_per_peak", spec.points_per_peak)
    if spec.f_max <= spec.f_min:
        raise ParameterError("frf.f_max", spec.f_max, f"must exceed f_min = {spec.f_min:g} Hz")
    if spec.extract == "measured" and not spec.measured_file:
        raise ParameterError("frf.extract", spec.extract, "'measured' needs frf.measured_file")
    if len(spec.load_exponents) != 4:
        raise ParameterError(
            "frf.load_exponents",
            list(spec.load_exponents),
            "must be [p_kn, p_kt, p_cn, p_ct] (k(N) = k (N / N_load)^p)",
        )
    for k, x in enumerate(spec.loads):
        if isinstance(x, bool) or not isinstance(x, (int, float)) or x <= 0:
            raise ParameterError(f"frf.loads[{k}]", x, "must be a static load > 0 [N]")
    kw = {}
    if spec.extraction_bands:
        kw["extraction_bands"] = tuple(
            _pair(f"frf.extraction_bands[{k}]", b if isinstance(b, list) else [b])
            for k, b in enumerate(spec.extraction_bands)
        )
    if spec.band:
        kw["band"] = _pair("frf.band", spec.band)
    c = sc.contact
    if not spec.excitation:
        kw["excitation"] = (FrfPoint("disc", c.radius, 0.0, name="disc at contact radius"),)
    if not spec.responses:
        kw["responses"] = kw.get("excitation", spec.excitation)[:1]
    return dataclasses.replace(spec, **kw)


def read_measured(sc: Scenario, path: str) -> list[FrfRecord]:
    """Measured FRFs from UFF 58 (.uff, .unv) or CSV (.csv, quantity taken from the unit).

    Parameters
    ----------
    sc : Scenario
        The scenario (relative paths are resolved against its file).
    path : str
        A .uff / .unv or .csv file.

    Returns
    -------
    list of FrfRecord

    Raises
    ------
    ParameterError
        A CSV column in a unit other than m/N, m/(s N) or m/(s^2 N), or a bad file.
    """
    p = sc._path(path)
    if p.suffix.lower() == ".csv":
        f, cols, units = read_frf_csv(p)
        inv = {u: q for q, (_, u) in QUANTITIES.items()}
        out = []
        for label, v in cols.items():
            if units[label] not in inv:
                raise ParameterError(
                    "frf.measured_file",
                    f"{label} [{units[label]}]",
                    "unit must be " + ", ".join(u for _, u in QUANTITIES.values()),
                )
            rsp, _, ref = label.partition(" / ")
            out.append(FrfRecord(f, v, inv[units[label]], rsp, ref or "?"))
        return out
    return read_uff58(p)
