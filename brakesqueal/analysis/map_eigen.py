"""The eigenproblem behind :func:`brakesqueal.analysis.maps.stability_map` (its module
docstring, points 1-3): the decoupled DOFs removed exactly (their roots
(-c +- sqrt(c^2 - 4 m k)) / (2 m) added back), the affine bases -M^-1 [K0, Gw, Gv, H] and
-M^-1 [C0, Gw, Gv, H] per inclination with the per-point coefficients, the batched
eigenvalues of the first-order state matrix [[0, I], [-M^-1 K, -M^-1 C]] in chunks over a
thread pool, and the representatives (Im >= 0 half) of the spectrum.

Internal to the stability map (:mod:`brakesqueal.analysis.maps`, :mod:`.map_tracking`):
no public names.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from .affine import PARAMETERS, AffineContactModel

__all__: list[str] = []


def _decoupled(model: AffineContactModel, shape_sets) -> np.ndarray:
    """Boolean mask of DOFs that provably do not couple: zero columns of Wn and Vt for
    every shape set used, and no off-diagonal entries in their rows/columns of M, C0, K0."""
    n = model.n
    mask = np.ones(n, bool)
    for Wn, Vt in shape_sets:
        mask &= np.all(Wn == 0, axis=0) & np.all(Vt == 0, axis=0)
    for A in (model.mass, model.damping, model.stiffness):
        off = A - np.diag(np.diag(A))
        mask &= np.all(off == 0, axis=0) & np.all(off == 0, axis=1)
    return mask


def _scalar_roots(m, c, k):
    """Roots of m s^2 + c s + k, the one with Im >= 0 (or larger Re) first."""
    disc = complex(c * c - 4 * m * k)
    r = np.sqrt(disc)
    s1, s2 = (-c + r) / (2 * m), (-c - r) / (2 * m)
    if (s2.imag, s2.real) > (s1.imag, s1.real):
        s1, s2 = s2, s1
    return s1, s2


# ---------------- the reduced affine eigenproblem ----------------
@dataclass(eq=False)
class _Reduced:
    """The eigenproblem of the kept (coupled) DOFs at every point of a flattened grid:
    -M^-1 [K0, Gw, Gv, H] and -M^-1 [C0, Gw, Gv, H] per inclination (``bases``) and the
    per-point coefficients [1, k_n, k_n mu, k_t] and [1, c_n, c_n mu, c_t]; the constant
    roots of the dropped DOFs (one row (Im >= 0 root, other root) per DOF)."""

    keep: np.ndarray
    dropped: np.ndarray
    bases: dict
    coef_k: np.ndarray
    coef_c: np.ndarray
    drop_roots: np.ndarray

    @property
    def m(self) -> int:
        return self.keep.size

    def lower_blocks(self, a, idx):
        """-M^-1 K and -M^-1 C at the points ``idx`` (all of inclination ``a``)."""
        bk, bc = self.bases[a]
        m = self.m
        return (self.coef_k[idx] @ bk).reshape(-1, m, m), (self.coef_c[idx] @ bc).reshape(-1, m, m)


def _grid(values: dict, xname: str, xv: np.ndarray, yname: str | None, yv: np.ndarray) -> dict:
    """Every parameter at every point of the grid, flattened row by row (y outer)."""
    ny, nx = yv.size, xv.size
    grid = {k: np.full(ny * nx, values[k], float) for k in PARAMETERS}
    grid[xname] = np.tile(xv, ny)
    if yname is not None:
        grid[yname] = np.repeat(yv, nx)
    return grid


def _reduce(model: AffineContactModel, grid: dict, location: str) -> _Reduced:
    """Drop the decoupled DOFs and build the affine bases (module docstring of
    :mod:`brakesqueal.analysis.maps`, 1-2)."""
    alphas = np.unique(grid["inclination_deg"])
    shape_sets = {a: model.shapes(float(a), location) for a in alphas}
    drop = _decoupled(model, shape_sets.values())
    keep = np.flatnonzero(~drop)
    dropped = np.flatnonzero(drop)
    m = keep.size
    Mi = np.linalg.inv(model.mass[np.ix_(keep, keep)])
    bases = {}
    for a, (Wn, Vt) in shape_sets.items():
        Gw, Gv, H = model.basis(Wn[:, keep], Vt[:, keep])
        K0 = model.stiffness[np.ix_(keep, keep)]
        C0 = model.damping[np.ix_(keep, keep)]
        bk = -np.stack([Mi @ K0, Mi @ Gw, Mi @ Gv, Mi @ H]).reshape(4, m * m)
        bc = -np.stack([Mi @ C0, Mi @ Gw, Mi @ Gv, Mi @ H]).reshape(4, m * m)
        bases[a] = (bk, bc)
    mu, kn, kt = (
        grid["friction_coefficient"],
        grid["normal_stiffness_per_length"],
        grid["tangential_stiffness_per_length"],
    )
    cn, ct = grid["normal_damping_per_length"], grid["tangential_damping_per_length"]
    one = np.ones(mu.size)
    coef_k = np.stack([one, kn, kn * mu, kt], axis=1)
    coef_c = np.stack([one, cn, cn * mu, ct], axis=1)
    # eigenvalues of the dropped DOFs are constant
    drop_roots = np.array(
        [_scalar_roots(model.mass[j, j], model.damping[j, j], model.stiffness[j, j]) for j in dropped], complex
    ).reshape(-1, 2)
    return _Reduced(keep, dropped, bases, coef_k, coef_c, drop_roots)


# ---------------- batched eigenvalues of the kept DOFs ----------------
def _chunks(inclination: np.ndarray, chunk: int) -> list[tuple[float, np.ndarray]]:
    """(alpha, point indices) batches of at most ``chunk`` points sharing one alpha."""
    order_alpha = np.argsort(inclination, kind="stable")
    a_sorted = inclination[order_alpha]
    chunks = []
    start, P = 0, inclination.size
    while start < P:
        stop = min(start + chunk, P)
        a = a_sorted[start]
        same = np.flatnonzero(a_sorted[start:stop] != a)
        if same.size:
            stop = start + int(same[0])
        chunks.append((a, order_alpha[start:stop]))
        start = stop
    return chunks


def _eigenvalues(red: _Reduced, chunks, want_vectors: bool, workers: int):
    """All 2m eigenvalues per point (and the displacement parts of the eigenvectors when
    ``want_vectors``) of the first-order state matrix [[0, I], [-M^-1 K, -M^-1 C]]."""
    m = red.m

    def solve(job):
        a, idx = job
        Lk, Lc = red.lower_blocks(a, idx)
        A = np.zeros((idx.size, 2 * m, 2 * m))
        A[:, :m, m:] = np.eye(m)
        A[:, m:, :m] = Lk
        A[:, m:, m:] = Lc
        if want_vectors:
            lam, vec = np.linalg.eig(A)
            return lam, vec[:, :m, :]
        return np.linalg.eigvals(A), None

    P = red.coef_k.shape[0]
    lam_red = np.empty((P, 2 * m), complex)
    vec_red = np.empty((P, m, 2 * m), complex) if want_vectors else None
    if workers > 1 and len(chunks) > 1:
        with ThreadPoolExecutor(workers) as ex:
            results = list(ex.map(solve, chunks))
    else:
        results = [solve(j) for j in chunks]
    for (_, idx), (lam, vec) in zip(chunks, results):
        lam_red[idx] = lam
        if want_vectors:
            vec_red[idx] = vec
    return lam_red, vec_red


def _spectrum(lam_red: np.ndarray, drop_roots: np.ndarray, shape: tuple):
    """Representatives (Im >= 0 half) of the kept eigenvalues (indices and values), of all
    DOFs (kept, then dropped), and the full spectrum sorted by (Im, Re) in ``shape``."""
    # kept: the m eigenvalues with the largest (Im, Re)
    rep_idx = _top_half(lam_red)
    rep_red = np.take_along_axis(lam_red, rep_idx, -1)
    P, n_drop = lam_red.shape[0], drop_roots.shape[0]
    if n_drop:
        full = np.concatenate([lam_red, np.broadcast_to(drop_roots.ravel(), (P, 2 * n_drop))], axis=1)
        reps = np.concatenate([rep_red, np.broadcast_to(drop_roots[:, 0], (P, n_drop))], axis=1)
    else:
        full, reps = lam_red, rep_red
    so = np.lexsort((full.real, full.imag), axis=-1)
    full = np.take_along_axis(full, so, -1)
    return rep_idx, rep_red, reps, full.reshape(shape)


def _top_half(lam: np.ndarray) -> np.ndarray:
    """Indices of the n 'representative' eigenvalues of each row of 2n: those with the
    largest Im (ties - real pairs - broken by the larger Re)."""
    o = np.lexsort((-lam.real, -lam.imag), axis=-1)
    return np.sort(o[:, : lam.shape[1] // 2], axis=-1)
