"""FMI 3.0 co-simulation face of the brakesqueal slaves (pythonfmu3; no physics, no variables
of its own).

An :class:`Fmi3Slave` subclass names the FMI 2.0 slave class it exposes (``inner_class``, one
of ``python_slaves/*_fmu.py``). Each instance builds that slave and registers, from the
variables the slave registered, one FMI 3.0 variable per quantity: an FMI 2.0 node or mode
array ``q[0] .. q[63]`` becomes the Float64 array ``q`` with ``<Dimension start="64"/>``, a
scalar keeps its name, type (Real: Float64, Integer: Int32), causality, variability, start,
unit, min / max and description. Every call goes to the FMI 2.0 slave, so both standards give
the same numbers from the same code:

* get / set: the slave's get_real / set_real on the element value references (its lazy
  evaluations and parameter tracking included);
* fmi3EnterInitializationMode: the start time to the slave (as fmi2SetupExperiment), through
  the shim (pythonfmu3 drops it);
* fmi3ExitInitializationMode: the slave's parameter check; a refused parameter is logged
  (logStatusError, the variable, its value and the valid range; pythonfmu3 turns a Python
  exception into fmi3Fatal and frees the Python object, so none is raised here) and every
  later fmi3DoStep returns fmi3Error;
* the statuses: pythonfmu3 returns fmi3OK from fmi3ExitInitializationMode and fmi3SetFloat64
  whatever Python logs; our shim (``fmi3_shim.c``, the Linux binary) returns fmi3Error when the
  instance logged an error during the call;
* fmi3Set* / fmi3Get* (the checks: ``brakesqueal.cosim.slave_fmi3``): a value reference of
  another type or of no variable, or (set) a variable not settable now (a fixed parameter after
  initialization, an output), refuses the call as the FMI 2.0 wrapper does (logged; nothing
  set, NaN / 0 / false / "" read);
* fmi3SetFloat64 on an input: NaN, +-inf or a value outside the input's range (the
  component's ``INPUT_RANGES``) refuses the call as the FMI 2.0 wrapper refuses fmi2SetReal
  (logged with the variable, the value and the range; nothing is set);
* fmi3DoStep: the slave's do_step (a step the slave refuses is logged and returns fmi3Discard);
* FMU state get / set / serialize: the slave's (bit-identical JSON);
* fmi3GetDirectionalDerivative (disc, pin, contact; through the shim): the FMI 2.0 slave's
  fmi2GetDirectionalDerivative (step compliance of the bodies, the contact's tangent).

Not exposed: input derivatives (FMI 3.0 co-simulation has none: inputs are held over the step).
"""

from __future__ import annotations

import math
import os
import re
import sys

from _fmi2 import DIRECTIONAL_VR_OFFSET as _SLAVE_DIRECTIONAL_OFFSET
from pythonfmu3 import Fmi3Slave as _PythonFmu3Slave
from pythonfmu3.enums import Fmi3Causality, Fmi3Initial, Fmi3Status, Fmi3Variability
from pythonfmu3.fmi3slave import Fmi3StepResult
from pythonfmu3.variables import Boolean, Dimension, Float64, Int32, String

from brakesqueal.cosim.slave_fmi3 import AccessChecksMixin

__all__ = ["Fmi3Slave", "drop_stale_modules", "check_code", "FMI2_ONLY", "DIRECTIONAL_VR_OFFSET", "START_TIME_VR"]

# variables of the FMI 2.0 slaves that FMI 3.0 does not carry (FMI 2.0 only; none so far)
FMI2_ONLY: tuple = ()
# fmi3GetDirectionalDerivative (pythonfmu3 0.3.4: not implemented) reaches the slave through our
# shim (fmi3_shim.c, DIRECTIONAL_VR_OFFSET there) as fmi3SetFloat64 of the seed on the knowns'
# value references + DIRECTIONAL_VR_OFFSET, then fmi3GetFloat64 on the unknowns' + the offset;
# the FMI 2.0 slave computes it from the same route of its own (_fmi2.DIRECTIONAL_VR_OFFSET)
DIRECTIONAL_VR_OFFSET = 0x20000000
# fmi3EnterInitializationMode's startTime (pythonfmu3 0.3.4 drops it) reaches the slave through
# the shim as fmi3SetFloat64 on START_TIME_VR (START_TIME_VR in fmi3_shim.c), just before
START_TIME_VR = 0x10000000
_TYPES = {"Real": Float64, "Integer": Int32, "Boolean": Boolean, "String": String}
_ELEMENT = re.compile(r"^(.*)\[(\d+)\]$")


