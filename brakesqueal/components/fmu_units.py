"""Co-simulation units: the components as stateful blocks with inputs, outputs and a step.

Each unit is what one FMU wraps (``python_slaves/``); the slaves only map FMU variables to
the arrays here. Inputs are held over a communication step h either constant (zero-order
hold, ZOH) or linear in time, u(t0 + s) = u0 + s du (first-order hold, FOH: ``du`` is the
input rate, zero for ZOH).

* :class:`DiscUnit` and :class:`PinUnit`: modal structures, x = [q, q'],
  x' = A x + B u (eqs. 2.5-2.8, 4.5, 5.2-5.3). For a tuned disc at constant speed and
  for the pin the step is exact: x(t0 + h) = Phi x0 + G0 u0 + G1 du with
  [[Phi, G0, G1], [0, I, hI], [0, 0, I]] = expm([[A, B, 0], [0, 0, I], [0, 0, 0]] h)
  (cached per h and speed). A mistuned disc or a changing speed (L(t), P(t), S(t) of
  Appendix C, Omega_dot): the exact step of the disc frozen at a speed and angle (rebuilt
  when the speed moved by 0.005 rad/s or the angle by 1e-5 rad), with the change of M, C, K
  since then as a modal force linear over the step, v = M_f M^-1 (F u - C q' - K q) + C_f q'
  + K_f q = R(t) x + M_f M^-1 F u, its end value implicit (one 2n x 2n solve): second order,
  the perturbation small by construction.
  Before the first step the state can be set to the static equilibrium under the
  current (held) inputs: K q = Phi^T f.
* :class:`FrictionInterfaceUnit`: no state; nodal forces from nodal motions (eqs.
  4.7-4.17, 5.3-5.5), and its tangent (friction coefficient and friction damping
  P dmu/dV / V0 per node) for interface-Jacobian coupling.
* :class:`DriveUnit`: Omega, dOmega/dt and angle of the prescribed drive, and the dead
  weight N on the pin.
* :class:`LDVUnit`: beam position of a point / circular / straight-line scan; the
  measured velocity is the disc's surface velocity at the beam plus optional noise.
"""

from __future__ import annotations

import numpy as np
from scipy import linalg
from scipy.interpolate import CubicSpline

from .._linalg import first_order
from ..errors import FINITE, LENGTH_RANGE, NumericalError, ParameterError, check_nonnegative
from .contact import ContactLine, ContactNodes, contact_matrices, interface_kinematics
from .disc import Disc
from .drive import LOAD_RANGE, SPEED_RANGE
from .ldv import CircularScan, LineScan, PointMeasurement
from .pin import Pin

__all__ = [
    "LinearModalUnit",
    "DiscUnit",
    "PinUnit",
    "FrictionInterfaceUnit",
    "DriveUnit",
    "LDVUnit",
    "foh_discretisation",
    "PROBE_RADIUS_RANGE",
]

# radius of a probe point [m]: a disc's outer radius is at most LENGTH_RANGE[1] (the disc checks
# that the point lies on itself, [b, a], when the probe is read)
PROBE_RADIUS_RANGE = (0.0, LENGTH_RANGE[1])


def foh_discretisation(A: np.ndarray, B: np.ndarray, h: float):
    """(Phi, G0, G1) of x' = A x + B (u0 + s du) over a step h: the exact first-order-hold step
    x(h) = Phi x0 + G0 u0 + G1 du from one augmented matrix exponential (module notes).

    Parameters
    ----------
    A : numpy.ndarray
        State matrix, shape (n, n).
    B : numpy.ndarray
        Input matrix, shape (n, m).
    h : float
        Step [s].

    Returns
    -------
    tuple of numpy.ndarray
        Phi (n, n), G0 (n, m) and G1 (n, m).
    """
    n, m = B.shape
    Z = np.zeros((n + 2 * m, n + 2 * m))
    Z[:n, :n] = A
    Z[:n, n : n + m] = B
    Z[n : n + m, n + m :] = np.eye(m)
    E = linalg.expm(Z * h)
    return E[:n, :n], E[:n, n : n + m], E[:n, n + m :]


