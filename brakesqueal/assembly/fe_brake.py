"""A large sparse brake model in physical coordinates: the Ch. 4 disc and pin as 3D hex20 FE
models (:mod:`brakesqueal.fe.solid`) joined by a line contact, as the speed matrices of the QEP
form (:mod:`brakesqueal.analysis.qep`). It is the test and benchmark case of the sparse solvers,
built like an exported industrial model: no modal reduction anywhere.

Geometry: the disc (:data:`~brakesqueal.fe.geometry.CH4_DISC`, clamped bore, pin side z = h)
and the pin (:class:`~brakesqueal.fe.solid.PinModel`, clamped in the chuck) stand at theta = 0
with the pin's axis x along -z (tip face x = L on the disc surface z = h), its y along the
sliding direction (global y) and its z along the radius. The contact line is the tip face's
centre line y = 0 (its 2 d_e + 1 nodes across the depth, d_e the depth elements), at radius
r_c + z. Each node h is a spring-damper of the contact law (eqs. 4.12-4.15) with
delta_h = u_z(disc at the point) + u_x(pin node), s_h = u_y(disc at the point) - u_y(pin node)
(the disc's displacement interpolated by its hex20 shape functions at the point) and weights
of the trapezoidal rule over the line: the contact matrices of
:func:`~brakesqueal.components.contact.contact_matrices` with sparse Wn, Vt. The inclination
of the thesis's pin (8 deg, corner contact) is not modelled: the pin stands upright.

Matrices: M = blkdiag(M_disc, M_pin); D1 = beta blkdiag(K_disc, K_pin) + C_c (stiffness-
proportional damping, zeta_ref at f_ref); K1 = blkdiag(K_disc, K_pin) + K_c(mu = 0);
KR = mu Vt^T diag(k_n) Wn; DR = Vt^T diag(P0 dmu/dV / r) Vt with P0 = N / nodes (friction
slope, V0 = W r). No rotation terms: the disc's gyroscopic and centrifugal terms in physical
coordinates need an Eulerian (ALE) description that the FE module does not have.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sparse

from ..errors import ParameterError, check_positive
from ..fe.geometry import CH4_DISC, DISC_CH4, disc_section
from ..fe.solid import PinModel, pin_model, revolve

__all__ = ["FeBrake", "fe_brake_matrices"]


@dataclass(frozen=True)
class FeBrake:
    """Mesh and contact settings of the FE brake (module docstring). Defaults: the Ch. 4 disc
    with ``circumferential_elements`` rings and the Ch. 4 pin; contact values of
    scenarios/fig5_5_tuned.toml: 2.9e9 N/m per m, 19e3 N s/m per m, mu 0.15 and
    ``friction_slope`` = dmu/dV of its friction law at V = 1 (-1.3674e-4), static load 49 N.
    ``zeta_ref`` at ``f_ref_hz``: stiffness-proportional damping (chosen: 0.2 % at 2.5 kHz,
    within the 0.1-0.5 % that the thesis's modal tests show for the disc's modes)."""

    radial_elements: int = 16
    circumferential_elements: int = 120
    thickness_elements: int = 4
    pin_length_elements: int = 38
    pin_section_elements: int = 6
    contact_radius: float = 0.12
    normal_stiffness_per_length: float = 2.9e9
    normal_damping_per_length: float = 19e3
    friction_coefficient: float = 0.15
    friction_slope: float = -1.3674e-4
    static_load: float = 49.0
    zeta_ref: float = 0.002
    f_ref_hz: float = 2500.0

    def __post_init__(self):
        for name in ("contact_radius", "normal_stiffness_per_length", "f_ref_hz", "static_load"):
            check_positive(f"fe_brake.{name}", getattr(self, name))
        if not CH4_DISC.inner_radius + 0.0065 < self.contact_radius < CH4_DISC.outer_radius - 0.0065:
            raise ParameterError(
                "fe_brake.contact_radius", self.contact_radius, "must put the pin's face inside the disc's annulus"
            )


def _free(model):
    return np.setdiff1d(np.arange(model.n_dofs), model.fixed)


def _pin_line(pm, pin: PinModel, free):
    """(x-DOF, y-DOF, z coordinate) of the pin's contact-line nodes in the free numbering."""
    locs, comp = pm.doflocs, pm.component
    on = (np.abs(locs[0] - pin.length) < 1e-12) & (np.abs(locs[1]) < 1e-12)
    pos = np.full(pm.n_dofs, -1)
    pos[free] = np.arange(free.size)
    zs = np.unique(np.round(locs[2, on], 12))
    ix, iy = [], []
    for z in zs:
        at = on & (np.abs(locs[2] - z) < 1e-12)
        ix.append(pos[np.flatnonzero(at & (comp == 0))[0]])
        iy.append(pos[np.flatnonzero(at & (comp == 1))[0]])
    return np.array(ix), np.array(iy), zs


