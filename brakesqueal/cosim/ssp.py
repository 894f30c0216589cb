"""SSP packages of an :class:`~brakesqueal.cosim.system.FmuSystem` (write and read back).

A package (``.ssp``, a zip file) holds

* ``SystemStructure.ssd``: one system whose components are the FMU instances
  (``source="resources/<model>.fmu"``), each with its connectors (type and unit of every
  connected variable and every bound parameter) and one parameter binding, then the
  connections (``startElement.startConnector -> endElement.endConnector``), the units
  and, optionally, the default experiment;
* ``resources/<model>.fmu``: the FMUs, once per model identifier;
* ``resources/<instance>.ssv``: the parameter set (ParameterValues) of each instance,
  with units (SI base-unit exponents, factor) where the FMU variable states one; every
  instance's set has the one name :data:`PARAMETER_SET` (``"parameters"``), the name a
  master that selects parameter sets by name applies (Ecos: ``init(parameter_set=...)``).

Versions. SSP 2.0 keeps the XML namespaces of SSP 1.0 (``http://ssp-standard.org/SSP1/...``)
and only changes the ``version`` attribute (and adds elements that are not used here), so
the files written for ``version="1.0"`` (the default, :data:`DEFAULT_VERSION`) and
``version="2.0"`` differ only in that attribute. The loaders differ on it:

* libcosim (``libcosimpy``) reads the elements by their prefixes ``ssd:``, ``ssc:``,
  ``ssv:`` (boost property tree: prefixes, not namespace URIs) and does not check the
  version: it loads both;
* Ecos (``ecospy``; pugixml, prefixes as well) refuses any version but 1.0 ("Unsupported
  SSP version: '2.0'!", ecos ``src/ecos/ssp/ssp.cpp``);
* ``fmpy.ssp.ssd.read_ssd`` validates the .ssd, and always the referenced .ssv files,
  against its bundled SSP 1.0 schemas, whose version pattern is ``1.x``: it rejects a 2.0
  package even with ``validate=False`` (the .ssv files are validated regardless).

So 1.0 is the default: the version all three read; 2.0 stays available for tools that
want the attribute.

``fmpy.ssp.simulation.simulate_ssp`` runs such a package with restrictions of its own: it
ignores the parameter bindings (parameters go only through its ``parameter_set`` argument,
names ``instance.variable``; it sets Real and Integer values but no Strings, and turns any
Boolean into True), and every connected input is 0.0 at the first step (so the disc's
probe radius, fed by the vibrometers, is 0 m: the disc reads it as "no beam yet").
Ecos applies the bindings of the set it is told (one name, above) after
``fmi2EnterInitializationMode``, exchanges the connections during initialization and then
steps a Jacobi exchange like libcosim's; it takes the step as an argument (it does not read
libcosim's DefaultExperiment annotation): :mod:`.ssp_ecos`.

Parameter names in a parameter set are the FMU variable names (``disc.w[0]`` style names
of the FrictionInterface included), as both loaders apply them to the component they are
bound to.

Modules: this one writes (:func:`write_ssp`), :mod:`.ssp_read` reads (:func:`read_ssp`),
:mod:`.ssp_format` holds the namespaces, file names and units both use.
"""
from __future__ import annotations

import math
import os
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from .._io import atomic_path
from ..errors import ParameterError
from .build import resolve_fmu_dir
from .ssp_format import (
    DEFAULT_VERSION,
    FMU_TYPE,
    NAMESPACES,
    OSP_NAMESPACE,
    PARAMETER_SET,
    SSD_FILE,
    SSP_VERSIONS,
    SSV_TYPE,
    TYPES,
    base_unit,
    qname,
    ssp_units,
    units_element,
    variable_unit,
)
from .ssp_read import read_ssp
from .system import FmuSystem, Instance

__all__ = ["write_ssp", "read_ssp", "SSP_VERSIONS", "DEFAULT_VERSION", "PARAMETER_SET", "NAMESPACES", "ssp_units"]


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
    raise ParameterError(name, value, f"has FMU type {t}; SSP export supports {', '.join(TYPES)}")


