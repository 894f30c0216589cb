"""A disc brake: the modal disc + pads (modal bodies on the two disc faces) + area contact.

Interface (the quantities :class:`~brakesqueal.assembly.pin_on_disc.PinOnDisc` gives the
exponential kernel and the CEA, with the same names and sign conventions, so the pin-on-disc model is the
special case of one one-row pad, :meth:`~brakesqueal.components.pad.Pad.from_pin`):

Coordinates q = [q_d, q_pad1, q_pad2, ... (, q_caliper)] (disc modes, then each pad's modes, then
an optional caliper's, :mod:`brakesqueal.components.caliper`, tied to the pads' actuation points
by link springs ``links``; ``offsets[b]`` is the first index of body b, body 0 the disc, ``nd``
the disc's count, ``n`` the total).
Equation of motion (eq. 5.3 with more bodies):
    M(t) q'' + C(t) q' + K(t) q = -Wn^T P - Vt^T (mu P + T) + F(t) ``load_vector``,
with the disc blocks of :class:`~brakesqueal.components.disc.Disc` (rotation, mistuning masses)
and each pad's (I, diag(2 zeta omega), diag(omega^2)).

Contact nodes: all pads' friction-face nodes, pad after pad (``node_pad[h]`` = pad index,
``node_face[h]`` = +1 outboard z = +h/2, -1 inboard z = -h/2), at disc radius ``radii[h]``,
angle ``angles[h]`` and area share ``areas[h]``. Rows per unit q (nodes x n):
    compression delta_h = face (w_d - u_z,pad)      Wn = [face Phi_d^n, -face U_z]
    slip        s_h = u_theta,d(face) - u_theta,pad Vt = [face Phi_d^t, -U_theta]
Phi_d^t is the disc's surface theta-motion at z = +h/2 (Kirchhoff thickness rotation,
u_theta = -z (1/r) dw/dtheta; ``disc_tangential_coupling=False``: zero); the inboard face sees
its opposite. The normals of the two faces are opposite, the friction direction (the disc's
sliding direction +theta, V_rel = Omega r + s') is the same. For face = +1 these are the
pin-on-disc rows (Wn = [Phi_d^n, w_p], Vt = [Phi_d^t, -v_p], w_p = -u_z, v_p = u_theta).

Per-node force law: ``force_law`` (a :class:`~brakesqueal.components.contact.ContactNodes` with
per-area coefficients x area, eqs. 4.7-4.8, 5.4; ``kn, cn, kt, ct`` its arrays, ``contact`` the
:class:`~brakesqueal.components.pad_contact.AreaContact` with the friction law, ``unilateral``,
``damping_onset``, ``min_reference_speed``); ``reference_speed(t)`` V0 per node. Every node
carries the law; the linear model uses the static active set ``active`` (nodes in tension at
the static state leave the contact; ``linear_coefficients()`` are kn, cn, kt, ct x active).
With a pressure slope kn is the tangent (k_hat_n + slope p0) A at the static pressure while the
static solve's law is P0 = k_hat_n A delta0: the nonlinear law is the tangent law about the
static state, P = max(0, P0 + kn (delta - delta0)) = max(0, kn (delta - delta_off)) with the
per-node ``normal_offset`` delta_off = delta0 (kn - k_hat_n A) / kn (None without a slope), so
that q0 is its equilibrium and the linear model its linearisation.

Static preload (piston force F = ``static_load`` [N], the same clamp on both pads of a floating
caliper): the static state ``q0`` solves
    (K_s - S + K_c(active, mu_s)) q0 = F Phi_F,
K_s the structural stiffness, S the pads' normal support springs (they carry no static load:
the clamp goes through the contact), K_c the contact tangent over the active set at
mu_s = mu(V = 1) with K_s at the drive speed (``static_friction``: the sliding equilibrium, as
PinOnDisc.sliding_initial_state; mu(V = -1) for a disc turning backwards, Omega(0) < 0), or at
mu_s = 0 with the disc at rest (as PinOnDisc.static_equilibrium), found by iteration
(drop nodes in tension, re-admit compressed ones, until the set repeats;
:mod:`brakesqueal.assembly.disc_brake_static`). Node pressures
``pressure0`` = P0 / A. The dynamic load is F(t) ``load_vector`` with ``load_vector`` = Phi_F +
S q0 / F (the support springs unstretched at q0); ``phi_load`` is its stator part (n - nd,
the pin-on-disc's field), ``f_load`` = F ``load_vector``.

For a nodal assembly (the nonlinear stepping): ``phi_dn``, ``phi_dt`` (nodes x nd, unsigned disc
shapes at the nodes' (r, theta), z = +h/2), ``centre`` (the first pad's node nearest its centroid),
:meth:`static_equilibrium` (q0), :meth:`sliding_initial_state`, :meth:`stator_bodies` (per pad: C, K,
normal / tangential node rows, load per 1 N, node arrays), :meth:`rhs` (a reference right-hand side).

Linear model (eq. 4.18 generalised): :meth:`linear_matrices` (M, C + C_c, K + K_c) at constant mu
and speed; :meth:`linear_contact_arrays` for analysis code (M, C, K, Wn, Vt, coefficients, nd,
labels, radii: the fields of :class:`~brakesqueal.analysis.energy.LinearContactModel`).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy import linalg

from .._linalg import first_order
from ..components.caliper import Caliper
from ..components.contact import contact_matrices
from ..components.disc import Disc
from ..components.drive import STATIC_LOAD, ConstantSpeed
from ..components.pad import Pad
from ..components.pad_contact import AreaContact, area_nodes
from ..errors import ParameterError, check_nonnegative
from .disc_brake_static import clamped_active_set, normal_offset, static_active_set

__all__ = ["DiscBrake"]


class DiscBrake:
    """Assembled disc brake (module docstring for the interface)."""

    def __init__(
        self,
        disc: Disc,
        pads,
        contact: AreaContact | None = None,
        static_load: float = STATIC_LOAD,
        drive=None,
        disc_tangential_coupling: bool = True,
        static_friction: bool = True,
        caliper: Caliper | None = None,
        links=(),
    ):
        self.disc, self.pads = disc, tuple(pads)
        self.caliper, self.links = caliper, tuple(links)
        self.contact = contact if contact is not None else AreaContact()
        if not self.pads or not all(isinstance(p, Pad) for p in self.pads):
            raise ParameterError("disc_brake.pads", len(self.pads), "needs one or more Pad bodies")
        self.static_load = check_nonnegative("load.static_load", static_load, "N")
        self.drive = drive if drive is not None else ConstantSpeed()
        self.disc_tangential_coupling = bool(disc_tangential_coupling)
        self.static_friction = bool(static_friction)
        self.nd = disc.n_modes
        sizes = [self.nd] + [p.n_modes for p in self.pads] + ([caliper.n_modes] if caliper is not None else [])
        self.offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        self.n = int(self.offsets[-1])
        self.np_ = self.n - self.nd
        self.node_pad = np.concatenate([np.full(p.n_nodes, k) for k, p in enumerate(self.pads)])
        self.node_face = np.concatenate([np.full(p.n_nodes, p.face) for p in self.pads]).astype(float)
        self.radii = np.concatenate([p.node_radius for p in self.pads])
        self.angles = np.concatenate([p.node_angle for p in self.pads])
        self.areas = np.concatenate([p.node_area for p in self.pads])
        self.phi_dn = disc.normal_shapes(self.radii, self.angles)
        self.phi_dt = (
            disc.tangential_shapes(self.radii, self.angles)
            if self.disc_tangential_coupling
            else np.zeros_like(self.phi_dn)
        )
        self.Wn, self.Vt = self._rows()
        self._link_K, self._link_F = self._links()
        self.centre = self._centre_node()
        self._tuned = len(disc.masses) == 0
        self._solve_static()

    def with_changes(
        self,
        *,
        static_load: float | None = None,
        contact: AreaContact | None = None,
        drive=None,
        disc: Disc | None = None,
    ) -> "DiscBrake":
        """The same brake with another clamp force [N], contact, drive or disc (the static state
        solved again)."""
        return DiscBrake(
            self.disc if disc is None else disc,
            self.pads,
            self.contact if contact is None else contact,
            self.static_load if static_load is None else static_load,
            self.drive if drive is None else drive,
            self.disc_tangential_coupling,
            self.static_friction,
            self.caliper,
            self.links,
        )

    def _links(self):
        """(K_link (n x n), clamp reaction on the caliper per 1 N (n,)) of the caliper links
        (:mod:`brakesqueal.components.caliper`); zeros without a caliper."""
        K, F = np.zeros((self.n, self.n)), np.zeros(self.n)
        if self.caliper is None:
            if self.links:
                raise ParameterError("disc_brake.links", len(self.links), "need a caliper")
            return K, F
        cal = slice(int(self.offsets[-2]), int(self.offsets[-1]))
        for link in self.links:
            if not 0 <= link.pad < len(self.pads):
                raise ParameterError("disc_brake.links.pad", link.pad, f"must index one of {len(self.pads)} pads")
            p = self.pads[link.pad]
            if link.shapes.shape != (p.link_weights.size, self.caliper.n_modes):
                raise ParameterError(
                    "disc_brake.links.shapes",
                    link.shapes.shape,
                    f"must be ({p.link_weights.size}, {self.caliper.n_modes}): the caliper at the "
                    f"pad's actuation points",
                )
            B = np.zeros((p.link_weights.size, self.n))
            B[:, self.offsets[link.pad + 1] : self.offsets[link.pad + 2]] = p.link_shapes
            B[:, cal] = -link.shapes
            K += B.T @ ((link.stiffness * p.link_weights)[:, None] * B)
            F[cal] -= link.shapes.T @ p.link_weights
        return K, F

    # kinematics --------------------------------------------------------------------------
    def _rows(self):
        """(Wn, Vt) per unit q (module docstring)."""
        f = self.node_face[:, None]
        phi_dn, phi_dt = self.phi_dn, self.phi_dt
        Wn = np.zeros((self.radii.size, self.n))
        Vt = np.zeros_like(Wn)
        Wn[:, : self.nd], Vt[:, : self.nd] = f * phi_dn, f * phi_dt
        for k, p in enumerate(self.pads):
            rows = self.node_pad == k
            cols = slice(self.offsets[k + 1], self.offsets[k + 2])
            Wn[rows, cols] = -p.face * p.face_shapes[:, :, 2]
            Vt[rows, cols] = -p.face_shapes[:, :, 1]
        return Wn, Vt

    def _centre_node(self) -> int:
        """The first pad's node nearest its area centroid (the pin's middle node for a pin)."""
        rows = np.flatnonzero(self.node_pad == 0)
        x, y = self.radii[rows] * np.cos(self.angles[rows]), self.radii[rows] * np.sin(self.angles[rows])
        a = self.areas[rows]
        cx, cy = (a @ x) / a.sum(), (a @ y) / a.sum()
        return int(rows[np.argmin(np.hypot(x - cx, y - cy) + 1e-12 * np.arange(rows.size))])

    @property
    def n_nodes(self) -> int:
        return int(self.radii.size)

    def coordinate_labels(self) -> list[str]:
        """'disc (n,m)k', '<pad name> <mode>' (and '<caliper name> <mode>') for q."""
        out = [f"disc {lab}" for lab in self.disc.labels]
        for p in self.pads:
            out += [f"{p.name} {lab}" for lab in p.labels]
        if self.caliper is not None:
            out += [f"{self.caliper.name} {lab}" for lab in self.caliper.labels]
        return out

    def body_slices(self) -> dict:
        """{'disc': slice, pad name: slice, ... (, caliper name: slice)} of q."""
        names = ["disc"] + [p.name for p in self.pads] + ([self.caliper.name] if self.caliper is not None else [])
        return {nm: slice(int(a), int(b)) for nm, a, b in zip(names, self.offsets[:-1], self.offsets[1:])}

    # structure ---------------------------------------------------------------------------
    def structural_matrices(self, t: float = 0.0, speed: float | None = None):
        """(M, C, K) of disc and pads without the contact, at time t (drive) or ``speed`` [rad/s]."""
        if speed is None:
            om, dom, ang = self.drive.speed(t), self.drive.acceleration(t), self.drive.angle(t)
        else:
            om, dom, ang = speed, 0.0, 0.0
        blocks = [self.disc.structural_matrices(om, dom, ang)] + [p.structural_matrices() for p in self.pads]
        if self.caliper is not None:
            blocks.append(self.caliper.structural_matrices())
        M, C, K = (linalg.block_diag(*(b[i] for b in blocks)) for i in range(3))
        return M, C, K + self._link_K

    def support_stiffness(self) -> np.ndarray:
        """S (n x n): the pads' normal support springs and the caliper links (zero on the disc block)."""
        extra = [np.zeros((self.caliper.n_modes,) * 2)] if self.caliper is not None else []
        return (
            linalg.block_diag(np.zeros((self.nd, self.nd)), *(p.support_stiffness for p in self.pads), *extra)
            + self._link_K
        )

    def actuation_vector(self) -> np.ndarray:
        """Phi_F (n,): generalised force of 1 N clamp on every pad (and its reaction on the caliper)."""
        extra = [np.zeros(self.caliper.n_modes)] if self.caliper is not None else []
        return np.concatenate([np.zeros(self.nd)] + [p.load_shape for p in self.pads] + extra) + self._link_F

    # static state ------------------------------------------------------------------------
    def _solve_static(self) -> None:
        law = self.contact.friction
        speed = self.drive.speed(0.0) if self.static_friction else 0.0
        # V = V_rel / V0 = sign(Omega) at the sliding equilibrium (forward at rest)
        self.static_mu = float(law.mu(np.array(-1.0 if speed < 0 else 1.0))) if self.static_friction else 0.0
        _, _, K = self.structural_matrices(speed=speed)
        K = K - self.support_stiffness()
        nodes = area_nodes(self.contact, self.radii, self.areas)
        F = self.static_load if self.static_load > 0 else 1.0
        f = F * self.actuation_vector()
        active, q0 = static_active_set(K, self.Wn, self.Vt, nodes, f, self.static_mu, self.contact.unilateral)
        P0 = active * nodes.kn * (self.Wn @ q0)
        scale = self.static_load / F
        self.active, self.q0 = active, scale * q0
        self.normal_force0 = scale * P0
        self.pressure0 = self.normal_force0 / self.areas
        law_ = area_nodes(self.contact, self.radii, self.areas, self.pressure0)
        self.normal_offset = normal_offset(self.active, nodes.kn, law_.kn, self.Wn @ self.q0)
        self.force_law = dataclasses.replace(law_, offset=self.normal_offset)
        self.kn, self.cn, self.kt, self.ct = law_.kn, law_.cn, law_.kt, law_.ct
        self.load_vector = self.actuation_vector() + self.support_stiffness() @ q0 / F
        self.phi_load = self.load_vector[self.nd :]
        self.f_load = self.static_load * self.load_vector

    # linear model ------------------------------------------------------------------------
    def linear_coefficients(self):
        """(kn, cn, kt, ct) of the active set (zero at nodes out of contact at the static state)."""
        a = self.active
        return self.kn * a, self.cn * a, self.kt * a, self.ct * a

    def friction_slope_damping(self, speed: float | None = None) -> np.ndarray:
        """P0 dmu/dV / V0 per node at V = 1 (the friction law's slope term of the linearisation)."""
        om = self.drive.speed(0.0) if speed is None else speed
        return self.force_law.friction_damping(
            self.normal_force0, self.force_law.reference_speed(om), self.force_law.reference_speed(om)
        )

    def linear_matrices(self, mu: float, speed: float = 0.0, with_friction_slope: bool = False):
        """(M, C, K) of the coupled linear model at constant mu: eq. (4.18) with more bodies
        (speed = 0) or with the disc's rotation terms at ``speed`` [rad/s]; ``with_friction_slope``
        adds P0 dmu/dV / V0 to the tangential damping."""
        M, C, K = self.structural_matrices(speed=speed)
        kn, cn, kt, ct = self.linear_coefficients()
        fd = self.friction_slope_damping(speed) * self.active if with_friction_slope else None
        Cc, Kc = contact_matrices(self.Wn, self.Vt, kn, cn, kt, ct, mu, fd)
        return M, C + Cc, K + Kc

    def eigenvalues(self, mu: float, speed: float = 0.0):
        """Eigenvalues and right eigenvectors (states [q, q']) of the linear model, by Im."""
        lam, vec = linalg.eig(first_order(*self.linear_matrices(mu, speed)))
        order = np.argsort(lam.imag, kind="stable")
        return lam[order], vec[:, order]

    def linear_contact_arrays(self, speed: float = 0.0) -> dict:
        """Fields of :class:`~brakesqueal.analysis.energy.LinearContactModel` (active set)."""
        M, C, K = self.structural_matrices(speed=speed)
        kn, cn, kt, ct = self.linear_coefficients()
        return dict(
            M=M,
            C=C,
            K=K,
            Wn=self.Wn,
            Vt=self.Vt,
            kn=kn,
            cn=cn,
            kt=kt,
            ct=ct,
            nd=self.nd,
            labels=tuple(self.coordinate_labels()),
            radii=np.asarray(self.radii),
        )

    # nonlinear model (reference right-hand side) -----------------------------------------
    def static_equilibrium(self) -> np.ndarray:
        """q0 of the static clamp (module docstring; with friction mu(V = 1) if ``static_friction``)."""
        return self.q0.copy()

    def clamped_state(self, load: float) -> np.ndarray:
        """q of the nonlinear model's static equilibrium under a clamp ``load`` [N] (the static
        friction and speed of q0): (K + K_c(active)) q = load ``load_vector`` + (Wn + mu_s Vt)^T
        diag(k_n active) delta_off over the nodes the law compresses (delta > delta_off), iterated as
        the static solve. q0 at the static load, (load / F) q0 without a pressure slope."""
        F = self.static_load
        if self.normal_offset is None or load == F:
            return self.q0 * (load / F if F != 0.0 else 1.0)
        _, _, K = self.structural_matrices(speed=self.drive.speed(0.0) if self.static_friction else 0.0)
        return clamped_active_set(
            K,
            self.Wn,
            self.Vt,
            self.force_law,
            self.active,
            self.normal_offset,
            self.load_vector,
            load,
            self.static_mu,
            self.contact.unilateral,
        )

    def sliding_initial_state(self, perturbation: float = 1e-6) -> np.ndarray:
        """[q0, q0'] with a stator velocity ``perturbation`` [m/s] in the sliding direction at the
        centre node (as :meth:`PinOnDisc.sliding_initial_state`)."""
        qd0 = np.zeros(self.n)
        row = -self.Vt[self.centre, self.nd :]
        if row @ row > 0:
            qd0[self.nd :] = perturbation * row / (row @ row)
        return np.concatenate([self.q0, qd0])

    def stator_bodies(self) -> list[dict]:
        """Per pad, the data of a stator body for a nodal assembly: name, C, K (support springs
        included), ``normal`` (k, m) displacement toward the disc per unit q (-face u_z),
        ``tangential`` (k, m) in +theta, ``load`` (m,) modal force per 1 N clamp (the support
        springs' share S q0 / F included), and the node arrays radius, angle, face, area, kn, cn,
        kt, ct, active, offset (``normal_offset``, zeros without one)."""
        offset = np.zeros(self.n_nodes) if self.normal_offset is None else self.normal_offset
        out = []
        for k, p in enumerate(self.pads):
            rows = self.node_pad == k
            sl = slice(self.offsets[k + 1], self.offsets[k + 2])
            _, C, K = p.structural_matrices()
            out.append(
                {
                    "name": p.name,
                    "C": C,
                    "K": K,
                    "normal": -p.face * p.face_shapes[:, :, 2],
                    "tangential": p.face_shapes[:, :, 1].copy(),
                    "load": self.load_vector[sl].copy(),
                    "radius": self.radii[rows],
                    "angle": self.angles[rows],
                    "face": self.node_face[rows],
                    "area": self.areas[rows],
                    "kn": self.kn[rows],
                    "cn": self.cn[rows],
                    "kt": self.kt[rows],
                    "ct": self.ct[rows],
                    "active": self.active[rows],
                    "offset": offset[rows],
                }
            )
        return out

    def reference_speed(self, t: float) -> np.ndarray:
        """V0 per node [m/s]: max(|Omega(t)| r_h, min_reference_speed)."""
        return self.force_law.reference_speed(self.drive.speed(t))

    def rhs(self, t: float, x: np.ndarray, load: float | None = None) -> np.ndarray:
        """State derivative of x = [q, q'] (eq. 5.3 with the pads), clamp ``load`` [N] (default the static one)."""
        n = self.n
        q, qd = x[:n], x[n:]
        M, C, K = self.structural_matrices(t)
        P, T, mu, _, _ = self.force_law.forces(
            self.drive.speed(t), self.Wn @ q, self.Wn @ qd, self.Vt @ q, self.Vt @ qd
        )
        F = self.static_load if load is None else load
        force = F * self.load_vector - C @ qd - K @ q - self.Wn.T @ P - self.Vt.T @ (mu * P + T)
        return np.concatenate([qd, np.linalg.solve(M, force)])

    def describe(self) -> dict:
        """Derived quantities for reports."""
        return {
            "disc_modes": self.nd,
            "pad_modes": [p.n_modes for p in self.pads],
            "contact_nodes": self.n_nodes,
            "active_nodes": int(self.active.sum()),
            "pad_areas_m2": [p.area for p in self.pads],
            "clamp_force_N": self.static_load,
            "static_friction_coefficient": self.static_mu,
            "mean_pressure_Pa": float(self.normal_force0.sum() / self.areas[self.active].sum()),
            "peak_pressure_Pa": float(self.pressure0.max()),
            "disc_tangential_coupling": self.disc_tangential_coupling,
        }
