"""The SSP file format as this package writes and reads it (:mod:`.ssp`): XML namespaces
(the same URIs in SSP 1.0 and 2.0), file names and media types inside a package, and units:
SI base-unit exponents and factor of a unit string (``ssp_units('N s/m^2')``), the unit of
an FMU variable (its unit attribute or the trailing ``[unit]`` of its description) and the
ssc:Units element.
"""
from __future__ import annotations

import math
import re
from xml.etree import ElementTree as ET

__all__ = ["SSP_VERSIONS", "DEFAULT_VERSION", "PARAMETER_SET", "NAMESPACES",
           "OSP_NAMESPACE", "SSD_FILE", "FMU_TYPE", "SSV_TYPE", "TYPES", "qname",
           "base_unit", "variable_unit", "ssp_units", "units_element"]

SSP_VERSIONS = ("1.0", "2.0")
# the version written by default: 1.0, the one every master here reads (Ecos and fmpy.ssp refuse
# any other version; libcosim reads both); the package uses nothing SSP 2.0 added
DEFAULT_VERSION = "1.0"
# the one ssv:ParameterSet name of every instance's parameter set: Ecos collects parameter sets
# by this name and applies one name at initialization (ecospy EcosSimulation.init(parameter_set=...))
PARAMETER_SET = "parameters"
NAMESPACES = {  # the same URIs in SSP 1.0 and 2.0
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "ssm": "http://ssp-standard.org/SSP1/SystemStructureParameterMapping",
}
OSP_NAMESPACE = "http://opensimulationplatform.com/SSP/OSPAnnotations"  # libcosim's step-size annotation
for _prefix, _uri in NAMESPACES.items():
    ET.register_namespace(_prefix, _uri)
ET.register_namespace("osp", OSP_NAMESPACE)
SSD_FILE = "SystemStructure.ssd"
FMU_TYPE = "application/x-fmu-sharedlibrary"
SSV_TYPE = "application/x-ssp-parameter-set"
TYPES = ("Real", "Integer", "Boolean", "String")


def qname(prefix: str, tag: str) -> str:
    """``{namespace URI}tag`` of an SSP element (``prefix``: ssd, ssc, ssv, ssm).

    Parameters
    ----------
    prefix : str
        A key of :data:`NAMESPACES`.
    tag : str
        The element's local name (e.g. ``"Connector"``).

    Returns
    -------
    str
        The qualified name ElementTree uses.
    """
    return f"{{{NAMESPACES[prefix]}}}{tag}"


# units -------------------------------------------------------------------------------
# symbol -> (SI base-unit exponents, factor to SI)
_SYMBOLS = {
    "kg": ({"kg": 1}, 1.0), "m": ({"m": 1}, 1.0), "s": ({"s": 1}, 1.0), "A": ({"A": 1}, 1.0),
    "K": ({"K": 1}, 1.0), "rad": ({"rad": 1}, 1.0), "N": ({"kg": 1, "m": 1, "s": -2}, 1.0),
    "Pa": ({"kg": 1, "m": -1, "s": -2}, 1.0), "Hz": ({"s": -1}, 1.0), "J": ({"kg": 1, "m": 2, "s": -2}, 1.0),
    "W": ({"kg": 1, "m": 2, "s": -3}, 1.0), "deg": ({"rad": 1}, math.pi / 180.0),
    "rev": ({"rad": 1}, 2.0 * math.pi), "min": ({"s": 1}, 60.0),
}
_BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


def base_unit(unit: str):
    """(exponents, factor) of a unit string such as 'N s/m^2' or 'rev/min'; None when it
    is dimensionless ('-') or not expressible with integer SI exponents ('m kg^0.5').

    A unit is ``numerator[/denominator]``, each a space-separated product of symbols with
    optional integer powers (``m^2``); value in SI = factor * value.

    Parameters
    ----------
    unit : str
        The unit text.

    Returns
    -------
    tuple or None
        (SI base unit -> integer exponent, non-zero ones only; factor to SI), or None.
    """
    unit = unit.strip()
    if not unit or unit in ("-", "1"):
        return None
    parts = unit.split("/")
    if len(parts) > 2:
        return None
    exps, factor = {}, 1.0
    for sign, part in zip((1, -1), parts):
        tokens = part.split()
        if not tokens:
            return None
        for token in tokens:
            m = re.fullmatch(r"([A-Za-z]+)(?:\^(-?\d+))?", token)
            if m is None or m.group(1) not in _SYMBOLS:
                return None
            power = sign * int(m.group(2) or 1)
            base, f = _SYMBOLS[m.group(1)]
            for k, e in base.items():
                exps[k] = exps.get(k, 0) + e * power
            factor *= f ** power
    return {k: v for k, v in exps.items() if v}, factor


def variable_unit(var) -> str:
    """The unit of an FMU variable: its unit attribute, else the trailing '[unit]' of its
    description (the brakesqueal FMUs state units there).

    Parameters
    ----------
    var : fmpy ScalarVariable
        The variable (its ``unit``, ``declaredType`` and ``description``).

    Returns
    -------
    str
        The unit text, or '' when neither states one.
    """
    unit = getattr(var, "unit", None) or (var.declaredType.unit if getattr(var, "declaredType", None) else None)
    if unit:
        return unit
    m = re.search(r"\[([^\[\]]*)\]\s*$", var.description or "")
    return m.group(1).strip() if m else ""


def ssp_units(unit: str):
    """The SSP unit of ``unit`` as (exponents dict, factor), or None if there is none.

    Parameters
    ----------
    unit : str
        The unit text (:func:`base_unit`).

    Returns
    -------
    tuple or None
        As :func:`base_unit`.
    """
    return base_unit(unit)


def units_element(parent, prefix: str, units: dict) -> None:
    """Append a ``<prefix:Units>`` element with one ``ssc:Unit`` (and its ``ssc:BaseUnit``) per
    unit to ``parent``; nothing when ``units`` is empty.

    Parameters
    ----------
    parent : xml.etree.ElementTree.Element
        The element to add to (the SSD's root or a parameter set).
    prefix : str
        Namespace prefix of the Units element (``"ssd"`` or ``"ssv"``).
    units : dict
        Unit name -> (SI exponents, factor) as :func:`base_unit` gives them.
    """
    if not units:
        return
    node = ET.SubElement(parent, qname(prefix, "Units"))
    for name, (exps, factor) in units.items():
        u = ET.SubElement(node, qname("ssc", "Unit"), {"name": name})
        attrib = {k: str(exps[k]) for k in _BASE if k in exps}
        if factor != 1.0:
            attrib["factor"] = repr(factor)
        ET.SubElement(u, qname("ssc", "BaseUnit"), attrib)
