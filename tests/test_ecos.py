"""Ecos (``ecospy``, NTNU's co-simulation engine) as a third master this package did not write,
and the SSP version every master reads (brakesqueal.cosim.ssp_ecos, cosim.ssp).

Sources of the expected values: the SSP 1.0 XSDs bundled with fmpy and the three masters'
own SSP readers (conformance); the monolithic model of the same scenario and the emulated
plain exchange of tests/test_predictive_contact.py (the predictive package's agreement at
10 us); libcosim, a second implementation of the same fixed-step Jacobi exchange (the
predictive package; the stop); our fmpy master at 1 ms (the stop, as
tests/test_brake_fmu.py::test_stop_under_fmpy_and_libcosim); the same FMUs in one process
(process isolation).
"""

import math
import subprocess
import sys
import zipfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

from brakesqueal.cosim.ssp_ecos import PROXY_MAX_REALS, ecos_available, run_ecos
from brakesqueal.cosim.ssp_format import PARAMETER_SET
from brakesqueal.errors import NumericalError, ParameterError

pytestmark = pytest.mark.skipif(bool(ecos_available()), reason=ecos_available() or "ecospy available")

ROOT = Path(__file__).resolve().parents[1]
STOP = ROOT / "scenarios" / "braking_stop.toml"
SCHEMA_DIR = Path(__import__("fmpy.ssp", fromlist=["ssd"]).__file__).parent / "schema"
H = 1e-5  # [s] the predictive package's step (cosim.ssp_export.DEFAULT_STEP)
RECORD = ("disc.disc_normal_velocity", "contact.normal_force")
STOP_RECORD = ("vehicle.disc_speed", "brake.friction_torque", "brake.vibration_level")


@pytest.fixture(scope="module")
def fmu_dir(private_fmus):
    """The folder of the session's private FMUs (conftest)."""
    return private_fmus["BrakeDisc"].parent


@pytest.fixture(scope="module")
def predictive(fig55_scenario, fmu_dir, tmp_path_factory):
    """The default scenario's package as `brakesqueal export-ssp --interface predictive`
    writes it: default version, step 10 us, vibrometers included."""
    from brakesqueal.cosim.ssp_export import export_ssp

    return export_ssp(fig55_scenario, tmp_path_factory.mktemp("ecos") / "pred.ssp", fmu_dir, interface="predictive")


def _monolithic(sc, stop_time):
    from brakesqueal.assembly.monolithic import simulate

    return simulate(sc.build_system(), replace(sc.simulation_options(False), stop_time=stop_time, sample_rate=1e6))


# the default SSP version: every master reads it ------------------------------------------
@pytest.mark.conformance
def test_default_package_is_ssp_1_0_by_its_schemas(predictive):
    """export-ssp writes SSP 1.0 by default: the .ssd and every .ssv validate unchanged against
    the SSP 1.0 XSDs (fmpy's copies), fmpy's reader validates it (validate=True), and every
    instance's parameter set has the one name Ecos applies at init."""
    from fmpy.ssp.ssd import read_ssd

    ssd = etree.XMLSchema(file=str(SCHEMA_DIR / "SystemStructureDescription.xsd"))
    ssv = etree.XMLSchema(file=str(SCHEMA_DIR / "SystemStructureParameterValues.xsd"))
    with zipfile.ZipFile(predictive) as zf:
        members = [m for m in zf.namelist() if m.endswith((".ssd", ".ssv"))]
        assert len(members) == 7  # the .ssd and six parameter sets
        for member in members:
            root = etree.fromstring(zf.read(member))
            assert root.get("version") == "1.0"
            schema = ssd if member.endswith(".ssd") else ssv
            assert schema.validate(root), (member, schema.error_log)
            if member.endswith(".ssv"):
                assert root.get("name") == PARAMETER_SET
    assert read_ssd(str(predictive), validate=True).version == "1.0"


