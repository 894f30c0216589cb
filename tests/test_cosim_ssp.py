"""SSP packages (brakesqueal.cosim.ssp): write/read round trip, schema conformance, errors,
and the two loaders: fmpy.ssp (read_ssd; simulate_ssp) and libcosim (libcosimpy).

Expected values: the FmuSystem itself (round trip), the SSP 1.0 XSDs bundled with fmpy
(structure; SSP 2.0 keeps their namespaces and elements, only the version differs), the
scenario file scenarios/fig5_5_tuned.toml (parameter values) and SI definitions (units).
"""
import math
import zipfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

from brakesqueal.cosim.build import FMU_SLAVES, build_fmus
from brakesqueal.cosim.ssp import NAMESPACES, read_ssp, ssp_units, write_ssp
from brakesqueal.cosim.system import FmuSystem, Instance, pin_on_disc_system
from brakesqueal.errors import ParameterError

SCHEMA_DIR = Path(__import__("fmpy.ssp", fromlist=["ssd"]).__file__).parent / "schema"


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    """The five FMUs, built once per session into a private folder (not the repo's fmus/,
    which another process may be rebuilding)."""
    out = tmp_path_factory.mktemp("fmus")
    build_fmus(out)
    return out


@pytest.fixture(scope="session")
def system(fig55_scenario):
    return pin_on_disc_system(fig55_scenario)


def with_parameters(system: FmuSystem, name: str, **values) -> FmuSystem:
    inst = tuple(replace(i, parameters={**i.parameters, **values}) if i.name == name else i
                 for i in system.instances)
    return replace(system, instances=inst)


# round trip -----------------------------------------------------------------------
@pytest.mark.validation
@pytest.mark.parametrize("version", ["2.0", "1.0"])
def test_round_trip(system, fmu_dir, tmp_path, version):
    """write_ssp then read_ssp gives the FmuSystem back (instances, models, parameter values
    and types, connections); the FMUs are bundled byte for byte; atomic write."""
    path = write_ssp(system, tmp_path / "sys.ssp", fmu_dir, version=version, start_time=0.0, stop_time=0.3)
    back = read_ssp(path)
    assert back == system  # instances (names, models, parameter values), connections, name
    assert [i.model for i in back.instances] == ["RigDrive", "BrakeDisc", "BrakePin", "FrictionInterface",
                                                 "LaserVibrometer", "LaserVibrometer"]
    # the tricky names survive: FrictionInterface inputs 'disc.w[0]' and array parameters
    assert ("disc.w[0]", "contact.disc.w[0]") in back.connections
    assert back.instance("pin").parameters["frequencies_y[1]"] == 2645.0  # scenario file
    assert back.instance("disc").parameters["tangential_coupling"] is False
    assert back.instance("pin").parameters["elements"] == 60 and type(back.instance("pin").parameters["elements"]) is int
    with zipfile.ZipFile(path) as zf:
        names = set(zf.namelist())
        assert names == {"SystemStructure.ssd", *(f"resources/{m}.fmu" for m in FMU_SLAVES),
                         *(f"resources/{i.name}.ssv" for i in system.instances)}
        for model in FMU_SLAVES:  # FMUs bundled unchanged
            assert zf.read(f"resources/{model}.fmu") == (fmu_dir / f"{model}.fmu").read_bytes()
    assert not list(tmp_path.glob(".*.tmp"))  # atomic write leaves nothing behind


@pytest.mark.validation
def test_round_trip_without_vibrometers(fig55_scenario, fmu_dir, tmp_path):
    """The same round trip for the system without the two LDV instances."""
    s = pin_on_disc_system(fig55_scenario, with_ldv=False)
    assert read_ssp(write_ssp(s, tmp_path / "s.ssp", fmu_dir)) == s


def _xml(path, member):
    with zipfile.ZipFile(path) as zf:
        return zf.read(member)


