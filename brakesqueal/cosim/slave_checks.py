"""FMI 2.0 slave plumbing: the parameter checks of the brakesqueal FMUs (:class:`ChecksMixin`, a
base of ``python_slaves/_fmi2.py``'s ``Fmi2Slave``): the unit built when the parameters change, its
ParameterError under this FMU's variable name, the FMU's tighter bounds and choice codes, and the
guard of each step (its size, numerical trouble logged and the step refused)."""

from __future__ import annotations

import re

from pythonfmu.enums import Fmi2Status

from ..errors import BrakeSquealError, ParameterError

__all__ = ["ChecksMixin", "CHOICES_INPUT_HOLD", "MAX_INTERNAL_STEPS"]

CHOICES_INPUT_HOLD = ("first_order", "zero_order")  # brakesqueal.cosim.metadata.CHOICES["InputHold"]
# internal steps one fmi2DoStep may take (this project's bound, so that every call returns within
# seconds: 1 s of PinOnDiscBrake at its default sample_interval); a longer communication step is
# refused, naming communicationStepSize. Slaves with costly internal steps set less.
MAX_INTERNAL_STEPS = 100_000


class ChecksMixin:
    """Parameter checks: build on change, refusals named by this FMU's variables."""

    def _check_parameters(self) -> str:
        """Build the unit if the parameters changed since the last build; return the error
        (also of the parameters that do not rebuild it)."""
        error = self._check_build()
        if error or "compliance_step" not in self._untracked:
            return error
        try:
            self.compliance_step_size()
            if self.compliance_hold not in CHOICES_INPUT_HOLD:
                raise ParameterError(
                    "compliance_hold", self.compliance_hold, "must be 1 (first_order) or 2 (zero_order)"
                )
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

    #: internal steps one fmi2DoStep may take (see MAX_INTERNAL_STEPS)
    max_internal_steps = MAX_INTERNAL_STEPS

    def internal_step(self) -> float:
        """The fixed internal step [s] the unit loops over in one communication step (0: none,
        the step is one exact update); bounds the step at ``max_internal_steps`` of it."""
        return 0.0

    def guarded(self, work, current_time: float, step_size: float) -> bool:
        """Run one step; a step of more than MAX_INTERNAL_STEPS internal steps is refused before
        any work, numerical trouble (also an overflow or a size numpy refuses at extreme
        inputs or step sizes) is logged (logStatusError) and the step refused."""
        h, most = self.internal_step(), self.max_internal_steps
        where = f"{self.instance_name}: step from t = {current_time:.9g} s (h = {step_size:.3g} s)"
        if h > 0.0 and step_size > most * h:
            self.log(
                f"{self.instance_name}: communicationStepSize = {step_size!r} is invalid: must be <= "
                f"{most * h:.6g} s (at most {most} internal steps of {h:g} s in one fmi2DoStep); nothing "
                f"was done",
                status=Fmi2Status.error,
                category="logStatusError",
            )
            return False
        try:
            work()
        except BrakeSquealError as exc:
            self.log(f"{where} failed: {exc}", status=Fmi2Status.error, category="logStatusError")
            return False
        except (ArithmeticError, ValueError, MemoryError) as exc:  # numpy / math at extreme values
            self.log(f"{where} failed: {type(exc).__name__}: {exc}", status=Fmi2Status.error, category="logStatusError")
            return False
        self._time = current_time + step_size
        self._last_step = step_size
        return True
