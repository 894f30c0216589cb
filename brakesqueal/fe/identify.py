"""Mode identification by nodal variables (thesis Sec. 3.3.3, 3.3.5, 3.4.3, 3.4.6.3).

From a mode's cross-section amplitudes (U_r, U_theta, U_z) and its Fourier order n:
* ND_r, ND_theta, ND_z: nodal diameters = n in each direction that moves, "-" for
  "no motion in that direction" (at n = 0 the axisymmetric and the torsional motion
  decouple, Sec. 3.3.5.2; at the plain disc's mid-plane in- and out-of-plane decouple,
  Sec. 3.3.5.3);
* NC_r, NC_theta, NC_z: nodal circles = sign changes of U along the disc's mid-plane
  (the whole radius, for the tophat from the cylinder's inner face to the rim);
* NR_r, NR_theta, NR_z: nodal rings = sign changes along the cylinder's mid-surface
  (clamped end to the top of the disc).
  The thesis does not say where its lines run; of 27 placements tried on Table 3.4 these
  two fit it best (docs/fe_models.md: mismatch counts per variable);
* NCR_theta, NRR_theta: the same for the rotation about the theta axis,
  omega_theta = (dU_r/dz - dU_z/dr) / 2, along the disc and the cylinder lines.
"No motion" means max |value on the line| <= ``NO_MOTION`` x max |U| of the whole mode;
values below ``ZERO_BAND`` x the line's maximum are skipped when counting sign changes
(so the clamped end and round-off never count as a node).
The primary set of Sec. 3.4.6.3 is (Fourier order, NC_theta, NC_z, NR_r, NCR_theta, NRR_theta).
"""

from __future__ import annotations

import numpy as np

from .fourier import SectionModes, q8_shape
from .geometry import Section

__all__ = [
    "NO_MOTION",
    "ZERO_BAND",
    "DISC_VARIABLES",
    "TOPHAT_VARIABLES",
    "PRIMARY_SET",
    "section_gradient",
    "nodal_variables",
    "identify",
    "fourier_order_of",
    "primary_key",
]

NO_MOTION = 1e-6
ZERO_BAND = 1e-3
DISC_VARIABLES = ("ND_r", "NC_r", "ND_theta", "NC_theta", "ND_z", "NC_z")  # Table 3.1 order
TOPHAT_VARIABLES = (
    "ND_r",
    "ND_theta",
    "ND_z",
    "NC_r",
    "NC_theta",
    "NC_z",
    "NR_r",
    "NR_theta",
    "NR_z",
    "NCR_theta",
    "NRR_theta",
)  # Tables 3.2-3.4 order
PRIMARY_SET = ("order", "NC_theta", "NC_z", "NR_r", "NCR_theta", "NRR_theta")

_LOCAL = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [0, -1], [1, 0], [0, 1], [-1, 0]], float)


