"""Fill-reducing orders for sparse LU / Cholesky: METIS nested dissection where pymetis is
installed.

Nested dissection (George, SIAM J. Numer. Anal. 10, 1973) orders a 3D solid mesh with
O(n^(4/3)) fill against the larger fill of minimum-degree orders (SuperLU's MMD_AT_PLUS_A,
COLAMD); METIS (Karypis and Kumar, SIAM J. Sci. Comput. 20, 1998) computes it, with a fixed
seed, so the order is the same on every run and machine. SuperLU then factors the permuted
matrix in its NATURAL column order (:class:`PermutedLU`).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sparse
import scipy.sparse.linalg as spla

__all__ = ["have_metis", "nested_dissection", "PermutedLU"]


def have_metis() -> bool:
    """True where ``pymetis`` imports (optional extra ``qep``, in the test extra)."""
    try:
        import pymetis  # noqa: F401
    except ImportError:
        return False
    return True


def nested_dissection(*matrices) -> np.ndarray:
    """METIS nested-dissection order of the union pattern of ``matrices`` (symmetrised, diagonal
    dropped).

    Parameters
    ----------
    *matrices : sparse or ndarray
        Square matrices of one size whose pattern the factor will have (e.g. M, D, K).

    Returns
    -------
    ndarray
        The permutation p (int64): ``A[p][:, p]`` is the matrix to factor.
    """
    import pymetis

    G = abs(sparse.csr_matrix(matrices[0]))
    for A in matrices[1:]:
        G = G + abs(sparse.csr_matrix(A))
    G = (G + G.T).tocsr()
    G.setdiag(0)
    G.eliminate_zeros()
    G.sort_indices()
    adjacency = pymetis.CSRAdjacency(G.indptr.astype(np.int64), G.indices.astype(np.int64))
    perm, _ = pymetis.nested_dissection(adjacency)
    return np.asarray(perm, dtype=np.int64)


class PermutedLU:
    """SuperLU of ``A[p][:, p]`` in the given order; :meth:`solve` takes and returns vectors
    (n,) or blocks (n, k) in the original order; ``nnz`` the factors' entries."""

    def __init__(self, A, perm: np.ndarray, **options):
        A = sparse.csr_matrix(A)
        self.perm, self.dtype = perm, A.dtype
        self.lu = spla.splu(A[perm][:, perm].tocsc(), permc_spec="NATURAL", **options)
        self.nnz = int(self.lu.nnz)

    def solve(self, b):
        b = np.asarray(b)
        x = np.empty(b.shape, dtype=np.result_type(b.dtype, self.dtype))
        x[self.perm] = self.lu.solve(b[self.perm])
        return x
