"""FMI 3.0 metadata of the brakesqueal FMUs (``python_slaves/_fmi3.py``, built by
``brakesqueal build-fmus --fmi 3``) that pythonfmu3 0.3.4 does not write.

The same sources as the FMI 2.0 metadata (:mod:`brakesqueal.cosim.metadata`): units from the
``[unit]`` of each description or the parameter schema, min / max from the schema the components
validate with and from the components' input ranges, choices as Int32 codes 1..n, the
DefaultExperiment of :data:`~brakesqueal.cosim.metadata.EXPERIMENTS`. An FMI 3.0 array has one
min / max for all its elements, which every FMI 2.0 element array of these FMUs shares (a
difference is refused). Also written: the dependencies of each output (FMI 3.0 value
references), array start values at full precision (pythonfmu3 cuts a start list longer than
1000 characters to its first character) and no generation time (reproducible builds).
"""

from __future__ import annotations

import html
import sys
from xml.etree import ElementTree as ET

from . import metadata

__all__ = ["FMI3_TYPES", "decorate", "documentation_html", "FMI3_NOTES"]

FMI3_TYPES = ("Float64", "Int32", "Boolean", "String")
_CAPABILITIES = {
    "canGetAndSetFMUState": "true",
    "canSerializeFMUState": "true",
    "needsExecutionTool": "true",
    "canHandleVariableCommunicationStepSize": "true",
    "canBeInstantiatedOnlyOncePerProcess": "false",
}
# what differs from the FMI 2.0 FMU of the same model (documentation/index.html)
FMI3_NOTES = (
    "FMI 3.0 co-simulation version of the FMI 2.0 FMU of the same name: the same variables, numbers, "
    "units, bounds and parameter checks, node and mode arrays as Float64 arrays (Dimension). Inputs are "
    "held over each step (FMI 3.0 co-simulation has no input derivatives; the FMI 2.0 FMU's first-order "
    "hold through fmi2SetRealInputDerivatives is its only other mode). fmi3GetDirectionalDerivative "
    "(disc, pin, contact) is the FMI 2.0 FMU's fmi2GetDirectionalDerivative (in the parameter "
    "descriptions, read fmi3 for fmi2; for the compliance of steps with held inputs set compliance_hold "
    "= 2, zero_order). A refused parameter is fmi3Error at fmi3ExitInitializationMode, logged "
    "(logStatusError: variable, value, valid range), and every later fmi3DoStep is fmi3Error; a refused "
    "input (NaN, +-inf or out of its range), a wrong type or a variable not settable now is fmi3Error at "
    "fmi3Set*, logged, nothing set (x86_64-linux: our shim in front of pythonfmu3's binary; with "
    "pythonfmu3's x86_64-windows binary these calls return fmi3OK and only the log tells)."
)


def _bounds_of(name: str, elements: list[str], bounds: dict) -> tuple:
    found = {bounds.get(e, (None, None)) for e in elements}
    if len(found) != 1:
        raise ValueError(f"FMI 3.0 array {name}: its elements have different min / max {sorted(found, key=str)}")
    return found.pop()