class LinearModalUnit:
    """x' = A x + B u with u held (ZOH) or linear (FOH) over each step; exact stepping."""

    def __init__(self, A: np.ndarray, B: np.ndarray, name: str):
        self.A, self.B, self.name = np.asarray(A, float), np.asarray(B, float), name
        self.x = np.zeros(self.A.shape[0])
        self._cache: dict = {}

    def _matrices(self, h: float, key=()):
        k = (h,) + tuple(key)
        if k not in self._cache:
            if len(self._cache) > 32:
                self._cache.clear()
            self._cache[k] = foh_discretisation(self.A, self.B, h)
        return self._cache[k]

    def advance(self, h: float, u0: np.ndarray, du: np.ndarray, key=()) -> None:
        Phi, G0, G1 = self._matrices(h, key)
        x = Phi @ self.x + G0 @ u0 + G1 @ du
        if not np.all(np.isfinite(x)):
            raise NumericalError(f"{self.name}: non-finite state after a step of {h:g} s")
        self.x = x

    def equilibrium(self, u: np.ndarray) -> np.ndarray:
        """Static state under held inputs u: A x + B u = 0."""
        try:
            return -np.linalg.solve(self.A, self.B @ u)
        except np.linalg.LinAlgError:
            raise NumericalError(
                f"{self.name}: singular stiffness, no static equilibrium (free rigid-body mode?)"
            ) from None


