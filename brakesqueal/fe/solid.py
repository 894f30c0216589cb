"""Full 3D models with 20-node serendipity hexahedra (scikit-fem ``ElementHexS2``), eq. (4.1):
    [K] {x} = omega^2 [M] {x},  K = int eps(u) : C : eps(v),  M = int rho u . v,
solved by sparse shift-invert Lanczos (scipy ``eigsh``, a shift next to 0 so that rigid-body
modes of an axially free pin are found too; the factorisation is scipy's default SuperLU), or
for large models by the backends and the block method of :mod:`.eigen`.

* bodies of revolution: the r-z cross-section (:mod:`.geometry`) revolved into
  ``circumferential_elements`` rings; the geometry is quadratic (27-node ``MeshHex2``
  mapping with the mid-nodes moved onto the circles), so the only difference from the
  Fourier path is the quadratic interpolation in theta;
* the pin (Sec. 4.2.2, Fig. 4.3-4.4): a 13 x 13 mm bar, 38 x 6 x 6 elements by default,
  x from -chuck_length (inside the chuck) to ``length`` (tip face), with the normal
  displacement suppressed at every node on the four jaw contact lines (the face
  centre-lines inside the chuck) and free axially. The jaw length is not given in the
  thesis; see :class:`PinModel`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sparse
import scipy.sparse.linalg as spla
from skfem import Basis, ElementHexS2, ElementVector, MeshHex1, MeshHex2
from skfem.models.elasticity import lame_parameters

from .._threads import blas_threads
from ..errors import NumericalError, ParameterError
from .eigen import EigenSolver, shift_invert_modes, start_vector
from .geometry import Material, PinModel, Section

__all__ = [
    "SolidModel",
    "SolidModes",
    "PinModel",
    "revolve",
    "pin_model",
    "solve_solid",
    "fourier_orders",
    "cylindrical",
]


@dataclass(frozen=True, eq=False)
class SolidModel:
    """Assembled 3D model: ``scalar`` (the scikit-fem scalar hex20 basis), ``K``, ``M`` (sparse
    CSR), ``fixed`` DOFs, ``component`` (0, 1, 2 = x, y, z) and location ``doflocs`` (3, ndof)
    of every DOF. DOF numbering: 3 p + c for point p of ``scalar`` (its nodes, then its edge
    mid-nodes) and component c, the numbering of scikit-fem's ``ElementVector(ElementHexS2())``."""

    scalar: Basis
    K: object
    M: object
    fixed: np.ndarray
    component: np.ndarray
    doflocs: np.ndarray
    n_circ: int = 0

    @property
    def n_dofs(self) -> int:
        return int(self.K.shape[0])

    @property
    def groups(self) -> np.ndarray:
        """(3, P) global DOF of component c at point p."""
        return 3 * np.arange(self.scalar.N)[None, :] + np.arange(3)[:, None]

    def vector_basis(self) -> Basis:
        """scikit-fem's vector basis on the same mesh and quadrature (same DOF numbering;
        built on demand: ~0.5 GB for the Ch. 4 disc)."""
        return Basis(self.scalar.mesh, ElementVector(ElementHexS2()), quadrature=self.scalar.quadrature)


@dataclass(frozen=True, eq=False)
class SolidModes:
    """Eigen-solution: ``frequencies_hz`` (k,), mass-normalised ``shapes`` (k, ndof)."""

    model: SolidModel
    frequencies_hz: np.ndarray
    shapes: np.ndarray


def _coo(blocks: np.ndarray, dofs: np.ndarray, n: int):
    """CSR matrix from element blocks (nel, 60, 60) on element DOFs (nel, 60) (int32 COO)."""
    rows = np.broadcast_to(dofs[:, :, None], blocks.shape).ravel()
    cols = np.broadcast_to(dofs[:, None, :], blocks.shape).ravel()
    A = sparse.coo_matrix((blocks.ravel(), (rows, cols)), shape=(n, n)).tocsr()
    A.sum_duplicates()
    return A