def drop_stale_modules(*names: str) -> None:
    """Forget the cached modules ``names`` (and the FMI 2.0 plumbing's, see
    ``_fmi2.drop_stale_modules``) whose files are gone: a host that ran another brakesqueal
    FMU and deleted its extraction folder; they are imported again from this FMU."""
    for name in ("_fmi2",) + names:
        path = getattr(sys.modules.get(name), "__file__", None)
        if path and not os.path.exists(path):
            del sys.modules[name]
    import _fmi2

    _fmi2.drop_stale_modules()


def _array_text(descriptions: list[str]) -> str:
    """The description of an array from its elements' (``... node 0 ...``, ``... node 1 ...``):
    the element index written as k, when every element's text is that with its index."""
    first = descriptions[0]
    if len(descriptions) < 2:
        return first
    head = os.path.commonprefix(descriptions[:2])
    tail = os.path.commonprefix([d[::-1] for d in descriptions[:2]])[::-1]
    if all(d == f"{head}{h}{tail}" for h, d in enumerate(descriptions)):
        return f"{head}k{tail}"
    return first


_VERIFIED: set[str] = set()  # resources folders whose bundled code matched the imported modules
_TOP_LEVEL = ("pythonfmu", "pythonfmu3")  # bundled as their top-level *.py only


def _digest(name: str, path: str) -> str:
    """sha256 of module ``name``'s code at ``path`` (a package folder or a module file without
    .py), as brakesqueal.cosim.fmu_boot.code_digest computes it for the FMI 2.0 FMUs."""
    from brakesqueal.cosim.fmu_boot import code_digest, tree_entries

    if os.path.isdir(path):
        return code_digest((f"{name}/{rel}", data) for rel, data in tree_entries(path, name in _TOP_LEVEL))
    with open(path + ".py", "rb") as fh:
        return code_digest([(name + ".py", fh.read())])


def check_code(resources: str, names: tuple) -> None:
    """Refuse the instance (ImportError: instantiation fails, logged) when a module ``names``
    runs from code other than this FMU's bundled copy in ``resources``: Python imports one
    module per name, so FMUs of different builds, or an FMU and a different brakesqueal of the
    host, cannot share a process (the FMI 2.0 FMUs refuse it the same way)."""
    if not resources or resources in _VERIFIED:
        return
    for name in names:
        module, bundled = sys.modules.get(name), os.path.join(resources, name)
        path = getattr(module, "__file__", None)
        if not path or not os.path.isfile(path) or not (os.path.isdir(bundled) or os.path.isfile(bundled + ".py")):
            continue  # not imported, its files gone (an FMU freed earlier), or not bundled
        here = os.path.dirname(path) if os.path.basename(path) == "__init__.py" else path[:-3]
        if _digest(name, here) != _digest(name, bundled):
            raise ImportError(
                f"this FMU's bundled {name} (in {resources}) differs from the {name} already imported "
                f"in this process from {path}: FMUs of different brakesqueal builds, or an FMU and a "
                "different brakesqueal of the host, cannot share one process"
            )
    _VERIFIED.add(resources)


