"""Settings of the exponential solver (:class:`~brakesqueal.assembly.stepper.PinOnDiscStepper`): the
step levels, the error control on the nodal forces, the Newton iteration and the kernel's options."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import ParameterError, check_positive

__all__ = ["StepperOptions"]


@dataclass(frozen=True)
class StepperOptions:
    """Settings of the exponential solver. Defaults chosen by the convergence study of
    ``benchmarks/bench_monolithic.py`` (docs/exponential_solver.md: limit cycle within 0.1 % of a tight
    reference)."""

    max_step: float = 10e-6  # largest internal step h0 [s]
    min_step: float = 2.5e-6  # the force-error control refines down to this step [s]
    levels: int = 7  # steps h0 / 2^k, k < levels (below min_step only where Newton fails)
    rtol: float = 1e-2  # on the nodal forces, per step
    atol: float = 1e-2  # [N]
    speed_tolerance: float = 0.02  # rebuild the propagators when Omega moved by this [rad/s]
    newton_tol: float = 1e-6  # on the residual of the end-of-step equations [N]
    max_newton: int = 30
    chord_factor: float = 0.02  # Jacobian kept while the residual falls 50x per iteration (0: always fresh)
    low_rank: bool = True  # in full contact: Newton on the 2 combinations of the friction forces (+ mass forces)
    modal: bool = True  # exact linear step in the real eigenbasis (block-diagonal Phi) at the propagators' speed
    linear_start: bool = True  # reduced Newton starts from the last solution's linearisation (else: extrapolation)
    # mistuning masses' columns by their Taylor expansion in the rotation angle: remainder bound
    # relative to their scale (_kernel_mass.c); 0: evaluated directly every step
    mass_taylor_tol: float = 1e-9

    def __post_init__(self):
        check_positive("simulation.max_step", self.max_step, "s")
        check_positive("simulation.min_step", self.min_step, "s")  # >= max_step: no error refinement
        if not 1 <= int(self.levels) <= 12:
            raise ParameterError("simulation.levels", self.levels, "must be an integer in [1, 12]")
        check_positive("simulation.fast_rtol", self.rtol)
        check_positive("simulation.fast_atol", self.atol, "N")
        check_positive("simulation.speed_tolerance", self.speed_tolerance, "rad/s")
        if not 0.0 <= self.mass_taylor_tol < 1e-3:
            raise ParameterError("simulation.mass_taylor_tol", self.mass_taylor_tol, "must be in [0, 1e-3)")