@pytest.mark.conformance
def test_every_master_reads_the_default_package(predictive, fmu_dir, tmp_path):
    """The three masters' own SSP readers load the default package and step it: Ecos
    (parameters of every instance applied: checked by run_ecos, and the disc's initial state
    here), libcosim, and fmpy.simulate_ssp (with the package's parameter sets handed over,
    as it ignores bindings). Ecos refuses the same content as SSP 2.0 (its version check,
    ecos src/ecos/ssp/ssp.cpp), and behind proxyfmu a system whose disc would be read more
    than PROXY_MAX_REALS values a step."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

    from brakesqueal.cosim.ssp import read_ssp, write_ssp
    from brakesqueal.cosim.ssp_run import run_libcosim

    system = read_ssp(predictive)
    q0 = system.instance("disc").parameters["q0[0]"]
    assert q0 != 0.0  # the static equilibrium
    r = run_ecos(predictive, 3 * H, RECORD + ("disc.q0[0]",))
    assert r.steps == 3 and r.t[-1] == pytest.approx(3 * H, rel=1e-12)
    assert (r.values["disc.q0[0]"] == q0).all()
    lc = run_libcosim(predictive, 3 * H, RECORD)
    assert lc.steps == 3 and np.isfinite(lc.values["contact.normal_force"]).all()
    pset = ParameterSet(name="package")
    for comp in read_ssd(str(predictive)).system.elements:
        for p in comp.parameterBindings[0].parameterValues[0].parameters:
            if p.type in ("Real", "Integer"):
                pset.parameters.append(Parameter(name=f"{comp.name}.{p.name}", type=p.type, value=p.value))
    res = simulate_ssp(str(predictive), stop_time=2.5 * H, step_size=H, parameter_set=pset)
    assert len(res) == 3 and all(np.isfinite(res[n]).all() for n in res.dtype.names)
    v2 = write_ssp(system, tmp_path / "v2.ssp", fmu_dir, version="2.0", step_size=H)
    with pytest.raises(NumericalError, match="Unsupported SSP version: '2.0'"):
        run_ecos(v2, H)
    with pytest.raises(ParameterError, match=f"<= {PROXY_MAX_REALS} variables read per step") as exc:
        run_ecos(predictive, H, proxy=True)
    assert exc.value.name == "disc (proxy)"


# the predictive package under Ecos ----------------------------------------------------------
@pytest.mark.validation
def test_ecos_runs_predictive_package_at_its_step(predictive, fig55_scenario):
    """Ecos (in process, nothing set by hand: parameters, initial state from the package, the
    package's 10 us step) from the static equilibrium at rest, 2 ms (the stick transient of
    the start), against the monolithic model: disc velocity within 0.5 % of its peak and
    the interface's normal force (its value at the end of the step it predicts) within 0.5 %
    of N: the bounds of the emulated plain exchange, of which Ecos' fixed-step algorithm is
    one more implementation (test_predictive_contact.py; measured there 0.16 % / 0.21 %, here
    0.16 % / 0.04 %)."""
    T = 2e-3
    r = run_ecos(predictive, T, RECORD, max_abs={"disc.disc_normal_velocity": 1.0})
    assert not r.diverged and r.steps == 200
    ref = _monolithic(fig55_scenario, T + H)
    peak = np.abs(ref.channels["disc_normal_velocity"]).max()
    dev = np.abs(r.values["disc.disc_normal_velocity"] - np.interp(r.t, ref.t, ref.channels["disc_normal_velocity"]))
    f_dev = np.abs(r.values["contact.normal_force"] - np.interp(r.t + H, ref.t, ref.channels["normal_force"]))
    print(
        f"Ecos + predictive interface, 10 us, 2 ms: disc velocity {dev.max() / peak:.5f} of peak, normal force "
        f"{f_dev.max() / 98.0:.5f} of N, {r.wall_time_s / r.steps * 1e3:.2f} ms wall a step"
    )
    assert dev.max() <= 5e-3 * peak
    assert f_dev.max() <= 5e-3 * 98.0


@pytest.mark.validation
@pytest.mark.slow
def test_ecos_equals_libcosim_on_predictive_package(predictive, fig55_scenario):
    """10 ms of the predictive package under Ecos and under libcosim: the same fixed-step
    Jacobi exchange (every unit steps on the last exchanged values, then the connections
    transfer; both exchange the connections at initialization), so equal to round-off: disc
    velocity within 1e-12 of its peak, normal force within 1e-12 of N (measured over 2 ms
    2e-17 m/s and 4e-13 N); and against the monolithic model within 1 % of the peak and of N,
    the libcosim test's bounds (test_predictive_contact.py; libcosim measured 0.30 %)."""
    from brakesqueal.cosim.ssp_run import run_libcosim

    T = 1e-2
    r = run_ecos(predictive, T, RECORD, max_abs={"disc.disc_normal_velocity": 1.0})
    lc = run_libcosim(predictive, T, RECORD)
    assert r.steps == lc.steps == 1000 and np.abs(r.t - lc.t).max() < 1e-15
    ref = _monolithic(fig55_scenario, T + H)
    peak = np.abs(ref.channels["disc_normal_velocity"]).max()
    dv = np.abs(r.values[RECORD[0]] - lc.values[RECORD[0]]).max()
    df = np.abs(r.values[RECORD[1]] - lc.values[RECORD[1]]).max()
    dev = np.abs(r.values[RECORD[0]] - np.interp(r.t, ref.t, ref.channels["disc_normal_velocity"])).max()
    f_dev = np.abs(r.values[RECORD[1]] - np.interp(r.t + H, ref.t, ref.channels["normal_force"])).max()
    print(
        f"Ecos vs libcosim over 10 ms: {dv:.3g} m/s, {df:.3g} N; vs monolithic {dev / peak:.5f} of peak, "
        f"{f_dev / 98.0:.5f} of N; Ecos {r.wall_time_s:.1f} s wall, {r.cpu_time_s:.1f} s CPU, libcosim "
        f"{lc.wall_time_s:.1f} s wall"
    )
    assert dv <= 1e-12 * peak and df <= 1e-12 * 98.0
    assert dev <= 0.01 * peak and f_dev <= 0.01 * 98.0


