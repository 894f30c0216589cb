"""Common FMI 2.0 plumbing of the brakesqueal slaves (no physics here).

:class:`Fmi2Slave` extends ``pythonfmu.Fmi2Slave`` (same name: pythonfmu's loader finds the
slave class by the text ``class X(Fmi2Slave):``) with

* variable helpers (``brakesqueal.cosim.slave_variables``): scalars and node arrays
  ``name[h]`` bound to numpy arrays, every one with a description ending in its unit;
* a standard-conforming ModelStructure: every output and every calculated parameter is an
  InitialUnknown, outputs list their dependencies (pythonfmu 0.7.0 writes neither, which
  ``fmpy validate`` rejects);
* the internal state (modal coordinates, time, random generator) inside the FMU state,
  so that fmi2GetFMUstate / fmi2SetFMUstate roll back and serialization round-trips it;
* parameter errors logged (category logStatusError) with the variable name, its value
  and the valid range before initialization is refused.
"""
from __future__ import annotations

import dataclasses
import functools
import os
import sys

import numpy as np
from pythonfmu import Fmi2Causality, Fmi2Variability
from pythonfmu import Fmi2Slave as _PythonFmuSlave
from pythonfmu.enums import Fmi2Initial, Fmi2Status
from pythonfmu.variables import String

from brakesqueal.cosim.slave_checks import ChecksMixin
from brakesqueal.cosim.slave_derivatives import (
    DERIVATIVE_VR_OFFSET,
    DIRECTIONAL_VR_OFFSET,
    DerivativesMixin,
)
from brakesqueal.cosim.slave_description import DescriptionMixin
from brakesqueal.cosim.slave_state import REFUSED as _REFUSED
from brakesqueal.cosim.slave_state import StateMixin
from brakesqueal.cosim.slave_variables import VariablesMixin
from brakesqueal.modal.beam import BEAM_PARAMS

__all__ = ["Fmi2Slave", "drop_stale_modules", "DERIVATIVE_VR_OFFSET", "DIRECTIONAL_VR_OFFSET", "PIN_ELEMENTS"]

# the pin's Timoshenko elements in an FMU (the package allows 1000): its build (calibrated clamp,
# all modes) grows ~n^2.5, measured under load here 4.5 s at 100, 26 s at 200, > 5 min at 1000
# (the fuzz's hang); 120 is twice the default 60
PIN_ELEMENTS = dataclasses.replace(BEAM_PARAMS["elements"], hi=120)


def drop_stale_modules() -> None:
    """Forget cached modules whose files are gone. Each FMU bundles this package; a host
    that ran another brakesqueal FMU and deleted its extraction folder leaves modules
    cached from there, and any later lazy import from them would fail. Dropped modules
    are imported again from this FMU's resources (first on sys.path)."""
    for name in list(sys.modules):
        if name in ("_fmi2", "brakesqueal", "pythonfmu") or name.startswith(("brakesqueal.", "pythonfmu.")):
            path = getattr(sys.modules[name], "__file__", None)
            if path and not os.path.exists(path):
                del sys.modules[name]


def _refusing(method):
    """fmi2GetReal / fmi2SetReal whose failure is logged (logStatusError) naming the variables of
    the call and the reason, NaN for the values asked for: the FMI wrapper returns fmi2Error for
    a call during which the slave logged an error (an exception would be pythonfmu's fmi2Fatal)."""
    @functools.wraps(method)
    def call(self, vrs, *values):
        try:
            return method(self, vrs, *values)
        except _REFUSED as exc:
            self.log(f"{self.instance_name}: fmi2{'Set' if values else 'Get'}Real of {self._names(vrs)} refused: "
                     f"{type(exc).__name__}: {exc}", status=Fmi2Status.error, category="logStatusError")
            return None if values else [float("nan")] * len(vrs)
    return call


def _checked_step(do_step):
    """``do_step`` refused (logged, fmi2Discard) while the parameters are refused: a tunable
    parameter set out of its range during the run leaves no unit to step."""
    @functools.wraps(do_step)
    def step(self, current_time, step_size):
        error = self._check_parameters()
        if error:
            self.log(f"fmi2DoStep from t = {current_time:.9g} s refused: {error}", status=Fmi2Status.error,
                     category="logStatusError")
            return False
        return do_step(self, current_time, step_size)
    return step


