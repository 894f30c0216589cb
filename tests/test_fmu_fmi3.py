"""The FMI 3.0 co-simulation FMUs (``brakesqueal build-fmus --fmi 3``, python_slaves/_fmi3.py).

* the FMI 3.0 XSD (``fmi3ModelDescription.xsd`` of the FMI 3.0 standard as fmpy ships it, in
  ``fmpy/schema/fmi3``) accepts every model description, and rejects a broken copy;
  ``fmpy.validation.validate_fmu`` (its FMI 3.0 rules) and fmu-manipulation-toolbox's FMI 3.0
  XSD and semantic checks are clean;
* every FMI 2.0 variable is in the FMI 3.0 FMU with the same causality, variability, unit,
  min / max and start (a node or mode array ``x[k]`` as the Float64 array ``x``);
* ``fmpy.simulate_fmu`` runs each FMI 3.0 FMU with its defaults (fmpy's FMI 3.0 master);
* the same step sequence through the FMI 2.0 and the FMI 3.0 FMUs gives the same numbers, bit
  for bit: the five rig components under one fixed-step Jacobi loop from rest, and the brake
  FMU over a speed ramp (both standards call the same slave code with the same IEEE doubles,
  so the expected difference is exactly 0, no tolerance);
* the FMI 2.0 error semantics: a refused parameter is fmi3Error at fmi3ExitInitializationMode
  with the FMI 2.0 FMU's message (variable, value, valid range), an invalid input is fmi3Error
  at fmi3SetFloat64 with nothing set, a fixed parameter cannot be set during the run;
* the FMU state round trip (get, serialize, deserialize, set) continues bit-identically.
"""

import logging
import math
import shutil
import zipfile
from xml.etree import ElementTree as ET

import fmpy
import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

pytest.importorskip("pythonfmu3")

from brakesqueal.cosim.build_fmi3 import FMI3_SLAVES, build_fmus_fmi3, fmi3_dir, fmu_paths_fmi3  # noqa: E402
from brakesqueal.cosim.system import pin_on_disc_system  # noqa: E402
from brakesqueal.scenario import load_scenario  # noqa: E402

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
FMI2_ONLY = ()  # python_slaves/_fmi3.FMI2_ONLY: every FMI 2.0 variable is in FMI 3.0


@pytest.fixture(scope="session")
def fmi3_fmus(tmp_path_factory):
    """The FMI 3.0 FMUs in a private folder: copied from fmus/fmi3 when fresh, else built."""
    out = tmp_path_factory.mktemp("fmus_fmi3")
    src = fmi3_dir()
    if (src / ".build-stamp.json").is_file():
        shutil.copy2(src / ".build-stamp.json", out)
        for path in fmu_paths_fmi3(src).values():
            if path.is_file():
                shutil.copy2(path, out / path.name)
    return build_fmus_fmi3(out)


