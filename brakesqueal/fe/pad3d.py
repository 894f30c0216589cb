"""3D hex20 model of a brake pad: a friction-material layer on a steel backplate (eq. 4.1).

Geometry (:mod:`brakesqueal.fe.pad_mesh`, :class:`PadMesh` re-exported here): an annular sector
(inner / outer radius of the friction face, angular span, centred at theta = 0), or any polygon
outline inside it (the sector's elements whose centre lies inside the polygon are kept: the
outline is met to one element, the area converges like the element size), a friction layer of
thickness t_f and a backplate of thickness t_b of the same
outline, meshed as a structured (r, theta, z) grid of 20-node serendipity hexahedra
(scikit-fem ``ElementHexS2`` on the quadratic ``MeshHex2`` mapping, every node placed on the
exact polar geometry). Local z runs from the friction face (z = 0, on the disc) through the
friction material into the backplate (z = t_f + t_b: its back face, where the piston or the
caliper fingers push). The two layers are bonded (shared nodes); each element takes the
material of its layer.

Supports (all stated springs, none of them fixed DOFs): normal springs on the back face within
the actuation footprints (piston / fingers, total ``support_normal_stiffness``), and in-plane
springs (tangential ``abutment_stiffness``, radial ``radial_stiffness``, half at each end face of
the backplate) for the abutments of the anchor bracket. Without springs the pad is free-free
(six rigid-body modes at 0 Hz, found with the shift next to zero as for the pin).

:func:`pad_modes` returns the free-free modes (the springs are not in the FE eigenproblem) with
their data on the friction-face grid (the (N_r + 1) x (N_theta + 1) element corner nodes,
trapezoidal area shares), the actuation shape and the springs' modal stiffness matrices;
:meth:`~brakesqueal.components.pad.Pad.from_fe` adds the springs and re-diagonalises.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sparse
from scipy import linalg

from ..errors import ParameterError
from ..modal.data import ModalData
from .geometry import Material
from .layered import assemble_layers
from .pad_mesh import PAD_FE_PARAMS, PadMesh, face_grid_nodes, hex20_mesh
from .solid import SolidModel, solve_solid

__all__ = ["PadMesh", "PadSupport", "PadFEModes", "PAD_FE_PARAMS", "pad_model", "pad_modes", "pad_modal_data"]

#: a mode below this fraction of the highest kept frequency is a rigid-body mode (no elastic pad
#: mode is 1e5 times below its highest; FE round-off puts rigid-body modes at ~1e-7 of it)
RIGID_BODY_RTOL = 1e-5


@dataclass(frozen=True)
class PadSupport:
    """Springs holding the backplate and where the actuation acts (module docstring).
    ``footprints``: circles (radius of the centre [m], angle of the centre [rad], footprint
    radius [m]) on the back face where the piston / fingers push (the force is shared by the
    nodes' trapezoidal areas inside them) and the normal support springs act."""

    footprints: tuple = ((0.115, 0.0, 0.027),)
    support_normal_stiffness: float = 0.0  # [N/m], total over the footprints' nodes
    abutment_stiffness: float = 0.0  # [N/m] tangential, total (half per end face)
    radial_stiffness: float = 0.0  # [N/m] radial, total (half per end face)

    def __post_init__(self):
        for name in ("support_normal_stiffness", "abutment_stiffness", "radial_stiffness"):
            v = getattr(self, name)
            if not (np.isfinite(v) and 0 <= v <= 1e12):
                raise ParameterError(f"pad.{name}", v, "must be in [0, 1e12] N/m (scope guard: a rigid seat)")
        if not self.footprints:
            raise ParameterError("pad.footprints", self.footprints, "needs at least one actuation footprint")
        for k, fp in enumerate(self.footprints):
            if len(fp) != 3 or not fp[2] > 0:
                raise ParameterError(
                    f"pad.footprints[{k}]", fp, "must be (radius m, angle rad, footprint radius m > 0)"
                )


@dataclass(frozen=True, eq=False)
class PadFEModes:
    """Modal data of the FE pad in its local frame (z away from the disc): ``frequencies_hz`` (k,),
    ``face_r``, ``face_theta``, ``face_area`` (nodes,), ``face_shapes`` (nodes, k, 3) as (u_r, u_theta,
    u_z local), ``load_shape`` (k,) per 1 N pushing onto the disc, ``support_stiffness`` (k, k) of the
    normal support springs and ``inplane_stiffness`` (k, k) of the end springs (modal), ``grid``
    (N_r + 1, N_theta + 1); ``points`` (3, P) and ``shapes`` (k, P, 3) Cartesian for plots."""

    frequencies_hz: np.ndarray
    face_r: np.ndarray
    face_theta: np.ndarray
    face_area: np.ndarray
    face_shapes: np.ndarray
    load_shape: np.ndarray
    support_stiffness: np.ndarray
    inplane_stiffness: np.ndarray
    grid: tuple
    points: np.ndarray
    shapes: np.ndarray
    face_points: np.ndarray
    back_points: np.ndarray
    load_points: np.ndarray
    load_weights: np.ndarray
    end_points: np.ndarray


def _plane_points(model: SolidModel, geo: PadMesh, z: float):
    """(point index, area share, (i, j)) of the grid corner nodes of the kept cells in plane z."""
    r_e, th_e, _ = geo.edges()
    ii, jj, area = face_grid_nodes(geo)
    x, y, zz = model.scalar.doflocs
    R, TH = r_e[ii], th_e[jj]
    target = np.stack([R * np.cos(TH), R * np.sin(TH), np.full_like(R, z)], axis=-1)
    pts = np.stack([x, y, zz], axis=1)
    idx = np.empty(target.shape[0], int)
    for k, p in enumerate(target):
        d = np.abs(pts - p).sum(axis=1)
        j = int(np.argmin(d))
        if d[j] > 1e-9 * geo.outer_radius:
            raise ParameterError("pad.mesh", geo, "a grid point of the pad face is not a mesh node")
        idx[k] = j
    return idx, area, (ii, jj)


def pad_model(geo: PadMesh, friction: Material, backplate: Material, support: PadSupport):
    """The pad's FE model and where its loads and springs act (module docstring).

    Parameters
    ----------
    geo, friction, backplate, support : PadMesh, Material, Material, PadSupport

    Returns
    -------
    tuple
        (free-free SolidModel, (actuation nodes, weights), normal support springs, in-plane end
        springs), the springs as sparse matrices on the model's DOFs.
    """
    model = assemble_layers(hex20_mesh(geo), friction, backplate, geo.friction_thickness)
    tb = geo.friction_thickness + geo.backplate_thickness
    back, barea, (ii, jj) = _plane_points(model, geo, tb)
    r_e, th_e, _ = geo.edges()
    R, TH = r_e[ii], th_e[jj]
    inside = np.zeros(R.shape, bool)
    for rc, tc, rad in support.footprints:
        inside |= np.hypot(R * np.cos(TH) - rc * np.cos(tc), R * np.sin(TH) - rc * np.sin(tc)) <= rad
    if not inside.any():
        raise ParameterError("pad.footprints", support.footprints, "cover no node of the backplate's back face")
    lp, lw = back[inside], barea[inside] / barea[inside].sum()
    dofs = model.groups[2, lp]
    normal = sparse.coo_matrix((support.support_normal_stiffness * lw, (dofs, dofs)), shape=model.K.shape).tocsr()
    return model, (lp, lw), normal, _end_springs(model, geo, support)


def _end_nodes(model: SolidModel, geo: PadMesh) -> tuple[np.ndarray, np.ndarray]:
    """Backplate nodes on the end faces of the kept cells (the abutments): per radial row, the
    theta-min face of its first kept cell, and the theta-max face of its last."""
    x, y, z = model.scalar.doflocs
    th, r = np.arctan2(y, x), np.hypot(x, y)
    in_bp = z >= geo.friction_thickness - 1e-12
    r_e, th_e, _ = geo.edges()
    mask = geo.cell_mask()
    tol = 1e-9 * geo.outer_radius
    sides = []
    for side in (0, 1):
        sel = np.zeros(r.size, bool)
        for i in np.flatnonzero(mask.any(axis=1)):
            cols = np.flatnonzero(mask[i])
            tb = th_e[cols[0]] if side == 0 else th_e[cols[-1] + 1]
            sel |= in_bp & (np.abs(th - tb) < 1e-9) & (r >= r_e[i] - tol) & (r <= r_e[i + 1] + tol)
        sides.append(np.flatnonzero(sel))
    return sides[0], sides[1]


def _end_springs(model: SolidModel, geo: PadMesh, support: PadSupport):
    """In-plane springs (tangential and radial) on the backplate's two end faces, half each,
    shared equally by each face's nodes."""
    x, y, _ = model.scalar.doflocs
    th = np.arctan2(y, x)
    n = model.n_dofs
    A = sparse.csr_matrix((n, n))
    g = model.groups
    for sel in _end_nodes(model, geo):
        c, s = np.cos(th[sel]), np.sin(th[sel])
        for k_tot, e in ((support.abutment_stiffness, (-s, c)), (support.radial_stiffness, (c, s))):
            if k_tot == 0 or sel.size == 0:
                continue
            k = 0.5 * k_tot / sel.size
            for a in range(2):
                for b in range(2):
                    A = A + sparse.coo_matrix((k * e[a] * e[b], (g[a, sel], g[b, sel])), shape=(n, n)).tocsr()
    return A


def _refined_modes(model: SolidModel, n_modes: int):
    """ARPACK's modes (scipy eigsh, shift-invert next to 0) refined by one Rayleigh-Ritz step on their
    span: eigh of (Phi K Phi^T, Phi M Phi^T). ARPACK's higher eigenvalues carry its convergence
    tolerance (~1e-8 relative; the start vector is fixed, :func:`.eigen.start_vector`, so a run
    repeats to the bit, but another BLAS kernel moves them by that tolerance); the Ritz values of the
    span have the square of the vectors' error (spread ~1e-13)."""
    modes = solve_solid(model, n_modes, sigma_hz=-10.0)
    Q = modes.shapes
    Kr, Mr = Q @ (model.K @ Q.T), Q @ (model.M @ Q.T)
    lam, V = linalg.eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T))
    return np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi), V.T @ Q


