"""FMI 2.0 slave plumbing: registering the variables of the brakesqueal FMUs
(:class:`VariablesMixin`, a base of ``python_slaves/_fmi2.py``'s ``Fmi2Slave``).

Scalars and node or mode arrays ``name[h]`` bound to attributes and numpy arrays, each with a
description ending in its unit (``[m]``, ``[N s/m^2]``; :mod:`brakesqueal.cosim.metadata` reads
it), causality and variability as FMI 2.0 Sec. 2.2.7 defines them, the outputs' dependencies
(for the ModelStructure), the inputs' ranges (the component's ``INPUT_RANGES``), choice
parameters as Integer codes, first-order-hold rates of interpolated inputs, the friction laws'
parameters and the modal bodies' state variables. Value references follow the order of
registration.
"""

from __future__ import annotations

import functools
from types import SimpleNamespace

import numpy as np

from .._defaults import defaults_of
from ..components.friction import FRICTION_LAWS
from ..errors import ParameterError

__all__ = ["VariablesMixin"]

_TYPES = {float: "Real", int: "Integer", bool: "Boolean", str: "String"}


def _pythonfmu(slave) -> SimpleNamespace:
    """The module of the pythonfmu ``Fmi2Slave`` that ``slave``'s class derives from: its variable
    classes and enums are the ones its fmi2GetReal / fmi2SetReal check against. Not imported here:
    this module may be the host's own brakesqueal (identical code is shared), while the slave's
    pythonfmu comes from an FMU's resources and is imported again from another FMU's when the folder
    it came from is gone; classes bound at this module's first import would then be another
    pythonfmu's (its ``isinstance`` checks fail: "Variable ... is not of type Real")."""
    return _namespace(type(slave))


@functools.cache
def _namespace(cls: type) -> SimpleNamespace:
    """The globals of the module that defined ``cls``'s pythonfmu ``Fmi2Slave`` (its own module object,
    not ``sys.modules``' present entry, which a later import may have replaced), once per class."""
    for c in cls.__mro__:
        if c.__name__ == "Fmi2Slave" and c.__module__.startswith("pythonfmu."):
            return SimpleNamespace(**c.__init__.__globals__)
    raise TypeError(f"{cls.__name__} does not derive from pythonfmu's Fmi2Slave")


