"""A brake pad (friction material on a steel backplate) as a modal body on one disc face.

Frame: the disc's (r, theta, z), z along the disc axis, the outboard face at z = +h/2
(``face`` = +1, the pin side of the rig) and the inboard face at z = -h/2 (``face`` = -1).
The pad's modes are mass-normalised (M = I, K = diag(omega^2), C = diag(2 zeta omega),
eq. 4.5 / 5.2 as for the pin); its data for the contact are, at each friction-face node h,
the disc radius r_h and angle theta_h, the area share A_h [m^2] and the displacement
shapes (u_r, u_theta, u_z)_h per unit modal coordinate in the disc frame.

Actuation: ``load_shape`` is the generalised force of a 1 N actuation force pushing the pad
onto the disc (piston on the inboard backplate, caliper fingers on the outboard one),
spread over the backplate points where it acts. ``support_stiffness`` is the part of the
pad's modal stiffness from springs that hold the backplate in the normal direction where
the piston and fingers act (their compliance): those springs carry no static load (the
static clamp goes through the contact), see :class:`~brakesqueal.assembly.disc_brake.DiscBrake`.

Built from the project's 3D FE (:meth:`Pad.from_fe`, :mod:`brakesqueal.fe.pad3d`), from a
supplier's modal data (:meth:`Pad.from_modal_data`, UFF 2411/55) or from the rig's pin
(:meth:`Pad.from_pin`: one row of nodes at theta = 0, the reduction to the pin-on-disc model).
The parameter tables and the caliper's supports are in :mod:`brakesqueal.components.pad_params`
(re-exported here), the area shares of modal-data points in :mod:`brakesqueal.components.pad_areas`.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError, check_range
from ..fe.geometry import Material
from ..fe.pad3d import PadMesh, PadSupport, pad_modes
from ..modal.data import ModalData
from .contact import ContactLine
from .pad_areas import back_face_weights, cylindrical_shapes, grid_areas, plane_areas, polar_extent
from .pad_params import MATERIAL_PARAMS, PAD_PARAMS, SUPPORT_PARAMS, caliper_supports
from .pin import Pin

__all__ = ["Pad", "FACES", "PAD_PARAMS", "MATERIAL_PARAMS", "SUPPORT_PARAMS", "caliper_supports"]

FACES = {"outboard": 1, "inboard": -1}


class Pad:
    """Modal pad on one disc face (module docstring for the frame and the fields).

    Attributes: ``omega`` [rad/s], ``zeta``, ``labels``, ``face`` (+1 / -1), ``node_radius``,
    ``node_angle`` [rad], ``node_area`` [m^2], ``face_shapes`` (nodes, modes, 3) as (u_r,
    u_theta, u_z), ``load_shape`` (modes,), ``support_stiffness`` (modes, modes), ``grid``
    (N_r, N_theta) of the face nodes or None, ``name``, ``source``.
    """

    def __init__(
        self,
        omega,
        zeta,
        face: int,
        node_radius,
        node_angle,
        node_area,
        face_shapes,
        load_shape,
        support_stiffness=None,
        labels=None,
        grid=None,
        name: str = "pad",
        source: str = "",
        link_shapes=None,
        link_weights=None,
    ):
        self.omega = np.asarray(omega, float)
        self.zeta = np.broadcast_to(np.asarray(zeta, float), self.omega.shape).copy()
        if face not in (1, -1):
            raise ParameterError(f"{name}.face", face, "must be +1 (outboard, z = +h/2) or -1 (inboard)")
        self.face = int(face)
        self.node_radius = np.asarray(node_radius, float)
        self.node_angle = np.broadcast_to(np.asarray(node_angle, float), self.node_radius.shape).copy()
        self.node_area = np.asarray(node_area, float)
        self.face_shapes = np.asarray(face_shapes, float)
        self.load_shape = np.asarray(load_shape, float)
        nm, nn = self.omega.size, self.node_radius.size
        self.support_stiffness = (
            np.zeros((nm, nm)) if support_stiffness is None else np.asarray(support_stiffness, float)
        )
        for key, arr, shape in (
            ("node_area", self.node_area, (nn,)),
            ("face_shapes", self.face_shapes, (nn, nm, 3)),
            ("load_shape", self.load_shape, (nm,)),
            ("support_stiffness", self.support_stiffness, (nm, nm)),
        ):
            if arr.shape != shape:
                raise ParameterError(f"{name}.{key}", arr.shape, f"must have shape {shape}")
        if np.any(self.node_area <= 0) or np.any(self.omega < 0):
            raise ParameterError(f"{name}.node_area", float(self.node_area.min()), "every area share must be > 0")
        self.labels = list(labels) if labels is not None else [f"{k + 1}" for k in range(nm)]
        self.grid = grid
        self.name, self.source = name, source
        # displacement toward the disc per unit q at the actuation points, and the force shares there
        self.link_shapes = np.zeros((0, nm)) if link_shapes is None else np.asarray(link_shapes, float)
        self.link_weights = np.zeros(0) if link_weights is None else np.asarray(link_weights, float)
        if self.link_shapes.shape != (self.link_weights.size, nm):
            raise ParameterError(
                f"{name}.link_shapes", self.link_shapes.shape, f"must have shape ({self.link_weights.size}, {nm})"
            )

    @property
    def n_modes(self) -> int:
        return int(self.omega.size)

    @property
    def n_nodes(self) -> int:
        return int(self.node_radius.size)

    @property
    def area(self) -> float:
        """Friction-face area [m^2] (sum of the node shares)."""
        return float(self.node_area.sum())

    def structural_matrices(self):
        """(M, C, K) = (I, diag(2 zeta omega), diag(omega^2)) (eq. 5.2)."""
        return np.eye(self.n_modes), np.diag(2 * self.zeta * self.omega), np.diag(self.omega**2)

    def modal_table(self) -> list[dict]:
        return [
            {"mode": lab, "frequency_hz": float(w / (2 * np.pi)), "damping_ratio": float(z)}
            for lab, w, z in zip(self.labels, self.omega, self.zeta)
        ]

    # construction ---------------------------------------------------------------------
    @classmethod
    def from_pin(cls, pin: Pin, contact: ContactLine, inner_radius: float, outer_radius: float) -> "Pad":
        """The rig's pin as a one-row pad on the outboard face at theta = 0: the contact line's
        N_c nodes along the radius, area shares = the line's length shares (so per-area
        coefficients equal to the line's per-length ones give the same nodal springs), the pin
        shapes mapped to the disc frame: u_z = -w_p, u_theta = v_p (eq. 4.10), the static load's
        point shape as ``load_shape``, no support springs."""
        face = pin.depth
        zeta = contact.node_offsets(face)
        radii = contact.node_radii(face, inner_radius, outer_radius)
        sh = pin.point_shapes(pin.contact_points(zeta, contact.location, contact.inclination_deg))
        a = contact.alpha
        wp = sh[:, :, 0] * np.cos(a) - sh[:, :, 1] * np.sin(a)
        vp = sh[:, :, 0] * np.sin(a) + sh[:, :, 1] * np.cos(a)
        shapes = np.stack([np.zeros_like(wp), vp, -wp], axis=2)
        load = pin.point_shapes(pin.load_point)[0, :, 0]
        return cls(
            pin.omega,
            pin.zeta,
            1,
            radii,
            0.0,
            contact.length_shares(face),
            shapes,
            load,
            labels=pin.labels,
            grid=(contact.nodes, 1),
            name="pin",
            source=f"pin: {pin.source}",
            link_shapes=load[None, :],
            link_weights=np.ones(1),
        )

    @classmethod
    def from_fe(
        cls,
        mesh: PadMesh,
        friction: Material,
        backplate: Material,
        support: PadSupport,
        face: int,
        n_modes: int = 20,
        max_frequency: float | None = None,
        damping_ratio: float = 0.0,
        name: str = "pad",
    ) -> "Pad":
        """A pad from the project's hex20 model (:mod:`brakesqueal.fe.pad3d`) on face ``face``
        (+1 outboard, -1 inboard: the local model mirrored in z): its free-free modes (rigid-body
        modes included) with the support springs added in modal coordinates and re-diagonalised
        (:meth:`rediagonalised`), every mode with modal damping ratio ``damping_ratio``; contact
        nodes on the friction-face element grid."""
        check_range(f"{name}.damping_ratio", damping_ratio, 0.0, 1.0, hi_open=True)
        if face not in (1, -1):
            raise ParameterError(f"{name}.face", face, "must be +1 (outboard) or -1 (inboard)")
        fe = pad_modes(mesh, friction, backplate, support, n_modes, max_frequency)
        shapes = fe.face_shapes.copy()
        shapes[:, :, 2] *= face
        toward = -fe.shapes[:, fe.load_points, 2].T  # local z points away from the disc
        pad = cls(
            2 * np.pi * fe.frequencies_hz,
            damping_ratio,
            face,
            fe.face_r,
            fe.face_theta,
            fe.face_area,
            shapes,
            fe.load_shape,
            fe.support_stiffness,
            grid=fe.grid,
            name=name,
            source=f"hex20 pad {mesh}",
            link_shapes=toward,
            link_weights=fe.load_weights,
        )
        return pad.rediagonalised(fe.support_stiffness + fe.inplane_stiffness)

    @classmethod
    def from_modal_data(
        cls,
        data: ModalData,
        face: int,
        face_points,
        load_points,
        load_weights=None,
        *,
        support_stiffness: float = 0.0,
        abutment_points=(),
        abutment_stiffness: float = 0.0,
        radial_stiffness: float = 0.0,
        areas=None,
        grid=None,
        name: str = "pad",
    ) -> "Pad":
        """A pad from tool-neutral modal data (a supplier's UFF 2411/55 or the project's FE; 3 DOFs per
        point in the disc frame's Cartesian x, y, z, the pad in place on face ``face``; free-free
        modes with their rigid-body modes, or modes of the held pad without springs below).

        ``face_points`` (k, 3): the friction-face nodes, with area shares ``areas`` [m^2] (default:
        trapezoidal shares of the polar grid ``grid`` = (N_r, N_theta) when the points are that grid
        r-major, else equal shares of the polar extent). ``load_points``: the backplate nodes where
        the piston or fingers push (normal to the disc), sharing the force by ``load_weights``
        (default equal); the normal support springs of total ``support_stiffness`` [N/m] act there
        with the same shares (they carry no static load). ``abutment_points``: backplate nodes of
        the abutments, each with tangential and radial springs of ``abutment_stiffness`` /
        ``radial_stiffness`` [N/m] in total, equal shares. With springs the modes are
        re-diagonalised (:meth:`rediagonalised`)."""
        fp = np.atleast_2d(np.asarray(face_points, float))
        th, r = np.arctan2(fp[:, 1], fp[:, 0]), np.hypot(fp[:, 0], fp[:, 1])
        shapes = cylindrical_shapes(data, data.point_index(fp), th)
        lp = data.point_index(np.atleast_2d(np.asarray(load_points, float)))
        w = np.full(lp.size, 1.0 / lp.size) if load_weights is None else np.asarray(load_weights, float)
        if w.shape != lp.shape or np.any(w < 0) or not np.isclose(w.sum(), 1.0, rtol=1e-12):
            raise ParameterError(f"{name}.load_weights", w, "need one weight >= 0 per load point, summing to 1")
        uz = data.shapes[:, lp, 2]
        load = -face * (uz @ w)  # a push onto the disc is -face z
        S = support_stiffness * (uz * w[None, :]) @ uz.T
        springs = S.copy()
        if len(abutment_points):
            pts = np.atleast_2d(np.asarray(abutment_points, float))
            cyl = cylindrical_shapes(data, data.point_index(pts), np.arctan2(pts[:, 1], pts[:, 0]))
            for k_tot, c in ((abutment_stiffness, 1), (radial_stiffness, 0)):
                U = cyl[:, :, c]
                springs += k_tot / len(pts) * (U.T @ U)
        if areas is None:
            areas = grid_areas(r, th, grid) if grid is not None else np.full(r.size, polar_extent(r, th) / r.size)
        pad = cls(
            2 * np.pi * data.frequencies_hz,
            data.damping_ratios,
            face,
            r,
            th,
            areas,
            shapes,
            load,
            S,
            labels=data.mode_labels(),
            grid=grid,
            name=name,
            source=f"modal data: {data.description}",
            link_shapes=-face * uz.T,
            link_weights=w,
        )
        return pad.rediagonalised(springs) if np.any(springs) else pad

    @classmethod
    def from_modal_data_in_place(
        cls,
        data: ModalData,
        face: int,
        disc_thickness: float,
        friction_thickness: float,
        support: PadSupport,
        name: str = "pad",
        tol: float = 1e-6,
    ) -> "Pad":
        """A supplier's pad (UFF 2411/55 in the disc frame, in place on face ``face``) with its points
        found from the geometry: the friction-face nodes at z = face h/2 (within ``tol`` [m]), the
        actuation nodes on the back face (the farthest z) inside ``support``'s footprints, the
        abutment nodes in the backplate (beyond ``friction_thickness`` from the face) at the
        smallest and largest angle. Area shares: trapezoidal on a full r x theta grid, else each
        triangle of the nodes' Delaunay triangulation (in the disc plane) split equally onto its
        corners (a concave outline is filled to its hull); the actuation shared by the back-face
        nodes' areas (those on the friction face's (r, theta) grid, trapezoidal, when the back face
        carries that grid: a backplate of the lining's outline; else all, by Delaunay). Springs as
        :meth:`from_modal_data` with ``support``'s totals."""
        P = data.point_coords
        z0 = face * 0.5 * disc_thickness
        on = np.flatnonzero(np.abs(P[:, 2] - z0) < tol)
        if on.size < 3:
            raise ParameterError(
                f"{name}.modal_file",
                data.description or data.name,
                f"needs >= 3 nodes on the disc face z = {z0:g} m (the friction face)",
            )
        r, th = np.hypot(P[on, 0], P[on, 1]), np.arctan2(P[on, 1], P[on, 0])
        on = on[np.lexsort((np.round(th, 9), np.round(r, 9)))]
        areas, grid = plane_areas(P[on])
        zb = P[np.argmax(face * P[:, 2]), 2]
        back = np.flatnonzero(np.abs(P[:, 2] - zb) < tol)
        bx, by = P[back, 0], P[back, 1]
        inside = np.zeros(back.size, bool)
        for rc, tc, rad in support.footprints:
            inside |= np.hypot(bx - rc * np.cos(tc), by - rc * np.sin(tc)) <= rad
        if not inside.any():
            raise ParameterError(
                f"{name}.modal_file",
                data.description or data.name,
                "has no back-face node inside the actuation footprints",
            )
        w = back_face_weights(P[back], P[on])[inside]
        ang = np.arctan2(P[:, 1], P[:, 0])
        in_bp = face * (P[:, 2] - z0) >= friction_thickness - tol
        ends = in_bp & ((np.abs(ang - ang[in_bp].min()) < 1e-9) | (np.abs(ang - ang[in_bp].max()) < 1e-9))
        return cls.from_modal_data(
            data,
            face,
            P[on],
            P[back[inside]],
            w / w.sum(),
            support_stiffness=support.support_normal_stiffness,
            abutment_points=P[ends],
            abutment_stiffness=support.abutment_stiffness,
            radial_stiffness=support.radial_stiffness,
            areas=areas,
            grid=grid,
            name=name,
        )

    def rediagonalised(self, springs: np.ndarray) -> "Pad":
        """The body with ``springs`` (modal, k x k; e.g. supports on free-free modes) added, in the
        eigenbasis of K = diag(omega^2) + springs: M = I, K diagonal again; the modal damping ratios
        kept by mode order, ``support_stiffness`` transformed (it stays the normal-support part
        that the static clamp bypasses)."""
        K = np.diag(self.omega**2) + springs
        lam, V = np.linalg.eigh(0.5 * (K + K.T))
        V = V * np.where(V[np.argmax(np.abs(V), axis=0), np.arange(V.shape[1])] < 0, -1.0, 1.0)  # sign rule
        shapes = np.einsum("hmc,mk->hkc", self.face_shapes, V)
        return Pad(
            np.sqrt(np.clip(lam, 0.0, None)),
            self.zeta,
            self.face,
            self.node_radius,
            self.node_angle,
            self.node_area,
            shapes,
            V.T @ self.load_shape,
            V.T @ self.support_stiffness @ V,
            labels=None,
            grid=self.grid,
            name=self.name,
            source=self.source + " (with support springs)",
            link_shapes=self.link_shapes @ V,
            link_weights=self.link_weights,
        )