# the vehicle-level brake FMU under Ecos ------------------------------------------------------
@pytest.fixture(scope="module")
def stop_1ms(fmu_dir, tmp_path_factory):
    """The braking stop (PinOnDiscBrake + BrakeVehicle) at the 1 ms communication step: its
    scenario, vehicle and SSP package (stop.ssp as `brakesqueal stop` writes it), 0.1 s."""
    from brakesqueal.studies.stop.run import load_stop, write_stop_ssp

    sc, veh = load_stop(STOP)
    veh = replace(veh, communication_step=1e-3)
    return sc, veh, write_stop_ssp(sc, veh, tmp_path_factory.mktemp("stop") / "stop.ssp", fmu_dir, stop_time=0.1)


def _stop_differences(ecos, other: dict) -> dict:
    """Largest difference over the run of each recorded quantity, as a fraction of its
    largest value in ``other`` (arrays at the same step ends)."""
    out = {}
    for name in STOP_RECORD:
        key = name.split(".", 1)[1]
        out[key] = float(np.max(np.abs(ecos.values[name] - other[key])) / np.max(np.abs(other[key])))
    return out


# allowed differences between two fixed-step Jacobi masters on the stop, as a fraction of the
# quantity's largest value: tests/test_brake_fmu.py::test_stop_under_fmpy_and_libcosim (round-off
# moving a Newton iteration: up to newton_tol = 1e-6 N on the nodal forces)
STOP_TOLERANCE = {"disc_speed": 1e-9, "friction_torque": 1e-6, "vibration_level": 1e-5}


@pytest.mark.validation
def test_brake_fmu_under_ecos_at_1ms(stop_1ms):
    """The first 50 ms of the braking stop (60 rev/min, load applied over 20 ms) under Ecos and
    under libcosim from the same stop.ssp at 1 ms: the same Jacobi exchange, the same
    tolerances as libcosim against our master (STOP_TOLERANCE; Ecos measured against libcosim
    0 / 0 / 0 and against our master 7e-14, 8e-11, 9e-8 over 0.1 s, the slow test)."""
    from brakesqueal.studies.stop.run import run_stop_libcosim

    _, veh, ssp = stop_1ms
    T = 0.05
    r = run_ecos(ssp, T, STOP_RECORD)
    assert r.steps == 50 and r.t[-1] == pytest.approx(T)
    lc = run_stop_libcosim(ssp, T, veh.communication_step)
    diff = _stop_differences(r, lc)
    print(f"Ecos vs libcosim, stop at 1 ms over 50 ms: {diff}; Ecos {r.wall_time_s:.2f} s wall")
    for key, rtol in STOP_TOLERANCE.items():
        assert diff[key] <= rtol, key
    assert r.values["vehicle.disc_speed"][-1] < r.values["vehicle.disc_speed"][0]  # the brake's torque decelerates
    assert r.values["brake.friction_torque"][-1] > 1.0  # [N m] the load is on (~1.8 N m)


@pytest.mark.validation
@pytest.mark.slow
def test_brake_fmu_under_ecos_as_under_our_master(stop_1ms, fmu_dir):
    """0.1 s of the stop at 1 ms under Ecos against our fmpy master (run_stop): within the
    tolerances libcosim meets against it (STOP_TOLERANCE, test_brake_fmu.py)."""
    from brakesqueal.studies.stop.run import run_stop

    sc, veh, ssp = stop_1ms
    r = run_ecos(ssp, 0.1, STOP_RECORD)
    ours = run_stop(sc, veh, fmu_dir, stop_time=0.1)["columns"]
    diff = _stop_differences(r, {k: np.asarray(v)[1:] for k, v in ours.items()})
    print(f"Ecos vs our master, stop at 1 ms over 0.1 s: {diff}")
    for key, rtol in STOP_TOLERANCE.items():
        assert diff[key] <= rtol, key