class _Slave:
    """One FMU instance through fmpy; variables by their FMI 2.0 names (``f_n[3]``)."""

    def __init__(self, path, name, log):
        md = read_model_description(str(path))
        self.version = 3 if md.fmiVersion.startswith("3") else 2
        self.dir = extract(str(path))
        cls = FMU3Slave if self.version == 3 else FMU2Slave
        self.fmu = cls(
            guid=md.guid, unzipDirectory=self.dir, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name
        )
        self.vars = {v.name: v for v in md.modelVariables}
        if self.version == 3:
            self.fmu.instantiate(
                loggingOn=False,
                logMessage=lambda env, status, category, message: log.append((int(status), message.decode())),
            )
        else:
            self.fmu.instantiate()

    def start(self, parameters: dict) -> None:
        if self.version == 3:
            self.fmu.enterInitializationMode(startTime=0.0)
        else:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        for name, value in parameters.items():
            self.set(name, value)
        self.fmu.exitInitializationMode()

    def _where(self, name):
        """(variable, index or None) of an FMI 2.0 name in this FMU."""
        if self.version == 2 or name in self.vars:
            return self.vars[name], None
        base, index = name[:-1].split("[")
        return self.vars[base], int(index)

    def _size(self, var) -> int:
        return int(var.dimensions[0].start) if self.version == 3 and var.dimensions else 1

    def get(self, names: list) -> np.ndarray:
        """Real values of ``names`` (one call per FMU)."""
        where = [self._where(n) for n in names]
        if self.version == 2:
            return np.array(self.fmu.getReal([v.valueReference for v, _ in where]))
        arrays = list(dict.fromkeys(v.name for v, _ in where))
        sizes = [self._size(self.vars[a]) for a in arrays]
        flat = self.fmu.getFloat64([self.vars[a].valueReference for a in arrays], nValues=sum(sizes))
        offset = dict(zip(arrays, np.cumsum([0] + sizes[:-1])))
        return np.array([flat[offset[v.name] + (k or 0)] for v, k in where])

    def set_reals(self, names: list, values) -> None:
        """Set Real variables ``names`` (one call per FMU; FMI 3.0 arrays whole)."""
        if self.version == 2:
            self.fmu.setReal([self.vars[n].valueReference for n in names], list(values))
            return
        where = [self._where(n) for n in names]
        arrays = list(dict.fromkeys(v.name for v, _ in where))
        current = {
            a: list(self.fmu.getFloat64([self.vars[a].valueReference], nValues=self._size(self.vars[a])))
            for a in arrays
        }
        for (v, k), x in zip(where, values):
            current[v.name][k or 0] = float(x)
        self.fmu.setFloat64([self.vars[a].valueReference for a in arrays], [x for a in arrays for x in current[a]])

    def set(self, name, value) -> None:
        var, _ = self._where(name)
        kind = var.type
        if kind in ("Real", "Float64"):
            self.set_reals([name], [value])
        elif kind in ("Integer", "Int32"):
            (self.fmu.setInteger if self.version == 2 else self.fmu.setInt32)([var.valueReference], [int(value)])
        elif kind == "Boolean":
            self.fmu.setBoolean([var.valueReference], [bool(value)])
        else:
            self.fmu.setString([var.valueReference], [str(value)])

    def step(self, t: float, h: float) -> None:
        self.fmu.doStep(t, h)

    def close(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


@pytest.mark.conformance
def test_every_fmi2_fmu_has_its_fmi3_version():
    """Documented interface (docs/fmus.md): build-fmus --fmi 3 builds every FMU that build-fmus
    builds, each from ``python_slaves/<x>_fmi3.py`` naming the FMI 2.0 slave ``<x>_fmu.py``."""
    from brakesqueal.cosim.build import ALL_SLAVES

    missing = sorted(set(ALL_SLAVES) - set(FMI3_SLAVES))
    assert missing == [], f"add python_slaves/<x>_fmi3.py and its FMI3_SLAVES entry for {missing}"
    for ident, script in FMI3_SLAVES.items():
        assert script == ALL_SLAVES[ident].replace("_fmu.py", "_fmi3.py"), ident
        text = (ROOT / "python_slaves" / script).read_text()
        assert f"class {ident}(Fmi3Slave):" in text and f"inner_class = {ALL_SLAVES[ident][:-3]}.{ident}" in text


# the standard's checkers ----------------------------------------------------------
@pytest.mark.conformance
def test_fmi3_xsd_accepts_every_model_description_and_rejects_a_broken_one(fmi3_fmus):
    """fmi3ModelDescription.xsd (FMI 3.0 standard, as shipped in fmpy/schema/fmi3) validates
    each model description; one without a valueReference is rejected (the check can fail)."""
    from pathlib import Path

    from lxml import etree

    schema = etree.XMLSchema(file=str(Path(fmpy.__file__).parent / "schema" / "fmi3" / "fmi3ModelDescription.xsd"))
    for ident, path in fmi3_fmus.items():
        root = etree.fromstring(zipfile.ZipFile(path).read("modelDescription.xml"))
        assert root.get("fmiVersion") == "3.0"
        assert schema.validate(root), (ident, [str(e) for e in schema.error_log][:3])
    broken = etree.fromstring(zipfile.ZipFile(fmi3_fmus["BrakeDisc"]).read("modelDescription.xml"))
    del broken.find("ModelVariables")[1].attrib["valueReference"]
    assert not schema.validate(broken)


@pytest.mark.conformance
@pytest.mark.parametrize("ident", sorted(FMI3_SLAVES))
def test_fmpy_validation_of_the_fmi3_fmus_is_clean(fmi3_fmus, ident):
    """fmpy.validation.validate_fmu: XSD plus fmpy's FMI 3.0 rules (one independent variable,
    ModelStructure, start values, causality / variability, units)."""
    assert validate_fmu(str(fmi3_fmus[ident])) == []


class _Errors(logging.Handler):
    def __init__(self):
        super().__init__(logging.ERROR)
        self.messages = []

    def emit(self, record):
        self.messages.append(record.getMessage())


@pytest.mark.conformance
@pytest.mark.parametrize("ident", sorted(FMI3_SLAVES))
def test_toolbox_fmi3_check_is_clean(fmi3_fmus, ident):
    """fmu-manipulation-toolbox's ``fmutool -check`` as a second checker: its FMI 3.0 XSD check
    and its semantic rules of FMI 3.0.2 Sec. 2.4 (unique names and value references, allowed
    causality / variability / initial combinations, Output and InitialUnknown lists)."""
    from fmu_manipulation_toolbox.checker import OperationGenericCheck, OperationSemanticCheck
    from fmu_manipulation_toolbox.operations import FMU

    handler, log = _Errors(), logging.getLogger("fmu_manipulation_toolbox")
    log.addHandler(handler)
    try:
        xsd, semantic = OperationGenericCheck(), OperationSemanticCheck()
        with FMU(str(fmi3_fmus[ident])) as fmu:
            fmu.apply_operation(xsd)
            fmu.apply_operation(semantic)
    finally:
        log.removeHandler(handler)
    assert (xsd.compliant_with_version, semantic.errors, handler.messages) == ("3.0", [], [])


@pytest.mark.conformance
@pytest.mark.parametrize("ident", sorted(FMI3_SLAVES))
def test_fmi3_variables_are_the_fmi2_ones(private_fmus, fmi3_fmus, ident):
    """Every FMI 2.0 variable (documented interface) is in the FMI 3.0 FMU: same causality,
    variability, unit, min / max, start; elements ``x[k]`` of the FMI 2.0 FMU are element k of
    the Float64 array ``x`` (Dimension = the FMI 2.0 element count)."""
    md2, md3 = read_model_description(str(private_fmus[ident])), read_model_description(str(fmi3_fmus[ident]))
    v3 = {v.name: v for v in md3.modelVariables}
    counts = {}
    for v in md2.modelVariables:
        base, _, index = v.name.partition("[")
        if base in FMI2_ONLY:
            continue
        w = v3[base]
        k = int(index[:-1]) if index else 0
        counts[base] = counts.get(base, 0) + 1
        assert (w.causality, w.variability) == (v.causality, v.variability), v.name
        assert (w.unit, w.min, w.max) == (v.unit, v.min, v.max), v.name
        if v.start is not None and v.type == "Real":
            starts = str(w.start).split()
            assert float(starts[k] if len(starts) > 1 else starts[0]) == float(v.start), v.name
    for base, n in counts.items():
        dims = v3[base].dimensions
        assert (int(dims[0].start) if dims else 1) == n, base
    assert v3["time"].causality == "independent"
    assert md3.coSimulation.canGetAndSetFMUstate and md3.coSimulation.canSerializeFMUstate


@pytest.mark.conformance
@pytest.mark.parametrize("ident", sorted(FMI3_SLAVES))
def test_fmpy_simulates_each_fmi3_fmu(fmi3_fmus, ident):
    """fmpy.simulate_fmu (fmpy's FMI 3.0 co-simulation master) runs three default steps of the
    DefaultExperiment stepSize; the outputs are finite, arrays with their Dimension."""
    md = read_model_description(str(fmi3_fmus[ident]))
    h = float(md.defaultExperiment.stepSize)
    result = fmpy.simulate_fmu(str(fmi3_fmus[ident]), stop_time=3 * h, step_size=h, output_interval=h)
    assert result["time"][-1] == pytest.approx(3 * h)
    for v in md.modelVariables:
        if v.causality == "output" and v.type == "Float64":
            values = np.asarray(result[v.name][-1], float)
            assert np.all(np.isfinite(values)), v.name
            assert values.size == (int(v.dimensions[0].start) if v.dimensions else 1), v.name


# the same numbers ----------------------------------------------------------------
def _rig_run(paths: dict, steps: int, h: float) -> dict:
    """The five rig components of Fig. 5.5 from rest under a fixed-step Jacobi loop (inputs held
    over the step): every step reads all connected outputs, sets all connected inputs, steps
    every FMU. Returns the recorded contact forces, modal states and vibrometer readings."""
    sc = load_scenario(ROOT / "scenarios" / "fig5_5_tuned.toml")
    system = pin_on_disc_system(sc)
    log: list = []
    slaves = {i.name: _Slave(paths[i.model], i.name, log) for i in system.instances}
    try:
        for inst in system.instances:
            slaves[inst.name].start(inst.parameters)
        sources, targets = {}, {}
        for src, dst in system.connections:
            (si, sv), (ti, tv) = src.split(".", 1), dst.split(".", 1)
            sources.setdefault(si, []).append(sv)
            targets.setdefault(ti, []).append((tv, si, sv))
        record = {"f_n": [], "disc.q": [], "pin.q": [], "ldv": []}
        for n in range(steps):
            out = {name: dict(zip(names, slaves[name].get(names))) for name, names in sources.items()}
            for name, wires in targets.items():
                slaves[name].set_reals([tv for tv, _, _ in wires], [out[si][sv] for _, si, sv in wires])
            for s in slaves.values():
                s.step(n * h, h)
            record["f_n"].append(slaves["contact"].get([f"f_n[{k}]" for k in range(13)]))
            record["disc.q"].append(slaves["disc"].get([f"q[{k}]" for k in range(64)]))
            record["pin.q"].append(slaves["pin"].get([f"q[{k}]" for k in range(32)]))
            record["ldv"].append(slaves["ldv_circular"].get(["measured_velocity"]))
    finally:
        for s in slaves.values():
            s.close()
    assert not [m for status, m in log if status >= 3], log
    return {k: np.array(v) for k, v in record.items()}


@pytest.mark.validation
def test_rig_components_give_the_fmi2_numbers(private_fmus, fmi3_fmus):
    """400 steps of 0.5 us (the rig FMUs' DefaultExperiment step) through the five FMI 2.0 and
    the five FMI 3.0 FMUs: contact forces, disc and pin modal coordinates and the vibrometer
    reading are identical (exact identity: one slave code, the same doubles in)."""
    fmi2, fmi3 = _rig_run(private_fmus, 400, 5e-7), _rig_run(fmi3_fmus, 400, 5e-7)
    assert np.abs(fmi2["f_n"][-1]).max() > 0.5  # the contact is loaded (~1 N a node): not a comparison of zeros
    assert np.abs(fmi2["disc.q"]).max() > 0.0 and np.abs(fmi2["pin.q"]).max() > 0.0
    for key in fmi2:
        assert np.array_equal(fmi2[key], fmi3[key]), (key, np.abs(fmi2[key] - fmi3[key]).max())


@pytest.mark.validation
def test_brake_fmu_gives_the_fmi2_numbers(private_fmus, fmi3_fmus):
    """PinOnDiscBrake: 8 steps of 1 ms (its DefaultExperiment step) over a disc speed ramp from
    4 rev/min and a load step; every Real output of the FMI 3.0 FMU equals the FMI 2.0 one
    (exact identity, as above)."""
    outputs = [
        "friction_torque",
        "normal_force",
        "friction_force",
        "friction_coefficient",
        "relative_velocity",
        "vibration_level",
        "squeal_frequency",
        "contact_loss_fraction",
        "disc_normal_velocity",
    ]
    runs = []
    for paths in (private_fmus, fmi3_fmus):
        log: list = []
        s = _Slave(paths["PinOnDiscBrake"], "brake", log)
        try:
            s.start({})
            rows = []
            for n in range(8):
                speed = 4 * 2 * math.pi / 60 * (1 + 0.1 * n)
                s.set_reals(["disc_speed", "disc_acceleration", "normal_load"], [speed, 0.0, 98.0 + 2.0 * (n >= 4)])
                s.step(n * 1e-3, 1e-3)
                rows.append(s.get(outputs))
            runs.append(np.array(rows))
        finally:
            s.close()
    assert np.abs(runs[0][:, 1]).min() > 50.0  # normal force ~ N / cos(alpha): the brake is loaded
    assert np.array_equal(runs[0], runs[1]), np.abs(runs[0] - runs[1]).max()


@pytest.mark.validation
def test_start_time_reaches_the_slave(private_fmus, fmi3_fmus):
    """RigDrive with a speed ramp started at t0 = 0.5 s (fmi3EnterInitializationMode's startTime,
    which pythonfmu3 drops and our shim hands on; FMI 2.0: fmi2SetupExperiment): the speed at
    initialization and after a step is the FMI 2.0 FMU's, which is the profile at t0 (4 + 36 t
    rev/min: the profile's own piecewise-linear definition)."""
    speeds = []
    for paths in (private_fmus, fmi3_fmus):
        s = _Slave(paths["RigDrive"], "drive", [])
        try:
            if s.version == 3:
                s.fmu.enterInitializationMode(startTime=0.5)
            else:
                s.fmu.setupExperiment(startTime=0.5)
                s.fmu.enterInitializationMode()
            s.set("profile", "0 4; 1 40")
            s.fmu.exitInitializationMode()
            first = s.get(["speed"])[0]
            s.step(0.5, 1e-3)
            speeds.append((first, s.get(["speed"])[0]))
        finally:
            s.close()
    assert speeds[0] == speeds[1]
    assert speeds[1][0] == pytest.approx((4 + 36 * 0.5) * 2 * math.pi / 60, rel=1e-12)


# errors and state ------------------------------------------------------------------
def _fmi2_message(path, name, value):
    """The FMI 2.0 FMU's log messages for a refused parameter (the check's other interface)."""
    from brakesqueal.cosim.fmu_log import host_callbacks, release_callbacks

    messages = []
    md = read_model_description(str(path))
    d = extract(str(path))
    fmu = FMU2Slave(
        guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="disc"
    )
    callbacks = host_callbacks(lambda status, category, message: messages.append(message))
    try:
        fmu.instantiate(callbacks=callbacks)
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal([next(v.valueReference for v in md.modelVariables if v.name == name)], [value])
        with pytest.raises(fmpy.fmi1.FMICallException):
            fmu.exitInitializationMode()
        fmu.freeInstance()
    finally:
        release_callbacks(callbacks)
        shutil.rmtree(d, ignore_errors=True)
    return messages


@pytest.mark.conformance
def test_refusals_are_fmi3_errors_with_the_fmi2_messages(private_fmus, fmi3_fmus):
    """FMI 3.0 error statuses (fmi3Error = 3, FMI 3.0 Sec. 2.2.3) where the FMI 2.0 FMU returns
    fmi2Error: a parameter below its schema minimum at fmi3ExitInitializationMode with the FMI
    2.0 FMU's message, and the later fmi3DoStep refused; a NaN input at fmi3SetFloat64 with
    nothing set; a fixed parameter set during the run, a value of the wrong type and a read of
    the wrong type or of no variable refused (fmi3Error, the instance goes on); a
    brake step that is not a multiple of sample_interval is fmi3Discard (= 2), logged."""
    from fmpy.fmi1 import FMICallException

    log: list = []
    s = _Slave(fmi3_fmus["BrakeDisc"], "disc", log)
    try:
        s.fmu.enterInitializationMode(startTime=0.0)
        s.set("thickness", -0.02)
        with pytest.raises(FMICallException, match="status 3"):
            s.fmu.exitInitializationMode()
        refused = [m for status, m in log if status == 3]
        assert refused and "thickness = -0.02" in refused[0] and "must be > 0 m" in refused[0]
        assert refused[0] in _fmi2_message(private_fmus["BrakeDisc"], "thickness", -0.02)
        with pytest.raises(FMICallException, match="status 3"):
            s.step(0.0, 5e-7)
        s.fmu.reset()
        with pytest.raises(FMICallException, match="status 3"):
            s.step(0.0, 5e-7)  # before initialization
        assert "refused before fmi3ExitInitializationMode" in log[-1][1]
        s.start({})
        with pytest.raises(FMICallException, match="status 3"):
            s.step(0.0, 0.0)
        log.clear()
        with pytest.raises(FMICallException, match="status 3"):
            s.set_reals(["f_n[0]", "f_n[1]"], [1.0, math.nan])
        assert "f_n[1] = nan is invalid: must be finite" in log[-1][1] and "nothing was set" in log[-1][1]
        assert s.get(["f_n[0]"])[0] == 0.0  # nothing was set
        with pytest.raises(FMICallException, match="status 3"):
            s.set("outer_radius", 0.2)
        assert "'outer_radius' cannot be set during the run" in log[-1][1]
        with pytest.raises(FMICallException, match="status 3"):
            s.fmu.setFloat64([0], [1.0])  # value reference 0: the String initialization_error
        assert "value reference 0 is the String variable 'initialization_error', not a Float64" in log[-1][1]
        with pytest.raises(FMICallException, match="status 3"):
            s.fmu.getFloat64([9999], 1)
        assert "value reference 9999 is not a variable of BrakeDisc, not a Float64; nothing was read" in log[-1][1]
        with pytest.raises(FMICallException, match="status 3"):
            s.fmu.getInt32([s.vars["f_n"].valueReference], 13)
        assert "is the Float64 variable 'f_n', not a Int32; nothing was read" in log[-1][1]
        s.step(0.0, 5e-7)  # the instance goes on after a refused call
    finally:
        s.close()
    log.clear()
    brake = _Slave(fmi3_fmus["PinOnDiscBrake"], "brake", log)
    try:
        brake.start({})
        with pytest.raises(FMICallException, match="status 2"):  # fmi3Discard: not a multiple of 10 us
            brake.step(0.0, 1.5e-5)
        assert log and log[-1][0] == 3 and "sample_interval" in log[-1][1]
    finally:
        brake.close()


@pytest.mark.conformance
def test_fmi3_state_round_trip_continues_bit_identically(fmi3_fmus):
    """fmi3GetFMUState / fmi3SerializeFMUState / fmi3DeSerializeFMUState / fmi3SetFMUState
    (canGetAndSetFMUState, canSerializeFMUState): a step after restoring the serialized state
    gives the same modal state as the step taken from it the first time."""
    s = _Slave(fmi3_fmus["BrakePin"], "pin", [])
    try:
        s.start({})
        s.set_reals([f"f_x[{k}]" for k in range(13)], [5.0] * 13)
        s.step(0.0, 1e-6)
        state = s.fmu.deserializeFMUState(s.fmu.serializeFMUState(s.fmu.getFMUState()))
        s.step(1e-6, 1e-6)
        first = s.get([f"q[{k}]" for k in range(32)])
        s.fmu.setFMUState(state)
        s.step(1e-6, 1e-6)
        assert np.abs(first).max() > 0.0
        assert np.array_equal(first, s.get([f"q[{k}]" for k in range(32)]))
    finally:
        s.close()


@pytest.mark.conformance
def test_fmi3_fmu_of_other_code_is_refused_at_instantiation(fmi3_fmus):
    """One module per name and process (python_slaves/_fmi3.check_code, as the FMI 2.0 FMUs'
    entry module): an FMU whose bundled brakesqueal differs from the one imported here is
    refused at fmi3InstantiateCoSimulation (NULL, the reason logged); its own copy passes."""
    md = read_model_description(str(fmi3_fmus["RigDrive"]))
    d = extract(str(fmi3_fmus["RigDrive"]))
    log = []
    try:
        with open(f"{d}/resources/brakesqueal/_defaults.py", "a") as fh:
            fh.write("\n# changed after the build\n")
        fmu = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="RigDrive", instanceName="drive")
        with pytest.raises(Exception, match="instantiate"):
            fmu.instantiate(logMessage=lambda env, status, category, message: log.append(message.decode()))
        assert any("bundled brakesqueal" in m and "differs from the brakesqueal already imported" in m for m in log)
    finally:
        shutil.rmtree(d, ignore_errors=True)
    s = _Slave(fmi3_fmus["RigDrive"], "drive", log)  # the unmodified FMU
    try:
        s.start({})
        s.step(0.0, 1e-3)
        assert s.get(["speed"])[0] == pytest.approx(4 * 2 * math.pi / 60)
    finally:
        s.close()


