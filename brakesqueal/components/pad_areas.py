"""Geometry of a pad's modal-data points: cylindrical shapes and the nodes' area shares.

A pad's contact law is per unit area (eqs. 4.7-4.8 with per-area coefficients, Sec. 5.1), so
every friction-face node h carries an area share A_h [m^2] of the friction face, and the
actuation force is shared by the back-face nodes in the actuation footprints the same way.
The shares here: trapezoidal on a full polar grid (N_r x N_theta points, r-major: the cell
r dr dtheta split onto its corners), else each triangle of the nodes' Delaunay triangulation in
the disc plane split equally onto its three corners; the shapes of data given in the disc
frame's Cartesian (x, y, z) rotated to (u_r, u_theta, u_z) at each point's angle.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import Delaunay

from ..errors import ParameterError
from ..modal.data import ModalData

__all__ = ["cylindrical_shapes", "plane_areas", "back_face_weights", "grid_areas", "polar_extent"]


def cylindrical_shapes(data: ModalData, idx, th) -> np.ndarray:
    """The data's shapes at points ``idx`` rotated to the disc's cylindrical frame:
    u_r = u_x cos(theta) + u_y sin(theta), u_theta = -u_x sin(theta) + u_y cos(theta), u_z.

    Parameters
    ----------
    data : ModalData
        Modal data with 3 DOFs (x, y, z) per point in the disc frame; ``data.shapes`` is
        (modes, points, 3).
    idx : array_like of int, shape (k,)
        Indices of the points in ``data``.
    th : array_like, shape (k,)
        Angle theta [rad] of each point in the disc plane.

    Returns
    -------
    numpy.ndarray, shape (k, modes, 3)
        (u_r, u_theta, u_z) per unit modal coordinate at each point.
    """
    ux, uy, uz = (data.shapes[:, idx, c] for c in range(3))
    ur = ux * np.cos(th) + uy * np.sin(th)
    ut = -ux * np.sin(th) + uy * np.cos(th)
    return np.stack([ur.T, ut.T, uz.T], axis=2)


def plane_areas(points) -> tuple[np.ndarray, tuple | None]:
    """Area shares of points in a plane z = const: trapezoidal (:func:`grid_areas`) when they
    are a full r-major r x theta grid, else the Delaunay triangles of their (x, y) split equally
    onto the corners (a concave outline is filled to its convex hull).

    Parameters
    ----------
    points : numpy.ndarray, shape (k, 3)
        Cartesian points [m] in the disc frame (z not used).

    Returns
    -------
    areas : numpy.ndarray, shape (k,)
        Area share [m^2] of each point.
    grid : (int, int) or None
        (N_r, N_theta) when the points are a full polar grid, else None.
    """
    r, th = np.hypot(points[:, 0], points[:, 1]), np.arctan2(points[:, 1], points[:, 0])
    ur, ut = np.unique(np.round(r, 9)), np.unique(np.round(th, 9))
    if ur.size * ut.size == r.size and ur.size > 1 and ut.size > 1:
        grid = (ur.size, ut.size)
        return grid_areas(r, th, grid), grid
    tri = Delaunay(points[:, :2])
    a, b, c = (points[tri.simplices[:, k], :2] for k in range(3))
    ta = 0.5 * np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    out = np.zeros(r.size)
    for k in range(3):
        np.add.at(out, tri.simplices[:, k], ta / 3.0)
    return out, None


def back_face_weights(back, face) -> np.ndarray:
    """Area shares of the back-face nodes: the trapezoidal shares of the friction face's
    (r, theta) grid where the back face carries that grid (a backplate of the lining's outline;
    other back-face nodes get 0), else :func:`plane_areas` of all of them.

    Parameters
    ----------
    back : numpy.ndarray, shape (k, 3)
        Back-face points [m] (disc frame, Cartesian).
    face : numpy.ndarray, shape (m, 3)
        Friction-face points [m].

    Returns
    -------
    numpy.ndarray, shape (k,)
        Area share [m^2] of each back-face point.
    """
    _, grid = plane_areas(face)
    if grid is not None:
        key = lambda p: np.round(np.stack([np.hypot(p[:, 0], p[:, 1]), np.arctan2(p[:, 1], p[:, 0])], 1), 9)  # noqa: E731
        fk = {tuple(k): i for i, k in enumerate(key(face))}
        idx = np.array([fk.get(tuple(k), -1) for k in key(back)])
        if np.unique(idx[idx >= 0]).size == face.shape[0]:
            areas, _ = plane_areas(face)
            return np.where(idx >= 0, areas[np.maximum(idx, 0)], 0.0)
    return plane_areas(back)[0]


def grid_areas(r, th, grid) -> np.ndarray:
    """Trapezoidal area shares of points on an r-major polar grid: the outer product of the
    trapezoidal weights in r (times r) and in theta, sum = the sector's area
    (r_max^2 - r_min^2) / 2 (theta_max - theta_min).

    Parameters
    ----------
    r, th : numpy.ndarray, shape (N_r N_theta,)
        Radius [m] and angle [rad] of each point, r-major.
    grid : (int, int)
        (N_r, N_theta).

    Returns
    -------
    numpy.ndarray, shape (N_r N_theta,)
        Area share [m^2] of each point.

    Raises
    ------
    ParameterError
        ``grid`` does not hold the points.
    """
    nr, nt = grid
    if nr * nt != r.size:
        raise ParameterError("pad.grid", grid, f"must hold the {r.size} face points (N_r x N_theta)")
    re, te = r.reshape(nr, nt)[:, 0], th.reshape(nr, nt)[0, :]

    def w(e):
        d = np.diff(e)
        out = np.zeros(e.size)
        out[:-1] += 0.5 * d
        out[1:] += 0.5 * d
        return out if e.size > 1 else np.ones(1)

    return np.outer(w(re) * re, w(te)).ravel()


def polar_extent(r, th) -> float:
    """Area of the annular sector the points span: (r_max^2 - r_min^2) / 2 (theta_max - theta_min).

    Parameters
    ----------
    r, th : numpy.ndarray
        Radius [m] and angle [rad] of each point.

    Returns
    -------
    float
        The area [m^2].
    """
    return 0.5 * (r.max() ** 2 - r.min() ** 2) * (th.max() - th.min())