@pytest.mark.validation
def test_run_ecos_refuses_bad_arguments_by_name(stop_1ms):
    """Documented interface: a bad stop time, step, recorded name or bound is refused by name
    before Ecos starts."""
    _, _, ssp = stop_1ms
    cases = [
        (dict(stop_time=0.0), "stop_time"),
        (dict(step=-1e-3), "step"),
        (dict(record=("brake.nope",)), "record"),
        (dict(record=("brake",)), "record"),
        (dict(max_abs={"vehicle.distance": 1.0}), "max_abs"),
    ]
    for kwargs, name in cases:
        args = dict(stop_time=1e-3, record=STOP_RECORD)
        args.update(kwargs)
        with pytest.raises(ParameterError) as exc:
            run_ecos(ssp, **args)
        assert exc.value.name == name, (kwargs, str(exc.value))


# process isolation: FMUs of two builds in one system -------------------------------------------
def _second_build(tmp: Path) -> Path:
    """PinOnDiscBrake built from a copy of the sources that differs by one added module (so
    its bundled brakesqueal has another sha256; cosim/fmu_boot.py), in a fresh interpreter."""
    import shutil

    src = tmp / "src"
    skip = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info")
    shutil.copytree(ROOT / "brakesqueal", src / "brakesqueal", ignore=skip)
    shutil.copytree(ROOT / "python_slaves", src / "python_slaves", ignore=skip)
    shutil.copy(ROOT / "pyproject.toml", src)
    (src / "brakesqueal" / "_second_build.py").write_text('"""Marks a second build of the FMUs."""\n')
    code = (
        "import sys; sys.path.insert(0, sys.argv[1]); import brakesqueal; "
        "assert brakesqueal.__file__.startswith(sys.argv[1]), brakesqueal.__file__; "
        "from brakesqueal.cosim import build; build.ALL_SLAVES = {'PinOnDiscBrake': 'brake_fmu.py'}; "
        "build.build_fmus(sys.argv[2], force=True)"
    )
    subprocess.run([sys.executable, "-c", code, str(src), str(tmp / "b")], check=True, cwd=tmp)
    return tmp / "b" / "PinOnDiscBrake.fmu"


@pytest.mark.validation
@pytest.mark.slow
def test_proxyfmu_runs_fmus_of_two_builds(stop_1ms, fmu_dir, tmp_path):
    """The stop with the vehicle FMU of this build and the brake FMU of a second build: in
    one process the brake refuses to instantiate (cosim/fmu_boot.py: its bundled brakesqueal
    differs from the one already imported), and Ecos in process is refused by run_ecos (Ecos
    itself goes on with an uninstantiated instance); behind Ecos' proxyfmu every FMU runs
    in its own process and the mixed system gives the numbers of the single-build system in
    process (the same arithmetic; measured equal bit for bit over 50 ms; allowed
    STOP_TOLERANCE)."""
    import shutil

    from brakesqueal.cosim.fmu import FmuInstance
    from brakesqueal.studies.stop.run import write_stop_ssp

    sc, veh, single = stop_1ms
    brake_b = _second_build(tmp_path)
    mixed_dir = tmp_path / "mixed"
    mixed_dir.mkdir()
    shutil.copy(fmu_dir / "BrakeVehicle.fmu", mixed_dir)
    shutil.copy(brake_b, mixed_dir)
    assert brake_b.read_bytes() != (fmu_dir / "PinOnDiscBrake.fmu").read_bytes()
    messages = []
    with pytest.raises(Exception, match="instantiate"):  # fmpy's FMICallException carries no detail
        FmuInstance(brake_b, "brake", logger=lambda name, status, msg: messages.append(msg))
    assert any("cannot share one process" in m for m in messages), messages
    T = 0.05
    mixed = write_stop_ssp(sc, veh, tmp_path / "mixed.ssp", mixed_dir, stop_time=T)
    with pytest.raises(NumericalError, match="did not instantiate in this process"):
        run_ecos(mixed, T, STOP_RECORD)
    r = run_ecos(mixed, T, STOP_RECORD, proxy=True)
    ref = run_ecos(single, T, STOP_RECORD)
    diff = _stop_differences(r, {n.split(".", 1)[1]: v for n, v in ref.values.items()})
    print(f"proxyfmu, two builds, vs one build in process: {diff}; {r.wall_time_s:.1f} s wall")
    for key, rtol in STOP_TOLERANCE.items():
        assert diff[key] <= rtol, key
    assert math.isfinite(r.values["brake.friction_torque"][-1]) and r.values["brake.friction_torque"][-1] > 1.0
