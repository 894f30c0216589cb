"""Standard metadata and coupling routes of the FMUs.

* bounds are the parameter schema's (brakesqueal.schema) that the components validate with:
  every bounded parameter's min / max is exactly where the slave's parameter build starts
  refusing (checked in-process just inside and just outside each bound), and equals its
  Param's fmi_bounds;
* structured friction parameters: one Real per parameter of every friction law
  (brakesqueal.components.friction), start values the laws' defaults;
* DefaultExperiment and documentation/index.html in every FMU;
* first-order hold through fmi2SetRealInputDerivatives (canInterpolateInputs): one FMU step
  equals the component's exact FOH step (components.fmu_units.DiscUnit.step) to round-off;
  order 2 is refused with fmi2Error.

Expected values: the component validation (brakesqueal.components.*, brakesqueal.scenario), the
friction laws' dataclass defaults, the FMI 2.0 standard (Sec. 4.2.1 input derivatives) and
the component code the FMUs delegate to.
"""

import json
import math
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import fmpy
import numpy as np
import pytest

from brakesqueal._defaults import defaults_of
from brakesqueal.components.friction import FRICTION_LAWS
from brakesqueal.cosim import metadata
from brakesqueal.cosim.build import ALL_SLAVES, build_fmus, slaves_dir

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def fmus():
    """The repository's FMUs (`make test` builds them first; rebuilt here only if stale)."""
    return build_fmus(ROOT / "fmus")


def _slave(module: str, cls: str):
    sys.path.insert(0, str(slaves_dir()))
    try:
        mod = __import__(module)
    finally:
        sys.path.remove(str(slaves_dir()))
    return getattr(mod, cls)(instance_name="probe")


SLAVES = {
    "BrakeDisc": ("disc_fmu", "BrakeDisc"),
    "BrakePin": ("pin_fmu", "BrakePin"),
    "FrictionInterface": ("contact_fmu", "FrictionInterface"),
    "RigDrive": ("drive_fmu", "RigDrive"),
    "LaserVibrometer": ("ldv_fmu", "LaserVibrometer"),
    "BrakeVehicle": ("vehicle_fmu", "BrakeVehicle"),
}


@pytest.mark.conformance
@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the plate / beam at extreme trial values
@pytest.mark.parametrize(
    "ident", [pytest.param(k, marks=pytest.mark.slow) if k in ("BrakeDisc", "BrakePin") else k for k in sorted(SLAVES)]
)  # disc / pin: every trial rebuilds the modes, 15-30 s
def test_bounds_are_where_the_validation_refuses(fmus, ident):
    """For every Real parameter with min / max: its own slave (a fresh instance, all else at
    the start values) refuses the next double outside the bound, naming the variable, and
    at the bound itself gives no range error (cross-checks such as 'the contact line lies
    on the disc' are not min / max and may still refuse). PinOnDiscBrake is left out here
    (each accepted value rebuilds the whole system, ~1 s); its bounds come from the same
    component checks. A consistency check of declared and enforced range (its expected values
    are the checks the bounds are made from), not evidence of the ranges themselves: those
    are compared with physics in tests/test_fmu_physical_bounds.py."""
    md = fmpy.read_model_description(str(fmus[ident]))
    slave = _slave(*SLAVES[ident])
    vars_ = {v.name: v for v in slave.vars.values()}
    bounded = [
        v
        for v in md.modelVariables
        if v.type == "Real" and v.causality == "parameter" and (v.min is not None or v.max is not None)
    ]  # the inputs' ranges: tests/test_fmu_inputs.py
    assert bounded
    for v in bounded:
        var = vars_[v.name]
        start = var.getter()
        # a law's (a scan's) parameters are validated when it is selected
        if v.name.startswith("friction."):
            slave.friction_law = v.name.split(".")[1]
        slave.scan = "line" if v.name.startswith("line_") else "circular"
        for bound, outside in ((v.min, -math.inf), (v.max, math.inf)):
            if bound is None:
                continue
            b = float(bound)
            bad = 0.0 if b == sys.float_info.min else math.nextafter(b, outside)
            var.setter(bad)
            slave._parameters_touched = True
            error = slave._check_parameters()
            assert error.startswith(f"probe: {v.name} = "), (v.name, bad, error)
            var.setter(b)
            slave._parameters_touched = True
            # at the bound: no range refusal; a cross-check may still refuse (the contact line off
            # the disc, a bore below 1e-3 of the outer radius), and its rule names the other value
            error = slave._check_parameters()
            rule = error.partition("must be")[2]
            range_refusal = rule.startswith((" >", " in ")) and "=" not in rule
            assert not (error.startswith(f"probe: {v.name} = ") and range_refusal), (v.name, b, error)
        var.setter(start)
    if hasattr(slave, "friction_law"):
        slave.friction_law = "thesis"  # the start value
    slave._parameters_touched = True
    assert slave._check_parameters() == ""


@pytest.mark.conformance
def test_friction_parameters_are_structured(fmus):
    """One tunable Real friction.<law>.<parameter> per field of every friction law, start
    value the law's default (components/friction.py), unit 1; the law an Integer code in
    the order of FRICTION_LAWS; no free 'key = value' String left."""
    for ident, prefix in (("FrictionInterface", ""), ("PinOnDiscBrake", "contact.")):
        md = fmpy.read_model_description(str(fmus[ident]))
        by_name = {v.name: v for v in md.modelVariables}
        assert not any(v.type == "String" and "friction" in v.name for v in md.modelVariables)
        for law, cls in FRICTION_LAWS.items():
            for key, value in defaults_of(cls).items():
                v = by_name[f"{prefix}friction.{law}.{key}"]
                assert (v.type, v.causality, v.variability, v.unit) == ("Real", "parameter", "tunable", "1")
                assert float(v.start) == float(value)
        law = by_name[f"{prefix}friction_law"]
        code = metadata.choice_code("FrictionLaw", "thesis")
        assert int(law.start) == code == list(FRICTION_LAWS).index("thesis") + 1
        assert metadata.choice_text("FrictionLaw") in law.description


