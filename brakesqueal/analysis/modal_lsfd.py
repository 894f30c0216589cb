"""Steps 4 and 5 of :mod:`brakesqueal.analysis.modal_extraction`: the LSFD residues of fixed
poles, and the nonlinear refinement of the poles on the relative residual of that fit
(method and equations: that module's docstring)."""

from __future__ import annotations

import numpy as np

# refinement converged to the optimum, not stopped near it: at scipy's default 1e-8 the
# stopping point moved by 1e-5 in f_n and 1e-3 in zeta with the BLAS kernel (the start values
# come from high-order LSCF polynomials, whose roots carry round-off); at 1e-12 every start
# ends at the same least-squares optimum
_LSQ_TOL = 1e-12

__all__ = ["lsfd", "refine_poles"]


def lsfd(frequency_hz, receptance, poles, *, residuals: bool = True, weights=None):
    """Residues A (n_out, n_modes) of the poles (Im > 0) and the fitted receptance
    (:mod:`.modal_extraction` step 4); ``residuals``: with the lower (1/(i w)^2) and upper (constant) terms;
    ``weights`` (n_out, n_freq): weighted least squares (default 1).

    Parameters
    ----------
    frequency_hz : array_like, shape (n_freq,)
        Frequencies [Hz].
    receptance : array_like, shape (n_out, n_freq)
        Receptance FRFs [m/N].
    poles : array_like, shape (n_modes,)
        Poles with Im > 0 [1/s].
    residuals : bool
        Fit the lower and upper residual terms as well.
    weights : array_like or None, shape (n_out, n_freq)
        Least-squares weights (None: 1).

    Returns
    -------
    A : ndarray, shape (n_out, n_modes)
        Complex residues.
    fit : ndarray, shape (n_out, n_freq)
        The fitted receptance [m/N].
    """
    w = 2 * np.pi * np.asarray(frequency_hz, float)
    H = np.atleast_2d(receptance)
    s = np.asarray(poles, complex)
    iw = 1j * w[:, None]
    # real unknowns per mode: A = a + i b -> columns for a and b
    ca = 1 / (iw - s) + 1 / (iw - s.conj())
    cb = 1j / (iw - s) - 1j / (iw - s.conj())
    cols = [ca, cb]
    if residuals:
        cols += [(1 / iw**2), np.ones_like(iw)]
    Phi = np.hstack(cols)
    Ar = np.vstack([Phi.real, Phi.imag])
    m = s.size
    A = np.empty((H.shape[0], m), complex)
    fit = np.empty_like(H, dtype=complex)
    for o, h in enumerate(H):
        wt = np.ones(h.size) if weights is None else np.asarray(weights[o], float)
        wt2 = np.concatenate([wt, wt])
        x = np.linalg.lstsq(Ar * wt2[:, None], wt2 * np.concatenate([h.real, h.imag]), rcond=None)[0]
        A[o] = x[:m] + 1j * x[m : 2 * m]
        fit[o] = Phi @ x
    return A, fit


def _cost(fb, rec, wt, fn, z):
    s = -z * 2 * np.pi * fn + 1j * 2 * np.pi * fn * np.sqrt(1 - z**2)
    _, fit = lsfd(fb, rec, s, weights=wt)
    r = (fit - rec) * wt
    return np.concatenate([r.real.ravel(), r.imag.ravel()])


def refine_poles(frequency_hz, receptance, fn, zeta, *, prune: float = 0.05):
    """Step 5: f_n and zeta of all selected modes by nonlinear least squares on the
    relative FRF residual (the residues solved linearly inside, LSFD), started from the
    LSCF estimates; then modes whose removal raises the residual norm by less than
    ``prune`` (relative) are dropped as noise fits, and the rest refined again; so are
    candidates driven to a bound (zeta 0.4, the band edges). The result is always the
    optimum of the final set of modes (refined after the last drop), whatever set of
    candidates the LSCF diagram proposed.

    Parameters
    ----------
    frequency_hz : array_like, shape (n_freq,)
        Frequencies [Hz].
    receptance : array_like, shape (n_out, n_freq)
        Receptance FRFs [m/N].
    fn : array_like
        Start frequencies [Hz].
    zeta : array_like
        Start damping ratios [-].
    prune : float
        Smallest relative rise of the residual norm that keeps a mode [-].

    Returns
    -------
    fn : ndarray
        Refined frequencies [Hz], ascending.
    zeta : ndarray
        Refined damping ratios [-].
    """
    from scipy.optimize import least_squares

    fb = np.asarray(frequency_hz, float)
    rec = np.atleast_2d(receptance)
    wt = 1.0 / np.maximum(np.abs(rec), 1e-300)
    fn, z = np.asarray(fn, float), np.clip(np.asarray(zeta, float), 1e-6, 0.5)
    while fn.size:  # every pass that does not end the loop drops at least one candidate
        m = fn.size
        lo = np.r_[np.log(fb.min()) * np.ones(m), np.full(m, np.log(1e-6))]
        hi = np.r_[np.log(fb.max()) * np.ones(m), np.full(m, np.log(0.5))]
        x0 = np.clip(np.log(np.concatenate([fn, z])), lo + 1e-12, hi - 1e-12)
        sol = least_squares(
            lambda x, m=m: _cost(fb, rec, wt, np.exp(x[:m]), np.exp(x[m:])),
            x0,
            bounds=(lo, hi),
            x_scale=np.r_[np.full(m, 1e-3), np.ones(m)],
            method="trf",
            ftol=_LSQ_TOL,
            xtol=_LSQ_TOL,
            gtol=_LSQ_TOL,
        )
        fn, z = np.exp(sol.x[:m]), np.exp(sol.x[m:])
        inner = (z < 0.4) & (fn > fb.min() * (1 + 1e-4)) & (fn < fb.max() * (1 - 1e-4))
        if not inner.all():  # driven to a bound: a residual of out-of-band modes, not a mode
            fn, z = fn[inner], z[inner]
            continue
        m = fn.size
        full = np.linalg.norm(_cost(fb, rec, wt, fn, z))
        keep = np.array(
            [
                np.linalg.norm(_cost(fb, rec, wt, np.delete(fn, k), np.delete(z, k))) > (1 + prune) * full
                for k in range(m)
            ],
            bool,
        )
        if keep.all():
            break
        fn, z = fn[keep], z[keep]
    order = np.argsort(fn)
    return fn[order], z[order]
