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
speed and load linear over it, outputs. ``brakesqueal run`` (``solver = "exponential"``) and the
vehicle-level brake FMU call it.
"""
from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np

from ..components.contact import contact_matrices
from ..components.fmu_units import foh_discretisation
from ..errors import NumericalError, ParameterError
from .kernel import LAW_IDS, MAXR, KernelSizes, Model, load_kernel, state_types
from .modal_form import modal_arrays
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


def _law_of(system):
    """The contact law's settings (friction, unilateral, min_reference_speed, damping_onset): the
    ContactLine of a pin-on-disc, the area contact of a disc brake (``system.force_law.contact``)."""
    return system.force_law.contact


def _nodes(system) -> int:
    return int(np.size(system.radii))


def _law(system: PinOnDisc) -> tuple[int, np.ndarray]:
    law = _law_of(system).friction
    ident, names = LAW_IDS[law.name]
    return ident, np.array([float(getattr(law, k)) for k in names], float)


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

    def __init__(self, system: PinOnDisc, options: StepperOptions = StepperOptions(),
                 h0: float | None = None, speed: float | None = None, friction_scale: float = 1.0,
                 sizes: KernelSizes | None = None):
        self.system, self.options = system, options
        n, nd, nc = system.n, system.nd, _nodes(system)
        masses = system.disc.masses
        self.unilateral = bool(_law_of(system).unilateral)  # nodes carry no tension
        self.nb = 1 + (2 if self.unilateral else 0) if np.any(system.kt) or np.any(system.ct) \
            else (2 if self.unilateral else 1)
        self.gap = getattr(system.force_law, "offset", None)  # the law's unloaded compression
        if self.gap is not None and np.any(self.gap):
            self.nb = max(self.nb, 2)  # P - P~ = k_n offset in contact: the normal input is needed
        else:
            self.gap = None
        # the kernel build that holds this model (the default one for the pin-on-disc)
        fit = KernelSizes.fitting(n, nd, nc, self.nb * nc, len(masses))
        if sizes is not None and not (n <= sizes.maxn and nd <= sizes.maxnd and nc <= sizes.maxnc
                                      and self.nb * nc + len(masses) <= sizes.maxm):
            raise ParameterError("sizes", sizes, f"must hold the model (e.g. {fit})")
        self.sizes = fit if sizes is None else sizes
        self._State = state_types(self.sizes)[1]
        self.h0 = float(options.max_step if h0 is None else h0)
        self.h_min = self.h0 / 2 ** (options.levels - 1)
        self._lib = load_kernel(sizes=self.sizes)
        self._arrays: dict = {}
        self._static(system, masses)
        self._omega_ref = None
        speed = system.drive.speed(0.0) if speed is None else float(speed)
        self._build(speed)
        self.model.friction_scale = float(friction_scale)
        self.state = self._State()
        self.speed, self.load, self.angle = speed, float(system.static_load), 0.0

    # set-up -----------------------------------------------------------------------
    def _keep(self, name, a, dtype=float):
        a = np.ascontiguousarray(a, dtype=dtype)
        self._arrays[name] = a
        return a.ctypes.data_as(ctypes.POINTER(ctypes.c_int if dtype == np.intc else ctypes.c_double))

    def _static(self, system: PinOnDisc, masses) -> None:
        o, n, nd, nc = self.options, system.n, system.nd, _nodes(system)
        Z = np.zeros_like(system.Wn)
        blocks = [-system.Vt.T, system.Wn.T, system.Vt.T][:self.nb]
        self.Bu = np.hstack(blocks)
        self.Cy = np.block([[system.Wn, Z], [Z, system.Wn], [system.Vt, Z], [Z, system.Vt]])
        ident, params = _law(system)
        disc = system.disc
        self.phi_load = np.concatenate([np.zeros(nd), system.phi_load])
        W = np.array(disc._mass_W).reshape(len(masses), nd) if masses else np.zeros((1, nd))
        m = Model(n=n, nd=nd, nc=nc, nb=self.nb, nmass=len(masses), levels=o.levels, law=ident,
                  unilateral=int(self.unilateral))
        for name, a in (("WnT", system.Wn.T), ("VtT", system.Vt.T), ("Bu", self.Bu), ("kn", system.kn),
                        ("cn", system.cn), ("kt", system.kt), ("ct", system.ct), ("radii", system.radii),
                        ("law_p", params), ("phi_load", self.phi_load), ("mass_W", W), ("G", disc._G),
                        ("dvec", 2.0 * disc.zeta * disc.omega),
                        ("mass", [mm.mass for mm in masses] or [0.0]),
                        ("mass_angle0", [mm.angle for mm in masses] or [0.0])):
            setattr(m, name, self._keep(name, a))
        if self.gap is not None:
            m.gap = self._keep("gap", self.gap)
        m.mode_n = self._keep("mode_n", disc.n, np.intc)
        m.mode_kind = self._keep("mode_kind", disc.kind, np.intc)
        m.h_min, m.min_ref_speed = self.h_min, _law_of(system).min_reference_speed
        m.damping_onset = _law_of(system).damping_onset
        m.rtol, m.atol, m.newton_tol, m.max_newton = o.rtol, o.atol, o.newton_tol, o.max_newton
        m.chord_factor = o.chord_factor
        m.accept_level = int(min(o.levels - 1, max(0, np.ceil(np.log2(self.h0 / o.min_step) - 1e-9))))
        m.mass_dtheta = self._mass_dtheta(o.mass_taylor_tol, disc.n)
        self.Ur = self._friction_range(system) if o.low_rank and self.nb <= 2 else np.zeros((nc, 0))
        m.lin_start = int(o.linear_start)
        m.nr = self.Ur.shape[1]
        m.Ur = self._keep("Ur", self.Ur)
        self.model = m

    @staticmethod
    def _mass_dtheta(tol: float, mode_n) -> float:
        """Largest rotation [rad] from the reference angle of the masses' second-order expansions:
        the remainder (n_max |d|)^3 / 6 of a harmonic cos(n theta), n <= n_max, at tol
        (_kernel_mass.c); without nodal diameters the shapes are constant (any range: 1 rad)."""
        n_max = int(np.max(mode_n, initial=0))
        if tol == 0.0:
            return 0.0
        return float(np.cbrt(6.0 * tol) / n_max) if n_max > 0 else 1.0

    @staticmethod
    def _friction_range(system: PinOnDisc) -> np.ndarray:
        """Orthonormal Ur (N_c x r) with Vt = Ur Ur^T Vt: the friction forces z reach the modes
        only through Ur^T z (r = 2 for a rigid pin tip: translation and rocking); empty when
        r > MAXR."""
        U, sv, _ = np.linalg.svd(system.Vt, full_matrices=False)
        r = int(np.sum(sv > 1e-12 * sv[0])) if sv.size and sv[0] > 0 else 0
        return U[:, :r] if 0 < r <= MAXR else np.zeros((_nodes(system), 0))

    def _linear_system(self, speed: float) -> np.ndarray:
        """A of the tuned structure with the linear contact springs and dampers at ``speed``."""
        s = self.system
        M, C, K = s.structural_matrices(speed=speed)
        if s.disc.masses:  # the tuned disc's block (the masses enter as point forces)
            nd = s.nd
            M, C, K = M.copy(), C.copy(), K.copy()
            M[:nd, :nd], C[:nd, :nd], K[:nd, :nd] = s.disc.with_masses(()).structural_matrices(speed)
        if not np.allclose(M, np.eye(s.n), rtol=0, atol=1e-12):
            raise ParameterError("disc.modal_file", "mass matrix",
                                 "the exponential solver needs mass-normalised modes (M = I)")
        Cc, Kc = contact_matrices(s.Wn, s.Vt, s.kn, s.cn, s.kt, s.ct, 0.0)  # the springs and dampers
        K, C = K + Kc, C + Cc
        n = s.n
        return np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])

    def _build(self, speed: float, modal_now: bool = True) -> None:
        """Propagators of every step level at ``speed``: expm at the smallest step, then doubling
        (Phi(2h) = Phi^2, Gamma0(2h) = Phi Gamma0 + Gamma0, G1(2h) = Phi G1 + h Gamma0 + G1);
        their modal form now or (``modal_now`` False) before the first step that uses it."""
        s, o = self.system, self.options
        n, nd = s.n, s.nd
        A = self._linear_system(speed)
        B = np.vstack([np.zeros((n, n)), np.eye(n)])
        h = self.h_min
        Phi, G0, G1 = foh_discretisation(A, B, h)
        levels = []
        for _ in range(o.levels):
            Ge = G1 / h
            Gs = G0 - Ge
            levels.append((Phi, Gs, Ge))
            Phi, G0, G1 = Phi @ Phi, Phi @ G0 + G0, Phi @ G1 + h * G0 + G1
            h *= 2.0
        levels.reverse()  # level 0 = largest step
        stack = {k: [] for k in ("Phi", "Gsu", "Geu", "Gsf", "Gef", "Ye", "Yef", "gl", "Gzu", "Yz", "YeT", "YzT",
                                 "Lr", "Gsr", "Ger", "Gzf")}
        nc = _nodes(s)
        for Phi, Gs, Ge in levels:
            Geu, Gzu = Ge @ self.Bu, (Gs + Ge) @ self.Bu
            # column-major ("transposed") where the kernel multiplies in axpy form
            for k, a in (("Phi", Phi.T), ("Gsu", (Gs @ self.Bu).T), ("Geu", Geu.T), ("Gsf", Gs.T),
                         ("Gef", Ge.T), ("Ye", self.Cy @ Geu), ("Yef", self.Cy @ Ge[:, :nd]),
                         ("gl", np.stack([Gs @ self.phi_load, Ge @ self.phi_load])),
                         ("Gzu", Gzu.T), ("Yz", self.Cy @ Gzu),
                         ("YeT", (self.Cy @ Geu).T), ("YzT", (self.Cy @ Gzu).T),
                         ("Lr", (self.Cy @ Geu[:, :nc]) @ self.Ur if self.Ur.size else np.zeros(1)),
                         ("Gsr", ((Gs @ self.Bu[:, :nc]) @ self.Ur).T if self.Ur.size else np.zeros(1)),
                         ("Ger", (Geu[:, :nc] @ self.Ur).T if self.Ur.size else np.zeros(1)),
                         ("Gzf", (Gs + Ge)[:, :nd].T)):
                stack[k].append(a)
        for k, a in stack.items():
            setattr(self.model, k, self._keep(k, np.stack(a)))
        self.model.A2 = self._keep("A2", A[n:, :])
        # the masses' expansion coefficients (_kernel_mass.c) of these propagators, none yet: a work
        # array, not part of the model's arrays (checkpoint fingerprint)
        self._mcache = np.zeros(max(1, self._lib.bs_mass_cache_len(ctypes.byref(self.model))))
        self.model.mcache = self._mcache.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        self.model.omega_ref = float(speed)
        self._omega_ref = float(speed)
        self.model.modal = 0
        self._modal_pending = (A, levels) if o.modal else None
        if modal_now:
            self._ensure_modal()
        if getattr(self, "state", None) is not None:
            self.state.xi_ok = 0  # the modal state of the old basis

    def _ensure_modal(self) -> None:
        """The modal form of the current propagators (``_build`` defers it on rebuilds: a step
        uses it only at their speed with zero acceleration, which a stop never has)."""
        if self._modal_pending is None:
            return
        (A, levels), s = self._modal_pending, self.system
        self._modal_pending = None
        modal = modal_arrays(A, levels, self.Bu, self.Ur, self.phi_load, self.Cy, self.nb > 2,
                             s.nd if s.disc.masses else 0)
        self.model.modal = int(modal is not None)
        for k, a in (modal or {}).items():
            setattr(self.model, k, self._keep(k, a))
        if modal is not None:
            self.model.rn, self.model.rv = modal["Un"].shape[1], modal["Uv"].shape[1]
        if getattr(self, "state", None) is not None:
            self.state.xi_ok = 0

    @staticmethod
    def step_for(interval: float, max_step: float) -> float:
        """Largest h0 <= max_step that divides ``interval`` into whole steps."""
        return interval / np.ceil(interval / max_step - 1e-9)

    # state ------------------------------------------------------------------------
    def set_state(self, x: np.ndarray, t: float = 0.0, speed: float | None = None,
                  load: float | None = None, angle: float | None = None) -> None:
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
        st.x[:2 * s.n] = x
        st.u[:self.nb * _nodes(s) + len(s.disc.masses)] = self._consistent_inputs(x, t)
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
        base = self._arrays["A2"] @ x + self.Bu @ u + self.load * self.phi_load
        qdd = np.linalg.solve(np.eye(nd) + L, base[:nd] - P @ x[n:n + nd] - S @ x[:nd])
        W = self._arrays["mass_W"]
        cw, dcw, d2cw, _ = s.disc._angular(np.array([mm.angle for mm in masses]) + self.angle)
        w_dd = (W * cw.T) @ qdd + 2 * om * (W * dcw.T) @ x[n:n + nd] \
            + (W * (om**2 * d2cw + acc * dcw).T) @ x[:nd]
        return np.concatenate([u, -np.array([mm.mass for mm in masses]) * w_dd])

    def _contact_inputs(self, y: np.ndarray) -> np.ndarray:
        """The kernel's nodal inputs [mu P~, P - P~, T - T~] from y = [delta, delta', s, s']."""
        s, nc = self.system, _nodes(self.system)
        d, dd, sl, ds = y[:nc], y[nc:2 * nc], y[2 * nc:3 * nc], y[3 * nc:]
        Pt, Tt, mu, _, _ = s.force_law.forces(self.speed, d, dd, sl, ds)
        mu = self.model.friction_scale * mu
        out = [mu * Pt, s.kn * d + s.cn * dd - Pt, s.kt * sl + s.ct * ds - Tt]  # A holds k_n, c_n, k_t, c_t
        return np.concatenate(out[:self.nb])

    @property
    def t(self) -> float:
        return float(self.state.t)

    @property
    def x(self) -> np.ndarray:
        return np.array(self.state.x[:2 * self.system.n])

    @property
    def stats(self) -> dict:
        st = self.state
        return {"steps": int(st.steps), "rejected_steps": int(st.rejected),
                "newton_iterations": int(st.newton_iters), "newton_failures": int(st.newton_fail),
                "held_input_steps": int(st.euler_steps)}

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
            raise ParameterError("step", dt, f"must be a positive multiple of the smallest internal step "
                                 f"{self.h_min:.6g} s (h0 = {self.h0:.6g} s)")
        return k

    def _maybe_rebuild(self, speed: float) -> None:
        if abs(speed - self._omega_ref) > self.options.speed_tolerance:
            self._build(speed, modal_now=False)

    def _check(self, rc: int, completed: int = 0) -> None:
        if rc == 1:
            raise KernelStop("failed", completed, f"exponential solver: the contact equations have no solution at "
                             f"t = {self.t:.6g} s even at the smallest step {self.h_min:.3g} s")
        if rc == 2:
            raise KernelStop("diverged", completed, f"exponential solver: non-finite state at t = {self.t:.6g} s "
                             "(the integration diverged)")

    def advance(self, dt: float, speed: float | None = None, load: float | None = None) -> None:
        """Advance by dt with Omega [rad/s] and N [N] linear from the current to the given values."""
        speed = self.speed if speed is None else float(speed)
        load = self.load if load is None else float(load)
        ticks = self._ticks(dt)
        self._maybe_rebuild(0.5 * (self.speed + speed))
        if self.speed == speed == self._omega_ref:
            self._ensure_modal()
        rc = self._lib.bs_advance(ctypes.byref(self.model), ctypes.byref(self.state), ticks,
                                  self.speed, speed, self.load, load, self.angle)
        self._check(rc)
        self.angle += 0.5 * (self.speed + speed) * dt
        self.speed, self.load = speed, load

    def run(self, dt: float, speeds: np.ndarray, loads: np.ndarray, angles: np.ndarray,
            out: np.ndarray | None = None) -> np.ndarray:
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
            far = np.abs(np.asarray(speeds[i + 1:k], float) - self._omega_ref) > self.options.speed_tolerance
            j = i + 1 + (int(np.argmax(far)) if far.any() else k - i - 1)  # first speed beyond the tolerance
            self._maybe_rebuild(speeds[i])
            status = ctypes.c_int()
            om = np.ascontiguousarray(speeds[i:j + 1], float)
            ld = np.ascontiguousarray(loads[i:j + 1], float)
            an = np.ascontiguousarray(angles[i:j + 1], float)
            if self._modal_pending is not None and np.any((om[:-1] == om[1:]) & (om[1:] == self._omega_ref)):
                self._ensure_modal()
            ptr = ctypes.POINTER(ctypes.c_double)
            done = self._lib.bs_run(ctypes.byref(self.model), ctypes.byref(self.state), j - i, ticks,
                                    om.ctypes.data_as(ptr), ld.ctypes.data_as(ptr), an.ctypes.data_as(ptr),
                                    out[i:j].ctypes.data_as(ptr), ctypes.byref(status))
            self._check(status.value, i + done)
            if done != j - i:  # pragma: no cover - status is set then
                raise KernelStop("failed", i + done, "exponential solver stopped early")
            i = j
        self.speed, self.load, self.angle = float(speeds[-1]), float(loads[-1]), float(angles[-1])
        return out

    # outputs ----------------------------------------------------------------------
    def contact_outputs(self, x: np.ndarray | None = None) -> ContactOutputs:
        """Nodal forces, sliding velocity and friction at the current state (or at x)."""
        s, nc = self.system, _nodes(self.system)
        y = self.Cy @ (self.x if x is None else x)
        d, dd, sl, ds = y[:nc], y[nc:2 * nc], y[2 * nc:3 * nc], y[3 * nc:]
        Pt, _, mu, vrel, _ = s.force_law.forces(self.speed, d, dd, sl, ds)
        mu = self.model.friction_scale * mu
        return ContactOutputs(Pt, mu * Pt, vrel, mu, s.force_law.in_contact(d, dd))
