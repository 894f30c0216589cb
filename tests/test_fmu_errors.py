"""Invalid FMU parameters give fmi2Error (not fatal) through our FMI 2.0 wrapper.

The wrapper (``python_slaves/fmi2_wrapper.c``, installed by ``build_fmus``) reads the String
variable ``initialization_error`` (value reference 0) in ``fmi2ExitInitializationMode``;
everything else is forwarded to the pythonfmu binary, which these tests also exercise:
simulation with defaults, FMU state get/set and serialization.
"""

from __future__ import annotations

import ctypes
import math
import shutil
import subprocess
import zipfile

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2Error  # noqa: E402

from brakesqueal.cosim.fmu_log import host_callbacks  # noqa: E402
from brakesqueal.cosim.wrapper import (  # noqa: E402
    INNER_SUFFIX,
    compile_wrapper,
    fmi2_include_dir,
    install_wrapper,
    wrapper_source,
)
from brakesqueal.errors import ParameterError  # noqa: E402

# model identifier: (variable, invalid value, valid value, text of the valid range)
INVALID = {
    "BrakeDisc": ("thickness", -1.0, 0.02, "must be > 0 m"),
    "BrakePin": ("length", 0.0, 0.155, "must be > 0 m"),
    "FrictionInterface": ("normal_stiffness_per_length", -1.0, 2.9e9, "must be >= 0 N/m^2"),
    "RigDrive": ("profile", "0 4; fast", "0 4; 0.01 8", "must read 't0 rpm0; t1 rpm1; ...' (numbers)"),
    "LaserVibrometer": ("noise_std", -1.0, 0.0, "must be >= 0 m/s"),
}
# start values that make each FMU's state evolve, for the rollback tests
LIVELY = {
    "BrakeDisc": {"q0[0]": 1e-6, "dq0[1]": 1e-3},
    "BrakePin": {"q0[0]": 1e-6, "dq0[1]": 1e-3},
    "FrictionInterface": {"speed": 1.0},
    "RigDrive": {"profile": "0 0; 0.001 60"},
    "LaserVibrometer": {"noise_std": 1e-3, "seed": 7, "surface_velocity": 1e-3},
}
FMI2_FUNCTIONS = (
    "fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate fmi2FreeInstance "
    "fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode fmi2Terminate fmi2Reset "
    "fmi2GetReal fmi2GetInteger fmi2GetBoolean fmi2GetString fmi2SetReal fmi2SetInteger fmi2SetBoolean "
    "fmi2SetString fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate fmi2SerializedFMUstateSize "
    "fmi2SerializeFMUstate fmi2DeSerializeFMUstate fmi2GetDirectionalDerivative fmi2SetRealInputDerivatives "
    "fmi2GetRealOutputDerivatives fmi2DoStep fmi2CancelStep fmi2GetStatus fmi2GetRealStatus "
    "fmi2GetIntegerStatus fmi2GetBooleanStatus fmi2GetStringStatus"
).split()
STEP = 1e-5


@pytest.fixture(scope="module")
def fmus(private_fmus):
    """The FMUs in the session's private folder (never the repository's fmus/; conftest)."""
    return private_fmus


@pytest.fixture(scope="module")
def unpacked(fmus, tmp_path_factory):
    """model identifier -> (model description, extraction folder)."""
    root = tmp_path_factory.mktemp("fmu_errors")
    return {k: (read_model_description(str(p)), extract(str(p), unzipdir=str(root / k))) for k, p in fmus.items()}


def _callbacks(messages: list) -> fmi2CallbackFunctions:
    """Callbacks whose formatted messages go to ``messages`` as (status, category, text)
    (brakesqueal.cosim.fmu_log: a logger per instance through fmpy's one-per-process proxy
    would be called after its instance is gone)."""
    return host_callbacks(lambda status, category, message: messages.append((status, category, message)))