def _connector(parent, name: str, kind: str, var, units: dict) -> None:
    c = ET.SubElement(parent, qname("ssd", "Connector"), {"name": name, "kind": kind})
    if var.description:
        c.set("description", var.description)
    attrib = {}
    if var.type == "Real":
        unit = variable_unit(var)
        base = base_unit(unit)
        if base is not None:
            units.setdefault(unit, base)
            attrib["unit"] = unit
    ET.SubElement(c, qname("ssc", var.type), attrib)


# writing ---------------------------------------------------------------------------
def write_ssp(system: FmuSystem, path: str | os.PathLike, fmu_dir: str | os.PathLike | None = None,
              version: str = DEFAULT_VERSION, start_time: float | None = None, stop_time: float | None = None,
              step_size: float | None = None) -> Path:
    """Write ``system`` as an SSP package at ``path`` (``.ssp``; atomic) with the FMUs of
    ``fmu_dir`` (``<model>.fmu``, see :func:`brakesqueal.cosim.build.build_fmus`).
    ``version`` '1.0' (default: what Ecos, fmpy.ssp and libcosim all read) or '2.0' (same
    content; libcosim only).
    ``start_time``/``stop_time`` [s] give the DefaultExperiment, ``step_size`` [s] adds
    libcosim's fixed-step annotation to it. Raises ParameterError on a missing FMU, an
    unknown instance, variable or connector, a parameter of the wrong type, an input
    connected twice or a connection that is not output -> input of one type.

    Parameters
    ----------
    system : FmuSystem
        The instances (model, name, parameters) and their connections.
    path : str or path-like
        The package to write (must end in ``.ssp``); written to a temporary file and renamed.
    fmu_dir : str, path-like or None
        The folder of the FMUs, or None for :func:`brakesqueal.cosim.build.default_fmu_dir`.
    version : str
        SSP version, ``"1.0"`` or ``"2.0"``.
    start_time, stop_time : float or None
        The DefaultExperiment's start and stop [s] (>= 0, stop > start), or None.
    step_size : float or None
        libcosim's fixed communication step [s] (> 0), or None.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    _check_arguments(system, path, version, start_time, stop_time, step_size)
    fmu_dir = resolve_fmu_dir(fmu_dir)
    instances = _instances(system)
    fmus, interfaces = _fmus(instances, fmu_dir)
    connectors, conns = _connections(system, instances, interfaces)
    ssvs = _parameter_sets(instances, interfaces, connectors, version)
    root = _system_structure(system, instances, interfaces, connectors, conns, ssvs, version)
    _default_experiment(root, start_time, stop_time, step_size)
    with atomic_path(path, param="path") as tmp:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
            zf.writestr(SSD_FILE, _xml_bytes(root))
            for name, ps in ssvs.items():
                zf.writestr(f"resources/{name}.ssv", _xml_bytes(ps))
            for model, fmu in fmus.items():  # already compressed
                zf.write(fmu, f"resources/{model}.fmu", compress_type=zipfile.ZIP_STORED)
    return path


def _check_arguments(system, path: Path, version, start_time, stop_time, step_size) -> None:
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


def _instances(system: FmuSystem) -> dict[str, Instance]:
    """name -> Instance, names checked (non-empty, no '.', unique)."""
    instances: dict[str, Instance] = {}
    for inst in system.instances:
        if not isinstance(inst, Instance) or not inst.name or "." in inst.name:
            raise ParameterError("instance name", getattr(inst, "name", inst),
                                 "must be a non-empty name without '.' (an Instance)")
        if inst.name in instances:
            raise ParameterError("instance name", inst.name, "must be unique in the system")
        instances[inst.name] = inst
    return instances


def _fmus(instances: dict, fmu_dir: Path) -> tuple[dict, dict]:
    """(model -> FMU path, model -> interface) of the models the instances use."""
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
    return fmus, interfaces


def _connections(system: FmuSystem, instances: dict, interfaces: dict):
    """Connectors (instance -> {variable: kind}) and connections (start instance, variable,
    end instance, variable): output -> input of one type, each input fed once."""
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
    return connectors, conns


def _parameter_sets(instances: dict, interfaces: dict, connectors: dict, version: str) -> dict:
    """instance -> ssv:ParameterSet of its parameters (typed, with units); adds each bound
    parameter to the instance's connectors."""
    ssvs = {}
    for name, inst in instances.items():
        iface = interfaces[inst.model]
        ps = ET.Element(qname("ssv", "ParameterSet"), {"version": version, "name": PARAMETER_SET})
        plist = ET.SubElement(ps, qname("ssv", "Parameters"))
        ssv_units: dict[str, tuple] = {}
        for var_name, value in inst.parameters.items():
            full = f"{name}.{var_name}"
            var = iface.get(var_name)
            if var is None or var.causality not in ("parameter", "input"):
                known = [v for v, d in iface.items() if d.causality == "parameter"]
                more = ", ..." if len(known) > 12 else ""
                raise ParameterError(full, value, f"is not a parameter of {inst.model} "
                                                  f"(parameters: {', '.join(known[:12])}{more})")
            text = _typed(full, var, value)
            p = ET.SubElement(plist, qname("ssv", "Parameter"), {"name": var_name})
            attrib = {"value": text}
            if var.type == "Real":
                unit = variable_unit(var)
                base = base_unit(unit)
                if base is not None:
                    attrib["unit"] = unit
                    ssv_units.setdefault(unit, base)
            ET.SubElement(p, qname("ssv", var.type), attrib)
            connectors[name].setdefault(var_name, "parameter" if var.causality == "parameter" else "input")
        units_element(ps, "ssv", ssv_units)
        if len(plist):
            ssvs[name] = ps
    return ssvs