def decorate(root: ET.Element, groups: dict, bounds: dict, units: dict, dependencies: dict, starts: dict) -> ET.Element:
    """Add UnitDefinitions, ``unit`` / ``displayUnit`` on every Float64, ``min`` / ``max``,
    output dependencies, full-precision array starts and the co-simulation capabilities to
    pythonfmu3's model description; returns ``root``.

    Parameters
    ----------
    root : Element
        ``fmiModelDescription`` as pythonfmu3 writes it.
    groups : dict
        FMI 3.0 variable name -> the names of its FMI 2.0 variables (one for a scalar).
    bounds, units : dict
        FMI 2.0 variable name -> (min, max) (None: unbounded) / unit (a key of ``metadata.UNITS``).
    dependencies : dict
        FMI 3.0 output name -> the FMI 3.0 names it depends on.
    starts : dict
        FMI 3.0 Float64 array name -> its start values.

    Returns
    -------
    Element
        ``root``, changed in place.
    """
    root.attrib.pop("generationDateAndTime", None)
    cs = root.find("CoSimulation")
    cs.attrib.update(_CAPABILITIES)
    used, vr_of = set(), {}
    for var in root.find("ModelVariables"):
        name = var.get("name")
        vr_of[name] = var.get("valueReference")
        elements = groups[name]
        if var.tag == "Float64":
            for key, value in metadata.unit_attributes(elements[0], var.get("description"), units).items():
                var.set(key, value)
            used.add(var.get("unit"))
            if name in starts and var.get("start") is not None:
                var.set("start", " ".join(repr(float(v)) for v in starts[name]))
        number = (lambda x: repr(int(x))) if var.tag == "Int32" else (lambda x: repr(float(x)))
        for key, value in zip(("min", "max"), _bounds_of(name, elements, bounds)):
            if value is not None:
                var.set(key, number(value))
    for node in root.find("ModelStructure"):
        name = next(n for n, vr in vr_of.items() if vr == node.get("valueReference"))
        if name in dependencies:
            deps = dependencies[name]
            node.set("dependencies", " ".join(vr_of[d] for d in deps))
            if deps:
                node.set("dependenciesKind", " ".join("dependent" for _ in deps))
    root.insert(list(root).index(cs) + 1, metadata.unit_definitions(used))
    return root


def documentation_html(root: ET.Element, ident: str) -> str:
    """``documentation/index.html`` of an FMI 3.0 FMU: what it models (the FMI 2.0 FMU's text),
    what differs in FMI 3.0, its variables with dimensions, units and bounds.

    Parameters
    ----------
    root : Element
        The FMU's finished ``fmiModelDescription``.
    ident : str
        Model identifier (key of ``metadata.DOCUMENTATION``).

    Returns
    -------
    str
        The HTML page.
    """
    esc = html.escape
    rows = []
    for var in root.find("ModelVariables"):
        dims = " x ".join(d.get("start", "?") for d in var.findall("Dimension")) or "scalar"
        start = var.get("start")
        if start is None and var.find("Start") is not None:
            start = var.find("Start").get("value")
        rows.append(
            "<tr>"
            + "".join(
                f"<td>{esc(str(x))}</td>"
                for x in (
                    var.get("valueReference"),
                    var.get("name"),
                    var.get("causality", "local"),
                    var.get("variability", ""),
                    var.tag,
                    dims,
                    var.get("unit", ""),
                    var.get("min", ""),
                    var.get("max", ""),
                    start or "",
                    var.get("description", ""),
                )
            )
            + "</tr>"
        )
    de = root.find("DefaultExperiment")
    exp = ", ".join(f"{k} = {v}" for k, v in (de.attrib.items() if de is not None else ()))
    head = "".join(
        f"<th>{h}</th>"
        for h in (
            "vr",
            "name",
            "causality",
            "variability",
            "type",
            "dimension",
            "unit",
            "min",
            "max",
            "start",
            "description",
        )
    )
    host = (
        f"Runs in the Python runtime of the host process (pythonfmu3, needsExecutionTool = true): Python >= 3.11 "
        f"(built with {sys.version.split()[0]}) with numpy and scipy. The bundled brakesqueal package, the FMI "
        "2.0 slave and pythonfmu's Python part are in resources/."
    )
    return (
        f'<!DOCTYPE html>\n<html><head><meta charset="utf-8"><title>{esc(ident)}</title></head><body>\n'
        f"<h1>{esc(ident)} (FMI 3.0)</h1>\n<p>{esc(root.get('description', ''))}</p>\n"
        f"<h2>What it models</h2>\n<p>{esc(metadata.DOCUMENTATION.get(ident, root.get('description', '')))}</p>\n"
        f"<h2>FMI 3.0</h2>\n<p>{esc(FMI3_NOTES)}</p>\n<p>Default experiment: {esc(exp)} s.</p>\n"
        f"<h2>Host requirements</h2>\n<p>{esc(host)}</p>\n"
        f'<h2>Variables</h2>\n<table border="1">\n<tr>{head}</tr>\n' + "\n".join(rows) + "\n</table>\n</body></html>\n"
    )
