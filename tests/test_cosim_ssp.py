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

from brakesqueal.cosim.build import FMU_SLAVES
from brakesqueal.cosim.ssp import NAMESPACES, read_ssp, ssp_units, write_ssp
from brakesqueal.cosim.system import FmuSystem, Instance, pin_on_disc_system
from brakesqueal.errors import ParameterError

SCHEMA_DIR = Path(__import__("fmpy.ssp", fromlist=["ssd"]).__file__).parent / "schema"


@pytest.fixture(scope="session")
def fmu_dir(private_fmus):
    """The folder of the session's private FMUs (not the repo's fmus/, which another
    process may be rebuilding; conftest)."""
    return private_fmus["BrakeDisc"].parent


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
    elements = back.instance("pin").parameters["elements"]
    assert elements == 60 and type(elements) is int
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
        (dict(version="3.0"), "version", "1.0, 2.0"),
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
    # code 5 = thesis (fmpy keeps the text)
    assert contact["friction_law"].type == "Integer" and int(contact["friction_law"].value) == 5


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
    every connected input starts at 0.0 (the system without vibrometers here; the
    delivered package with them: test_fmpy_runs_delivered_package)."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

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
    assert obs.last_integer_values(idx["ldv_line"], [line["scan"]]) == [3]  # Integer code 3 = line
    assert obs.last_real_values(idx["ldv_line"], [line["scan_frequency"]]) == [25.0]
    pin = _variables(ex, idx["pin"])
    assert obs.last_real_values(idx["pin"], [pin["static_load"]]) == [50.0]  # connection drive.load -> pin
    contact = _variables(ex, idx["contact"])
    values = obs.last_real_values(idx["contact"], [contact[k] for k in ("normal_force", "friction_force")])
    assert all(math.isfinite(v) for v in values)



# the package as delivered (brakesqueal export-ssp) -----------------------------------------
@pytest.fixture(scope="session")
def delivered(fig55_scenario, fmu_dir, tmp_path_factory):
    """The default scenario's package as `brakesqueal export-ssp` writes it (SSP 1.0, which
    both loaders read), with the FmuSystem it holds."""
    from brakesqueal.cosim.ssp_export import DEFAULT_STEP, export_ssp

    path = export_ssp(fig55_scenario, tmp_path_factory.mktemp("ssp") / "fig5_5.ssp", fmu_dir, version="1.0",
                      step_size=DEFAULT_STEP["direct"])
    return path, read_ssp(path)


@pytest.fixture(scope="session")
def monolithic_rest(fig55_system, fig55_scenario):
    """The monolithic model (exponential solver) from the static equilibrium at rest, 1 MHz samples, 1 ms."""
    from brakesqueal.assembly.monolithic import simulate

    opts = replace(fig55_scenario.simulation_options(False), stop_time=1e-3, sample_rate=1e6)
    return simulate(fig55_system, opts)


@pytest.mark.validation
def test_delivered_package_holds_state_parameters_and_step(delivered, fig55_scenario, fmu_dir):
    """export-ssp binds every FMU parameter of every instance (the scenario's values, the FMU
    start values for the rest), the initial modal state q0/dq0 of disc and pin equal to the
    static equilibrium our master starts from (linear model of the FMUs, A x + B N = 0,
    cosim.linearize.static_state; velocities 0) and a DefaultExperiment with libcosim's step."""
    from brakesqueal.cosim.build import fmu_paths
    from brakesqueal.cosim.linearize import linear_model_from_fmus, static_state
    from brakesqueal.cosim.ssp_export import DEFAULT_STEP, start_values

    path, system = delivered
    paths = fmu_paths(fmu_dir)
    for inst in system.instances:
        assert set(start_values(paths[inst.model])) <= set(inst.parameters), inst.name
    built = fig55_scenario.build_system()
    nd, npin = built.nd, built.np_
    x0 = static_state(linear_model_from_fmus(pin_on_disc_system(fig55_scenario), paths, 0.0), 98.0)
    disc, pin = system.instance("disc").parameters, system.instance("pin").parameters
    assert np.array([disc[f"q0[{k}]"] for k in range(nd)]) == pytest.approx(x0[:nd], rel=1e-12, abs=0)
    assert np.array([pin[f"q0[{k}]"] for k in range(npin)]) == pytest.approx(x0[2 * nd:2 * nd + npin], rel=1e-12)
    assert np.array([disc[f"dq0[{k}]"] for k in range(nd)]) == pytest.approx(x0[nd:2 * nd], rel=1e-12, abs=1e-15)
    assert disc[f"q0[{nd}]"] == 0.0 and pin[f"dq0[{npin}]"] == 0.0  # unused slots: the FMU start values
    assert system.instance("contact").parameters["normal_stiffness_per_length"] == 2.9e9  # scenario file
    root = etree.fromstring(_xml(path, "SystemStructure.ssd"))
    exp = root.find("ssd:DefaultExperiment", NAMESPACES)
    assert float(exp.get("startTime")) == 0.0 and float(exp.get("stopTime")) == 0.3  # scenario stop time
    step = exp.find(".//{http://opensimulationplatform.com/SSP/OSPAnnotations}FixedStepAlgorithm")
    assert float(step.get("baseStepSize")) == DEFAULT_STEP["direct"] == 1e-6


