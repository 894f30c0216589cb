"""Standard conformance of the five FMUs and a second, independent master.

* fmpy's validation (``fmpy.validation.validate_fmu``) is clean;
* the XSD check of fmu-manipulation-toolbox (``fmutool -check``: the FMI 2.0 XSD
  ``fmi2ModelDescription.xsd`` it ships, plus its semantic rules of FMI 2.0.5 §2.2.7-2.2.8)
  is clean; a deliberately broken copy shows the check can fail;
* every Real has a unit declared in UnitDefinitions, and the unit of its physical quantity
  (a hand-written table, for a representative set of variables); the parameters the components
  validate carry min / max, and a value below min is refused at initialization through
  fmpy (all seven FMUs);
* each FMU simulates standalone with fmpy.simulate_fmu and its default parameters;
* libcosim (libcosimpy; times in integer nanoseconds) runs the system of
  ``pin_on_disc_system`` from the FMUs alone (no SSP), and its contact normal force
  follows the monolithic model started from the same state (rest, zero modal state).

Expected values come from the FMI 2.0 standard (schema and rules), the SI units of the
quantities, the FMUs' documented
defaults (python_slaves/*.py) and the monolithic reference model
(brakesqueal.assembly.monolithic, an independent code path for the same equations).
"""

import logging
import math
import sys
import zipfile
from xml.etree import ElementTree as ET

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

from brakesqueal.cosim.build import ALL_SLAVES
from brakesqueal.cosim.system import pin_on_disc_system
from brakesqueal.errors import LENGTH_RANGE

STEP_NS = 1000  # 1 us communication step, in libcosim's integer nanoseconds


@pytest.fixture(scope="session")
def built(private_fmus):
    """The FMUs in the session's private folder (conftest)."""
    return private_fmus


# validation -----------------------------------------------------------------------
@pytest.mark.conformance
@pytest.mark.parametrize("ident", sorted(ALL_SLAVES))
def test_fmpy_validation_is_clean(built, ident):
    """fmpy's validate_fmu (the FMI 2.0 model description rules as fmpy implements them)."""
    assert validate_fmu(str(built[ident])) == []


class _Errors(logging.Handler):
    def __init__(self):
        super().__init__(logging.ERROR)
        self.messages = []

    def emit(self, record):
        self.messages.append(record.getMessage())


def toolbox_check(fmu_path):
    """fmu-manipulation-toolbox's checks as ``fmutool -input X -check`` runs them:
    (FMI version the XSD check found, semantic errors, all error messages logged)."""
    from fmu_manipulation_toolbox.checker import OperationGenericCheck, OperationSemanticCheck
    from fmu_manipulation_toolbox.operations import FMU

    handler = _Errors()
    log = logging.getLogger("fmu_manipulation_toolbox")
    log.addHandler(handler)
    try:
        xsd, semantic = OperationGenericCheck(), OperationSemanticCheck()
        with FMU(str(fmu_path)) as fmu:
            fmu.apply_operation(xsd)
            fmu.apply_operation(semantic)
    finally:
        log.removeHandler(handler)
    return xsd.compliant_with_version, semantic.errors, handler.messages


@pytest.mark.conformance
@pytest.mark.parametrize("ident", sorted(ALL_SLAVES))
def test_toolbox_xsd_check_is_clean(built, ident):
    """fmutool -check: the FMI 2.0 XSD and the semantic rules of FMI 2.0.5 Sec. 2.2.7-2.2.8."""
    version, semantic, messages = toolbox_check(built[ident])
    assert messages == []
    assert version == "2.0"  # validated against the FMI 2.0 XSD
    assert semantic == []


@pytest.mark.conformance
def test_toolbox_check_catches_a_broken_description(built, tmp_path):
    """Negative control (a copy edited here, not a build product): an unknown causality
    violates the XSD (enumeration of causality) and the semantic rules (FMI 2.0 §2.2.7)."""
    src = built["RigDrive"]
    broken = tmp_path / "RigDrive.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(broken, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                assert 'causality="input"' not in text  # RigDrive has no inputs
                text = text.replace('causality="output"', 'causality="sideways"', 1)
                data = text.encode()
            zout.writestr(item, data)
    version, semantic, messages = toolbox_check(broken)
    assert version is None
    assert any("sideways" in m for m in messages)
    assert any("unknown causality 'sideways'" in e for e in semantic)


