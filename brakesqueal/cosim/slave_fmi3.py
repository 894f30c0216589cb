"""FMI 3.0 slave plumbing: the checks of the FMI 3.0 get / set calls of the brakesqueal FMUs
(:class:`AccessChecksMixin`, a base of ``python_slaves/_fmi3.py``'s ``Fmi3Slave``), the same
refusals as the FMI 2.0 wrapper's (``python_slaves/fmi2_wrapper_variables.c``): a value
reference of another type or of no variable, a variable not settable now (a fixed parameter
after initialization, an output), and an input value that is NaN, +-inf or outside the input's
range refuse the whole call (logged with category logStatusError; nothing set, NaN / 0 / false /
"" read). It imports no pythonfmu3 itself: the classes and enums are the slave's own (:func:`_pythonfmu3`).
"""

from __future__ import annotations

import functools
import math
import sys
from types import SimpleNamespace

__all__ = ["AccessChecksMixin"]


def _pythonfmu3(slave):
    """The module of the pythonfmu3 ``Fmi3Slave`` that ``slave``'s class derives from (its enums
    and variable classes). Not imported here: this module may be the host's own brakesqueal
    (identical code is shared), while the slave's pythonfmu3 comes from an FMU's resources and is
    imported again from another FMU's when the folder it came from is gone; enums bound at this
    module's first import would then be another pythonfmu3's, and compare unequal."""
    return _namespace(type(slave))


@functools.cache
def _namespace(cls: type) -> SimpleNamespace:
    """The globals of the module that defined ``cls``'s pythonfmu3 ``Fmi3Slave`` (its own module object,
    not ``sys.modules``' present entry, which a later import may have replaced), once per class."""
    for c in cls.__mro__:
        if c.__name__ == "Fmi3Slave" and c.__module__.startswith("pythonfmu3."):
            return SimpleNamespace(**c.__init__.__globals__)
    raise TypeError(f"{cls.__name__} does not derive from pythonfmu3's Fmi3Slave")


class AccessChecksMixin:
    """Refusals of FMI 3.0 get / set calls; the slave sets ``_started`` (past
    fmi3ExitInitializationMode) and ``_input_checks`` (value reference -> (name, min, max, unit)
    of each Float64 input)."""

    def _settable(self, vrs, kind, function: str) -> bool:
        """As the FMI 2.0 wrapper's checks: every value reference a variable of type ``kind``,
        settable now (fixed parameters before the end of initialization, inputs and tunable
        parameters also during the run); otherwise the call is refused (logged; nothing is set)."""
        pf = _pythonfmu3(self)
        for vr in vrs:
            var = self.vars.get(vr)
            if var is None or not isinstance(var, kind):
                what = (
                    f"is the {type(var).__name__} variable '{var.name}'"
                    if var is not None
                    else f"is not a variable of {self.modelName}"
                )
                self.log(
                    f"{function}: value reference {vr} {what}, not a {kind.__name__}; nothing was set",
                    pf.Fmi3Status.error,
                    "logStatusError",
                )
                return False
            tunable = var.causality == pf.Fmi3Causality.input or var.variability == pf.Fmi3Variability.tunable
            fixed = var.causality == pf.Fmi3Causality.parameter
            if not (tunable or (fixed and not self._started)):
                why = (
                    "a fixed parameter: set it before fmi3ExitInitializationMode"
                    if fixed
                    else "it is calculated by the FMU"
                )
                self.log(
                    f"{function}: '{var.name}' cannot be set {'during the run' if self._started else 'now'} "
                    f"({why}); nothing was set",
                    pf.Fmi3Status.error,
                    "logStatusError",
                )
                return False
        return True

    def _inputs_valid(self, vrs, values) -> bool:
        """As the FMI 2.0 wrapper's fmi2SetReal: False (logged: the variable, its value and the
        range; nothing is to be set) when a value for an input is NaN, +-inf or outside the
        input's range (the component's ``INPUT_RANGES``, in ``_input_checks``)."""
        pf = _pythonfmu3(self)
        offset = 0
        for vr in vrs:
            size = self.vars[vr].size(self.vars)
            check = self._input_checks.get(vr)
            if check is not None:
                name, lo, hi, unit = check
                for k, v in enumerate(values[offset : offset + size]):
                    if not (math.isfinite(v) and lo <= v <= hi):
                        finite_only = lo <= -sys.float_info.max and hi >= sys.float_info.max
                        allowed = (
                            "must be finite"
                            if finite_only
                            else f"must be in [{lo!r}, {hi!r}]{'' if unit == '-' else ' ' + unit}"
                        )
                        where = f"{name}[{k}]" if size > 1 else name
                        self.log(
                            f"{self.instance_name}: {where} = {v!r} is invalid: {allowed} (fmi3SetFloat64; "
                            "nothing was set)",
                            pf.Fmi3Status.error,
                            "logStatusError",
                        )
                        return False
            offset += size
        return True

    def _readable(self, vrs, kind, function: str, fill):
        """None if every value reference is a variable of type ``kind``; else the refusal is
        logged (as the FMI 2.0 wrapper's: nothing read) and the values returned are ``fill``
        (one per element of the valid references, one per invalid one)."""
        pf = _pythonfmu3(self)
        bad = [vr for vr in vrs if not isinstance(self.vars.get(vr), kind)]
        if not bad:
            return None
        var = self.vars.get(bad[0])
        what = (
            f"is the {type(var).__name__} variable '{var.name}'"
            if var is not None
            else f"is not a variable of {self.modelName}"
        )
        self.log(
            f"{function}: value reference {bad[0]} {what}, not a {kind.__name__}; nothing was read",
            pf.Fmi3Status.error,
            "logStatusError",
        )
        whole = kind is pf.String  # a string reference reads one value
        return [fill] * sum(self.vars[vr].size(self.vars) if vr not in bad and not whole else 1 for vr in vrs)