class VariablesMixin:
    """The variable helpers of the slaves (their ``__init__`` registers every variable with them)."""

    def scalar(
        self,
        name: str,
        causality: str,
        default,
        description: str,
        tunable: bool = False,
        depends_on: tuple[str, ...] = (),
    ):
        """Register attribute ``name`` (created with ``default``) as an FMU variable."""
        setattr(self, name, default)
        self._scalar_names.append(name)
        pf = _pythonfmu(self)
        Real, Fmi2Variability, Fmi2Initial = pf.Real, pf.Fmi2Variability, pf.Fmi2Initial
        cls = getattr(pf, _TYPES[type(default)])
        kw = {
            "causality": pf.Fmi2Causality[causality],
            "description": description,
            "getter": lambda n=name: getattr(self, n),
            "setter": lambda v, n=name: setattr(self, n, v),
        }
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

    def array(
        self,
        name: str,
        size: int,
        causality: str,
        description: str,
        depends_on: tuple[str, ...] = (),
        start: float = 0.0,
    ) -> np.ndarray:
        """Register ``name[0] .. name[size-1]`` bound to a numpy array; ``description``
        may contain ``{h}`` for the index. Parameter arrays are fixed at initialization."""
        pf = _pythonfmu(self)
        Fmi2Variability, Fmi2Initial = pf.Fmi2Variability, pf.Fmi2Initial
        values = np.full(size, float(start))
        self._arrays[name] = values
        for h in range(size):
            kw = {
                "causality": pf.Fmi2Causality[causality],
                "description": description.format(h=h),
                "getter": (lambda a=values, k=h: float(a[k])),
            }
            if causality == "output":
                kw["variability"] = Fmi2Variability.continuous
                kw["initial"] = Fmi2Initial.calculated
                self._dependencies[f"{name}[{h}]"] = depends_on
            else:
                kw["variability"] = Fmi2Variability.fixed if causality == "parameter" else Fmi2Variability.continuous
                if causality == "input":
                    self._input_bounds[f"{name}[{h}]"] = self._input_range(name)
                kw["setter"] = lambda v, a=values, k=h: a.__setitem__(k, v)
                kw["start"] = float(start)
            self.register_variable(pf.Real(f"{name}[{h}]", **kw), nested=False)
        return values

    def _input_range(self, name: str) -> tuple[float, float]:
        """(min, max) of Real input (array) ``name`` from the component's ``input_ranges``."""
        if name not in self.input_ranges:
            raise KeyError(
                f"{type(self).__name__}: input {name!r} has no range in input_ranges (the component's INPUT_RANGES)"
            )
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
        pf = _pythonfmu(self)
        variability = pf.Fmi2Variability.tunable if tunable else pf.Fmi2Variability.fixed
        self.register_variable(
            pf.Integer(
                name,
                causality=pf.Fmi2Causality.parameter,
                description=text,
                variability=variability,
                getter=get,
                setter=put,
            ),
            nested=False,
        )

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
                self.scalar(
                    f"{prefix}friction.{law}.{key}",
                    "parameter",
                    float(value),
                    f"Parameter {key} of friction law {law} (used when friction_law = {law}; "
                    f"mu is a function of the normalised velocity V) [-]",
                    tunable=tunable,
                )

    def selected_friction(self, law, prefix: str = "") -> tuple[dict, dict]:
        """(parameters of friction law ``law``, rename of their scenario keys to FMU variables);
        both empty for an unknown law (the component validation refuses it)."""
        if law not in FRICTION_LAWS:
            return {}, {}
        names = {key: f"{prefix}friction.{law}.{key}" for key in defaults_of(FRICTION_LAWS[law])}
        return (
            {key: getattr(self, name) for key, name in names.items()},
            {f"contact.friction.{key}": name for key, name in names.items()},
        )

    def compliance_parameters(self) -> None:
        """Tunable ``compliance_step`` and ``compliance_hold``: the step whose compliance
        fmi2GetDirectionalDerivative gives (changing them does not rebuild the body)."""
        self.scalar(
            "compliance_step",
            "parameter",
            0.0,
            "Step size H of the step compliance given by fmi2GetDirectionalDerivative (0: the size of "
            "the last fmi2DoStep; before the first, the DefaultExperiment stepSize) [s]",
            tunable=True,
        )
        self.choice(
            "compliance_hold",
            "first_order",
            "InputHold",
            "Force inputs over the step of fmi2GetDirectionalDerivative: linear from their values at "
            "the start (fixed) to those at the end (first_order), or held (zero_order)",
            tunable=True,
        )
        self._untracked |= {"compliance_step", "compliance_hold"}

    def modal_state(self, slots: int, body: str) -> None:
        """Initial modal state parameters q0[k], dq0[k] and modal coordinate outputs q[k],
        dq[k] (k < ``slots``, fixed when the FMU is built; slots above the model's mode
        count stay 0), and the linearization export parameter."""
        self.array("q0", slots, "parameter", f"Initial modal displacement {{h}} of the {body} [m kg^0.5]")
        self.array("dq0", slots, "parameter", f"Initial modal velocity {{h}} of the {body} [m/s kg^0.5]")
        self.array("q", slots, "output", f"Modal displacement {{h}} of the {body} [m kg^0.5]")
        self.array("dq", slots, "output", f"Modal velocity {{h}} of the {body} [m/s kg^0.5]")
        self.scalar(
            "linearization_file",
            "parameter",
            "",
            "If set, the linear state space (A, B, C, D, names, units) at the inputs held at the "
            "end of initialization is written there (.mat or .npz) [-]",
        )
        self.modal = True

    def initial_modal_state(self, n: int) -> np.ndarray:
        """[q0, dq0] for a model of n modes; non-zero values beyond n are refused."""
        a = self._arrays
        slots = a["q0"].size
        if n > slots:
            raise ParameterError(
                "max_frequency",
                getattr(self, "max_frequency", n),
                f"gives {n} modes; this FMU holds at most {slots} (rebuild with more slots)",
            )
        for key in ("q0", "dq0"):
            extra = np.flatnonzero(a[key][n:])
            if extra.size:
                raise ParameterError(
                    f"{key}[{n + extra[0]}]", float(a[key][n + extra[0]]), f"must be 0: the model has {n} modes"
                )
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