# standard metadata --------------------------------------------------
def _description(path):
    with zipfile.ZipFile(path) as zf:
        return ET.fromstring(zf.read("modelDescription.xml"))


@pytest.mark.conformance
@pytest.mark.parametrize("ident", sorted(ALL_SLAVES))
def test_every_real_has_a_declared_unit(built, ident):
    """FMI 2.0 Sec. 2.2.2 / 2.2.7: every Real carries ``unit``, defined in UnitDefinitions,
    with a BaseUnit of SI exponents where one exists; display units are defined under it.
    Which unit each quantity has: test_units_are_those_of_the_physical_quantities."""
    root = _description(built[ident])
    units = {u.get("name"): u for u in root.find("UnitDefinitions")}
    reals = [(sv, sv.find("Real")) for sv in root.find("ModelVariables") if sv.find("Real") is not None]
    assert reals
    for sv, real in reals:
        unit = real.get("unit")
        assert unit in units, sv.get("name")
        if real.get("displayUnit"):
            assert real.get("displayUnit") in {d.get("name") for d in units[unit].iter("DisplayUnit")}
    if "m" in units:
        assert units["m"].find("BaseUnit").attrib == {"m": "1"}
    if "rad/s" in units:  # rev/min display: 60 / (2 pi) rev/min per rad/s
        (rpm,) = [d for d in units["rad/s"].iter("DisplayUnit") if d.get("name") == "rev/min"]
        assert float(rpm.get("factor")) == pytest.approx(60.0 / (2.0 * math.pi), rel=1e-15)


