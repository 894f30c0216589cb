"""The parameter schema (brakesqueal.schema): one Param gives the validation, the scenario type
check and the FMU min / max, consistently.

Expected values: the check_* helpers of brakesqueal.errors (the messages the components gave
before the schema: a second implementation of the same rule) and IEEE 754 doubles (the next
double inside an open bound, the smallest normal double above 0)."""

from __future__ import annotations

import math
import sys

import pytest

from brakesqueal.errors import ParameterError, check_positive, check_range
from brakesqueal.schema import Param, ParamTable


def _message(fn, *args, **kw):
    with pytest.raises(ParameterError) as exc:
        fn(*args, **kw)
    return str(exc.value)


@pytest.mark.validation
def test_messages_are_those_of_the_check_helpers():
    """A positive length in [1e-6, 10] m refuses 0 as check_positive does and 20 as check_range
    does, word for word; an int outside its range, a bad choice and a non-bool are named."""
    p = Param("thickness", 0.02, "m", 1e-6, 10.0, sign="positive")
    assert _message(p.check, 0.0, "disc.thickness") == _message(check_positive, "disc.thickness", 0.0, "m")
    assert _message(p.check, 20.0, "disc.thickness") == _message(
        check_range, "disc.thickness", 20.0, 1e-6, 10.0, unit="m"
    )
    count = Param("elements", 60, kind="int", lo=4, hi=1000)
    assert "must be an integer in [4, 1000]" in _message(count.check, 4.5)
    assert "must lie in [4, 1000]" in _message(count.check, 3)
    assert "must be one of 'a', 'b'" in _message(Param("c", "a", kind="choice", choices=("a", "b")).check, "z")
    assert "must be true or false" in _message(Param("u", True, kind="bool").check, 1)
    assert "damping_y[1]" in _message(
        Param("damping_y", (0.0, 0.0), lo=0.0, hi=1.0, hi_open=True, kind="array", length=2).check,
        (0.1, 1.0),
        "damping_y",
    )


@pytest.mark.validation
def test_scenario_types_bool_is_not_a_number_and_nan_is_refused():
    """coerce: true for a real, 1.5 for an int, NaN and inf for a real are refused; an int is a
    real (as float)."""
    real, count = Param("x", 1.0), Param("n", 1, kind="int", lo=1, hi=9)
    for bad in (True, float("nan"), math.inf, "1"):
        with pytest.raises(ParameterError):
            real.coerce("s.x", bad)
    with pytest.raises(ParameterError):
        count.coerce("s.n", 1.5)
    assert real.coerce("s.x", 2) == 2.0 and isinstance(real.coerce("s.x", 2), float)


@pytest.mark.validation
def test_fmi_bounds_move_open_ends_inside():
    """(0, 1e9] -> min = the smallest normal double (a subnormal makes strtod underflow), max 1e9;
    (-1, 0.5) -> the next doubles inside; an int (0, 10) -> 1..9; a choice of 3 -> 1..3; a
    nonnegative real without upper bound -> (0, None); a string -> none."""
    assert Param("f", 1.0, "Hz", 0.0, 1e9, lo_open=True, sign="positive").fmi_bounds() == (sys.float_info.min, 1e9)
    assert Param("nu", 0.3, lo=-1.0, hi=0.5, lo_open=True, hi_open=True).fmi_bounds() == (
        math.nextafter(-1.0, 0.0),
        math.nextafter(0.5, 0.0),
    )
    assert Param("n", 1, kind="int", lo=0, hi=10, lo_open=True, hi_open=True).fmi_bounds() == (1, 9)
    assert Param("c", "a", kind="choice", choices=("a", "b", "c")).fmi_bounds() == (1, 3)
    assert Param("m", 0.0, sign="nonnegative").fmi_bounds() == (0.0, None)
    assert Param("s", "", kind="str").fmi_bounds() == (None, None)


@pytest.mark.validation
def test_bound_values_are_accepted_and_the_next_double_outside_refused():
    """At each fmi bound the check passes; one double outside, it refuses (the FMU's min / max
    are where the validation starts refusing)."""
    p = Param("nu", 0.3, lo=-1.0, hi=0.5, lo_open=True, hi_open=True)
    lo, hi = p.fmi_bounds()
    p.check(lo), p.check(hi)
    for bad in (math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf)):
        with pytest.raises(ParameterError):
            p.check(bad)


@pytest.mark.conformance
def test_table_names_are_unique_and_prefixed():
    """A table refuses two Params of one name; errors name section.key."""
    with pytest.raises(ValueError):
        ParamTable("s", (Param("a", 1.0), Param("a", 2.0)))
    t = ParamTable("disc", (Param("h", 1.0, sign="positive"),))
    assert _message(t.check, "h", -1.0).startswith("disc.h = -1.0")
