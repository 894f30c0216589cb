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
import json
import os
import re
import sys
from xml.etree.ElementTree import SubElement

import numpy as np
from pythonfmu import Fmi2Causality, Fmi2Variability, Real
from pythonfmu import Fmi2Slave as _PythonFmuSlave
from pythonfmu.enums import Fmi2Initial, Fmi2Status
from pythonfmu.variables import Boolean, Integer, String

from brakesqueal._defaults import defaults_of
from brakesqueal.components.friction import FRICTION_LAWS
from brakesqueal.errors import BrakeSquealError, ParameterError
from brakesqueal.modal.beam import BEAM_PARAMS
from brakesqueal.schema import Param

__all__ = ["Fmi2Slave", "drop_stale_modules", "DERIVATIVE_VR_OFFSET", "DIRECTIONAL_VR_OFFSET", "PIN_ELEMENTS"]

# fmi2SetRealInputDerivatives (order 1) reaches the slave as fmi2SetReal on value reference
# input_vr + DERIVATIVE_VR_OFFSET: pythonfmu 0.7.0 does not implement it, our FMI wrapper
# (python_slaves/fmi2_wrapper.c, DERIVATIVE_VR_OFFSET there) forwards it this way
DERIVATIVE_VR_OFFSET = 0x40000000
# fmi2GetDirectionalDerivative (pythonfmu 0.7.0: not implemented) reaches the slave as fmi2SetReal
# of the seed on known_vr + DIRECTIONAL_VR_OFFSET, then fmi2GetReal on unknown_vr +
# DIRECTIONAL_VR_OFFSET; a NaN in the result is an error the slave has logged (the wrapper returns
# fmi2Error)
DIRECTIONAL_VR_OFFSET = 0x20000000
# internal steps one fmi2DoStep may take (this project's bound, so that every call returns within
# seconds: 1 s of PinOnDiscBrake at its default sample_interval); a longer communication step is
# refused, naming communicationStepSize. Slaves with costly internal steps set less.
MAX_INTERNAL_STEPS = 100_000
CHOICES_INPUT_HOLD = ("first_order", "zero_order")  # brakesqueal.cosim.metadata.CHOICES["InputHold"]
# the pin's Timoshenko elements in an FMU (the package allows 1000): its build (calibrated clamp,
# all modes) grows ~n^2.5, measured under load here 4.5 s at 100, 26 s at 200, > 5 min at 1000
# (the fuzz's hang); 120 is twice the default 60
PIN_ELEMENTS = dataclasses.replace(BEAM_PARAMS["elements"], hi=120)
COMPLIANCE_STEP = Param("compliance_step", 0.0, "s", sign="nonnegative",
                        doc="Step size H of the step compliance (0: the last fmi2DoStep's)")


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

# what a slave's computation raises on values it cannot use (extreme inputs, step sizes, states)
_REFUSED = (BrakeSquealError, ArithmeticError, ValueError, MemoryError)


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