# the SI unit of each quantity, written down from what it is (not read from the FMU): a
# representative set of parameters, inputs and outputs of every FMU. Modal coordinates of
# mass-normalised shapes (q = sqrt(m) x) are m kg^0.5; stiffness and damping of the contact
# line are per unit length (N/m / m, N s/m / m); friction-law parameters act on the normalised
# velocity V = V_rel / V0 (components.friction) and are dimensionless
_BODY = {"youngs_modulus": "Pa", "density": "kg/m^3", "poisson_ratio": "1", "max_frequency": "Hz"}
_CONTACT = {
    "radius": "m",
    "normal_stiffness_per_length": "N/m^2",
    "normal_damping_per_length": "N s/m^2",
    "inclination_deg": "deg",
    "min_reference_speed": "m/s",
    "friction.thesis.a1": "1",
    "friction.stribeck.stribeck_velocity": "1",
    "normal_force": "N",
    "friction_force": "N",
    "friction_coefficient": "1",
    "relative_velocity": "m/s",
    "f_n[0]": "N",
    "f_t[0]": "N",
}
UNITS = {
    "BrakeDisc": {
        **_BODY,
        "outer_radius": "m",
        "thickness": "m",
        "damping_ratio": "1",
        "mistuning_mass[0]": "kg",
        "mistuning_angle_deg[0]": "deg",
        "contact_radius": "m",
        "q0[0]": "m kg^0.5",
        "dq0[0]": "m/s kg^0.5",
        "f_n[0]": "N",
        "speed": "rad/s",
        "acceleration": "rad/s^2",
        "angle": "rad",
        "w[0]": "m",
        "dw[0]": "m/s",
        "probe_velocity[0]": "m/s",
        "compliance_step": "s",
    },
    "BrakePin": {
        **_BODY,
        "length": "m",
        "frequencies_y[0]": "Hz",
        "damping_y[0]": "1",
        "carriage_mass": "kg",
        "inclination_deg": "deg",
        "q[0]": "m kg^0.5",
        "f_x[0]": "N",
        "static_load": "N",
        "u_x[0]": "m",
        "du_y[0]": "m/s",
    },
    "FrictionInterface": {
        **_CONTACT,
        "disc.w[0]": "m",
        "pin.du_x[0]": "m/s",
        "speed": "rad/s",
        "mu[0]": "1",
        "friction_damping[0]": "N s/m",
        "disc_surface_speed": "m/s",
        "nodes_in_contact": "1",
    },
    "PredictiveFrictionInterface": {
        **_CONTACT,
        "disc.q[0]": "m kg^0.5",
        "pin.dq[0]": "m/s kg^0.5",
        "substep": "s",
        "static_load": "N",
        "disc.youngs_modulus": "Pa",
    },
    "RigDrive": {
        "speed_rpm": "rev/min",
        "static_load": "N",
        "speed": "rad/s",
        "acceleration": "rad/s^2",
        "angle": "rad",
        "load": "N",
    },
    "LaserVibrometer": {
        "radius": "m",
        "angle": "rad",
        "scan_frequency": "Hz",
        "noise_std": "m/s",
        "surface_velocity": "m/s",
        "beam_radius": "m",
        "measured_velocity": "m/s",
    },
    "BrakeVehicle": {
        "mass": "kg",
        "wheel_radius": "m",
        "initial_speed": "m/s",
        "friction_torque": "N m",
        "vehicle_speed": "m/s",
        "distance": "m",
        "vehicle_acceleration": "m/s^2",
        "wheel_speed": "rad/s",
        "normal_load_rate": "N/s",
    },
    "PinOnDiscBrake": {
        "disc.youngs_modulus": "Pa",
        "pin.density": "kg/m^3",
        "contact.normal_stiffness_per_length": "N/m^2",
        "max_step": "s",
        "squeal_threshold": "m/s",
        "hold_speed": "rad/s",
        "disc_speed": "rad/s",
        "normal_load": "N",
        "friction_torque": "N m",
        "vibration_level": "m/s",
        "vibration_level_db": "dB",
        "squeal_frequency": "Hz",
        "contact_loss_fraction": "1",
    },
    # contact stiffness and damping of the area contact are per unit area (N/m / m^2, N s/m / m^2)
    "DiscBrake": {
        "disc.youngs_modulus": "Pa",
        "pad.friction_material.density": "kg/m^3",
        "contact.normal_stiffness_per_area": "N/m^3",
        "contact.normal_damping_per_area": "N s/m^3",
        "support.piston_stiffness": "N/m",
        "support.piston_diameter": "m",
        "pad.angle_span_deg": "deg",
        "load.pressure": "Pa",
        "wheel_speed": "rad/s",
        "brake_pressure": "Pa",
        "brake_pressure_rate": "Pa/s",
        "piston_force": "N",
        "friction_torque": "N m",
        "vibration_level_db": "dB",
        "squeal_frequency": "Hz",
    },
}


@pytest.mark.validation
@pytest.mark.parametrize("ident", sorted(ALL_SLAVES))
def test_units_are_those_of_the_physical_quantities(built, ident):
    """Expected: the table UNITS above, written from what each quantity is (SI; the
    dimensionless ones '1'), for a representative set of each FMU's variables."""
    md = fmpy.read_model_description(str(built[ident]))
    got = {v.name: v.unit for v in md.modelVariables if v.type == "Real"}
    assert len(UNITS[ident]) >= 6
    for name, unit in UNITS[ident].items():
        assert got[name] == unit, name


# parameters whose physics bounds them (components' validation: > 0, >= 0, ranges); the
# LDV's scan_frequency is signed for a circular scan (> 0 only for a line scan): no bound
BOUNDED = {
    "BrakeDisc": (
        "thickness",
        "outer_radius",
        "inner_radius",
        "youngs_modulus",
        "density",
        "poisson_ratio",
        "damping_ratio",
        "contact_radius",
    ),
    "BrakePin": ("length", "width", "depth", "youngs_modulus", "density", "carriage_mass", "inclination_deg"),
    "FrictionInterface": (
        "radius",
        "normal_stiffness_per_length",
        "normal_damping_per_length",
        "inclination_deg",
        "min_reference_speed",
        "friction.thesis.eta",
    ),
    "RigDrive": ("speed_rpm", "static_load"),
    "LaserVibrometer": ("radius", "line_start_radius", "noise_std"),
    "PinOnDiscBrake": (
        "disc.thickness",
        "pin.length",
        "contact.normal_stiffness_per_length",
        "max_step",
        "sample_interval",
        "hold_speed",
    ),
    "BrakeVehicle": ("mass", "wheel_radius", "initial_speed", "gear_ratio"),
    "DiscBrake": (
        "disc.thickness",
        "pad.friction_thickness",
        "contact.normal_stiffness_per_area",
        "support.piston_diameter",
        "load.pressure",
        "max_step",
        "sample_interval",
    ),
}


