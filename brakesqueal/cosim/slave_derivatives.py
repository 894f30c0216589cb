"""FMI 2.0 slave plumbing: directional derivatives and input derivatives of the brakesqueal FMUs
(:class:`DerivativesMixin`, a base of ``python_slaves/_fmi2.py``'s ``Fmi2Slave``; no physics).

pythonfmu 0.7.0 implements neither fmi2GetDirectionalDerivative nor
fmi2SetRealInputDerivatives: the project's FMI wrapper (``python_slaves/fmi2_wrapper.c``) forwards
them as fmi2SetReal / fmi2GetReal on value references shifted by the offsets below.
"""

from __future__ import annotations

import numpy as np
from pythonfmu.enums import Fmi2Status

from ..schema import Param

__all__ = ["DerivativesMixin", "DERIVATIVE_VR_OFFSET", "DIRECTIONAL_VR_OFFSET", "COMPLIANCE_STEP"]

# fmi2SetRealInputDerivatives (order 1) reaches the slave as fmi2SetReal on value reference
# input_vr + DERIVATIVE_VR_OFFSET: pythonfmu 0.7.0 does not implement it, our FMI wrapper
# (python_slaves/fmi2_wrapper.c, DERIVATIVE_VR_OFFSET there) forwards it this way
DERIVATIVE_VR_OFFSET = 0x40000000
# fmi2GetDirectionalDerivative (pythonfmu 0.7.0: not implemented) reaches the slave as fmi2SetReal
# of the seed on known_vr + DIRECTIONAL_VR_OFFSET, then fmi2GetReal on unknown_vr +
# DIRECTIONAL_VR_OFFSET; a NaN in the result is an error the slave has logged (the wrapper returns
# fmi2Error)
DIRECTIONAL_VR_OFFSET = 0x20000000
COMPLIANCE_STEP = Param(
    "compliance_step", 0.0, "s", sign="nonnegative", doc="Step size H of the step compliance (0: the last fmi2DoStep's)"
)


class DerivativesMixin:
    """Directional derivatives (the bodies' step compliance) and first-order input derivatives."""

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
        base = [
            vr - DERIVATIVE_VR_OFFSET
            if vr >= DERIVATIVE_VR_OFFSET
            else vr - DIRECTIONAL_VR_OFFSET
            if vr >= DIRECTIONAL_VR_OFFSET
            else vr
            for vr in list(vrs)
        ]
        return ", ".join(repr(self._name_of(vr)) for vr in base[:3]) + (", ..." if len(base) > 3 else "")

    def input_seed(self, seed: dict[int, float], names: list[str]) -> np.ndarray:
        """The seed as a vector over the inputs ``names`` (in that order); another known
        variable is refused."""
        index = {v.value_reference: names.index(v.name) for v in self.vars.values() if v.name in names}
        out = np.zeros(len(names))
        for vr, value in seed.items():
            if vr not in index:
                raise ValueError(
                    f"known variable {self._name_of(vr)} is not one of the inputs with a derivative "
                    f"({names[0]} ... {names[-1]})"
                )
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
                self.log(
                    f"{self.instance_name}: fmi2SetRealInputDerivatives: "
                    f"{var.name if var is not None else vr - DERIVATIVE_VR_OFFSET} is held over the step "
                    f"(only {', '.join(self._rates)} are interpolated); derivative ignored",
                    status=Fmi2Status.warning,
                    category="logStatusWarning",
                )
                continue
            target[0][target[1]] = value
