"""Outline, layers and mesh of the hex20 brake pad (:mod:`brakesqueal.fe.pad3d`, eq. 4.1).

Geometry: an annular sector (inner / outer radius of the friction face, angular span, centred at
theta = 0), or any polygon outline inside it (the sector's elements whose centre lies inside the
polygon are kept: the outline is met to one element, the area converges like the element size),
a friction layer of thickness t_f and a backplate of thickness t_b of the same outline, meshed as
a structured (r, theta, z) grid (:func:`hex20_mesh`). Local z runs from the friction face
(z = 0, on the disc) through the friction material into the backplate (z = t_f + t_b: its back
face). The friction-face grid nodes and their trapezoidal area shares: :func:`face_grid_nodes`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from skfem import MeshHex1, MeshHex2

from ..errors import ParameterError
from ..schema import Param, ParamTable

__all__ = ["PadMesh", "PAD_FE_PARAMS", "hex20_mesh", "face_grid_nodes"]

_MESH = "scope guard: a pad model of <= 1e5 hex20 elements"
PAD_FE_PARAMS = ParamTable(
    "pad",
    (
        Param("inner_radius", 0.095, "m", doc="Inner radius of the friction face", sign="positive"),
        Param("outer_radius", 0.135, "m", doc="Outer radius of the friction face", sign="positive"),
        Param(
            "angle_span_deg",
            60.0,
            "deg",
            1.0,
            180.0,
            hi_open=True,
            doc="Angular span of the pad outline",
            source="a pad covers less than half the disc",
        ),
        Param("friction_thickness", 0.011, "m", doc="Friction-material thickness t_f", sign="positive"),
        Param("backplate_thickness", 0.0055, "m", doc="Steel backplate thickness t_b", sign="positive"),
        Param(
            "radial_elements",
            4,
            kind="int",
            lo=1,
            hi=200,
            doc="Elements across the radius (contact grid N_r - 1)",
            source=_MESH,
        ),
        Param(
            "angular_elements",
            8,
            kind="int",
            lo=1,
            hi=400,
            doc="Elements along the arc (contact grid N_theta - 1)",
            source=_MESH,
        ),
        Param(
            "friction_layers", 2, kind="int", lo=1, hi=20, doc="Elements through the friction material", source=_MESH
        ),
        Param("backplate_layers", 1, kind="int", lo=1, hi=20, doc="Elements through the backplate", source=_MESH),
    ),
)
_P = PAD_FE_PARAMS.defaults()


@dataclass(frozen=True)
class PadMesh:
    """Outline, layer thicknesses and mesh density of a pad (SI; PAD_FE_PARAMS)."""

    inner_radius: float = _P["inner_radius"]
    outer_radius: float = _P["outer_radius"]
    angle_span_deg: float = _P["angle_span_deg"]
    friction_thickness: float = _P["friction_thickness"]
    backplate_thickness: float = _P["backplate_thickness"]
    radial_elements: int = _P["radial_elements"]
    angular_elements: int = _P["angular_elements"]
    friction_layers: int = _P["friction_layers"]
    backplate_layers: int = _P["backplate_layers"]
    outline: tuple = ()  # polygon [x0, y0, x1, y1, ...] [m] in the disc plane; () = the whole sector

    def __post_init__(self):
        PAD_FE_PARAMS.check_fields(self)
        if self.outer_radius <= self.inner_radius:
            raise ParameterError(
                "pad.outer_radius", self.outer_radius, f"must exceed pad.inner_radius = {self.inner_radius:g} m"
            )
        if self.outline:
            v = np.asarray(self.outline, float)
            if v.ndim != 1 or v.size < 6 or v.size % 2 or not np.all(np.isfinite(v)):
                raise ParameterError("pad.outline", self.outline, "must be [x0, y0, x1, y1, ...]: >= 3 finite vertices")
            poly = v.reshape(-1, 2)
            s = np.linspace(0.0, 1.0, 65)[:, None, None]
            pts = (poly[None] * (1 - s) + np.roll(poly, -1, axis=0)[None] * s).reshape(-1, 2)  # along the edges
            r, th = np.hypot(pts[:, 0], pts[:, 1]), np.arctan2(pts[:, 1], pts[:, 0])
            tol = 1e-9 * self.outer_radius
            if (
                np.any(r < self.inner_radius - tol)
                or np.any(r > self.outer_radius + tol)
                or np.any(np.abs(th) > 0.5 * self.span + 1e-12)
            ):
                raise ParameterError(
                    "pad.outline",
                    self.outline,
                    "must lie (vertices and edges) in the sector "
                    "inner_radius .. outer_radius, -+angle_span_deg / 2 (the grid it cuts)",
                )
            if not self.cell_mask().any():
                raise ParameterError("pad.outline", self.outline, "contains no element centre of the grid")

    def cell_mask(self) -> np.ndarray:
        """(N_r, N_theta) cells of the (r, theta) grid kept: all, or those whose centre lies inside
        the polygon ``outline`` (even-odd rule), reduced to their largest face-connected set (cells
        joined only along an edge would hinge): the outline is met to one element."""
        r, th, _ = self.edges()
        rc, tc = 0.5 * (r[1:] + r[:-1]), 0.5 * (th[1:] + th[:-1])
        R, T = np.meshgrid(rc, tc, indexing="ij")
        if not self.outline:
            return np.ones(R.shape, bool)
        keep = _inside(R * np.cos(T), R * np.sin(T), np.asarray(self.outline, float).reshape(-1, 2))
        # the largest face-connected set: a cell touching the rest only along an edge is a hinge
        lab, count = ndimage.label(keep)
        if count > 1:
            sizes = np.bincount(lab.ravel())[1:]
            keep = lab == 1 + int(np.argmax(sizes))
        return keep

    @property
    def span(self) -> float:
        return float(np.deg2rad(self.angle_span_deg))

    def edges(self):
        """Element boundaries (r, theta, z_local)."""
        r = np.linspace(self.inner_radius, self.outer_radius, self.radial_elements + 1)
        th = np.linspace(-0.5 * self.span, 0.5 * self.span, self.angular_elements + 1)
        tf, tb = self.friction_thickness, self.backplate_thickness
        z = np.concatenate(
            [np.linspace(0.0, tf, self.friction_layers + 1), np.linspace(tf, tf + tb, self.backplate_layers + 1)[1:]]
        )
        return r, th, z

    @property
    def face_area(self) -> float:
        """Friction-face area [m^2] of the kept cells (the sector's when there is no outline)."""
        r, th, _ = self.edges()
        cells = 0.5 * np.outer(np.diff(r**2), np.diff(th))
        return float(cells[self.cell_mask()].sum())


def _inside(x, y, poly: np.ndarray) -> np.ndarray:
    """Points (x, y) inside polygon ``poly`` (k, 2), even-odd ray casting."""
    out = np.zeros(np.shape(x), bool)
    for (x0, y0), (x1, y1) in zip(poly, np.roll(poly, -1, axis=0)):
        cross = (y0 > y) != (y1 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xs = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
        out ^= cross & (x < xs)
    return out


def hex20_mesh(geo: PadMesh) -> MeshHex2:
    """The pad's quadratic hexahedral mesh: the structured (r, theta, z_local) grid of
    :meth:`PadMesh.edges` with the cells outside :meth:`PadMesh.cell_mask` removed, made quadratic
    (``MeshHex2``, the geometry of the 20-node serendipity elements of eq. 4.1) and mapped to
    Cartesian (x, y, z) = (r cos(theta), r sin(theta), z_local), so that every node lies on the
    exact polar geometry.

    Parameters
    ----------
    geo : PadMesh
        Outline, layer thicknesses and mesh density.

    Returns
    -------
    skfem.MeshHex2
        The mesh [m], z_local = 0 on the friction face.
    """
    r, th, z = geo.edges()
    m1 = MeshHex1.init_tensor(r, th, z)
    mask = geo.cell_mask()
    if not mask.all():
        P = m1.p[:, m1.t].mean(axis=1)  # element centres in (r, theta, z)
        i = np.searchsorted(r, P[0]) - 1
        j = np.searchsorted(th, P[1]) - 1
        m1 = m1.remove_elements(np.flatnonzero(~mask[i, j]))
    m2 = MeshHex2.from_mesh(m1)
    P = m2.doflocs
    X = np.stack([P[0] * np.cos(P[1]), P[0] * np.sin(P[1]), P[2]])
    return MeshHex2(X, m2.t)


def face_grid_nodes(geo: PadMesh):
    """The corner nodes of the kept cells on the (r, theta) grid and their area shares: each
    cell's area r dr dtheta split by the trapezoidal rule onto its four corners.

    Parameters
    ----------
    geo : PadMesh
        Outline, layer thicknesses and mesh density.

    Returns
    -------
    ii, jj : numpy.ndarray of int, shape (k,)
        Grid indices (into the r and theta edges of :meth:`PadMesh.edges`) of the used corner
        nodes, r-major.
    area : numpy.ndarray, shape (k,)
        Area share [m^2] of each (sum: :attr:`PadMesh.face_area`).
    """
    r, th, _ = geo.edges()
    mask = geo.cell_mask()
    area = np.zeros((r.size, th.size))
    dr, dt = np.diff(r), np.diff(th)
    for di in (0, 1):
        for dj in (0, 1):
            w = 0.25 * np.outer(dr * r[di : r.size - 1 + di], dt) * mask
            area[di : di + mask.shape[0], dj : dj + mask.shape[1]] += w
    used = area > 0
    ii, jj = np.nonzero(used)
    return ii, jj, area[used]
