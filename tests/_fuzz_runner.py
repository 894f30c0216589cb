"""The runner of the FMI 2.0 fuzz: makes the calls of one sequence (``tests/_fuzz_calls.py``)
through fmpy on one extracted FMU and judges each (``Runner.run``).

Judged per call: the status (fmi2OK ... fmi2Fatal; fmpy's FMICallException carries it), the
messages the FMU logged during the call (status, category, text; one logger of process
lifetime, ``brakesqueal.cosim.fmu_log``). A refusal (fmi2Discard, fmi2Error) is *unnamed* when
no message logged with it names a variable of the call (or the number of a value reference
that is not a variable) or, for calls without variables, the FMI function or its argument. An
fmi2Fatal is allowed only after an earlier fmi2Fatal of the same instance (the wrapper then
refuses every call but fmi2FreeInstance, docs/fmus.md); any other is a finding. A refusal of a call without
variables may also name the variable that is its reason (the refused parameter). Calls after
fmi2FreeInstance are not made (undefined behaviour of the host: the component is gone).
"""

from __future__ import annotations

import ctypes
import random
import re

from _fuzz_calls import STATUS, forge
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2FMUstate

from brakesqueal.cosim.fmu_log import host_callbacks

__all__ = ["Runner"]

# call -> FMI function, for the counts and for the name a refusal without variables must carry
FUNCTION = {
    "instantiate": "fmi2Instantiate",
    "free": "fmi2FreeInstance",
    "set_real": "fmi2SetReal",
    "set_int": "fmi2SetInteger",
    "set_bool": "fmi2SetBoolean",
    "set_string": "fmi2SetString",
    "get_real": "fmi2GetReal",
    "get_int": "fmi2GetInteger",
    "get_bool": "fmi2GetBoolean",
    "get_string": "fmi2GetString",
    "do_step": "fmi2DoStep",
    "advance": "fmi2DoStep",
    "get_state": "fmi2GetFMUstate",
    "set_state": "fmi2SetFMUstate",
    "free_state": "fmi2FreeFMUstate",
    "serialize": "fmi2SerializeFMUstate",
    "deserialize": "fmi2DeSerializeFMUstate",
    "setup": "fmi2SetupExperiment",
    "enter": "fmi2EnterInitializationMode",
    "exit": "fmi2ExitInitializationMode",
    "terminate": "fmi2Terminate",
    "reset": "fmi2Reset",
    "directional": "fmi2GetDirectionalDerivative",
    "input_derivatives": "fmi2SetRealInputDerivatives",
    "status": "fmi2GetStatus",
    "cancel": "fmi2CancelStep",
    "debug_logging": "fmi2SetDebugLogging",
}
_ARGUMENTS = {
    "fmi2DoStep": ("communicationStepSize", "currentCommunicationPoint", "step from t"),
    "fmi2SetupExperiment": ("startTime", "stopTime", "tolerance"),
    "fmi2SerializeFMUstate": ("fmi2SerializedFMUstateSize",),
    "fmi2GetStatus": ("fmi2Get",),
    "fmi2DeSerializeFMUstate": ("fmi2SetFMUstate",),
}
_STATUS_FUNCTIONS = {
    "status": ("fmi2GetStatus", ctypes.c_int),
    "real": ("fmi2GetRealStatus", ctypes.c_double),
    "integer": ("fmi2GetIntegerStatus", ctypes.c_int),
    "boolean": ("fmi2GetBooleanStatus", ctypes.c_int),
    "string": ("fmi2GetStringStatus", ctypes.c_char_p),
}


_VARIABLE_CALLS = (
    "set_real",
    "set_int",
    "set_bool",
    "set_string",
    "get_real",
    "get_int",
    "get_bool",
    "get_string",
    "input_derivatives",
)


def _pattern(names) -> re.Pattern:
    """Any of ``names`` as a whole name (not inside a longer one: q[0] is not in dq[0])."""
    alternatives = "|".join(re.escape(n) for n in sorted(names, key=len, reverse=True))
    return re.compile(r"(?<![\w.\[])(?:" + alternatives + r")(?![\w\[])")


