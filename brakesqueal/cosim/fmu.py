"""Thin fmpy layer: load an FMU instance, set parameters, and fast vector ports.

A :class:`Port` is a fixed list of Real variables with preallocated ctypes buffers (the
co-simulation loop reads and writes the same vectors every step); every FMI call goes
through fmpy's status-checking wrappers and is counted per instance.
"""

from __future__ import annotations

import ctypes
import re
import shutil
import tempfile
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2FMUstate, fmi2Real, fmi2ValueReference

from ..errors import NumericalError, ParameterError
from .fmu_log import host_callbacks

__all__ = ["FmuInstance", "Port", "DerivativePort"]


def _integer(variable, value, name: str) -> int:
    """An Integer value; for a choice parameter (documented codes 'k = label' in its
    description, brakesqueal.cosim.metadata.CHOICES) a label gives its code."""
    if not isinstance(value, str):
        return int(value)
    codes = {label: int(k) for k, label in re.findall(r"(\d+) = (\w+)", variable.description or "")}
    if value not in codes:
        raise ParameterError(name, value, "must be one of " + (", ".join(repr(k) for k in codes) or "an integer"))
    return codes[value]


class Port:
    """Real variables ``names`` of one instance, read / written as a numpy vector."""

    def __init__(self, inst: "FmuInstance", names: list[str]):
        self.inst, self.names = inst, list(names)
        n = len(self.names)
        self.n = n
        self._vr = (fmi2ValueReference * n)(*[inst.vr(nm) for nm in self.names])
        self._buf = (fmi2Real * n)()
        self._view = np.ctypeslib.as_array(self._buf)

    @property
    def vrs(self) -> list[int]:
        """The value references, in the order of ``names``."""
        return list(self._vr)

    def values(self) -> np.ndarray:
        """The values last set or read (no FMI call)."""
        return self._view.copy()

    def get(self) -> np.ndarray:
        self.inst.calls += 1
        self.inst.fmu.fmi2GetReal(self.inst.fmu.component, self._vr, self.n, self._buf)
        return self._view.copy()

    def set(self, values) -> None:
        """Write the values; a value the FMU refuses (NaN, inf, outside the input's min / max:
        fmi2Error, nothing set) raises NumericalError with the FMU's message."""
        self._view[:] = values
        self.inst.calls += 1
        try:
            self.inst.fmu.fmi2SetReal(self.inst.fmu.component, self._vr, self.n, self._buf)
        except FMICallException:
            raise NumericalError(f"{self.inst.name}: fmi2SetReal refused: {self.inst.last_message()}") from None


class DerivativePort(Port):
    """First time derivatives of Real inputs ``names`` over the coming step (FMI 2.0
    fmi2SetRealInputDerivatives, order 1: the FMU holds each input linear over the step)."""

    def __init__(self, inst: "FmuInstance", names: list[str]):
        super().__init__(inst, names)
        self._order = (ctypes.c_int * self.n)(*([1] * self.n))

    def get(self) -> np.ndarray:  # pragma: no cover - derivatives are written only
        raise NotImplementedError("input derivatives are set, not read")

    def set(self, values) -> None:
        self._view[:] = values
        self.inst.calls += 1
        try:
            self.inst.fmu.fmi2SetRealInputDerivatives(self.inst.fmu.component, self._vr, self.n, self._order, self._buf)
        except FMICallException:
            raise NumericalError(
                f"{self.inst.name}: fmi2SetRealInputDerivatives refused: {self.inst.last_message()}"
            ) from None