class DiscUnit:
    """The rotating (optionally mistuned) modal disc with forces at the contact nodes.

    Inputs: nodal forces f_n along w (the contact pushes with f_n = -P, eq. 4.12), f_t along
    the surface theta-direction, their rates, and the drive's speed, acceleration and angle. Outputs at the nodes: w,
    w', v (tangential surface displacement), v'; and the velocity / displacement at arbitrary probe points.
    """

    # valid range of each input (the FMU's min / max; NaN and +-inf are outside FINITE): the
    # disc is linear in its forces, speed as the drive states it
    INPUT_RANGES = {
        "f_n": FINITE,
        "f_t": FINITE,
        "speed": SPEED_RANGE,
        "acceleration": FINITE,
        "angle": FINITE,
        "probe_radius": PROBE_RADIUS_RANGE,
        "probe_angle": FINITE,
    }

    def __init__(self, disc: Disc, radii: np.ndarray, tangential_coupling: bool = False):
        self.disc = disc
        self.radii = np.asarray(radii, float)
        th = np.zeros_like(self.radii)
        self.phi_n = disc.normal_shapes(self.radii, th)
        self.phi_t = disc.tangential_shapes(self.radii, th) if tangential_coupling else np.zeros_like(self.phi_n)
        self.n = disc.n_modes
        self.nc = self.radii.size
        self._F = np.hstack([self.phi_n.T, self.phi_t.T])
        self._lti_units: dict = {}
        self.x = np.zeros(2 * self.n)
        # probe points move every sample (scanning vibrometer): radial profiles from a
        # cubic spline on 1024 radii (tested against the exact profiles to 1e-8)
        grid = np.linspace(disc.inner_radius, disc.outer_radius, 1024)
        self._probe_spline = CubicSpline(grid, disc._profile(grid)[0].T, axis=0)

    def _lti(self, speed: float) -> LinearModalUnit:
        if speed not in self._lti_units:
            if len(self._lti_units) > 8:
                self._lti_units.clear()
            M, C, K = self.disc.structural_matrices(speed, 0.0, 0.0)
            self._lti_units[speed] = LinearModalUnit(*first_order(M, C, K, self._F), name="disc")
        return self._lti_units[speed]

    def state_space(self, speed: float = 0.0, acceleration: float = 0.0, angle: float = 0.0):
        """(A, B) at a frozen speed, acceleration and angle (inputs [f_n, f_t])."""
        M, C, K = self.disc.structural_matrices(speed, acceleration, angle)
        return first_order(M, C, K, self._F)

    def output_matrix(self) -> np.ndarray:
        """C with y = [w, w', v, v'] = C x."""
        z = np.zeros_like(self.phi_n)
        return np.block([[self.phi_n, z], [z, self.phi_n], [self.phi_t, z], [z, self.phi_t]])

    def set_equilibrium(self, u: np.ndarray, speed: float = 0.0) -> None:
        self.x = self._lti(speed).equilibrium(u)

    def step(self, t: float, h: float, u0, du, speed: float, acceleration: float, angle: float) -> None:
        u0, du = np.asarray(u0, float), np.asarray(du, float)
        if not self.disc.masses and acceleration == 0.0:
            unit = self._lti(speed)
            unit.x = self.x
            unit.advance(h, u0, du, key=(speed,))
            self.x = unit.x
            return
        Phi, Gs, Ge, frozen = self._frozen_step(
            speed + 0.5 * acceleration * h, angle + 0.5 * speed * h + 0.125 * acceleration * h * h, h
        )
        u1 = u0 + h * du
        mi0, R0 = self._rest(frozen, speed, acceleration, angle)
        mi1, R1 = self._rest(
            frozen, speed + acceleration * h, acceleration, angle + speed * h + 0.5 * acceleration * h * h
        )
        v0 = mi0 @ u0 + R0 @ self.x  # modal force of the frozen disc at the start
        rhs = Phi @ self.x + Gs @ v0 + Ge @ (mi1 @ u1)
        x = np.linalg.solve(np.eye(2 * self.n) - Ge @ R1, rhs)
        if not np.all(np.isfinite(x)):
            raise NumericalError(f"disc: non-finite state after the step from t = {t:.6g} s")
        self.x = x

    # when the frozen disc is rebuilt [rad/s], [rad]: the change of the mass terms over the
    # tolerance perturbs modes up to omega h ~ 1 (20 kHz at 10 us), so it must stay small
    # (tests/test_disc_unit.py: 4.6e-6 of the state at 4 rev/min with 1e-4 rad, ~1e-6 at 1e-5)
    _SPEED_TOL, _ANGLE_TOL = 0.005, 1e-5

    def _frozen_step(self, speed: float, angle: float, h: float):
        """FOH step of the disc frozen at (speed, angle) with modal-force inputs v:
        x1 = Phi x0 + Gs v0 + Ge v1 for v linear over the step; rebuilt (at this step's
        midpoint, given by the caller) when that moved away by more than the tolerances."""
        f = getattr(self, "_frozen", None)
        if (
            f is None
            or f["h"] != h
            or abs(f["speed"] - speed) > self._SPEED_TOL
            or (self.disc.masses and abs(f["angle"] - angle) > self._ANGLE_TOL)
        ):
            M, C, K = self.disc.structural_matrices(speed, 0.0, angle)
            Mi = np.linalg.inv(M)
            A = first_order(M, C, K)
            B = np.vstack([np.zeros((self.n, self.n)), Mi])
            Phi, G0, G1 = foh_discretisation(A, B, h)
            f = self._frozen = {
                "h": h,
                "speed": speed,
                "angle": angle,
                "M": M,
                "C": C,
                "K": K,
                "steps": (Phi, G0 - G1 / h, G1 / h),
            }
        return (*f["steps"], f)

    def _rest(self, frozen: dict, speed, acceleration, angle):
        """(M_f M^-1 F, R) at one instant: v = M_f M^-1 F u + R x is the modal force that makes
        the frozen disc (M_f, C_f, K_f) follow M q'' + C q' + K q = F u (eqs. 2.5-2.8, C.5-C.7)."""
        M, C, K = self.disc.structural_matrices(speed, acceleration, angle)
        T = frozen["M"] @ np.linalg.inv(M)
        return T @ self._F, np.hstack([frozen["K"] - T @ K, frozen["C"] - T @ C])

    def outputs(self) -> np.ndarray:
        q, qd = self.x[: self.n], self.x[self.n :]
        return np.concatenate([self.phi_n @ q, self.phi_n @ qd, self.phi_t @ q, self.phi_t @ qd])

    def probe_shapes(self, radius, angle) -> np.ndarray:
        """Out-of-plane shapes at probe points (k, n_modes), radial profiles by spline."""
        r = self.disc._check_points(radius, "disc.probe_radius")
        W = self._probe_spline(r)  # (k, modes): radial profiles W_j(r)
        return W * self.disc._angular(np.broadcast_to(np.atleast_1d(angle), r.shape))[0].T

    def probe(self, radius: np.ndarray, angle: np.ndarray):
        """(displacement, velocity) out of plane at stationary points (r, theta)."""
        phi = self.probe_shapes(radius, angle)
        return phi @ self.x[: self.n], phi @ self.x[self.n :]


