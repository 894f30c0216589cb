"""Which modes of a stability map are tracked, and their displacement vectors (thesis
Ch. 4; :func:`brakesqueal.analysis.maps.stability_map`, module docstring point 4): a window
of the frequency-sorted modes around the band, eigenvectors from ``numpy.linalg.eig`` or
one step of inverse iteration on the quadratic pencil
(lambda^2 I + lambda M^-1 C + M^-1 K) x = b at the computed lambda.

``red`` is the map's reduced eigenproblem (``map_eigen._Reduced``: kept and dropped DOFs,
``lower_blocks(alpha, points)`` = (-M^-1 K, -M^-1 C), the dropped DOFs' constant roots).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .._linalg import argsort_with_ties

__all__ = ["track_window", "track_vectors"]


def track_window(rep_red, reps, red, band_hz, window_margin: int):
    """Which modes to track: without a band all n; with a band the dropped (constant) modes
    inside it plus a window of the frequency-sorted kept modes that covers the band at
    every point, widened by ``window_margin`` modes on each side. Returns (src, lam): per
    point and track the index into ``reps`` = [kept reps (m), dropped reps] and its
    eigenvalue, tracks sorted by frequency.

    Parameters
    ----------
    rep_red : ndarray, shape (P, m)
        One eigenvalue per conjugate pair of the kept DOFs at each of the P points [1/s].
    reps : ndarray, shape (P, m + n_dropped)
        Those followed by the dropped DOFs' constant roots.
    red : _Reduced
        The reduced eigenproblem of :func:`stability_map` (m, dropped, drop_roots).
    band_hz : (float, float) or None
        Frequency band [Hz].
    window_margin : int
        Extra kept modes on each side of the band.

    Returns
    -------
    src : ndarray of int, shape (P, T)
        Index into ``reps`` of each track at each point.
    lam : ndarray, shape (P, T)
        The tracks' eigenvalues [1/s], by frequency.
    """
    m, n_drop = red.m, red.dropped.size
    fo = np.argsort(rep_red.imag, axis=-1, kind="stable")  # kept reps by frequency
    if band_hz is not None:
        f = np.take_along_axis(rep_red, fo, -1).imag / (2 * np.pi)
        inb = (f >= band_hz[0]) & (f <= band_hz[1])
        if inb.any():
            lo = int(np.min(np.where(inb.any(-1), inb.argmax(-1), m)))
            hi = int(np.max(np.where(inb.any(-1), m - 1 - inb[:, ::-1].argmax(-1), -1)))
        else:  # nothing in band: track the kept modes nearest to it
            lo = hi = int(np.abs(f - 0.5 * (band_hz[0] + band_hz[1])).min(0).argmin())
        lo, hi = max(0, lo - window_margin), min(m - 1, hi + window_margin)
        fd = red.drop_roots[:, 0].imag / (2 * np.pi)
        dsel = np.flatnonzero((fd >= band_hz[0]) & (fd <= band_hz[1]))
    else:
        lo, hi = 0, m - 1
        dsel = np.arange(n_drop)
    P = rep_red.shape[0]
    src = np.concatenate([fo[:, lo : hi + 1], np.broadcast_to(m + dsel, (P, dsel.size))], axis=1)
    lam = np.take_along_axis(reps, src, -1)
    scale = np.max(np.abs(reps), axis=-1, keepdims=True)  # equal frequencies: kept before dropped, by index
    src = np.take_along_axis(src, argsort_with_ties(lam.imag, src, scale), -1)
    return src, np.take_along_axis(reps, src, -1)


def track_vectors(red, src, lam_w, rep_idx, vec_red, chunks, workers: int) -> np.ndarray:
    """Displacement vectors [point, n, track] of the tracked modes: unit vectors for the
    dropped DOFs, the eigenvectors (``vec_red``) or one inverse-iteration step for the kept.

    Parameters
    ----------
    red : _Reduced
        The reduced eigenproblem (m, keep, dropped, lower_blocks).
    src : ndarray of int, shape (P, T)
        Track sources of :func:`track_window`.
    lam_w : ndarray, shape (P, T)
        The tracks' eigenvalues [1/s].
    rep_idx : ndarray of int
        Column of each kept representative in ``vec_red``.
    vec_red : ndarray or None
        Eigenvectors of the kept DOFs (None: inverse iteration).
    chunks : list
        The point chunks of the eigen-solution.
    workers : int
        Threads.

    Returns
    -------
    ndarray, shape (P, n, T)
        Complex displacement vectors.
    """
    m, keep, dropped = red.m, red.keep, red.dropped
    P, T = src.shape
    vecs = np.zeros((P, keep.size + dropped.size, T), complex)
    is_red = src < m
    for t in range(T):
        pd = np.flatnonzero(~is_red[:, t])
        if pd.size:
            vecs[pd, dropped[src[pd, t] - m], t] = 1.0
    pr, tr = np.nonzero(is_red)
    if vec_red is not None:
        col = np.take_along_axis(rep_idx, src.clip(max=m - 1), -1)  # column in vec_red
        v = vec_red[pr, :, col[pr, tr]]
        vecs[pr[:, None], keep[None, :], tr[:, None]] = v
    elif pr.size:
        v = _inverse_iteration(lam_w[pr, tr], pr, chunks, red.lower_blocks, m, workers)
        vecs[pr[:, None], keep[None, :], tr[:, None]] = v
    return vecs


def _inverse_iteration(lam, point, chunks, lower_blocks, m, workers):
    """Displacement eigenvectors x of (lam^2 I - lam Lc - Lk) x = 0 (Lk = -M^-1 K,
    Lc = -M^-1 C at the point) by one step of inverse iteration from a fixed vector,
    the shift nudged by 1e-10 |lam| so that the matrix is not exactly singular."""
    out = np.empty((lam.size, m), complex)
    b = np.exp(1j * np.arange(1, m + 1)) * (1.0 + 0.1 * np.arange(m) / m)
    # group the requested (point, lam) by chunk so that Lk, Lc are built once per chunk
    pos = np.empty(max(int(point.max()) + 1, 1), int)
    chunk_of = np.empty_like(pos)
    for c, (_, idx) in enumerate(chunks):
        chunk_of[idx] = c
        pos[idx] = np.arange(idx.size)
    jobs = []
    for c in np.unique(chunk_of[point]):
        sel = np.flatnonzero(chunk_of[point] == c)
        jobs.append((c, sel))

    def run(job):
        c, sel = job
        a, idx = chunks[c]
        Lk, Lc = lower_blocks(a, idx)
        p = pos[point[sel]]
        sh = lam[sel] * (1 + 1e-10)
        Q = sh[:, None, None] ** 2 * np.eye(m) - sh[:, None, None] * Lc[p] - Lk[p]
        x = np.linalg.solve(Q, np.broadcast_to(b, (sel.size, m))[..., None])[..., 0]
        return sel, x / np.linalg.norm(x, axis=1, keepdims=True)

    if workers > 1 and len(jobs) > 1:
        with ThreadPoolExecutor(workers) as ex:
            res = list(ex.map(run, jobs))
    else:
        res = [run(j) for j in jobs]
    for sel, x in res:
        out[sel] = x
    return out
