"""FMI 3.0 slave plumbing: the checks of the FMI 3.0 get / set calls of the brakesqueal FMUs
(:class:`AccessChecksMixin`, a base of ``python_slaves/_fmi3.py``'s ``Fmi3Slave``), the same
refusals as the FMI 2.0 wrapper's (``python_slaves/fmi2_wrapper_variables.c``): a value
reference of another type or of no variable, a variable not settable now (a fixed parameter
after initialization, an output), and an input value that is NaN, +-inf or outside the input's
range refuse the whole call (logged with category logStatusError; nothing set, NaN / 0 / false /
"" read). Needs pythonfmu3 (the ``fmi3`` extra), as the FMI 3.0 slaves do.
"""
from __future__ import annotations

import math
import sys

from pythonfmu3.enums import Fmi3Causality, Fmi3Status, Fmi3Variability
from pythonfmu3.variables import String

__all__ = ["AccessChecksMixin"]


class AccessChecksMixin:
    """Refusals of FMI 3.0 get / set calls; the slave sets ``_started`` (past
    fmi3ExitInitializationMode) and ``_input_checks`` (value reference -> (name, min, max, unit)
    of each Float64 input)."""

    def _settable(self, vrs, kind, function: str) -> bool:
        """As the FMI 2.0 wrapper's checks: every value reference a variable of type ``kind``,
        settable now (fixed parameters before the end of initialization, inputs and tunable
        parameters also during the run); otherwise the call is refused (logged; nothing is set)."""
        for vr in vrs:
            var = self.vars.get(vr)
            if var is None or not isinstance(var, kind):
                what = f"is the {type(var).__name__} variable '{var.name}'" if var is not None else \
                    f"is not a variable of {self.modelName}"
                self.log(f"{function}: value reference {vr} {what}, not a {kind.__name__}; nothing was set",
                         Fmi3Status.error, "logStatusError")
                return False
            tunable = var.causality == Fmi3Causality.input or var.variability == Fmi3Variability.tunable
            fixed = var.causality == Fmi3Causality.parameter
            if not (tunable or (fixed and not self._started)):
                why = "a fixed parameter: set it before fmi3ExitInitializationMode" if fixed else \
                    "it is calculated by the FMU"
                self.log(f"{function}: '{var.name}' cannot be set {'during the run' if self._started else 'now'} "
                         f"({why}); nothing was set", Fmi3Status.error, "logStatusError")
                return False
        return True

    def _inputs_valid(self, vrs, values) -> bool:
        """As the FMI 2.0 wrapper's fmi2SetReal: False (logged: the variable, its value and the
        range; nothing is to be set) when a value for an input is NaN, +-inf or outside the
        input's range (the component's ``INPUT_RANGES``, in ``_input_checks``)."""
        offset = 0
        for vr in vrs:
            size = self.vars[vr].size(self.vars)
            check = self._input_checks.get(vr)
            if check is not None:
                name, lo, hi, unit = check
                for k, v in enumerate(values[offset:offset + size]):
                    if not (math.isfinite(v) and lo <= v <= hi):
                        finite_only = lo <= -sys.float_info.max and hi >= sys.float_info.max
                        allowed = "must be finite" if finite_only else \
                            f"must be in [{lo!r}, {hi!r}]{'' if unit == '-' else ' ' + unit}"
                        where = f"{name}[{k}]" if size > 1 else name
                        self.log(f"{self.instance_name}: {where} = {v!r} is invalid: {allowed} (fmi3SetFloat64; "
                                 "nothing was set)", Fmi3Status.error, "logStatusError")
                        return False
            offset += size
        return True

    def _readable(self, vrs, kind, function: str, fill):
        """None if every value reference is a variable of type ``kind``; else the refusal is
        logged (as the FMI 2.0 wrapper's: nothing read) and the values returned are ``fill``
        (one per element of the valid references, one per invalid one)."""
        bad = [vr for vr in vrs if not isinstance(self.vars.get(vr), kind)]
        if not bad:
            return None
        var = self.vars.get(bad[0])
        what = f"is the {type(var).__name__} variable '{var.name}'" if var is not None else \
            f"is not a variable of {self.modelName}"
        self.log(f"{function}: value reference {bad[0]} {what}, not a {kind.__name__}; nothing was read",
                 Fmi3Status.error, "logStatusError")
        return [fill] * sum(self.vars[vr].size(self.vars) if vr not in bad and kind is not String else 1 for vr in vrs)