class PinUnit:
    """The modal pin with forces at the contact points (pin frame x, y) and the load N."""

    # valid range of each input: linear in the forces; the static load as the drive states it
    INPUT_RANGES = {"f_x": FINITE, "f_y": FINITE, "static_load": LOAD_RANGE}

    def __init__(self, pin: Pin, contact_points: np.ndarray, inclination_rad: float):
        self.pin = pin
        sh = pin.point_shapes(contact_points)
        self.phi_x, self.phi_y = sh[:, :, 0], sh[:, :, 1]
        self.phi_load = pin.point_shapes(pin.load_point)[0, :, 0]
        self.n = pin.n_modes
        self.nc = self.phi_x.shape[0]
        a = inclination_rad
        c = self.nc // 2
        self.vp_row = self.phi_x[c] * np.sin(a) + self.phi_y[c] * np.cos(a)
        M, C, K = pin.structural_matrices()
        F = np.hstack([self.phi_x.T, self.phi_y.T, self.phi_load[:, None]])
        self.unit = LinearModalUnit(*first_order(M, C, K, F), name="pin")

    @property
    def x(self) -> np.ndarray:
        return self.unit.x

    @x.setter
    def x(self, value) -> None:
        self.unit.x = np.asarray(value, float)

    def state_space(self):
        return self.unit.A, self.unit.B

    def output_matrix(self) -> np.ndarray:
        z = np.zeros_like(self.phi_x)
        return np.block([[self.phi_x, z], [z, self.phi_x], [self.phi_y, z], [z, self.phi_y]])

    def set_equilibrium(self, u: np.ndarray) -> None:
        self.unit.x = self.unit.equilibrium(np.asarray(u, float))

    def step(self, h: float, u0, du) -> None:
        self.unit.advance(h, np.asarray(u0, float), np.asarray(du, float))

    def outputs(self) -> np.ndarray:
        q, qd = self.x[: self.n], self.x[self.n :]
        return np.concatenate([self.phi_x @ q, self.phi_x @ qd, self.phi_y @ q, self.phi_y @ qd])

    def tip_motion(self) -> tuple[float, float]:
        """Pin tip (displacement, velocity) in the sliding direction at the contact centre."""
        return float(self.vp_row @ self.x[: self.n]), float(self.vp_row @ self.x[self.n :])


