"""Sparse generalised eigen-solution of eq. (4.1), K x = omega^2 M x, for the large 3D models.

Shift-invert about -s (s = (2 pi sigma_hz)^2 > 0): A = K + s M is symmetric positive definite
(K semi-definite, M definite), so its Cholesky factor serves every backend, and the
lowest eigenvalues of (4.1) are the largest of the operator T = A^-1 M, self-adjoint in the
M inner product. Two methods on T:

* ``"arpack"``: scipy's ``eigsh`` (implicitly restarted Lanczos, one vector per step);
* ``"block"``: block Krylov: Q_0 = a fixed pseudo-random start block (seed 0), Q_{j+1} =
  T Q_j, every new block M-orthogonalised twice against all earlier ones (classical
  Gram-Schmidt, then a Cholesky QR of the block), and Rayleigh-Ritz with T on the whole
  basis, (Q^T M T Q) y = theta y, lambda = 1 / theta - s. Blocks are added until the
  ``n_modes`` largest theta have ||T x - theta x||_M / theta < ``tol`` (x = Q y; the
  eigenvalue error is of the order of its square). Rayleigh-Ritz with K instead would carry
  the round-off of K's largest eigenvalues (those of the mesh, ~1e6 x the lowest) into the
  lowest ones. A block solve costs a fraction of ``block`` single
  solves (the factor is read once per block): the reason for this method.

Factorisation backends (measured on the Ch. 4 disc, ``benchmarks/bench_fe_modal.py``):

* ``"superlu"``: scipy's ``splu`` (no extra package; LU, twice the memory of a Cholesky
  factor) in METIS' nested-dissection order where pymetis is installed
  (:mod:`brakesqueal._ordering`), else in its own ``MMD_AT_PLUS_A`` order (a poorer one on 3D meshes);
* ``"cholmod"``: CHOLMOD supernodal Cholesky (``scikit-sparse``; needs the SuiteSparse
  headers and a compiler; as fast as its BLAS);
* ``"pardiso"``: MKL PARDISO, real SPD (``pypardiso``; a wheel with MKL, x86-64 only);
* ``"auto"``: the first of pardiso, cholmod, superlu that imports.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sparse
import scipy.sparse.linalg as spla

from .._ordering import PermutedLU, have_metis, nested_dissection
from ..errors import NumericalError, ParameterError, check_choice, check_count, check_positive

__all__ = [
    "BACKENDS",
    "METHODS",
    "EigenSolver",
    "available_backends",
    "factorize",
    "shift_invert_modes",
    "start_vector",
]

BACKENDS = ("auto", "superlu", "cholmod", "pardiso")
METHODS = ("arpack", "block")


@dataclass(frozen=True)
class EigenSolver:
    """How :func:`shift_invert_modes` solves (module docstring): ``backend``, ``method``,
    ``block`` (vectors per Krylov block), ``tol`` (relative residual of the block method),
    ``max_dim`` (largest Krylov basis of the block method, as a multiple of n_modes)."""

    backend: str = "superlu"
    method: str = "arpack"
    block: int = 32
    tol: float = 1e-9
    max_dim: int = 5

    def __post_init__(self):
        check_choice("eigen.backend", self.backend, BACKENDS)
        check_choice("eigen.method", self.method, METHODS)
        check_count("eigen.block", self.block, 1, 1024)
        check_positive("eigen.tol", self.tol)
        check_count("eigen.max_dim", self.max_dim, 2, 100)


def _importable(name: str) -> bool:
    try:
        if name == "cholmod":
            import sksparse.cholmod  # noqa: F401
        elif name == "pardiso":
            import pypardiso  # noqa: F401
    except ImportError:
        return False
    return True


def available_backends() -> tuple[str, ...]:
    """The backends whose package imports here (``superlu`` always)."""
    return tuple(b for b in ("superlu", "cholmod", "pardiso") if b == "superlu" or _importable(b))


def _pardiso(A):
    import pypardiso

    U = sparse.triu(A, format="csr")
    U.sort_indices()
    solver = pypardiso.PyPardisoSolver(mtype=2)  # real symmetric positive definite
    # iparm (1-based): 1 own values; 2 METIS nested dissection; 8 no iterative refinement
    # (the default of 2 steps doubles each solve's cost; an SPD factor without perturbed
    # pivots solves to rounding: relative residual 4e-12 on the Ch. 4 disc, benchmarks/README.md)
    for i, v in ((1, 1), (2, 2), (8, 0), (10, 8)):
        solver.set_iparm(i, v)
    solver.factorize(U)
    solver.set_phase(33)

    def solve(b):
        # the factor of U, without pypardiso.solve's per-call comparison of all of U's entries
        x = solver._call_pardiso(U, np.asfortranarray(b))
        return x.reshape(b.shape)

    return solve


def factorize(A, backend: str = "auto"):
    """Factor the SPD sparse matrix ``A`` with ``backend``; returns ``solve(b)`` for b of
    shape (n,) or (n, k).

    Parameters
    ----------
    A : scipy.sparse matrix
        Symmetric positive definite, (n, n).
    backend : str
        One of :data:`BACKENDS` (module docstring).

    Returns
    -------
    callable
        x = A^-1 b.

    Raises
    ------
    ParameterError
        A backend that is not installed.
    NumericalError
        The factorisation failed.
    """
    check_choice("eigen.backend", backend, BACKENDS)
    if backend == "auto":
        backend = available_backends()[-1]
    if backend != "superlu" and not _importable(backend):
        raise ParameterError("eigen.backend", backend, f"is not installed here; available: {available_backends()}")
    errors: tuple = (RuntimeError, ValueError, ArithmeticError)
    try:
        if backend == "superlu":
            if have_metis():
                return PermutedLU(A, nested_dissection(A)).solve
            return spla.splu(sparse.csc_matrix(A), permc_spec="MMD_AT_PLUS_A").solve
        if backend == "cholmod":
            from sksparse.cholmod import CholmodError, cholesky

            errors += (CholmodError,)
            return cholesky(sparse.csc_matrix(A))
        from pypardiso.pardiso_wrapper import PyPardisoError

        errors += (PyPardisoError,)
        return _pardiso(A)
    except errors as exc:
        raise NumericalError(f"factorisation ({backend}) failed: {exc}") from exc


def _m_orth(V, Q, M, MQ):
    """V M-orthonormalised against the columns of Q (MQ = M Q) and within itself."""
    for _ in range(2):
        if Q is not None:
            V = V - Q @ (MQ.T @ V)
    G = V.T @ (M @ V)
    try:
        R = scipy.linalg.cholesky(0.5 * (G + G.T))
    except np.linalg.LinAlgError:  # the block has (nearly) dependent columns: drop them
        w, U = np.linalg.eigh(0.5 * (G + G.T))
        keep = w > 1e-12 * w.max()
        return (V @ U[:, keep]) / np.sqrt(w[keep])
    return scipy.linalg.solve_triangular(R, V.T, trans="T").T


def _residual(Q, W, M, Y, theta) -> float:
    """Largest ||T x - theta x||_M / theta of the Ritz pairs (theta, Q y) (T Q = W)."""
    R = W @ Y - (Q @ Y) * theta
    return float(np.max(np.sqrt(np.maximum(np.einsum("ij,ij->j", R, M @ R), 0.0)) / theta))


def start_vector(n: int) -> np.ndarray:
    """The fixed start vector of every Lanczos run of the package: n pseudo-random normal numbers
    of seed 0 (numpy's PCG64, the same on every machine). scipy's ``eigsh`` draws a new random
    start in every process when none is given, so its eigenvectors and its higher eigenvalues
    (converged to ARPACK's tolerance, not to round-off) would change from run to run; a vector of
    ones could be orthogonal to the antisymmetric modes of a symmetric body.

    Parameters
    ----------
    n : int
        Length (the number of degrees of freedom).

    Returns
    -------
    ndarray
        (n,) start vector.
    """
    return np.random.default_rng(0).standard_normal(n)


def _block(K, M, n_modes, solve, s, opts: EigenSolver):
    n, b = K.shape[0], opts.block
    cap = opts.max_dim * n_modes + b
    Q, MQ, W = (np.empty((n, cap)) for _ in range(3))  # bases filled block by block, no copies
    H = np.empty((cap, cap))  # Q^T M T Q, T = A^-1 M: one block column per solve
    V = _m_orth(np.random.default_rng(0).standard_normal((n, b)), None, M, None)
    m = 0
    while V.shape[1] and m + V.shape[1] <= cap:
        start, m = m, m + V.shape[1]
        Q[:, start:m], MQ[:, start:m] = V, M @ V
        W[:, start:m] = solve(MQ[:, start:m])  # T Q_new
        H[:m, start:m] = MQ[:, :m].T @ W[:, start:m]
        H[start:m, :start] = H[:start, start:m].T
        if m >= n_modes + b:
            theta, Y = scipy.linalg.eigh(H[:m, :m], subset_by_index=[m - n_modes, m - 1])
            theta, Y = theta[::-1], Y[:, ::-1]
            # the highest modes converge last: their residuals first, all of them only then
            if (
                _residual(Q[:, :m], W[:, :m], M, Y[:, -8:], theta[-8:]) < opts.tol
                and _residual(Q[:, :m], W[:, :m], M, Y, theta) < opts.tol
            ):
                return 1.0 / theta - s, Q[:, :m] @ Y
        V = _m_orth(W[:, start:m], Q[:, :m], M, MQ[:, :m])
    raise NumericalError(
        f"block Krylov: {n_modes} modes not converged to tol {opts.tol:g} with a basis of {m} "
        f"(eigen.max_dim = {opts.max_dim})"
    )


def shift_invert_modes(K, M, n_modes: int, sigma_hz: float = 10.0, opts: EigenSolver = EigenSolver()):
    """Lowest ``n_modes`` eigenpairs of K x = lambda M x by shift-invert about -(2 pi sigma_hz)^2.

    Parameters
    ----------
    K, M : scipy.sparse matrix
        Stiffness (semi-definite) and mass (definite) of the free DOFs.
    n_modes : int
        Eigenpairs wanted (each member of a double mode counts).
    sigma_hz : float
        The shift is -(2 pi sigma_hz)^2 [rad^2/s^2] (> 0 Hz: A = K + s M definite).
    opts : EigenSolver
        Backend and method (module docstring).

    Returns
    -------
    (lam, vec)
        Eigenvalues ascending (n_modes,) [rad^2/s^2] and vectors (n, n_modes), M-orthonormal.

    Raises
    ------
    NumericalError
        The eigen-solution failed.
    """
    check_positive("eigen.sigma_hz", sigma_hz, "Hz")
    s = (2 * np.pi * sigma_hz) ** 2
    solve = factorize((K + s * M).tocsr(), opts.backend)
    if opts.method == "arpack":
        op = spla.LinearOperator(K.shape, matvec=lambda b: solve(np.asarray(b).ravel()), dtype=float)
        try:
            lam, vec = spla.eigsh(K, k=n_modes, M=M, sigma=-s, which="LM", OPinv=op, v0=start_vector(K.shape[0]))
        except (RuntimeError, spla.ArpackError) as exc:
            raise NumericalError(f"3D eigen-solution failed: {exc}") from exc
    else:
        lam, vec = _block(K, M, n_modes, solve, s, opts)
    idx = np.argsort(lam)
    return lam[idx], vec[:, idx]
