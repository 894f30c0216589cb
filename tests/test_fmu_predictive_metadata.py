"""PredictiveFrictionInterface meets the metadata standard of the other FMUs:
structured friction parameters instead of a free 'key = value' String, Integer choice codes,
units and bounds from the parameter schema the components validate with, DefaultExperiment,
documentation. Expected values: the component defaults (components/friction.py, scenario/spec.py),
brakesqueal.cosim.metadata (CHOICES, EXPERIMENTS) and brakesqueal.schema."""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest

fmpy = pytest.importorskip("fmpy")

from brakesqueal._defaults import defaults_of  # noqa: E402
from brakesqueal.components.friction import FRICTION_LAWS  # noqa: E402
from brakesqueal.cosim import metadata  # noqa: E402
from brakesqueal.cosim.build import build_fmus, slaves_dir  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
IDENT = "PredictiveFrictionInterface"


@pytest.fixture(scope="module")
def fmu():
    """The repository's FMU (`make test` builds them first; rebuilt here only if stale)."""
    return build_fmus(ROOT / "fmus")[IDENT]


@pytest.mark.conformance
def test_structured_parameters_units_bounds_and_documentation(fmu):
    """One fixed Real friction.<law>.<parameter> per law field (start: the law's default),
    friction_law and location as Integer codes 1..n, no String but the file names, a unit
    on every Real, min / max from the validation (disc.thickness > 0, Poisson's ratio open
    interval, substep > 0), the 10 us DefaultExperiment, documentation/index.html."""
    md = fmpy.read_model_description(str(fmu))
    by_name = {v.name: v for v in md.modelVariables}
    assert {v.name for v in md.modelVariables if v.type == "String"} == {
        "initialization_error",
        "disc.modal_file",
        "pin.modal_file",
    }
    for law, cls in FRICTION_LAWS.items():
        for key, value in defaults_of(cls).items():
            v = by_name[f"friction.{law}.{key}"]
            assert (v.type, v.causality, v.variability, v.unit) == ("Real", "parameter", "fixed", "1")
            assert float(v.start) == float(value)
    for name, kind in (("friction_law", "FrictionLaw"), ("location", "ContactLocation")):
        v = by_name[name]
        assert (v.type, int(v.min), int(v.max)) == ("Integer", 1, len(metadata.CHOICES[kind]))
        assert metadata.choice_text(kind) in v.description
    assert all(v.unit for v in md.modelVariables if v.type == "Real")
    assert float(by_name["disc.thickness"].min) == sys.float_info.min or float(by_name["disc.thickness"].min) > 0
    assert float(by_name["disc.poisson_ratio"].max) < 0.5
    assert float(by_name["substep"].min) == sys.float_info.min
    assert by_name["friction.thesis.a1"].min is not None
    de = md.defaultExperiment
    assert (float(de.stepSize), float(de.stopTime)) == (1e-5, 0.3) == metadata.experiment_of(IDENT)[2:0:-1]
    with zipfile.ZipFile(fmu) as zf:
        root = ET.fromstring(zf.read("modelDescription.xml"))
        page = zf.read("documentation/index.html").decode()
    assert root.find("UnitDefinitions") is not None
    assert "linear copies of the disc and the pin" in page and "friction.thesis.a1" in page


@pytest.mark.validation
def test_refusals_name_the_fmu_variable():
    """A bad body or friction parameter is refused naming this FMU's own variable
    (disc.thickness, not the disc FMU's thickness; friction.thesis.a1, not the free String)."""
    sys.path.insert(0, str(slaves_dir()))
    try:
        slave = __import__("predictive_contact_fmu").PredictiveFrictionInterface(instance_name="probe")
    finally:
        sys.path.remove(str(slaves_dir()))
    for name, bad in (("disc.thickness", -1.0), ("friction.thesis.a1", -1.0), ("substep", 0.0)):
        var = next(v for v in slave.vars.values() if v.name == name)
        start = var.getter()
        var.setter(bad)
        slave._parameters_touched = True
        assert slave._check_parameters().startswith(f"probe: {name} = "), name
        var.setter(start)