class Host:
    """One instance of an extracted FMU, with its log."""

    def __init__(self, unpacked, ident: str):
        self.md, folder = unpacked[ident]
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.messages: list = []
        self.callbacks = _callbacks(self.messages)  # kept alive as long as the instance
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=folder, modelIdentifier=ident, instanceName=ident)
        self.slave.instantiate(callbacks=self.callbacks)
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()

    def set(self, values: dict) -> None:
        for name, value in values.items():
            v = self.vars[name]
            setter = {
                "Real": self.slave.setReal,
                "Integer": self.slave.setInteger,
                "Boolean": self.slave.setBoolean,
                "String": self.slave.setString,
            }[v.type]
            setter([v.valueReference], [value])

    def outputs(self) -> np.ndarray:
        vrs = [v.valueReference for v in self.md.modelVariables if v.causality == "output" and v.type == "Real"]
        return np.array(self.slave.getReal(vrs))

    def step(self, t: float) -> float:
        self.slave.doStep(t, STEP)
        return t + STEP

    def errors(self) -> list[str]:
        return [m for s, c, m in self.messages if s == fmi2Error and c == "logStatusError"]

    def free(self) -> None:
        self.slave.freeInstance()


@pytest.mark.validation
def test_wrapper_is_installed(fmus, unpacked):
    """Every FMU's linux64 binary is our wrapper; the pythonfmu binary sits beside it;
    value reference 0 is the String initialization_error."""
    for ident, path in fmus.items():
        with zipfile.ZipFile(path) as z:
            names = set(z.namelist())
            outer = z.read(f"binaries/linux64/{ident}.so")
        assert f"binaries/linux64/{ident}{INNER_SUFFIX}" in names
        assert b"FMI wrapper" in outer
        v = next(v for v in unpacked[ident][0].modelVariables if v.valueReference == 0 and v.type == "String")
        assert v.name == "initialization_error" and v.causality == "local"


@pytest.mark.validation
@pytest.mark.parametrize("ident", sorted(INVALID))
def test_invalid_parameter_is_an_error_and_instance_recovers(unpacked, ident):
    """FMI 2.0 semantics (fmi2Error, not fmi2Fatal): the invalid value is reported once with
    variable, value and range (INVALID), the same instance initialises after the fix and
    steps."""
    name, bad, good, allowed = INVALID[ident]
    host = Host(unpacked, ident)
    try:
        host.set({name: bad})
        with pytest.raises(FMICallException) as exc:
            host.slave.exitInitializationMode()
        assert exc.value.status == fmi2Error  # not fmi2Fatal
        errors = host.errors()
        assert len(errors) == 1
        assert errors[0] == f"{ident}: {name} = {bad!r} is invalid: {allowed}"  # variable, value, range
        # the same instance is alive: fix the parameter and initialize again, then step
        assert host.slave.getString([0]) == [errors[0].encode()]
        host.set({name: good})
        assert host.slave.getString([0]) == [b""]
        host.slave.exitInitializationMode()
        t = 0.0
        for _ in range(3):
            t = host.step(t)
        y = host.outputs()
        assert y.size and np.all(np.isfinite(y))
        assert len(host.errors()) == 1
        host.slave.terminate()
    finally:
        host.free()


@pytest.mark.validation
@pytest.mark.parametrize(
    "ident, values, message",
    [
        ("RigDrive", {"speed_rpm": -5.0}, "RigDrive: speed_rpm = -5.0 is invalid: must be > 0 rev/min"),
        ("RigDrive", {"speed_rpm": float("nan")}, "RigDrive: speed_rpm = nan is invalid: must be a finite number"),
        (
            "RigDrive",
            {"profile": "1 4; 0 5"},
            "RigDrive: profile = (1.0, 0.0) is invalid: times must start at 0 and increase strictly",
        ),
        ("LaserVibrometer", {"noise_std": -1.0}, "LaserVibrometer: noise_std = -1.0 is invalid"),
        ("BrakeDisc", {"mistuning_mass[0]": -0.1}, "mistuning_mass[0] = -0.1 is invalid"),
        ("BrakePin", {"max_frequency": 1e6}, "max_frequency = 1000000.0 is invalid: gives"),  # more modes than slots
    ],
)
def test_more_invalid_values(unpacked, ident, values, message):
    """More invalid values, each reported once as fmi2Error with the message of the slave's
    rule."""
    host = Host(unpacked, ident)
    try:
        host.set(values)
        with pytest.raises(FMICallException) as exc:
            host.slave.exitInitializationMode()
        assert exc.value.status == fmi2Error
        assert len(host.errors()) == 1 and message in host.errors()[0]
    finally:
        host.free()