@pytest.mark.validation
def test_libcosim_runs_delivered_package(delivered, monolithic_rest):
    """libcosim runs the package as delivered (CosimExecution.from_ssp_file, nothing set by
    hand: parameters, initial state and the 1 us step from the package) and agrees with the
    monolithic model from the same static equilibrium over the first 0.5 ms. Tolerance: the
    plain fixed-step master is a Jacobi scheme in which the friction interface's forces lag
    by two steps; its error is first order in H, measured over 1 ms 0.87 % (1 us) and 3.2 %
    (5 us) of the disc-velocity peak, normal force within 0.36 % / 1.2 % of N: allowed 2 % / 1 %."""
    from brakesqueal.cosim.ssp_run import run_libcosim

    path, _ = delivered
    r = run_libcosim(path, 5e-4, ("disc.disc_normal_velocity", "contact.normal_force"),
                     max_abs={"contact.normal_force": 1e4})
    assert not r.diverged and r.steps == 500 and r.t[-1] == pytest.approx(5e-4, rel=1e-12)
    ref = monolithic_rest
    v_ref = np.interp(r.t, ref.t, ref.channels["disc_normal_velocity"])
    f_ref = np.interp(r.t, ref.t, ref.channels["normal_force"])
    peak = np.abs(ref.channels["disc_normal_velocity"]).max()
    print(f"libcosim: disc velocity {np.abs(r.values['disc.disc_normal_velocity'] - v_ref).max() / peak:.4f} of peak, "
          f"normal force {np.abs(r.values['contact.normal_force'] - f_ref).max() / 98:.4f} of N")
    assert np.abs(r.values["disc.disc_normal_velocity"] - v_ref).max() <= 0.02 * peak
    assert np.abs(r.values["contact.normal_force"] - f_ref).max() <= 0.01 * 98.0
    assert r.values["contact.normal_force"][0] == pytest.approx(98.0, rel=0.02)  # starts in equilibrium


@pytest.mark.validation
def test_fmpy_runs_delivered_package(delivered, monolithic_rest):
    """fmpy.ssp.simulation.simulate_ssp runs the whole package (vibrometers included: the
    disc takes the zeroed probe radius of fmpy's first step as 'no beam yet') with the
    package's own parameter sets handed over as fmpy's parameter_set (it ignores the .ssv
    bindings; Strings stay at the FMU defaults, which are the scenario's here). fmpy zeroes
    every connected input for the first step and evaluates the friction interface on the
    previous step's motions, so the bodies start in equilibrium but without their contact
    force for the first two 1 us steps: an impulse 2 N H = 196 uN s, which kicks the disc
    to ~3.9e-4 m/s at the contact centre, 7x the reference's own peak over the window.
    Checked over 60 us against the monolithic run: total normal force within 3 % of N
    (measured 1.5 %), and the disc velocity within 1.5x that kick (the velocity after the
    first two steps) of the reference: fmpy's start, not the FMUs."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

    path, _ = delivered
    pset = ParameterSet(name="package")
    for comp in read_ssd(str(path)).system.elements:
        for p in comp.parameterBindings[0].parameterValues[0].parameters:
            if p.type in ("Real", "Integer"):
                pset.parameters.append(Parameter(name=f"{comp.name}.{p.name}", type=p.type, value=p.value))
    res = simulate_ssp(str(path), stop_time=6e-5, step_size=1e-6, parameter_set=pset)
    for name in res.dtype.names:
        assert np.isfinite(res[name]).all(), name
    t = res["time"] + 1e-6  # fmpy records after each step, stamped with its start time
    ref = monolithic_rest
    later = t > 2e-6
    fn = -sum(res[f"disc.f_n[{h}]"] for h in range(13))  # total normal force on the pin
    f_ref = np.interp(t, ref.t, ref.channels["normal_force"])
    print(f"fmpy: normal force {np.abs(fn - f_ref)[later].max() / 98.0:.4f} of N")
    assert np.abs(fn - f_ref)[later].max() <= 0.03 * 98.0
    v_ref = np.interp(t, ref.t, ref.channels["disc_normal_velocity"])
    kick = abs(res["disc.dw[6]"][1] - v_ref[1])
    assert kick > 3 * np.abs(v_ref).max()  # fmpy's two force-free steps dominate this window
    assert np.abs(res["disc.dw[6]"] - v_ref).max() <= 1.5 * kick
    assert (res["ldv_circular.surface_velocity"][1:] != 0).all()  # the beam is on the disc from the 2nd step


@pytest.mark.conformance
def test_disc_takes_a_zeroed_probe_radius_after_initialization(fmu_dir):
    """FMI 2.0 leaves inputs to the master; fmpy.simulate_ssp zeroes connected inputs for
    its first step. BrakeDisc reads probe_radius = 0 after initialization as 'no beam yet'
    (probe outputs 0, the step succeeds). An off-disc radius is still refused (fmi2Discard
    in a step, and at initialization where the probe outputs are first computed): not
    exercised here, because a refused step in a process in which libcosim has run the same
    FMUs aborts the interpreter at exit (glibc 'corrupted double-linked list'; reported with
    the error-semantics work)."""
    from brakesqueal.cosim.fmu import FmuInstance

    fmu = FmuInstance(fmu_dir / "BrakeDisc.fmu", "disc")
    try:
        fmu.setup(0.0)
        fmu.enter_initialization()
        fmu.exit_initialization()
        fmu.set_parameters({"probe_radius[0]": 0.0, "f_n[6]": -10.0})
        fmu.step(0.0, 1e-6)
        assert fmu.get_real(["probe_velocity[0]", "probe_displacement[0]"]).tolist() == [0.0, 0.0]
        assert fmu.get_real(["probe_velocity[1]"])[0] != 0.0  # the other probe sees the disc move
    finally:
        fmu.close()
