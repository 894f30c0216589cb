"""Line contact between pin and disc: N_c spring-dashpot nodes along a disc radius.

Thesis eqs. (4.7)-(4.17), (5.3)-(5.4). At node h (radius r_h, theta = 0):
    compression  delta_h = w_d + w_p,  w_p = Phi_x cos(alpha) - Phi_y sin(alpha)  (eq. 4.10)
    slip         s_h = v_d - v_p,      v_p = Phi_x sin(alpha) + Phi_y cos(alpha)
    normal force P_h = k_h delta_h + c_h delta_h'                               (eq. 4.7)
    tangential   T_h = kt_h s_h + ct_h s_h'                                    (eq. 4.8)
    friction     mu_h P_h with mu_h = mu(V_h), V_h = (Omega r_h + s_h') / V0_h,
                 V0_h = max(|Omega| r_h, min_reference_speed) (a reversed disc, Omega < 0,
                 gives V ~ -1: the friction force reverses with the sliding direction)
With Wn = [Phi_d^n, w_p] and Vt = [Phi_d^t, -v_p] (rows: nodes, columns: all modes)
the generalised contact force on q = [q_d, q_p] is
    Q = -Wn^T P - Vt^T (mu P + T),
which reproduces eqs. (4.12)-(4.17) (c1 = mu sin(alpha) - cos(alpha), c2 = mu cos(alpha)
+ sin(alpha)) and, for constant mu, the matrices G and H of eqs. (4.20)-(4.21).

Per-node values are per-unit-length values times the node's length share; the nodes
are equally spaced across the pin face, the shares follow the trapezoidal rule
(ends get half), so that the totals are k_hat * face length exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError
from ..schema import Param, ParamTable
from .friction import FrictionLaw, ThesisFriction

__all__ = [
    "ContactLine",
    "CONTACT_LOCATIONS",
    "ContactNodes",
    "contact_matrices",
    "interface_kinematics",
    "CONTACT_PARAMS",
]

CONTACT_LOCATIONS = ("corner", "neutral_axis")
# stated ranges, scope guards where physics gives only a sign: a line contact is not
# stiffer per length than ~1000 x the modulus of diamond; the damping bound keeps c_hat omega
# below that stiffness up to ~1 MHz; the exponential solver holds 32 nodes, the linear model more
MAX_NODES = 1000
MAX_STIFFNESS_PER_LENGTH = 1e15  # [N/m^2]
MAX_DAMPING_PER_LENGTH = 1e9  # [N s/m^2]
REFERENCE_SPEED_RANGE = (1e-12, 1e3)  # min_reference_speed [m/s]
DAMPING_ONSET_RANGE = (1e-15, 1e-3)  # [m]: from below a femtometre to a millimetre of compression
_STIFF = "MAX_STIFFNESS_PER_LENGTH: ~1000 x the modulus of diamond (scope guard)"
_DAMP = "MAX_DAMPING_PER_LENGTH: c omega below the stiffness up to ~1 MHz (scope guard)"
# the contact's parameters (defaults: the thesis Fig. 5.5 case, Sec. 4.3, 5.4, 5.4.1)
CONTACT_PARAMS = ParamTable(
    "contact",
    (
        Param(
            "nodes",
            13,
            kind="int",
            lo=1,
            hi=MAX_NODES,
            doc="Contact nodes N_c across the pin face (Sec. 4.3)",
            source="MAX_NODES (the linear model; the exponential solver holds 32)",
        ),
        Param(
            "radius",
            0.120,
            "m",
            doc='Radius of the middle of the contact line (calibrated, docs/model.md "Calibration"; '
            "the thesis states no value)",
            sign="positive",
        ),
        Param(
            "normal_stiffness_per_length",
            2.9e9,
            "N/m^2",
            0.0,
            MAX_STIFFNESS_PER_LENGTH,
            sign="nonnegative",
            doc="Normal contact stiffness k_n per length (Sec. 5.4.1)",
            source=_STIFF,
        ),
        Param(
            "tangential_stiffness_per_length",
            0.0,
            "N/m^2",
            0.0,
            MAX_STIFFNESS_PER_LENGTH,
            sign="nonnegative",
            doc="Tangential contact stiffness k_t per length (eq. 5.3 has none)",
            source=_STIFF,
        ),
        Param(
            "normal_damping_per_length",
            19e3,
            "N s/m^2",
            0.0,
            MAX_DAMPING_PER_LENGTH,
            sign="nonnegative",
            doc="Normal contact damping c_n per length (Sec. 5.4.1)",
            source=_DAMP,
        ),
        Param(
            "tangential_damping_per_length",
            0.0,
            "N s/m^2",
            0.0,
            MAX_DAMPING_PER_LENGTH,
            sign="nonnegative",
            doc="Tangential contact damping c_t per length",
            source=_DAMP,
        ),
        Param(
            "inclination_deg",
            8.0,
            "deg",
            -89.0,
            89.0,
            doc="Pin inclination alpha, > 0 leaning, < 0 digging (Sec. 5.4)",
            source="the pin stays on the disc side (|alpha| < 90 deg)",
        ),
        Param(
            "location",
            "corner",
            kind="choice",
            choices=CONTACT_LOCATIONS,
            doc="Contact line on the pin tip: corner or neutral axis (Fig. 4.22)",
        ),
        Param(
            "min_reference_speed",
            1e-4,
            "m/s",
            *REFERENCE_SPEED_RANGE,
            sign="positive",
            doc="Floor of the reference speed V0 = max(|Omega| r, .) (Sec. 5.2.2: undefined at rest)",
            source="REFERENCE_SPEED_RANGE (scope guard)",
        ),
        Param(
            "unilateral",
            True,
            kind="bool",
            doc="A node carries no tension: where k_n delta + c_n delta' would pull, "
            "or the node has left the disc (delta <= 0), its forces are zero, so the pin separates and lands again; "
            "`false`: the bilateral springs of eq. (5.3) (no limit-cycle amplitude is then reported after a loss of "
            "contact)",
        ),
        Param(
            "damping_onset",
            1e-8,
            "m",
            *DAMPING_ONSET_RANGE,
            sign="positive",
            doc="Unilateral contact: the damper engages over the first `damping_onset` of compression, c_n min(1, "
            "delta / damping_onset), so that a landing node starts from zero force (continuous law; 0.4 % of the "
            "default static compression)",
            source="DAMPING_ONSET_RANGE: a femtometre to a millimetre",
        ),
    ),
)
_C = CONTACT_PARAMS.defaults()


@dataclass(frozen=True)
class ContactLine:
    """Parameters of the pin-disc contact (SI units; defaults: thesis Fig. 5.5 case, the
    scenario defaults and the FMU start values are read from here)."""

    nodes: int = _C["nodes"]  # N_c (CONTACT_PARAMS)
    normal_stiffness_per_length: float = _C["normal_stiffness_per_length"]  # k_hat_n [N/m^2]
    tangential_stiffness_per_length: float = _C["tangential_stiffness_per_length"]  # k_hat_t [N/m^2]
    normal_damping_per_length: float = _C["normal_damping_per_length"]  # c_hat_n [N s/m^2]
    tangential_damping_per_length: float = _C["tangential_damping_per_length"]  # c_hat_t [N s/m^2]
    inclination_deg: float = _C["inclination_deg"]  # alpha [deg], > 0 leaning, < 0 digging
    radius: float = _C["radius"]  # middle of the contact line [m]
    location: str = _C["location"]  # 'corner' or 'neutral_axis', Fig. 4.22
    friction: FrictionLaw = field(default_factory=ThesisFriction)
    min_reference_speed: float = _C["min_reference_speed"]  # V0 floor [m/s]
    unilateral: bool = _C["unilateral"]  # no tension at a node
    damping_onset: float = _C["damping_onset"]  # [m]

    def __post_init__(self):
        CONTACT_PARAMS.check_fields(
            self,
            (
                "nodes",
                "normal_stiffness_per_length",
                "tangential_stiffness_per_length",
                "normal_damping_per_length",
                "tangential_damping_per_length",
                "inclination_deg",
                "radius",
                "location",
                "min_reference_speed",
                "damping_onset",
                "unilateral",
            ),
        )
        if not isinstance(self.friction, FrictionLaw):
            raise ParameterError("contact.friction", self.friction, "must be a FrictionLaw")

    @property
    def alpha(self) -> float:
        """Inclination [rad]."""
        return np.deg2rad(self.inclination_deg)

    def node_offsets(self, face_length: float) -> np.ndarray:
        """Positions zeta_h across the pin face [m] (along the disc radius), centred."""
        if self.nodes == 1:
            return np.zeros(1)
        return np.linspace(-0.5 * face_length, 0.5 * face_length, self.nodes)

    def length_shares(self, face_length: float) -> np.ndarray:
        """Length share of each node [m] (trapezoidal rule, sums to ``face_length``)."""
        if self.nodes == 1:
            return np.array([face_length])
        w = np.full(self.nodes, face_length / (self.nodes - 1))
        w[[0, -1]] *= 0.5
        return w

    def node_radii(self, face_length: float, inner_radius: float, outer_radius: float) -> np.ndarray:
        """Disc radius of each node; every node must lie on the disc."""
        r = self.radius + self.node_offsets(face_length)
        bad = (r < inner_radius) | (r > outer_radius)
        if np.any(bad):
            raise ParameterError(
                "contact.radius",
                self.radius,
                f"puts contact node(s) at r = {r[bad].round(5).tolist()} m outside the disc "
                f"[{inner_radius:g}, {outer_radius:g}] m (face length {face_length:g} m)",
            )
        return r


# the force law at the nodes and its tangent ----------------------------------------------
@dataclass(frozen=True, eq=False)
class ContactNodes:
    """The contact line on a pin face: per-node radius r_h and coefficients (per-length
    value times length share: kn, cn, kt, ct) with the line's friction law. The one place
    where the contact-force law is evaluated (the monolithic model, the friction-interface
    co-simulation unit and its FMU). ``offset`` (per node [m], optional): the compression at
    which the normal spring is unloaded, P = k_n (delta - offset) + ... (the tangent law about a
    static state of a pressure-dependent stiffness, :mod:`.pad_contact`); None: zero."""

    contact: ContactLine
    radii: np.ndarray
    kn: np.ndarray
    cn: np.ndarray
    kt: np.ndarray
    ct: np.ndarray
    offset: np.ndarray | None = None

    @classmethod
    def on_face(cls, contact: ContactLine, face_length: float, radii) -> "ContactNodes":
        share = contact.length_shares(face_length)
        return cls(
            contact,
            np.asarray(radii, float),
            contact.normal_stiffness_per_length * share,
            contact.normal_damping_per_length * share,
            contact.tangential_stiffness_per_length * share,
            contact.tangential_damping_per_length * share,
        )

    def reference_speed(self, speed: float) -> np.ndarray:
        """V0_h = max(|Omega| r_h, min_reference_speed) [m/s]."""
        return np.maximum(abs(speed) * self.radii, self.contact.min_reference_speed)

    def _gap(self, delta):
        """delta - offset (delta itself without an offset)."""
        return delta if self.offset is None else np.asarray(delta) - self.offset

    def _onset(self, delta):
        """Damper share w = min(1, delta / damping_onset) of the unilateral law (1: bilateral)."""
        if not self.contact.unilateral:
            return 1.0
        return np.clip(np.asarray(delta) / self.contact.damping_onset, 0.0, 1.0)

    def in_contact(self, delta, ddelta) -> np.ndarray:
        """Nodes carrying force: all (bilateral), or those compressed and pushing (unilateral)."""
        if not self.contact.unilateral:
            return np.ones(np.shape(delta), bool)
        delta = self._gap(delta)
        return (np.asarray(delta) > 0) & (self.kn * delta + self.cn * self._onset(delta) * ddelta > 0)

    def normal_tangent(self, delta, ddelta):
        """(dP/d delta, dP/d delta') per node [N/m, N s/m] of the law of :meth:`forces`."""
        if not self.contact.unilateral:
            return self.kn, self.cn
        on = self.in_contact(delta, ddelta)
        delta = self._gap(delta)
        w = self._onset(delta)
        ramp = (np.asarray(delta) < self.contact.damping_onset) * self.cn * ddelta / self.contact.damping_onset
        return on * (self.kn + ramp), on * self.cn * w

    def forces(self, speed: float, delta, ddelta, slip, dslip):
        """(P, T, mu, V_rel, V0) per node at disc speed Omega = ``speed`` [rad/s]:
        P = k_n delta + c_n delta' (eq. 4.7), T = k_t s + c_t s' (eq. 4.8), both zero at nodes
        out of contact (unilateral contact: P = max(0, k_n delta + c_n w delta') for delta > 0 with
        w = min(1, delta / damping_onset), else 0), mu = mu(V), V = V_rel / V0, V_rel = Omega r + s'
        (eq. 5.4); with an ``offset``, delta - offset in place of delta."""
        delta = self._gap(delta)
        T = self.kt * slip + self.ct * dslip
        if self.contact.unilateral:
            P = self.kn * delta + self.cn * self._onset(delta) * ddelta
            on = (np.asarray(delta) > 0) & (P > 0)
            P, T = np.where(on, P, 0.0), np.where(on, T, 0.0)
        else:
            P = self.kn * delta + self.cn * ddelta
        vrel = speed * self.radii + dslip
        v0 = self.reference_speed(speed)
        mu = self.contact.friction.mu(vrel / v0)
        return P, T, mu, vrel, v0

    def friction_damping(self, P, vrel, v0) -> np.ndarray:
        """d(mu P) / d s' at fixed P: P dmu/dV / V0 per node [N s/m] (the friction law's slope)."""
        return P * self.contact.friction.dmu(vrel / v0) / v0


def contact_matrices(Wn, Vt, kn, cn, kt, ct, mu, friction_damping=None):
    """Tangent (C_c, K_c) of the generalised contact force Q = -Wn^T P - Vt^T (mu P + T) for
    the kinematics delta = Wn x, s = Vt x (x: modal coordinates, or the nodal motions of
    both bodies), Q ~ -C_c x' - K_c x:
        K_c = (Wn + mu Vt)^T diag(k_n) Wn + Vt^T diag(k_t) Vt,
        C_c = (Wn + mu Vt)^T diag(c_n) Wn + Vt^T diag(c_t + P dmu/dV / V0) Vt.
    At constant mu this is the contact part of eq. (4.18) (G, H of eqs. 4.20-4.21).

    Parameters
    ----------
    Wn, Vt : numpy.ndarray, shape (nodes, m)
        Compression and slip per unit x [m per unit coordinate].
    kn, cn, kt, ct : numpy.ndarray, shape (nodes,)
        Normal and tangential nodal stiffnesses [N/m] and dampings [N s/m] (eqs. 4.7-4.8).
    mu : float or numpy.ndarray, shape (nodes,)
        Friction coefficient [-], one value or one per node.
    friction_damping : numpy.ndarray, shape (nodes,), optional
        P dmu/dV / V0 [N s/m], the friction law's slope term (default 0).

    Returns
    -------
    C_c : numpy.ndarray, shape (m, m)
        Contact damping matrix.
    K_c : numpy.ndarray, shape (m, m)
        Contact stiffness matrix (non-symmetric for mu != 0).
    """
    A = Wn + np.reshape(mu, (-1, 1)) * Vt
    cs = ct if friction_damping is None else ct + friction_damping
    K = A.T @ (kn[:, None] * Wn) + Vt.T @ (kt[:, None] * Vt)
    C = A.T @ (cn[:, None] * Wn) + Vt.T @ (cs[:, None] * Vt)
    return C, K


def interface_kinematics(alpha: float, nodes: int):
    """(Wb, Vb): compression and slip per unit nodal displacement u = [w_d, v_d, u_x, u_y]
    (4 N_c; disc normal and tangential, pin frame x and y): delta = w_d + u_x cos(alpha)
    - u_y sin(alpha), s = v_d - (u_x sin(alpha) + u_y cos(alpha)) (eq. 4.10).

    Parameters
    ----------
    alpha : float
        Angle of the pin frame to the disc normal [rad].
    nodes : int
        Number of contact nodes N_c.

    Returns
    -------
    Wb, Vb : numpy.ndarray, shape (N_c, 4 N_c)
        The compression and the slip rows [-] (metres per metre of nodal displacement).
    """
    I, Z = np.eye(nodes), np.zeros((nodes, nodes))
    ca, sa = np.cos(alpha), np.sin(alpha)
    return np.hstack([I, Z, ca * I, -sa * I]), np.hstack([Z, I, -sa * I, -ca * I])