@pytest.mark.validation
@pytest.mark.parametrize("ident", ["BrakeDisc", "LaserVibrometer"])
def test_fresh_instance_after_refused_one(unpacked, ident):
    """A refused instance can be freed and a fresh one initialises and steps without errors."""
    name, bad, _, _ = INVALID[ident]
    host = Host(unpacked, ident)
    host.set({name: bad})
    with pytest.raises(FMICallException):
        host.slave.exitInitializationMode()
    host.free()  # freeing a refused instance is fine
    host = Host(unpacked, ident)
    try:
        host.slave.exitInitializationMode()
        host.step(0.0)
        assert np.all(np.isfinite(host.outputs()))
        assert host.errors() == []
    finally:
        host.free()


@pytest.mark.validation
@pytest.mark.parametrize("ident", sorted(INVALID))
def test_defaults_simulate(fmus, ident):
    """Each FMU simulates with its documented default parameters under fmpy.simulate_fmu:
    finite outputs, no error messages."""
    messages = []
    res = fmpy.simulate_fmu(
        str(fmus[ident]), stop_time=2e-4, output_interval=1e-4, logger=lambda *a: messages.append(a)
    )
    assert len(res) == 3 and math.isclose(res["time"][-1], 2e-4)
    for col in res.dtype.names:
        if res.dtype[col].kind == "f":
            assert np.all(np.isfinite(res[col])), col
    assert not [m for m in messages if m[2] >= fmi2Error]


@pytest.mark.validation
@pytest.mark.parametrize("ident", sorted(INVALID))
def test_fmu_state_round_trip_and_serialization(unpacked, ident):
    """fmi2GetFMUstate / fmi2SetFMUstate and fmi2(De)SerializeFMUstate go through the
    wrapper: restoring a state and stepping again gives bit-identical outputs."""
    host = Host(unpacked, ident)
    s = s2 = None
    try:
        host.set(LIVELY[ident])
        host.slave.exitInitializationMode()
        t = 0.0
        for _ in range(3):
            t = host.step(t)
        s = host.slave.getFMUstate()
        blob = host.slave.serializeFMUstate(s)
        assert isinstance(blob, bytes) and blob
        t1 = host.step(t)
        y1 = host.outputs()
        host.step(t1)
        y_later = host.outputs()
        if ident != "FrictionInterface":  # contact forces are static in constant inputs
            assert not np.array_equal(y1, y_later)  # so the rollback below is not trivial

        host.slave.setFMUstate(s)
        host.step(t)
        assert host.outputs().tobytes() == y1.tobytes()

        s2 = host.slave.deSerializeFMUstate(blob)
        host.step(t1)  # move away, then restore the de-serialized state
        host.slave.setFMUstate(s2)
        host.step(t)
        assert host.outputs().tobytes() == y1.tobytes()
        assert host.errors() == []
    finally:
        for state in (s, s2):
            if state is not None:
                host.slave.freeFMUstate(state)
        host.free()


@pytest.mark.validation
def test_install_wrapper_is_idempotent(fmus, tmp_path):
    """install_wrapper on an FMU that already has the wrapper changes nothing and leaves no
    temporary file; unknown model identifiers are refused."""
    fmu = tmp_path / "RigDrive.fmu"
    shutil.copy(fmus["RigDrive"], fmu)
    with zipfile.ZipFile(fmu) as z:
        before = {i.filename: z.read(i) for i in z.infolist()}
    install_wrapper(fmu, "RigDrive")
    with zipfile.ZipFile(fmu) as z:
        after = {i.filename: z.read(i) for i in z.infolist()}
    assert after == before  # the pythonfmu binary is not replaced by the wrapper
    with pytest.raises(ParameterError, match="model_identifier"):
        install_wrapper(fmu, "NoSuchModel")
    assert list(tmp_path.iterdir()) == [fmu]  # no temporary zip left behind


@pytest.mark.validation
def test_missing_compiler_is_a_clear_error(tmp_path, monkeypatch):
    """Documented interface: a missing C compiler is a ParameterError naming the compiler."""
    monkeypatch.setenv("CC", "no-such-c-compiler-xyz")
    with pytest.raises(ParameterError, match="C compiler.*gcc"):
        compile_wrapper(tmp_path)


