"""Modal parameters from FRFs: least-squares complex frequency (LSCF) poles with a
stabilisation diagram, least-squares frequency-domain (LSFD) residues and shapes.

Method (own implementation; why not ``pyema``/sdypy-EMA 0.31: docs/test_side.md, "FRFs and modal extraction").
1. LSCF (Guillaume et al. 2003, common-denominator model, real coefficients): in the
   band [f_lo, f_hi] with z_k = exp(i omega_k T), T = pi / omega_hi, fit
       H_o(omega_k) ~ N_o(z_k) / d(z_k),  d(z) = sum_j a_j z^j,
   linearised, weighted by 1 / |H_o| (relative errors: a noise proportional to |H|
   weighs every frequency alike); eliminating the numerators gives the reduced normal
   equations sum_o (T_o - S_o^T R_o^-1 S_o) a = 0, solved with a_p = 1 for every model
   order p. Poles s = ln(z_r) / T (roots of d). Real-coefficient LSCF gives conjugate
   pairs; poles with Im > 0, Re < 0 inside the band are kept.
2. Stabilisation diagram: a pole at order p is 'stable' when a pole of order p - 1
   lies within ``tol_frequency`` (relative) in frequency and ``tol_damping`` in damping.
3. Automatic selection: stable poles are clustered in frequency (relative
   width ``cluster_width``); a cluster met at >= ``min_fraction`` of the orders is a
   candidate mode, started at the medians of its poles from the upper half of its orders.
4. LSFD: with the selected poles fixed, per output the complex residues A_r of
       H(omega) = sum_r [A_r / (i omega - s_r) + conj(A_r) / (i omega - conj(s_r))]
                  + L / (i omega)^2 + U       (receptance; lower and upper residuals)
   by linear least squares; the shapes at a driving point j: phi_o = A_o / sqrt(A_j)
   (complex; A_r = phi_o phi_j / (2 i omega_d) for mass-normalised modes).
5. Refinement (:func:`refine_poles`): f_n, zeta of all candidates together by nonlinear
   least squares on the relative residual of the step-4 model (residues solved inside),
   so that closely spaced, overlapping modes (e.g. the (3,0)c mode 26 Hz from the pin's
   second y-bending mode) are not left at the noisy LSCF values; candidates whose removal
   changes the residual by < 5 % are dropped as noise fits.
Damping is given as the viscous ratio zeta = -Re(s) / |s| (% of critical) and as the
equivalent structural (hysteretic) loss factor eta = 2 zeta, equal at resonance; the
thesis' Table 7.1 and Sec. 7.2 state "structural damping ... % critical damping", read
in this project as zeta (as :mod:`brakesqueal.analysis.identify` does).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError, check_choice, check_positive
from .frf import QUANTITIES
from .modal_lsfd import lsfd, refine_poles

_ARC = 0.9  # the band is mapped onto this fraction of the unit circle (FRF zoom)

__all__ = [
    "ExtractedModes",
    "StabilisationDiagram",
    "lscf_poles",
    "stabilisation",
    "select_poles",
    "lsfd",
    "refine_poles",
    "extract_modes",
]


def _to_receptance(frequency_hz, frf, kind):
    check_choice("extraction.quantity", kind, tuple(QUANTITIES))
    w = 2 * np.pi * np.asarray(frequency_hz, float)
    return np.atleast_2d(np.asarray(frf)) / (1j * w) ** QUANTITIES[kind][0]


def lscf_poles(frequency_hz, frf, max_order: int = 40, *, weighting: bool = True) -> list[np.ndarray]:
    """LSCF poles [1/s] for orders 1 .. ``max_order`` (list index = order - 1), from FRFs
    (n_out, n_freq) of one quantity on the analysis band (module docstring, step 1).

    Parameters
    ----------
    frequency_hz : array_like, shape (n_freq,)
        Frequencies of the band [Hz], more than 2 ``max_order`` + 1 of them.
    frf : array_like, shape (n_out, n_freq) or (n_freq,)
        Complex FRFs of one quantity.
    max_order : int
        Highest model order, > 0.
    weighting : bool
        Weight each FRF by 1 / |H| (relative error).

    Returns
    -------
    list of ndarray
        The poles [1/s] of each order 1 .. ``max_order``.

    Raises
    ------
    ParameterError
        Too few frequencies, a shape mismatch or ``max_order`` <= 0.
    """
    f = np.asarray(frequency_hz, float)
    H = np.atleast_2d(np.asarray(frf, complex))
    if H.shape[-1] != f.size or f.size < 2 * max_order + 2:
        raise ParameterError(
            "extraction.frequencies",
            f.size,
            f"need one FRF value per frequency and > 2 x max_order = {2 * max_order} points",
        )
    check_positive("extraction.max_order", max_order)
    w = 2 * np.pi * f
    w0 = w.min()
    T = 2 * np.pi * _ARC / (w.max() - w0)
    X = np.exp(1j * np.outer((w - w0) * T, np.arange(max_order + 1)))  # (nf, p+1)
    R, S, Tm = [], [], []
    for h in H:
        wt = 1.0 / np.maximum(np.abs(h), 1e-300) if weighting else np.ones_like(w)
        Xw = X * wt[:, None]
        R.append(Xw.conj().T @ Xw)
        S.append(-(Xw.conj().T @ (Xw * h[:, None])))
        Tm.append(Xw.conj().T @ (Xw * (np.abs(h) ** 2)[:, None]))
    out = []
    for p in range(1, max_order + 1):
        sl = slice(0, p + 1)
        Mr = sum(t[sl, sl] - s[sl, sl].conj().T @ np.linalg.solve(r[sl, sl], s[sl, sl]) for r, s, t in zip(R, S, Tm))
        a = np.linalg.lstsq(Mr[:p, :p], -Mr[:p, p], rcond=None)[0]
        z = np.roots(np.concatenate([a, [1.0]])[::-1])
        z = z.astype(complex)
        out.append((np.log(np.abs(z)) + 1j * np.mod(np.angle(z), 2 * np.pi)) / T + 1j * w0)
    return out


@dataclass(frozen=True, eq=False)
class StabilisationDiagram:
    """Per order: frequencies [Hz], damping ratios and flags ('f' frequency stable, 's'
    frequency and damping stable, 'o' new) of the physical poles in the band."""

    orders: tuple
    frequencies: tuple
    damping: tuple
    flags: tuple


def _physical(poles, f_lo, f_hi):
    p = poles[(poles.imag > 0) & (poles.real < 0)]
    fn = np.abs(p) / (2 * np.pi)
    keep = (fn >= f_lo) & (fn <= f_hi)
    return fn[keep], (-p.real / np.abs(p))[keep]


def stabilisation(
    poles_by_order, f_lo: float, f_hi: float, tol_frequency: float = 0.005, tol_damping: float = 0.05
) -> StabilisationDiagram:
    """Classify the poles of each order against the previous order (module step 2).

    Parameters
    ----------
    poles_by_order : sequence of ndarray
        Poles [1/s] of orders 1, 2, ... (:func:`lscf_poles`).
    f_lo, f_hi : float
        Band of the physical poles [Hz].
    tol_frequency, tol_damping : float
        Relative changes in frequency and damping ratio of a stable pole [-].

    Returns
    -------
    StabilisationDiagram
        Orders, frequencies [Hz], damping ratios and flags ('o' new, 'f' frequency-stable,
        's' stable).
    """
    orders, freqs, damps, flags = [], [], [], []
    prev_f, prev_z = np.zeros(0), np.zeros(0)
    for p, poles in enumerate(poles_by_order, start=1):
        fn, z = _physical(poles, f_lo, f_hi)
        fl = []
        for fk, zk in zip(fn, z):
            flag = "o"
            if prev_f.size:
                j = int(np.argmin(np.abs(prev_f - fk)))
                if abs(prev_f[j] - fk) <= tol_frequency * fk:
                    flag = "s" if abs(prev_z[j] - zk) <= tol_damping * zk else "f"
            fl.append(flag)
        orders.append(p)
        freqs.append(fn)
        damps.append(z)
        flags.append(tuple(fl))
        prev_f, prev_z = fn, z
    return StabilisationDiagram(tuple(orders), tuple(freqs), tuple(damps), tuple(flags))


def select_poles(diagram: StabilisationDiagram, cluster_width: float = 0.002, min_fraction: float = 0.3):
    """(frequencies [Hz], damping ratios, count of poles) of the modes picked from the
    diagram (module step 3), by frequency: clusters of stable poles. The start
    estimate of a cluster is the median over its poles from the upper half of its orders
    (low orders are biased where several modes share the band).

    Parameters
    ----------
    diagram : StabilisationDiagram
        The diagram of :func:`stabilisation`.
    cluster_width : float
        Largest relative width of a cluster of stable poles [-].
    min_fraction : float
        Smallest share of the orders a cluster must appear in [-] (at least two orders).

    Returns
    -------
    frequency_hz : ndarray
        Mode frequencies [Hz], ascending.
    damping_ratio : ndarray
        Damping ratios [-].
    count : ndarray of int
        Stable poles per cluster.
    """
    fs, zs, os_ = [], [], []
    for p, f, z, fl in zip(diagram.orders, diagram.frequencies, diagram.damping, diagram.flags):
        for fk, zk, c in zip(f, z, fl):
            if c == "s" and zk < 0.2:
                fs.append(fk)
                zs.append(zk)
                os_.append(p)
    if not fs:
        return np.zeros(0), np.zeros(0), np.zeros(0, int)
    order = np.argsort(fs)
    fs, zs, os_ = np.asarray(fs)[order], np.asarray(zs)[order], np.asarray(os_)[order]
    groups, start = [[0]], fs[0]  # complete linkage: a cluster spans at most cluster_width (no chaining)
    for k in range(1, fs.size):
        if fs[k] - start > cluster_width * fs[k]:
            groups.append([])
            start = fs[k]
        groups[-1].append(k)
    need = max(2, int(np.ceil(min_fraction * len(diagram.orders))))
    out_f, out_z, out_n = [], [], []
    for g in map(np.asarray, groups):
        if np.unique(os_[g]).size >= need:
            top = g[os_[g] >= np.median(os_[g])]
            out_f.append(float(np.median(fs[top])))
            out_z.append(float(np.median(zs[top])))
            out_n.append(int(g.size))
    return np.array(out_f), np.array(out_z), np.array(out_n, int)


@dataclass(frozen=True, eq=False)
class ExtractedModes:
    """Natural frequencies [Hz], damping ratios zeta, loss factors eta = 2 zeta, the
    residues (n_out, n_modes) of the receptance, shapes (scaled at ``driving_point``,
    else residues), the diagram and the FRF reconstruction error (relative RMS)."""

    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    residues: np.ndarray
    shapes: np.ndarray
    diagram: StabilisationDiagram
    stable_count: np.ndarray
    reconstruction: np.ndarray
    reconstruction_error: float
    settings: dict = field(default_factory=dict)

    @property
    def loss_factor(self) -> np.ndarray:
        return 2.0 * self.damping_ratio

    def table(self) -> list[dict]:
        return [
            {
                "mode": k + 1,
                "frequency_hz": float(f),
                "damping_pct_critical": float(100 * z),
                "loss_factor": float(2 * z),
                "stable_poles": int(n),
            }
            for k, (f, z, n) in enumerate(zip(self.frequency_hz, self.damping_ratio, self.stable_count))
        ]


def extract_modes(
    frequency_hz,
    frf,
    kind: str = "receptance",
    *,
    band=None,
    max_order: int = 40,
    driving_point: int | None = None,
    cluster_width: float = 0.002,
    min_fraction: float = 0.3,
    tol_frequency: float = 0.005,
    tol_damping: float = 0.2,
    refine: bool = True,
) -> ExtractedModes:
    """LSCF + stabilisation + automatic selection (+ nonlinear refinement, step 5) + LSFD
    on FRFs (n_out, n_freq) of ``kind`` (receptance, mobility, accelerance);
    ``band`` = (f_lo, f_hi) [Hz].

    Parameters
    ----------
    frequency_hz : array_like, shape (n_freq,)
        Frequencies [Hz].
    frf : array_like, shape (n_out, n_freq)
        Complex FRFs of ``kind``.
    kind : str
        'receptance', 'mobility' or 'accelerance'.
    band : (float, float) or None
        Analysis band (f_lo, f_hi) [Hz] (None: all frequencies).
    max_order : int
        Highest LSCF order.
    driving_point : int or None
        Row of the driving-point FRF used to scale the shapes (None: shapes are residues).
    cluster_width, min_fraction
        As :func:`select_poles`.
    tol_frequency, tol_damping
        As :func:`stabilisation`.
    refine : bool
        Refine the poles by nonlinear least squares (step 5).

    Returns
    -------
    ExtractedModes
        Frequencies [Hz], damping ratios, residues, shapes, the diagram, the fit and its
        relative error.

    Raises
    ------
    ParameterError
        A band with f_lo >= f_hi, non-finite FRF values or too few frequencies.
    """
    f = np.asarray(frequency_hz, float)
    H = np.atleast_2d(np.asarray(frf, complex))
    (lo, hi), rows, fb, Hb = _band_frfs(f, H, band)
    poles = lscf_poles(fb, Hb, max_order)
    diag = stabilisation(poles, lo, hi, tol_frequency, tol_damping)
    fn0, z0, count0 = select_poles(diag, cluster_width, min_fraction)
    rec = _to_receptance(fb, Hb, kind)
    fn, z = refine_poles(fb, rec, fn0, z0) if refine else (fn0, z0)
    count = np.array([count0[np.argmin(np.abs(fn0 - f))] for f in fn], int)
    s = -z * 2 * np.pi * fn + 1j * 2 * np.pi * fn * np.sqrt(1 - z**2)
    A, fit, shapes = _residues_and_shapes(fb, rec, s, rows, driving_point)
    err = float(np.sqrt(np.mean(np.abs(fit - rec) ** 2) / np.mean(np.abs(rec) ** 2)))
    settings = {
        "kind": kind,
        "band_hz": [lo, hi],
        "max_order": max_order,
        "cluster_width": cluster_width,
        "min_fraction": min_fraction,
        "tol_frequency": tol_frequency,
        "tol_damping": tol_damping,
        "refine": refine,
        "lscf_frequency_hz": fn0.tolist(),
        "lscf_damping_ratio": z0.tolist(),
    }
    return ExtractedModes(fn, z, A, shapes, diag, count, fit, err, settings)


def _band_frfs(f, H, band):
    """((f_lo, f_hi), rows kept, frequencies, FRFs) of the analysis band of :func:`extract_modes`:
    the FRFs that are (numerically) zero in the band are dropped, as they carry no information."""
    lo, hi = (f.min(), f.max()) if band is None else (float(band[0]), float(band[1]))
    if not lo < hi:
        raise ParameterError("extraction.band", band, "must be (f_lo, f_hi) with f_lo < f_hi [Hz]")
    sel = (f >= lo) & (f <= hi)
    size = np.max(np.abs(H[:, sel]), axis=1)
    rows = size > 1e-6 * size.max()
    fb, Hb = f[sel], H[np.ix_(rows, sel)]
    if not np.all(np.isfinite(Hb)):
        raise ParameterError("extraction.frf", "non-finite values", "must be finite in the band")
    return (lo, hi), rows, fb, Hb


def _residues_and_shapes(fb, rec, s, rows, driving_point):
    """(residues of all FRF rows, zero for the dropped ``rows``; fitted receptance; shapes scaled
    at ``driving_point``, else the residues) of the poles ``s`` by LSFD (module step 4)."""
    A, fit = lsfd(fb, rec, s)
    if not rows.all():  # residues of the dropped FRFs are zero
        full = np.zeros((rows.size, A.shape[1]), complex)
        full[rows] = A
        A = full
    shapes = A.copy()
    if driving_point is not None and s.size and rows[driving_point]:
        shapes = A / np.sqrt(A[driving_point] * 2j * s.imag)[None, :] * (2j * s.imag)[None, :]
    return A, fit, shapes