class Runner:
    """One sequence on the FMU ``ident`` extracted in ``folder`` (model description ``md``)."""

    def __init__(self, ident: str, folder: str, md):
        self.ident, self.folder, self.md = ident, folder, md
        self.names = {v.valueReference: v.name for v in md.modelVariables}
        arrays = {re.sub(r"\[\d+\]$", "", n) for n in self.names.values()}  # an array named as a whole
        self.any_variable = _pattern(set(self.names.values()) | arrays)
        self.messages: list[tuple[int, str, str]] = []
        self.slave = None
        self.callbacks = None
        self.fatal = False
        self.t = 0.0
        self.states: list = []  # live FMU state handles of this instance
        self.freed: list = []  # pointers of freed states (and of an earlier instance's)
        self.blobs: list[bytes] = []

    def _on_message(self, status: int, category: str, message: str) -> None:
        self.messages.append((status, category, message))

    # the calls ---------------------------------------------------------------------
    def _instantiate(self) -> None:
        self.callbacks = host_callbacks(self._on_message)
        slave = FMU2Slave(
            guid=self.md.guid, unzipDirectory=self.folder, modelIdentifier=self.ident, instanceName=self.ident
        )
        try:
            slave.instantiate(callbacks=self.callbacks)
        except Exception:  # noqa: BLE001 - fmpy raises a bare Exception for a NULL instance
            slave.freeLibrary()
            raise FMICallException(function="fmi2Instantiate", status=3) from None
        self.slave, self.fatal, self.t = slave, False, 0.0

    def _free(self) -> None:
        slave, self.slave = self.slave, None
        self.freed += [fmi2FMUstate(s.value) for s in self.states if s.value]
        self.states = []
        slave.freeInstance()

    def _handle(self, mode: str):
        live = [s for s in self.states if s.value]
        if mode in ("last", "new") and live:
            return live[-1]
        if mode == "any" and live:
            return self.rng.choice(live)
        if mode in ("freed", "old") and self.freed:
            return fmi2FMUstate(self.rng.choice(self.freed).value)
        if mode == "forged":
            return fmi2FMUstate(self.rng.choice((0xDEADBEEF, 8, 2**47 - 8)))
        return fmi2FMUstate()

    def _state_call(self, name: str, mode: str) -> None:
        s = self.slave
        if name == "get_state":
            handle = fmi2FMUstate() if mode == "new" else self._handle(mode)
            s.fmi2GetFMUstate(s.component, None if mode == "null" else ctypes.byref(handle))
            if handle not in self.states:
                self.states.append(handle)
        elif name == "set_state":
            s.setFMUstate(self._handle(mode))
        elif name == "free_state":
            handle = self._handle(mode)
            pointer = handle.value
            s.freeFMUstate(handle)
            if pointer:
                self.freed.append(fmi2FMUstate(pointer))
        else:
            self.blobs.append(s.serializeFMUstate(self._handle(mode)))

    def _deserialize(self, how: str, seed: int, target: str) -> None:
        s = self.slave
        blob = self.blobs[-1] if self.blobs else b"BSQSTATE 1\n"
        data = blob if how == "valid" else forge(blob, how, random.Random(seed))
        handle = self._handle("last") if target == "last" else fmi2FMUstate()
        s.deSerializeFMUstate(data, handle)
        if handle not in self.states:
            self.states.append(handle)
        self._judge("set_state", [], lambda: s.setFMUstate(handle))

    def _step(self, t, h, flag) -> None:
        t0 = self.t if t == "now" else t
        self.slave.doStep(t0, h, flag)
        self.t = t0 + h

    def _advance(self, n: int, h: float) -> None:
        for _ in range(n - 1):
            if self._judge("do_step", [], lambda: self._step("now", h, 1)) > 1:
                return
        self._step("now", h, 1)

    def _status(self, which: str, kind: int) -> None:
        function, ctype = _STATUS_FUNCTIONS[which]
        value = ctype()
        getattr(self.slave, function)(self.slave.component, kind, ctypes.byref(value))

    def _dispatch(self, call: list) -> None:
        name, args, s = call[0], call[1:], self.slave
        table = {
            "set_real": lambda: s.setReal(*args),
            "set_int": lambda: s.setInteger(*args),
            "set_bool": lambda: s.setBoolean(*args),
            "set_string": lambda: s.setString(*args),
            "get_real": lambda: s.getReal(*args),
            "get_int": lambda: s.getInteger(*args),
            "get_bool": lambda: s.getBoolean(*args),
            "get_string": lambda: s.getString(*args),
            "do_step": lambda: self._step(*args),
            "advance": lambda: self._advance(*args),
            "setup": lambda: s.setupExperiment(tolerance=args[1], startTime=args[0], stopTime=args[2]),
            "enter": s.enterInitializationMode,
            "exit": s.exitInitializationMode,
            "terminate": s.terminate,
            "reset": s.reset,
            "cancel": s.cancelStep,
            "directional": lambda: s.getDirectionalDerivative(*args),
            "input_derivatives": lambda: s.setRealInputDerivatives(*args),
            "status": lambda: self._status(*args),
            "debug_logging": lambda: s.setDebugLogging(*args),
            "deserialize": lambda: self._deserialize(*args),
        }
        if name in ("get_state", "set_state", "free_state", "serialize"):
            self._state_call(name, *args)
        else:
            table[name]()

    # judging -----------------------------------------------------------------------
    def _judge(self, name: str, refs, work) -> int:
        """Make one call; count and judge it; returns its status."""
        start = len(self.messages)
        function = FUNCTION[name] if name != "status" else _STATUS_FUNCTIONS[self.status_kind][0]
        try:
            work()
            status = 0
        except FMICallException as exc:
            status = int(exc.status)
        text = "\n".join(m for st, _c, m in self.messages[start:] if st >= 2)
        warned = any(st == 1 for st, _c, _m in self.messages[start:])
        self.result["calls"] += 1
        key = f"{function} {STATUS[status] if 0 <= status < len(STATUS) else status}"
        self.result["counts"][key] = self.result["counts"].get(key, 0) + 1
        if warned and status == 0:
            self.result["counts"]["(warnings logged)"] = self.result["counts"].get("(warnings logged)", 0) + 1
        if status == 4:
            if not self.fatal:
                self._finding("fatal", function, text)
            self.fatal = True
        elif status in (2, 3):
            if refs:  # the variables of the call, or the number of a value reference that is none
                named = bool(_pattern([self.names.get(vr, str(vr)) for vr in refs]).search(text))
            else:  # the function, its argument, or the variable (parameter) that is the reason
                named = bool(
                    _pattern((function,) + _ARGUMENTS.get(function, ())).search(text) or self.any_variable.search(text)
                ) or (name == "instantiate" and text != "")
            if not named:
                self._finding("unnamed refusal", function, text or "(no message)")
        elif status not in (0, 1):
            self._finding("unknown status", function, str(status))
        return status

    def _finding(self, kind: str, function: str, text: str) -> None:
        self.result["findings"].append({"kind": kind, "call": self.index, "function": function, "message": text[:400]})

    def run(self, calls: list[list], seed: int = 0) -> dict:
        """Make ``calls``; returns {"calls", "counts" (function and status -> number),
        "findings" (fatal / unnamed refusal / harness: call index, function, message)}."""
        self.rng = random.Random(seed)
        self.result = {"calls": 0, "counts": {}, "findings": []}
        for self.index, call in enumerate(calls):
            name = call[0]
            if name in ("instantiate", "free_new"):
                if self.slave is not None:
                    self._judge("free", [], self._free)
                self._judge("instantiate", [], self._instantiate)
                continue
            if self.slave is None:
                continue  # nothing may be called on a freed (or never made) instance
            if name == "free":
                self._judge("free", [], self._free)
                continue
            refs = (
                list(call[1]) + list(call[2])
                if name == "directional"
                else list(call[1])
                if name in _VARIABLE_CALLS
                else []
            )
            self.status_kind = call[1] if name == "status" else "status"
            try:
                self._judge(name, refs, lambda c=call: self._dispatch(c))
            except (ValueError, TypeError, AttributeError, OSError, OverflowError) as exc:
                self._finding("harness", FUNCTION[name], repr(exc))
        if self.slave is not None:
            self._judge("free", [], self._free)
        return self.result