@pytest.mark.validation
@pytest.mark.parametrize(
    "ident, knowns, unknowns",
    [
        ("BrakeDisc", ("f_n", "f_t"), ("w", "dw", "probe_velocity")),
        ("BrakePin", ("f_x", "f_y"), ("u_x", "du_y", "q")),
        ("FrictionInterface", ("disc.w", "pin.u_x", "pin.du_y"), ("f_n", "f_t", "f_x")),
    ],
)
def test_directional_derivatives_are_the_fmi2_ones(private_fmus, fmi3_fmus, ident, knowns, unknowns):
    """fmi3GetDirectionalDerivative (providesDirectionalDerivatives; our shim routes it to the
    FMI 2.0 slave) equals fmi2GetDirectionalDerivative of the FMI 2.0 FMU for the same seed over
    the whole force / motion arrays, bit for bit (exact identity: the same slave code); a known
    that is not an input with a derivative is fmi3Error, logged with its name."""
    from fmpy.fmi1 import FMICallException

    md2, md3 = read_model_description(str(private_fmus[ident])), read_model_description(str(fmi3_fmus[ident]))
    cs3 = ET.fromstring(zipfile.ZipFile(fmi3_fmus[ident]).read("modelDescription.xml")).find("CoSimulation")
    assert cs3.get("providesDirectionalDerivatives") == "true"  # fmpy 0.3.32 reads only the FMI 2.0 spelling
    assert md2.coSimulation.providesDirectionalDerivative
    v2, v3 = {v.name: v for v in md2.modelVariables}, {v.name: v for v in md3.modelVariables}
    size = {name: int(v3[name].dimensions[0].start) for name in knowns + unknowns}
    seed = np.sin(np.arange(sum(size[k] for k in knowns)) + 1.0)
    results, logs = [], []
    for path in (private_fmus[ident], fmi3_fmus[ident]):
        log: list = []
        s = _Slave(path, "x", log)
        try:
            s.start({})
            if ident == "FrictionInterface":  # pin.u_x = 2e-5 m closes the contact: a non-zero tangent
                s.set_reals([f"pin.u_x[{k}]" for k in range(13)], [2e-5] * 13)
            else:
                s.step(0.0, 5e-7)
            if s.version == 2:
                ku = [v2[f"{n}[{k}]"].valueReference for n in knowns for k in range(size[n])]
                uu = [v2[f"{n}[{k}]"].valueReference for n in unknowns for k in range(size[n])]
                results.append(np.array(s.fmu.getDirectionalDerivative(uu, ku, list(seed))))
            else:
                results.append(
                    np.array(
                        s.fmu.getDirectionalDerivative(
                            [v3[n].valueReference for n in unknowns],
                            [v3[n].valueReference for n in knowns],
                            list(seed),
                            sum(size[n] for n in unknowns),
                        )
                    )
                )
                with pytest.raises(FMICallException, match="status 3"):
                    s.fmu.getDirectionalDerivative(
                        [v3[unknowns[0]].valueReference], [v3["time"].valueReference], [1.0], size[unknowns[0]]
                    )
                logs = [m for status, m in log if status == 3]
        finally:
            s.close()
    assert np.abs(results[0]).max() > 0.0
    assert np.array_equal(results[0], results[1])
    assert logs and "known value reference" in logs[-1]


@pytest.mark.slow
@pytest.mark.validation
def test_fmi3_builds_are_reproducible_and_tracked(tmp_path):
    """Documented interface (docs/fmus.md, FMI 3.0 FMUs): building twice from the same sources
    gives the same bytes; a fresh build is not stale, a missing FMU makes it stale."""
    from brakesqueal.cosim.build_fmi3 import is_stale_fmi3

    a, b = build_fmus_fmi3(tmp_path / "a", force=True), build_fmus_fmi3(tmp_path / "b", force=True)
    for k in FMI3_SLAVES:
        assert a[k].read_bytes() == b[k].read_bytes(), k
    assert not is_stale_fmi3(tmp_path / "a")
    a["RigDrive"].unlink()
    assert is_stale_fmi3(tmp_path / "a")
