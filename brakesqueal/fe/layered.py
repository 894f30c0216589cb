"""Two-layer hex20 bodies (the pad's friction material bonded to its steel backplate): the element
integrals of :func:`.solid._assemble` (eq. 4.1) with per-element Lame parameters and density."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sparse
from skfem import Basis, ElementHexS2
from skfem.models.elasticity import lame_parameters

from .geometry import Material
from .solid import SolidModel, _coo

__all__ = ["assemble_layers"]


def assemble_layers(mesh, friction: Material, backplate: Material, tf: float) -> SolidModel:
    """K, M of eq. (4.1) of a two-layer body, each element with its layer's material.

    Parameters
    ----------
    mesh : skfem.MeshHex2
        The body; local z from the friction face.
    friction, backplate : Material
        The materials of the elements whose centre lies below / above z = ``tf``.
    tf : float
        Height of the layer interface [m].

    Returns
    -------
    SolidModel
        Free (no fixed DOFs).
    """
    scalar = Basis(mesh, ElementHexS2(), intorder=4)
    zc = mesh.p[2][mesh.t].mean(axis=0)
    fric = zc < tf
    lf, mf = lame_parameters(friction.youngs_modulus, friction.poisson_ratio)
    lb, mb = lame_parameters(backplate.youngs_modulus, backplate.poisson_ratio)
    lam = np.where(fric, lf, lb)[:, None, None]
    mu = np.where(fric, mf, mb)[:, None, None]
    rho = np.where(fric, friction.density, backplate.density)[:, None, None]
    nel, nloc = scalar.nelems, scalar.Nbfun
    w = np.sqrt(np.asarray(scalar.dx))
    G = np.empty((nel, w.shape[1], 3, nloc))
    V = np.empty((nel, w.shape[1], nloc))
    for i, b in enumerate(scalar.basis):
        G[:, :, :, i] = np.moveaxis(np.asarray(b[0].grad), 0, -1) * w[..., None]
        V[:, :, i] = np.asarray(b[0]) * w
    G = G.reshape(nel, -1, 3 * nloc)
    H = np.matmul(G.transpose(0, 2, 1), np.ascontiguousarray(G)).reshape(nel, 3, nloc, 3, nloc)
    lap = mu * (H[:, 0, :, 0] + H[:, 1, :, 1] + H[:, 2, :, 2])
    Ke = np.empty_like(H)
    for c in range(3):
        for d in range(3):
            Ke[:, c, :, d, :] = lam * H[:, c, :, d, :] + mu * H[:, d, :, c, :] + (lap if c == d else 0.0)
    edofs = (3 * scalar.element_dofs.T[:, None, :] + np.arange(3)[None, :, None]).astype(np.int32)
    n = 3 * scalar.N
    K = _coo(Ke.reshape(nel, 3 * nloc, 3 * nloc), edofs.reshape(nel, -1), n)
    Me = rho * np.matmul(V.transpose(0, 2, 1), V)
    M = sparse.csr_matrix((n, n))
    for c in range(3):
        M = M + _coo(Me, edofs[:, c], n)
    comp = np.tile(np.arange(3), scalar.N)
    return SolidModel(scalar, K, M, np.zeros(0, int), comp, np.repeat(scalar.doflocs, 3, axis=1))
