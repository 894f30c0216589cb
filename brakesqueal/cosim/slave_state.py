"""FMI 2.0 slave plumbing: the FMU state of the brakesqueal FMUs (:class:`StateMixin`, a base of
``python_slaves/_fmi2.py``'s ``Fmi2Slave``): scalars, variable arrays, input rates and the internal
state (modal coordinates, time) inside fmi2GetFMUstate / fmi2SetFMUstate, serialized as JSON
(bit-identical round trip), a state of another FMU or a damaged one refused and logged."""

from __future__ import annotations

import json

import numpy as np
from pythonfmu.enums import Fmi2Status

from ..errors import BrakeSquealError

__all__ = ["StateMixin", "REFUSED"]

# what a slave's computation raises on values it cannot use (extreme inputs, step sizes, states)
REFUSED = (BrakeSquealError, ArithmeticError, ValueError, MemoryError)


class StateMixin:
    """FMU state: get / set (with rollback on refusal), serialize / deserialize."""

    def _get_fmu_state(self):
        """Scalars, variable arrays and the internal state (copies; cheap to take every step)."""
        return {
            "__scalars__": {k: getattr(self, k) for k in self._scalar_names},
            "__arrays__": {k: v.copy() for k, v in self._arrays.items()},
            "__rates__": {k: v.copy() for k, v in self._rates.items()},
            "__internal__": self._internal_state(),
        }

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
            except (*REFUSED, KeyError, TypeError, AttributeError, IndexError) as exc:
                problem = f"{type(exc).__name__}: {exc}"
                self._apply_state(before)
        self.log(
            f"{self.instance_name}: fmi2SetFMUstate: the FMU state is refused ({problem}); nothing was changed",
            status=Fmi2Status.error,
            category="logStatusError",
        )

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
