"""Evaluation of the FRF matrix of a second-order model (thesis eq. 4.18; the model and the
result are in :mod:`brakesqueal.analysis.frf`):

    H(omega) = D (K - omega^2 M + i omega C)^-1 F,

from the poles and residues of the first-order form x' = A x + B f (A = V diag(lambda) V^-1),
    H(omega) = sum_r R_r / (i omega - lambda_r),  R_r = (D V)[:, r] (V^-1 B)[r, :],
or by a direct solve at each frequency (the reference), and the frequency grid that resolves
every lightly damped peak in a band (points placed around each pole).
"""

from __future__ import annotations

import math

import numpy as np

from .._linalg import first_order
from ..errors import ParameterError, check_positive

__all__ = ["poles_residues", "frf_from_poles", "direct_frf", "frequency_grid"]


def poles_residues(M, C, K, F, D):
    """Poles lambda (2n,) and residues R (n_out, n_in, 2n) of H = D (K - w^2 M + i w C)^-1 F.

    Parameters
    ----------
    M, C, K : array_like, shape (n, n)
        Mass, damping and stiffness.
    F : array_like, shape (n, n_in)
        Generalised forces of the inputs.
    D : array_like, shape (n_out, n)
        Displacement outputs.

    Returns
    -------
    lam : ndarray, shape (2 n,)
        Poles [1/s].
    R : ndarray, shape (n_out, n_in, 2 n)
        Residues.
    """
    A, B = first_order(M, C, K, F)
    lam, V = np.linalg.eig(A)
    n = np.shape(M)[0]
    left = np.linalg.solve(V, B)  # V^-1 B
    right = np.asarray(D, float) @ V[:n]  # displacement outputs
    R = right[:, None, :] * left.T[None, :, :]
    return lam, R


def frf_from_poles(lam, R, omega) -> np.ndarray:
    """Receptance H (n_out, n_in, n_freq) = sum_r R_r / (i omega - lambda_r).

    Parameters
    ----------
    lam : ndarray, shape (2 n,)
        Poles [1/s].
    R : ndarray, shape (n_out, n_in, 2 n)
        Residues (:func:`poles_residues`).
    omega : array_like, shape (n_freq,)
        Angular frequencies [rad/s].

    Returns
    -------
    ndarray, shape (n_out, n_in, n_freq)
        Receptance [m/N].
    """
    keep = np.any(R != 0.0, axis=(0, 1))  # poles the points do not see (e.g. disc modes, pin force)
    den = 1.0 / (1j * np.asarray(omega)[None, :] - lam[keep, None])  # (2n, nf)
    return np.einsum("ior,rf->iof", R[:, :, keep], den)


def direct_frf(M, C, K, F, D, omega) -> np.ndarray:
    """Receptance by solving (K - w^2 M + i w C) X = F at every frequency (reference).

    Parameters
    ----------
    M, C, K : array_like, shape (n, n)
        Mass, damping and stiffness.
    F : array_like, shape (n, n_in)
        Generalised forces of the inputs.
    D : array_like, shape (n_out, n)
        Displacement outputs.
    omega : array_like, shape (n_freq,)
        Angular frequencies [rad/s].

    Returns
    -------
    ndarray, shape (n_out, n_in, n_freq)
        Receptance [m/N].
    """
    M, C, K, F, D = (np.asarray(a, float) for a in (M, C, K, F, D))
    out = np.empty((D.shape[0], F.shape[1], len(omega)), complex)
    for k, w in enumerate(omega):
        out[:, :, k] = D @ np.linalg.solve(K - w * w * M + 1j * w * C, F)
    return out


# smallest half-power half-bandwidth resolved, relative to the frequency: a damping ratio of 1e-7
# (far below any structure's, far above the round-off of an undamped pole's Re, ~1e-12 |lambda|)
_DAMPING_FLOOR = 1e-7
# poles with Im below this fraction of the largest |lambda| are rigid-body or real poles
_POLE_RESOLUTION = 1e-9
# grid points within this relative distance are one point: 100 x below the finest offset
# (0.01 half-bandwidths at the damping floor, 1e-9 of the frequency), 100 x above the
# round-off of the pole frequencies (~1e-13)
_MERGE_RTOL = 1e-11


def frequency_grid(lam, f_min: float, f_max: float, step: float, points_per_peak: int = 40) -> np.ndarray:
    """Uniform grid of ``step`` [Hz] plus, around every pole in the band, points at
    offsets of 0.01 ... 30 half-power half-bandwidths (zeta f_n) on both sides and at
    the damped frequency itself, so that each resonance is resolved to 1 % of its
    bandwidth however light its damping (``points_per_peak`` = 0: the uniform grid).

    Parameters
    ----------
    lam : array_like
        Poles [1/s].
    f_min, f_max : float
        Band [Hz], 0 <= f_min < f_max.
    step : float
        Uniform spacing [Hz], > 0.
    points_per_peak : int
        Points added around each pole (0: none).

    Returns
    -------
    ndarray
        Sorted frequencies [Hz] in the band, > 0.

    Raises
    ------
    ParameterError
        ``step`` <= 0 or a band not 0 <= f_min < f_max.
    """
    check_positive("frf.step", step, "Hz")
    if not 0.0 <= f_min < f_max:
        raise ParameterError("frf.f_max", f_max, f"must exceed f_min = {f_min:g} Hz >= 0")
    grid = [np.arange(f_min, f_max + 0.5 * step, step)]
    if points_per_peak > 0:
        off = np.logspace(-2.0, math.log10(30.0), max(points_per_peak // 2, 2))
        lam = np.asarray(lam)
        scale = float(np.max(np.abs(lam))) if lam.size else 1.0
        for p in lam:
            fd = p.imag / (2 * np.pi)
            # a pole whose Im is round-off (a rigid-body or real pole, Im ~ 1e-16 |lambda|) has no
            # peak to resolve: leaving it out keeps the grid the same on every machine
            if f_min <= fd <= f_max and p.imag > _POLE_RESOLUTION * scale:
                hb = abs(p.real) / (2 * np.pi)
                # damping below the floor (undamped, or Re at round-off): no point on the pole itself
                centre = [0.0] if hb > _DAMPING_FLOOR * fd else []
                hb = max(hb, _DAMPING_FLOOR * fd)
                grid.append(fd + hb * np.concatenate([-off[::-1], centre, off]))
    f = np.sort(np.concatenate(grid))
    f = f[(f >= f_min) & (f <= f_max) & (f > 0.0)]
    # points closer than _MERGE_RTOL count as one: a double pole (the cos / sin pair of a disc
    # mode) gives identical offsets on one machine and offsets 1e-13 apart on another
    return f[np.r_[True, np.diff(f) > _MERGE_RTOL * f[1:]]] if f.size else f