def _system_structure(system: FmuSystem, instances: dict, interfaces: dict, connectors: dict, conns: list,
                      ssvs: dict, version: str):
    """The ssd:SystemStructureDescription: components with connectors and parameter
    bindings, connections, units."""
    units: dict[str, tuple] = {}
    root = ET.Element(qname("ssd", "SystemStructureDescription"),
                      {"version": version, "name": system.name, "generationTool": "brakesqueal"})
    sysel = ET.SubElement(root, qname("ssd", "System"), {"name": system.name})
    elements = ET.SubElement(sysel, qname("ssd", "Elements"))
    for name, inst in instances.items():
        comp = ET.SubElement(elements, qname("ssd", "Component"),
                             {"name": name, "type": FMU_TYPE, "source": f"resources/{inst.model}.fmu",
                              "implementation": "CoSimulation"})
        if connectors[name]:
            cnode = ET.SubElement(comp, qname("ssd", "Connectors"))
            for var_name, kind in connectors[name].items():
                _connector(cnode, var_name, kind, interfaces[inst.model][var_name], units)
        if name in ssvs:
            bindings = ET.SubElement(comp, qname("ssd", "ParameterBindings"))
            ET.SubElement(bindings, qname("ssd", "ParameterBinding"),
                          {"type": SSV_TYPE, "source": f"resources/{name}.ssv"})
    if conns:
        cnode = ET.SubElement(sysel, qname("ssd", "Connections"))
        for si, sv, ei, ev in conns:
            ET.SubElement(cnode, qname("ssd", "Connection"),
                          {"startElement": si, "startConnector": sv, "endElement": ei, "endConnector": ev})
    units_element(root, "ssd", units)
    return root


def _default_experiment(root, start_time, stop_time, step_size) -> None:
    """ssd:DefaultExperiment, with libcosim's fixed-step annotation when ``step_size`` is given."""
    if start_time is None and stop_time is None and step_size is None:
        return
    exp = ET.SubElement(root, qname("ssd", "DefaultExperiment"))
    if start_time is not None:
        exp.set("startTime", repr(float(start_time)))
    if stop_time is not None:
        exp.set("stopTime", repr(float(stop_time)))
    if step_size is not None:
        ann = ET.SubElement(ET.SubElement(exp, qname("ssd", "Annotations")), qname("ssc", "Annotation"),
                            {"type": "com.opensimulationplatform"})
        alg = ET.SubElement(ann, f"{{{OSP_NAMESPACE}}}Algorithm")
        ET.SubElement(alg, f"{{{OSP_NAMESPACE}}}FixedStepAlgorithm", {"baseStepSize": repr(float(step_size))})


def _xml_bytes(root) -> bytes:
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)