@pytest.mark.conformance
@pytest.mark.parametrize("version", ["2.0", "1.0"])
def test_files_conform_to_ssp_schemas(system, fmu_dir, tmp_path, version):
    """Every .ssd/.ssv validates against the SSP 1.0 XSDs (fmpy's copies); for 2.0 after
    setting the version attribute to 1.0, the one difference between the two here."""
    path = write_ssp(system, tmp_path / "sys.ssp", fmu_dir, version=version, start_time=0.0, stop_time=0.3,
                     step_size=1e-6)
    ssd = etree.XMLSchema(file=str(SCHEMA_DIR / "SystemStructureDescription.xsd"))
    ssv = etree.XMLSchema(file=str(SCHEMA_DIR / "SystemStructureParameterValues.xsd"))
    members = ["SystemStructure.ssd", *(f"resources/{i.name}.ssv" for i in system.instances)]
    for member in members:
        root = etree.fromstring(_xml(path, member))
        assert root.get("version") == version
        root.set("version", "1.0")
        schema = ssd if member.endswith(".ssd") else ssv
        assert schema.validate(root), (member, schema.error_log)
    raw = _xml(path, "SystemStructure.ssd")
    # libcosim (boost property tree) matches the literal prefixes, not the namespace URIs
    assert b"<ssd:SystemStructureDescription" in raw and b"<ssc:Real" in raw
    assert f'xmlns:ssd="{NAMESPACES["ssd"]}"'.encode() in raw
    assert b"<ssv:ParameterSet" in _xml(path, "resources/disc.ssv")


@pytest.mark.validation
def test_units(system, fmu_dir, tmp_path):
    """SSV units with SI base-unit exponents and factors (SI brochure); none for
    dimensionless values or units with non-integer exponents."""
    path = write_ssp(system, tmp_path / "sys.ssp", fmu_dir)
    root = etree.fromstring(_xml(path, "resources/disc.ssv"))
    ns = NAMESPACES
    unit_of = {p.get("name"): p[0].get("unit") for p in root.iterfind("ssv:Parameters/ssv:Parameter", ns)}
    assert unit_of["youngs_modulus"] == "Pa" and unit_of["density"] == "kg/m^3"
    assert unit_of["poisson_ratio"] is None  # [-]
    base = {u.get("name"): dict(u[0].attrib) for u in root.iterfind("ssv:Units/ssc:Unit", ns)}
    assert base["Pa"] == {"kg": "1", "m": "-1", "s": "-2"}
    assert base["kg/m^3"] == {"kg": "1", "m": "-3"}
    drive = etree.fromstring(_xml(path, "resources/drive.ssv"))
    rpm = drive.find("ssv:Units/ssc:Unit[@name='rev/min']/ssc:BaseUnit", ns)
    assert rpm.get("rad") == "1" and rpm.get("s") == "-1"
    assert float(rpm.get("factor")) == pytest.approx(2 * math.pi / 60, rel=1e-15)
    assert ssp_units("N s/m^2") == ({"kg": 1, "m": -1, "s": -1}, 1.0)
    assert ssp_units("deg")[1] == pytest.approx(math.pi / 180, rel=1e-15)
    assert ssp_units("m kg^0.5") is None and ssp_units("-") is None and ssp_units("furlong") is None
    # connector units in the .ssd are declared in its Units element
    ssd = etree.fromstring(_xml(path, "SystemStructure.ssd"))
    declared = {u.get("name") for u in ssd.iterfind("ssd:Units/ssc:Unit", ns)}
    used = {r.get("unit") for r in ssd.iterfind(".//ssd:Connector/ssc:Real", ns) if r.get("unit")}
    assert used and used <= declared


# errors ---------------------------------------------------------------------------
@pytest.mark.validation
def test_bad_input_is_refused_with_clear_errors(system, fmu_dir, tmp_path):
    """Documented interface: each bad argument or system is refused by name with what is
    allowed, and nothing is written."""
    target = tmp_path / "s.ssp"
    cases = [
        (dict(fmu_dir=tmp_path), "fmu_dir", "no RigDrive.fmu"),
        (dict(version="3.0"), "version", "2.0, 1.0"),
        (dict(path=tmp_path / "s.zip"), "path", ".ssp"),
        (dict(stop_time=-1.0), "stop_time", ">= 0"),
        (dict(system=replace(system, connections=system.connections + (("disc.w[0]", "contact.nope"),))),
         "connection end", "input of FrictionInterface"),
        (dict(system=replace(system, connections=system.connections + (("disc.f_n[0]", "contact.speed"),))),
         "connection start", "output of BrakeDisc"),
        (dict(system=replace(system, connections=system.connections + (("brake.w[0]", "contact.speed"),))),
         "connection start", "names no instance"),
        (dict(system=replace(system, connections=system.connections + (("drive.angle", "contact.speed"),))),
         "connection end", "already fed by drive.speed"),
        (dict(system=with_parameters(system, "disc", colour=1.0)), "disc.colour", "not a parameter of BrakeDisc"),
        (dict(system=with_parameters(system, "disc", tangential_coupling=1.0)), "disc.tangential_coupling",
         "True or False"),
        (dict(system=with_parameters(system, "pin", elements=60.0)), "pin.elements", "integer"),
        (dict(system=with_parameters(system, "disc", thickness=float("nan"))), "disc.thickness", "finite real"),
        (dict(system=replace(system, instances=system.instances + (Instance("disc", "BrakeDisc"),))),
         "instance name", "unique"),
    ]
    for kwargs, name, text in cases:
        args = dict(system=system, path=target, fmu_dir=fmu_dir)
        args.update(kwargs)
        with pytest.raises(ParameterError) as exc:
            write_ssp(args.pop("system"), args.pop("path"), **args)
        assert exc.value.name == name and text in str(exc.value), (name, str(exc.value))
        assert not target.exists() and not list(tmp_path.glob(".*.tmp"))


