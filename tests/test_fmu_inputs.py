"""FMU inputs that are not finite or outside their range are refused (fmi2Error, nothing set).

Every Real input of every FMU carries min / max in modelDescription.xml, the component's
stated range (``INPUT_RANGES`` of the unit the FMU wraps: the disc speed within +-1e4 rev/min
and the static load within [0, 1e6] N as ``brakesqueal.components.drive`` states them, the
brake's friction scale within [0, friction.MU_MAX]; forces, motions, modal states and rates:
any finite value, [-DBL_MAX, DBL_MAX]). Our FMI wrapper (``python_slaves/fmi2_wrapper.c``)
refuses a NaN, +-inf or out-of-range value at fmi2SetReal with fmi2Error and a logged message
naming the input, its value and the range, and sets none of the values of that call: a valid
step after the refused calls gives bit for bit what the same step gives without them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import fmi2Error  # noqa: E402

from brakesqueal.errors import FINITE, NumericalError  # noqa: E402

from test_fmu_errors import Host  # noqa: E402  (the same host: fmpy, our logger callbacks)

pytestmark = pytest.mark.validation

IDENTS = (
    "BrakeDisc",
    "BrakePin",
    "FrictionInterface",
    "LaserVibrometer",
    "PinOnDiscBrake",
    "BrakeVehicle",
    "PredictiveFrictionInterface",
)


@pytest.fixture(scope="module")
def unpacked(private_fmus, tmp_path_factory):
    """model identifier -> (model description, extraction folder) of the FMUs with inputs."""
    from fmpy import extract, read_model_description

    root = tmp_path_factory.mktemp("fmu_inputs")
    return {
        k: (read_model_description(str(private_fmus[k])), extract(str(private_fmus[k]), unzipdir=str(root / k)))
        for k in IDENTS
    }


def _inputs(md) -> list:
    """The first scalar of every Real input (array) of the model description."""
    seen, out = set(), []
    for v in md.modelVariables:
        base = v.name.split("[")[0]
        if v.causality == "input" and v.type == "Real" and base not in seen:
            seen.add(base)
            out.append(v)
    return out


def _allowed(v) -> str:
    lo, hi = float(v.min), float(v.max)
    if (lo, hi) == FINITE:
        return "must be finite"
    unit = "" if v.unit in (None, "1") else f" {v.unit}"
    return f"must be in [{lo!r}, {hi!r}]{unit}"


def _bad_values(v) -> list[float]:
    """NaN, +-inf and, where the range is not all finite values, a value just outside each end."""
    lo, hi = float(v.min), float(v.max)
    out = [math.nan, math.inf, -math.inf]
    if lo > FINITE[0]:
        out.append(lo - max(1.0, abs(lo)))
    if hi < FINITE[1]:
        out.append(hi + max(1.0, abs(hi)))
    return out


def _valid_change(v) -> float:
    """A valid value near the start, other than it (for the input set together with a refused one)."""
    lo, hi, start = float(v.min), float(v.max), float(v.start or 0.0)
    x = start + 1e-3 * (abs(start) + 1.0)
    x = x if x <= hi else start - 1e-3 * (abs(start) + 1.0)
    assert lo <= x <= hi and x != start
    return x


def _step_outputs(host: Host, t: float) -> np.ndarray:
    host.step(t)
    return host.outputs()


@pytest.mark.parametrize("ident", IDENTS)
def test_bad_inputs_are_refused_by_name_and_change_nothing(unpacked, ident):
    """Documented interface (the FMU's min / max, FMI 2.0 fmi2Error): every Real input set to
    NaN, +-inf or beyond its min / max is refused with "<instance>: <input> = <value> is invalid:
    <range>", together with a valid value of another input in the same call; the instance stays
    usable and its next step equals the step of a rollback copy that never saw the calls
    (fmi2GetFMUstate before, fmi2SetFMUstate after: exact identity)."""
    host = Host(unpacked, ident)
    try:
        host.slave.exitInitializationMode()
        t = host.step(0.0)
        state = host.slave.getFMUstate()
        inputs = _inputs(host.md)
        refused = 0
        for k, v in enumerate(inputs):
            other = inputs[(k + 1) % len(inputs)] if len(inputs) > 1 else None
            for bad in _bad_values(v):
                vrs, values = [v.valueReference], [bad]
                if other is not None:
                    vrs, values = [other.valueReference] + vrs, [_valid_change(other)] + values
                with pytest.raises(FMICallException) as exc:
                    host.slave.setReal(vrs, values)
                assert exc.value.status == fmi2Error
                refused += 1
                assert host.errors()[-1] == (
                    f"{ident}: {v.name} = {bad!r} is invalid: {_allowed(v)} (fmi2SetReal; nothing was set)"
                )
        assert len(host.errors()) == refused
        after = _step_outputs(host, t)
        host.slave.setFMUstate(state)
        clean = _step_outputs(host, t)
        assert np.array_equal(after, clean) and np.all(np.isfinite(after))
        host.slave.setFMUstate(state)  # the valid values of the refused calls would show in the step
        host.slave.setReal([v.valueReference for v in inputs], [_valid_change(v) for v in inputs])
        assert not np.array_equal(_step_outputs(host, t), clean)
        host.slave.freeFMUstate(state)
        host.slave.terminate()
    finally:
        host.free()


def test_reported_examples_on_the_brake(unpacked):
    """Reported PinOnDiscBrake inputs: disc_speed = nan and normal_load = inf (which
    the brake used to discard as "the contact equations have no solution") and disc_speed =
    1e4 rad/s (which ran) are refused at fmi2SetReal with the range (+-1e4 rev/min =
    +-1047.1975511965977 rad/s, drive.MAX_SPEED_RPM; load [0, 1e6] N, drive.LOAD_RANGE)."""
    host = Host(unpacked, "PinOnDiscBrake")
    try:
        host.slave.exitInitializationMode()
        speed = 1e4 * 2.0 * math.pi / 60.0
        for name, value, allowed in (
            ("disc_speed", math.nan, f"must be in [{-speed!r}, {speed!r}] rad/s"),
            ("normal_load", math.inf, "must be in [0.0, 1000000.0] N"),
            ("disc_speed", 1e4, f"must be in [{-speed!r}, {speed!r}] rad/s"),
        ):
            with pytest.raises(FMICallException):
                host.slave.setReal([host.vars[name].valueReference], [value])
            assert host.errors()[-1] == (
                f"PinOnDiscBrake: {name} = {value!r} is invalid: {allowed} (fmi2SetReal; nothing was set)"
            )
        host.set({"disc_speed": 1000.0, "normal_load": 1e6})  # the ends of the ranges are valid
        host.step(0.0)
        host.slave.terminate()
    finally:
        host.free()


def test_non_finite_input_derivative_is_refused(unpacked):
    """FMI 2.0 fmi2SetRealInputDerivatives (the disc's first-order hold of f_n): a NaN rate is
    refused with fmi2Error and a message naming the input; a finite one is taken."""
    host = Host(unpacked, "BrakeDisc")
    try:
        host.slave.exitInitializationMode()
        vr = host.vars["f_n[0]"].valueReference
        with pytest.raises(FMICallException):
            host.slave.setRealInputDerivatives([vr], [1], [math.nan])
        assert host.errors()[-1] == (
            "BrakeDisc: the derivative of f_n[0] = nan is invalid: must be finite "
            "(fmi2SetRealInputDerivatives; nothing was set)"
        )
        host.slave.setRealInputDerivatives([vr], [1], [1.0])
        host.step(0.0)
        host.slave.terminate()
    finally:
        host.free()


def test_master_port_turns_a_refusal_into_numerical_error(private_fmus):
    """The co-simulation master's ports (brakesqueal.cosim.fmu): a value the FMU refuses
    raises NumericalError with the FMU's message (the master reports it as a diverged run)."""
    from brakesqueal.cosim.fmu import FmuInstance

    inst = FmuInstance(private_fmus["BrakeVehicle"], "vehicle")
    try:
        inst.setup()
        inst.enter_initialization()
        inst.exit_initialization()
        with pytest.raises(
            NumericalError,
            match=r"vehicle: fmi2SetReal refused: vehicle: friction_torque = nan "
            r"is invalid: must be finite",
        ):
            inst.port(["friction_torque"]).set([math.nan])
    finally:
        inst.close()
