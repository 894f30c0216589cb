"""A disc and any number of modal stator bodies (pin, pads, caliper) coupled at contact nodes.

The equations of motion are those of the pin-on-disc (eq. 5.3): M q'' + C q' + K q =
-Wn^T P - Vt^T (mu P + T) + N phi_load with q = [q_d, q_1, q_2, ...] (disc modes, then the
modes of each stator body), the nodal forces of eqs. (4.7)-(4.8) and (5.4) per node, and the
kinematics (eq. 4.10) written per node h of body b at radius r_h, angle theta_h (space-fixed,
from the reference angle of the mistuning masses) on the disc face f_h = +1 (the face the
disc's positive out-of-plane displacement w points to) or -1:

    delta_h = f_h phi_d^n(r_h, theta_h) q_d + n_{b,h} q_b                  (compression)
    s_h     = f_h phi_d^t(r_h, theta_h) q_d - t_{b,h} q_b                  (slip, disc - body)

where n_{b,h} is the body's displacement toward the disc and t_{b,h} its displacement in
the sliding direction of the disc surface (circumferential, +theta) per unit q_b, and
phi_d^t is the disc's in-plane surface motion of the plate rotation on the +1 face (odd in
the thickness coordinate, hence f_h). A pin on the +1 face at theta = 0 is the thesis rig
(:meth:`NodalBrake.from_pin_on_disc` gives the same Wn, Vt, loads and matrices). Bodies are
independent of each other (block-diagonal structure); a caliper or anchor that couples the
pads is a further modal body whose coupling is in its own C, K through shared coordinates,
or springs stated in the pads' K.

:class:`NodalBrake` offers the interface of :class:`.pin_on_disc.PinOnDisc` (the
exponential stepper, the monolithic solver and the brake unit take either).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import linalg

from ..components.contact import ContactNodes
from ..components.disc import Disc
from ..components.drive import ConstantSpeed
from ..errors import ParameterError, check_nonnegative
from .pin_on_disc import PinOnDisc

__all__ = ["StatorBody", "NodeSet", "NodalBrake"]


def _array(name: str, a, shape: tuple) -> np.ndarray:
    a = np.asarray(a, float)
    if a.shape != shape or not np.all(np.isfinite(a)):
        raise ParameterError(name, a.shape, f"must be finite numbers of shape {shape}")
    return a


@dataclass(frozen=True, eq=False)
class StatorBody:
    """A modal stator body with mass-normalised modes (M = I): damping C and stiffness K of the
    body alone (m x m; springs that hold it included), its contact nodes' displacement toward
    the disc ``normal`` and in the sliding direction ``tangential`` per unit modal coordinate
    (k x m), and the modal force per unit brake load N, ``load`` (m,)."""

    name: str
    C: np.ndarray
    K: np.ndarray
    normal: np.ndarray
    tangential: np.ndarray
    load: np.ndarray

    def __post_init__(self):
        m = np.shape(self.K)[0] if np.ndim(self.K) == 2 else -1
        k = np.shape(self.normal)[0] if np.ndim(self.normal) == 2 else -1
        if m < 1 or k < 1:
            raise ParameterError(f"{self.name}.modes", np.shape(self.K), "K (m x m) and normal (k x m) needed")
        for key, shape in (("C", (m, m)), ("K", (m, m)), ("normal", (k, m)), ("tangential", (k, m)), ("load", (m,))):
            object.__setattr__(self, key, _array(f"{self.name}.{key}", getattr(self, key), shape))

    @property
    def n_modes(self) -> int:
        return int(self.K.shape[0])

    @property
    def n_nodes(self) -> int:
        return int(self.normal.shape[0])


@dataclass(frozen=True, eq=False)
class NodeSet:
    """Positions and coefficients of a body's contact nodes (arrays of length k): radius [m],
    angle theta [rad], disc face (+1 / -1), and per node k_n, c_n, k_t, c_t (the per-area or
    per-length value times the node's share) [N/m, N s/m]; ``offset`` (optional, [m]) the
    compression at which the normal spring is unloaded (``DiscBrake.normal_offset``)."""

    radius: np.ndarray
    angle: np.ndarray
    face: np.ndarray
    kn: np.ndarray
    cn: np.ndarray
    kt: np.ndarray
    ct: np.ndarray = field(default=None)
    offset: np.ndarray = field(default=None)

    def __post_init__(self):
        k = int(np.size(self.radius))
        for key in ("ct", "offset"):
            if getattr(self, key) is None:
                object.__setattr__(self, key, np.zeros(k))
        for key in ("radius", "angle", "face", "kn", "cn", "kt", "ct", "offset"):
            object.__setattr__(self, key, _array(f"nodes.{key}", np.broadcast_to(getattr(self, key), (k,)), (k,)))
        if not np.all(np.isin(self.face, (-1.0, 1.0))):
            raise ParameterError("nodes.face", self.face.tolist(), "must be +1 or -1 per node")
        for key in ("kn", "cn", "kt", "ct"):
            if np.any(getattr(self, key) < 0):
                raise ParameterError(f"nodes.{key}", float(getattr(self, key).min()), "must be >= 0")


class NodalBrake(PinOnDisc):
    """Disc + stator bodies + contact nodes (module docstring). ``law`` carries the contact
    law's settings (``friction``, ``unilateral``, ``min_reference_speed``, ``damping_onset``; a
    :class:`~brakesqueal.components.contact.ContactLine` serves). ``centre``: index of the node
    whose disc velocity is the vibration output (default: the middle node of the first body)."""

    def __init__(
        self,
        disc: Disc,
        bodies,
        node_sets,
        law,
        static_load: float,
        drive=None,
        disc_tangential_coupling: bool = False,
        centre: int | None = None,
    ):
        bodies, node_sets = tuple(bodies), tuple(node_sets)
        if not bodies or len(bodies) != len(node_sets):
            raise ParameterError("bodies", len(bodies), f"one NodeSet per body needed ({len(node_sets)} given)")
        for b, ns in zip(bodies, node_sets):
            if ns.radius.size != b.n_nodes:
                raise ParameterError(f"{b.name}.nodes", ns.radius.size, f"must be {b.n_nodes} (rows of normal)")
        self.disc, self.bodies, self.node_sets, self.contact = disc, bodies, node_sets, law
        self.static_load = check_nonnegative("load.static_load", static_load, "N")
        self.drive = drive if drive is not None else ConstantSpeed()
        self.disc_tangential_coupling = bool(disc_tangential_coupling)
        self.nd = disc.n_modes
        self.np_ = sum(b.n_modes for b in bodies)
        self.n = self.nd + self.np_
        cat = lambda key: np.concatenate([getattr(ns, key) for ns in node_sets])  # noqa: E731
        self.radii, self.angles, self.faces = cat("radius"), cat("angle"), cat("face")
        offset = cat("offset")
        self.force_law = ContactNodes(
            law, self.radii, cat("kn"), cat("cn"), cat("kt"), cat("ct"), offset if np.any(offset) else None
        )
        self.kn, self.cn, self.kt, self.ct = self.force_law.kn, self.force_law.cn, self.force_law.kt, self.force_law.ct
        self.phi_dn = self.faces[:, None] * disc.normal_shapes(self.radii, self.angles)
        self.phi_dt = (
            self.faces[:, None] * disc.tangential_shapes(self.radii, self.angles)
            if disc_tangential_coupling
            else np.zeros_like(self.phi_dn)
        )
        self.Wn, self.Vt = self._kinematics()
        self.phi_load = np.concatenate([b.load for b in bodies])
        self.f_load = np.concatenate([np.zeros(self.nd), self.static_load * self.phi_load])
        self.centre = int(bodies[0].n_nodes // 2 if centre is None else centre)
        if not 0 <= self.centre < self.radii.size:
            raise ParameterError("centre", centre, f"must be a node index in [0, {self.radii.size})")
        self._const = None
        self._tuned = len(disc.masses) == 0

    def _kinematics(self) -> tuple[np.ndarray, np.ndarray]:
        """(Wn, Vt): nodes x [disc modes, body modes] (module docstring)."""
        nc = self.radii.size
        Wn, Vt = np.zeros((nc, self.n)), np.zeros((nc, self.n))
        Wn[:, : self.nd], Vt[:, : self.nd] = self.phi_dn, self.phi_dt
        row, col = 0, self.nd
        for b in self.bodies:
            k, m = b.n_nodes, b.n_modes
            Wn[row : row + k, col : col + m] = b.normal
            Vt[row : row + k, col : col + m] = -b.tangential
            row, col = row + k, col + m
        return Wn, Vt

    @classmethod
    def from_pin_on_disc(cls, system: PinOnDisc) -> "NodalBrake":
        """The rig as a nodal brake: the pin one body (its contact-point shapes, its load
        point), its 13 nodes on the +1 face at theta = 0 (the reduction to the rig)."""
        a = np.deg2rad(system.contact.inclination_deg)
        px, py = system.phi_px, system.phi_py
        _, Cp, Kp = system.pin.structural_matrices()
        pin = StatorBody(
            "pin", Cp, Kp, px * np.cos(a) - py * np.sin(a), px * np.sin(a) + py * np.cos(a), system.phi_load
        )
        k = system.radii.size
        nodes = NodeSet(system.radii, np.zeros(k), np.ones(k), system.kn, system.cn, system.kt, system.ct)
        return cls(
            system.disc,
            (pin,),
            (nodes,),
            system.contact,
            system.static_load,
            system.drive,
            system.disc_tangential_coupling,
            centre=system.centre,
        )

    def with_drive(self, drive) -> "NodalBrake":
        """The same brake under another drive."""
        return NodalBrake(
            self.disc,
            self.bodies,
            self.node_sets,
            self.contact,
            self.static_load,
            drive,
            self.disc_tangential_coupling,
            self.centre,
        )

    # structural part ------------------------------------------------------------------
    def _bodies_matrices(self):
        m = self.np_
        return np.eye(m), linalg.block_diag(*[b.C for b in self.bodies]), linalg.block_diag(*[b.K for b in self.bodies])

    def structural_matrices(self, t: float = 0.0, speed: float | None = None):
        """(M, C, K) of the disc and the bodies without the contact, at time t (drive speed) or
        at ``speed``."""
        if speed is None:
            om, dom, ang = self.drive.speed(t), self.drive.acceleration(t), self.drive.angle(t)
        else:
            om, dom, ang = speed, 0.0, 0.0
        Md, Cd, Kd = self.disc.structural_matrices(om, dom, ang)
        Mb, Cb, Kb = self._bodies_matrices()
        return linalg.block_diag(Md, Mb), linalg.block_diag(Cd, Cb), linalg.block_diag(Kd, Kb)

    def _linear_parts(self, t):
        """(M or None for identity, C, K) at time t (:meth:`PinOnDisc._linear_parts`)."""
        if self.drive.is_constant and self._tuned:
            if self._const is None:
                _, C, K = self.structural_matrices(speed=self.drive.speed(0.0))
                self._const = (C, K)
            return (None, *self._const)
        M, C, K = self.structural_matrices(t)
        return (None if self._tuned else M), C, K

    def describe(self) -> dict:
        """Derived quantities for reports."""
        return {
            "disc_modes": self.nd,
            "body_modes": {b.name: b.n_modes for b in self.bodies},
            "contact_nodes": int(self.radii.size),
            "faces": sorted({int(f) for f in self.faces}),
            "total_normal_stiffness_N_per_m": float(self.kn.sum()),
            "disc_tangential_coupling": self.disc_tangential_coupling,
        }
