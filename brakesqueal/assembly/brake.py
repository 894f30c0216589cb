"""The whole pin-on-disc brake as one unit with a slow interface (the ``PinOnDiscBrake`` FMU).

Between two communication points the nonlinear model (eq. 5.3, unilateral contact) is
advanced by :class:`.stepper.PinOnDiscStepper` at its own adaptive step, sampled every
``sample_interval``; the interface gives what a vehicle model needs:

* friction torque on the disc, T = sum_h mu_h P~_h r_h (positive: opposing a positive
  rotation), mean over the step's samples [N m];
* squeal: vibration level = RMS of the disc out-of-plane velocity at the contact centre over
  the step [m/s] (and in dB re 1e-9 m/s); flag = :func:`squeal_present` on the sliding
  window of the last ``window`` seconds of samples (the one "squeal present" criterion of
  the package, also used by the run summaries); squeal frequency = mean period between
  upward zero crossings (with hysteresis at +-0.5 RMS, linear interpolation) over that
  window while the flag is set, else 0 [Hz];
* contact loss: any node out of contact at a sample of the step, and the fraction of samples.

The level, the criterion and the frequency are in :mod:`brakesqueal.assembly.squeal` (re-exported here).

Near rest the friction law (5.5), normalised by Omega r, steepens without bound and the
exponential solver's contact equations lose their solution (seen at 0.03-0.04 rad/s in a stop); below
``hold_speed`` such a step ends the internal integration: the brake is ``held`` (the disc
stuck to the pin), the torque stays at the last step's while the disc turns, and at rest
(disc speed 0 over the step) the outputs are those of the static equilibrium under the load
at speed 0 (torque mu(0) P r = 0 for the friction laws, which are odd in V); the vibration
outputs are 0. Above ``hold_speed`` again it restarts from the static equilibrium.

The communication step must be a multiple of ``sample_interval``. FMI 2.0 gives the FMU no
way to learn a master's step before the first doStep (fmi2SetupExperiment passes no step;
the DefaultExperiment is only a suggestion), so the step is checked at every step and, if
declared in ``communication_step`` (0: not declared), already at initialization.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..components.drive import LOAD_RANGE, SPEED_RANGE
from ..components.friction import MU_MAX
from ..errors import FINITE, NumericalError, ParameterError
from ..schema import Param, ParamTable
from .exponential_run import DivergenceGuard
from .pin_on_disc import PinOnDisc
from .squeal import (
    SQUEAL_MAX_FALL_DB,
    SQUEAL_PARTS,
    SQUEAL_THRESHOLD,
    VELOCITY_REFERENCE,
    crossing_frequency,
    level_db,
    squeal_criterion,
    squeal_levels_db,
    squeal_present,
)
from .stepper import PinOnDiscStepper, StepperOptions

__all__ = [
    "BRAKE_PARAMS",
    "BrakeOptions",
    "BrakeOutputs",
    "BrakeUnit",
    "crossing_frequency",
    "VELOCITY_REFERENCE",
    "SQUEAL_THRESHOLD",
    "SQUEAL_PARTS",
    "SQUEAL_MAX_FALL_DB",
    "squeal_levels_db",
    "squeal_present",
    "squeal_criterion",
    "level_db",
    "FRICTION_SCALE_RANGE",
]

# friction-level scale factor on mu [-]: 0 (no friction) up to the factor that takes a coefficient
# of 1 to the largest one stated (friction.MU_MAX); a negative factor would turn friction around
FRICTION_SCALE_RANGE = (0.0, MU_MAX)
# the brake's propagators are rebuilt when the disc speed has moved by this [rad/s] (in between the
# rotation terms' residual is a held force, StepperOptions.speed_tolerance); measured on the stop of
# scenarios/braking_stop.toml from 4.8 s (docs/braking_stop.md, "Cost"): the RMS level over 0.3 s
# moves by 3e-6 from 0.02 to 0.2 rad/s (as from 0.002 to 0.02), the rebuilds fall from 314 to 31
SPEED_TOLERANCE = 0.2


# the brake unit's own settings (values: the defaults of BrakeOptions)
BRAKE_PARAMS = ParamTable(
    "",
    (
        Param("max_step", 1e-5, "s", sign="positive", doc="Largest internal step"),
        Param("rtol", 0.1, "-", sign="positive", doc="Relative tolerance of the internal step control"),
        Param("sample_interval", 1e-5, "s", sign="positive", doc="Internal samples for level, torque, frequency"),
        Param("window", 0.04, "s", sign="positive", doc="Sliding window of the squeal criterion and frequency"),
        Param("squeal_threshold", SQUEAL_THRESHOLD, "m/s", sign="positive", doc="Level threshold of squeal_present"),
        Param(
            "hold_speed", 0.2, "rad/s", sign="nonnegative", doc="Below this disc speed a failed step holds the brake"
        ),
        Param(
            "communication_step",
            0.0,
            "s",
            sign="nonnegative",
            doc="Declared step of the master, checked at start; 0: not declared",
        ),
    ),
)
_BO = BRAKE_PARAMS.defaults()


@dataclass(frozen=True)
class BrakeOptions:
    """Internal settings of the brake unit."""

    max_step: float = _BO["max_step"]  # (BRAKE_PARAMS)
    rtol: float = _BO["rtol"]  # (BRAKE_PARAMS)
    sample_interval: float = _BO["sample_interval"]  # (BRAKE_PARAMS)
    window: float = _BO["window"]  # (BRAKE_PARAMS)
    squeal_threshold: float = _BO["squeal_threshold"]  # (BRAKE_PARAMS)
    initial_state: str = "rest"  # 'rest': static equilibrium (Sec. 5.4.1); 'sliding': steady sliding
    hold_speed: float = _BO["hold_speed"]  # (BRAKE_PARAMS)
    communication_step: float = _BO["communication_step"]  # (BRAKE_PARAMS)

    def __post_init__(self):
        BRAKE_PARAMS.check_fields(self)
        if self.communication_step > 0.0:
            self.check_step("communication_step", self.communication_step)
        if self.window < 10 * self.sample_interval:
            raise ParameterError("window", self.window, f"must hold >= 10 samples of {self.sample_interval} s")
        if self.initial_state not in ("rest", "sliding"):
            raise ParameterError("initial_state", self.initial_state, "must be 'rest' or 'sliding'")

    def check_step(self, name: str, h: float) -> int:
        """Samples in a communication step h [s]; ParameterError unless h is a positive multiple
        of sample_interval."""
        ds = self.sample_interval
        k = int(round(h / ds))
        if k < 1 or abs(k * ds - h) > 1e-9 * h:
            raise ParameterError(
                name,
                h,
                f"must be a positive multiple of sample_interval = {ds:g} s (e.g. {100 * ds:g}, {1000 * ds:g} s)",
            )
        return k


@dataclass(frozen=True)
class BrakeOutputs:
    """Interface values after one step."""

    friction_torque: float  # [N m], mean over the step
    normal_force: float  # sum of nodal P~ at the end of the step [N]
    friction_force: float  # sum of nodal mu P~ at the end of the step [N]
    friction_coefficient: float  # at the contact centre, end of step [-]
    relative_velocity: float  # sliding velocity at the contact centre, end of step [m/s]
    vibration_level: float  # RMS disc out-of-plane velocity at the contact over the step [m/s]
    vibration_level_db: float  # 20 log10(level / 1e-9 m/s) [dB]
    squeal: bool
    squeal_frequency: float  # [Hz], 0 without squeal (squeal_present) or a clear oscillation
    contact_loss: bool
    contact_loss_fraction: float  # samples of the step with a node out of contact [-]
    disc_normal_velocity: float  # at the contact centre, end of step [m/s]
    internal_steps: int  # accepted internal steps since the start
    held: bool = False  # internal integration ended near rest (see the module docstring)


class BrakeUnit:
    """The pin-on-disc brake advanced by communication steps (multiples of the sample interval).

    ``step(h, speed, speed_rate, load, load_rate)``: Omega and N linear over the step from
    the given values at its start with the given rates [rad/s^2, N/s]."""

    # valid range of each input (the PinOnDiscBrake FMU's min / max): speed and load as the drive
    # states them, any finite rate
    INPUT_RANGES = {
        "disc_speed": SPEED_RANGE,
        "disc_acceleration": FINITE,
        "normal_load": LOAD_RANGE,
        "normal_load_rate": FINITE,
        "friction_scale": FRICTION_SCALE_RANGE,
    }

    def __init__(
        self,
        system: PinOnDisc,
        options: BrakeOptions = BrakeOptions(),
        speed: float = 0.0,
        load: float | None = None,
        friction_scale: float = 1.0,
    ):
        self.system, self.options = system, options
        o = options
        h0 = PinOnDiscStepper.step_for(o.sample_interval, o.max_step)
        self.stepper = PinOnDiscStepper(
            system,
            StepperOptions(max_step=o.max_step, rtol=o.rtol, speed_tolerance=SPEED_TOLERANCE),
            h0=h0,
            speed=speed,
            friction_scale=friction_scale,
        )
        load = system.static_load if load is None else float(load)
        self.stepper.set_state(self.initial_state(speed, load), 0.0, speed=speed, load=load, angle=0.0)
        self.window = np.zeros(int(round(o.window / o.sample_interval)))
        self.filled = 0  # valid samples in the window
        s, c = system, system.centre
        self._vn_row = np.concatenate([s.phi_dn[c], np.zeros(s.n - s.nd)])
        self._watched = self.watched_nodes()
        self.outputs = self._outputs(self.stepper.x[None, :], speed)
        self._guard = DivergenceGuard(system)

    def watched_nodes(self) -> np.ndarray:
        """The nodes whose loss of contact the contact-loss outputs report: all of the pin's."""
        return np.ones(self.system.radii.size, bool)

    def initial_state(self, speed: float, load: float) -> np.ndarray:
        """[q, q'] at the start: the static equilibrium under ``load`` (linear in N), or the
        steady sliding equilibrium of :meth:`PinOnDisc.sliding_initial_state`."""
        s = self.system
        if self.options.initial_state == "sliding":
            x = s.sliding_initial_state()
        else:
            x = np.concatenate([s.static_equilibrium(), np.zeros(s.n)])
        if s.static_load != 0.0:
            x = x * (load / s.static_load)
        return x

    @property
    def friction_scale(self) -> float:
        return float(self.stepper.model.friction_scale)

    @friction_scale.setter
    def friction_scale(self, value: float) -> None:
        self.stepper.model.friction_scale = float(value)

    def step(
        self, h: float, speed: float, speed_rate: float = 0.0, load: float | None = None, load_rate: float = 0.0
    ) -> BrakeOutputs:
        """Advance by h [s]; returns (and keeps in ``outputs``) the interface values."""
        ds = self.options.sample_interval
        k = self.options.check_step("communication step size", h)
        st = self.stepper
        load = st.load if load is None else float(load)
        tau = np.arange(k + 1) * ds
        speeds = speed + speed_rate * tau
        loads = load + load_rate * tau
        slow = max(abs(speeds[0]), abs(speeds[-1])) < self.options.hold_speed
        if self.outputs.held:
            if slow:
                self.outputs = self._held(bool(speeds[0] != 0.0 or speeds[-1] != 0.0), loads[-1])
                return self.outputs
            st.set_state(self.initial_state(speed, load), st.t, speed=speed, load=load, angle=st.angle)
        angles = st.angle + speed * tau + 0.5 * speed_rate * tau**2
        try:
            X = st.run(ds, speeds, loads, angles)
        except NumericalError:
            if not slow:
                raise
            self.outputs = self._held(bool(speeds[0] != 0.0 or speeds[-1] != 0.0), loads[-1])
            return self.outputs
        bad = self._guard.first_runaway(X)  # a finite but runaway state is no output either
        if bad is not None:
            norm = f"{np.linalg.norm(X[bad - 1]):.3g}" if bad else "that of the step's start"
            raise NumericalError(
                f"brake: {self._guard.reason(X[bad])} at t = {st.t - (k - bad - 1) * ds:.6g} s "
                f"(norm of the last good state {norm})"
            )
        self.outputs = self._outputs(X, speeds[1:])
        return self.outputs

    def _held(self, moving: bool, load: float) -> BrakeOutputs:
        """Held outputs: the last step's forces while the disc still turns; at rest those of the
        static equilibrium under ``load`` at speed 0 (the static value). Vibration 0."""
        s, o = self.system, self.outputs
        if not moving:  # a model whose law is not linear in the clamp states its clamped state
            clamped = getattr(s, "clamped_state", None)
            q = (
                clamped(load)
                if clamped is not None
                else s.static_equilibrium() * (load / s.static_load if s.static_load != 0.0 else 1.0)
            )
            o = self._outputs(np.concatenate([q, np.zeros(s.n)])[None, :], 0.0)
        self.window[:] = 0.0
        self.filled = 0
        return BrakeOutputs(
            o.friction_torque,
            o.normal_force,
            o.friction_force,
            o.friction_coefficient,
            0.0,
            0.0,
            level_db(0.0),
            False,
            0.0,
            False,
            0.0,
            0.0,
            self.stepper.stats["steps"],
            True,
        )

    def _outputs(self, X: np.ndarray, speeds) -> BrakeOutputs:
        s, n = self.system, self.system.n
        speeds = np.broadcast_to(np.asarray(speeds, float), (X.shape[0],))
        q, qd = X[:, :n], X[:, n:]
        # the slip s enters only the tangential force T, which the outputs do not use
        Pt, _, mu, vrel, _ = s.force_law.forces(speeds[:, None], q @ s.Wn.T, qd @ s.Wn.T, 0.0, qd @ s.Vt.T)
        mu = self.friction_scale * mu
        torque = (mu * Pt) @ s.radii
        vn = qd @ self._vn_row
        self._push(vn)
        level = float(np.sqrt(np.mean(vn * vn)))
        lost = np.any((Pt <= 0.0) & self._watched, axis=1)  # a node out of contact (unilateral) or in tension
        c = s.centre
        w = self.window[self.window.size - self.filled :]
        squeal = squeal_present(w, self.options.squeal_threshold)
        return BrakeOutputs(
            friction_torque=float(np.mean(torque)),
            normal_force=float(Pt[-1].sum()),
            friction_force=float((mu[-1] * Pt[-1]).sum()),
            friction_coefficient=float(mu[-1, c]),
            relative_velocity=float(vrel[-1, c]),
            vibration_level=level,
            vibration_level_db=level_db(level),
            squeal=squeal,
            squeal_frequency=crossing_frequency(w, self.options.sample_interval) if squeal else 0.0,
            contact_loss=bool(np.any(lost)),
            contact_loss_fraction=float(np.mean(lost)),
            disc_normal_velocity=float(vn[-1]),
            internal_steps=self.stepper.stats["steps"],
        )

    def _push(self, v: np.ndarray) -> None:
        m = self.window.size
        if v.size >= m:
            self.window[:] = v[-m:]
        else:
            self.window[: -v.size] = self.window[v.size :]
            self.window[-v.size :] = v
        self.filled = min(m, self.filled + v.size)

    # state ------------------------------------------------------------------------------
    def get_state(self) -> dict:
        """Stepper bytes (hex), the window and the outputs: everything a rollback needs."""
        return {
            "stepper": self.stepper.get_state().hex(),
            "window": self.window.copy(),
            "filled": self.filled,
            "outputs": dict(self.outputs.__dict__),
            "friction_scale": self.friction_scale,
        }

    def restore(self, state: dict) -> None:
        self.stepper.restore(bytes.fromhex(state["stepper"]))
        self.window[:] = np.asarray(state["window"], float)
        self.filled = int(state["filled"])
        self.friction_scale = float(state["friction_scale"])
        self.outputs = BrakeOutputs(**state["outputs"])