@pytest.mark.validation
def test_read_refuses_broken_packages(system, fmu_dir, tmp_path):
    """Documented interface: a package with a broken connector, a missing FMU or a bad value
    is refused by name."""
    with pytest.raises(ParameterError, match="zip file"):
        read_ssp(fmu_dir / ".build-stamp.json")
    good = write_ssp(system, tmp_path / "good.ssp", fmu_dir)

    def rewrite(name, member, edit):
        out = tmp_path / name
        with zipfile.ZipFile(good) as src, zipfile.ZipFile(out, "w") as dst:
            for item in src.infolist():
                data = src.read(item)
                if item.filename == member:
                    data = edit(data)
                if data is not None:
                    dst.writestr(item, data)
        return out

    bad = rewrite("conn.ssp", "SystemStructure.ssd",
                  lambda d: d.replace(b'endConnector="speed"', b'endConnector="sped"', 1))
    with pytest.raises(ParameterError, match="is no connector of component"):
        read_ssp(bad)
    missing = rewrite("nofmu.ssp", "resources/BrakePin.fmu", lambda d: None)
    with pytest.raises(ParameterError, match="names no file inside the package") as exc:
        read_ssp(missing)
    assert "resources/BrakePin.fmu" in str(exc.value)
    value = rewrite("value.ssp", "resources/disc.ssv", lambda d: d.replace(b'value="0.15"', b'value="wide"', 1))
    with pytest.raises(ParameterError, match="outer_radius = 'wide' is invalid"):
        read_ssp(value)


# fmpy.ssp ---------------------------------------------------------------------------
@pytest.mark.conformance
def test_fmpy_reads_ssp_1_0(system, fmu_dir, tmp_path):
    """fmpy's SSP reader with validate=True (the SSP 1.0 XSDs) reads our 1.0 package:
    components, sources, connections and every parameter of the FmuSystem."""
    from fmpy.ssp.ssd import read_ssd

    path = write_ssp(system, tmp_path / "sys.ssp", fmu_dir, version="1.0", start_time=0.0, stop_time=0.3)
    ssd = read_ssd(str(path), validate=True)  # validates the .ssd and every .ssv
    assert ssd.version == "1.0" and ssd.name == system.name
    comps = {c.name: c for c in ssd.system.elements}
    assert list(comps) == [i.name for i in system.instances]
    assert comps["disc"].source == "resources/BrakeDisc.fmu"
    assert len(ssd.system.connections) == len(system.connections)
    first = ssd.system.connections[0]
    assert (first.startElement, first.startConnector, first.endElement, first.endConnector) == \
        ("drive", "speed", "disc", "speed")
    for inst in system.instances:
        (binding,) = comps[inst.name].parameterBindings
        (pset,) = binding.parameterValues
        got = {p.name: p.value for p in pset.parameters}
        assert set(got) == set(inst.parameters)
    contact = {p.name: p for p in comps["contact"].parameterBindings[0].parameterValues[0].parameters}
    assert float(contact["normal_stiffness_per_length"].value) == 2.9e9  # scenario file
    assert contact["normal_stiffness_per_length"].unit == "N/m^2"
    assert contact["friction_law"].type == "String" and contact["friction_law"].value == "thesis"


@pytest.mark.validation
def test_fmpy_rejects_ssp_2_0_versions(system, fmu_dir, tmp_path):
    """Documents the conflict in brakesqueal.cosim.ssp: fmpy's bundled SSP 1.0 schemas
    accept versions '1.x' only, and the .ssv files are validated even with validate=False."""
    from fmpy.ssp.ssd import read_ssd

    path = write_ssp(system, tmp_path / "sys.ssp", fmu_dir, version="2.0")
    with pytest.raises(Exception, match="SystemStructureDescription.*'2.0' is not accepted by the pattern"):
        read_ssd(str(path), validate=True)
    with pytest.raises(Exception, match="ParameterSet.*'2.0' is not accepted by the pattern"):
        read_ssd(str(path), validate=False)


