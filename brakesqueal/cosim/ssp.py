"""SSP packages of an :class:`~brakesqueal.cosim.system.FmuSystem` (write and read back).

A package (``.ssp``, a zip file) holds

* ``SystemStructure.ssd``: one system whose components are the FMU instances
  (``source="resources/<model>.fmu"``), each with its connectors (type and unit of every
  connected variable and every bound parameter) and one parameter binding, then the
  connections (``startElement.startConnector -> endElement.endConnector``), the units
  and, optionally, the default experiment;
* ``resources/<model>.fmu``: the FMUs, once per model identifier;
* ``resources/<instance>.ssv``: the parameter set (ParameterValues) of each instance,
  with units (SI base-unit exponents, factor) where the FMU variable states one.

Versions. SSP 2.0 keeps the XML namespaces of SSP 1.0 (``http://ssp-standard.org/SSP1/...``)
and only changes the ``version`` attribute (and adds elements that are not used here), so
the files written for ``version="2.0"`` (the default) and ``version="1.0"`` differ only in
that attribute. The two loaders that matter here differ on it:

* libcosim (``libcosimpy``) reads the elements by their prefixes ``ssd:``, ``ssc:``,
  ``ssv:`` (boost property tree: prefixes, not namespace URIs) and does not check the
  version: it loads both;
* ``fmpy.ssp.ssd.read_ssd`` validates the .ssd, and always the referenced .ssv files,
  against its bundled SSP 1.0 schemas, whose version pattern is ``1.x``: it rejects a 2.0
  package even with ``validate=False`` (the .ssv files are validated regardless). Write
  ``version="1.0"`` for fmpy.

``fmpy.ssp.simulation.simulate_ssp`` runs such a package with restrictions of its own: it
ignores the parameter bindings (parameters go only through its ``parameter_set`` argument,
names ``instance.variable``; it sets Real and Integer values but no Strings, and turns any
Boolean into True), and every connected input is 0.0 at the first step (so the disc's
probe radius, fed by the vibrometers, is 0 m and refused: run it without vibrometers).

Parameter names in a parameter set are the FMU variable names (``disc.w[0]`` style names
of the FrictionInterface included), as both loaders apply them to the component they are
bound to.
"""
from __future__ import annotations

import io
import math
import os
import re
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from .._io import atomic_path
from ..errors import ParameterError
from .system import FmuSystem, Instance

__all__ = ["write_ssp", "read_ssp", "SSP_VERSIONS", "NAMESPACES", "ssp_units"]

SSP_VERSIONS = ("2.0", "1.0")
NAMESPACES = {  # the same URIs in SSP 1.0 and 2.0
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "ssm": "http://ssp-standard.org/SSP1/SystemStructureParameterMapping",
}
_OSP = "http://opensimulationplatform.com/SSP/OSPAnnotations"  # libcosim's step-size annotation
for _prefix, _uri in NAMESPACES.items():
    ET.register_namespace(_prefix, _uri)
ET.register_namespace("osp", _OSP)
_SSD = "SystemStructure.ssd"
_FMU_TYPE = "application/x-fmu-sharedlibrary"
_SSV_TYPE = "application/x-ssp-parameter-set"
_TYPES = ("Real", "Integer", "Boolean", "String")


def _q(prefix: str, tag: str) -> str:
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


def _base_unit(unit: str):
    """(exponents, factor) of a unit string such as 'N s/m^2' or 'rev/min'; None when it
    is dimensionless ('-') or not expressible with integer SI exponents ('m kg^0.5')."""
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


def _variable_unit(var) -> str:
    """The unit of an FMU variable: its unit attribute, else the trailing '[unit]' of its
    description (the brakesqueal FMUs state units there)."""
    unit = getattr(var, "unit", None) or (var.declaredType.unit if getattr(var, "declaredType", None) else None)
    if unit:
        return unit
    m = re.search(r"\[([^\[\]]*)\]\s*$", var.description or "")
    return m.group(1).strip() if m else ""


def ssp_units(unit: str):
    """The SSP unit of ``unit`` as (exponents dict, factor), or None if there is none."""
    return _base_unit(unit)


def _units_element(parent, prefix: str, units: dict) -> None:
    if not units:
        return
    node = ET.SubElement(parent, _q(prefix, "Units"))
    for name, (exps, factor) in units.items():
        u = ET.SubElement(node, _q("ssc", "Unit"), {"name": name})
        attrib = {k: str(exps[k]) for k in _BASE if k in exps}
        if factor != 1.0:
            attrib["factor"] = repr(factor)
        ET.SubElement(u, _q("ssc", "BaseUnit"), attrib)


