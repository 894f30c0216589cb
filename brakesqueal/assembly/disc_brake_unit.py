"""A disc brake (disc + pads + area contact) as one unit with a slow interface: the ``DiscBrake`` FMU.

The nonlinear model (eq. 5.3 with the pads' modes and unilateral area contact at every
friction-face node) is advanced by the exponential kernel between communication points exactly as
the pin-on-disc brake unit does it (:class:`.brake.BrakeUnit`: internal samples, torque as the
mean over the step, the squeal criterion :func:`.brake.squeal_present` on the sliding window,
its zero-crossing frequency, the hold near rest). What differs:

* inputs: wheel (disc) speed [rad/s] and its rate, and the clamp force on the pads from the
  brake pressure p [Pa] on the piston of area A, and/or a piston force F_p [N]:
  N = p A + F_p (both linear over the step with their rates);
* torque: the sum of mu P~ r over the nodes of both pads [N m];
* contact loss: a node in contact at the static clamp (the model's static active set) out of
  contact at a sample; nodes at the pads' edges already lifted by the static clamp are not
  counted;
* rest: a step whose wheel speed stays below ``hold_speed`` at both ends holds the brake (the
  pads stuck to the disc: the held outputs of the pin-on-disc unit, the static clamp's at rest),
  whether or not the kernel could take it. A friction law that does not fall to zero with the
  sliding velocity (the constant coefficient of the generic brake) would otherwise keep the
  mode-coupling flutter going on a disc at rest, where the pads stick.

The model's contact stiffness is the tangent at the static pressure the model was built at
(``disc_brake.DiscBrake``); without a pressure slope a clamp force away from it scales the
static state linearly. With one the law is the tangent law about the static state,
P = max(0, k_n (delta - delta_off)), whose equilibrium under another clamp
(``DiscBrake.clamped_state``, held at rest) is not a scaling of q0.
"""

from __future__ import annotations

import numpy as np

from ..components.drive import LOAD_RANGE, SPEED_RANGE
from ..errors import FINITE, ParameterError
from .brake import FRICTION_SCALE_RANGE, BrakeOptions, BrakeOutputs, BrakeUnit

__all__ = ["DiscBrakeUnit", "PRESSURE_RANGE"]

# brake pressure [Pa]: none (0) up to 1000 bar (scope guard: passenger-car circuits stay below
# ~200 bar), the range of the disc-brake scenario's load.pressure
PRESSURE_RANGE = (0.0, 1e8)


class DiscBrakeUnit(BrakeUnit):
    """The disc brake advanced by communication steps; ``system`` a disc-brake model with the
    pin-on-disc interface (``DiscBrake``, :class:`.nodal_brake.NodalBrake`), ``piston_area``
    [m^2] the piston's area (the clamp force per unit pressure)."""

    INPUT_RANGES = {
        "wheel_speed": SPEED_RANGE,
        "wheel_acceleration": FINITE,
        "brake_pressure": PRESSURE_RANGE,
        "brake_pressure_rate": FINITE,
        "piston_force": LOAD_RANGE,
        "piston_force_rate": FINITE,
        "friction_scale": FRICTION_SCALE_RANGE,
    }

    def __init__(
        self,
        system,
        piston_area: float,
        options: BrakeOptions | None = None,
        speed: float = 0.0,
        pressure: float = 0.0,
        force: float = 0.0,
        friction_scale: float = 1.0,
    ):
        if not (np.isfinite(piston_area) and piston_area > 0.0):
            raise ParameterError("support.piston_area", piston_area, "must be > 0 [m^2]")
        self.piston_area = float(piston_area)
        super().__init__(
            system,
            BrakeOptions() if options is None else options,
            speed=speed,
            load=self.clamp(pressure, force),
            friction_scale=friction_scale,
        )

    def clamp(self, pressure: float, force: float) -> float:
        """Clamp force N = p A + F_p [N]; ParameterError outside the input ranges."""
        for name, value in (("brake_pressure", pressure), ("piston_force", force)):
            lo, hi = self.INPUT_RANGES[name]
            if not lo <= value <= hi:
                raise ParameterError(name, value, f"must be in [{lo:g}, {hi:g}]")
        return float(pressure) * self.piston_area + float(force)

    def watched_nodes(self) -> np.ndarray:
        """The nodes in contact at the static clamp (all where the model states no active set)."""
        active = getattr(self.system, "active", None)
        return np.ones(self.system.radii.size, bool) if active is None else np.asarray(active, bool)

    def step(
        self, h: float, speed: float, speed_rate: float = 0.0, load: float | None = None, load_rate: float = 0.0
    ) -> BrakeOutputs:
        """:meth:`.brake.BrakeUnit.step`, held below ``hold_speed`` (module docstring)."""
        end = speed + speed_rate * h
        if max(abs(speed), abs(end)) < self.options.hold_speed:
            self.options.check_step("communication step size", h)
            load = self.stepper.load if load is None else float(load)
            self.outputs = self._held(bool(speed != 0.0 or end != 0.0), load + load_rate * h)
            return self.outputs
        return super().step(h, speed, speed_rate, load, load_rate)

    def step_inputs(
        self,
        h: float,
        speed: float,
        speed_rate: float = 0.0,
        pressure: float = 0.0,
        pressure_rate: float = 0.0,
        force: float = 0.0,
        force_rate: float = 0.0,
    ) -> BrakeOutputs:
        """Advance by h [s] with the wheel speed, the brake pressure and the piston force linear
        over the step from the given values with the given rates; returns the outputs.

        Parameters
        ----------
        h : float
            Communication step [s], a multiple of ``options.sample_interval``.
        speed, speed_rate : float
            Wheel (disc) speed [rad/s] at the step's start and its rate [rad/s^2].
        pressure, pressure_rate : float
            Brake pressure [Pa] and its rate [Pa/s].
        force, force_rate : float
            Piston force [N] (added to the pressure's) and its rate [N/s].

        Returns
        -------
        BrakeOutputs
        """
        load = self.clamp(pressure, force)
        return self.step(h, speed, speed_rate, load, pressure_rate * self.piston_area + force_rate)
