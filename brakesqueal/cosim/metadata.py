"""Standard FMI 2.0 metadata of the brakesqueal FMUs that pythonfmu 0.7.0 does not write.

pythonfmu 0.7.0 writes ``DefaultExperiment`` and the ``canInterpolateInputs`` flag, but no
``UnitDefinitions``, ``TypeDefinitions``, ``unit`` / ``displayUnit`` / ``min`` / ``max``
attributes and no Enumeration variables. The slaves (``python_slaves/_fmi2.py``) register
them and :func:`decorate` adds them to pythonfmu's model description while the FMU is built;
:func:`finish_fmu` (called by :func:`brakesqueal.cosim.build.build_fmus`; :mod:`.fmu_documentation`)
adds the ``documentation/`` folder. One source for every number:

* units: the bracket at the end of each variable's description (``"Disc thickness h [m]"``);
* parameter bounds: the parameter schema (:mod:`brakesqueal.schema`), declared beside each
  component and used by its validation: each FMU parameter's ``Param`` gives min / max
  (:meth:`~brakesqueal.schema.Param.fmi_bounds`: a bound ``> lo`` becomes ``min`` = the next
  double above lo, ``> 0`` the smallest normal double); inputs: the range the component
  states (``INPUT_RANGES`` of its unit, ``Fmi2Slave.input_ranges``; any finite value:
  ``errors.FINITE``);
* choices: the code's tables (``FRICTION_LAWS``, ``CONTACT_LOCATIONS``, ...) as documented
  Integer codes 1..n with min = 1, max = n (:data:`CHOICES`). Not FMI Enumerations: libcosim
  (libcosimpy 0.0.6) ignores Enumeration variables ("FMI 2.0 Enumeration variable type not
  supported, variable ... will be ignored"), so a libcosim master could not set them, and
  fmpy.simulate_ssp sets Integers but no Strings.
"""
from __future__ import annotations

import math
from xml.etree import ElementTree as ET

from .. import errors
from ..components.contact import CONTACT_LOCATIONS
from ..components.friction import FRICTION_LAWS
from .fmu_documentation import DIRECTIONAL, DOCUMENTATION, documentation_html, finish_fmu

__all__ = ["UNITS", "DISPLAY_UNITS", "CHOICES", "choice_code", "choice_text", "unit_of", "unit_attributes",
           "unit_definitions", "decorate", "EXPERIMENTS",
           "experiment_of", "DOCUMENTATION", "DIRECTIONAL", "finish_fmu", "documentation_html"]

_BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
# unit as written in the descriptions -> (FMI unit name: the same text, except "-" -> "1"; SI
# base-unit exponents; factor to SI base). FMI 2.0 base-unit exponents are integers: the modal
# coordinates (m kg^0.5) and dB get no BaseUnit.
UNITS = {
    "-": ("1", {}, 1.0), "m": ("m", {"m": 1}, 1.0), "m/s": ("m/s", {"m": 1, "s": -1}, 1.0),
    "m/s^2": ("m/s^2", {"m": 1, "s": -2}, 1.0), "s": ("s", {"s": 1}, 1.0), "kg": ("kg", {"kg": 1}, 1.0),
    "kg/m^3": ("kg/m^3", {"kg": 1, "m": -3}, 1.0), "N": ("N", {"kg": 1, "m": 1, "s": -2}, 1.0),
    "N/s": ("N/s", {"kg": 1, "m": 1, "s": -3}, 1.0), "N m": ("N m", {"kg": 1, "m": 2, "s": -2}, 1.0),
    "N s/m": ("N s/m", {"kg": 1, "s": -1}, 1.0), "N/m^2": ("N/m^2", {"kg": 1, "m": -1, "s": -2}, 1.0),
    "N s/m^2": ("N s/m^2", {"kg": 1, "m": -1, "s": -1}, 1.0), "Pa": ("Pa", {"kg": 1, "m": -1, "s": -2}, 1.0),
    "Hz": ("Hz", {"s": -1}, 1.0), "rad": ("rad", {"rad": 1}, 1.0), "rad/s": ("rad/s", {"rad": 1, "s": -1}, 1.0),
    "rad/s^2": ("rad/s^2", {"rad": 1, "s": -2}, 1.0), "deg": ("deg", {"rad": 1}, math.pi / 180.0),
    "rev/min": ("rev/min", {"rad": 1, "s": -1}, 2.0 * math.pi / 60.0),
    "N/m": ("N/m", {"kg": 1, "s": -2}, 1.0), "N/m^3": ("N/m^3", {"kg": 1, "m": -2, "s": -2}, 1.0),
    "N s/m^3": ("N s/m^3", {"kg": 1, "m": -2, "s": -1}, 1.0), "1/m": ("1/m", {"m": -1}, 1.0),
    "Pa/s": ("Pa/s", {"kg": 1, "m": -1, "s": -3}, 1.0),
    "m kg^0.5": ("m kg^0.5", None, 1.0), "m/s kg^0.5": ("m/s kg^0.5", None, 1.0), "dB": ("dB", None, 1.0),
}
# FMI unit -> display units (name, factor): display value = factor * value (FMI 2.0 Sec. 2.2.2)
DISPLAY_UNITS = {
    "rad/s": (("rev/min", 60.0 / (2.0 * math.pi)),), "rad": (("deg", 180.0 / math.pi),),
    "Pa": (("GPa", 1e-9),), "N/m^2": (("GN/m^2", 1e-9),), "N s/m^2": (("kN s/m^2", 1e-3),),
    "m": (("mm", 1e3),),
}
# the display unit a variable gets when its unit has one (the thesis' reading of the quantity)
_PREFERRED = {"rad/s": "rev/min", "Pa": "GPa", "N/m^2": "GN/m^2", "N s/m^2": "kN s/m^2"}


