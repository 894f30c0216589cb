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

Events on a tracked sweep (:class:`ModeTracks`). Two tracks a, b are *merged* at a point
when their frequencies agree within ``gap_rtol`` (relative, default 1 %) and, when the
displacement vectors are known, their amplitude overlap
    sum_j |phi_a,j| |phi_b,j| / (|phi_a| |phi_b|)
is at least ``overlap_min`` (default 0.5): coalescing modes share one shape (at the
exceptional point of an undamped lock-in phi_a = phi_b, after it phi_b = conj(phi_a),
overlap 1), while a mode that merely crosses in frequency without coupling (e.g. a
decoupled disc sine mode) has overlap ~0.

* **onset** / **restabilisation**: a track's real part crosses zero upwards / downwards
  between two grid points. ``coalesced`` (alias ``with_lock_in``) tells whether the track
  is merged with a partner at the unstable end;
* **lock-in**: an onset with a merged partner (frequencies merge AND one real part
  becomes positive, Fig. 4.10); **lock-out**: a restabilisation with a merged partner
  (the pair returns to the imaginary axis and separates, Fig. 4.11);
* an onset with ``coalesced = False`` is an instability WITHOUT lock-in (initially
  damped mode, Fig. 4.14).

Interpolation of the parameter value: when the stable end of the interval is marginal
(|Re| <= 10 tol, an undamped lock-in) the zero of d_ab = (Im a - Im b)^2 - (Re a - Re b)^2
is used: at an exceptional point Re and Im behave like square roots of the distance to
it, but d_ab is smooth (for the 2-DOF model M = I, K = [[k1, mu k], [-mu k, k2]]:
d = k1 + k2 - 2 sqrt(k1 k2 + mu^2 k^2)), so linear interpolation of d is second-order
accurate. Otherwise (damped onset, Re smooth) the zero of Re is interpolated linearly.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import qr as scipy_qr
from scipy.optimize import linear_sum_assignment

from .._linalg import TIE_RTOL, mac
from .._threads import blas_threads
from ..errors import ParameterError

__all__ = ["mac", "representatives", "assign", "track_sweep", "track_grid", "track_states", "follow_mode",
           "ModeEvent", "ModeTracks"]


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
def follow_mode(modes, values, eigenvalue, vector, *, mac_min: float = 0.9, ambiguity: float = 0.05,
                max_refine: int = 8, keep_refined: bool = False) -> list:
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
            c, m_left = _cost(lam[i[left], j[left] - 1], vec[i[left], j[left] - 1], lam[i[left], j[left]],
                              vec[i[left], j[left]], eigenvalue_weight)
            cost[left] += c
        if down.any():
            c, m_down = _cost(lam[i[down] - 1, j[down]], vec[i[down] - 1, j[down]], lam[i[down], j[down]],
                              vec[i[down], j[down]], eigenvalue_weight)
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


# --------------------------------------------------------------------------------------
# events
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ModeEvent:
    """One event on a sweep. ``value``: parameter value (interpolated), ``interval``:
    grid indices (i, i + 1) it lies between, ``tracks``: track indices (a pair for
    lock-in / lock-out), ``frequency_hz`` and ``growth_rate`` (of the unstable track,
    1/s) at the event (interpolated)."""

    kind: str  # 'lock_in' | 'lock_out' | 'onset' | 'restabilisation'
    parameter: str | None
    value: float
    interval: tuple[int, int]
    tracks: tuple[int, ...]
    labels: tuple[str, ...]
    frequency_hz: float
    coalesced: bool = False  # onset / restabilisation: merged with a partner (lock-in / lock-out)

    @property
    def with_lock_in(self) -> bool:
        return self.coalesced

    def __str__(self) -> str:
        extra = ""
        if self.kind == "onset":
            extra = " (with lock-in)" if self.coalesced else " (WITHOUT lock-in)"
        if self.kind == "restabilisation":
            extra = " (lock-out)" if self.coalesced else " (without lock-out)"
        return (f"{self.kind} at {self.parameter} = {self.value:.6g}, {self.frequency_hz:.1f} Hz, "
                f"{' + '.join(self.labels)}{extra}")


def _interp_zero(x0, x1, f0, f1):
    if f0 == f1:
        return 0.5 * (x0 + x1), 0.5
    t = float(np.clip(f0 / (f0 - f1), 0.0, 1.0))
    return x0 + t * (x1 - x0), t