class Fmi2Slave(_PythonFmuSlave):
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

    # directional derivatives (providesDirectionalDerivative) -----------------------------
    provides_directional_derivative = False

    def directional_derivative(self, unknown: list[int], seed: dict[int, float]) -> np.ndarray:
        """d unknowns / d knowns . seed (value references); raises ValueError with the reason."""
        error = self._check_parameters()
        if error:
            raise ValueError(f"the parameters are refused: {error}")
        return self._directional(unknown, seed)

    def _directional(self, unknown, seed):  # pragma: no cover - slaves that provide it define it
        raise ValueError("not provided by this FMU")

    def _name_of(self, vr: int) -> str:
        var = self.vars.get(vr)
        return var.name if var is not None else str(vr)

    def _names(self, vrs) -> str:
        """'a', 'b', 'c', ... of value references (shifted ones of the FMI wrapper: their variable)."""
        base = [vr - DERIVATIVE_VR_OFFSET if vr >= DERIVATIVE_VR_OFFSET else vr - DIRECTIONAL_VR_OFFSET
                if vr >= DIRECTIONAL_VR_OFFSET else vr for vr in list(vrs)]
        return ", ".join(repr(self._name_of(vr)) for vr in base[:3]) + (", ..." if len(base) > 3 else "")

    def input_seed(self, seed: dict[int, float], names: list[str]) -> np.ndarray:
        """The seed as a vector over the inputs ``names`` (in that order); another known
        variable is refused."""
        index = {v.value_reference: names.index(v.name) for v in self.vars.values() if v.name in names}
        out = np.zeros(len(names))
        for vr, value in seed.items():
            if vr not in index:
                raise ValueError(f"known variable {self._name_of(vr)} is not one of the inputs with a derivative "
                                 f"({names[0]} ... {names[-1]})")
            out[index[vr]] = value
        return out

    def compliance_step_size(self) -> float:
        """H of the step compliance: compliance_step, else the last step's size, else the
        DefaultExperiment stepSize."""
        from brakesqueal.cosim.metadata import experiment_of
        h = COMPLIANCE_STEP.check(self.compliance_step)
        return h or self._last_step or experiment_of(self.modelName)[2]

    def step_compliance(self, unknown: list[int], seed: dict[int, float], names: list[str], advance) -> np.ndarray:
        """Modal bodies: the outputs ``unknown`` after ``advance(h, u0, du)`` from a zero state
        with the seed as the end value of the inputs ``names`` (first_order: u0 = 0,
        du = seed / h; zero_order: u0 = seed, du = 0). The step is linear in (x0, u0, du), so
        this is the derivative of the end outputs with respect to the inputs, exactly."""
        s = self.input_seed(seed, names)
        h = self.compliance_step_size()
        u0, du = (np.zeros_like(s), s / h) if self.compliance_hold == "first_order" else (s, np.zeros_like(s))
        saved = self.unit.x.copy()
        try:
            self.unit.x = np.zeros_like(saved)
            advance(h, u0, du)
            self._publish()
            return np.array(super().get_real(unknown), float)
        finally:
            self.unit.x = saved
            self._publish()

    def _set_input_derivatives(self, vrs, values) -> None:
        for vr, value in zip(vrs, values):
            target = self._rate_of.get(vr - DERIVATIVE_VR_OFFSET)
            if target is None:
                var = self.vars.get(vr - DERIVATIVE_VR_OFFSET)
                self.log(f"{self.instance_name}: fmi2SetRealInputDerivatives: "
                         f"{var.name if var is not None else vr - DERIVATIVE_VR_OFFSET} is held over the step "
                         f"(only {', '.join(self._rates)} are interpolated); derivative ignored",
                         status=Fmi2Status.warning, category="logStatusWarning")
                continue
            target[0][target[1]] = value

    def set_integer(self, vrs, values):
        self._touch(vrs)
        super().set_integer(vrs, values)

    def set_boolean(self, vrs, values):
        self._touch(vrs)
        super().set_boolean(vrs, values)

    def set_string(self, vrs, values):
        self._touch(vrs)
        super().set_string(vrs, values)

    def _check_parameters(self) -> str:
        """Build the unit if the parameters changed since the last build; return the error
        (also of the parameters that do not rebuild it)."""
        error = self._check_build()
        if error or "compliance_step" not in self._untracked:
            return error
        try:
            self.compliance_step_size()
            if self.compliance_hold not in CHOICES_INPUT_HOLD:
                raise ParameterError("compliance_hold", self.compliance_hold,
                                     "must be 1 (first_order) or 2 (zero_order)")
        except ParameterError as exc:
            return f"{self.instance_name}: {exc}"
        return ""

    def _check_build(self) -> str:
        if self._built_for is not None and not self._parameters_touched:
            return self._build_error
        self._parameters_touched = False
        key = self._parameter_values()
        if key != self._built_for:
            self._built_for = key
            self.unit = None
            try:
                self._check_choices()
                self._check_caps()
                unit = self._build()
                if self.modal:  # the model's modes fit the FMU's slots; q0 / dq0 beyond them are 0
                    self.parse(lambda: self.initial_modal_state(unit.n))
                self.unit = unit
                self._build_error = ""
            except ValueError as exc:  # ParameterError: names variable, value and range
                self._build_error = f"{self.instance_name}: {exc}"
        return self._build_error

    def _check_caps(self) -> None:
        """This FMU's tighter bounds (``caps``), under the variable's name."""
        for name, param in self.caps.items():
            try:
                param.check(getattr(self, name))
            except ParameterError as exc:
                raise ParameterError(name, exc.value, exc.allowed) from None

    def _check_choices(self) -> None:
        """A choice parameter set to a code outside 1..n is refused with the valid codes."""
        from brakesqueal.cosim.metadata import choice_text
        for name, (kind, _lo, _hi) in self._choices.items():
            value = getattr(self, name)
            if not isinstance(value, str):
                raise ParameterError(name, value, f"must be one of {choice_text(kind)}")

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

    def parse(self, fn, arg=None, rename=None):
        """Call ``fn(arg)`` (or ``fn()``); a ParameterError is re-raised naming this FMU's
        variable: ``rename`` maps scenario keys to variable names, otherwise the section
        prefix ('disc.thickness' -> 'thickness') is dropped."""
        try:
            return fn() if arg is None else fn(arg)
        except ParameterError as exc:
            name = (rename or {}).get(exc.name) or self.file_variable(exc) or self.variable_of(exc.name)
            if name is None:
                name = exc.name.split(".", 1)[1] if "." in exc.name else exc.name
            raise ParameterError(name, exc.value, exc.allowed) from None

    #: internal steps one fmi2DoStep may take (see MAX_INTERNAL_STEPS)
    max_internal_steps = MAX_INTERNAL_STEPS

    def internal_step(self) -> float:
        """The fixed internal step [s] the unit loops over in one communication step (0: none,
        the step is one exact update); bounds the step at ``max_internal_steps`` of it."""
        return 0.0

    def variable_of(self, key: str) -> str | None:
        """This FMU's variable for the package's parameter ``key`` if it has one of that name
        (``pin.damping_z[0]``) or is a measured pin frequency (``pin.frequency_y2`` ->
        ``frequencies_y[1]``, with or without the section), else None."""
        names = {v.name for v in self.vars.values()}
        m = re.fullmatch(r"(pin\.)?frequency_([yz])([12])", key)
        pair = [f"pin.frequencies_{m[2]}[{int(m[3]) - 1}]", f"frequencies_{m[2]}[{int(m[3]) - 1}]"] if m else []
        return next((c for c in [key, *pair] if c in names), None)

    def file_variable(self, exc: ParameterError) -> str | None:
        """The String parameter (``modal_file``, ``disc.modal_file``, ...) whose file a reader
        refused under its own argument name (``read_uff.path``), or None."""
        if not exc.name.startswith("read_uff."):
            return None
        for v in self.vars.values():
            value = getattr(self, v.name, None) if v.name.endswith("modal_file") else None
            if isinstance(value, str) and value and str(exc.value).endswith(value):
                return v.name
        return None

    def guarded(self, work, current_time: float, step_size: float) -> bool:
        """Run one step; a step of more than MAX_INTERNAL_STEPS internal steps is refused before
        any work, numerical trouble (also an overflow or a size numpy refuses at extreme
        inputs or step sizes) is logged (logStatusError) and the step refused."""
        h, most = self.internal_step(), self.max_internal_steps
        where = f"{self.instance_name}: step from t = {current_time:.9g} s (h = {step_size:.3g} s)"
        if h > 0.0 and step_size > most * h:
            self.log(f"{self.instance_name}: communicationStepSize = {step_size!r} is invalid: must be <= "
                     f"{most * h:.6g} s (at most {most} internal steps of {h:g} s in one fmi2DoStep); nothing "
                     f"was done", status=Fmi2Status.error, category="logStatusError")
            return False
        try:
            work()
        except BrakeSquealError as exc:
            self.log(f"{where} failed: {exc}", status=Fmi2Status.error, category="logStatusError")
            return False
        except (ArithmeticError, ValueError, MemoryError) as exc:  # numpy / math at extreme values
            self.log(f"{where} failed: {type(exc).__name__}: {exc}", status=Fmi2Status.error,
                     category="logStatusError")
            return False
        self._time = current_time + step_size
        self._last_step = step_size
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

    def _get_fmu_state(self):
        """Scalars, variable arrays and the internal state (copies; cheap to take every step)."""
        return {"__scalars__": {k: getattr(self, k) for k in self._scalar_names},
                "__arrays__": {k: v.copy() for k, v in self._arrays.items()},
                "__rates__": {k: v.copy() for k, v in self._rates.items()},
                "__internal__": self._internal_state()}

    def _set_fmu_state(self, state):
        """Apply an FMU state; one that is not a state of this FMU (a damaged serialized state
        under a valid header) is refused, logged (fmi2Error from the FMI wrapper), and the
        instance is left as it was."""
        problem = self._state_problem(state)
        before = None if problem else self._get_fmu_state()
        if not problem:
            try:
                self._apply_state(state)
                return
            except (*_REFUSED, KeyError, TypeError, AttributeError, IndexError) as exc:
                problem = f"{type(exc).__name__}: {exc}"
                self._apply_state(before)
        self.log(f"{self.instance_name}: fmi2SetFMUstate: the FMU state is refused ({problem}); nothing was changed",
                 status=Fmi2Status.error, category="logStatusError")

    def _state_problem(self, state) -> str:
        """Why ``state`` is no FMU state of this instance ("" if it is one)."""
        if not isinstance(state, dict) or "__refused__" in state:
            return state.get("__refused__", "") if isinstance(state, dict) else f"not a state: {type(state).__name__}"
        if not all(isinstance(state.get(k), dict) for k in ("__scalars__", "__arrays__", "__internal__")):
            return "its sections __scalars__, __arrays__, __internal__ are missing or not tables"
        scalars = state["__scalars__"]
        if set(scalars) != set(self._scalar_names):
            return "its variables are not this FMU's"
        for k, v in scalars.items():
            now = getattr(self, k)
            if type(v) is not type(now) and not (isinstance(now, float) and type(v) is int) and k not in self._choices:
                return f"{k} is a {type(v).__name__}, not a {type(now).__name__}"
        for table, ours in (("__arrays__", self._arrays), ("__rates__", self._rates)):
            given = state.get(table, {})
            extra = set(given) - set(ours) if isinstance(given, dict) else {None}
            if extra or (table == "__arrays__" and set(given) != set(ours)):
                return f"its {table.strip('_')} are not this FMU's"
            for k, v in given.items():
                if np.shape(v) != ours[k].shape:
                    return f"{k} has shape {np.shape(v)}, not {ours[k].shape}"
        return ""

    def _apply_state(self, state) -> None:
        for k, v in state["__scalars__"].items():
            setattr(self, k, v)
        for k, v in state["__arrays__"].items():
            self._arrays[k][:] = v
        for k, v in state.get("__rates__", {}).items():
            self._rates[k][:] = v
        self._restore_internal_state(state["__internal__"])
        self._parameters_touched = True  # a state may carry other (tunable) parameter values

    @staticmethod
    def _fmu_state_to_bytes(state) -> bytes:
        """JSON (floats written by repr: the round trip is bit-identical)."""
        return json.dumps(state, default=lambda obj: np.asarray(obj).tolist()).encode("utf-8")

    @staticmethod
    def _fmu_state_from_bytes(data: bytes):
        """The state; bytes that do not read as one (a damaged payload under a valid header)
        give ``{"__refused__": why}``, which fmi2SetFMUstate refuses (pythonfmu 0.7.0 calls this
        on the class: no instance to log to, and an exception would be its fmi2Fatal)."""
        try:
            state = json.loads(data.decode("utf-8"))
            state["__arrays__"] = {k: np.array(v, float) for k, v in state["__arrays__"].items()}
            state["__rates__"] = {k: np.array(v, float) for k, v in state.get("__rates__", {}).items()}
        except (ValueError, TypeError, KeyError, AttributeError) as exc:
            return {"__refused__": f"the serialized state does not read: {type(exc).__name__}: {exc}"}
        return state

    # model description ---------------------------------------------------------------
    def to_xml(self, model_options=None):
        from pythonfmu import DefaultExperiment

        from brakesqueal.cosim import metadata
        start, stop, step = metadata.experiment_of(self.modelName)
        self.default_experiment = DefaultExperiment(start_time=start, stop_time=stop, step_size=step)
        root = super().to_xml(model_options or {})
        structure = root.find("ModelStructure")
        for child in list(structure):
            structure.remove(child)
        index = {v.name: i + 1 for i, v in enumerate(self.vars.values())}
        outputs = [v for v in self.vars.values() if v.causality == Fmi2Causality.output]
        if outputs:
            node = SubElement(structure, "Outputs")
            for v in outputs:
                SubElement(node, "Unknown", self._unknown(index, v.name))
            init = SubElement(structure, "InitialUnknowns")
            for v in outputs:
                SubElement(init, "Unknown", self._unknown(index, v.name))
        codes = {name: (lo, hi) for name, (_kind, lo, hi) in self._choices.items()}
        return metadata.decorate(root, {**self.parameter_bounds(), **self._input_bounds, **codes}, bool(self._rates),
                                 self.provides_directional_derivative, self.parameter_units())

    # bounds from the parameter schema -------------------------------------------------
    #: tables whose parameter names are this FMU's plain variable names (first match wins); a
    #: variable ``section.key`` is the scenario key (brakesqueal.scenario.SECTIONS), and
    #: ``[prefix]friction.<law>.<key>`` the friction law's parameter
    schema_tables: tuple = ()
    #: variable (array: without ``[k]``) -> Param, for variables named other than their key
    schema_of: dict = {}
    #: variable -> Param with this FMU's tighter bounds (checked before the unit is built)
    caps: dict = {}

    def param_of(self, name: str):
        """The :class:`~brakesqueal.schema.Param` of parameter variable ``name``, or None."""
        from brakesqueal.components.friction import FRICTION_PARAMS
        from brakesqueal.scenario import SECTIONS
        base = re.sub(r"\[\d+\]$", "", name)
        if base in self.caps:
            return self.caps[base]
        if base in self.schema_of:
            return self.schema_of[base]
        if base == "compliance_step":
            return COMPLIANCE_STEP
        parts = base.split(".")
        if len(parts) >= 3 and parts[-3] == "friction" and parts[-2] in FRICTION_PARAMS:
            table = FRICTION_PARAMS[parts[-2]]
            return table[parts[-1]] if parts[-1] in table else None
        if len(parts) == 2:
            table = SECTIONS.get(parts[0])
            return table[parts[1]] if table is not None and parts[1] in table else None
        for table in self.schema_tables:
            if base in table:
                return table[base]
        return None

    def parameter_units(self) -> dict:
        """Parameter -> unit of its schema Param (Real parameters with a Param)."""
        out = {}
        for v in self.vars.values():
            if v.causality == Fmi2Causality.parameter and type(v).__name__ == "Real":
                param = self.param_of(v.name)
                if param is not None:
                    out[v.name] = param.unit
        return out

    def parameter_bounds(self) -> dict:
        """Parameter -> (min, max) of every Real / Integer parameter with a schema Param
        (:meth:`~brakesqueal.schema.Param.fmi_bounds`); choices are coded separately."""
        out = {}
        for v in self.vars.values():
            if v.causality != Fmi2Causality.parameter or v.name in self._choices or \
                    type(v).__name__ not in ("Real", "Integer"):
                continue
            param = self.param_of(v.name)
            if param is None:
                continue
            lo, hi = param.fmi_bounds()
            if lo is not None or hi is not None:
                out[v.name] = (lo, hi)
        return out

    def _unknown(self, index: dict, name: str) -> dict:
        deps = self._dependencies.get(name, ())
        attrib = {"index": str(index[name]), "dependencies": " ".join(str(index[d]) for d in deps)}
        if deps:
            attrib["dependenciesKind"] = " ".join("dependent" for _ in deps)
        return attrib