# choice type -> labels; Integer code k + 1 is labels[k] (the order of the code's own tables)
CHOICES = {
    "FrictionLaw": tuple(FRICTION_LAWS),
    "ContactLocation": tuple(CONTACT_LOCATIONS),
    "ScanPattern": ("point", "circular", "line"),  # components.ldv: PointMeasurement, CircularScan, LineScan
    "InitialState": ("rest", "sliding"),  # assembly.brake.BrakeOptions.initial_state
    # how the force inputs vary over the step whose compliance fmi2GetDirectionalDerivative gives
    "InputHold": ("first_order", "zero_order"),
}


def choice_code(kind: str, label: str) -> int:
    """Integer code of ``label`` among the choices ``kind`` (:data:`CHOICES`).

    Parameters
    ----------
    kind : str
        A choice type, a key of :data:`CHOICES` (e.g. ``"FrictionLaw"``).
    label : str
        One of its labels (e.g. ``"stribeck"``).

    Returns
    -------
    int
        The code, 1..n in the order of the labels. Raises
        :class:`~brakesqueal.errors.ParameterError` (named ``kind``) for an unknown label.
    """
    labels = CHOICES[kind]
    if label not in labels:
        raise errors.ParameterError(kind, label, "must be one of " + ", ".join(repr(k) for k in labels))
    return labels.index(label) + 1


def choice_text(kind: str) -> str:
    """'1 = constant, 2 = smoothed_coulomb, ...' for a variable's description.

    Parameters
    ----------
    kind : str
        A choice type, a key of :data:`CHOICES`.

    Returns
    -------
    str
        Every code with its label, comma-separated.
    """
    return ", ".join(f"{k + 1} = {label}" for k, label in enumerate(CHOICES[kind]))


def unit_of(description: str) -> str:
    """FMI unit name from the ``[unit]`` at the end of a description.

    Parameters
    ----------
    description : str
        A variable's description ending in ``[unit]``, the unit a key of :data:`UNITS`
        (e.g. ``"Disc thickness h [m]"``).

    Returns
    -------
    str
        The FMI unit name (``"-"`` becomes ``"1"``). Raises ValueError when the description
        does not end in a known ``[unit]``.
    """
    text = description.rstrip()
    if not text.endswith("]") or "[" not in text:
        raise ValueError(f"description {description!r} does not end in [unit]")
    raw = text[text.rindex("[") + 1:-1]
    if raw not in UNITS:
        raise ValueError(f"unit {raw!r} of {description!r} is not in brakesqueal.cosim.metadata.UNITS")
    return UNITS[raw][0]


def _number(x) -> str:
    return repr(int(x)) if isinstance(x, int) else repr(float(x))


def unit_attributes(name: str, description: str, units: dict) -> dict:
    """``unit`` (and ``displayUnit`` where the thesis reads the quantity so) of Real variable
    ``name``: its unit in ``units`` (variable -> a key of :data:`UNITS`), else the ``[unit]``
    its description ends in.

    Parameters
    ----------
    name : str
        The variable's name.
    description : str
        Its description (read when ``name`` is not in ``units``).
    units : dict
        Variable name -> unit as the schema states it (a key of :data:`UNITS`).

    Returns
    -------
    dict
        ``{"unit": ...}``, with ``"displayUnit"`` for rad/s (rev/min), Pa (GPa), N/m^2 and
        N s/m^2.
    """
    unit = UNITS[units[name]][0] if name in units else unit_of(description or "")
    return {"unit": unit, "displayUnit": _PREFERRED[unit]} if unit in _PREFERRED else {"unit": unit}


