"""Property-based scenario files (hypothesis): generated files over every key
and section either run the complex eigenvalue analysis (finite eigenvalues) or are refused with
the one-line ParameterError 'KEY = VALUE is invalid: RANGE' (the documented interface,
brakesqueal.errors); nothing else escapes and no case outlives its deadline.

Profiles (derandomized, no example database, so CI sees the same cases every run): the default
run draws SHORT_EXAMPLES files, the slow tier LONG_EXAMPLES. The base file is the default
scenario with both bodies cut at 5 kHz (9 disc modes), so that a case that runs costs ~1 s.
"""

from __future__ import annotations

import math
import re
from datetime import timedelta

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from brakesqueal.errors import ParameterError

from test_robustness_inputs import DEFAULT, Deadline, parsed, schema, toml_value, with_key

SHORT_EXAMPLES = 6
LONG_EXAMPLES = 300
CASE_DEADLINE_S = 60.0  # wall clock per case (the SIGALRM guard; hypothesis' deadline is the same)
MESSAGE = re.compile(r"^\S+ = .+ is invalid: .+$")
BASE = with_key(with_key(DEFAULT.read_text(), "disc", "max_frequency", "5000.0"), "pin", "max_frequency", "5000.0")
KEYS = [
    (sec, key, default) for sec, keys in schema().items() for key, default in keys.items() if key != "modal_file"
]  # supplier files: tests/test_robustness_files.py
COMMON = dict(
    derandomize=True,
    database=None,
    phases=(Phase.explicit, Phase.generate, Phase.shrink),
    deadline=timedelta(seconds=CASE_DEADLINE_S),
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
SHORT = settings(max_examples=SHORT_EXAMPLES, **COMMON)
LONG = settings(max_examples=LONG_EXAMPLES, **COMMON)

_wrong = st.one_of(st.text(max_size=4), st.booleans(), st.lists(st.integers(0, 3), max_size=2))
_extreme = st.sampled_from([0.0, -1.0, 3.0, 1e-300, 1e300, math.nan, math.inf, -math.inf])


def _value(default):
    """A strategy of values for a key whose default is ``default``: mostly near the default
    (factors 10^-3..10^3, sign flips), extremes, and other types."""
    if isinstance(default, bool):
        return st.one_of(st.booleans(), _wrong)
    if isinstance(default, int):
        return st.one_of(st.integers(-5, 2 * max(default, 1)), st.integers(-(10**12), 10**12), _extreme, _wrong)
    if isinstance(default, float):
        scale = default if default != 0.0 else 1.0
        near = st.floats(-3.0, 3.0).map(lambda e: scale * 10.0**e)
        return st.one_of(near, near.map(lambda v: -v), _extreme, st.floats(allow_nan=True, allow_infinity=True), _wrong)
    if isinstance(default, str):
        return st.one_of(st.just(default), st.text(max_size=12), _extreme)
    if isinstance(default, tuple):
        return st.one_of(st.lists(st.one_of(st.floats(0.0, 5000.0), _extreme), max_size=3), _wrong)
    return _wrong


@st.composite
def scenario_files(draw):
    """A scenario text: 1-6 keys of any section set to generated values, sometimes an unknown
    key or a duplicated section."""
    text = BASE
    chosen = draw(st.lists(st.sampled_from(KEYS), min_size=1, max_size=6, unique_by=lambda k: (k[0], k[1])))
    for sec, key, default in chosen:
        v = draw(_value(default))
        text = with_key(text, sec, key, toml_value(v))
    extra = draw(st.sampled_from(["", "", "", "unknown_key", "duplicated_section"]))
    if extra == "unknown_key":
        text = with_key(text, draw(st.sampled_from(sorted({k[0] for k in KEYS}))), "no_such_key", "1.0")
    elif extra == "duplicated_section":
        text += "\n[load]\nstatic_load = 98.0\n"
    return text


def _check_case(text: str) -> str:
    """'ran' or 'refused'; anything else fails the test."""
    from brakesqueal.analysis.cea import cea_report

    with Deadline(CASE_DEADLINE_S):
        try:
            sc = parsed(text)
            if sc.is_rotor_stator:
                sc.build_disc()
                return "ran"
            report = cea_report(sc.build_system())
        except ParameterError as exc:
            assert MESSAGE.match(str(exc)), str(exc)
            return "refused"
    freqs = [m["frequency_hz"] for m in report["modes"]]
    assert freqs and np.all(np.isfinite(freqs))
    return "ran"


@pytest.mark.validation
@SHORT
@given(scenario_files())
def test_generated_scenarios_run_or_are_refused(text):
    """Short budget (SHORT_EXAMPLES derandomized files): each runs the CEA with finite
    eigenvalues or is refused with 'KEY = VALUE is invalid: RANGE', within CASE_DEADLINE_S."""
    assert _check_case(text) in ("ran", "refused")


@pytest.mark.validation
@pytest.mark.slow
@LONG
@given(scenario_files())
def test_generated_scenarios_run_or_are_refused_long(text):
    """Long budget (LONG_EXAMPLES derandomized files) of the same property: CEA with finite
    eigenvalues or the one-line refusal, within CASE_DEADLINE_S per case."""
    assert _check_case(text) in ("ran", "refused")
