"""Modal parameter extraction (LSCF poles, stabilisation, LSFD shapes) against closed-form
modal FRFs and against the pin-on-disc model's own eigenvalues (thesis Ch. 7: ICATS-style
extraction of natural frequency and damping from stepped-sine FRFs, Table 7.1)."""

import numpy as np
import pytest

from brakesqueal._linalg import mac
from brakesqueal.analysis.frf import FrfPoint, force_distribution, frf_from_poles, model_matrices, poles_residues
from brakesqueal.analysis.modal_extraction import extract_modes

FN = np.array([1340.0, 1410.0, 2640.0, 2700.0])
ZETA = np.array([0.0035, 0.006, 0.0065, 0.009])
PHI = np.array([[1.0, 0.5, 0.3, -1.0], [0.4, -1.0, 0.8, 0.5], [0.2, 0.3, -0.7, 1.0]])


def _modal_mobility(f):
    w, w0 = 2 * np.pi * f, 2 * np.pi * FN
    H = sum(PHI[:, [k]] * PHI[0, k] / (w0[k] ** 2 - w**2 + 2j * ZETA[k] * w0[k] * w) for k in range(4))
    return 1j * w * H


def _noisy(H, level, seed=1):
    rng = np.random.default_rng(seed)
    return H * (1 + level * (rng.standard_normal(H.shape) + 1j * rng.standard_normal(H.shape)) / np.sqrt(2))


@pytest.mark.validation
@pytest.mark.parametrize("band", [(1100.0, 2900.0), (1200.0, 1550.0), (2500.0, 2850.0)])
def test_closed_form_modes_exact(band):
    """Expected: the closed-form four-mode mobility's own f_n, zeta (1e-5, 1e-2 relative:
    the refinement's model has only two residual terms for the modes outside the band)
    and shapes (MAC > 0.9999 with the driving-point scaling), noise-free, in any band."""
    f = np.arange(1000.0, 3000.0, 1.0)
    ex = extract_modes(f, _modal_mobility(f), "mobility", band=band, max_order=30, driving_point=0)
    inside = (FN > band[0]) & (FN < band[1])
    assert ex.frequency_hz.size == inside.sum()
    np.testing.assert_allclose(ex.frequency_hz, FN[inside], rtol=1e-5)
    np.testing.assert_allclose(ex.damping_ratio, ZETA[inside], rtol=1e-2)
    np.testing.assert_allclose(ex.loss_factor, 2 * ZETA[inside], rtol=1e-2)
    lscf = np.array(ex.settings["lscf_frequency_hz"])  # before the refinement: LSCF alone
    np.testing.assert_allclose(lscf, FN[inside], rtol=1e-6)
    m = mac(ex.shapes, PHI[:, inside].astype(complex))
    assert np.all(np.diag(m) > 0.9999)
    # shapes scaled at the driving point are the mass-normalised ones (up to sign)
    np.testing.assert_allclose(np.abs(ex.shapes), np.abs(PHI[:, inside]), rtol=1e-2, atol=1e-3)


@pytest.mark.validation
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_closed_form_modes_with_noise(seed):
    """Expected: closed-form f_n within 0.1 %, zeta within 5 % from FRFs with 1 %
    relative complex noise (the accuracy goal of the extraction), three noise realisations."""
    f = np.arange(1000.0, 3000.0, 1.0)
    ex = extract_modes(f, _noisy(_modal_mobility(f), 0.01, seed), "mobility", band=(1100.0, 2900.0))
    assert ex.frequency_hz.size == 4
    assert np.all(np.abs(ex.frequency_hz / FN - 1) < 1e-3)
    assert np.all(np.abs(ex.damping_ratio / ZETA - 1) < 0.05)


@pytest.mark.validation
@pytest.mark.parametrize("band", [(1100.0, 1350.0), (2550.0, 2750.0)])
def test_model_modes_from_noisy_model_frfs(fig55_system, band):
    """Expected: the linear model's own eigenvalues (natural frequency |lambda| / 2 pi within
    0.1 %, damping ratio -Re / |lambda| within 5 %) from its computed point and transfer
    mobilities on a 1 Hz grid (as the thesis' stepped-sine tests) with 1 % noise. Pin in
    contact at rest (Sec. 7.3), disc with 0.2 % modal damping added (the default disc has
    none: an undamped mode has no damping to recover)."""
    s = fig55_system
    M, C, K = model_matrices(s)
    C = C.copy()
    C[: s.nd, : s.nd] += np.diag(2 * 0.002 * s.disc.omega)
    pts = [FrfPoint("disc", 0.12, 20.0), FrfPoint("disc", 0.14, 55.0), FrfPoint("pin", direction="y")]
    F = force_distribution(s, pts[0])[:, None]
    D = np.vstack([force_distribution(s, p) for p in pts])
    lam, R = poles_residues(M, C, K, F, D)
    f = np.arange(band[0] - 50.0, band[1] + 50.0, 1.0)
    H = 1j * 2 * np.pi * f * frf_from_poles(lam, R, 2 * np.pi * f)[:, 0, :]
    p = lam[(lam.imag > 0)]
    fn = np.abs(p) / (2 * np.pi)
    seen = (fn > band[0]) & (fn < band[1]) & (np.abs(R[:, 0, lam.imag > 0]).max(axis=0) > 1e-3 * np.abs(R).max())
    ex = extract_modes(f, _noisy(H, 0.01), "mobility", band=band, max_order=30)
    assert ex.frequency_hz.size == seen.sum()
    for fk, zk in zip(fn[seen], (-p.real / np.abs(p))[seen]):
        j = np.argmin(np.abs(ex.frequency_hz - fk))
        assert abs(ex.frequency_hz[j] / fk - 1) < 1e-3
        assert abs(ex.damping_ratio[j] / zk - 1) < 0.05