class FmuInstance:
    """One instantiated FMU (fmpy FMU2Slave) with its variable table."""

    def __init__(self, fmu_path: str | Path, name: str, logger=None):
        path = Path(fmu_path)
        if not path.is_file():
            raise ParameterError("fmu", str(path), "must be an existing .fmu file (run `brakesqueal build-fmus`)")
        self.name = name
        self.path = path
        self._dir = extract(str(path), unzipdir=tempfile.mkdtemp(prefix=f"bsq_{name}_"))
        self.md = read_model_description(self._dir)
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.messages: list[tuple[int, str]] = []
        self.calls = 0
        self.steps = 0

        self._logger = logger
        self._callbacks = host_callbacks(self._on_log)  # see fmu_log: one logger per process
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self._dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate(loggingOn=False, callbacks=self._callbacks)

    def _on_log(self, status: int, category: str, message: str) -> None:
        self.messages.append((status, message))
        if self._logger is not None:
            self._logger(self.name, status, message)

    def last_message(self) -> str:
        """The FMU's last logged message ("no message" if none)."""
        return self.messages[-1][1] if self.messages else "no message"

    def vr(self, name: str) -> int:
        try:
            return self.variables[name].valueReference
        except KeyError:
            raise ParameterError(f"{self.name}.variable", name, f"is not a variable of {self.path.name}") from None

    def port(self, names: list[str]) -> Port:
        return Port(self, names)

    def derivative_port(self, names: list[str]) -> DerivativePort:
        """Input derivatives of ``names``; the FMU must declare canInterpolateInputs."""
        if not self.md.coSimulation.canInterpolateInputs:
            raise ParameterError(
                f"{self.name}.canInterpolateInputs",
                False,
                f"{self.path.name} must interpolate inputs (first-order hold)",
            )
        return DerivativePort(self, names)

    def set_parameters(self, values: dict) -> None:
        """Set parameters / start values by name, typed from the model description."""
        for name, value in values.items():
            v = self.variables.get(name)
            if v is None:
                raise ParameterError(f"{self.name}.{name}", value, f"is not a variable of {self.path.name}")
            vr = [v.valueReference]
            self.calls += 1
            if v.type == "Real":
                self.fmu.setReal(vr, [float(value)])
            elif v.type == "Integer":
                self.fmu.setInteger(vr, [_integer(v, value, f"{self.name}.{name}")])
            elif v.type == "Boolean":
                self.fmu.setBoolean(vr, [bool(value)])
            else:
                self.fmu.setString(vr, [str(value)])

    def get_real(self, names: list[str]) -> np.ndarray:
        self.calls += 1
        return np.array(self.fmu.getReal([self.vr(n) for n in names]))

    def directional_derivative(self, unknown: list[int], known: list[int], seed) -> np.ndarray:
        """fmi2GetDirectionalDerivative: d unknowns / d knowns . seed (value references); a
        refusal raises NumericalError with the FMU's message."""
        self.calls += 1
        try:
            return np.array(self.fmu.getDirectionalDerivative(list(unknown), list(known), [float(v) for v in seed]))
        except FMICallException:
            raise NumericalError(f"{self.name}: fmi2GetDirectionalDerivative refused: {self.last_message()}") from None

    def get_integer(self, name: str) -> int:
        self.calls += 1
        return int(self.fmu.getInteger([self.vr(name)])[0])

    def initialization_error(self) -> str:
        self.calls += 1
        return self.fmu.getString([self.vr("initialization_error")])[0].decode()

    def setup(self, start_time: float = 0.0) -> None:
        self.fmu.setupExperiment(startTime=start_time)

    def enter_initialization(self) -> None:
        self.fmu.enterInitializationMode()

    def exit_initialization(self) -> None:
        error = self.initialization_error()
        if error:
            raise ParameterError(self.name, error, "the FMU refused its parameters")
        self.fmu.exitInitializationMode()

    def step(self, t: float, h: float) -> None:
        self.calls += 1
        self.steps += 1
        status = self.fmu.fmi2DoStep(self.fmu.component, t, h, 0)
        if status != 0:
            last = self.messages[-1][1] if self.messages else "no message"
            raise NumericalError(f"{self.name}: fmi2DoStep at t = {t:.9g} s returned status {status}: {last}")

    def get_state(self, state=None):
        self.calls += 1
        if state is None:
            state = fmi2FMUstate()
        self.fmu.fmi2GetFMUstate(self.fmu.component, ctypes.byref(state))
        return state

    def set_state(self, state) -> None:
        self.calls += 1
        self.fmu.fmi2SetFMUstate(self.fmu.component, state)

    def free_state(self, state) -> None:
        self.fmu.fmi2FreeFMUstate(self.fmu.component, ctypes.byref(state))

    def close(self) -> None:
        try:
            self.fmu.terminate()
        except FMICallException:  # terminate after an error may itself fail
            pass
        self.fmu.freeInstance()
        shutil.rmtree(self._dir, ignore_errors=True)
