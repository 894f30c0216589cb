"""Quadratic eigenvalue problem (QEP) of a rotating brake from its system matrices.

Speed-dependent form (Graebner, Mehrmann, Quraishi, Schroeder, von Wagner, ZAMM 2016),
W the disc speed [rad/s]:

    (lambda^2 M + lambda D(W) + K(W)) x = 0,
    D(W) = D1 + DR / W + W DG,
    K(W) = K1 + KR + W^2 KGEO + W KW,

D1 damping, DR the friction's velocity dependence (P0 dmu/dV / V0 with V0 = W r), DG the
gyroscopic / Coriolis matrix, K1 the symmetric stiffness, KR the non-symmetric friction
stiffness, KGEO the geometric stiffness of rotation. KW (stiffness proportional to W) is an
extension of that form: the circulatory term Omega D G of modal damping acting in the rotating
disc (:mod:`brakesqueal.components.disc`), which the Graebner form does not have. Every matrix
but M is optional (absent = zero); dense ndarrays or scipy sparse matrices. The matrices and
their checks are in :mod:`brakesqueal.analysis.qep_matrices` (re-exported here).

Dense solution (:func:`dense_modes`): all 2n eigenvalues from the companion linearisation
    [[0, I], [-K~, -D~]] z = mu [[I, 0], [0, M~]] z,   z = [x, mu x],
of the problem scaled after Fan, Lin and Van Dooren (lambda = gamma mu, gamma = sqrt(||K|| /
||M||), delta = 2 / (||K|| + gamma ||D||), M~ = gamma^2 delta M, D~ = gamma delta D,
K~ = delta K; Frobenius norms), solved by QZ (LAPACK ggev) without inverting M; the companion
form of the scaled problem is backward stable for all but heavily damped problems (Higham,
Mackey, Tisseur, Garvey 2008). Infinite eigenvalues (singular M) are dropped.

Conventions (as :mod:`brakesqueal.analysis.cea`): one mode per conjugate pair (Im >= 0), sorted
by frequency, then real part (frequencies within TIE_RTOL max |lambda| of each other count as
equal, :func:`brakesqueal._linalg.argsort_with_ties`); ``frequency_hz`` = |Im| / 2 pi, ``damping_ratio`` = -Re /
|lambda|, unstable iff Re > ``neutral_tol`` |lambda|. Eigenvectors x (displacement part) are scaled to unit
2-norm with their largest-modulus entry real and positive (the lowest index among ties), so
nothing downstream depends on a solver's phase.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sparse
import scipy.sparse.linalg as spla
from scipy import linalg

from .._linalg import TIE_RTOL, argsort_with_ties
from ..errors import NumericalError, ParameterError, check_nonnegative
from .qep_matrices import ALIASES, NAMES, SpeedMatrices, check_matrices

__all__ = [
    "NAMES",
    "ALIASES",
    "SpeedMatrices",
    "QepModes",
    "check_matrices",
    "dense_modes",
    "modes_from_pairs",
    "normalise_vectors",
    "qep_norms",
    "backward_errors",
]


def qep_norms(M, D, K) -> tuple[float, float, float]:
    """Frobenius norms of the three matrices of a QEP.

    Parameters
    ----------
    M, D, K : ndarray or sparse
        Mass, damping and stiffness at one speed.

    Returns
    -------
    (float, float, float)
        ||M||_F, ||D||_F, ||K||_F.
    """

    def fro(a):
        return float(spla.norm(a)) if sparse.issparse(a) else float(np.linalg.norm(a))

    return fro(M), fro(D), fro(K)


def backward_errors(M, D, K, lam: np.ndarray, X: np.ndarray) -> np.ndarray:
    """Normwise backward error of each eigenpair (Tisseur 2000):
    ||Q(lambda) x|| / ((|lambda|^2 ||M|| + |lambda| ||D|| + ||K||) ||x||).

    Parameters
    ----------
    M, D, K : ndarray or sparse
        Mass, damping and stiffness at one speed, (n, n).
    lam : ndarray
        Eigenvalues (k,) [1/s].
    X : ndarray
        Eigenvectors (n, k), column j belonging to ``lam[j]``.

    Returns
    -------
    ndarray
        The backward error of each pair (k,) [-].
    """
    nm, nd, nk = qep_norms(M, D, K)
    lam = np.asarray(lam)
    R = (M @ X) * lam**2 + (D @ X) * lam + K @ X
    den = (np.abs(lam) ** 2 * nm + np.abs(lam) * nd + nk) * np.linalg.norm(X, axis=0)
    return np.linalg.norm(R, axis=0) / np.where(den > 0, den, 1.0)


# ---------------------------------------------------------------------------------------
# results
@dataclass(frozen=True, eq=False)
class QepModes:
    """Modes at one speed, sorted by frequency then real part: ``eigenvalues`` (k,),
    ``vectors`` (n, k) displacement parts (unit norm, fixed phase) or None."""

    speed: float
    eigenvalues: np.ndarray
    vectors: np.ndarray | None
    neutral_tol: float = 1e-9

    @property
    def frequency_hz(self) -> np.ndarray:
        return np.abs(self.eigenvalues.imag) / (2 * np.pi)

    @property
    def real_part(self) -> np.ndarray:
        return self.eigenvalues.real

    @property
    def damping_ratio(self) -> np.ndarray:
        mag = np.abs(self.eigenvalues)
        return np.where(mag > 0, -self.eigenvalues.real / np.where(mag > 0, mag, 1.0), 0.0)

    @property
    def unstable(self) -> np.ndarray:
        return self.eigenvalues.real > self.neutral_tol * np.abs(self.eigenvalues)

    def rows(self) -> list[dict]:
        """One dict per mode (speed, frequency, growth rate, damping ratio, unstable)."""
        return [
            {
                "speed_rad_per_s": self.speed,
                "frequency_hz": float(f),
                "real_part_per_s": float(r),
                "damping_ratio": float(z),
                "unstable": bool(u),
            }
            for f, r, z, u in zip(self.frequency_hz, self.real_part, self.damping_ratio, self.unstable)
        ]


def normalise_vectors(X: np.ndarray) -> np.ndarray:
    """Columns to unit 2-norm, largest-modulus entry real positive (lowest index among ties,
    :func:`~brakesqueal._linalg.dominant_index`), so that a vector's phase does not depend on
    the solver.

    Parameters
    ----------
    X : ndarray
        Vectors as columns (n, k), complex.

    Returns
    -------
    ndarray
        The normalised copy.
    """
    X = np.array(X, dtype=complex, copy=True)
    if X.size == 0:
        return X
    norms = np.linalg.norm(X, axis=0)
    X /= np.where(norms > 0, norms, 1.0)
    mag = np.abs(X)
    big = np.argmax(mag >= mag.max(axis=0) * (1 - TIE_RTOL), axis=0)  # first of the near-largest (dominant_index)
    ph = X[big, np.arange(X.shape[1])]
    X *= np.where(np.abs(ph) > 0, np.abs(ph) / np.where(np.abs(ph) > 0, ph, 1.0), 1.0)
    return X


def modes_from_pairs(
    speed: float, lam: np.ndarray, X: np.ndarray | None, neutral_tol: float = 1e-9, keep_upper: bool = True
) -> QepModes:
    """Sort (and with ``keep_upper`` keep the Im >= 0 members of) eigenpairs as a :class:`QepModes`:
    by frequency, near-equal frequencies (TIE_RTOL) by real part.

    Parameters
    ----------
    speed : float
        Disc speed W the pairs belong to [rad/s].
    lam : ndarray
        Eigenvalues (k,) [1/s].
    X : ndarray or None
        Eigenvectors (n, k), or None.
    neutral_tol : float
        Stability rule: unstable iff Re(lambda) > ``neutral_tol`` |lambda|.
    keep_upper : bool
        Keep only the members with Im(lambda) >= 0 (the conjugates carry nothing new).

    Returns
    -------
    QepModes
        The sorted modes, vectors normalised (:func:`normalise_vectors`).
    """
    lam = np.asarray(lam, complex)
    keep = np.flatnonzero(lam.imag >= 0.0) if keep_upper else np.arange(lam.size)
    lam = lam[keep]
    scale = float(np.max(np.abs(lam))) if lam.size else 1.0  # frequencies within TIE_RTOL |lambda|max: by Re
    order = argsort_with_ties(np.abs(lam.imag), lam.real, scale) if lam.size else np.zeros(0, int)
    vec = None if X is None else normalise_vectors(np.asarray(X)[:, keep][:, order])
    return QepModes(float(speed), lam[order], vec, check_nonnegative("neutral_tol", neutral_tol))


def _scaling(M, D, K):
    """(gamma, delta) of the Fan-Lin-Van Dooren scaling (module docstring)."""
    nm, nd, nk = (float(np.linalg.norm(a)) for a in (M, D, K))
    gamma = np.sqrt(nk / nm) if nk > 0 else 1.0
    delta = 2.0 / (nk + gamma * nd) if nk + gamma * nd > 0 else 1.0
    return gamma, delta


def _qz(Ms, Ds, Ks, vectors: bool):
    """Companion pencil of the scaled problem by QZ: (mu, X or None); infinite mu dropped."""
    n = Ms.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Ks, -Ds]])
    B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), Ms]])
    if vectors:
        ab, Z = linalg.eig(A, B, homogeneous_eigvals=True, check_finite=False)
    else:
        ab, Z = linalg.eig(A, B, right=False, homogeneous_eigvals=True, check_finite=False), None
    alpha, beta = ab
    finite = np.abs(beta) > 1e3 * np.finfo(float).eps * np.abs(alpha)
    mu = alpha[finite] / beta[finite]
    if Z is None:
        return mu, None
    Z = Z[:, finite]
    return mu, np.where(np.abs(mu)[None, :] <= 1.0, Z[:n], Z[n:])  # the better-conditioned block


def _cholesky(Ms, Ds, Ks, vectors: bool):
    """Standard eigenproblem of the companion matrix after M~ = L L^T, y = L^T x:
    [[0, I], [-L^-1 K~ L^-T, -L^-1 D~ L^-T]]; (mu, X or None)."""
    n = Ms.shape[0]
    L = linalg.cholesky(Ms, lower=True)

    def congruent(a):
        return linalg.solve_triangular(L, linalg.solve_triangular(L, a, lower=True).T, lower=True).T

    A = np.block([[np.zeros((n, n)), np.eye(n)], [-congruent(Ks), -congruent(Ds)]])
    if not vectors:
        return linalg.eigvals(A, check_finite=False), None
    mu, Z = linalg.eig(A, check_finite=False)
    Y = np.where(np.abs(mu)[None, :] <= 1.0, Z[:n], Z[n:])
    return mu, linalg.solve_triangular(L.T, Y, lower=False)


def dense_modes(
    M, D, K, speed: float = 0.0, *, vectors: bool = True, neutral_tol: float = 1e-9, method: str = "cholesky"
) -> QepModes:
    """All finite eigenvalues of (lambda^2 M + lambda D + K) x = 0 from the scaled companion
    linearisation (module docstring).

    ``method`` 'qz': the pencil by QZ without inverting M (any M; infinite eigenvalues of a
    singular M dropped); 'cholesky' (M symmetric positive definite, ~5x faster): M~ = L L^T and
    the standard eigenproblem of the congruent companion matrix (LAPACK geev).

    Parameters
    ----------
    M, D, K : array_like or sparse
        Mass, damping and stiffness at one speed (densified).
    speed : float
        The speed they belong to (recorded only).
    vectors : bool
        Also return the displacement parts x of the eigenvectors.
    neutral_tol : float
        Stability rule: unstable iff Re > neutral_tol |lambda|.
    method : str
        'cholesky' or 'qz'.

    Returns
    -------
    QepModes

    Raises
    ------
    ParameterError
        An unknown ``method``, or an M that is not positive definite for 'cholesky'.
    NumericalError
        Non-finite eigenvalues.
    """
    if method not in ("cholesky", "qz"):
        raise ParameterError("dense.method", method, "must be 'cholesky' or 'qz'")
    M, D, K = (np.asarray(a.toarray() if sparse.issparse(a) else a, float) for a in (M, D, K))
    gamma, delta = _scaling(M, D, K)
    scaled = (gamma**2 * delta * M, gamma * delta * D, delta * K)
    if method == "cholesky":
        try:
            mu, X = _cholesky(*scaled, vectors)
        except linalg.LinAlgError:
            raise ParameterError(
                "matrix M",
                "not positive definite",
                "the 'cholesky' dense solver needs an SPD mass matrix; use method 'qz'",
            ) from None
    else:
        mu, X = _qz(*scaled, vectors)
    if not np.all(np.isfinite(mu)):
        raise NumericalError("QEP: the dense eigen-solution returned non-finite eigenvalues")
    return modes_from_pairs(speed, gamma * mu, X, neutral_tol)
