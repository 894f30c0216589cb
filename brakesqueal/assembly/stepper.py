"""Exponential stepping of the nonlinear pin-on-disc model (eq. 5.3): the stiff loop in one kernel.

Method (module docstring of ``_kernel.c``): the linear modal part, with the contact's
springs and dampers, is stepped exactly with first-order-hold propagators
(x1 = Phi x0 + Gs g0 + Ge g1, built once per step size and speed by one augmented matrix
exponential and repeated doubling); the 13 nodal friction forces mu(V) P, the forces that
a unilateral contact removes from nodes out of contact, and the point forces of the
mistuning masses (the inertia of L(t), P(t), S(t) of Appendix C as forces at moving points,
so nothing is refactorised as the disc turns) are solved at the end of each step by Newton
with the analytic tangent; the masses' columns of those equations come from Taylor expansions
in the rotation angle, renewed as the masses move (``_kernel_mass.c``). The step, h0 / 2^k, is halved where the inputs
stop being linear over a step (stick, impacts) and doubled again after calm steps. A changing speed
is carried by rebuilding the propagators when it has moved by ``speed_tolerance`` and a
residual rotation force in between.

:class:`PinOnDiscStepper` is the stepping API: state, advance by an interval under a
speed and load linear over it, outputs; the kernel's model behind it (propagators, contact data)
is :class:`.kernel_model.KernelModel`. ``brakesqueal run`` (``solver = "exponential"``) and the
vehicle-level brake FMU call it.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np

from ..errors import NumericalError, ParameterError
from .kernel import AdvanceStatus, KernelSizes, state_types
from .kernel_model import KernelModel, node_count
from .pin_on_disc import PinOnDisc
from .stepper_options import StepperOptions

__all__ = ["StepperOptions", "PinOnDiscStepper", "ContactOutputs", "KernelStop"]


class KernelStop(NumericalError):
    """The kernel refused a step: ``status`` 'failed' (the contact equations have no solution
    at the smallest step) or 'diverged' (non-finite state); ``completed`` intervals of the
    :meth:`PinOnDiscStepper.run` call were done before it (their states are written)."""

    def __init__(self, status: str, completed: int, message: str):
        super().__init__(message)
        self.status, self.completed = status, int(completed)


@dataclass(frozen=True)
class ContactOutputs:
    """Per-node contact quantities at the current state (arrays of length N_c)."""

    normal_force: np.ndarray  # P~ [N] (zero where out of contact if unilateral)
    friction_force: np.ndarray  # mu P~ on the pin [N]
    relative_velocity: np.ndarray  # V_rel [m/s]
    friction_coefficient: np.ndarray  # mu [-]
    in_contact: np.ndarray  # bool


class PinOnDiscStepper:
    """The pin-on-disc state x = [q, q'] advanced by the compiled kernel.

    ``advance(dt, speed, load)`` moves from the current time by ``dt`` (a multiple of the
    smallest internal step) with Omega and N linear from their current values to the given
    ones. ``h0`` (default ``options.max_step``) is the largest internal step; pass a divisor
    of the intervals you will advance by (see :meth:`step_for`). ``system``: a
    :class:`~.pin_on_disc.PinOnDisc` or any model with its interface (a
    :class:`~.nodal_brake.NodalBrake`: several bodies, nodes anywhere); ``sizes``: the kernel
    build (default: the smallest that holds the model, :meth:`.kernel.KernelSizes.fitting`).
    """

    def __init__(
        self,
        system: PinOnDisc,
        options: StepperOptions = StepperOptions(),
        h0: float | None = None,
        speed: float | None = None,
        friction_scale: float = 1.0,
        sizes: KernelSizes | None = None,
    ):
        self.system, self.options = system, options
        self.kernel = KernelModel(system, options, options.max_step if h0 is None else h0, sizes)
        k = self.kernel
        self.sizes, self.h0, self.h_min, self._lib = k.sizes, k.h0, k.h_min, k.lib
        self.unilateral, self.inputs_per_node, self.gap = k.unilateral, k.inputs_per_node, k.gap
        self.Bu, self.Cy, self.phi_load, self.Ur = k.Bu, k.Cy, k.phi_load, k.Ur
        self.model, self._arrays = k.model, k.arrays  # the kernel's bs_model and the arrays behind it
        self._State = state_types(self.sizes)[1]
        self.state = None
        speed = system.drive.speed(0.0) if speed is None else float(speed)
        self._build(speed)
        self.model.friction_scale = float(friction_scale)
        self.state = self._State()
        self.speed, self.load, self.angle = speed, float(system.static_load), 0.0

    # set-up -----------------------------------------------------------------------
    @property
    def _omega_ref(self) -> float | None:
        return self.kernel.omega_ref

    @property
    def _modal_pending(self):
        return self.kernel.modal_pending

    def _build(self, speed: float, modal_now: bool = True) -> None:
        """The propagators at ``speed`` (:meth:`.kernel_model.KernelModel.build`); the modal
        state of the old basis dropped."""
        self.kernel.build(speed, modal_now)
        if self.state is not None:
            self.state.xi_ok = 0

    def _ensure_modal(self) -> None:
        """The modal form of the current propagators (:meth:`.kernel_model.KernelModel.ensure_modal`)."""
        if self.kernel.ensure_modal() and self.state is not None:
            self.state.xi_ok = 0

    @staticmethod
    def step_for(interval: float, max_step: float) -> float:
        """Largest h0 <= max_step that divides ``interval`` into whole steps."""
        return interval / np.ceil(interval / max_step - 1e-9)

    # state ------------------------------------------------------------------------
    def set_state(
        self,
        x: np.ndarray,
        t: float = 0.0,
        speed: float | None = None,
        load: float | None = None,
        angle: float | None = None,
    ) -> None:
        """Start from x = [q, q'] at time t; the nodal and mass forces are made consistent."""
        s = self.system
        x = np.asarray(x, float)
        if x.shape != (2 * s.n,) or not np.all(np.isfinite(x)):
            raise ParameterError("initial_state", x.shape, f"must be {2 * s.n} finite numbers [q, q']")
        self.speed = s.drive.speed(t) if speed is None else float(speed)
        self.load = s.static_load if load is None else float(load)
        self.angle = s.drive.angle(t) if angle is None else float(angle)
        st = self._State()
        st.t = float(t)
        st.x[: 2 * s.n] = x
        st.u[: self.inputs_per_node * node_count(s) + len(s.disc.masses)] = self._consistent_inputs(x, t)
        self.state = st

    def _consistent_inputs(self, x: np.ndarray, t: float) -> np.ndarray:
        """Nodal inputs g(C x) and the mass forces um_j = -m_j d2w/dt2 at the mass points,
        from (I + L) q_d'' = (q'' without masses) - P q_d' - S q_d (eqs. C.5-C.7)."""
        s = self.system
        u = self._contact_inputs(self.Cy @ x)
        masses = s.disc.masses
        if not masses:
            return u
        nd, n = s.nd, s.n
        om, acc = self.speed, s.drive.acceleration(t)
        L, P, S = s.disc.mistuning_matrices(om, acc, self.angle)
        base = self._arrays["A_accel"] @ x + self.Bu @ u + self.load * self.phi_load
        qdd = np.linalg.solve(np.eye(nd) + L, base[:nd] - P @ x[n : n + nd] - S @ x[:nd])
        W = self._arrays["mass_amplitudes"]
        cw, dcw, d2cw, _ = s.disc._angular(np.array([mm.angle for mm in masses]) + self.angle)
        w_dd = (W * cw.T) @ qdd + 2 * om * (W * dcw.T) @ x[n : n + nd] + (W * (om**2 * d2cw + acc * dcw).T) @ x[:nd]
        return np.concatenate([u, -np.array([mm.mass for mm in masses]) * w_dd])

    def _contact_inputs(self, y: np.ndarray) -> np.ndarray:
        """The kernel's nodal inputs [mu P~, P - P~, T - T~] from y = [delta, delta', s, s']."""
        s, nc = self.system, node_count(self.system)
        d, dd, sl, ds = y[:nc], y[nc : 2 * nc], y[2 * nc : 3 * nc], y[3 * nc :]
        Pt, Tt, mu, _, _ = s.force_law.forces(self.speed, d, dd, sl, ds)
        mu = self.model.friction_scale * mu
        out = [mu * Pt, s.kn * d + s.cn * dd - Pt, s.kt * sl + s.ct * ds - Tt]  # A holds k_n, c_n, k_t, c_t
        return np.concatenate(out[: self.inputs_per_node])

    @property
    def t(self) -> float:
        return float(self.state.t)

    @property
    def x(self) -> np.ndarray:
        return np.array(self.state.x[: 2 * self.system.n])

    @property
    def stats(self) -> dict:
        st = self.state
        return {
            "steps": int(st.steps),
            "rejected_steps": int(st.rejected),
            "newton_iterations": int(st.newton_iters),
            "newton_failures": int(st.newton_fail),
            "held_input_steps": int(st.held_input_steps),
        }

    def get_state(self) -> bytes:
        """The whole internal state (time, x, inputs, step control) as bytes (FMU state)."""
        return bytes(self.state) + np.array([self.speed, self.load, self.angle, self._omega_ref]).tobytes()

    def restore(self, blob: bytes) -> None:
        """Inverse of :meth:`get_state`."""
        k = ctypes.sizeof(self._State)
        if len(blob) != k + 32:
            raise ParameterError("state", len(blob), f"must be {k + 32} bytes from get_state()")
        self.state = self._State.from_buffer_copy(blob[:k])
        self.speed, self.load, self.angle, ref = np.frombuffer(blob[k:], float)
        if ref != self._omega_ref:
            self._build(float(ref), modal_now=False)

    # stepping ---------------------------------------------------------------------
    def _ticks(self, dt: float) -> int:
        k = int(round(dt / self.h_min))
        if k < 1 or abs(k * self.h_min - dt) > 1e-9 * max(dt, self.h_min):
            raise ParameterError(
                "step",
                dt,
                f"must be a positive multiple of the smallest internal step {self.h_min:.6g} s (h0 = {self.h0:.6g} s)",
            )
        return k

    def _maybe_rebuild(self, speed: float) -> None:
        if abs(speed - self._omega_ref) > self.options.speed_tolerance:
            self._build(speed, modal_now=False)

    def _check(self, rc: int, completed: int = 0) -> None:
        if rc == AdvanceStatus.NO_SOLUTION:
            raise KernelStop(
                "failed",
                completed,
                f"exponential solver: the contact equations have no solution at "
                f"t = {self.t:.6g} s even at the smallest step {self.h_min:.3g} s",
            )
        if rc == AdvanceStatus.DIVERGED:
            raise KernelStop(
                "diverged",
                completed,
                f"exponential solver: non-finite state at t = {self.t:.6g} s (the integration diverged)",
            )

    def advance(self, dt: float, speed: float | None = None, load: float | None = None) -> None:
        """Advance by dt with Omega [rad/s] and N [N] linear from the current to the given values."""
        speed = self.speed if speed is None else float(speed)
        load = self.load if load is None else float(load)
        ticks = self._ticks(dt)
        self._maybe_rebuild(0.5 * (self.speed + speed))
        if self.speed == speed == self._omega_ref:
            self._ensure_modal()
        rc = self._lib.bs_advance(
            ctypes.byref(self.model), ctypes.byref(self.state), ticks, self.speed, speed, self.load, load, self.angle
        )
        self._check(rc)
        self.angle += 0.5 * (self.speed + speed) * dt
        self.speed, self.load = speed, load

    def run(
        self, dt: float, speeds: np.ndarray, loads: np.ndarray, angles: np.ndarray, out: np.ndarray | None = None
    ) -> np.ndarray:
        """Advance over len(speeds) - 1 intervals of dt (speed, load and angle given at their
        ends); returns the states at the ends, (intervals, 2n), written into ``out`` if given.
        The propagators are rebuilt between intervals when the speed has moved by
        ``speed_tolerance``. A kernel failure raises :class:`KernelStop`; the rows of the
        intervals completed before it are written."""
        n2 = 2 * self.system.n
        k = len(speeds) - 1
        if out is None:
            out = np.empty((k, n2))
        elif out.shape != (k, n2) or not out.flags.c_contiguous:
            raise ValueError(f"out must be a C-contiguous ({k}, {n2}) array")
        ticks = self._ticks(dt)
        i = 0
        while i < k:
            far = np.abs(np.asarray(speeds[i + 1 : k], float) - self._omega_ref) > self.options.speed_tolerance
            j = i + 1 + (int(np.argmax(far)) if far.any() else k - i - 1)  # first speed beyond the tolerance
            self._maybe_rebuild(speeds[i])
            status = ctypes.c_int()
            om = np.ascontiguousarray(speeds[i : j + 1], float)
            ld = np.ascontiguousarray(loads[i : j + 1], float)
            an = np.ascontiguousarray(angles[i : j + 1], float)
            if self._modal_pending is not None and np.any((om[:-1] == om[1:]) & (om[1:] == self._omega_ref)):
                self._ensure_modal()
            ptr = ctypes.POINTER(ctypes.c_double)
            done = self._lib.bs_run(
                ctypes.byref(self.model),
                ctypes.byref(self.state),
                j - i,
                ticks,
                om.ctypes.data_as(ptr),
                ld.ctypes.data_as(ptr),
                an.ctypes.data_as(ptr),
                out[i:j].ctypes.data_as(ptr),
                ctypes.byref(status),
            )
            self._check(status.value, i + done)
            if done != j - i:  # pragma: no cover - status is set then
                raise KernelStop("failed", i + done, "exponential solver stopped early")
            i = j
        self.speed, self.load, self.angle = float(speeds[-1]), float(loads[-1]), float(angles[-1])
        return out

    # outputs ----------------------------------------------------------------------
    def contact_outputs(self, x: np.ndarray | None = None) -> ContactOutputs:
        """Nodal forces, sliding velocity and friction at the current state (or at x)."""
        s, nc = self.system, node_count(self.system)
        y = self.Cy @ (self.x if x is None else x)
        d, dd, sl, ds = y[:nc], y[nc : 2 * nc], y[2 * nc : 3 * nc], y[3 * nc :]
        Pt, _, mu, vrel, _ = s.force_law.forces(self.speed, d, dd, sl, ds)
        mu = self.model.friction_scale * mu
        return ContactOutputs(Pt, mu * Pt, vrel, mu, s.force_law.in_contact(d, dd))
