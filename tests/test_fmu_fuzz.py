"""The seeded fuzz of FMI 2.0 call sequences (``tests/fmu_fuzz.py``) on all nine FMUs, and the
shortest sequences of what it found, as regression cases.

Expected by the FMI 2.0 standard (Sec. 2.1.3 status codes, Sec. 4.2.4 state machine) and our
documented error semantics (docs/fmus.md, "Errors"): no crash and no hang of the host, no
fmi2Fatal but after an earlier one of the same instance, every fmi2Discard / fmi2Error with a
logged message naming the variable of the call (or, without variables, the function or its
argument). Every sequence runs in a worker process (a segfault is counted, not fatal to
pytest); a sequence silent for the timeout is a hang.
"""

from __future__ import annotations

import pytest

pytest.importorskip("fmpy")
from fmpy import read_model_description  # noqa: E402
from fmu_fuzz import FMUS, run_fuzz, run_items  # noqa: E402

TIMEOUT = 120.0  # s a sequence may take on a loaded machine before it counts as a hang

# the shortest sequences of the fuzz's findings (shrunk by `fmu_fuzz.py --shrink FMU:INDEX`);
# variables by name. Each failed before the fix named.
REGRESSIONS = {
    # wrong state: the refusal named the function only, not the variable (wrapper, wrong_state_of)
    "get before initialization": ("RigDrive", [["instantiate"], ["get_real", ["speed"]], ["free"]]),
    # a NULL string: the refusal did not name the variable (wrapper, fmi2SetString)
    "NULL string": ("RigDrive", [["instantiate"], ["set_string", ["profile"], [None]], ["free"]]),
    # 1e11 sub-steps: a hang (refused now: at most max_internal_steps internal steps a call)
    "huge predictive step": (
        "PredictiveFrictionInterface",
        [["instantiate"], ["setup", 0.0, None, None], ["enter"], ["exit"], ["do_step", "now", 1e6, 1], ["free"]],
    ),
    # np.arange of 1e35 samples: ValueError, pythonfmu's fmi2Fatal
    "huge brake step": (
        "PinOnDiscBrake",
        [["instantiate"], ["setup", 0.0, None, None], ["enter"], ["exit"], ["do_step", "now", 1e30, 1], ["free"]],
    ),
    # the largest double as the disc's acceleration at t = 1e10 s: OverflowError in the step, fmi2Fatal
    "extreme acceleration": (
        "BrakeDisc",
        [
            ["instantiate"],
            ["enter"],
            ["exit"],
            ["set_real", ["acceleration"], [-1.7976931348623157e308]],
            ["do_step", 1e10, 1e-3, 1],
            ["free"],
        ],
    ),
    # a tunable parameter refused during the run left no unit: AttributeError in doStep, fmi2Fatal
    "refused tunable parameter": (
        "LaserVibrometer",
        [
            ["instantiate"],
            ["setup", 0.0, None, None],
            ["enter"],
            ["exit"],
            ["set_real", ["noise_std"], [-1.0]],
            ["get_real", ["measured_velocity"]],
            ["do_step", "now", 1e-5, 1],
            ["free"],
        ],
    ),
    # an input the component refuses when the outputs are computed: ParameterError in fmi2GetReal, fmi2Fatal
    "probe off the disc": (
        "BrakeDisc",
        [
            ["instantiate"],
            ["setup", 0.0, None, None],
            ["enter"],
            ["exit"],
            ["set_real", ["probe_radius[0]"], [5e-324]],
            ["get_real", ["probe_velocity[0]"]],
            ["free"],
        ],
    ),
    # linearization_file in a folder that does not exist: ParameterError at the end of initialization
    "linearization file nowhere": (
        "BrakePin",
        [
            ["instantiate"],
            ["set_string", ["linearization_file"], ["missing/dir/lin.npz"]],
            ["setup", 0.0, None, None],
            ["enter"],
            ["exit"],
            ["do_step", "now", 1e-5, 1],
            ["free"],
        ],
    ),
    # a serialized state whose payload is no JSON under a recomputed header: JSONDecodeError, fmi2Fatal
    "damaged state payload": (
        "LaserVibrometer",
        [
            ["instantiate"],
            ["get_state", "last"],
            ["serialize", "last"],
            ["deserialize", "payload", 1142295953, "last"],
            ["free_new"],
        ],
    ),
    # refusals at the end of initialization under the package's names, not the FMU's variables
    "circular scan at 0 Hz": (
        "LaserVibrometer",
        [
            ["instantiate"],
            ["set_int", ["scan"], [2]],
            ["set_real", ["scan_frequency"], [0.0]],
            ["enter"],
            ["exit"],
            ["free"],
        ],
    ),
    "negative noise seed": (
        "LaserVibrometer",
        [["instantiate"], ["set_int", ["seed"], [-1]], ["enter"], ["exit"], ["free"]],
    ),
    "pin frequencies out of order": (
        "BrakePin",
        [["instantiate"], ["set_real", ["frequencies_y[0]"], [1e9]], ["enter"], ["exit"], ["free"]],
    ),
    "predictive pin damping": (
        "PredictiveFrictionInterface",
        [["instantiate"], ["set_real", ["pin.damping_z[0]"], [4e4]], ["enter"], ["exit"], ["free"]],
    ),
    # a 1000-element pin took > 5 min to build (a hang); the FMUs cap it at 120 (_fmi2.PIN_ELEMENTS)
    "1000 pin elements": (
        "BrakePin",
        [["instantiate"], ["set_int", ["elements"], [1000]], ["enter"], ["exit"], ["free"]],
    ),
}