# FMU interfaces ----------------------------------------------------------------------
def _interface(fmu: Path) -> dict:
    """variable name -> fmpy ScalarVariable of an FMU."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu), validate=False)
    return {v.name: v for v in md.modelVariables}


def _split(endpoint, role: str, instances: dict) -> tuple[str, str]:
    if not isinstance(endpoint, str) or "." not in endpoint:
        raise ParameterError(f"connection {role}", endpoint, "must read 'instance.variable'")
    inst, var = endpoint.split(".", 1)
    if inst not in instances:
        raise ParameterError(f"connection {role}", endpoint,
                             f"names no instance of the system (instances: {', '.join(instances)})")
    return inst, var


def _typed(name: str, var, value):
    """``value`` checked against the FMU variable's type; returns the SSV text."""
    t = var.type
    if t == "Real":
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
            raise ParameterError(name, value, "must be a finite real number (FMU variable of type Real)")
        return repr(float(value))
    if t == "Integer":
        if isinstance(value, bool) or not isinstance(value, int) or not -2 ** 31 <= value < 2 ** 31:
            raise ParameterError(name, value, "must be an integer in [-2^31, 2^31) (FMU variable of type Integer)")
        return str(int(value))
    if t == "Boolean":
        if not isinstance(value, bool):
            raise ParameterError(name, value, "must be True or False (FMU variable of type Boolean)")
        return "true" if value else "false"
    if t == "String":
        if not isinstance(value, str):
            raise ParameterError(name, value, "must be a string (FMU variable of type String)")
        return value
    raise ParameterError(name, value, f"has FMU type {t}; SSP export supports {', '.join(_TYPES)}")


def _connector(parent, name: str, kind: str, var, units: dict) -> None:
    c = ET.SubElement(parent, _q("ssd", "Connector"), {"name": name, "kind": kind})
    if var.description:
        c.set("description", var.description)
    attrib = {}
    if var.type == "Real":
        unit = _variable_unit(var)
        base = _base_unit(unit)
        if base is not None:
            units.setdefault(unit, base)
            attrib["unit"] = unit
    ET.SubElement(c, _q("ssc", var.type), attrib)