@pytest.mark.conformance
@pytest.mark.parametrize("ident", sorted(ALL_SLAVES))
def test_default_experiment_and_documentation(fmus, ident):
    """DefaultExperiment = metadata.EXPERIMENTS (rig: 0.5 us, the step at which explicit
    Jacobi meets the convergence goal, docs/cosim_convergence.md; vehicle level: 1 ms); documentation/index.html
    names every variable with its unit, the host requirements and the licence."""
    with zipfile.ZipFile(fmus[ident]) as zf:
        root = ET.fromstring(zf.read("modelDescription.xml"))
        page = zf.read("documentation/index.html").decode()
    de = root.find("DefaultExperiment")
    assert tuple(float(de.get(k)) for k in ("startTime", "stopTime", "stepSize")) == metadata.experiment_of(ident)
    for sv in root.find("ModelVariables"):
        assert f"<td>{sv.get('name')}</td>" in page
    for text in ("Host requirements", "numpy", "Licence", "MIT", "What it models"):
        assert text in page
    assert ("eq" in page) or ("Sec." in page)  # thesis references


# the FMU side runs in its own process: an FMU refuses to share one with a different
# brakesqueal, and the test process imports the checkout's
_FMU_STEPS = """
import json, sys
import fmpy
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
path, f0, rate, h = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
unzip = fmpy.extract(path)
md = fmpy.read_model_description(unzip)
vr = {v.name: v.valueReference for v in md.modelVariables}
fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName="x")
fmu.instantiate()
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.exitInitializationMode()
state = fmu.getFMUstate()
outs = [vr[f"w[{k}]"] for k in range(13)] + [vr[f"dw[{k}]"] for k in range(13)]
results = []
for r in (rate, 0.0):
    fmu.setFMUstate(state)
    fmu.setReal([vr["f_n[6]"]], [f0])
    fmu.setRealInputDerivatives([vr["f_n[6]"]], [1], [r])
    fmu.doStep(0.0, h)
    results.append(list(fmu.getReal(outs)))
try:
    fmu.setRealInputDerivatives([vr["f_n[6]"]], [2], [1.0])
    order2 = "accepted"
except FMICallException as exc:
    order2 = exc.status
print(json.dumps({"results": results, "order2": order2, "interpolate": md.coSimulation.canInterpolateInputs,
                  "names": [v.name for v in md.modelVariables]}))
"""


@pytest.mark.validation
def test_input_derivatives_give_the_exact_first_order_hold(fmus):
    """BrakeDisc, one 10 us step with f_n[6] = 5 N and df_n[6]/dt = 2e5 N/s set through
    fmi2SetRealInputDerivatives: w, dw equal DiscUnit.step with the same FOH inputs
    (components.fmu_units, the exact modal step the FMU delegates to) to 1e-12 relative,
    and differ from the held force (derivative 0) by far more; order 2 is refused."""
    h, f0, rate = 1e-5, 5.0, 2e5
    run = subprocess.run(
        [sys.executable, "-c", _FMU_STEPS, str(fmus["BrakeDisc"]), repr(f0), repr(rate), repr(h)],
        capture_output=True,
        text=True,
        check=True,
        cwd=tempfile.gettempdir(),
    )
    out = json.loads(run.stdout.strip().splitlines()[-1])
    assert out["interpolate"] and out["order2"] == 3  # fmi2Error
    assert not any(n.startswith(("df_n", "df_t")) for n in out["names"])
    results = [np.array(r) for r in out["results"]]

    disc = _slave("disc_fmu", "BrakeDisc")
    disc._check_parameters()
    disc._start()
    u = disc.unit
    u0, du = np.zeros(26), np.zeros(26)
    u0[6], du[6] = f0, rate
    u.step(0.0, h, u0, du, 0.0, 0.0, 0.0)
    expected = u.outputs()[:26]
    scale = np.abs(expected).max()
    assert scale > 0
    assert np.abs(results[0] - expected).max() <= 1e-12 * scale
    assert np.abs(results[0] - results[1]).max() > 1e-3 * scale  # the rate matters


@pytest.mark.conformance
@pytest.mark.parametrize("ident", sorted(ALL_SLAVES))
def test_bounds_are_the_schema(fmus, ident):
    """Every parameter of every FMU with a Param in the schema (brakesqueal.schema, the tables
    the components validate with) declares exactly that Param's fmi_bounds as min / max, and
    its unit; a parameter without a Param has no min / max (choices: codes 1..n)."""
    md = fmpy.read_model_description(str(fmus[ident]))
    module, cls = ALL_SLAVES[ident][:-3], ident
    slave = _slave(module, cls)
    checked = 0
    for v in md.modelVariables:
        if v.causality != "parameter" or v.type not in ("Real", "Integer") or v.name in slave._choices:
            continue
        param = slave.param_of(v.name)
        lo, hi = param.fmi_bounds() if param is not None else (None, None)
        got = tuple(None if b is None else float(b) for b in (v.min, v.max))
        assert got == tuple(None if b is None else float(b) for b in (lo, hi)), v.name
        if param is not None and v.type == "Real":
            assert v.unit == metadata.UNITS[param.unit][0], v.name
            checked += 1
    assert checked > 0