@pytest.fixture(scope="module")
def paths(private_fmus):
    return private_fmus


def _by_vr(paths, fmu: str, calls: list[list]) -> list[list]:
    """The calls with variable names replaced by their value references."""
    vr = {v.name: v.valueReference for v in read_model_description(str(paths[fmu])).modelVariables}
    out = []
    for call in calls:
        if call[0] in ("get_real", "set_real", "set_string", "get_string", "set_int", "get_int"):
            call = [call[0], [vr[n] for n in call[1]], *call[2:]]
        out.append(call)
    return out


def _clean(s: dict) -> list:
    return s["crashes"] + s["hangs"] + s["findings"]


@pytest.mark.conformance
def test_regression_sequences(paths):
    """The shortest sequences of the fuzz's findings run clean: no crash, hang, fmi2Fatal or
    unnamed refusal; each ends in the refusal expected (FMI 2.0 Sec. 2.1.3: fmi2Error or
    fmi2Discard with a logged message), never in fmi2Fatal."""
    items = [{"fmu": fmu, "calls": _by_vr(paths, fmu, calls), "index": 0} for fmu, calls in REGRESSIONS.values()]
    s = run_items(items, paths, timeout=TIMEOUT)
    assert _clean(s) == []
    assert s["counts"].get("fmi2DoStep fatal", 0) == 0 and not any(k.endswith("fatal") for k in s["counts"])
    refused = sum(n for k, n in s["counts"].items() if k.endswith(("error", "discard")))
    assert refused >= len(REGRESSIONS)  # each sequence meets at least its one refusal


@pytest.mark.conformance
def test_fuzz_default_subset(paths):
    """18 seeded sequences (2 on each of the nine FMUs): no crash, hang, unexpected fmi2Fatal
    or refusal without the variable's name (docs/fmus.md, "Errors")."""
    s = run_fuzz(paths, seed=1, sequences=18, timeout=TIMEOUT)
    assert s["sequences"] == 18 and s["calls"] > 400
    assert {f["fmu"] for f in _clean(s)} == set(), _clean(s)[:5]


@pytest.mark.conformance
@pytest.mark.slow
def test_fuzz_2000_sequences(paths):
    """The full fuzz of docs/fmus.md ("Fuzz of FMI call sequences"): 2000 sequences of seed 1, 222-223 on
    each FMU: no crash, hang, unexpected fmi2Fatal or unnamed refusal."""
    s = run_fuzz(paths, seed=1, sequences=2000, timeout=TIMEOUT)
    assert s["sequences"] == 2000 and len(FMUS) == 9
    assert not s["crashes"] and not s["hangs"], (s["crashes"] + s["hangs"])[:5]
    assert s["findings"] == [], s["findings"][:5]
    assert s["calls"] > 50_000