def section_gradient(section: Section, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nodal-averaged dU/dr, dU/dz (N, 3) of section amplitudes U (N, 3) (Q8 derivatives
    evaluated at each element's own nodes).

    Parameters
    ----------
    section : Section
        The r-z cross-section mesh [m] (N nodes).
    U : ndarray, shape (N, 3)
        Section amplitudes (U_r, U_theta, U_z).

    Returns
    -------
    dU_dr, dU_dz : ndarray, shape (N, 3)
        Nodal-averaged derivatives [1/m times the unit of ``U``].
    """
    _, dxi, deta = q8_shape(_LOCAL[:, 0], _LOCAL[:, 1])  # (8 points, 8 functions)
    X = section.nodes[section.elements]  # (E, 8, 2)
    Ue = U[section.elements]  # (E, 8, 3)
    J = np.stack([np.einsum("pk,ekd->epd", dxi, X), np.einsum("pk,ekd->epd", deta, X)], axis=2)
    det = J[..., 0, 0] * J[..., 1, 1] - J[..., 0, 1] * J[..., 1, 0]
    dUxi = np.einsum("pk,ekc->epc", dxi, Ue)
    dUeta = np.einsum("pk,ekc->epc", deta, Ue)
    dr = (J[..., 1, 1, None] * dUxi - J[..., 0, 1, None] * dUeta) / det[..., None]
    dz = (-J[..., 1, 0, None] * dUxi + J[..., 0, 0, None] * dUeta) / det[..., None]
    sr = np.zeros_like(U)
    sz = np.zeros_like(U)
    cnt = np.zeros(U.shape[0])
    np.add.at(sr, section.elements, dr)
    np.add.at(sz, section.elements, dz)
    np.add.at(cnt, section.elements, 1.0)
    return sr / cnt[:, None], sz / cnt[:, None]


def _count(values: np.ndarray, scale: float):
    """'-' if the line does not move, else the number of sign changes."""
    peak = np.max(np.abs(values))
    if peak <= NO_MOTION * scale:
        return "-"
    v = values[np.abs(values) > ZERO_BAND * peak]
    return int(np.count_nonzero(np.sign(v[1:]) != np.sign(v[:-1])))


def nodal_variables(section: Section, order: int, U: np.ndarray) -> dict:
    """The nodal variables of one mode (module docstring); keys of TOPHAT_VARIABLES
    (the NR / NRR ones only if the section has a cylinder) plus 'order'.

    Parameters
    ----------
    section : Section
        The r-z cross-section mesh [m].
    order : int
        The mode's Fourier order.
    U : ndarray, shape (N, 3)
        The mode's section amplitudes.

    Returns
    -------
    dict
        ND_*, NC_*, NCR_theta (and NR_*, NRR_theta) counts, '-' for a component without motion.
    """
    scale = np.max(np.abs(U))
    zc = section.disc_midplane_z
    rc = section.cylinder_midsurface_r
    disc = section.line("z", zc)
    dUr, dUz = section_gradient(section, U)
    rot = 0.5 * (dUz[:, 0] - dUr[:, 2])
    out: dict = {"order": int(order)}
    for c, name in enumerate(("r", "theta", "z")):
        nc = _count(U[disc, c], scale)
        out[f"ND_{name}"] = "-" if nc == "-" else int(order)
        out[f"NC_{name}"] = nc
    rot_scale = scale / _length(section)  # a rotation of "no motion" size
    out["NCR_theta"] = _count(rot[disc], rot_scale)
    if rc is not None:
        cyl = section.line("r", rc)
        for c, name in enumerate(("r", "theta", "z")):
            out[f"NR_{name}"] = _count(U[cyl, c], scale)
        out["NRR_theta"] = _count(rot[cyl], rot_scale)
    return out


def _length(section: Section) -> float:
    """A length scale of the section (its larger extent) for judging rotations."""
    ext = np.ptp(section.nodes, axis=0)
    return float(np.max(ext))


def identify(modes: SectionModes) -> list[dict]:
    """Nodal variables of every mode, with 'mode' (1-based) and 'frequency_hz'.

    Parameters
    ----------
    modes : SectionModes
        Fourier-path modes.

    Returns
    -------
    list of dict
        One row per mode (:func:`nodal_variables` plus 'mode' and 'frequency_hz' [Hz]).
    """
    rows = []
    for k in range(modes.n_modes):
        row = {"mode": k + 1, "frequency_hz": float(modes.frequencies_hz[k])}
        row.update(nodal_variables(modes.section, int(modes.order[k]), modes.shapes[k]))
        rows.append(row)
    return rows


def fourier_order_of(row: dict) -> int:
    """Fourier order from a table row (Sec. 3.3.5.1-2: the common ND, 0 if any ND is 0 or '-').

    Parameters
    ----------
    row : dict
        A table row with ND_* entries.

    Returns
    -------
    int
    """
    nds = [row[k] for k in ("ND_r", "ND_theta", "ND_z") if k in row and row[k] != "-"]
    return 0 if not nds or min(nds) == 0 else int(max(nds))


def primary_key(row: dict) -> tuple:
    """The reduced primary set of Sec. 3.4.6.3 as a tuple (missing variables as '-').

    Parameters
    ----------
    row : dict
        A table row.

    Returns
    -------
    tuple
        The values of PRIMARY_SET.
    """
    return tuple(row.get(k, "-") for k in PRIMARY_SET)