def _assemble(mesh, material: Material, fixed_rule) -> SolidModel:
    """K and M of eq. (4.1) from the scalar hex20 basis, all element matrices at once (with
    G_ai = d_a phi_i sqrt(dx) per quadrature point, H = G^T G batched over the elements):
    K[(c,i),(d,j)] = int lam d_c phi_i d_d phi_j + mu d_d phi_i d_c phi_j + mu delta_cd grad phi_i . grad phi_j,
    M[(c,i),(d,j)] = delta_cd int rho phi_i phi_j (scikit-fem's linear_elasticity and vector
    mass on the same quadrature to rounding)."""
    scalar = Basis(mesh, ElementHexS2(), intorder=4)
    lam, mu = lame_parameters(material.youngs_modulus, material.poisson_ratio)
    nel, nloc = scalar.nelems, scalar.Nbfun
    w = np.sqrt(np.asarray(scalar.dx))  # (nel, nq), positive Jacobians
    G = np.empty((nel, w.shape[1], 3, nloc))
    V = np.empty((nel, w.shape[1], nloc))
    for i, b in enumerate(scalar.basis):
        G[:, :, :, i] = np.moveaxis(np.asarray(b[0].grad), 0, -1) * w[..., None]
        V[:, :, i] = np.asarray(b[0]) * w
    G = G.reshape(nel, -1, 3 * nloc)  # rows (q), columns (a, i)
    H = np.matmul(G.transpose(0, 2, 1), np.ascontiguousarray(G)).reshape(nel, 3, nloc, 3, nloc)
    del G
    lap = mu * (H[:, 0, :, 0] + H[:, 1, :, 1] + H[:, 2, :, 2])
    Ke = np.empty_like(H)
    for c in range(3):  # block by block: a strided 5D transpose costs several times more
        for d in range(3):
            Ke[:, c, :, d, :] = lam * H[:, c, :, d, :] + mu * H[:, d, :, c, :] + (lap if c == d else 0.0)
    del H
    edofs = (3 * scalar.element_dofs.T[:, None, :] + np.arange(3)[None, :, None]).astype(np.int32)
    n = 3 * scalar.N
    K = _coo(Ke.reshape(nel, 3 * nloc, 3 * nloc), edofs.reshape(nel, -1), n)
    del Ke
    Me = material.density * np.matmul(V.transpose(0, 2, 1), V)  # (nel, 20, 20)
    M = sparse.csr_matrix((n, n))
    for c in range(3):
        M = M + _coo(Me, edofs[:, c], n)
    K.eliminate_zeros()
    comp = np.tile(np.arange(3), scalar.N)
    locs = np.repeat(scalar.doflocs, 3, axis=1)
    fixed = np.flatnonzero(fixed_rule(locs, comp))
    return SolidModel(scalar, K, M, fixed, comp, locs)


