"""The disc: modal, rotating at Omega(t) in the stationary frame, optionally mass-mistuned.

Modal expansion (eq. 2.4, C.2) in the stationary frame (r, theta), theta = 0 at the pin:
    cosine mode  w = W(r) cos(n theta),  u_theta(surface) = T(r) sin(n theta)
    sine mode    w = W(r) sin(n theta),  u_theta(surface) = -T(r) cos(n theta)
    n = 0        w = W(r),               u_theta(surface) = T(r)
W is mass-normalised. For the Kirchhoff plate T = (h/2) n W / r: the in-plane surface
displacement that plate rotation gives at the pin side, u_theta = -z (1/r) dw/dtheta at
z = +h/2 (z points from the disc towards the pin).

Equations of the disc alone (eqs. 2.5-2.8, 5.3, Appendix C), generalised for a time
varying speed Omega(t) (the term Omega_dot dw/dtheta) and for modal damping acting in
the disc (rotating) frame:
    M(t) q'' + C(t) q' + K(t) q = f,
    M = I + sum_k m_k phi_k phi_k^T                                  (I + L, eq. C.5)
    C = 2 Omega G + D + sum_k m_k phi_k (2 Omega dphi_k)^T           (E + P, eqs. 2.6, C.6)
    K = F - Omega^2 N2 + Omega_dot G + Omega D G
        + sum_k m_k phi_k (Omega^2 d2phi_k + Omega_dot dphi_k)^T      (F + J + S, eqs. 2.7-2.8, C.7)
with G the skew matrix G[c, s] = n, G[s, c] = -n of each (n, m) pair (E = 2 Omega G),
N2 = diag(n^2), D = diag(2 zeta omega), phi_k the shapes at the k-th mass and dphi_k,
d2phi_k their theta-derivatives. The mass sits at (r_k, theta_k + angle(t)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from ..errors import ParameterError, check_positive
from ..modal.data import ModalData
from ..modal.plate import PLATE_MODES_PARAMS, PLATE_PARAMS, AnnularPlate, plate_modes
from ..schema import Param, ParamTable

__all__ = ["Disc", "MistuningMass", "DISC_PARAMS", "MISTUNING_PARAMS"]

# the disc's parameters: the plate's, its modes' and the modal damping (disc damping neglected,
# thesis Sec. 5.4; modes of 0-20 kHz, Sec. 4.3)
DISC_PARAMS = (
    PLATE_PARAMS
    + PLATE_MODES_PARAMS
    + ParamTable(
        "disc",
        (
            Param(
                "damping_ratio",
                0.0,
                "-",
                0.0,
                1.0,
                hi_open=True,
                doc="Modal damping ratio of every disc mode",
                source="an underdamped mode: zeta < 1",
            ),
        ),
    )
)
# a mistuning point mass (thesis Sec. 5.4.2; angle pi: opposite the pin)
MISTUNING_PARAMS = ParamTable(
    "disc.mistuning",
    (
        Param("mass", None, "kg", doc="Point mass", sign="positive"),
        Param("radius", None, "m", doc="Radius of the mass (on the disc)", sign="positive"),
        Param(
            "angle",
            float(np.pi),
            "rad",
            -4 * np.pi,
            4 * np.pi,
            doc="Angle from the pin at t = 0, anticlockwise",
            source="two turns either way (scope guard)",
        ),
    ),
)


@dataclass(frozen=True)
class MistuningMass:
    """A point mass fixed to the disc at radius ``radius`` and angle ``angle`` (at t = 0)."""

    mass: float  # [kg]
    radius: float  # [m]
    angle: float = MISTUNING_PARAMS.default("angle")  # [rad] from the pin, anticlockwise (MISTUNING_PARAMS)

    def __post_init__(self):
        MISTUNING_PARAMS.check_fields(self)


class Disc:
    """Modal disc. Build with :meth:`from_plate` or :meth:`from_modal_data`.

    Attributes: ``n`` (nodal diameters), ``m`` (nodal circles), ``kind`` (+1 cos,
    -1 sin, 0 axisymmetric), ``omega`` [rad/s], ``zeta`` [-], ``labels``.
    """

    def __init__(self, n, m, kind, omega, zeta, profile, inner_radius, outer_radius, thickness, masses=(), source=""):
        self.n = np.asarray(n, int)
        self.m = np.asarray(m, int)
        self.kind = np.asarray(kind, int)
        self.omega = np.asarray(omega, float)
        self.zeta = np.asarray(zeta, float)
        self._profile = profile
        self.inner_radius = float(inner_radius)
        self.outer_radius = float(outer_radius)
        self.thickness = float(thickness)
        self.masses = tuple(masses)
        self.source = source
        for k, mm in enumerate(self.masses):
            if not (self.inner_radius <= mm.radius <= self.outer_radius):
                raise ParameterError(
                    f"disc.mistuning[{k}].radius",
                    mm.radius,
                    f"must lie on the disc, in [{self.inner_radius:g}, {self.outer_radius:g}] m",
                )
        self._G = self._pair_matrix()
        # radial profiles at the masses: constant, evaluated once (the matrices are rebuilt
        # at every right-hand-side call of a mistuned run)
        self._mass_W = [self._profile(np.array([mm.radius]))[0][:, 0] for mm in self.masses]
        self.labels = [
            f"({a},{b}){'c' if c == 1 else 's' if c == -1 else ''}" for a, b, c in zip(self.n, self.m, self.kind)
        ]

    # construction -------------------------------------------------------------------
    @classmethod
    def from_plate(
        cls,
        plate: AnnularPlate,
        max_frequency: float = DISC_PARAMS.default("max_frequency"),
        damping_ratio: float = DISC_PARAMS.default("damping_ratio"),
        masses=(),
    ) -> "Disc":
        """Kirchhoff plate modes below ``max_frequency`` [Hz]: a cos and a sin mode per n >= 1.

        Defaults: modes of 0-20 kHz (thesis Sec. 4.3); disc damping neglected (Sec. 5.4).
        """
        DISC_PARAMS.check("damping_ratio", damping_ratio)
        pm = plate_modes(plate, max_frequency)
        n, m, kind, om, modes = [], [], [], [], []
        for md in pm:
            for k in (0,) if md.n == 0 else (1, -1):
                n.append(md.n), m.append(md.m), kind.append(k), om.append(md.omega), modes.append(md)
        h2 = 0.5 * plate.thickness

        def profile(r):
            r = np.atleast_1d(np.asarray(r, float))
            W = np.array([md.radial(r) for md in modes])
            T = h2 * np.asarray(n)[:, None] * W / r[None, :]
            return W, T

        return cls(
            n,
            m,
            kind,
            om,
            np.full(len(n), damping_ratio),
            profile,
            plate.inner_radius,
            plate.outer_radius,
            plate.thickness,
            masses,
            source=f"Kirchhoff annular plate {plate}",
        )

    @classmethod
    def from_modal_data(cls, data: ModalData, thickness: float, masses=()) -> "Disc":
        """Disc from tool-neutral modal data (FE or supplier, e.g. UFF 2411/55).

        The file's points lie on the pin-side surface; x, y give (r, theta). For each
        mode the radial profiles W(r), T(r) are fitted by least squares over all points
        of equal radius (to 1e-9 m) and interpolated in r with a cubic spline; so the
        file must hold at least 4 distinct radii, and each mode needs n >= 0 and its kind.
        """
        check_positive("disc.thickness", thickness, "m")
        if any(k not in ("c", "s", "0") for k in data.mode_kind):
            raise ParameterError(
                "disc.modal_file",
                data.description or data.name,
                "every disc mode needs its nodal diameters n and kind 'c', 's' or '0'",
            )
        x, y = data.point_coords[:, 0], data.point_coords[:, 1]
        r = np.hypot(x, y)
        th = np.arctan2(y, x)
        radii = np.unique(np.round(r, 9))
        if radii.size < 4:
            raise ParameterError("disc.modal_file", radii.size, "needs points at >= 4 distinct radii")
        kind = np.array([{"c": 1, "s": -1, "0": 0}[k] for k in data.mode_kind])
        n = data.mode_n
        uz = data.shapes[:, :, 2]
        # tangential (theta) component of the in-plane displacement
        ut = -data.shapes[:, :, 0] * np.sin(th)[None, :] + data.shapes[:, :, 1] * np.cos(th)[None, :]
        Wr = np.zeros((data.n_modes, radii.size))
        Tr = np.zeros_like(Wr)
        for j in range(data.n_modes):
            cw = np.cos(n[j] * th) if kind[j] >= 0 else np.sin(n[j] * th)
            ct = np.sin(n[j] * th) if kind[j] == 1 else (-np.cos(n[j] * th) if kind[j] == -1 else np.ones_like(th))
            for i, rv in enumerate(radii):
                sel = np.abs(r - rv) < 1e-9
                den_w = np.sum(cw[sel] ** 2)
                den_t = np.sum(ct[sel] ** 2)
                Wr[j, i] = np.sum(uz[j, sel] * cw[sel]) / den_w if den_w > 1e-12 else np.nan
                Tr[j, i] = np.sum(ut[j, sel] * ct[sel]) / den_t if den_t > 1e-12 else np.nan
        if not np.all(np.isfinite(Wr)):
            raise ParameterError(
                "disc.modal_file",
                data.description or data.name,
                "some radius has no point where a mode's angular function is non-zero",
            )
        Tr = np.nan_to_num(Tr)
        sw = CubicSpline(radii, Wr, axis=1)
        st = CubicSpline(radii, Tr, axis=1)

        def profile(rr):
            rr = np.atleast_1d(np.asarray(rr, float))
            return sw(rr), st(rr)

        return cls(
            n,
            data.mode_m,
            kind,
            2 * np.pi * data.frequencies_hz,
            data.damping_ratios,
            profile,
            radii[0],
            radii[-1],
            thickness,
            masses,
            source=f"modal data: {data.description}",
        )

    def with_masses(self, masses) -> "Disc":
        """The same disc with other mistuning masses."""
        return Disc(
            self.n,
            self.m,
            self.kind,
            self.omega,
            self.zeta,
            self._profile,
            self.inner_radius,
            self.outer_radius,
            self.thickness,
            masses,
            self.source,
        )

    # structure ------------------------------------------------------------------------
    @property
    def n_modes(self) -> int:
        return int(self.n.shape[0])

    def _pair_matrix(self) -> np.ndarray:
        G = np.zeros((self.n_modes, self.n_modes))
        index = {(a, b, c): i for i, (a, b, c) in enumerate(zip(self.n, self.m, self.kind))}
        for (a, b, c), i in index.items():
            if a == 0 or c != 1:
                continue
            j = index.get((a, b, -1))
            if j is None:
                raise ParameterError(
                    "disc.modes", f"({a},{b})c", "a cosine mode needs its sine partner (same n, m) for rotation"
                )
            G[i, j] = a
            G[j, i] = -a
        return G

    # shapes ---------------------------------------------------------------------------
    def _angular(self, theta):
        """(cw, dcw/dtheta, d2cw/dtheta2, ct) for each mode at angles theta: (modes, k)."""
        th = np.atleast_1d(np.asarray(theta, float))
        nt = self.n[:, None] * th[None, :]
        c, s = np.cos(nt), np.sin(nt)
        cos_m = (self.kind == 1)[:, None]
        sin_m = (self.kind == -1)[:, None]
        nn = self.n[:, None].astype(float)
        cw = np.where(cos_m, c, np.where(sin_m, s, 1.0))
        dcw = np.where(cos_m, -nn * s, np.where(sin_m, nn * c, 0.0))
        d2cw = -(nn**2) * cw
        ct = np.where(cos_m, s, np.where(sin_m, -c, 1.0))
        return cw, dcw, d2cw, ct

    def _check_points(self, r, name="disc.point.radius"):
        r = np.atleast_1d(np.asarray(r, float))
        bad = (r < self.inner_radius - 1e-12) | (r > self.outer_radius + 1e-12)
        if np.any(bad):
            raise ParameterError(
                name, float(r[bad][0]), f"must lie on the disc, in [{self.inner_radius:g}, {self.outer_radius:g}] m"
            )
        return r

    def normal_shapes(self, r, theta) -> np.ndarray:
        """Out-of-plane shapes phi_j(r_i, theta_i), shape (len(r), n_modes) [1/sqrt(kg)]."""
        r = self._check_points(r)
        W, _ = self._profile(r)
        cw = self._angular(np.broadcast_to(theta, r.shape))[0]
        return (W * cw).T

    def tangential_shapes(self, r, theta) -> np.ndarray:
        """Surface theta-displacement shapes at the pin side, (len(r), n_modes)."""
        r = self._check_points(r)
        _, T = self._profile(r)
        ct = self._angular(np.broadcast_to(theta, r.shape))[3]
        return (T * ct).T

    def displacement(self, q, r, theta) -> np.ndarray:
        """Out-of-plane displacement [m] (or velocity if q is q') at stationary points."""
        return self.normal_shapes(r, theta) @ np.asarray(q)

    # matrices -------------------------------------------------------------------------
    def structural_matrices(self, speed: float = 0.0, acceleration: float = 0.0, angle: float = 0.0):
        """(M, C, K) of the disc alone at speed Omega [rad/s], dOmega/dt [rad/s^2] and
        rotation angle [rad] (position of the mistuning masses); module docstring."""
        N = self.n_modes
        D = np.diag(2.0 * self.zeta * self.omega)
        M = np.eye(N)
        C = 2.0 * speed * self._G + D
        K = np.diag(self.omega**2 - speed**2 * self.n.astype(float) ** 2) + acceleration * self._G + speed * D @ self._G
        if self.masses:
            dM, dC, dK = self.mistuning_matrices(speed, acceleration, angle)
            M, C, K = M + dM, C + dC, K + dK
        return M, C, K

    def mistuning_matrices(self, speed: float, acceleration: float, angle: float):
        """The periodic parts (L, P, S) of the point masses, eqs. (C.5)-(C.7):
        sum_k m_k phi_k phi_k^T, m_k phi_k (2 Omega dphi_k)^T, m_k phi_k (Omega^2 d2phi_k
        + Omega_dot dphi_k)^T at rotation angle ``angle``."""
        if not self.masses:
            z = np.zeros((self.n_modes, self.n_modes))
            return z, z, z
        ang = np.array([mm.angle + angle for mm in self.masses])
        cw, dcw, d2cw, _ = self._angular(ang)  # (modes, masses)
        W = np.array(self._mass_W).T * np.array([mm.mass for mm in self.masses])[None, :]
        phi = np.array(self._mass_W).T * cw
        mphi = W * cw
        L = mphi @ phi.T
        P = mphi @ (2.0 * speed * np.array(self._mass_W).T * dcw).T
        S = mphi @ (np.array(self._mass_W).T * (speed**2 * d2cw + acceleration * dcw)).T
        return L, P, S

    def modal_table(self) -> list[dict]:
        """Rows (n, m, kind, frequency_hz, damping_ratio) for reports."""
        names = {1: "cos", -1: "sin", 0: "axisymmetric"}
        return [
            {
                "n": int(a),
                "m": int(b),
                "kind": names[int(c)],
                "frequency_hz": float(w / (2 * np.pi)),
                "damping_ratio": float(z),
            }
            for a, b, c, w, z in zip(self.n, self.m, self.kind, self.omega, self.zeta)
        ]

    def to_modal_data(self, radii=None, n_angles: int = 24) -> ModalData:
        """Shapes on a polar grid of the pin-side surface, for export (UFF)."""
        if radii is None:
            radii = np.linspace(self.inner_radius, self.outer_radius, 16)
        radii = np.asarray(radii, float)
        th = np.arange(n_angles) * 2 * np.pi / n_angles
        R, TH = np.meshgrid(radii, th, indexing="ij")
        r, t = R.ravel(), TH.ravel()
        wz = self.normal_shapes(r, t).T
        ut = self.tangential_shapes(r, t).T
        shapes = np.stack([-ut * np.sin(t), ut * np.cos(t), wz], axis=2)
        coords = np.stack([r * np.cos(t), r * np.sin(t), np.full_like(r, 0.5 * self.thickness)], axis=1)
        kind = tuple({1: "c", -1: "s", 0: "0"}[int(k)] for k in self.kind)
        return ModalData(
            self.omega / (2 * np.pi),
            self.zeta,
            np.arange(1, r.size + 1),
            coords,
            shapes,
            self.n,
            self.m,
            kind,
            name="disc",
            description=self.source[:80],
        )