# writing ---------------------------------------------------------------------------
def write_ssp(system: FmuSystem, path: str | os.PathLike, fmu_dir: str | os.PathLike = "fmus",
              version: str = "2.0", start_time: float | None = None, stop_time: float | None = None,
              step_size: float | None = None) -> Path:
    """Write ``system`` as an SSP package at ``path`` (``.ssp``; atomic) with the FMUs of
    ``fmu_dir`` (``<model>.fmu``, see :func:`brakesqueal.cosim.build.build_fmus`).
    ``version`` '2.0' (default) or '1.0' (what fmpy.ssp validates; same content).
    ``start_time``/``stop_time`` [s] give the DefaultExperiment, ``step_size`` [s] adds
    libcosim's fixed-step annotation to it. Raises ParameterError on a missing FMU, an
    unknown instance, variable or connector, a parameter of the wrong type, an input
    connected twice or a connection that is not output -> input of one type."""
    path = Path(path)
    if version not in SSP_VERSIONS:
        raise ParameterError("version", version, f"must be one of {', '.join(SSP_VERSIONS)}")
    if path.suffix != ".ssp":
        raise ParameterError("path", str(path), "must end in .ssp (libcosim unpacks only .ssp files)")
    for key, value in (("start_time", start_time), ("stop_time", stop_time), ("step_size", step_size)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))
                                  or not math.isfinite(value) or value < 0):
            raise ParameterError(key, value, "must be a finite number >= 0 [s] or None")
    if step_size is not None and step_size <= 0:
        raise ParameterError("step_size", step_size, "must be > 0 [s]")
    if start_time is not None and stop_time is not None and stop_time <= start_time:
        raise ParameterError("stop_time", stop_time, f"must be > start_time = {start_time!r} s")
    if not isinstance(system, FmuSystem):
        raise ParameterError("system", type(system).__name__, "must be an FmuSystem")
    fmu_dir = Path(fmu_dir)

    instances: dict[str, Instance] = {}
    for inst in system.instances:
        if not isinstance(inst, Instance) or not inst.name or "." in inst.name:
            raise ParameterError("instance name", getattr(inst, "name", inst),
                                 "must be a non-empty name without '.' (an Instance)")
        if inst.name in instances:
            raise ParameterError("instance name", inst.name, "must be unique in the system")
        instances[inst.name] = inst
    fmus, interfaces = {}, {}
    for inst in instances.values():
        if inst.model not in fmus:
            fmu = fmu_dir / f"{inst.model}.fmu"
            if not fmu.is_file():
                raise ParameterError("fmu_dir", str(fmu_dir),
                                     f"has no {inst.model}.fmu (model of instance {inst.name!r}); "
                                     "build it with brakesqueal.cosim.build.build_fmus")
            fmus[inst.model] = fmu
            interfaces[inst.model] = _interface(fmu)

    # connections: output -> input of one type, each input fed once
    connectors: dict[str, dict[str, str]] = {name: {} for name in instances}  # var -> kind
    fed: dict[str, str] = {}
    conns = []
    for pair in system.connections:
        if not isinstance(pair, (tuple, list)) or len(pair) != 2:
            raise ParameterError("connection", pair, "must be a pair ('instance.output', 'instance.input')")
        (si, sv), (ei, ev) = _split(pair[0], "start", instances), _split(pair[1], "end", instances)
        svar = interfaces[instances[si].model].get(sv)
        evar = interfaces[instances[ei].model].get(ev)
        if svar is None or svar.causality != "output":
            raise ParameterError("connection start", pair[0], f"must be an output of {instances[si].model}")
        if evar is None or evar.causality != "input":
            raise ParameterError("connection end", pair[1], f"must be an input of {instances[ei].model}")
        if svar.type != evar.type:
            raise ParameterError("connection", f"{pair[0]} -> {pair[1]}",
                                 f"joins a {svar.type} output to a {evar.type} input")
        if pair[1] in fed:
            raise ParameterError("connection end", pair[1], f"is already fed by {fed[pair[1]]}")
        fed[pair[1]] = pair[0]
        connectors[si].setdefault(sv, "output")
        connectors[ei].setdefault(ev, "input")
        conns.append((si, sv, ei, ev))

    ssvs = {}
    units: dict[str, tuple] = {}
    for name, inst in instances.items():
        iface = interfaces[inst.model]
        ps = ET.Element(_q("ssv", "ParameterSet"), {"version": version, "name": f"{name}_parameters"})
        plist = ET.SubElement(ps, _q("ssv", "Parameters"))
        ssv_units: dict[str, tuple] = {}
        for var_name, value in inst.parameters.items():
            full = f"{name}.{var_name}"
            var = iface.get(var_name)
            if var is None or var.causality not in ("parameter", "input"):
                known = [v for v, d in iface.items() if d.causality == "parameter"]
                raise ParameterError(full, value, f"is not a parameter of {inst.model} "
                                                  f"(parameters: {', '.join(known[:12])}{', ...' if len(known) > 12 else ''})")
            text = _typed(full, var, value)
            p = ET.SubElement(plist, _q("ssv", "Parameter"), {"name": var_name})
            attrib = {"value": text}
            if var.type == "Real":
                unit = _variable_unit(var)
                base = _base_unit(unit)
                if base is not None:
                    attrib["unit"] = unit
                    ssv_units.setdefault(unit, base)
            ET.SubElement(p, _q("ssv", var.type), attrib)
            connectors[name].setdefault(var_name, "parameter" if var.causality == "parameter" else "input")
        _units_element(ps, "ssv", ssv_units)
        if len(plist):
            ssvs[name] = ps

    root = ET.Element(_q("ssd", "SystemStructureDescription"),
                      {"version": version, "name": system.name, "generationTool": "brakesqueal"})
    sysel = ET.SubElement(root, _q("ssd", "System"), {"name": system.name})
    elements = ET.SubElement(sysel, _q("ssd", "Elements"))
    for name, inst in instances.items():
        comp = ET.SubElement(elements, _q("ssd", "Component"),
                             {"name": name, "type": _FMU_TYPE, "source": f"resources/{inst.model}.fmu",
                              "implementation": "CoSimulation"})
        if connectors[name]:
            cnode = ET.SubElement(comp, _q("ssd", "Connectors"))
            for var_name, kind in connectors[name].items():
                _connector(cnode, var_name, kind, interfaces[inst.model][var_name], units)
        if name in ssvs:
            bindings = ET.SubElement(comp, _q("ssd", "ParameterBindings"))
            ET.SubElement(bindings, _q("ssd", "ParameterBinding"),
                          {"type": _SSV_TYPE, "source": f"resources/{name}.ssv"})
    if conns:
        cnode = ET.SubElement(sysel, _q("ssd", "Connections"))
        for si, sv, ei, ev in conns:
            ET.SubElement(cnode, _q("ssd", "Connection"),
                          {"startElement": si, "startConnector": sv, "endElement": ei, "endConnector": ev})
    _units_element(root, "ssd", units)
    if start_time is not None or stop_time is not None or step_size is not None:
        exp = ET.SubElement(root, _q("ssd", "DefaultExperiment"))
        if start_time is not None:
            exp.set("startTime", repr(float(start_time)))
        if stop_time is not None:
            exp.set("stopTime", repr(float(stop_time)))
        if step_size is not None:
            ann = ET.SubElement(ET.SubElement(exp, _q("ssd", "Annotations")), _q("ssc", "Annotation"),
                                {"type": "com.opensimulationplatform"})
            alg = ET.SubElement(ann, f"{{{_OSP}}}Algorithm")
            ET.SubElement(alg, f"{{{_OSP}}}FixedStepAlgorithm", {"baseStepSize": repr(float(step_size))})

    with atomic_path(path, param="path") as tmp:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
            zf.writestr(_SSD, _xml_bytes(root))
            for name, ps in ssvs.items():
                zf.writestr(f"resources/{name}.ssv", _xml_bytes(ps))
            for model, fmu in fmus.items():  # already compressed
                zf.write(fmu, f"resources/{model}.fmu", compress_type=zipfile.ZIP_STORED)
    return path