def revolve(section: Section, material: Material) -> SolidModel:
    """The 3D hex20 model of a body of revolution from its cross-section mesh.

    Parameters
    ----------
    section : Section
        The r-z cross-section mesh [m] (its corner nodes, circumferential element count and
        boundary are used).
    material : Material
        Elasticity and density.

    Returns
    -------
    SolidModel
        Assembled sparse K [N/m] and M [kg] with the section's boundary as fixed DOFs.
    """
    nt = section.circumferential_elements
    corner = section.keys[:, 0] % 2 == 0
    corner &= section.keys[:, 1] % 2 == 0
    cid = -np.ones(section.n_nodes, int)
    cid[corner] = np.arange(np.count_nonzero(corner))
    rz = section.nodes[corner]
    th = 2 * np.pi * np.arange(nt) / nt
    p = np.stack(
        [np.outer(np.cos(th), rz[:, 0]).ravel(), np.outer(np.sin(th), rz[:, 0]).ravel(), np.tile(rz[:, 1], nt)]
    )
    nc = rz.shape[0]
    q = section.elements[:, :4]  # corners: (i,j), (i+1,j), (i+1,j+1), (i,j+1)
    c00, c10, c11, c01 = (cid[q[:, k]] for k in range(4))
    t = []
    for j in range(nt):
        a, b = j * nc, ((j + 1) % nt) * nc
        # skfem hex vertex order: (0,0,0) (0,0,1) (0,1,0) (1,0,0) (0,1,1) (1,0,1) (1,1,0) (1,1,1)
        # reference axes: x -> r, y -> theta, z -> z
        t.append(np.stack([a + c00, a + c01, b + c00, a + c10, b + c01, a + c11, b + c10, b + c11]))
    m1 = MeshHex1(p, np.hstack(t))
    m2 = MeshHex2.from_mesh(m1)
    X = m2.doflocs.copy()
    phi = np.mod(np.arctan2(X[1], X[0]), 2 * np.pi)
    half = np.abs(np.mod(phi / (np.pi / nt), 2) - 1) < 1e-6  # at an odd multiple of dtheta / 2
    scale = np.where(half, 1.0 / np.cos(np.pi / nt), 1.0)
    X[0] *= scale
    X[1] *= scale
    mesh = MeshHex2(X, m2.t)
    if section.boundary == "free":

        def rule(locs, comp):
            return np.zeros(locs.shape[1], bool)
    elif section.boundary == "clamped_bore":
        rb = float(section.nodes[:, 0].min())

        def rule(locs, comp):
            return np.abs(np.hypot(locs[0], locs[1]) - rb) < 1e-9
    else:
        zb = float(section.nodes[:, 1].min())

        def rule(locs, comp):
            return np.abs(locs[2] - zb) < 1e-9

    model = _assemble(mesh, material, rule)
    return SolidModel(model.scalar, model.K, model.M, model.fixed, model.component, model.doflocs, nt)


def pin_model(pin: PinModel = PinModel()) -> SolidModel:
    """3D hex20 pin with the four line contacts of the chuck (module docstring).

    Parameters
    ----------
    pin : PinModel
        Geometry [m], element counts and material of the pin and chuck.

    Returns
    -------
    SolidModel
        Assembled sparse K [N/m] and M [kg], the chuck's line contacts fixed.
    """
    total = pin.length + pin.chuck_length
    nx = pin.length_elements
    # element boundaries: the chuck front x = 0 is a node plane
    nin = max(1, int(round(nx * pin.chuck_length / total)))
    x = np.concatenate([np.linspace(-pin.chuck_length, 0.0, nin + 1), np.linspace(0.0, pin.length, nx - nin + 1)[1:]])
    y = np.linspace(-pin.width / 2, pin.width / 2, pin.width_elements + 1)
    z = np.linspace(-pin.depth / 2, pin.depth / 2, pin.depth_elements + 1)
    mesh = MeshHex1.init_tensor(x, y, z)
    w2, d2 = pin.width / 2, pin.depth / 2

    def rule(locs, comp):
        inside = locs[0] <= 1e-12
        on_y = (np.abs(np.abs(locs[1]) - w2) < 1e-12) & (np.abs(locs[2]) < 1e-12) & (comp == 1)
        on_z = (np.abs(np.abs(locs[2]) - d2) < 1e-12) & (np.abs(locs[1]) < 1e-12) & (comp == 2)
        return inside & (on_y | on_z)

    return _assemble(mesh, pin.material, rule)


def _plain(K, M, n_modes: int, sigma_hz: float):
    sigma = -np.sign(sigma_hz) * (2 * np.pi * sigma_hz) ** 2
    try:
        return spla.eigsh(K, k=n_modes, M=M, sigma=sigma, which="LM", v0=start_vector(K.shape[0]))
    except (RuntimeError, spla.ArpackError) as exc:
        raise NumericalError(f"3D eigen-solution failed: {exc}") from exc


