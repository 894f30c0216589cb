"""Small linear-algebra helpers shared by every layer (components, assembly, analysis): the
first-order form of a second-order model, the modal assurance criterion and round-off-proof
choices of a dominant coordinate and of an order by share."""

from __future__ import annotations

import numpy as np

__all__ = ["first_order", "mac", "dominant_index", "order_by_share", "argsort_with_ties", "TIE_RTOL"]

# two magnitudes within this relative distance count as a tie, decided by the lower index: well
# above round-off (~1e-15 of a normalised vector), well below any physical difference
TIE_RTOL = 1e-9


def first_order(M, C, K, F=None):
    """State matrix of M q'' + C q' + K q = F u for x = [q, q'] (eq. 4.18 in state form):
        A = [[0, I], [-M^-1 K, -M^-1 C]],   B = [[0], [M^-1 F]].

    Parameters
    ----------
    M, C, K : array_like
        Mass, damping and stiffness (n, n).
    F : array_like or None
        Force distribution (n, m).

    Returns
    -------
    ndarray or (ndarray, ndarray)
        A (2n, 2n), or (A, B) with B (2n, m) when ``F`` is given.
    """
    M, C, K = (np.asarray(x, float) for x in (M, C, K))
    n = M.shape[0]
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ C]])
    if F is None:
        return A
    F = np.asarray(F, float)
    return A, np.vstack([np.zeros((n, F.shape[1])), Mi @ F])


def mac(a: np.ndarray, b: np.ndarray):
    """Modal assurance criterion |a^H b|^2 / ((a^H a)(b^H b)) (thesis eq. 3.5), complex allowed.

    Parameters
    ----------
    a, b : ndarray
        Two vectors (n,), or vectors as columns (n, ka) and (n, kb), also stacks (..., n, k).

    Returns
    -------
    float or ndarray
        A float for two vectors, else the (ka, kb) matrix (stacked as the inputs); 0 where a
        vector is zero.
    """
    a = np.asarray(a)
    b = np.asarray(b)
    if a.ndim == 1 and b.ndim == 1:
        return float(mac(a[:, None], b[:, None])[0, 0])
    num = np.abs(np.einsum("...ia,...ib->...ab", a.conj(), b)) ** 2
    na = np.einsum("...ia,...ia->...a", a.conj(), a).real
    nb = np.einsum("...ib,...ib->...b", b.conj(), b).real
    den = na[..., :, None] * nb[..., None, :]
    return np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)


def dominant_index(x) -> int:
    """Index of the largest |x_j|; a near-tie (within TIE_RTOL of the largest) goes to the
    lowest index, so that the choice does not flip with round-off (e.g. the equal cos and
    sin parts of a travelling wave). Used to fix an eigenvector's phase or name a mode.

    Parameters
    ----------
    x : array_like
        Any shape (raveled), real or complex.

    Returns
    -------
    int
        The flat index.
    """
    a = np.abs(np.asarray(x).ravel())
    return int(np.flatnonzero(a >= a.max() * (1.0 - TIE_RTOL))[0])


def order_by_share(share) -> np.ndarray:
    """Indices by decreasing share; shares within TIE_RTOL (relative to the largest) of each
    other keep index order, so near-equal shares do not swap with round-off.

    Parameters
    ----------
    share : array_like
        Shares (k,), non-negative.

    Returns
    -------
    ndarray
        Indices (k,), largest share first.
    """
    s = np.asarray(share, float)
    top = max(float(s.max()), 1e-300) if s.size else 1.0
    return np.lexsort((np.arange(s.size), -np.round(s / top / TIE_RTOL)))


def argsort_with_ties(x, secondary, scale) -> np.ndarray:
    """argsort of ``x`` along the last axis where values within TIE_RTOL x ``scale`` of their
    neighbour in sorted order form one group, ordered inside by ``secondary`` (same shape):
    e.g. a mode decoupled from the contact and its coupled partner at exactly the same
    frequency sort by index, not by round-off.

    Parameters
    ----------
    x : array_like
        Values to sort along the last axis (e.g. frequencies).
    secondary : array_like
        Same shape: the order inside a tie group (e.g. real parts).
    scale : float or array_like
        Scale of the tie tolerance; broadcasts against x[..., :1].

    Returns
    -------
    ndarray
        Indices, as :func:`numpy.argsort` along the last axis.
    """
    x = np.asarray(x, float)
    o = np.argsort(x, axis=-1, kind="stable")
    xs = np.take_along_axis(x, o, -1)
    tol = TIE_RTOL * np.asarray(scale, float)
    step = np.diff(xs, axis=-1) > np.broadcast_to(tol, xs[..., :1].shape)
    grp = np.cumsum(np.concatenate([np.zeros_like(xs[..., :1], bool), step], axis=-1), axis=-1)
    sec = np.take_along_axis(np.asarray(secondary), o, -1)
    return np.take_along_axis(o, np.lexsort((sec, grp), axis=-1), -1)