def unit_definitions(used: set[str]) -> ET.Element:
    """The UnitDefinitions element of the units ``used`` (FMI 2.0 and 3.0 write it alike).

    Each unit gets its SI BaseUnit exponents and factor (value in SI = factor * value; none
    for the modal coordinates and dB) and its display units (FMI 2.0 Sec. 2.2.2).

    Parameters
    ----------
    used : set of str
        FMI unit names (the first entries of :data:`UNITS` values).

    Returns
    -------
    xml.etree.ElementTree.Element
        ``<UnitDefinitions>`` with one ``<Unit>`` per used unit, in the order of :data:`UNITS`.
    """
    node = ET.Element("UnitDefinitions")
    for name, base, factor in UNITS.values():
        if name not in used:
            continue
        unit = ET.SubElement(node, "Unit", {"name": name})
        if base is not None:
            attrib = {k: str(base[k]) for k in _BASE if base.get(k)}
            if factor != 1.0:
                attrib["factor"] = repr(factor)
            ET.SubElement(unit, "BaseUnit", attrib)
        for display, f in DISPLAY_UNITS.get(name, ()):
            ET.SubElement(unit, "DisplayUnit", {"name": display, "factor": repr(f)})
    return node


def decorate(root: ET.Element, bounds: dict, can_interpolate_inputs: bool = False,
             directional_derivative: bool = False, units: dict | None = None) -> ET.Element:
    """Add UnitDefinitions (every unit a Real uses), ``unit`` (and ``displayUnit`` where the
    thesis reads the quantity so) on every Real, ``min`` / ``max`` from ``bounds`` (variable
    -> (min, max), None: unbounded), canInterpolateInputs and providesDirectionalDerivative;
    returns ``root``. ``units``: variable -> unit as the schema states it (a key of
    :data:`UNITS`); a Real not in it takes the ``[unit]`` its description ends in.

    Parameters
    ----------
    root : xml.etree.ElementTree.Element
        pythonfmu's ``fmiModelDescription`` element, changed in place.
    bounds : dict
        Variable name -> (min, max) in the variable's unit; either may be None (unbounded).
    can_interpolate_inputs : bool
        Set ``canInterpolateInputs`` (with ``maxOutputDerivativeOrder = 0``).
    directional_derivative : bool
        Set ``providesDirectionalDerivative``.
    units : dict or None
        Variable name -> unit (a key of :data:`UNITS`), overriding the description's.

    Returns
    -------
    xml.etree.ElementTree.Element
        ``root``.
    """
    used = set()
    units = units or {}
    for sv in root.find("ModelVariables"):
        name, child = sv.get("name"), sv[0]
        if child.tag == "Real":
            for key, value in unit_attributes(name, sv.get("description"), units).items():
                child.set(key, value)
            used.add(child.get("unit"))
        lo, hi = bounds.get(name, (None, None))
        if lo is not None:
            child.set("min", _number(lo))
        if hi is not None:
            child.set("max", _number(hi))
    cs = root.find("CoSimulation")
    cs.set("canInterpolateInputs", "true" if can_interpolate_inputs else "false")
    if can_interpolate_inputs:
        cs.set("maxOutputDerivativeOrder", "0")
    cs.set("providesDirectionalDerivative", "true" if directional_derivative else "false")
    root.insert(list(root).index(cs) + 1, unit_definitions(used))
    return root


# DefaultExperiment per FMU: (start, stop, step) [s]. How the steps were determined:
# * rig components: the communication step at which a plain fixed-step master (explicit
#   Jacobi, forces held over the step) meets the accuracy goal of the convergence study
#   (frequency 0.2 %, growth 5 %, limit-cycle amplitude 3 %): 0.5 us (docs/cosim_convergence.md, co-simulation
#   convergence table: +0.003 / +1.20 / +2.72 %); at 1 us the amplitude is +6 %, and
#   libcosim's fixed-step master diverges at 10 us. Stop: Fig. 5.5's 0.3 s.
# * PinOnDiscBrake / BrakeVehicle: the 1 ms vehicle step that tests/test_brake_fmu.py checks
#   against the monolithic model (the brake's internal solver carries the stiff loop); it is
#   a multiple of the brake's sample_interval (10 us). Stop: scenarios/braking_stop.toml, 6 s.
_RIG, _VEHICLE = (0.0, 0.3, 5e-7), (0.0, 6.0, 1e-3)
# * PredictiveFrictionInterface: 10 us, the step at which libcosim's plain fixed-step master
#   meets the goal with it (docs/ssp_and_masters.md: -0.004 / +0.39 / -0.67 % over 0.5 s).
EXPERIMENTS = {"BrakeDisc": _RIG, "BrakePin": _RIG, "FrictionInterface": _RIG, "RigDrive": _RIG,
               "LaserVibrometer": _RIG, "PinOnDiscBrake": _VEHICLE, "BrakeVehicle": _VEHICLE, "DiscBrake": _VEHICLE,
               "PredictiveFrictionInterface": (0.0, 0.3, 1e-5)}


def experiment_of(ident: str) -> tuple:
    """(start, stop, step) of an FMU's DefaultExperiment; an FMU not listed in EXPERIMENTS
    gets the rig components' (a plain fixed-step master's safe step).

    Parameters
    ----------
    ident : str
        The FMU's model identifier.

    Returns
    -------
    tuple of float
        (start, stop, step) [s].
    """
    return EXPERIMENTS.get(ident, _RIG)