class FrictionInterfaceUnit:
    """Nodal contact forces from nodal motions (no state).

    Per node: delta = w + u_x cos a - u_y sin a, slip = v - (u_x sin a + u_y cos a),
    P = k delta + c delta', T = kt slip + ct slip', F = mu(V) P with
    V = (Omega r + slip') / V0, V0 = max(|Omega| r, min_reference_speed); forces on the
    disc f_n = -P, f_t = -(F + T); on the pin f_x = -P cos a + (F + T) sin a,
    f_y = P sin a + (F + T) cos a (eqs. 4.12-4.17).
    """

    # valid range of each input: any finite nodal motion (the springs and the friction law are
    # defined for all), the speed as the drive states it
    INPUT_RANGES = {
        **{f"disc.{k}": FINITE for k in ("w", "dw", "v", "dv")},
        **{f"pin.{k}": FINITE for k in ("u_x", "du_x", "u_y", "du_y")},
        "speed": SPEED_RANGE,
    }

    def __init__(self, contact: ContactLine, face_length: float):
        self.contact = contact
        self.nc = contact.nodes
        self.radii = contact.radius + contact.node_offsets(face_length)
        self.force_law = ContactNodes.on_face(contact, face_length, self.radii)
        self.kn, self.cn, self.kt, self.ct = (
            self.force_law.kn,
            self.force_law.cn,
            self.force_law.kt,
            self.force_law.ct,
        )
        # compression and slip per unit nodal displacement [w, v, u_x, u_y]
        self.Wb, self.Vb = interface_kinematics(contact.alpha, self.nc)

    def evaluate(self, motions: np.ndarray, speed: float) -> dict:
        """Forces and diagnostics for motions [w, w', v, v', u_x, u_x', u_y, u_y'] (8 nc)."""
        nc = self.nc
        m = np.asarray(motions, float).reshape(4, 2, nc)
        u, du = m[:, 0].ravel(), m[:, 1].ravel()  # displacements [w, v, u_x, u_y] and their rates
        delta, ddelta = self.Wb @ u, self.Wb @ du
        P, T, mu, vrel, v0 = self.force_law.forces(speed, delta, ddelta, self.Vb @ u, self.Vb @ du)
        F = mu * P
        tang = F + T
        c = nc // 2
        return {
            "forces": -(self.Wb.T @ P) - self.Vb.T @ tang,  # on [w, v, u_x, u_y]: f_n, f_t, f_x, f_y
            "mu": mu,
            "friction_damping": self.force_law.friction_damping(P, vrel, v0),
            "normal_force_nodes": P,
            "normal_force": float(P.sum()),
            "friction_force": float(F.sum()),
            "friction_coefficient": float(mu[c]),
            "relative_velocity": float(vrel[c]),
            "disc_surface_speed": float(speed * self.radii[c]),
            # of the spring-damper law (negative: tension, or a node out of contact), as CHANNELS
            "min_node_normal_force": float(np.min(self.kn * delta + self.cn * ddelta)),
            "nodes_in_contact": float(np.count_nonzero(self.force_law.in_contact(delta, ddelta))),
        }

    def jacobian(self, mu: np.ndarray, friction_damping: np.ndarray, motions=None) -> np.ndarray:
        """d forces / d motions (4 nc x 8 nc) at the tangent (mu, P dmu/dV / V0) per node:
        minus the contact stiffness and damping of :func:`~.contact.contact_matrices` in the
        nodal displacements, interleaved as the motions are. With ``motions``: the normal law's
        own slope there (unilateral contact: nodes out of contact carry nothing, damping onset)."""
        nc = self.nc
        kn, cn, kt, ct = self.kn, self.cn, self.kt, self.ct
        if motions is not None:
            m = np.asarray(motions, float).reshape(4, 2, nc)
            delta, ddelta = self.Wb @ m[:, 0].ravel(), self.Wb @ m[:, 1].ravel()
            kn, cn = self.force_law.normal_tangent(delta, ddelta)
            on = self.force_law.in_contact(delta, ddelta)
            kt, ct = on * kt, on * ct
        C, K = contact_matrices(self.Wb, self.Vb, kn, cn, kt, ct, mu, friction_damping)
        J = np.empty((4 * nc, 4, 2, nc))
        J[:, :, 0, :] = -K.reshape(4 * nc, 4, nc)
        J[:, :, 1, :] = -C.reshape(4 * nc, 4, nc)
        return J.reshape(4 * nc, 8 * nc)


class DriveUnit:
    """Prescribed drive (ConstantSpeed or SpeedProfile) and the static load N [N]."""

    def __init__(self, drive, static_load: float):
        self.drive = drive
        self.static_load = check_nonnegative("load.static_load", static_load, "N")

    def outputs(self, t: float) -> tuple[float, float, float]:
        """(Omega [rad/s], dOmega/dt [rad/s^2], angle [rad]) at time t."""
        return self.drive.speed(t), self.drive.acceleration(t), self.drive.angle(t)


class LDVUnit:
    """Scanning vibrometer: beam position at time t; measured = surface velocity + noise."""

    INPUT_RANGES = {"surface_velocity": FINITE}  # valid range of the input: any finite velocity [m/s]

    def __init__(self, config, noise_std: float = 0.0, seed: int = 0):
        if not isinstance(config, (PointMeasurement, CircularScan, LineScan)):
            raise ParameterError("ldv.scan", type(config).__name__, "must be a point, circular or line scan")
        self.config = config
        self.noise_std = check_nonnegative("ldv.noise_std", noise_std, "m/s")
        self._rng = np.random.default_rng(int(seed))

    def beam(self, t: float) -> tuple[float, float]:
        r, th = self.config.beam_position(np.array([t]))
        return float(r[0]), float(th[0])

    def measure(self, surface_velocity: float) -> float:
        if self.noise_std == 0.0:
            return float(surface_velocity)
        return float(surface_velocity + self._rng.normal(0.0, self.noise_std))

    def rng_state(self) -> dict:
        return self._rng.bit_generator.state

    def set_rng_state(self, state: dict) -> None:
        self._rng.bit_generator.state = state
