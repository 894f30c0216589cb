"""Geometry, material and structured r-z cross-section meshes of the FE models (thesis Ch. 3, 4.2).

A body of revolution is described by its r-z cross-section: a tensor grid of element
boundaries ``r_edges`` x ``z_edges`` of which some cells are solid. Each solid cell is one
8-node serendipity quadrilateral (Q8) of the cross-section, i.e. the r-z face of one ring of
20-node serendipity hexahedra (hex20) when revolved. Nodes are keyed by half-indices
(2i, 2j) (corners), (2i+1, 2j) and (2i, 2j+1) (mid-sides).

Thesis models (defaults are the thesis mesh densities):
* plain disc, Sec. 3.3.2 / Table 3.1: 10 radial x 120 around x 4 through the thickness,
  clamped bore. The thesis text says "outer diameter 0.15 m, inner diameter 0.0114 m",
  but its frequencies (and Sec. 4.3, the same disc: "outer radius 150 mm, inner radius
  11.4 mm") fit the radii 0.15 / 0.0114 m; the defaults are radii (docs/fe_models.md).
* tophat, Sec. 3.4.2: annular disc (5 radial x 4 through) on a cylinder of the same wall
  thickness (4 through, 0.006 m elements along), clamped at the cylinder's far end.
* Ch. 4 disc, Sec. 4.2.1: 16 x 120 x 4, E 212 GPa, rho 8330 kg/m^3.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_positive, check_range

__all__ = [
    "Material",
    "PinModel",
    "AnnularDisc",
    "Tophat",
    "Section",
    "BOUNDARY_CONDITIONS",
    "disc_section",
    "tophat_section",
    "STEEL_CH3",
    "DISC_CH4",
    "THESIS_TOPHATS",
    "TABLE_3_1_DISC",
    "CH4_DISC",
]

BOUNDARY_CONDITIONS = ("clamped_bore", "clamped_cylinder_end", "free")


@dataclass(frozen=True)
class Material:
    """Isotropic linear-elastic material (SI)."""

    youngs_modulus: float = 210e9
    density: float = 7840.0
    poisson_ratio: float = 0.3

    def __post_init__(self):
        check_positive("material.youngs_modulus", self.youngs_modulus, "Pa")
        check_positive("material.density", self.density, "kg/m^3")
        check_range("material.poisson_ratio", self.poisson_ratio, -1.0, 0.5, lo_open=True, hi_open=True)

    def elasticity(self) -> np.ndarray:
        """6x6 isotropic D (Voigt order 11, 22, 33, 12/13/23 engineering shear last three)."""
        E, nu = self.youngs_modulus, self.poisson_ratio
        lam = E * nu / ((1 + nu) * (1 - 2 * nu))
        mu = E / (2 * (1 + nu))
        D = np.zeros((6, 6))
        D[:3, :3] = lam
        D[[0, 1, 2], [0, 1, 2]] += 2 * mu
        D[[3, 4, 5], [3, 4, 5]] = mu
        return D


STEEL_CH3 = Material(210e9, 7840.0, 0.3)  # Sec. 3.3.4, 3.4.5
DISC_CH4 = Material(212e9, 8330.0, 0.3)  # Sec. 4.3 (updated on the measured (3,0) mode)


def _check_count(name: str, value, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ParameterError(name, value, f"must be an integer >= {minimum}")
    return int(value)


def _check_ring(prefix: str, body) -> None:
    """Thickness, radii and element counts of an annular body (at least 3 elements around)."""
    check_positive(f"{prefix}.thickness", body.thickness, "m")
    if not body.outer_radius > body.inner_radius:
        raise ParameterError(
            f"{prefix}.inner_radius", body.inner_radius, f"must be < outer_radius = {body.outer_radius!r} m"
        )
    _check_count(f"{prefix}.radial_elements", body.radial_elements, 1)
    _check_count(f"{prefix}.thickness_elements", body.thickness_elements, 1)
    _check_count(f"{prefix}.circumferential_elements", body.circumferential_elements, 3)


@dataclass(frozen=True)
class AnnularDisc:
    """Plain annular disc (Sec. 3.3.2); ``z`` runs from 0 (back) to ``thickness`` (pin side)."""

    outer_radius: float = 0.150
    inner_radius: float = 0.0114
    thickness: float = 0.020
    radial_elements: int = 10
    circumferential_elements: int = 120
    thickness_elements: int = 4
    boundary: str = "clamped_bore"

    def __post_init__(self):
        check_positive("disc.inner_radius", self.inner_radius, "m")
        _check_ring("disc", self)
        if self.boundary not in ("clamped_bore", "free"):
            raise ParameterError("disc.boundary", self.boundary, "must be 'clamped_bore' or 'free'")


@dataclass(frozen=True)
class Tophat:
    """Annular disc on a cylinder (Sec. 3.4.2), clamped at the cylinder's far end.

    The disc spans r in [inner_radius, outer_radius], z in [0, thickness]; the cylinder wall
    (same thickness) spans r in [inner_radius, inner_radius + thickness] and
    z in [thickness - cylinder_length, thickness]: ``cylinder_length`` is the overall height
    and the disc's innermost ``thickness`` sits on the cylinder. The thesis does not draw
    this; of four readings tried (cylinder inside / under the bore, length with / without
    the disc) this one reproduces Table 3.4 to 0.1 % (docs/fe_models.md, tests/test_fe_tables.py).
    """

    outer_radius: float = 0.123
    inner_radius: float = 0.066
    thickness: float = 0.006
    cylinder_length: float = 0.03
    radial_elements: int = 5
    circumferential_elements: int = 120
    thickness_elements: int = 4
    cylinder_element_length: float = 0.006
    boundary: str = "clamped_cylinder_end"

    def __post_init__(self):
        check_positive("tophat.cylinder_length", self.cylinder_length, "m")
        check_positive("tophat.cylinder_element_length", self.cylinder_element_length, "m")
        _check_ring("tophat", self)
        if not self.outer_radius > self.inner_radius + self.thickness:
            raise ParameterError(
                "tophat.thickness",
                self.thickness,
                "the disc must reach beyond the cylinder wall: need "
                f"inner_radius + thickness < outer_radius = {self.outer_radius!r} m",
            )
        if not self.cylinder_length > self.thickness:
            raise ParameterError(
                "tophat.cylinder_length",
                self.cylinder_length,
                f"must exceed the thickness {self.thickness!r} m (it includes the disc)",
            )
        if self.boundary not in ("clamped_cylinder_end", "free"):
            raise ParameterError("tophat.boundary", self.boundary, "must be 'clamped_cylinder_end' or 'free'")


@dataclass(frozen=True, eq=False)
class Section:
    """Structured Q8 mesh of an r-z cross-section.

    ``nodes`` (N, 2) [m] (r, z); ``elements`` (E, 8) node indices in Q8 order (corners
    anticlockwise from (-1,-1), then mid-sides bottom, right, top, left); ``keys`` (N, 2)
    half-indices into ``r_grid`` / ``z_grid`` (element boundaries refined by mid-points);
    ``fixed`` node indices whose three displacements are zero; ``part`` per element
    ('disc' or 'cylinder'); ``circumferential_elements`` for the 3D revolve.
    """

    nodes: np.ndarray
    elements: np.ndarray
    keys: np.ndarray
    r_grid: np.ndarray
    z_grid: np.ndarray
    fixed: np.ndarray
    part: tuple
    circumferential_elements: int
    disc_midplane_z: float
    cylinder_midsurface_r: float | None
    boundary: str

    @property
    def n_nodes(self) -> int:
        return int(self.nodes.shape[0])

    def line(self, coordinate: str, value: float, lo: float = -np.inf, hi: float = np.inf) -> np.ndarray:
        """Node indices on r = value (coordinate 'r') or z = value ('z'), sorted along the line."""
        col, other = (0, 1) if coordinate == "r" else (1, 0)
        sel = np.flatnonzero(
            (np.abs(self.nodes[:, col] - value) < 1e-12)
            & (self.nodes[:, other] >= lo - 1e-12)
            & (self.nodes[:, other] <= hi + 1e-12)
        )
        if sel.size == 0:
            raise ParameterError(f"section.line.{coordinate}", value, "no mesh nodes on this line")
        return sel[np.argsort(self.nodes[sel, other])]


def _build(r_edges, z_edges, solid, part_of, fixed_rule, n_circ, mid_z, cyl_r, boundary) -> Section:
    r_edges = np.asarray(r_edges, float)
    z_edges = np.asarray(z_edges, float)
    r_grid = np.empty(2 * r_edges.size - 1)
    r_grid[0::2], r_grid[1::2] = r_edges, 0.5 * (r_edges[:-1] + r_edges[1:])
    z_grid = np.empty(2 * z_edges.size - 1)
    z_grid[0::2], z_grid[1::2] = z_edges, 0.5 * (z_edges[:-1] + z_edges[1:])
    index: dict[tuple[int, int], int] = {}
    elements, parts = [], []
    local = ((0, 0), (2, 0), (2, 2), (0, 2), (1, 0), (2, 1), (1, 2), (0, 1))
    for i in range(r_edges.size - 1):
        for j in range(z_edges.size - 1):
            if not solid(i, j):
                continue
            conn = []
            for a, b in local:
                key = (2 * i + a, 2 * j + b)
                conn.append(index.setdefault(key, len(index)))
            elements.append(conn)
            parts.append(part_of(i, j))
    keys = np.array(sorted(index, key=index.get), int)
    nodes = np.column_stack([r_grid[keys[:, 0]], z_grid[keys[:, 1]]])
    fixed = np.flatnonzero([fixed_rule(k) for k in keys]) if boundary != "free" else np.zeros(0, int)
    return Section(
        nodes, np.array(elements, int), keys, r_grid, z_grid, fixed, tuple(parts), n_circ, mid_z, cyl_r, boundary
    )


def disc_section(disc: AnnularDisc) -> Section:
    """Cross-section mesh of a plain annular disc; with ``disc.boundary`` "clamped" the bore
    (all nodes at r = inner_radius) is fixed, with "free" no node is.

    Parameters
    ----------
    disc : AnnularDisc
        Radii, thickness [m], element counts and boundary.

    Returns
    -------
    Section
    """
    r = np.linspace(disc.inner_radius, disc.outer_radius, disc.radial_elements + 1)
    z = np.linspace(0.0, disc.thickness, disc.thickness_elements + 1)
    return _build(
        r,
        z,
        lambda i, j: True,
        lambda i, j: "disc",
        lambda k: k[0] == 0,
        disc.circumferential_elements,
        0.5 * disc.thickness,
        None,
        disc.boundary,
    )


def tophat_section(top: Tophat) -> Section:
    """Cross-section mesh of the tophat: cylinder column + disc arm, clamped at the far end.

    Parameters
    ----------
    top : Tophat
        Radii, thickness, cylinder length [m], element sizes and boundary.

    Returns
    -------
    Section
    """
    t, ne = top.thickness, top.thickness_elements
    below = top.cylinder_length - t
    n_cyl = max(1, int(round(below / top.cylinder_element_length)))
    r = np.concatenate(
        [
            np.linspace(top.inner_radius, top.inner_radius + t, ne + 1),
            np.linspace(top.inner_radius + t, top.outer_radius, top.radial_elements + 1)[1:],
        ]
    )
    z = np.concatenate([np.linspace(-below, 0.0, n_cyl + 1), np.linspace(0.0, t, ne + 1)[1:]])
    return _build(
        r,
        z,
        lambda i, j: i < ne or j >= n_cyl,
        lambda i, j: "cylinder" if i < ne else "disc",
        lambda k: k[1] == 0,
        top.circumferential_elements,
        0.5 * t,
        top.inner_radius + 0.5 * t,
        top.boundary,
    )


TABLE_3_1_DISC = AnnularDisc()  # Sec. 3.3.4 (radii, see module docstring)
CH4_DISC = AnnularDisc(radial_elements=16)  # Sec. 4.2.1 / 4.3 (with DISC_CH4)
# Tables 3.2-3.4: the thesis names cylinder lengths 0.03 / 0.06 / 0.09 m. Overall heights
# (cylinder below the disc 0.028 k m + disc 0.006 m) of 0.034 / 0.062 / 0.090 m reproduce all
# listed frequencies to 0.14 %; the nominal 0.03 / 0.06 give errors up to 6.6 % / 3.1 %.
# Each optimum is sharp (+-0.5 mm moves the worst mode by > 0.5 %); docs/fe_models.md.
THESIS_TOPHATS = {
    "3.2": Tophat(cylinder_length=0.034),
    "3.3": Tophat(cylinder_length=0.062),
    "3.4": Tophat(cylinder_length=0.090),
}


@dataclass(frozen=True)
class PinModel:
    """The pin of Sec. 4.2.2 / 4.3: 13 x 13 mm, 155 mm from the chuck to the free end,
    E 241 GPa, rho 7843 (Sec. 4.3), 38 x 6 x 6 hex20. ``chuck_length`` [m]: length of the
    jaw contact lines inside the chuck (not in the thesis). The second bending pair rises
    with it and saturates at ~2631 Hz (5 mm: 2166, 15 mm: 2561, 30 mm: 2629, 60 mm: 2631 Hz);
    the default 30 mm is on the plateau, 0.6 % below the measured 2645 Hz that the thesis
    updated its pin on (Sec. 7.2)."""

    length: float = 0.155
    width: float = 0.013
    depth: float = 0.013
    chuck_length: float = 0.03
    length_elements: int = 38
    width_elements: int = 6
    depth_elements: int = 6
    material: Material = Material(241e9, 7843.0, 0.3)

    def __post_init__(self):
        for name in ("length", "width", "depth", "chuck_length"):
            check_positive(f"pin.{name}", getattr(self, name), "m")
        for name in ("length_elements", "width_elements", "depth_elements"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 2 or (name != "length_elements" and v % 2):
                raise ParameterError(
                    f"pin.{name}",
                    v,
                    "must be an integer >= 2 (even across the section, "
                    "so that the contact lines and the axis are node lines)",
                )