def _disc_rows(dm, points, free):
    """(z rows, y rows): the disc's displacement components at ``points`` (3, P) per free DOF:
    the scalar hex20 basis' values at the points on the columns 3 p + c of component c (the
    numbering of :class:`~brakesqueal.fe.solid.SolidModel`)."""
    S = dm.scalar.probes(points).tocoo()
    n = dm.n_dofs

    def rows(c):
        return sparse.csr_matrix((S.data, (S.row, 3 * S.col + c)), shape=(S.shape[0], n))[:, free]

    return rows(2), rows(1)


def fe_brake_matrices(cfg: FeBrake = FeBrake()) -> dict:
    """The FE brake's matrices (module docstring) as scipy CSR: M, D1, DR, K1, KR.

    Parameters
    ----------
    cfg : FeBrake
        Mesh and contact settings.

    Returns
    -------
    dict
        Name -> sparse matrix; 'n_disc_dofs', 'n_pin_dofs' (ints).
    """
    disc = dataclasses.replace(
        CH4_DISC,
        radial_elements=cfg.radial_elements,
        circumferential_elements=cfg.circumferential_elements,
        thickness_elements=cfg.thickness_elements,
    )
    pin = PinModel(
        length_elements=cfg.pin_length_elements,
        width_elements=cfg.pin_section_elements,
        depth_elements=cfg.pin_section_elements,
    )
    dm, pm = revolve(disc_section(disc), DISC_CH4), pin_model(pin)
    fd, fp = _free(dm), _free(pm)
    nd, npn = fd.size, fp.size
    Kd, Md = dm.K[fd][:, fd], dm.M[fd][:, fd]
    Kp, Mp = pm.K[fp][:, fp], pm.M[fp][:, fp]
    ix, iy, zs = _pin_line(pm, pin, fp)
    nc = zs.size
    radii = cfg.contact_radius + zs
    pts = np.stack([radii, np.zeros(nc), np.full(nc, disc.thickness)])
    Rz, Ry = _disc_rows(dm, pts, fd)
    rows = np.arange(nc)
    Pn = sparse.csr_matrix((np.ones(nc), (rows, ix)), shape=(nc, npn))
    Pt = sparse.csr_matrix((-np.ones(nc), (rows, iy)), shape=(nc, npn))
    Wn = sparse.hstack([Rz, Pn]).tocsr()
    Vt = sparse.hstack([Ry, Pt]).tocsr()
    w = np.full(nc, zs[1] - zs[0])
    w[[0, -1]] *= 0.5  # trapezoidal rule over the line
    kn, cn = cfg.normal_stiffness_per_length * w, cfg.normal_damping_per_length * w
    mu = cfg.friction_coefficient
    Ks = sparse.block_diag([Kd, Kp]).tocsr()
    beta = 2.0 * cfg.zeta_ref / (2 * np.pi * cfg.f_ref_hz)
    p0 = cfg.static_load / nc
    dr = p0 * cfg.friction_slope / radii
    out = {
        "M": sparse.block_diag([Md, Mp]).tocsr(),
        "D1": (beta * Ks + (Wn + mu * Vt).T @ sparse.diags(cn) @ Wn).tocsr(),
        "K1": (Ks + Wn.T @ sparse.diags(kn) @ Wn).tocsr(),
        "KR": (mu * (Vt.T @ sparse.diags(kn) @ Wn)).tocsr(),
        "DR": (Vt.T @ sparse.diags(dr) @ Vt).tocsr(),
        "n_disc_dofs": int(nd),
        "n_pin_dofs": int(npn),
    }
    return out