@pytest.mark.validation
def test_fmpy_simulates_ssp(fig55_scenario, fmu_dir, tmp_path):
    """fmpy.ssp.simulation.simulate_ssp: parameters only through its parameter_set
    argument (Real/Integer: it cannot set Strings and turns any Boolean into True), and
    every connected input starts at 0.0 (so the disc's probe radius, fed by the LDVs,
    would be 0 m, outside the disc: the system is taken without vibrometers)."""
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd
    from fmpy.ssp.simulation import simulate_ssp

    s = with_parameters(pin_on_disc_system(fig55_scenario, with_ldv=False), "drive", speed_rpm=8.0)
    path = write_ssp(s, tmp_path / "sys.ssp", fmu_dir, version="1.0")
    ssd = read_ssd(str(path))
    pset = ParameterSet(name="bound")
    for comp in ssd.system.elements:
        for p in comp.parameterBindings[0].parameterValues[0].parameters:
            if p.type in ("Real", "Integer"):
                pset.parameters.append(Parameter(name=f"{comp.name}.{p.name}", type=p.type, value=p.value))
    steps = 200
    res = simulate_ssp(str(path), stop_time=steps * 1e-6, step_size=1e-6, parameter_set=pset)
    assert len(res) in (steps, steps + 1)  # fmpy records the end point when round-off leaves it
    for name in res.dtype.names:
        assert np.isfinite(res[name]).all(), name
    # the parameter set reached the drive: 8 rev/min (not the FMU default 4) = 0.8378 rad/s
    assert res["disc.speed"] == pytest.approx(np.full(len(res), 8 * 2 * math.pi / 60), rel=1e-12)
    assert res["pin.static_load"] == pytest.approx(np.full(len(res), 98.0))  # scenario [load]
    # the pin, unloaded at zero modal state, is pushed onto the disc: at the centre node the
    # disc feels f_n = -P < 0 (eq. 4.12) once the pin has arrived, and never a pull (unilateral
    # contact; with the bilateral springs this check used to pass on a tension, f_n > 0 at 10 us)
    assert res["disc.f_n[6]"][-1] < 0
    assert np.all(res["disc.f_n[6]"] <= 0)


# libcosim ---------------------------------------------------------------------------
def _variables(ex, index):
    return {v.name.decode(): v.reference for v in ex.slave_variables(index)}


@pytest.mark.validation
@pytest.mark.parametrize("version", ["2.0", "1.0"])
def test_libcosim_loads_and_runs_ssp(system, fmu_dir, tmp_path, version):
    """libcosim builds the execution from the package (components, parameter sets,
    connections, step size from the DefaultExperiment annotation) and steps it."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    # non-default values, so that applied and ignored parameters differ
    s = with_parameters(with_parameters(system, "drive", speed_rpm=8.0, static_load=50.0), "ldv_line",
                        scan_frequency=25.0)
    path = write_ssp(s, tmp_path / "sys.ssp", fmu_dir, version=version, start_time=0.0, step_size=1e-6)
    ex = CosimExecution.from_ssp_file(str(path))
    assert ex.num_slaves() == 6
    assert sorted(i.name.decode() for i in ex.slave_infos()) == sorted(i.name for i in s.instances)
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    steps = 5
    assert ex.step(steps)
    assert ex.status().current_time == steps * 1000  # ns: the 1 us step of the annotation
    idx = {i.name.decode(): i.index for i in ex.slave_infos()}
    drive, line = _variables(ex, idx["drive"]), _variables(ex, idx["ldv_line"])
    speed, load = obs.last_real_values(idx["drive"], [drive["speed"], drive["load"]])
    assert speed == pytest.approx(8 * 2 * math.pi / 60, rel=1e-12) and load == 50.0
    assert obs.last_string_values(idx["ldv_line"], [line["scan"]]) == [b"line"]  # String parameter
    assert obs.last_real_values(idx["ldv_line"], [line["scan_frequency"]]) == [25.0]
    pin = _variables(ex, idx["pin"])
    assert obs.last_real_values(idx["pin"], [pin["static_load"]]) == [50.0]  # connection drive.load -> pin
    contact = _variables(ex, idx["contact"])
    values = obs.last_real_values(idx["contact"], [contact[k] for k in ("normal_force", "friction_force")])
    assert all(math.isfinite(v) for v in values)

