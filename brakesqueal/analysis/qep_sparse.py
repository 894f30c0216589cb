"""Large sparse QEPs (:mod:`.qep`): the eigenvalues in a frequency band by shift-invert Krylov
on the linearisation, and the industrial alternative, projection on undamped modes.

Band solve (:func:`band_modes`). The band is the region F0 <= Im(lambda) / 2 pi <= F1,
|Re lambda| <= zeta_max |lambda| (a mode damped more than ``zeta_max`` cannot squeal). For a
shift sigma = i omega_c on the imaginary axis, ARPACK (implicitly restarted Arnoldi, scipy
``eigs``) finds the ``nev`` eigenvalues theta of largest modulus of
    OP = (A - sigma B)^-1 B,   A = [[0, I], [-K, -D]],  B = [[I, 0], [0, M]],
lambda = sigma + 1 / theta: the nev eigenvalues of the QEP nearest sigma. One complex sparse
LU (SuperLU) of Q(sigma) = sigma^2 M + sigma D + K (n x n, not 2n x 2n) applies OP:
    OP [a; y] = [u; a + sigma u],   u = -Q(sigma)^-1 (M y + (D + sigma M) a).
All eigenvalues inside the disc |lambda - sigma| < r (r: distance of the farthest of the
nev) are then found, so the disc covers the band between omega_c - h and omega_c + h, where
the band's edge |Re| = kappa Im (kappa = zeta_max / sqrt(1 - zeta_max^2)) leaves the disc (a
shift whose disc does not reach across the band is solved again with twice the nev). Shifts are placed from F0 upwards
until the covered stretches join past F1 (a shift whose stretch leaves a gap is followed by one nearer); an eigenvalue
found by several shifts is kept once: each new one is matched one-to-one to the nearest kept one
within ``match_tol`` |lambda| (a genuine double stays two), and the largest difference of
matched copies is reported. Deterministic: the ARPACK start vector is fixed (``seed``).

Projection (:func:`projection_basis`, :func:`project`): the ``n_modes`` lowest undamped modes
Phi of (K1, M) (symmetric part of K1; shift-invert Lanczos about a small negative shift so
that rigid-body modes are included), mass-normalised; the reduced matrices Phi^T X Phi of every
matrix X; their dense QEP at each speed, the Ritz vectors lifted back, x = Phi y. Its error is
measured by :func:`compare_modes` against the full band solve.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sparse
import scipy.sparse.linalg as spla

from .._ordering import PermutedLU, have_metis, nested_dissection
from ..errors import NumericalError, ParameterError, check_count, check_positive, check_range
from .qep import NAMES, QepModes, SpeedMatrices, backward_errors, modes_from_pairs

__all__ = ["BandSettings", "band_modes", "projection_basis", "project", "compare_modes", "ORDERINGS"]

#: the LU orderings of the band solve ("auto": METIS_ND where pymetis is installed)
ORDERINGS = ("auto", "METIS_ND", "MMD_AT_PLUS_A", "COLAMD", "MMD_ATA", "NATURAL")


@dataclass(frozen=True)
class BandSettings:
    """Band solve settings: band [f0_hz, f1_hz], ``zeta_max`` (band half-width in damping
    ratio), ``nev`` eigenvalues per shift, ARPACK ``tol`` (0: machine precision), ``match_tol``
    (relative, for the deduplication), ``max_shifts``, ``seed`` of the fixed start vector,
    ``ordering`` of the sparse LU: ``"auto"`` (METIS nested dissection where pymetis is
    installed, else SuperLU's MMD_AT_PLUS_A), ``"METIS_ND"`` or a SuperLU column ordering."""

    f0_hz: float
    f1_hz: float
    zeta_max: float = 0.1
    nev: int = 24
    tol: float = 0.0
    match_tol: float = 1e-6
    max_shifts: int = 400
    seed: int = 2016
    ordering: str = "auto"

    def __post_init__(self):
        f0 = check_positive("band.f0_hz", self.f0_hz, "Hz")
        check_range("band.f1_hz", self.f1_hz, f0, np.inf, lo_open=True)
        check_range("band.zeta_max", self.zeta_max, 0.0, 0.9)
        check_count("band.nev", self.nev, 2, 2000)
        check_count("band.max_shifts", self.max_shifts, 1, 100000)
        check_range("band.match_tol", self.match_tol, 0.0, 1e-2, lo_open=True)
        if self.ordering not in ORDERINGS:
            raise ParameterError("band.ordering", self.ordering, "must be one of " + ", ".join(ORDERINGS))
        if self.ordering == "METIS_ND" and not have_metis():
            raise ParameterError("band.ordering", self.ordering, "needs pymetis (extra qep)")


class _Shift:
    """The factorised Q(sigma) and ARPACK at one shift."""

    def __init__(self, M, D, K, sigma: complex, ordering: str, perm: np.ndarray | None = None):
        Q = (K.astype(complex) + sigma * D + (sigma * sigma) * M).tocsc()
        try:
            self.lu = PermutedLU(Q, perm) if perm is not None else spla.splu(Q, permc_spec=ordering)
        except RuntimeError as exc:  # exactly singular: an eigenvalue at the shift
            raise NumericalError(f"QEP band solve: Q(sigma) singular at sigma = {sigma:.6g} ({exc})") from None
        self.M, self.DsM, self.sigma, self.n = M, (D + sigma * M).tocsr(), sigma, M.shape[0]
        self.fill = int(self.lu.nnz)  # (lu.L / lu.U would copy the factors)

    def matvec(self, z):
        n = self.n
        z = np.asarray(z).ravel()
        a, y = z[:n], z[n:]
        u = -self.lu.solve(self.M @ y + self.DsM @ a)
        return np.concatenate([u, a + self.sigma * u])

    def solve(self, nev: int, tol: float, v0: np.ndarray):
        n2 = 2 * self.n
        op = spla.LinearOperator((n2, n2), matvec=self.matvec, dtype=complex)
        ncv = min(n2 - 1, max(2 * nev + 1, nev + 20))
        try:
            theta, Z = spla.eigs(op, k=nev, which="LM", v0=v0, ncv=ncv, tol=tol, maxiter=2000)
        except spla.ArpackNoConvergence as exc:
            raise NumericalError(
                f"QEP band solve: ARPACK did not converge at shift {self.sigma:.6g} "
                f"({len(exc.eigenvalues)} of {nev} eigenvalues)"
            ) from None
        lam = self.sigma + 1.0 / theta
        return lam, Z[: self.n]


def _stretch(lam, sigma: complex, kappa: float):
    """(r, h): radius of the found disc and the half-length of the band it covers, the band's
    |Re| <= kappa Im being inside the disc up to Im = omega_c + h:
    h^2 + kappa^2 (omega_c + h)^2 = r^2."""
    r = float(np.max(np.abs(lam - sigma))) * (1.0 - 1e-9)
    c, k2 = sigma.imag, kappa * kappa
    disc = r * r * (1.0 + k2) - k2 * c * c
    h = (-k2 * c + np.sqrt(disc)) / (1.0 + k2) if disc > 0 else 0.0
    return r, max(h, 0.0)


class _Kept:
    """The eigenpairs kept so far and the one-to-one matching of new copies."""

    def __init__(self, tol: float):
        self.lam: list[complex] = []
        self.vec: list[np.ndarray] = []
        self.tol = tol
        self.max_mismatch = 0.0
        self.missed = 0

    def add(self, lam, X, sigma: complex, r: float) -> None:
        inside = np.flatnonzero(np.abs(lam - sigma) < r)
        old = np.array(self.lam, complex)
        pool = set(np.flatnonzero(np.abs(old - sigma) < r).tolist()) if old.size else set()
        wanted = len(pool)
        for k in inside[np.argsort(np.abs(lam[inside] - sigma), kind="stable")]:
            z = complex(lam[k])
            cand = sorted(pool, key=lambda j: (abs(old[j] - z), j))
            if cand and abs(old[cand[0]] - z) <= self.tol * abs(z):
                self.max_mismatch = max(self.max_mismatch, abs(old[cand[0]] - z) / abs(z))
                pool.discard(cand[0])
                continue
            self.lam.append(z)
            self.vec.append(X[:, k])
        self.missed += len(pool) if wanted else 0


def _solve_shift(sh, nev: int, tol: float, v0, sigma: complex, kappa: float):
    """(lam, X, radius, half-width covered, nev) of one shift ``sigma``: the ``nev`` nearest
    eigenpairs, doubled (up to 2 n - 2) while they do not reach across the band."""
    n2 = v0.size
    lam, X = sh.solve(nev, tol, v0)
    r, h = _stretch(lam, sigma, kappa)
    while h <= 0.0 and nev < n2 - 2:  # the nev nearest do not reach across the band: more
        nev = min(2 * nev, n2 - 2)
        lam, X = sh.solve(nev, tol, v0)
        r, h = _stretch(lam, sigma, kappa)
    return lam, X, r, h, nev


def band_modes(
    M,
    D,
    K,
    settings: BandSettings,
    speed: float = 0.0,
    *,
    vectors: bool = True,
    neutral_tol: float = 1e-9,
    progress=None,
) -> tuple[QepModes, dict]:
    """The modes of (lambda^2 M + lambda D + K) x = 0 in the band of ``settings`` (module docstring).

    Parameters
    ----------
    M, D, K : sparse
        Mass, damping and stiffness at one speed.
    settings : BandSettings
        Band and solver settings.
    speed : float
        The speed they belong to (recorded only).
    vectors : bool
        Keep the eigenvectors' displacement parts.
    neutral_tol : float
        Stability rule (:class:`~.qep.QepModes`).
    progress : callable or None
        Called with a line per shift.

    Returns
    -------
    (QepModes, dict)
        The band's modes and solver facts (shifts, LU fill, backward error, deduplication).

    Raises
    ------
    ParameterError
        The problem is too small for a band solve.
    NumericalError
        The shifts do not cover the band.
    """
    M, D, K = (sparse.csr_matrix(a, dtype=float) for a in (M, D, K))
    s = settings
    n = M.shape[0]
    nev = min(s.nev, 2 * n - 2)
    if nev < 1:
        raise ParameterError("band.nev", s.nev, "the problem is too small for a band solve; use the dense solver")
    w0, w1 = 2 * np.pi * s.f0_hz, 2 * np.pi * s.f1_hz
    ordering = s.ordering
    if ordering == "auto":
        ordering = "METIS_ND" if have_metis() else "MMD_AT_PLUS_A"
    kept, shifts, fills, nev = _cover_band(M, D, K, s, nev, ordering, progress)
    lam = np.array(kept.lam, complex)
    X = np.array(kept.vec).T if kept.lam else np.zeros((n, 0), complex)
    inb = (lam.imag >= w0) & (lam.imag <= w1) & (np.abs(lam.real) <= s.zeta_max * np.abs(lam))
    lam, X = lam[inb], X[:, inb]
    eta = backward_errors(M, D, K, lam, X) if lam.size else np.zeros(0)
    info = {
        "method": "shift-invert Arnoldi (scipy ARPACK) on the companion linearisation, SuperLU",
        "ordering": ordering,
        "n_dofs": n,
        "shifts": shifts,
        "n_shifts": len(shifts),
        "nev_per_shift_last": nev,
        "lu_fill_max": max(fills),
        "max_backward_error": float(eta.max()) if eta.size else 0.0,
        "dedup_max_relative_mismatch": kept.max_mismatch,
        "dedup_unmatched_in_overlap": kept.missed,
        "band_hz": [s.f0_hz, s.f1_hz],
        "zeta_max": s.zeta_max,
    }
    return modes_from_pairs(speed, lam, X if vectors else None, neutral_tol), info


def _cover_band(M, D, K, s, nev, ordering, progress):
    """(kept eigenpairs, shift records, LU fills, last nev): the shifts of :func:`band_modes`
    placed from F0 upwards until their covered stretches join past F1 (module docstring),
    with the fill-reducing ``ordering`` of the LU."""
    n = M.shape[0]
    w0, w1 = 2 * np.pi * s.f0_hz, 2 * np.pi * s.f1_hz
    kappa = s.zeta_max / np.sqrt(1.0 - s.zeta_max**2)  # |Re| <= kappa Im in the band
    rng = np.random.default_rng(s.seed)
    v0 = rng.standard_normal(2 * n) + 1j * rng.standard_normal(2 * n)
    kept = _Kept(s.match_tol)
    lo, centre, shifts, fills = w0, w0, [], []
    perm = nested_dissection(M, D, K) if ordering == "METIS_ND" else None
    while lo < w1:
        if len(shifts) >= s.max_shifts:
            raise NumericalError(f"QEP band solve: {s.max_shifts} shifts did not cover the band (raise band.nev)")
        sh = _Shift(M, D, K, 1j * centre, ordering, perm)
        lam, X, r, h, nev = _solve_shift(sh, nev, s.tol, v0, 1j * centre, kappa)
        kept.add(lam, X, 1j * centre, r)
        shifts.append({"centre_hz": centre / (2 * np.pi), "radius_hz": r / (2 * np.pi), "covers_hz": h / (2 * np.pi)})
        fills.append(sh.fill)
        if progress is not None:
            progress(f"shift {len(shifts)} at {centre / (2 * np.pi):.1f} Hz covers +-{h / (2 * np.pi):.1f} Hz")
        del sh
        if h <= 0.0:
            raise NumericalError(
                f"QEP band solve: all {nev} eigenvalues near {centre / (2 * np.pi):.1f} Hz do "
                f"not reach past the band's damping limit zeta_max = {s.zeta_max}"
            )
        if centre - h <= lo:  # joins the covered stretch
            lo = centre + h
            centre = lo + 0.8 * h
        else:  # a gap below this shift: place the next one nearer
            centre = lo + 0.5 * h
    return kept, shifts, fills, nev


# ---------------------------------------------------------------------------------------
def projection_basis(sm: SpeedMatrices, n_modes: int, shift_hz: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """(frequencies [Hz], Phi (n, n_modes)): the lowest undamped modes of (K1_sym, M),
    mass-normalised, by shift-invert Lanczos about -(2 pi shift_hz)^2.

    Parameters
    ----------
    sm : SpeedMatrices
        The model (M symmetric positive definite).
    n_modes : int
        Number of modes kept.
    shift_hz : float
        Magnitude of the negative shift.

    Returns
    -------
    (ndarray, ndarray)

    Raises
    ------
    NumericalError
        The eigen-solution (eigsh) failed.
    """
    n = sm.n
    check_count("projection.n_modes", n_modes, 1, max(1, n - 2))
    K1 = sm.K1 if sm.K1 is not None else sparse.csr_matrix((n, n))
    K1 = 0.5 * (K1 + K1.T)
    sigma = -((2 * np.pi * check_positive("projection.shift_hz", shift_hz, "Hz")) ** 2)
    if sparse.issparse(sm.M):
        try:
            lam, Phi = spla.eigsh(
                sparse.csc_matrix(K1), k=n_modes, M=sparse.csc_matrix(sm.M), sigma=sigma, which="LM", v0=np.ones(n)
            )
        except (RuntimeError, spla.ArpackError) as exc:
            raise NumericalError(f"projection basis: eigsh failed ({exc})") from None
    else:
        from scipy import linalg

        lam, Phi = linalg.eigh(np.asarray(K1), np.asarray(sm.M), subset_by_index=[0, n_modes - 1])
    order = np.argsort(lam)
    lam, Phi = lam[order], Phi[:, order]
    mm = np.einsum("ik,ik->k", Phi, sm.M @ Phi)
    Phi = Phi / np.sqrt(mm)[None, :]
    big = np.argmax(np.abs(Phi), axis=0)
    Phi = Phi * np.sign(Phi[big, np.arange(Phi.shape[1])])[None, :]  # fixed sign
    return np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi), Phi


def project(sm: SpeedMatrices, Phi: np.ndarray) -> SpeedMatrices:
    """The reduced model Phi^T X Phi of every matrix X of ``sm`` (dense).

    Parameters
    ----------
    sm : SpeedMatrices
        The full matrices.
    Phi : ndarray, shape (n, k)
        The reduction basis (e.g. undamped modes).

    Returns
    -------
    SpeedMatrices
        Dense (k, k) matrices.
    """
    red = {}
    for name in NAMES:
        mat = getattr(sm, name)
        if mat is not None:
            red[name] = np.asarray(Phi.T @ (mat @ Phi))
    return SpeedMatrices(source=f"{sm.source} projected on {Phi.shape[1]} undamped modes", **red)


def compare_modes(reference: QepModes, approx: QepModes) -> dict:
    """Error of ``approx`` against ``reference`` (same speed): each reference eigenvalue paired
    with its nearest approximation; max relative frequency error [%], max |Re| error [1/s],
    max |lambda| error relative to |lambda| and the count of reference modes.

    Parameters
    ----------
    reference, approx : QepModes
        Modes at the same speed.

    Returns
    -------
    dict
        reference_modes, approx_modes, max_frequency_error_pct [%], max_real_part_error_per_s
        [1/s], max_relative_eigenvalue_error and distinct_pairings (or only the counts if one is
        empty).
    """
    if reference.eigenvalues.size == 0:
        return {"reference_modes": 0}
    a = approx.eigenvalues
    if a.size == 0:
        return {"reference_modes": int(reference.eigenvalues.size), "missing": int(reference.eigenvalues.size)}
    dist = np.abs(reference.eigenvalues[:, None] - a[None, :])
    j = np.argmin(dist, axis=1)
    ref = reference.eigenvalues
    got = a[j]
    df = np.abs(np.abs(got.imag) - np.abs(ref.imag)) / np.abs(ref.imag)
    return {
        "reference_modes": int(ref.size),
        "approx_modes": int(a.size),
        "max_frequency_error_pct": float(100 * df.max()),
        "max_real_part_error_per_s": float(np.abs(got.real - ref.real).max()),
        "max_relative_eigenvalue_error": float((np.abs(got - ref) / np.abs(ref)).max()),
        "distinct_pairings": int(np.unique(j).size),
    }