@pytest.mark.validation
def test_compile_cache(tmp_path):
    """The compiled wrapper is cached: the second call returns the same file and compiles
    nothing."""
    shutil.which("cc") or shutil.which("gcc") or pytest.skip("no C compiler")
    a = compile_wrapper(tmp_path)
    assert a.parent == tmp_path / "fmi2_wrapper" and a.is_file()
    assert compile_wrapper(tmp_path) == a and len(list(a.parent.iterdir())) == 1


@pytest.mark.conformance
@pytest.mark.parametrize("headers", [True, False], ids=["fmi2-headers", "own-declarations"])
def test_wrapper_compiles_warning_free_and_exports_fmi2(tmp_path, headers):
    """Conformance: the C compiler checks the wrapper against the FMI 2.0 standard's headers
    (fmi2Functions.h as fmpy ships them; -Wall -Wextra -Werror) and without them; all FMI 2.0 common + co-simulation
    functions are exported. Without its pythonfmu binary the wrapper reports the reason through the logger, no
    crash."""
    cc = shutil.which("cc") or shutil.which("gcc") or pytest.skip("no C compiler")
    include = fmi2_include_dir()
    if headers and include is None:
        pytest.skip("fmpy ships no FMI 2.0 headers")
    lib = tmp_path / "Lonely.so"
    cmd = [
        cc,
        "-shared",
        "-fPIC",
        "-O2",
        "-std=c11",
        "-Wall",
        "-Wextra",
        "-Wpedantic",
        "-Werror",
        *([f"-I{include}"] if headers else []),
        str(wrapper_source()),
        "-o",
        str(lib),
        "-ldl",
        "-pthread",
    ]
    res = subprocess.run(cmd, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    dll = ctypes.CDLL(str(lib))
    for name in FMI2_FUNCTIONS:
        assert hasattr(dll, name), name
    dll.fmi2GetVersion.restype = ctypes.c_char_p
    dll.fmi2GetTypesPlatform.restype = ctypes.c_char_p
    assert dll.fmi2GetVersion() == b"2.0" and dll.fmi2GetTypesPlatform() == b"default"
    messages = []
    cb = _callbacks(messages)
    dll.fmi2Instantiate.restype = ctypes.c_void_p
    dll.fmi2Instantiate.argtypes = [
        ctypes.c_char_p,
        ctypes.c_int,
        ctypes.c_char_p,
        ctypes.c_char_p,
        ctypes.c_void_p,
        ctypes.c_int,
        ctypes.c_int,
    ]
    assert dll.fmi2Instantiate(b"x", 1, b"{}", b"file:///", ctypes.addressof(cb), 0, 0) is None
    assert len(messages) == 1 and messages[0][0] == fmi2Error
    assert f"Lonely{INNER_SUFFIX}" in messages[0][2] and "cannot load" in messages[0][2]


# ---- misuse: fmi2Error with a logged message and a category, never fmi2Fatal ----
def _refused(host: Host, call, *args, match: str) -> None:
    """``call(*args)`` returns fmi2Error (fmpy raises) and logs one message containing ``match``."""
    before = len(host.messages)
    with pytest.raises(FMICallException) as exc:
        call(*args)
    assert exc.value.status == fmi2Error
    new = host.messages[before:]
    assert any(s == fmi2Error and c == "logStatusError" and match in m for s, c, m in new), new


def _steps_fine(host: Host, t: float = 0.0) -> float:
    """Two steps from ``t`` with finite outputs; the time reached."""
    t0 = t
    for _ in range(2):
        t = host.step(t)
    assert t > t0 and np.all(np.isfinite(host.outputs()))
    return t


@pytest.mark.validation
def test_calls_in_the_wrong_state_are_refused(unpacked):
    """Documented interface (FMI 2.0 Sec. 4.2.4 state machine): doStep before and after a
    failed initialization, setupExperiment in initialization mode, a second
    exitInitializationMode, a step of size <= 0 and cancelStep are fmi2Error and change
    nothing: the instance initializes and steps afterwards."""
    host = Host(unpacked, "BrakeDisc")
    try:
        s = host.slave
        _refused(host, s.doStep, 0.0, STEP, match="fmi2DoStep is not allowed in state 'initialization mode'")
        _refused(host, s.setupExperiment, None, 0.0, match="fmi2SetupExperiment is not allowed")
        host.set({"thickness": -1.0})
        with pytest.raises(FMICallException):
            s.exitInitializationMode()
        _refused(host, s.doStep, 0.0, STEP, match="refused: BrakeDisc: thickness = -1.0 is invalid")
        host.set({"thickness": 0.02})
        s.exitInitializationMode()
        _refused(host, s.exitInitializationMode, match="not allowed in state 'step complete'")
        _refused(host, s.doStep, 0.0, -STEP, match="must be finite and > 0 s")
        _refused(host, s.fmi2CancelStep, s.component, match="no asynchronous step")
        _steps_fine(host)
        assert all(c for _, c, _ in host.messages)  # never a NULL / empty category
    finally:
        host.free()


@pytest.mark.validation
def test_wrong_value_references_and_types_are_refused(unpacked):
    """Documented interface: a get / set of a value reference that does not exist, of the
    wrong type (getReal of the String at value reference 0), of an output, or of a fixed
    parameter after initialization is fmi2Error naming the variable; the instance steps on."""
    host = Host(unpacked, "RigDrive")
    try:
        s = host.slave
        _refused(
            host, s.getReal, [0], match="value reference 0 is the String variable 'initialization_error', not a Real"
        )
        _refused(host, s.getInteger, [10**6], match="value reference 1000000 is not a variable of RigDrive")
        out = next(v for v in host.md.modelVariables if v.causality == "output" and v.type == "Real")
        _refused(host, s.setReal, [out.valueReference], [1.0], match=f"'{out.name}' cannot be set")
        s.exitInitializationMode()
        vr = host.vars["speed_rpm"].valueReference  # a fixed parameter
        _refused(host, s.setReal, [vr], [5.0], match="'speed_rpm' cannot be set during the run")
        host.set({"static_load": 50.0})  # tunable: allowed during the run
        assert _steps_fine(host) > 0.0
    finally:
        host.free()


@pytest.mark.validation
def test_states_of_other_instances_are_refused(unpacked):
    """Documented interface: a serialized state of another model, of another build (other
    build hash in its header), truncated or damaged, and an in-memory state made by another
    FMU are refused at fmi2DeSerializeFMUstate / fmi2SetFMUstate with fmi2Error (pythonfmu
    0.7.0 accepted them and failed fatally at the next step); the instance then steps."""
    drive, ldv = Host(unpacked, "RigDrive"), Host(unpacked, "LaserVibrometer")
    states = []
    try:
        for h in (drive, ldv):
            h.slave.exitInitializationMode()
        foreign = drive.slave.getFMUstate()
        states.append((drive, foreign))
        blob = drive.slave.serializeFMUstate(foreign)
        own = ldv.slave.serializeFMUstate(ldv.slave.getFMUstate())
        build = own.split(b"\n")[2]
        cases = {
            "another model": blob,
            "another build": own.replace(build, b"0" * len(build), 1),
            "wrong size": own[:-5],
            "damaged (checksum)": own[:-2] + bytes([own[-2] ^ 1]) + own[-1:],
            "not a serialized brakesqueal FMU state": b'{"__scalars__": {}}',
        }
        for why, data in cases.items():
            _refused(ldv, ldv.slave.deSerializeFMUstate, data, match=why)
        _refused(ldv, ldv.slave.setFMUstate, foreign, match="was not made by LaserVibrometer")
        _refused(ldv, ldv.slave.freeFMUstate, foreign, match="was not made by LaserVibrometer")
        state = ldv.slave.deSerializeFMUstate(own)  # its own state is fine
        ldv.slave.setFMUstate(state)
        ldv.slave.freeFMUstate(state)
        _refused(ldv, ldv.slave.setFMUstate, state, match="or is freed")
        assert _steps_fine(ldv) > 0.0 and _steps_fine(drive) > 0.0
    finally:
        for h, st in states:
            h.slave.freeFMUstate(st)
        drive.free()
        ldv.free()