def pad_modes(
    geo: PadMesh,
    friction: Material,
    backplate: Material,
    support: PadSupport,
    n_modes: int = 20,
    max_frequency: float | None = None,
) -> PadFEModes:
    """Lowest ``n_modes`` free-free modes of the FE pad (those <= ``max_frequency`` [Hz] if given;
    the first six are the rigid-body modes) and its data for the contact (module docstring);
    the springs as modal matrices Phi^T K_s Phi, so that the truncated basis keeps the rigid-body
    modes exactly (the static clamp then balances the contact forces exactly).

    Parameters
    ----------
    geo, friction, backplate, support : PadMesh, Material, Material, PadSupport
        Outline and mesh, the two layers' materials, the springs and the actuation footprints.
    n_modes : int
        Free-free modes computed.
    max_frequency : float, optional
        Keep only modes up to this frequency [Hz].

    Returns
    -------
    PadFEModes
    """
    model, (lp, lw), normal, inplane = pad_model(geo, friction, backplate, support)
    f, Phi = _refined_modes(model, n_modes)
    if max_frequency is not None:
        keep = f <= max_frequency
        if not keep.any():
            raise ParameterError("pad.max_frequency", max_frequency, f"keeps no mode (lowest {f[0]:.4g} Hz)")
        f, Phi = f[keep], Phi[keep]
    Phi = Phi * np.where(Phi[np.arange(len(f)), np.argmax(np.abs(Phi), axis=1)] < 0, -1.0, 1.0)[:, None]
    # rigid-body modes: their round-off frequencies (~1e-3 Hz beside kHz modes) set to exactly 0, so
    # that the model does not depend on the basis ARPACK returns for that six-fold null space
    f = np.where(f < RIGID_BODY_RTOL * f.max(), 0.0, f)
    face, area, _ = _plane_points(model, geo, 0.0)
    g = model.groups
    idx = face
    r_e, th_e, _ = geo.edges()
    grid = (r_e.size, th_e.size) if geo.cell_mask().all() else None
    x, y, _ = model.scalar.doflocs[:, idx]
    th = np.arctan2(y, x)
    ux, uy, uz = (Phi[:, g[c, idx]] for c in range(3))
    ur = ux * np.cos(th) + uy * np.sin(th)
    ut = -ux * np.sin(th) + uy * np.cos(th)
    shapes = np.stack([ur.T, ut.T, uz.T], axis=2)
    load = -(Phi[:, g[2, lp]] @ lw)  # a push onto the disc is -z local
    Sn = Phi @ (normal @ Phi.T)
    Si = Phi @ (inplane @ Phi.T)
    allsh = np.stack([Phi[:, g[c]] for c in range(3)], axis=2)
    return PadFEModes(
        f,
        np.hypot(x, y),
        th,
        area,
        shapes,
        load,
        0.5 * (Sn + Sn.T),
        0.5 * (Si + Si.T),
        grid,
        model.scalar.doflocs,
        allsh,
        idx,
        _plane_points(model, geo, geo.friction_thickness + geo.backplate_thickness)[0],
        lp,
        lw,
        np.concatenate(_end_nodes(model, geo)),
    )