def _xml_bytes(root) -> bytes:
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


# reading ---------------------------------------------------------------------------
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
    raise ParameterError(param_name, tag, f"parameter type not supported (supported: {', '.join(_TYPES)})")


def _parameter_set(ps, where: str, prefix: str = "") -> dict:
    if ps is None or ps.tag != _q("ssv", "ParameterSet"):
        raise ParameterError("parameter set", where, "must hold an ssv:ParameterSet")
    out = {}
    for p in ps.iterfind("ssv:Parameters/ssv:Parameter", NAMESPACES):
        name = p.get("name", "")
        if prefix and name.startswith(prefix):
            name = name[len(prefix):]
        typed = [c for c in p if c.tag.split("}")[-1] in (*_TYPES, "Enumeration", "Binary")]
        if not name or len(typed) != 1:
            raise ParameterError(f"parameter in {where}", name or None, "needs a name and one typed value element")
        out[name] = _value(name, typed[0])
    return out


def _model_identifier(zf: zipfile.ZipFile, source: str, component: str) -> str:
    try:
        data = zf.read(source)
    except KeyError:
        raise ParameterError(f"component {component}", source, "names no file inside the package") from None
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as fmu:
            md = ET.fromstring(fmu.read("modelDescription.xml"))
    except (zipfile.BadZipFile, KeyError, ET.ParseError):
        raise ParameterError(f"component {component}", source, "is not an FMU (no readable modelDescription.xml)") \
            from None
    cs = md.find("CoSimulation")
    if cs is None or not cs.get("modelIdentifier"):
        raise ParameterError(f"component {component}", source, "is not a co-simulation FMU")
    return cs.get("modelIdentifier")


def read_ssp(path: str | os.PathLike) -> FmuSystem:
    """The FmuSystem of an SSP package (as written by :func:`write_ssp`, or any SSP 1.0/2.0
    package of one flat system of FMU components): instances with the model identifier of
    their FMU and their bound parameter values, connections in file order."""
    path = Path(path)
    try:
        zf = zipfile.ZipFile(path)
    except (OSError, zipfile.BadZipFile) as exc:
        raise ParameterError("path", str(path), f"must be an SSP package (zip file): {exc}") from None
    with zf:
        try:
            root = ET.fromstring(zf.read(_SSD))
        except KeyError:
            raise ParameterError("path", str(path), f"is not an SSP package: no {_SSD}") from None
        except ET.ParseError as exc:
            raise ParameterError("path", str(path), f"{_SSD} is not well-formed XML: {exc}") from None
        if root.tag != _q("ssd", "SystemStructureDescription"):
            raise ParameterError(_SSD, root.tag, f"root must be ssd:SystemStructureDescription in {NAMESPACES['ssd']}")
        version = root.get("version", "")
        if not re.fullmatch(r"[12][.][0-9]+(-.*)?", version):
            raise ParameterError(f"{_SSD} version", version, "must be an SSP 1.x or 2.x version")
        sysel = root.find("ssd:System", NAMESPACES)
        if sysel is None:
            raise ParameterError(_SSD, str(path), "has no ssd:System")
        if sysel.find("ssd:Elements/ssd:System", NAMESPACES) is not None:
            raise ParameterError(_SSD, str(path), "has nested systems; only one flat system of FMUs is supported")
        instances, kinds = [], {}
        for comp in sysel.iterfind("ssd:Elements/ssd:Component", NAMESPACES):
            name = comp.get("name", "")
            source = comp.get("source")
            if comp.get("type", _FMU_TYPE) != _FMU_TYPE or not source:
                raise ParameterError(f"component {name}", comp.get("type"), f"must be an FMU ({_FMU_TYPE}) with a source")
            model = _model_identifier(zf, source, name)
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
            kinds[name] = {c.get("name"): c.get("kind") for c in comp.iterfind("ssd:Connectors/ssd:Connector",
                                                                             NAMESPACES)}
            instances.append(Instance(name, model, params))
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
    return FmuSystem(root.get("name") or sysel.get("name", ""), tuple(instances), tuple(conns))