@pytest.mark.conformance
@pytest.mark.parametrize("ident", sorted(BOUNDED))
def test_bounded_parameters_carry_min_max(built, ident):
    """min / max on the parameters the components validate (expected: the component checks,
    e.g. disc thickness > 0, Poisson's ratio in (-1, 0.5), inclination in [-89, 89] deg);
    every start value lies inside; choices are Integer codes 1..n."""
    md = fmpy.read_model_description(str(built[ident]))
    by_name = {v.name: v for v in md.modelVariables}
    for name in BOUNDED[ident]:
        v = by_name[name]
        assert v.min is not None or v.max is not None, name
    for v in md.modelVariables:
        if v.start is not None and v.type in ("Real", "Integer") and v.causality == "parameter":
            assert v.min is None or float(v.start) >= float(v.min), v.name
            assert v.max is None or float(v.start) <= float(v.max), v.name
    if ident == "BrakeDisc":
        # thickness within the stated body-dimension range (errors.LENGTH_RANGE, checked by the plate)
        assert (float(by_name["thickness"].min), float(by_name["thickness"].max)) == LENGTH_RANGE
        assert (float(by_name["poisson_ratio"].min), float(by_name["poisson_ratio"].max)) == (
            math.nextafter(-1.0, 0.0),
            math.nextafter(0.5, 0.0),
        )
    if ident == "FrictionInterface":
        law = by_name["friction_law"]
        assert law.type == "Integer" and (int(law.min), int(law.max)) == (1, 5)


def _below_min(v):
    lo = float(v.min)
    return 0.0 if lo == sys.float_info.min else math.nextafter(lo, -math.inf)


@pytest.mark.conformance
@pytest.mark.parametrize("ident", sorted(BOUNDED))
def test_a_value_below_min_is_refused_before_running(built, ident):
    """Through the tool (fmpy.simulate_fmu): the first bounded parameter of BOUNDED set just
    below its min (for '> 0': 0.0) makes the FMU refuse at initialization (fmi2Error with
    the variable named, FMI 2.0 Sec. 4.2.3), so fmpy raises and no step is taken."""
    md = fmpy.read_model_description(str(built[ident]))
    v = next(x for x in md.modelVariables if x.name == BOUNDED[ident][0])
    messages = []
    with pytest.raises(Exception, match="fmi2ExitInitializationMode"):
        fmpy.simulate_fmu(
            str(built[ident]),
            stop_time=1e-5,
            output_interval=1e-5,
            start_values={v.name: _below_min(v)},
            logger=lambda *a: messages.append(a),
        )
    assert any(v.name.encode() in m[-1] and m[2] == 3 for m in messages)


# standalone simulation --------------------------------------------------------------
def _simulate(path, stop_time=5e-5, step=1e-5, **kw):
    messages = []
    res = fmpy.simulate_fmu(
        str(path), stop_time=stop_time, output_interval=step, logger=lambda *a: messages.append(a), **kw
    )
    errors = [m for m in messages if m[2] >= 3]  # fmi2Error and worse
    assert errors == []
    assert len(res) == round(stop_time / step) + 1
    for col in res.dtype.names:
        if res.dtype[col].kind == "f":
            assert np.all(np.isfinite(res[col])), col
    return res


@pytest.mark.validation
def test_drive_defaults(built):
    """Documented defaults (drive_fmu.py): speed, acceleration, load and the exact angle."""
    res = _simulate(built["RigDrive"])
    # defaults (drive_fmu.py): 4 rev/min constant, 98 N dead weight
    assert res["speed"] == pytest.approx(np.full(len(res), 4 * 2 * math.pi / 60), rel=1e-12)
    assert np.all(res["acceleration"] == 0.0) and np.all(res["load"] == 98.0)
    assert res["angle"] == pytest.approx(res["time"] * 4 * 2 * math.pi / 60, rel=1e-12, abs=1e-15)


