"""Property-based FMU parameters (hypothesis): random values of the Real
parameters, loaded in-process through fmpy with our FMI wrapper. Each case either initializes
and steps with finite outputs, or fmi2ExitInitializationMode returns fmi2Error (not fmi2Fatal)
with one logged line 'FMU: NAME = VALUE is invalid: RANGE'. A value outside the min / max
of the model description (brakesqueal.cosim.metadata, derived from the same component checks)
is always refused naming that variable. Deadline per case: CASE_DEADLINE_S.

Profiles (derandomized, no example database): the default run draws SHORT_EXAMPLES cases over
the FMUs without modal models (FrictionInterface, RigDrive, LaserVibrometer: ~0.1 s each), the
slow tier LONG_EXAMPLES over these and BrakeDisc / BrakePin (a new disc costs seconds).
"""

from __future__ import annotations

import math
import re
import sys
from datetime import timedelta
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import fmi2Error  # noqa: E402

from brakesqueal.cosim import metadata  # noqa: E402
from brakesqueal.cosim.build import build_fmus  # noqa: E402

from test_fmu_errors import Host  # noqa: E402
from test_robustness_inputs import Deadline  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SHORT_EXAMPLES = 8
LONG_EXAMPLES = 150
CASE_DEADLINE_S = 60.0
CHEAP = ("FrictionInterface", "RigDrive", "LaserVibrometer")
ALL = CHEAP + ("BrakeDisc", "BrakePin")
COMMON = dict(
    derandomize=True,
    database=None,
    phases=(Phase.explicit, Phase.generate, Phase.shrink),
    deadline=timedelta(seconds=CASE_DEADLINE_S),
    suppress_health_check=[HealthCheck.too_slow],
)


@pytest.fixture(scope="module")
def unpacked(tmp_path_factory):
    """model identifier -> (model description, extraction folder) of the repository's FMUs
    (`make test` builds them first; rebuilt here only if stale)."""
    fmus = build_fmus(ROOT / "fmus")
    root = tmp_path_factory.mktemp("fmu_property")
    return {k: (read_model_description(str(fmus[k])), extract(str(fmus[k]), unzipdir=str(root / k))) for k in ALL}


def _real_parameters(md) -> list:
    return [
        v
        for v in md.modelVariables
        if v.causality == "parameter" and v.type == "Real" and not v.name.startswith(("q0[", "dq0[", "mistuning_"))
    ]


@st.composite
def cases(draw, idents):
    """(FMU, variable, value): a Real parameter set inside its bounds, just outside, to an
    extreme or a non-finite value (the description is read when drawing)."""
    ident = draw(st.sampled_from(idents))
    return (
        ident,
        draw(st.integers(0, 10**6)),
        draw(st.sampled_from(["inside", "outside", "extreme", "scaled"])),
        draw(st.sampled_from([0.0, -1.0, 1e-300, 1e300, math.nan, math.inf, -math.inf])),
        draw(st.floats(-6.0, 6.0)),
    )


def _value(var, kind: str, extreme: float, exponent: float) -> float | None:
    lo = float(var.min) if var.min is not None else None
    hi = float(var.max) if var.max is not None else None
    start = float(var.start)
    if kind == "inside" and lo is not None and hi is not None:
        return lo + (hi - lo) * (exponent + 6.0) / 12.0
    if kind == "outside" and (lo is not None or hi is not None):
        if lo is not None and (hi is None or exponent < 0):  # "> 0" is written as min = the smallest
            return 0.0 if lo == sys.float_info.min else math.nextafter(lo, -math.inf)  # normal double
        return math.nextafter(hi, math.inf)
    if kind == "scaled":
        return (start if start != 0.0 else 1.0) * 10.0**exponent
    return extreme


def _selecting(ident: str, name: str) -> dict:
    """The choice that makes parameter ``name`` used (and validated): its friction law, or the
    line scan for line_* (circular otherwise), as tests/test_fmu_metadata.py does."""
    if name.startswith("friction."):
        return {"friction_law": metadata.choice_code("FrictionLaw", name.split(".")[1])}
    if ident == "LaserVibrometer" and (name in ("radius", "angle", "scan_frequency") or name.startswith("line_")):
        return {"scan": metadata.choice_code("ScanPattern", "line" if name.startswith("line_") else "circular")}
    return {}


def _check(unpacked, case) -> str:
    ident, pick, kind, extreme, exponent = case
    md = unpacked[ident][0]
    params = _real_parameters(md)
    var = params[pick % len(params)]
    value = _value(var, kind, extreme, exponent)
    lo = float(var.min) if var.min is not None else -math.inf
    hi = float(var.max) if var.max is not None else math.inf
    outside = not (lo <= value <= hi)  # NaN is outside every range
    with Deadline(CASE_DEADLINE_S):
        host = Host(unpacked, ident)
        try:
            host.set(_selecting(ident, var.name))  # a law's (a scan's) parameters are validated when it is selected
            host.set({var.name: value})
            try:
                host.slave.exitInitializationMode()
            except FMICallException as exc:
                assert exc.status == fmi2Error, (var.name, value)
                errors = host.errors()
                assert len(errors) == 1, errors
                assert re.match(rf"^{ident}: \S+ = .+ is invalid: .+$", errors[0]), errors[0]
                if outside:  # an array element may be named by its array (frequencies_y for frequencies_y[0])
                    assert errors[0].startswith((f"{ident}: {var.name} = ", f"{ident}: {var.name.split('[')[0]} = ")), (
                        value,
                        errors[0],
                    )
                return "refused"
            assert not outside, f"{var.name} = {value!r} outside [{lo}, {hi}] was accepted"
            host.step(0.0)
            y = host.outputs()
            assert np.all(np.isfinite(y)), (var.name, value)
            return "ran"
        finally:
            host.free()


def _property(unpacked, idents, examples: int) -> list[str]:
    """Run the property over ``examples`` derandomized cases (the fixture stays out of
    hypothesis' report of a failing case); the outcome of each case ('ran' / 'refused')."""
    outcomes: list[str] = []

    @settings(max_examples=examples, **COMMON)
    @given(case=cases(idents))
    def run(case):
        outcomes.append(_check(unpacked, case))

    run()
    return outcomes


@pytest.mark.validation
def test_random_parameters_initialize_or_are_refused(unpacked):
    """Short budget (SHORT_EXAMPLES derandomized cases, FMUs without modal models): runs with
    finite outputs, or fmi2Error with one line naming variable, value and range; outside min /
    max always refused (expected: the model description's bounds, the documented interface)."""
    outcomes = _property(unpacked, CHEAP, SHORT_EXAMPLES)
    assert outcomes and set(outcomes) <= {"ran", "refused"}


@pytest.mark.validation
@pytest.mark.slow
def test_random_parameters_initialize_or_are_refused_long(unpacked):
    """Long budget (LONG_EXAMPLES derandomized cases, all five rig FMUs): the same property."""
    outcomes = _property(unpacked, ALL, LONG_EXAMPLES)
    assert outcomes and set(outcomes) <= {"ran", "refused"}
