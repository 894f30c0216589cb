"""Read an SSP package back into an :class:`~brakesqueal.cosim.system.FmuSystem`
(:func:`read_ssp`; format: :mod:`.ssp`): one flat system of FMU components, their bound
parameter values (.ssv files or inline) and the connections in file order. Checked before
use: a component whose FMU is missing from the package, parameter values naming variables
its FMU does not define, NaN / inf Reals are refused (:class:`~brakesqueal.errors.DataFileError`:
package, component, fault).
"""
from __future__ import annotations

import io
import math
import os
import re
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from ..errors import DataFileError, ParameterError
from .ssp_format import FMU_TYPE, NAMESPACES, SSD_FILE, TYPES, qname
from .system import FmuSystem, Instance

__all__ = ["read_ssp"]


def _value(param_name: str, node):
    tag = node.tag.split("}")[-1]
    text = node.get("value")
    if text is None:
        raise ParameterError(param_name, None, f"ssv:{tag} has no value attribute")
    try:
        if tag == "Real":
            return float(text)
        if tag == "Integer":
            return int(text)
        if tag == "Boolean":
            if text not in ("true", "false", "1", "0"):
                raise ValueError(text)
            return text in ("true", "1")
        if tag == "String":
            return text
    except ValueError:
        raise ParameterError(param_name, text, f"is not a valid ssv:{tag} value") from None
    raise ParameterError(param_name, tag, f"parameter type not supported (supported: {', '.join(TYPES)})")


def _parameter_set(ps, where: str, prefix: str = "") -> dict:
    if ps is None or ps.tag != qname("ssv", "ParameterSet"):
        raise ParameterError("parameter set", where, "must hold an ssv:ParameterSet")
    out = {}
    for p in ps.iterfind("ssv:Parameters/ssv:Parameter", NAMESPACES):
        name = p.get("name", "")
        if prefix and name.startswith(prefix):
            name = name[len(prefix):]
        typed = [c for c in p if c.tag.split("}")[-1] in (*TYPES, "Enumeration", "Binary")]
        if not name or len(typed) != 1:
            raise ParameterError(f"parameter in {where}", name or None, "needs a name and one typed value element")
        out[name] = _value(name, typed[0])
    return out


def _model_identifier(zf: zipfile.ZipFile, source: str, component: str, path=None) -> tuple[str, set]:
    """Model identifier and variable names of the FMU ``source`` inside the package."""
    try:
        data = zf.read(source)
    except KeyError:
        raise DataFileError(path, f"component {component}", f"its FMU {source!r} names no file inside "
                            "the package (a missing FMU)", source) from None
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as fmu:
            md = ET.fromstring(fmu.read("modelDescription.xml"))
    except (zipfile.BadZipFile, KeyError, ET.ParseError):
        raise ParameterError(f"component {component}", source, "is not an FMU (no readable modelDescription.xml)") \
            from None
    cs = md.find("CoSimulation")
    if cs is None or not cs.get("modelIdentifier"):
        raise ParameterError(f"component {component}", source, "is not a co-simulation FMU")
    return cs.get("modelIdentifier"), {v.get("name") for v in md.iter("ScalarVariable")}


def _check_parameters(path, component: str, source: str, params: dict, variables: set) -> None:
    """Refuse parameter values naming variables the FMU does not have, or Reals that are
    NaN / inf (:class:`DataFileError`)."""
    unknown = sorted(k for k in params if k not in variables)
    if unknown:
        raise DataFileError(path, f"component {component} parameter bindings",
                            f"name {len(unknown)} variable(s) that FMU {source!r} does not define: "
                            + ", ".join(unknown[:5]) + (" ..." if len(unknown) > 5 else ""), unknown[:5])
    bad = sorted(k for k, v in params.items() if isinstance(v, float) and not math.isfinite(v))
    if bad:
        raise DataFileError(path, f"component {component} parameter bindings",
                            f"set {', '.join(bad[:5])} to NaN or inf", bad[:5])


