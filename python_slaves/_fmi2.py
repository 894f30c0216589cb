"""Common FMI 2.0 plumbing of the brakesqueal slaves (no physics here).

:class:`Fmi2Slave` extends ``pythonfmu.Fmi2Slave`` (same name: pythonfmu's loader finds the
slave class by the text ``class X(Fmi2Slave):``) with

* variable helpers: scalars and node arrays ``name[h]`` bound to numpy arrays, every one
  with a description ending in its unit;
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
from pythonfmu import Fmi2Causality, Fmi2Variability, Real
from pythonfmu import Fmi2Slave as _PythonFmuSlave
from pythonfmu.enums import Fmi2Initial, Fmi2Status
from pythonfmu.variables import Boolean, Integer, String

from brakesqueal._defaults import defaults_of
from brakesqueal.components.friction import FRICTION_LAWS
from brakesqueal.cosim.slave_checks import ChecksMixin
from brakesqueal.cosim.slave_derivatives import (
    DERIVATIVE_VR_OFFSET,
    DIRECTIONAL_VR_OFFSET,
    DerivativesMixin,
)
from brakesqueal.cosim.slave_description import DescriptionMixin
from brakesqueal.cosim.slave_state import REFUSED as _REFUSED
from brakesqueal.cosim.slave_state import StateMixin
from brakesqueal.errors import ParameterError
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


_CAUSALITY = {"parameter": Fmi2Causality.parameter, "input": Fmi2Causality.input,
              "output": Fmi2Causality.output, "local": Fmi2Causality.local}
_TYPES = {float: Real, int: Integer, bool: Boolean, str: String}


class Fmi2Slave(ChecksMixin, DerivativesMixin, StateMixin, DescriptionMixin, _PythonFmuSlave):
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

    # variable helpers -------------------------------------------------------------
    def scalar(self, name: str, causality: str, default, description: str, tunable: bool = False,
               depends_on: tuple[str, ...] = ()):
        """Register attribute ``name`` (created with ``default``) as an FMU variable."""
        setattr(self, name, default)
        self._scalar_names.append(name)
        cls = _TYPES[type(default)]
        kw = {"causality": _CAUSALITY[causality], "description": description,
              "getter": lambda n=name: getattr(self, n), "setter": lambda v, n=name: setattr(self, n, v)}
        if causality == "parameter":
            kw["variability"] = Fmi2Variability.tunable if tunable else Fmi2Variability.fixed
        elif causality == "input" and cls is Real:
            kw["variability"] = Fmi2Variability.continuous
            self._input_bounds[name] = self._input_range(name)
        elif causality == "output":
            kw["variability"] = Fmi2Variability.continuous if cls is Real else Fmi2Variability.discrete
            kw["initial"] = Fmi2Initial.calculated
            self._dependencies[name] = depends_on
        self.register_variable(cls(name, **kw), nested=False)

    def array(self, name: str, size: int, causality: str, description: str,
              depends_on: tuple[str, ...] = (), start: float = 0.0) -> np.ndarray:
        """Register ``name[0] .. name[size-1]`` bound to a numpy array; ``description``
        may contain ``{h}`` for the index. Parameter arrays are fixed at initialization."""
        values = np.full(size, float(start))
        self._arrays[name] = values
        for h in range(size):
            kw = {"causality": _CAUSALITY[causality], "description": description.format(h=h),
                  "getter": (lambda a=values, k=h: float(a[k]))}
            if causality == "output":
                kw["variability"] = Fmi2Variability.continuous
                kw["initial"] = Fmi2Initial.calculated
                self._dependencies[f"{name}[{h}]"] = depends_on
            else:
                kw["variability"] = Fmi2Variability.fixed if causality == "parameter" else \
                    Fmi2Variability.continuous
                if causality == "input":
                    self._input_bounds[f"{name}[{h}]"] = self._input_range(name)
                kw["setter"] = (lambda v, a=values, k=h: a.__setitem__(k, v))
                kw["start"] = float(start)
            self.register_variable(Real(f"{name}[{h}]", **kw), nested=False)
        return values

    def _input_range(self, name: str) -> tuple[float, float]:
        """(min, max) of Real input (array) ``name`` from the component's ``input_ranges``."""
        if name not in self.input_ranges:
            raise KeyError(f"{type(self).__name__}: input {name!r} has no range in input_ranges (the "
                           f"component's INPUT_RANGES)")
        lo, hi = self.input_ranges[name]
        return float(lo), float(hi)

    def choice(self, name: str, default: str, kind: str, description: str, tunable: bool = False) -> None:
        """A parameter chosen from the labels ``CHOICES[kind]`` (brakesqueal.cosim.metadata):
        an Integer code 1..n (min 1, max n; the codes listed in the description). The
        attribute holds the label; an unknown code is kept as the number, which the
        component's validation refuses with the valid labels."""
        from brakesqueal.cosim.metadata import CHOICES, choice_text
        labels = CHOICES[kind]
        setattr(self, name, default)
        self._scalar_names.append(name)
        self._choices[name] = (kind, 1, len(labels))

        def get(n=name):
            value = getattr(self, n)
            return labels.index(value) + 1 if value in labels else int(value)

        def put(code, n=name):
            setattr(self, n, labels[code - 1] if 1 <= code <= len(labels) else int(code))

        text = f"{description}: {choice_text(kind)} [-]"
        self.register_variable(Integer(name, causality=Fmi2Causality.parameter, description=text,
                                       variability=Fmi2Variability.tunable if tunable else Fmi2Variability.fixed,
                                       getter=get, setter=put), nested=False)

    def interpolated(self, name: str) -> np.ndarray:
        """First-order hold of input array ``name``: its rates over the step, set by the master
        through fmi2SetRealInputDerivatives (order 1; 0 until set, kept until set again, part
        of the FMU state). Returns the rate array (same length as the input)."""
        rates = np.zeros(self._arrays[name].size)
        self._rates[name] = rates
        for h in range(rates.size):
            vr = next(v.value_reference for v in self.vars.values() if v.name == f"{name}[{h}]")
            self._rate_of[vr] = (rates, h)
        return rates

    def friction_parameters(self, prefix: str = "", tunable: bool = True) -> None:
        """One Real ``<prefix>friction.<law>.<parameter>`` per parameter of every friction law
        (names and start values: the law's dataclass fields and defaults), tunable or fixed."""
        for law, cls in FRICTION_LAWS.items():
            for key, value in defaults_of(cls).items():
                self.scalar(f"{prefix}friction.{law}.{key}", "parameter", float(value),
                            f"Parameter {key} of friction law {law} (used when friction_law = {law}; "
                            f"mu is a function of the normalised velocity V) [-]", tunable=tunable)

    def selected_friction(self, law, prefix: str = "") -> tuple[dict, dict]:
        """(parameters of friction law ``law``, rename of their scenario keys to FMU variables);
        both empty for an unknown law (the component validation refuses it)."""
        if law not in FRICTION_LAWS:
            return {}, {}
        names = {key: f"{prefix}friction.{law}.{key}" for key in defaults_of(FRICTION_LAWS[law])}
        return ({key: getattr(self, name) for key, name in names.items()},
                {f"contact.friction.{key}": name for key, name in names.items()})

    def compliance_parameters(self) -> None:
        """Tunable ``compliance_step`` and ``compliance_hold``: the step whose compliance
        fmi2GetDirectionalDerivative gives (changing them does not rebuild the body)."""
        self.scalar("compliance_step", "parameter", 0.0,
                    "Step size H of the step compliance given by fmi2GetDirectionalDerivative (0: the size of "
                    "the last fmi2DoStep; before the first, the DefaultExperiment stepSize) [s]", tunable=True)
        self.choice("compliance_hold", "first_order", "InputHold",
                    "Force inputs over the step of fmi2GetDirectionalDerivative: linear from their values at "
                    "the start (fixed) to those at the end (first_order), or held (zero_order)", tunable=True)
        self._untracked |= {"compliance_step", "compliance_hold"}

    def modal_state(self, slots: int, body: str) -> None:
        """Initial modal state parameters q0[k], dq0[k] and modal coordinate outputs q[k],
        dq[k] (k < ``slots``, fixed when the FMU is built; slots above the model's mode
        count stay 0), and the linearization export parameter."""
        self.array("q0", slots, "parameter", f"Initial modal displacement {{h}} of the {body} [m kg^0.5]")
        self.array("dq0", slots, "parameter", f"Initial modal velocity {{h}} of the {body} [m/s kg^0.5]")
        self.array("q", slots, "output", f"Modal displacement {{h}} of the {body} [m kg^0.5]")
        self.array("dq", slots, "output", f"Modal velocity {{h}} of the {body} [m/s kg^0.5]")
        self.scalar("linearization_file", "parameter", "",
                    "If set, the linear state space (A, B, C, D, names, units) at the inputs held at the "
                    "end of initialization is written there (.mat or .npz) [-]")
        self.modal = True

    def initial_modal_state(self, n: int) -> np.ndarray:
        """[q0, dq0] for a model of n modes; non-zero values beyond n are refused."""
        a = self._arrays
        slots = a["q0"].size
        if n > slots:
            raise ParameterError("max_frequency", getattr(self, "max_frequency", n),
                                 f"gives {n} modes; this FMU holds at most {slots} (rebuild with more slots)")
        for key in ("q0", "dq0"):
            extra = np.flatnonzero(a[key][n:])
            if extra.size:
                raise ParameterError(f"{key}[{n + extra[0]}]", float(a[key][n + extra[0]]),
                                     f"must be 0: the model has {n} modes")
        return np.concatenate([a["q0"][:n], a["dq0"][:n]])

    def publish_modal_state(self, x: np.ndarray) -> None:
        n = x.size // 2
        a = self._arrays
        a["q"][:n], a["dq"][:n] = x[:n], x[n:]

    def export_linearization(self, ss) -> None:
        if self.linearization_file:
            from brakesqueal.assembly.export import export_linear_model
            self.parse(lambda: export_linear_model(self.linearization_file, ss, param="linearization_file"))

    def inputs_of(self, *names: str) -> list[str]:
        """Names of all scalars of the given inputs (arrays expanded), for dependencies."""
        out = []
        for nm in names:
            out += [f"{nm}[{h}]" for h in range(self._arrays[nm].size)] if nm in self._arrays else [nm]
        return out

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