@pytest.mark.validation
def test_disc_defaults_stay_at_rest(built):
    """Zero modal state, zero forces (defaults): a linear system at rest stays at rest."""
    res = _simulate(built["BrakeDisc"], output=["w[6]", "dw[6]", "probe_velocity[0]", "n_modes"])
    assert np.all(res["w[6]"] == 0.0) and np.all(res["dw[6]"] == 0.0) and np.all(res["probe_velocity[0]"] == 0.0)
    assert res["n_modes"][-1] > 0


@pytest.mark.validation
def test_pin_defaults_move_under_the_load(built):
    """The pin's static_load input defaults to 98 N (pin_fmu.py): starting from zero modal
    state with no contact force, the pin tip accelerates along the load."""
    res = _simulate(built["BrakePin"])
    moving = [c for c in res.dtype.names if c.startswith("du_x[")]
    assert moving and max(abs(res[c][-1]) for c in moving) > 0.0


@pytest.mark.validation
def test_contact_defaults_have_no_force(built):
    """All motions 0 (defaults): no compression, no contact force at any node."""
    res = _simulate(built["FrictionInterface"], output=["normal_force", "friction_force", "f_n[0]", "f_n[6]"])
    for col in ("normal_force", "friction_force", "f_n[0]", "f_n[6]"):
        assert np.all(res[col] == 0.0), col


@pytest.mark.validation
def test_vibrometer_defaults(built):
    """Noise-free by default: the measured velocity equals the (zero) surface velocity."""
    res = _simulate(built["LaserVibrometer"])
    assert np.all(res["measured_velocity"] == 0.0)
    assert np.all(np.isfinite(res["beam_radius"])) and np.all(res["beam_radius"] > 0)