@blas_threads()  # SuperLU's small dense supernode blocks, ARPACK's vector work (brakesqueal._threads)
def solve_solid(
    model: SolidModel, n_modes: int, sigma_hz: float = -10.0, solver: EigenSolver | None = None
) -> SolidModes:
    """Lowest ``n_modes`` eigenpairs of eq. (4.1).

    Parameters
    ----------
    model : SolidModel
        Assembled model.
    n_modes : int
        Eigenpairs (each member of a double mode counts).
    sigma_hz : float
        Shift [Hz] of the plain path (scipy's eigsh with its default SuperLU factorisation,
        shift -sign(sigma_hz) (2 pi sigma_hz)^2); with ``solver``, -(2 pi |sigma_hz|)^2.
    solver : EigenSolver, optional
        Factorisation backend and method of :mod:`.eigen` (for large models); None = plain path.

    Returns
    -------
    SolidModes
        Ascending, mass-normalised (eq. 4.2).

    Raises
    ------
    ParameterError
        ``n_modes`` not an integer in [1, free DOFs - 2].
    """
    if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) or n_modes < 1:
        raise ParameterError("solid.n_modes", n_modes, "must be an integer >= 1")
    free = np.setdiff1d(np.arange(model.n_dofs), model.fixed)
    if n_modes >= free.size - 1:
        raise ParameterError("solid.n_modes", n_modes, f"must be < {free.size - 1} (free DOFs - 1)")
    K = model.K[free][:, free]
    M = model.M[free][:, free]
    if solver is None:
        lam, vec = _plain(K.tocsc(), M.tocsc(), int(n_modes), sigma_hz)
    else:
        lam, vec = shift_invert_modes(K.tocsr(), M.tocsr(), int(n_modes), abs(sigma_hz), solver)
    idx = np.argsort(lam)
    lam, vec = np.clip(lam[idx], 0.0, None), vec[:, idx]
    shapes = np.zeros((n_modes, model.n_dofs))
    shapes[:, free] = vec.T
    mm = np.einsum("ki,ki->k", shapes, (model.M @ shapes.T).T)
    shapes /= np.sqrt(mm)[:, None]
    return SolidModes(model, np.sqrt(lam) / (2 * np.pi), shapes)


def cylindrical(model: SolidModel, shapes: np.ndarray):
    """Points (3, P) and (u_r, u_theta, u_z) of ``shapes`` (k, ndof) at them: (k, P, 3).

    Parameters
    ----------
    model : SolidModel
        The 3D model (P points).
    shapes : ndarray, shape (k, ndof) or (ndof,)
        Mode shapes.

    Returns
    -------
    points : ndarray, shape (3, P)
        Point coordinates (x, y, z) [m].
    u : ndarray, shape (k, P, 3)
        (u_r, u_theta, u_z) at the points.
    """
    groups = model.groups
    x, y, z = model.doflocs[:, groups[0]]
    phi = np.arctan2(y, x)
    ux, uy, uz = (np.atleast_2d(shapes)[:, g] for g in groups)
    c, s = np.cos(phi), np.sin(phi)
    return np.stack([x, y, z]), np.stack([ux * c + uy * s, -ux * s + uy * c, uz], axis=2)


def fourier_orders(modes: SolidModes) -> np.ndarray:
    """Dominant Fourier order of each 3D mode of a revolved model (DFT over theta of the
    cylindrical components at the grid angles, power summed over all r-z stations).

    Parameters
    ----------
    modes : SolidModes
        Modes of a revolved model (:func:`revolve`).

    Returns
    -------
    ndarray of int, shape (k,)

    Raises
    ------
    ParameterError
        The model has fewer than 3 circumferential elements.
    """
    m = modes.model
    nt = m.n_circ
    if nt < 3:
        raise ParameterError("solid.model", nt, "needs a revolved model (circumferential_elements >= 3)")
    pts, u = cylindrical(m, modes.shapes)
    x, y, z = pts
    j = np.mod(np.arctan2(y, x), 2 * np.pi) / (2 * np.pi / nt)
    on = np.abs(j - np.round(j)) < 1e-6
    jj = np.round(j[on]).astype(int) % nt
    keys, inv = np.unique(np.round(np.hypot(x, y)[on], 9) * 1e6 + np.round(z[on], 9), return_inverse=True)
    out = []
    for uk in u:
        power = 0.0
        for c in range(3):
            grid = np.zeros((keys.size, nt))
            grid[inv, jj] = uk[on, c]
            power = power + np.sum(np.abs(np.fft.rfft(grid, axis=1)) ** 2, axis=0)
        out.append(int(np.argmax(power)))
    return np.array(out)