class Fmi2Slave(VariablesMixin, ChecksMixin, DerivativesMixin, StateMixin, DescriptionMixin, _PythonFmuSlave):
    """Base of the brakesqueal slaves; subclasses set ``model_identifier`` and
    implement ``_initialise`` (build the unit from parameters), ``do_step``,
    ``_internal_state`` / ``_restore_internal_state``."""

    author = "brakesqueal"
    license = "MIT"
    version = "0.1.0"
    nodes = 13  # N_c contact nodes, thesis Sec. 4.3: fixed when the FMU is built
    # input (array) name -> (min, max): the valid range of each Real input, owned by the component
    # the FMU wraps (its INPUT_RANGES); the FMI wrapper refuses a value outside it at fmi2SetReal
    input_ranges: dict = {}

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if "do_step" in cls.__dict__:  # every slave's step checks the parameters first
            cls.do_step = _checked_step(cls.__dict__["do_step"])
        for name in ("get_real", "set_real"):  # a failure is a logged refusal, not an exception
            if name in cls.__dict__:
                setattr(cls, name, _refusing(cls.__dict__[name]))

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._arrays: dict[str, np.ndarray] = {}
        self._scalar_names: list[str] = []
        self._dependencies: dict[str, tuple[str, ...]] = {}
        self.unit = None
        self.modal = False  # a modal body (disc, pin): state x = [q, q'] in ``self.unit.x``
        self._time = 0.0
        self._in_init = False
        self._built_for = None
        self._build_error = ""
        self._parameter_vrs = None
        self._parameters_touched = True
        self._choices: dict[str, tuple[str, int, int]] = {}  # choice variable -> (kind, min, max code)
        self._rates: dict[str, np.ndarray] = {}  # first-order-hold rates of interpolated inputs
        self._rate_of: dict[int, tuple[np.ndarray, int]] = {}  # input value reference -> (rates, index)
        self._seed: dict[int, float] = {}  # fmi2GetDirectionalDerivative: known value reference -> seed
        self._untracked: set[str] = set()  # parameters whose change does not rebuild the unit
        self._input_bounds: dict[str, tuple[float, float]] = {}  # Real input -> (min, max)
        self._last_step = 0.0  # size of the last fmi2DoStep [s]
        # value reference 0 in every brakesqueal FMU: "" or the reason the parameters are
        # refused (read by the FMI wrapper before fmi2ExitInitializationMode)
        self.register_variable(String("initialization_error", causality=Fmi2Causality.local,
                                      variability=Fmi2Variability.discrete, initial=Fmi2Initial.calculated,
                                      description="Why the parameters are refused (empty when valid) [-]",
                                      getter=self._check_parameters))

    # FMI entry points ---------------------------------------------------------------
    def _parameter_values(self) -> tuple:
        vals = [v.getter() for v in self.vars.values()
                if v.causality == Fmi2Causality.parameter and v.name not in self._untracked]
        return tuple(vals)

    def _touch(self, vrs) -> None:
        if self._parameter_vrs is None:
            self._parameter_vrs = {v.value_reference for v in self.vars.values()
                                   if v.causality == Fmi2Causality.parameter}
        if not self._parameters_touched and any(vr in self._parameter_vrs for vr in vrs):
            self._parameters_touched = True

    @_refusing
    def set_real(self, vrs, values):
        if vrs and vrs[0] >= DERIVATIVE_VR_OFFSET:  # input derivatives from the FMI wrapper
            self._set_input_derivatives(vrs, values)
            return
        if vrs and vrs[0] >= DIRECTIONAL_VR_OFFSET:  # the seed of fmi2GetDirectionalDerivative
            self._seed = {vr - DIRECTIONAL_VR_OFFSET: float(v) for vr, v in zip(vrs, values)}
            return
        self._touch(vrs)
        super().set_real(vrs, values)

    @_refusing
    def get_real(self, vrs):
        if vrs and DIRECTIONAL_VR_OFFSET <= vrs[0] < DERIVATIVE_VR_OFFSET:
            seed, self._seed = self._seed, {}
            unknown = [vr - DIRECTIONAL_VR_OFFSET for vr in vrs]
            try:
                return [float(v) for v in self.directional_derivative(unknown, seed)]
            except ValueError as exc:  # ParameterError, or a variable without a derivative
                self.log(f"{self.instance_name}: fmi2GetDirectionalDerivative of {self._names(unknown)}: {exc}",
                         status=Fmi2Status.error,
                         category="logStatusError")
                return [float("nan")] * len(vrs)
        if self.modal and self._in_init and not self._check_parameters():
            self.unit.x = self.parse(lambda: self.initial_modal_state(self.unit.n))
            self._publish()
        return super().get_real(vrs)

    def set_integer(self, vrs, values):
        self._touch(vrs)
        super().set_integer(vrs, values)

    def set_boolean(self, vrs, values):
        self._touch(vrs)
        super().set_boolean(vrs, values)

    def set_string(self, vrs, values):
        self._touch(vrs)
        super().set_string(vrs, values)

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._time = start_time

    def enter_initialization_mode(self):
        self._in_init = True

    def exit_initialization_mode(self):
        error = self._check_parameters()
        if not error:
            try:
                self._start()
            except ValueError as exc:
                error = f"{self.instance_name}: {exc}"
        self.init_refusal = error  # read by the FMI 3.0 slave (_fmi3.py)
        if error:  # fmi2Error from the FMI wrapper (logged error); the instance stays in initialization
            self.log(error, status=Fmi2Status.error, category="logStatusError")
            return False
        self._in_init = False
        return True

    def _build(self):  # pragma: no cover - interface
        """The component unit from the current parameters (raises ParameterError)."""
        raise NotImplementedError

    def _start(self) -> None:
        """Set the initial state at the end of initialization (modal bodies: q0, dq0; the
        linearization is written if asked)."""
        if self.modal:
            self.unit.x = self.parse(lambda: self.initial_modal_state(self.unit.n))
            self._publish()
            self.export_linearization(self._state_space())

    def _internal_state(self) -> dict:
        if self.modal:
            return {"x": self.unit.x.copy() if self.unit is not None else None, "time": self._time,
                    "last_step": self._last_step}
        return {"time": self._time}

    def _restore_internal_state(self, state: dict) -> None:
        self._time = state.get("time", 0.0)
        self._last_step = state.get("last_step", self._last_step)
        if self.modal and state.get("x") is not None and self.unit is not None:
            self.unit.x = np.array(state["x"], float)

    # modal bodies -----------------------------------------------------------------------
    def _publish(self) -> None:
        """Outputs from the unit's state (modal bodies)."""

    def _state_space(self):  # pragma: no cover - modal bodies define it
        raise NotImplementedError
