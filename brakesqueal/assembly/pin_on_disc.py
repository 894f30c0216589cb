"""The pin-on-disc system: disc + pin + line contact + static load + drive.

Coordinates q = [q_d, q_p] (disc modes, then pin modes). Equation of motion (eq. 5.3):
    M(t) q'' + C(t) q' + K(t) q = Q_contact(q, q', t) + N Phi_x(load point)
with the disc blocks of :class:`~brakesqueal.components.disc.Disc`, the pin blocks of
:class:`~brakesqueal.components.pin.Pin` and the contact force of
:mod:`brakesqueal.components.contact`. For constant mu and a non-rotating disc the
linear part is eq. (4.18); :meth:`PinOnDisc.linear_matrices` returns it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg

from .._linalg import first_order
from ..components.contact import ContactLine, ContactNodes, contact_matrices
from ..components.disc import Disc
from ..components.drive import STATIC_LOAD, ConstantSpeed
from ..components.pin import Pin
from ..errors import NumericalError, check_nonnegative

__all__ = ["PinOnDisc", "ContactState"]


@dataclass(frozen=True)
class ContactState:
    """Contact quantities at one instant, per node (arrays of length N_c)."""

    compression: np.ndarray  # delta_h [m]
    normal_force: np.ndarray  # P_h [N]
    relative_velocity: np.ndarray  # V_rel,h = Omega r_h + s_h' [m/s]
    friction_coefficient: np.ndarray  # mu_h [-]
    friction_force: np.ndarray  # mu_h P_h [N]
    tangential_force: np.ndarray  # T_h [N]


class PinOnDisc:
    """Assembled system. ``disc_tangential_coupling`` includes the disc's in-plane surface
    motion at the contact (plate rotation); eq. (5.3) of the thesis leaves it out."""

    def __init__(
        self,
        disc: Disc,
        pin: Pin,
        contact: ContactLine,
        static_load: float = STATIC_LOAD,
        drive=None,
        disc_tangential_coupling: bool = False,
    ):
        self.disc, self.pin, self.contact = disc, pin, contact
        self.static_load = check_nonnegative("load.static_load", static_load, "N")
        self.drive = drive if drive is not None else ConstantSpeed()
        self.disc_tangential_coupling = bool(disc_tangential_coupling)
        self.nd, self.np_ = disc.n_modes, pin.n_modes
        self.n = self.nd + self.np_
        face = pin.depth
        self.zeta = contact.node_offsets(face)
        self.radii = contact.node_radii(face, disc.inner_radius, disc.outer_radius)
        self.force_law = ContactNodes.on_face(contact, face, self.radii)  # the force law, eqs. 4.7-4.8, 5.4
        law = self.force_law
        self.kn, self.cn, self.kt, self.ct = law.kn, law.cn, law.kt, law.ct
        th = np.zeros_like(self.radii)
        self.phi_dn = disc.normal_shapes(self.radii, th)
        self.phi_dt = disc.tangential_shapes(self.radii, th) if disc_tangential_coupling else np.zeros_like(self.phi_dn)
        self.phi_px, self.phi_py = self.pin_contact_shapes(contact.inclination_deg, contact.location)
        self.phi_load = pin.point_shapes(pin.load_point)[0, :, 0]
        # compression and slip v_d - v_p per unit q
        self.Wn, self.Vt = self.contact_shapes(contact.inclination_deg, (self.phi_px, self.phi_py))
        self.f_load = np.concatenate([np.zeros(self.nd), self.static_load * self.phi_load])
        self.centre = contact.nodes // 2
        self._const = None
        self._tuned = len(disc.masses) == 0

    def pin_contact_shapes(self, inclination_deg: float, location: str):
        """(Phi_x, Phi_y) of the pin at the contact points (nodes x pin modes) for an
        inclination and contact location (Fig. 4.22)."""
        sh = self.pin.point_shapes(self.pin.contact_points(self.zeta, location, inclination_deg))
        return sh[:, :, 0], sh[:, :, 1]

    def contact_shapes(self, inclination_deg: float, pin_shapes):
        """(Wn, Vt) per unit q (eq. 4.10) at inclination alpha, from the pin's contact-point
        shapes ``pin_shapes`` = (Phi_x, Phi_y): w_p = Phi_x cos(alpha) - Phi_y sin(alpha),
        v_p = Phi_x sin(alpha) + Phi_y cos(alpha), Wn = [Phi_d^n, w_p], Vt = [Phi_d^t, -v_p]."""
        px, py = pin_shapes
        a = np.deg2rad(inclination_deg)
        wp = px * np.cos(a) - py * np.sin(a)
        vp = px * np.sin(a) + py * np.cos(a)
        return np.hstack([self.phi_dn, wp]), np.hstack([self.phi_dt, -vp])

    # structural part ------------------------------------------------------------------
    def structural_matrices(self, t: float = 0.0, speed: float | None = None):
        """(M, C, K) of disc and pin without the contact, at time t (drive speed) or ``speed``."""
        if speed is None:
            om, dom, ang = self.drive.speed(t), self.drive.acceleration(t), self.drive.angle(t)
        else:
            om, dom, ang = speed, 0.0, 0.0
        Md, Cd, Kd = self.disc.structural_matrices(om, dom, ang)
        Mp, Cp, Kp = self.pin.structural_matrices()
        return linalg.block_diag(Md, Mp), linalg.block_diag(Cd, Cp), linalg.block_diag(Kd, Kp)

    def linear_matrices(self, mu: float, speed: float = 0.0):
        """(M, C, K) of the coupled linear model for a constant friction coefficient mu,
        eq. (4.18) (speed = 0) or with the rotation terms of the disc (speed [rad/s])."""
        M, C, K = self.structural_matrices(speed=speed)
        Cc, Kc = contact_matrices(self.Wn, self.Vt, self.kn, self.cn, self.kt, self.ct, mu)
        return M, C + Cc, K + Kc

    def eigenvalues(self, mu: float, speed: float = 0.0):
        """Eigenvalues and right eigenvectors (states [q, q']) of the linear model."""
        lam, vec = linalg.eig(first_order(*self.linear_matrices(mu, speed)))
        order = np.argsort(lam.imag)
        return lam[order], vec[:, order]

    def static_equilibrium(self) -> np.ndarray:
        """q0 under the static load with the disc at rest (no friction: V_rel = 0)."""
        _, _, K = self.linear_matrices(0.0, speed=0.0)
        try:
            q0 = np.linalg.solve(K, self.f_load)
        except np.linalg.LinAlgError as exc:
            raise NumericalError(f"static equilibrium: singular stiffness ({exc})") from None
        return q0

    def sliding_initial_state(self, perturbation: float = 1e-6) -> np.ndarray:
        """State [q, q'] at the steady sliding equilibrium (friction mu(V = 1) acting, the
        linear model's operating point; mu(V = -1) for a disc turning backwards, Omega(0) < 0)
        plus a pin-tip velocity ``perturbation`` [m/s] in the sliding direction: the build-up
        then starts on the unstable manifold without the start-up transient of
        :meth:`static_equilibrium`."""
        mu = float(self.contact.friction.mu(np.array(-1.0 if self.drive.speed(0.0) < 0 else 1.0)))
        _, _, K = self.linear_matrices(mu, speed=self.drive.speed(0.0))
        q0 = np.linalg.solve(K, self.f_load)
        qd0 = np.zeros(self.n)
        row = -self.Vt[self.centre, self.nd :]  # pin tangential velocity per unit q_p'
        qd0[self.nd :] = perturbation * row / (row @ row)
        return np.concatenate([q0, qd0])

    def reference_speed(self, t: float) -> np.ndarray:
        """V0 per node [m/s]: max(|Omega(t)| r_h, contact.min_reference_speed)."""
        return self.force_law.reference_speed(self.drive.speed(t))

    # contact --------------------------------------------------------------------------
    def contact_state(self, t: float, q: np.ndarray, qd: np.ndarray) -> ContactState:
        """Per-node contact quantities at (t, q, q')."""
        delta = self.Wn @ q
        P, T, mu, vrel, _ = self.force_law.forces(self.drive.speed(t), delta, self.Wn @ qd, self.Vt @ q, self.Vt @ qd)
        return ContactState(delta, P, vrel, mu, mu * P, T)

    def _linear_parts(self, t):
        """(M or None for identity, C, K) at time t; the tuned, constant-speed part is
        built once and only the mistuning masses' periodic terms are added per call."""
        if self.drive.is_constant:
            if self._const is None:
                om = self.drive.speed(0.0)
                tuned = self.disc.with_masses(()) if self.disc.masses else self.disc
                Md, Cd, Kd = tuned.structural_matrices(om, 0.0, 0.0)
                Mp, Cp, Kp = self.pin.structural_matrices()
                self._const = (linalg.block_diag(Cd, Cp), linalg.block_diag(Kd, Kp))
            C, K = self._const
            if self._tuned:
                return None, C, K
            nd = self.nd
            L, P, S = self.disc.mistuning_matrices(self.drive.speed(t), 0.0, self.drive.angle(t))
            M = np.eye(self.n)
            M[:nd, :nd] += L
            C = C.copy()
            C[:nd, :nd] += P
            K = K.copy()
            K[:nd, :nd] += S
            return M, C, K
        return self.structural_matrices(t)

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        """State derivative for x = [q, q']."""
        n = self.n
        q, qd = x[:n], x[n:]
        M, C, K = self._linear_parts(t)
        P, T, mu, _, _ = self.force_law.forces(
            self.drive.speed(t), self.Wn @ q, self.Wn @ qd, self.Vt @ q, self.Vt @ qd
        )
        force = self.f_load - C @ qd - K @ q - self.Wn.T @ P - self.Vt.T @ (mu * P + T)
        acc = force if M is None else np.linalg.solve(M, force)
        return np.concatenate([qd, acc])

    def jacobian(self, t: float, x: np.ndarray) -> np.ndarray:
        """d rhs / d x, analytic (friction law derivative included)."""
        n = self.n
        q, qd = x[:n], x[n:]
        M, C, K = self._linear_parts(t)
        delta, ddelta = self.Wn @ q, self.Wn @ qd
        P, _, mu, vrel, v0 = self.force_law.forces(self.drive.speed(t), delta, ddelta, self.Vt @ q, self.Vt @ qd)
        on = self.force_law.in_contact(delta, ddelta)  # nodes out of contact carry no force
        kn, cn = self.force_law.normal_tangent(delta, ddelta)
        Cc, Kc = contact_matrices(
            self.Wn, self.Vt, kn, cn, self.kt * on, self.ct * on, mu, self.force_law.friction_damping(P, vrel, v0)
        )
        dq = -K - Kc
        dv = -C - Cc
        if M is not None:
            dq = np.linalg.solve(M, dq)
            dv = np.linalg.solve(M, dv)
        J = np.zeros((2 * n, 2 * n))
        J[:n, n:] = np.eye(n)
        J[n:, :n] = dq
        J[n:, n:] = dv
        return J

    # energy ---------------------------------------------------------------------------
    def energy(self, q: np.ndarray, qd: np.ndarray):
        """Mechanical energy of the vibration for a tuned disc at constant speed:
        1/2 q'^T q' + 1/2 q^T K_s q + contact spring energy - N u_load [J], where K_s is
        the symmetric structural stiffness (F + J for the disc). One state (n,) -> float,
        samples (k, n) -> (k,)."""
        _, _, K = self.structural_matrices(0.0)
        Ks = 0.5 * (K + K.T)
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        delta, slip = q @ self.Wn.T, q @ self.Vt.T
        e = (
            0.5 * np.sum(qd * qd, axis=-1)
            + 0.5 * np.sum((q @ Ks) * q, axis=-1)
            + 0.5 * np.sum(self.kn * delta**2, axis=-1)
            + 0.5 * np.sum(self.kt * slip**2, axis=-1)
            - q @ self.f_load
        )
        return float(e) if np.ndim(e) == 0 else e

    def power(self, t, q: np.ndarray, qd: np.ndarray):
        """(power of friction on the vibration, dissipated power) [W]: friction does
        mu P (v_p' - v_d') per node; dampers and modal damping dissipate. One state -> a pair;
        samples (k, n) at times t (k,) -> (k, 2)."""
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        if q.ndim == 2:
            if not (self.drive.is_constant and self._tuned):  # C, K change with t
                return np.array([self.power(ti, qi, qdi) for ti, qi, qdi in zip(np.broadcast_to(t, len(q)), q, qd)])
            t = 0.0
        delta, ddelta, slip, dslip = q @ self.Wn.T, qd @ self.Wn.T, q @ self.Vt.T, qd @ self.Vt.T
        P, _, mu, _, _ = self.force_law.forces(self.drive.speed(t), delta, ddelta, slip, dslip)
        p_fric = -np.sum(mu * P * dslip, axis=-1)
        _, C, K = self.structural_matrices(t)
        Csym = 0.5 * (C + C.T)
        p_diss = (
            np.sum((qd @ Csym) * qd, axis=-1)
            + np.sum(self.cn * ddelta**2, axis=-1)
            + np.sum(self.ct * dslip**2, axis=-1)
        )
        # the skew-symmetric parts of C (E) do no work; K's skew part (rotating damping) does
        p_diss = p_diss + np.sum((qd @ (0.5 * (K - K.T))) * q, axis=-1)
        if q.ndim == 1:
            return float(p_fric), float(p_diss)
        return np.stack([p_fric, p_diss], axis=-1)

    def check_state(self, t: float, x: np.ndarray) -> None:
        """Raise NumericalError on NaN / inf."""
        if not np.all(np.isfinite(x)):
            raise NumericalError(f"non-finite state at t = {t:.6g} s (the integration diverged)")

    def describe(self) -> dict:
        """Derived quantities for reports."""
        return {
            "disc_modes": self.nd,
            "pin_modes": self.np_,
            "contact_radii_m": self.radii.tolist(),
            "total_normal_stiffness_N_per_m": float(self.kn.sum()),
            "disc_tangential_coupling": self.disc_tangential_coupling,
        }