@dataclass(eq=False)
class ModeTracks:
    """Tracked modes along one parameter: ``eigenvalues`` (P, T), column t = track t."""

    parameter: str | None
    values: np.ndarray
    eigenvalues: np.ndarray
    labels: tuple = ()
    mac: np.ndarray | None = None
    growth_rtol: float = 1e-9
    band_hz: tuple | None = None
    vectors: np.ndarray | None = None  # (P, n, T) displacement parts, optional
    gap_rtol: float = 0.01
    overlap_min: float = 0.5
    events: list = field(default_factory=list)

    def __post_init__(self):
        self.values = np.asarray(self.values, float)
        self.eigenvalues = np.asarray(self.eigenvalues, complex)
        if self.eigenvalues.ndim != 2 or self.eigenvalues.shape[0] != self.values.size:
            raise ParameterError("eigenvalues", self.eigenvalues.shape, f"must be (points, tracks) with "
                                 f"points = len(values) = {self.values.size}")
        if not self.labels:
            self.labels = tuple(f"track {t}" for t in range(self.eigenvalues.shape[1]))
        self.events = self._detect()

    # views ---------------------------------------------------------------------------
    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.eigenvalues.imag / (2 * np.pi)

    @property
    def growth_rates(self) -> np.ndarray:
        return self.eigenvalues.real

    @property
    def unstable(self) -> np.ndarray:
        lam = self.eigenvalues
        return lam.real > self.growth_rtol * np.abs(lam)

    def of_kind(self, kind: str) -> list:
        return [e for e in self.events if e.kind == kind]

    @property
    def lock_ins(self) -> list:
        return self.of_kind("lock_in")

    @property
    def lock_outs(self) -> list:
        return self.of_kind("lock_out")

    @property
    def onsets(self) -> list:
        return self.of_kind("onset")

    @property
    def onsets_without_lock_in(self) -> list:
        return [e for e in self.onsets if not e.with_lock_in]

    def in_band(self, t: int) -> bool:
        """Track t is inside the band somewhere on the sweep (always True without band)."""
        if self.band_hz is None:
            return True
        f = self.frequencies_hz[:, t]
        return bool(np.any((f >= self.band_hz[0]) & (f <= self.band_hz[1])))

    def summary(self) -> str:
        if not self.events:
            return f"no events along {self.parameter} in [{self.values[0]:g}, {self.values[-1]:g}]"
        return "\n".join(str(e) for e in self.events)

    # detection -------------------------------------------------------------------------
    def _pairs(self):
        """(pairs, d, merged): d = dIm^2 - dRe^2 and the merged mask per pair (P, pairs)."""
        lam = self.eigenvalues
        T = lam.shape[1]
        a, b = np.triu_indices(T, 1)
        dw = lam.imag[:, a] - lam.imag[:, b]
        ds = lam.real[:, a] - lam.real[:, b]
        d = dw**2 - ds**2
        wbar = 0.5 * (np.abs(lam.imag[:, a]) + np.abs(lam.imag[:, b]))
        merged = (np.abs(dw) <= self.gap_rtol * wbar) & (wbar > 0)
        if self.vectors is not None and merged.any():
            merged &= self.overlap()[:, a, b] >= self.overlap_min
        return list(zip(a.tolist(), b.tolist())), d, merged

    def overlap(self) -> np.ndarray:
        """Amplitude overlap (P, T, T) of the tracks' displacement vectors:
        sum_j |phi_a,j| |phi_b,j| / (|phi_a| |phi_b|) (1: same shape up to phases)."""
        if self.vectors is None:
            raise ParameterError("vectors", None, "overlap needs the tracks' vectors")
        v = np.abs(np.asarray(self.vectors))
        nv = np.linalg.norm(v, axis=1)
        return np.einsum("pia,pib->pab", v, v) / np.maximum(nv[:, :, None] * nv[:, None, :], 1e-300)

    def _detect(self) -> list:
        lam = self.eigenvalues
        x = self.values
        P, T = lam.shape
        if P < 2:
            return []
        unst = self.unstable
        f = self.frequencies_hz
        re = lam.real
        tol = self.growth_rtol * np.abs(lam)
        pairs, d, merged = self._pairs()
        by_track = {t: [] for t in range(T)}
        for k, (ta, tb) in enumerate(pairs):
            by_track[ta].append((k, tb))
            by_track[tb].append((k, ta))
        events = []

        def crossing(t, p, q, partner):
            """Interpolated value between p and q (one stable, one unstable) of track t:
            d of the pair when the stable end is marginal (undamped lock-in: d is smooth
            through the exceptional point, Re is not), else the zero of Re."""
            stable = p if not unst[p, t] else q
            if partner is not None and abs(re[stable, t]) <= 10 * tol[stable, t] + 1e-300:
                k = partner[0]
                if d[p, k] * d[q, k] <= 0 and d[p, k] != d[q, k]:
                    return _interp_zero(x[p], x[q], d[p, k], d[q, k])
            return _interp_zero(x[p], x[q], re[p, t], re[q, t])

        def partner_at(t, p):
            cands = [(k, o) for k, o in by_track[t] if merged[p, k]]
            if not cands:
                return None
            return min(cands, key=lambda ko: abs(lam[p, t].imag - lam[p, ko[1]].imag))

        for t in range(T):
            if not self.in_band(t):
                continue
            u = unst[:, t]
            # onset (stable -> unstable) and restabilisation between p and p + 1; a coalesced
            # partner makes them a lock-in / lock-out (partner looked up on the unstable side)
            for mask, single, pair, side in ((~u[:-1] & u[1:], "onset", "lock_in", 1),
                                             (u[:-1] & ~u[1:], "restabilisation", "lock_out", 0)):
                for p in np.flatnonzero(mask):
                    part = partner_at(t, p + side)
                    v, s = crossing(t, p, p + 1, part)
                    fr = float((1 - s) * f[p, t] + s * f[p + 1, t])
                    iv = (int(p), int(p + 1))
                    events.append(ModeEvent(single, self.parameter, v, iv, (t,), (self.labels[t],), fr,
                                            coalesced=part is not None))
                    if part is not None:
                        o = part[1]
                        fr2 = float((1 - s) * 0.5 * (f[p, t] + f[p, o]) + s * 0.5 * (f[p + 1, t] + f[p + 1, o]))
                        events.append(ModeEvent(pair, self.parameter, v, iv, (t, o),
                                                (self.labels[t], self.labels[o]), fr2, coalesced=True))
        order = {"lock_in": 0, "onset": 1, "lock_out": 2, "restabilisation": 3}
        events.sort(key=lambda e: (e.value, order[e.kind]))
        return events


def track_states(values, eigenvalues, vectors, parameter: str | None = None, n: int | None = None,
                 labels=(), growth_rtol: float = 1e-9, band_hz=None, eigenvalue_weight: float = 1.0,
                 **event_options) -> ModeTracks:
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