# libcosim ---------------------------------------------------------------------------
def libcosim_execution(system, fmus, step_ns=STEP_NS):
    """A libcosim execution of ``system`` built from the FMUs directly (no SSP): one local
    slave per instance, the parameters as initial values, the connections as given."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_step_size(step_ns)
    index, refs = {}, {}
    for inst in system.instances:
        i = ex.add_local_slave(CosimLocalSlave(str(fmus[inst.model]), inst.name))
        index[inst.name] = i
        refs[inst.name] = {v.name.decode(): (v.reference, v.type) for v in ex.slave_variables(i)}
        for name, value in inst.parameters.items():
            ref, kind = refs[inst.name][name]
            if kind == CosimVariableType.STRING.value:
                ok = ex.string_initial_value(i, ref, value)
            elif kind == CosimVariableType.BOOLEAN.value:
                ok = ex.boolean_initial_value(i, ref, value)
            elif kind == CosimVariableType.INTEGER.value:
                ok = ex.integer_initial_value(i, ref, value)
            else:
                ok = ex.real_initial_value(i, ref, float(value))
            assert ok, f"{inst.name}.{name}"
    for start, end in system.connections:
        (si, sv), (ei, ev) = start.split(".", 1), end.split(".", 1)
        status = ex.connect_real_variables(index[si], refs[si][sv][0], index[ei], refs[ei][ev][0])
        assert status == 0, f"{start} -> {end}"  # libcosimc: 0 success, -1 failure
    return ex, index, refs


def run_normal_force(ex, index, refs, steps):
    """Step ``steps`` times; the contact FMU's normal_force (sum over nodes) and the
    smallest nodal force after each step, and every real output of the contact and pin."""
    from libcosimpy.CosimObserver import CosimObserver

    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    c = index["contact"]
    wanted = [refs["contact"][k][0] for k in ("normal_force", "min_node_normal_force")]
    outputs = {name: [r for r, kind in refs[name].values() if kind == 0] for name in ("contact", "pin", "disc")}
    rows, finite = [], True
    for _ in range(steps):
        assert ex.step(1)
        rows.append(obs.last_real_values(c, wanted))
    for name, vrs in outputs.items():
        finite &= all(math.isfinite(v) for v in obs.last_real_values(index[name], vrs))
    return np.array(rows), finite


@pytest.fixture(scope="module")
def monolithic_from_rest(fig55_scenario):
    """The monolithic model from the FMUs' default start (zero modal state, load applied
    at t = 0), sampled at the communication points (1 us), 2 ms."""
    from brakesqueal.assembly.monolithic import SimulationOptions, simulate

    ps = fig55_scenario.build_system()
    res = simulate(
        ps, SimulationOptions(stop_time=2e-3, sample_rate=1e6, chunks=4, progress=False), x0=np.zeros(2 * ps.n)
    )
    q0 = ps.static_equilibrium()
    static = ps.contact_state(0.0, q0, np.zeros_like(q0)).normal_force.sum()
    return res.channels["normal_force"], static


@pytest.mark.validation
def test_libcosim_runs_the_five_fmus_connected(fig55_scenario, built, monolithic_from_rest):
    """libcosim's fixed-step master (explicit, zero-order hold) at 1 us for 2 ms.

    Measured: the sum of the nodal normal forces rises from 0 to
    173 N at ~1.8 ms (the dead weight applied suddenly: the lowest coupled mode is 240 Hz,
    so 2 ms is half a period and the peak is near twice the static 98.96 N), and differs
    from the monolithic run by at most 0.27 N; over 20 ms it oscillates about the static
    value (window mean 99.4 N after the first period; max deviation from monolithic
    0.9 N). At 10 us the same explicit coupling diverges (-3.6 kN at 10 ms, 5.8e7 N by
    20 ms), at 100 us faster (400 N at 5 ms, 2.5e4 N at 10 ms, 9e7 N at 20 ms). The bound used here, 1 % of the peak,
    is the first-order (O(h)) coupling lag measured here with margin; a wrong parameter, a missing or swapped
    connection, or a lost load gives errors of tens of newtons."""
    mono, static = monolithic_from_rest
    system = pin_on_disc_system(fig55_scenario)
    ex, index, refs = libcosim_execution(system, built)
    steps = 2000
    forces, finite = run_normal_force(ex, index, refs, steps)
    assert ex.status().current_time == steps * STEP_NS
    assert finite and np.isfinite(forces).all()
    nf = forces[:, 0]
    assert static == pytest.approx(98.0 / math.cos(math.radians(8.0)), rel=1e-9)  # axial balance N / cos(alpha)
    # the load reaches the contact: positive and growing once the pin has moved (50 us)
    assert np.all(nf[50:] > 0) and nf[-1] > 0.5 * static
    assert forces[50:, 1].min() > 0  # every node in contact
    # and it follows the monolithic model from the same start (sample k: t = (k+1) us)
    ref = mono[1 : steps + 1]
    peak = np.abs(ref).max()
    assert peak > 1.5 * static  # the dynamic overshoot of the suddenly applied load
    assert np.abs(nf - ref).max() < 0.01 * peak


@pytest.mark.validation
@pytest.mark.slow
def test_libcosim_ssp_execution_equals_direct_execution(fig55_scenario, built, tmp_path):
    """The execution libcosim builds from our SSP package is the same system as the one
    built here from the FmuSystem: bit-identical contact forces over 300 steps."""
    from libcosimpy.CosimExecution import CosimExecution

    from brakesqueal.cosim.ssp import write_ssp

    system = pin_on_disc_system(fig55_scenario)
    steps = 300
    direct, _ = run_normal_force(*libcosim_execution(system, built), steps)
    path = write_ssp(system, tmp_path / "sys.ssp", built["RigDrive"].parent, step_size=STEP_NS * 1e-9)
    ex = CosimExecution.from_ssp_file(str(path))
    index = {i.name.decode(): i.index for i in ex.slave_infos()}
    refs = {name: {v.name.decode(): (v.reference, v.type) for v in ex.slave_variables(i)} for name, i in index.items()}
    from_ssp, finite = run_normal_force(ex, index, refs, steps)
    assert finite
    assert np.array_equal(from_ssp, direct)
    assert direct[-1, 0] > 0