class Fmi3Slave(AccessChecksMixin, _PythonFmu3Slave):
    """Base of the FMI 3.0 slaves: the FMI 2.0 slave ``inner_class`` behind FMI 3.0 arrays."""

    inner_class: type = None  # the FMI 2.0 slave (python_slaves/*_fmu.py) this FMU exposes

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        check_code(
            str(kwargs.get("resources") or ""),
            (
                "brakesqueal",
                "pythonfmu",
                "pythonfmu3",
                "_fmi2",
                "_fmi3",
                self.inner_class.__module__,
                type(self).__module__,
            ),
        )
        slave = self.inner_class(**kwargs)
        self.slave = slave
        slave.log = self._relay_log
        self.modelName = type(self).__name__
        for attr in ("author", "license", "version", "description"):
            setattr(self, attr, getattr(type(slave), attr, None))
        self.groups: list[tuple[str, list]] = []  # FMI 3.0 name -> the FMI 2.0 variables (vr order)
        self._refusal = ""  # why the last fmi3DoStep must fail ("" while all is well)
        self._started = False  # past fmi3ExitInitializationMode
        self._input_checks: dict[int, tuple[str, float, float, str]] = {}  # vr -> (name, min, max, unit)
        for name, elements in self._group(slave):
            self._register(name, elements)
        # FMI 3.0: exactly one independent variable (FMI 2.0 has none: time is implicit)
        self.register_variable(
            Float64(
                "time",
                causality=Fmi3Causality.independent,
                variability=Fmi3Variability.continuous,
                description="Simulation time [s]",
                getter=lambda: slave._time,
            ),
            nested=False,
        )

    @staticmethod
    def _group(slave) -> list[tuple[str, list]]:
        """(name, elements) in value-reference order: consecutive ``x[0] .. x[n-1]`` as one array."""
        out: list[tuple[str, list]] = []
        for var in slave.vars.values():
            found = _ELEMENT.match(var.name)
            base = found.group(1) if found else var.name
            if base in FMI2_ONLY:
                continue
            if found and out and out[-1][0] == base and int(found.group(2)) == len(out[-1][1]):
                out[-1][1].append(var)
            else:
                out.append((base, [var]))
        return out

    def _register(self, name: str, elements: list) -> None:
        first, slave = elements[0], self.slave
        kind = type(first).__name__
        array = _ELEMENT.match(first.name) is not None
        vrs = [v.value_reference for v in elements]
        get = {
            "Real": slave.get_real,
            "Integer": slave.get_integer,
            "Boolean": slave.get_boolean,
            "String": slave.get_string,
        }[kind]
        put = {
            "Real": slave.set_real,
            "Integer": slave.set_integer,
            "Boolean": slave.set_boolean,
            "String": slave.set_string,
        }[kind]
        kw = {
            "causality": Fmi3Causality[first.causality.name],
            "description": _array_text([v.description for v in elements]) if array else first.description,
            "variability": Fmi3Variability[first.variability.name] if first.variability is not None else None,
            "initial": Fmi3Initial[first.initial.name] if first.initial is not None else None,
        }
        if array:
            kw["dimensions"] = [Dimension(start=str(len(elements)))]
            kw["getter"] = lambda: get(vrs)
            kw["setter"] = lambda values: put(vrs, list(values))
        else:
            kw["getter"] = lambda: get(vrs)[0]
            kw["setter"] = lambda value: put(vrs, [value])
        if kind == "String":
            kw.pop("dimensions", None)
        var = _TYPES[kind](name, **kw)
        self.register_variable(var, nested=False)
        self.groups.append((name, elements))
        if kind == "Real" and kw["causality"] == Fmi3Causality.input:
            lo, hi = slave._input_bounds.get(first.name, (-math.inf, math.inf))
            unit = first.description.rstrip()[first.description.rstrip().rfind("[") + 1 : -1]
            self._input_checks[var.value_reference] = (name, lo, hi, unit)

    # logging ------------------------------------------------------------------------
    def _relay_log(self, msg, status=Fmi3Status.ok, category=None, debug=None):
        """The FMI 2.0 slave's log, into this FMU's log queue (the statuses have the same codes)."""
        self.log(str(msg), Fmi3Status(int(status)), category)

    # FMI 3.0 entry points ----------------------------------------------------------------
    def set_float64(self, vrs, values):
        """As the FMI 2.0 wrapper's fmi2SetReal: NaN, +-inf or a value outside an input's range
        refuses the whole call (logged; nothing is set)."""
        if vrs and vrs[0] >= DIRECTIONAL_VR_OFFSET:
            self.slave.set_real(self._elements(vrs, "known"), list(values))  # the seed
            return
        if list(vrs) == [START_TIME_VR]:
            self.slave.setup_experiment(float(values[0]))
            return
        if self._settable(vrs, Float64, "fmi3SetFloat64") and self._inputs_valid(vrs, values):
            super().set_float64(vrs, values)

    def get_float64(self, vrs):
        if vrs and vrs[0] >= DIRECTIONAL_VR_OFFSET:  # the directional derivative (the slave logs a refusal)
            return [float(v) for v in self.slave.get_real(self._elements(vrs, "unknown"))]
        refused = self._readable(vrs, Float64, "fmi3GetFloat64", math.nan)
        return super().get_float64(vrs) if refused is None else refused

    def get_int32(self, vrs):
        refused = self._readable(vrs, Int32, "fmi3GetInt32", 0)
        return super().get_int32(vrs) if refused is None else refused

    def get_boolean(self, vrs):
        refused = self._readable(vrs, Boolean, "fmi3GetBoolean", False)
        return super().get_boolean(vrs) if refused is None else refused

    def get_string(self, vrs):
        refused = self._readable(vrs, String, "fmi3GetString", "")
        return super().get_string(vrs) if refused is None else refused

    def _elements(self, vrs, role: str) -> list[int]:
        """The FMI 2.0 element value references of FMI 3.0 variables ``vrs`` (both shifted by
        their standard's offset), in order; a variable that is not a Float64 of the slave is
        refused (logged) and maps to an unknown reference, which the slave refuses as well."""
        out = []
        for vr in vrs:
            index = vr - DIRECTIONAL_VR_OFFSET
            group = self.groups[index][1] if 0 <= index < len(self.groups) else None
            if group is None or type(group[0]).__name__ != "Real":
                self.log(
                    f"{self.instance_name}: fmi3GetDirectionalDerivative: {role} value reference {index} is not "
                    f"a Float64 variable with a derivative",
                    Fmi3Status.error,
                    "logStatusError",
                )
                out.append(_SLAVE_DIRECTIONAL_OFFSET + len(self.slave.vars) + 1)
                continue
            out += [_SLAVE_DIRECTIONAL_OFFSET + v.value_reference for v in group]
        return out

    def set_int32(self, vrs, values):
        if self._settable(vrs, Int32, "fmi3SetInt32"):
            super().set_int32(vrs, values)

    def set_boolean(self, vrs, values):
        if self._settable(vrs, Boolean, "fmi3SetBoolean"):
            super().set_boolean(vrs, values)

    def set_string(self, vrs, values):
        if self._settable(vrs, String, "fmi3SetString"):
            super().set_string(vrs, values)

    def setup_experiment(self, start_time):
        self.slave.setup_experiment(start_time)

    def enter_initialization_mode(self):
        self.slave.enter_initialization_mode()

    def exit_initialization_mode(self):
        self._started = True
        try:  # a refusal is logged by the slave (the variable, its value and the valid range), returns False
            if self.slave.exit_initialization_mode() is False:
                self._refusal = f"the parameters were refused at fmi3ExitInitializationMode: {self.slave.init_refusal}"
        except ValueError as exc:
            self._refusal = f"the parameters were refused at fmi3ExitInitializationMode: {exc}"

    def do_step(self, current_time, step_size, no_set_fmu_state_prior=False):
        if not self._started or not step_size > 0.0:
            why = (
                "before fmi3ExitInitializationMode" if not self._started else f"with step {step_size!r} s (must be > 0)"
            )
            self.log(
                f"{self.instance_name}: fmi3DoStep at t = {current_time:.9g} s refused {why}; nothing was done",
                Fmi3Status.error,
                "logStatusError",
            )
            return Fmi3StepResult(status=Fmi3Status.error)
        if self._refusal:
            self.log(
                f"{self.instance_name}: fmi3DoStep at t = {current_time:.9g} s refused: {self._refusal}",
                Fmi3Status.error,
                "logStatusError",
            )
            return Fmi3StepResult(status=Fmi3Status.error)
        return self.slave.do_step(current_time, step_size)

    def terminate(self):
        self.slave.terminate()

    def _get_fmu_state(self):
        return {"slave": self.slave._get_fmu_state(), "refusal": self._refusal}

    def _set_fmu_state(self, state):
        self.slave._set_fmu_state(state["slave"])
        self._refusal = state.get("refusal", "")

    @classmethod
    def _fmu_state_to_bytes(cls, state) -> bytes:
        import json

        inner = cls.inner_class._fmu_state_to_bytes(state["slave"]).decode("utf-8")
        return json.dumps({"slave": inner, "refusal": state["refusal"]}).encode("utf-8")

    @classmethod
    def _fmu_state_from_bytes(cls, data: bytes):
        import json

        outer = json.loads(data.decode("utf-8"))
        return {
            "slave": cls.inner_class._fmu_state_from_bytes(outer["slave"].encode("utf-8")),
            "refusal": outer["refusal"],
        }

    # model description ---------------------------------------------------------------
    def to_xml(self, model_options=None):
        from pythonfmu3 import DefaultExperiment

        from brakesqueal.cosim import metadata, metadata_fmi3

        start, stop, step = metadata.experiment_of(self.modelName)
        self.default_experiment = DefaultExperiment(start_time=start, stop_time=stop, step_size=step)
        root = super().to_xml(model_options or {})
        s = self.slave
        codes = {name: (lo, hi) for name, (_kind, lo, hi) in s._choices.items()}
        group_of = {v.name: name for name, elements in self.groups for v in elements}
        dependencies = {}
        for name, elements in self.groups:
            if elements[0].name in s._dependencies:
                deps = {group_of[d] for v in elements for d in s._dependencies.get(v.name, ())}
                dependencies[name] = [g for g, _ in self.groups if g in deps]
        starts = {
            name: self.vars[vr].getter()
            for vr, (name, elements) in zip(self.vars, self.groups)
            if type(elements[0]).__name__ == "Real" and len(self.vars[vr].dimensions) > 0
        }
        groups = {name: [v.name for v in elements] for name, elements in self.groups}
        if s.provides_directional_derivative:
            root.find("CoSimulation").set("providesDirectionalDerivatives", "true")
        return metadata_fmi3.decorate(
            root,
            {**groups, "time": ["time"]},
            {**s.parameter_bounds(), **s._input_bounds, **codes},
            s.parameter_units(),
            dependencies,
            starts,
        )