def read_ssp(path: str | os.PathLike) -> FmuSystem:
    """The FmuSystem of an SSP package (as written by :func:`write_ssp`, or any SSP 1.0/2.0
    package of one flat system of FMU components): instances with the model identifier of
    their FMU and their bound parameter values, connections in file order.

    Parameters
    ----------
    path : str or path-like
        The SSP package (a zip file holding ``SystemStructure.ssd`` and the FMUs).

    Returns
    -------
    FmuSystem
        The system's name, its instances (name, model identifier, parameter values from the
        parameter sets and inline values, prefixes applied) and its connections
        (``"instance.connector"`` pairs, start -> end). Raises ParameterError for a file that
        is not such a package, DataFileError for bindings of unknown variables or NaN / inf.
    """
    path = Path(path)
    try:
        zf = zipfile.ZipFile(path)
    except (OSError, zipfile.BadZipFile) as exc:
        raise ParameterError("path", str(path), f"must be an SSP package (zip file): {exc}") from None
    with zf:
        root, sysel = _system_element(zf, path)
        instances, kinds = _components(zf, sysel, path)
        conns = _connections(sysel, kinds)
    return FmuSystem(root.get("name") or sysel.get("name", ""), tuple(instances), tuple(conns))


def _system_element(zf: zipfile.ZipFile, path: Path):
    """(SSD root, its one flat ssd:System), the SSD's root tag, version and nesting checked."""
    try:
        root = ET.fromstring(zf.read(SSD_FILE))
    except KeyError:
        raise ParameterError("path", str(path), f"is not an SSP package: no {SSD_FILE}") from None
    except ET.ParseError as exc:
        raise ParameterError("path", str(path), f"{SSD_FILE} is not well-formed XML: {exc}") from None
    if root.tag != qname("ssd", "SystemStructureDescription"):
        raise ParameterError(SSD_FILE, root.tag,
                             f"root must be ssd:SystemStructureDescription in {NAMESPACES['ssd']}")
    version = root.get("version", "")
    if not re.fullmatch(r"[12][.][0-9]+(-.*)?", version):
        raise ParameterError(f"{SSD_FILE} version", version, "must be an SSP 1.x or 2.x version")
    sysel = root.find("ssd:System", NAMESPACES)
    if sysel is None:
        raise ParameterError(SSD_FILE, str(path), "has no ssd:System")
    if sysel.find("ssd:Elements/ssd:System", NAMESPACES) is not None:
        raise ParameterError(SSD_FILE, str(path), "has nested systems; only one flat system of FMUs is supported")
    return root, sysel


def _components(zf: zipfile.ZipFile, sysel, path: Path):
    """([Instance] of the system's FMU components, component -> {connector: kind})."""
    instances, kinds = [], {}
    for comp in sysel.iterfind("ssd:Elements/ssd:Component", NAMESPACES):
        name = comp.get("name", "")
        source = comp.get("source")
        if comp.get("type", FMU_TYPE) != FMU_TYPE or not source:
            raise ParameterError(f"component {name}", comp.get("type"),
                                 f"must be an FMU ({FMU_TYPE}) with a source")
        model, variables = _model_identifier(zf, source, name, path)
        params = {}
        for b in comp.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", NAMESPACES):
            prefix = b.get("prefix", "")
            src = b.get("source")
            if src is not None:
                try:
                    ps = ET.fromstring(zf.read(src))
                except KeyError:
                    raise ParameterError(f"component {name} parameter binding", src,
                                         "names no file inside the package") from None
                params.update(_parameter_set(ps, src, prefix))
            for ps in b.iterfind("ssd:ParameterValues/ssv:ParameterSet", NAMESPACES):
                params.update(_parameter_set(ps, f"{name} (inline)", prefix))
        _check_parameters(path, name, source, params, variables)
        kinds[name] = {c.get("name"): c.get("kind") for c in comp.iterfind("ssd:Connectors/ssd:Connector",
                                                                         NAMESPACES)}
        instances.append(Instance(name, model, params))
    return instances, kinds


def _connections(sysel, kinds: dict) -> list:
    """The system's connections as ("element.connector", "element.connector"), in file order."""
    conns = []
    for c in sysel.iterfind("ssd:Connections/ssd:Connection", NAMESPACES):
        ends = []
        for role in ("start", "end"):
            el, con = c.get(f"{role}Element"), c.get(f"{role}Connector")
            if el not in kinds:
                raise ParameterError(f"connection {role}Element", el, "names no component of the system")
            if kinds[el].get(con) is None:
                raise ParameterError(f"connection {role}Connector", f"{el}.{con}",
                                     f"is no connector of component {el}")
            ends.append(f"{el}.{con}")
        conns.append(tuple(ends))
    return conns
