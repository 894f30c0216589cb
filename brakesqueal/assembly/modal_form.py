"""Modal (block-diagonal) form of the exponential solver's exact linear step.

In the real eigenbasis of A (x = T xi; a complex pair lambda = a +- ib with eigenvector
vr +- i vi gives the columns vr, vi and the block [[a, b], [-b, a]]) the propagator
Phi = exp(A h) is block diagonal, 2 x 2 a pair, so the kernel's product Phi x (N2^2 products
a step) becomes 2 N2; the contact outputs y = Cy x become Cm xi with Cm = Cy T. The input
matrices of eq. x1 = Phi x0 + Gs g0 + Ge g1 are transformed with T^-1. Used by
:class:`.stepper.PinOnDiscStepper` at the speed of the propagators, also with mistuning masses
(their columns in the modal basis: ``_kernel_mass.c``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["real_eigenbasis", "modal_arrays", "factor_rows"]

#: largest off-block entry of T^-1 Phi T, relative to its largest entry, accepted as block diagonal
BLOCK_TOLERANCE = 1e-9
#: singular values of the output rows (Wn, Vt) below this fraction of the largest are dropped:
#: rounding level (the thesis Wn: 7.4e-14 for the ninth, then 1.8e-15, 5.4e-17; Vt has rank 2 exactly)
ROUNDING_RANK_TOLERANCE = 1e-14


def real_eigenbasis(A: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """The real eigenbasis of A: T with the columns vr, vi of each complex pair (eigenvector of
    the eigenvalue with Im > 0, scaled to unit norm), then the real eigenvectors (real parts,
    unit norm), so that T^-1 A T is block diagonal with [[a, b], [-b, a]] per pair.

    Parameters
    ----------
    A : numpy.ndarray, shape (N2, N2)
        State matrix of the linear step (x' = A x + ...).

    Returns
    -------
    (numpy.ndarray, numpy.ndarray) or None
        T and T^-1, each (N2, N2); None when A has no such basis (an odd number of real
        eigenvalues).
    """
    lam, V = np.linalg.eig(A)
    scale = np.maximum(np.abs(lam), 1e-300)
    pos = np.nonzero(lam.imag > 1e-9 * scale)[0]
    real = np.nonzero(np.abs(lam.imag) <= 1e-9 * scale)[0]
    if 2 * pos.size + real.size != A.shape[0] or real.size % 2:
        return None
    cols = []
    for i in pos:
        v = V[:, i] / np.linalg.norm(V[:, i])
        cols += [v.real, v.imag]
    cols += [V[:, i].real / np.linalg.norm(V[:, i].real) for i in real]
    T = np.column_stack(cols)
    return T, np.linalg.inv(T)


def modal_arrays(
    A: np.ndarray,
    levels,
    Bu: np.ndarray,
    Ur: np.ndarray,
    phi_load: np.ndarray,
    Cy: np.ndarray,
    tangential: bool,
    nd_masses: int = 0,
) -> dict | None:
    """The kernel's modal arrays (stacked over the step levels, column-major where it multiplies
    in axpy form): per level the 2 x 2 blocks of T^-1 Phi T and the input matrices of
    x1 = Phi x0 + Gs g0 + Ge g1 transformed with T^-1; the contact outputs Cm = (R Cy) T with
    the row factors of :func:`factor_rows`.

    Parameters
    ----------
    A : numpy.ndarray, shape (N2, N2)
        State matrix at the propagators' speed (N2 = 2 n, states [q, q']).
    levels : sequence of (Phi, Gs, Ge)
        Per step level (largest step first) the propagator exp(A h) (N2, N2) and the first-order
        hold input matrices Gs, Ge (N2, n) of the step's start and end force.
    Bu : numpy.ndarray, shape (n, nb nc)
        Modal forces per unit nodal contact force (the blocks -Vt^T, Wn^T (, Vt^T)).
    Ur : numpy.ndarray, shape (nc, r)
        Orthonormal range of the friction forces (r = 0: no low-rank form).
    phi_load : numpy.ndarray, shape (n,)
        Modal force per 1 N of static load.
    Cy : numpy.ndarray, shape (4 nc, N2)
        Output rows [Wn q; Wn q'; Vt q; Vt q'].
    tangential : bool
        The contact has tangential springs (the kernel needs the displacements s).
    nd_masses : int
        With mistuning masses, the number of disc modes (0: none); then also the arrays of their
        columns in the modal basis (``_kernel_mass.c``): Ti Ge, Ti Gs of the disc modes per
        level, the disc modes' rows of A2 T (acceleration rows of A) and of T (their q and q').

    Returns
    -------
    dict or None
        Arrays by the kernel's field names (Lam, Gsum, Geum, Gsrm, Germ, glm (, Gefm, Gsfm, A2m,
        Tq, Tv), Cm, T, Ti, Un, Uv); None when A has no real eigenbasis or T^-1 Phi T is not
        block diagonal to BLOCK_TOLERANCE.
    """
    basis = real_eigenbasis(A)
    if basis is None:
        return None
    T, Ti = basis
    N2, nc = A.shape[0], Ur.shape[0]
    mask = np.kron(np.eye(N2 // 2), np.ones((2, 2))) > 0
    out = {k: [] for k in ("Lam", "Gsum", "Geum", "Gsrm", "Germ", "glm", "Gefm", "Gsfm")}
    for Phi, Gs, Ge in levels:
        Pm = Ti @ Phi @ T
        if np.max(np.abs(Pm[~mask])) > BLOCK_TOLERANCE * np.max(np.abs(Pm)):
            return None
        out["Lam"].append(np.concatenate([Pm[p : p + 2, p : p + 2].ravel() for p in range(0, N2, 2)]))
        Gsm, Gem = Ti @ Gs, Ti @ Ge
        out["Gsum"].append((Gsm @ Bu).T)
        out["Geum"].append((Gem @ Bu).T)
        out["Gsrm"].append((Gsm @ Bu[:, :nc] @ Ur).T if Ur.size else np.zeros(1))
        out["Germ"].append((Gem @ Bu[:, :nc] @ Ur).T if Ur.size else np.zeros(1))
        out["glm"].append(np.stack([Gsm @ phi_load, Gem @ phi_load]))
        if nd_masses:
            out["Gefm"].append(Gem[:, :nd_masses].T)
            out["Gsfm"].append(Gsm[:, :nd_masses].T)
    arrays = {k: np.stack(v) for k, v in out.items() if v}
    n = N2 // 2
    if nd_masses:
        arrays.update(A2m=(A[n:, :] @ T)[:nd_masses], Tq=T[:nd_masses], Tv=T[n : n + nd_masses])
    Un, Rn = factor_rows(Cy[:nc, :n])  # delta = Wn q
    Uv, Rv = factor_rows(Cy[3 * nc :, n:])  # s' = Vt q'
    Z = np.zeros_like(Rn)
    blocks = [np.hstack([Rn, Z]), np.hstack([Z, Rn]), np.hstack([np.zeros_like(Rv), Rv])]
    if tangential:
        blocks.append(np.hstack([Rv, np.zeros_like(Rv)]))
    arrays.update(Cm=(np.vstack(blocks) @ T).T, T=T.T, Ti=Ti.T, Un=Un, Uv=Uv)
    return arrays


def factor_rows(W: np.ndarray, rtol: float = ROUNDING_RANK_TOLERANCE) -> tuple[np.ndarray, np.ndarray]:
    """W = U R with orthonormal U (rows x r): the singular directions of W above rtol times its
    largest singular value, so that the product R x costs r rows instead of W's (Wn of the
    thesis pin: 9 of 13, Vt: 2 of 13).

    Parameters
    ----------
    W : numpy.ndarray, shape (k, m)
        The rows to factor (e.g. Wn or Vt restricted to q).
    rtol : float
        Relative singular-value threshold (default ROUNDING_RANK_TOLERANCE, rounding level).

    Returns
    -------
    U : numpy.ndarray, shape (k, r)
        Orthonormal columns, C-contiguous; r >= 1.
    R : numpy.ndarray, shape (r, m)
        U^T W.
    """
    U, sv, _ = np.linalg.svd(W, full_matrices=False)
    r = max(1, int(np.sum(sv > rtol * sv[0]))) if sv.size and sv[0] > 0 else 1
    U = np.ascontiguousarray(U[:, :r])
    return U, U.T @ W
