"""The system matrices of the speed-dependent QEP (module docstring of
:mod:`brakesqueal.analysis.qep`; Graebner, Mehrmann, Quraishi, Schroeder, von Wagner, ZAMM 2016)

    D(W) = D1 + DR / W + W DG,   K(W) = K1 + KR + W^2 KGEO + W KW,

their names, the container that combines them at a disc speed W, and the checks a set of
matrices read from files or a model must pass (square, one size, finite, M symmetric positive
definite). Dense ndarrays or scipy sparse matrices; every matrix but M is optional.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sparse
import scipy.sparse.linalg as spla
from scipy import linalg

from ..errors import ParameterError

__all__ = ["NAMES", "ALIASES", "SpeedMatrices", "check_matrices"]


NAMES = ("M", "D1", "DR", "DG", "K1", "KR", "KGEO", "KW")
ALIASES = {"D": "D1", "K": "K1"}
_SYMMETRY_TOL = 1e-10  # relative (to max |M_ij|): an exported mass matrix is symmetric to round-off


@dataclass(frozen=True, eq=False)
class SpeedMatrices:
    """The matrices of the speed-dependent QEP (module docstring); absent ones are zero.
    ``source`` says where they came from (file, model)."""

    M: object
    D1: object = None
    DR: object = None
    DG: object = None
    K1: object = None
    KR: object = None
    KGEO: object = None
    KW: object = None
    source: str = ""
    notes: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        return int(self.M.shape[0])

    @property
    def is_sparse(self) -> bool:
        return sparse.issparse(self.M)

    def present(self) -> tuple[str, ...]:
        """Names of the matrices given (M always)."""
        return tuple(k for k in NAMES if getattr(self, k) is not None)

    def needs_positive_speed(self) -> bool:
        return self.DR is not None

    def at(self, speed: float):
        """(M, D(W), K(W)) at disc speed W [rad/s] (module docstring); W > 0 when DR is given."""
        w = float(speed)
        if not np.isfinite(w):
            raise ParameterError("speed", speed, "must be finite [rad/s]")
        if self.DR is not None and w <= 0.0:
            raise ParameterError("speed", speed, "must be > 0 rad/s: DR enters as DR / W")
        zero = _zero(self.M)
        D = _combine(zero, ((self.D1, 1.0), (self.DR, 1.0 / w if self.DR is not None else 0.0), (self.DG, w)))
        K = _combine(zero, ((self.K1, 1.0), (self.KR, 1.0), (self.KGEO, w * w), (self.KW, w)))
        return self.M, D, K


def _zero(like):
    n = like.shape[0]
    return sparse.csr_matrix((n, n)) if sparse.issparse(like) else np.zeros((n, n))


def _combine(zero, terms):
    out = zero
    for mat, c in terms:
        if mat is not None and c != 0.0:
            out = out + c * mat
    return out.tocsr() if sparse.issparse(out) else out


# ---------------------------------------------------------------------------------------
# checks
def _finite(name: str, mat) -> None:
    data = mat.data if sparse.issparse(mat) else mat
    bad = ~np.isfinite(data)
    if np.any(bad):
        raise ParameterError(f"matrix {name}", f"{int(bad.sum())} NaN/inf entries", "must be finite")


def _symmetric_gap(mat) -> float:
    """max |A - A^T| / max |A| (0 for a zero matrix)."""
    if sparse.issparse(mat):
        diff = abs(mat - mat.T).max()
        scale = abs(mat).max()
    else:
        diff = np.max(np.abs(mat - mat.T)) if mat.size else 0.0
        scale = np.max(np.abs(mat)) if mat.size else 0.0
    return float(diff / scale) if scale > 0 else 0.0


def _positive_definite(mat) -> bool:
    """M symmetric positive definite? Dense: Cholesky. Sparse: a positive diagonal that
    dominates (Gershgorin) suffices; else an LU without pivoting in symmetric mode (SPD iff
    all pivots > 0, Sylvester's law of inertia on L D L^T; 0.75 s for a 25k-DOF hex20 mass)."""
    if not sparse.issparse(mat):
        try:
            linalg.cholesky(mat, lower=True)
            return True
        except linalg.LinAlgError:
            return False
    diag = mat.diagonal()
    if np.any(diag <= 0.0):
        return False
    offdiag = np.asarray(abs(mat).sum(axis=1)).ravel() - diag
    if np.all(diag > offdiag):
        return True
    try:
        lu = spla.splu(mat.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True})
    except RuntimeError:  # exactly singular
        return False
    if not np.array_equal(lu.perm_r, lu.perm_c):
        return False
    return bool(np.all(lu.U.diagonal() > 0.0))


def check_matrices(mats: dict, *, source: str = "", mass_check: bool = True) -> SpeedMatrices:
    """Check and wrap the matrices ``mats`` (name -> dense or sparse; names of :data:`NAMES`,
    ``D`` / ``K`` accepted for D1 / K1): M present; all square, of one size, real, finite;
    M symmetric positive definite unless ``mass_check`` is False. Each fault raises
    :class:`ParameterError` naming the matrix.

    Parameters
    ----------
    mats : dict
        Matrices by name.
    source : str
        Where they came from (for reports).
    mass_check : bool
        Check M for symmetry and positive definiteness.

    Returns
    -------
    SpeedMatrices

    Raises
    ------
    ParameterError
        An unknown or repeated name, no M, a matrix that is not square, real or of M's size, or
        an M that is not symmetric positive definite (with ``mass_check``).
    """
    out: dict = {}
    for key, mat in mats.items():
        name = ALIASES.get(key, key)
        if name not in NAMES:
            raise ParameterError("matrix name", key, "must be one of " + ", ".join(NAMES + tuple(ALIASES)))
        if name in out:
            raise ParameterError(f"matrix {key}", "given twice", f"give either {name} or its alias, not both")
        out[name] = mat
    if "M" not in out:
        raise ParameterError("matrix M", "missing", "the mass matrix M is required")
    n = None
    for name in NAMES:
        mat = out.get(name)
        if mat is None:
            continue
        if not sparse.issparse(mat):
            mat = np.asarray(mat)
        if mat.ndim != 2 or mat.shape[0] != mat.shape[1]:
            raise ParameterError(f"matrix {name}", f"shape {mat.shape}", "must be square")
        if np.iscomplexobj(mat) or not np.issubdtype(mat.dtype, np.number):
            raise ParameterError(f"matrix {name}", str(mat.dtype), "must be real")
        n = mat.shape[0] if n is None else n
        if mat.shape[0] != n:
            raise ParameterError(f"matrix {name}", f"shape {mat.shape}", f"must have the size of M ({n} x {n})")
        mat = mat.astype(float).tocsr() if sparse.issparse(mat) else mat.astype(float)
        _finite(name, mat)
        out[name] = mat
    if n == 0:
        raise ParameterError("matrix M", "0 x 0", "must have at least one row")
    if any(sparse.issparse(out[k]) for k in out):  # one storage for all: sparse if any is
        out = {k: sparse.csr_matrix(v) for k, v in out.items()}
    if mass_check:
        gap = _symmetric_gap(out["M"])
        if gap > _SYMMETRY_TOL:
            raise ParameterError(
                "matrix M",
                f"asymmetry {gap:.3g}",
                f"must be symmetric (to {_SYMMETRY_TOL:g} relative); skip the mass check if intended",
            )
        if not _positive_definite(out["M"]):
            raise ParameterError(
                "matrix M",
                "not positive definite",
                "must be symmetric positive definite; "
                "skip the mass check if intended (singular M gives infinite eigenvalues)",
            )
    return SpeedMatrices(source=source, **out)
