"""Mode tracking along parameter sweeps, lock-in / lock-out detection (thesis Sec. 4.3.2-4.3.4).

Tracking: between neighbouring parameter points the modes (one eigenvalue per conjugate
pair, Im >= 0) are matched by the modal assurance criterion of the displacement part of
the right eigenvectors,
    MAC(a, b) = |phi_a^H phi_b|^2 / ((phi_a^H phi_a)(phi_b^H phi_b)),
with the Hungarian algorithm (``scipy.optimize.linear_sum_assignment``) on the cost
1 - MAC + w |lambda_a - lambda_b| / (|lambda_a| + |lambda_b|); the small eigenvalue term
(w = ``eigenvalue_weight``) only decides between modes whose MACs tie (at a lock-in the
two vectors coalesce). On a map every point is matched to both its left and lower
neighbour at once (:func:`track_grid`). Note that a consistent labelling of modes over a
2-D parameter plane need not exist: encircling an exceptional point (isolated points of
the plane in a damped model) swaps the two modes of the pair, so the tracked identities
of a damped map show a seam (a branch cut) starting at such a point.

Events on a tracked sweep (lock-in, lock-out, onset, restabilisation) are detected by
:class:`~brakesqueal.analysis.mode_events.ModeTracks` (module :mod:`brakesqueal.analysis.mode_events`,
re-exported here).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import qr as scipy_qr
from scipy.optimize import linear_sum_assignment

from .._linalg import TIE_RTOL, mac
from .._threads import blas_threads
from ..errors import ParameterError
from .mode_events import ModeEvent, ModeTracks

__all__ = [
    "mac",
    "representatives",
    "assign",
    "track_sweep",
    "track_grid",
    "track_states",
    "follow_mode",
    "ModeEvent",
    "ModeTracks",
]


def representatives(eigenvalues: np.ndarray, vectors: np.ndarray | None = None, n: int | None = None):
    """The n modes of a 2n state eigensolution: eigenvalues with the largest Im (real pairs:
    the larger Re), sorted by frequency; with ``vectors`` (2n x 2n, states [q, q']) also the
    displacement parts (n x n). Returns (lam, phi or None).

    Parameters
    ----------
    eigenvalues : array_like, shape (2 n,)
        State eigenvalues [1/s].
    vectors : array_like or None, shape (2 n, 2 n)
        Right eigenvectors of the states [q, q'] as columns.
    n : int or None
        Number of modes (None: half the eigenvalues).

    Returns
    -------
    lam : ndarray, shape (n,)
        The representatives [1/s], by frequency.
    phi : ndarray, shape (n, n) or None
        Their displacement parts (None without ``vectors``).
    """
    lam = np.asarray(eigenvalues).ravel()
    if n is None:
        n = lam.size // 2
    o = np.lexsort((-lam.real, -lam.imag))[:n]
    o = o[np.lexsort((lam[o].real, lam[o].imag))]
    if vectors is None:
        return lam[o], None
    return _canonical_multiplets(lam[o], np.array(np.asarray(vectors)[:n, o], complex))


def _canonical_multiplets(lam, phi):
    """Eigenvalues within TIE_RTOL (of the largest |lambda|) of each other form a multiplet
    (e.g. a disc's cos / sin pair before anything couples them), whose eigenvectors LAPACK
    returns in an arbitrary, round-off-dependent basis and order. Each multiplet gets the basis
    that is 1 at one of its pivot coordinates and 0 at the others (pivoted QR of the subspace:
    the pure cos and sin modes), ordered by pivot index, and the multiplet's mean eigenvalue,
    so that tracks start the same on every machine. Returns (lam, phi)."""
    scale = max(float(np.max(np.abs(lam))), 1e-300) if lam.size else 1.0
    start = 0
    while start < lam.size:
        stop = start + 1
        while stop < lam.size and abs(lam[stop] - lam[stop - 1]) <= TIE_RTOL * scale:
            stop += 1
        if stop - start > 1:
            sub = phi[:, start:stop]
            q = np.linalg.svd(sub, full_matrices=False)[0]
            piv = scipy_qr(q.conj().T, pivoting=True, mode="r")[1][: stop - start]
            piv = np.sort(piv)
            phi[:, start:stop] = q @ np.linalg.inv(q[piv, :])
            lam[start:stop] = np.mean(lam[start:stop])  # equal to TIE_RTOL: which is which is undefined
        start = stop
    return lam, phi


def _cost(lam_p, vec_p, lam_c, vec_c, w):
    m = mac(vec_p, vec_c)
    dist = np.abs(lam_p[..., :, None] - lam_c[..., None, :])
    scale = np.abs(lam_p)[..., :, None] + np.abs(lam_c)[..., None, :]
    return 1.0 - m + w * dist / np.where(scale > 0, scale, 1.0), m


def assign(lam_prev, vec_prev, lam_cur, vec_cur, eigenvalue_weight: float = 1.0):
    """Column order of the current modes matching the previous ones: returns (perm, mac)
    with lam_cur[perm[t]] the continuation of lam_prev[t].

    Parameters
    ----------
    lam_prev, lam_cur : ndarray, shape (T,)
        Eigenvalues at the previous and current point [1/s].
    vec_prev, vec_cur : ndarray, shape (n, T)
        Their displacement vectors as columns.
    eigenvalue_weight : float
        Weight of the eigenvalue distance against 1 - MAC in the assignment cost.

    Returns
    -------
    perm : ndarray of int, shape (T,)
        lam_cur[perm[t]] continues lam_prev[t].
    mac : ndarray, shape (T,)
        MAC of each assigned pair.
    """
    cost, m = _cost(lam_prev, vec_prev, lam_cur, vec_cur, eigenvalue_weight)
    r, c = linear_sum_assignment(cost)
    perm = np.empty(len(r), int)
    perm[r] = c
    return perm, m[np.arange(len(r)), perm]


def track_sweep(eigenvalues: np.ndarray, vectors: np.ndarray, eigenvalue_weight: float = 1.0):
    """Track T modes over P points: ``eigenvalues`` (P, T), ``vectors`` (P, n, T).
    Returns (eigenvalues, vectors, mac) reordered so that column t is track t; ``mac``
    (P - 1, T) is the MAC of each step.

    Parameters
    ----------
    eigenvalues : array_like, shape (P, T)
        Eigenvalues at each point [1/s].
    vectors : array_like, shape (P, n, T)
        Displacement vectors at each point.
    eigenvalue_weight : float
        As :func:`assign`.

    Returns
    -------
    eigenvalues : ndarray, shape (P, T)
    vectors : ndarray, shape (P, n, T)
    mac : ndarray, shape (P - 1, T)
        Reordered so that column t is track t; the MAC of each step.
    """
    lam = np.array(eigenvalues, complex)
    vec = np.array(vectors, complex)
    P, T = lam.shape
    macs = np.ones((max(P - 1, 0), T))
    for p in range(1, P):
        perm, m = assign(lam[p - 1], vec[p - 1], lam[p], vec[p], eigenvalue_weight)
        lam[p] = lam[p, perm]
        vec[p] = vec[p][:, perm]
        macs[p - 1] = m
    return lam, vec, macs


def _follow_step(modes, x_from, lam_from, phi_from, x_to, depth, mac_min, ambiguity, max_depth, path):
    """Follow the mode from x_from to x_to, halving the step where the MAC is low or
    ambiguous. Appends (x, lam, phi, mac) of the intermediate and final points to path."""
    lam, vec = modes(x_to)
    macs = mac(phi_from[:, None], vec)[0]
    order = np.argsort(macs)[::-1]
    best = int(order[0])
    second = macs[order[1]] if lam.size > 1 else 0.0
    ok = macs[best] >= mac_min and macs[best] - second >= ambiguity
    if not ok and depth < max_depth:
        mid = 0.5 * (x_from + x_to)
        _follow_step(modes, x_from, lam_from, phi_from, mid, depth + 1, mac_min, ambiguity, max_depth, path)
        _, lam_mid, phi_mid, _ = path[-1]
        _follow_step(modes, mid, lam_mid, phi_mid, x_to, depth + 1, mac_min, ambiguity, max_depth, path)
        return
    if not ok:  # still ambiguous at the finest step: nearest eigenvalue among the MAC-candidates
        cand = [i for i in range(lam.size) if macs[i] >= macs[best] - ambiguity]
        best = min(cand, key=lambda i: abs(lam[i] - lam_from))
    path.append((x_to, lam[best], vec[:, best], float(macs[best])))


@blas_threads()  # the modes callback solves many small eigenproblems (brakesqueal._threads)
def follow_mode(
    modes,
    values,
    eigenvalue,
    vector,
    *,
    mac_min: float = 0.9,
    ambiguity: float = 0.05,
    max_refine: int = 8,
    keep_refined: bool = False,
) -> list:
    """Follow one mode (``eigenvalue``, displacement ``vector`` at values[0]) over the
    increasing parameter ``values``; ``modes(value)`` gives (eigenvalues, vectors as
    columns). At every next point the mode is the vector with the largest MAC with the
    previous one; where that MAC is below ``mac_min`` or within ``ambiguity`` of the second
    best (veering, lock-in) the step is halved up to ``max_refine`` times, and at the finest
    step the candidate nearest to the previous eigenvalue wins. Returns [(value,
    eigenvalue, vector, MAC with the previous point)]; the refined intermediate points only
    with ``keep_refined`` (else each point carries the lowest MAC of its refined steps).

    Parameters
    ----------
    modes : callable
        ``modes(value) -> (eigenvalues, vectors as columns)``.
    values : sequence of float
        Increasing parameter values.
    eigenvalue : complex
        The mode's eigenvalue at values[0] [1/s].
    vector : ndarray
        Its displacement vector at values[0].
    mac_min : float
        Smallest MAC accepted without refining [-].
    ambiguity : float
        Smallest MAC margin over the second best [-].
    max_refine : int
        Most step halvings.
    keep_refined : bool
        Keep the refined intermediate points.

    Returns
    -------
    list of tuple
        (value, eigenvalue, vector, MAC with the previous point) per point.
    """
    path = [(values[0], eigenvalue, vector, 1.0)]
    for x in values[1:]:
        start = len(path)
        _follow_step(modes, path[-1][0], path[-1][1], path[-1][2], x, 0, mac_min, ambiguity, max_refine, path)
        if not keep_refined and len(path) - start > 1:
            seg = path[start:]
            del path[start:]
            path.append((seg[-1][0], seg[-1][1], seg[-1][2], min(p[3] for p in seg)))
    return path


def track_grid(eigenvalues: np.ndarray, vectors: np.ndarray, eigenvalue_weight: float = 1.0):
    """Track T modes over a map: ``eigenvalues`` (ny, nx, T), ``vectors`` (ny, nx, n, T).

    The point (0, 0) fixes the track numbering. Every other point is matched to its
    already tracked left (iy, ix - 1) and lower (iy - 1, ix) neighbours at once: the
    Hungarian cost is the sum of the two step costs, so that the rows stay consistent
    with each other (where the continuation is ambiguous, e.g. at a lock-in, tracking
    each row on its own would pick branches independently). The points are processed by
    anti-diagonals (both neighbours of a point lie on the previous one), with the MACs
    of a whole anti-diagonal computed at once. Returns (eigenvalues, vectors,
    x_mac (ny, nx - 1, T), y_mac (ny - 1, nx, T)): the MAC of each chosen assignment to
    the left and lower neighbour.

    Parameters
    ----------
    eigenvalues : array_like, shape (ny, nx, T)
        Eigenvalues at each map point [1/s].
    vectors : array_like, shape (ny, nx, n, T)
        Displacement vectors at each map point.
    eigenvalue_weight : float
        As :func:`assign`.

    Returns
    -------
    eigenvalues : ndarray, shape (ny, nx, T)
    vectors : ndarray, shape (ny, nx, n, T)
    x_mac : ndarray, shape (ny, nx - 1, T)
    y_mac : ndarray, shape (ny - 1, nx, T)
    """
    lam = np.array(eigenvalues, complex)
    vec = np.array(vectors, complex)
    ny, nx, T = lam.shape
    xmac = np.ones((ny, max(nx - 1, 0), T))
    ymac = np.ones((max(ny - 1, 0), nx, T))
    cols = np.arange(T)
    for sdiag in range(1, ny + nx - 1):
        i = np.arange(max(0, sdiag - nx + 1), min(ny, sdiag + 1))
        j = sdiag - i
        cost = np.zeros((i.size, T, T))
        left, down = j > 0, i > 0
        if left.any():
            c, m_left = _cost(
                lam[i[left], j[left] - 1],
                vec[i[left], j[left] - 1],
                lam[i[left], j[left]],
                vec[i[left], j[left]],
                eigenvalue_weight,
            )
            cost[left] += c
        if down.any():
            c, m_down = _cost(
                lam[i[down] - 1, j[down]],
                vec[i[down] - 1, j[down]],
                lam[i[down], j[down]],
                vec[i[down], j[down]],
                eigenvalue_weight,
            )
            cost[down] += c
        perm = np.empty((i.size, T), int)
        for k in range(i.size):
            r, c = linear_sum_assignment(cost[k])
            perm[k, r] = c
        lam[i, j] = np.take_along_axis(lam[i, j], perm, -1)
        vec[i, j] = np.take_along_axis(vec[i, j], perm[:, None, :], -1)
        if left.any():
            xmac[i[left], j[left] - 1] = m_left[np.arange(left.sum())[:, None], cols[None, :], perm[left]]
        if down.any():
            ymac[i[down] - 1, j[down]] = m_down[np.arange(down.sum())[:, None], cols[None, :], perm[down]]
    return lam, vec, xmac, ymac


def track_states(
    values,
    eigenvalues,
    vectors,
    parameter: str | None = None,
    n: int | None = None,
    labels=(),
    growth_rtol: float = 1e-9,
    band_hz=None,
    eigenvalue_weight: float = 1.0,
    **event_options,
) -> ModeTracks:
    """Track the modes of state-space eigensolutions along a 1-D sweep.

    ``eigenvalues``: (P, 2n) per point, ``vectors``: (P, 2n, 2n) right eigenvectors of
    states [q, q'] (columns), e.g. from ``scipy.linalg.eig``. The n representatives
    (Im >= 0) are tracked by MAC of their displacement parts.

    Parameters
    ----------
    values : array_like, shape (P,)
        Strictly increasing parameter values.
    eigenvalues : array_like, shape (P, 2 n)
        State eigenvalues at each point [1/s].
    vectors : array_like, shape (P, 2 n, 2 n)
        Right eigenvectors of the states [q, q'] as columns.
    parameter : str or None
        The swept parameter's name.
    n : int or None
        Number of modes (None: half the eigenvalues).
    labels : sequence of str
        Track labels.
    growth_rtol : float
        A mode is unstable iff Re(lambda) > growth_rtol |lambda|.
    band_hz : (float, float) or None
        Band of the reported modes [Hz].
    eigenvalue_weight : float
        As :func:`assign`.
    **event_options
        Lock-in / lock-out event options of :class:`ModeTracks`.

    Returns
    -------
    ModeTracks

    Raises
    ------
    ParameterError
        ``eigenvalues`` not (P, 2 n), or ``values`` not strictly increasing.
    """
    values = np.asarray(values, float)
    lam = np.asarray(eigenvalues)
    if lam.ndim != 2 or lam.shape[0] != values.size:
        raise ParameterError("eigenvalues", lam.shape, f"must be (points, 2n) with points = {values.size}")
    if values.size > 1 and not np.all(np.diff(values) > 0):
        raise ParameterError(parameter or "values", values.tolist(), "must be strictly increasing")
    reps, phis = zip(*(representatives(lam[p], vectors[p], n) for p in range(values.size)))
    l, v, m = track_sweep(np.array(reps), np.array(phis), eigenvalue_weight)
    return ModeTracks(parameter, values, l, tuple(labels), m, growth_rtol, band_hz, vectors=v, **event_options)