def pad_modal_data(fe: PadFEModes, face: int, damping_ratio: float = 0.0, z0: float = 0.0):
    """The FE pad as tool-neutral modal data in the disc frame on face ``face`` (friction face at
    z = face z0, local z mirrored for the inboard face): the face and back-face grids and the
    end-face nodes, and the points to give :meth:`~brakesqueal.components.pad.Pad.from_modal_data`.

    Parameters
    ----------
    fe : PadFEModes
    face : int
        +1 outboard, -1 inboard.
    damping_ratio : float
        Modal damping ratio of every mode in the data.
    z0 : float
        Height of the disc face [m] (half the disc thickness).

    Returns
    -------
    (ModalData, dict)
        The data and {'face_points', 'load_points', 'load_weights', 'abutment_points', 'grid'}.
    """
    keep = np.concatenate([fe.face_points, fe.back_points, fe.end_points])
    keep = np.unique(keep)
    P = fe.points[:, keep].T.copy()
    P[:, 2] = face * (z0 + P[:, 2])
    sh = fe.shapes[:, keep, :].copy()
    sh[:, :, 2] *= face
    k = fe.frequencies_hz.size
    data = ModalData(
        fe.frequencies_hz,
        np.full(k, damping_ratio),
        np.arange(1, keep.size + 1),
        P,
        sh,
        np.full(k, -1),
        np.full(k, -1),
        ("-",) * k,
        name="pad",
        description="hex20 pad (fe/pad3d.py)",
    )
    where = {
        nm: P[np.searchsorted(keep, fe_idx)]
        for nm, fe_idx in (
            ("face_points", fe.face_points),
            ("load_points", fe.load_points),
            ("abutment_points", fe.end_points),
        )
    }
    where.update(load_weights=fe.load_weights, grid=fe.grid)
    return data, where
