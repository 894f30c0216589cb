"""Cross-checks of brakesqueal.modal.plate (exact Bessel solution) against an
independent 1-D Hermite finite-element solver (tests/_plate_fe.py) and literature.

Discs (both clamped at the hub radius b, free at the rim a):
  * thesis disc (Sec. 4.3; E written out, the default is the calibrated 200e9): a=0.150, b=0.0114, h=0.020, E=212e9,
    rho=8330, nu=0.3
  * thesis Ch. 2 aluminium disc: a=0.179, b=0.008, h=0.0227, E=70e9, rho=2720,
    nu=0.33
All (n, m) modes below F_MAX = 20 kHz are compared.

Tolerances
----------
Frequencies: the FE model is a conforming Rayleigh-Ritz discretisation, so its
eigenvalues lie *above* the exact ones and converge as O(h^4) for Hermite cubics
(checked in test_fe_converges_from_above_at_fourth_order). With 70 elements
graded 8:1 towards b the observed FE-minus-exact error is <= 2e-6 relative for
every mode below 20 kHz (20 elements: <= 2.5e-4, and (20/70)^4 * 2.5e-4 ~ 1.7e-6).
REL_TOL_FREQ = 1e-5 leaves a 5x margin over the discretisation error while being
>200x tighter than the effect of a wrong boundary-condition term (dropping
the (1-nu) n^2 twisting term of the free-edge Kirchhoff shear in plate.py was
tried: it shifts the n >= 1 frequencies of the thesis disc by 0.2 % to 23 %).
Shapes: displacement error O(h^4), slope O(h^3); observed <= 8e-6 (values,
relative to max|R|) and <= 9e-5 (slopes, relative to max|R'|), tolerances 5e-5
and 5e-4.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from scipy import integrate

from brakesqueal.modal.plate import AnnularPlate, plate_modes

from _plate_fe import assemble, fe_plate_modes, graded_mesh

pytestmark = pytest.mark.validation

F_MAX = 20e3  # [Hz]
N_EL = 70
GRADING = 8.0
REL_TOL_FREQ = 1e-5
TOL_SHAPE = 5e-5
TOL_SLOPE = 5e-4

DISCS = {
    "thesis_steel": AnnularPlate(youngs_modulus=212e9),  # thesis Sec. 4.3 (the default is the calibrated 200e9)
    "ch2_aluminium": AnnularPlate(
        outer_radius=0.179,
        inner_radius=0.008,
        thickness=0.0227,
        youngs_modulus=70e9,
        density=2720.0,
        poisson_ratio=0.33,
    ),
}


def _geo(p: AnnularPlate) -> dict:
    return dict(
        a=p.outer_radius, b=p.inner_radius, h=p.thickness, E=p.youngs_modulus, rho=p.density, nu=p.poisson_ratio
    )


@functools.lru_cache(maxsize=None)
def _exact(name: str):
    return plate_modes(DISCS[name], F_MAX)


@functools.lru_cache(maxsize=None)
def _fe(name: str, n: int, n_el: int = N_EL):
    return fe_plate_modes(n, n_el=n_el, ratio=GRADING, **_geo(DISCS[name]))


def _cn(n: int) -> float:
    return 2.0 * np.pi if n == 0 else np.pi


# --------------------------------------------------------------------------- FE itself


def test_fe_stiffness_matches_cartesian_energy():
    """q^T K q of the FE model equals 2U from the *Cartesian* plate energy.

    U = D/2 int [(w_xx + w_yy)^2 - 2(1-nu)(w_xx w_yy - w_xy^2)] dA, with the second
    derivatives of w(x, y) = W(r) cos(n theta) taken by central finite differences
    in x and y, integrated by Gauss (r) x trapezoid (theta, exact for trig
    polynomials), Richardson-extrapolated in the FD step. W is a cubic, which
    Hermite cubics reproduce exactly, so the only differences are quadrature and
    finite-difference errors (~1e-8). Fixes the sign and form of the twisting term
    used in _plate_fe: flipping its sign changes U by O(1).
    """
    a, b, D, nu = 1.0, 0.1, 1.0, 0.3
    c = np.array([0.7, -1.3, 2.0, 0.9])  # W = c0 + c1 r + c2 r^2 + c3 r^3

    def W(r):
        return c[0] + c[1] * r + c[2] * r**2 + c[3] * r**3

    def dW(r):
        return c[1] + 2 * c[2] * r + 3 * c[3] * r**2

    nodes = graded_mesh(a, b, 10, 3.0)
    q = np.empty(2 * len(nodes))
    q[0::2] = W(nodes)
    q[1::2] = dW(nodes)

    gx, gw = np.polynomial.legendre.leggauss(80)
    r = 0.5 * (a - b) * gx + 0.5 * (a + b)
    wr = 0.5 * (a - b) * gw
    th = np.linspace(0.0, 2 * np.pi, 64, endpoint=False)
    R, T = np.meshgrid(r, th, indexing="ij")
    X, Y = R * np.cos(T), R * np.sin(T)

    def two_u_fd(n, hd):
        def w(x, y):
            return W(np.hypot(x, y)) * np.cos(n * np.arctan2(y, x))

        w0 = w(X, Y)
        wxx = (w(X + hd, Y) - 2 * w0 + w(X - hd, Y)) / hd**2
        wyy = (w(X, Y + hd) - 2 * w0 + w(X, Y - hd)) / hd**2
        wxy = (w(X + hd, Y + hd) - w(X + hd, Y - hd) - w(X - hd, Y + hd) + w(X - hd, Y - hd)) / (4 * hd**2)
        dens = (wxx + wyy) ** 2 - 2 * (1 - nu) * (wxx * wyy - wxy**2)
        return D * np.sum(wr * r * dens.mean(axis=1) * 2 * np.pi)

    for n in (0, 1, 2, 5):
        # Richardson extrapolation removes the O(hd^2) finite-difference error
        two_u = (4.0 * two_u_fd(n, 1e-4) - two_u_fd(n, 2e-4)) / 3.0
        K, M = assemble(n, nodes, D, 1.0, nu)
        assert q @ K @ q == pytest.approx(two_u, rel=1e-7), n
        # kinetic (mass) form: c_n int W^2 r dr
        assert q @ M @ q == pytest.approx(_cn(n) * np.sum(wr * W(r) ** 2 * r), rel=1e-10), n


def test_fe_converges_from_above_at_fourth_order():
    """FE frequencies lie above the exact ones; error ratio ~ 2^4 per mesh halving."""
    name = "thesis_steel"
    for md in [m for m in _exact(name) if (m.n, m.m) in ((0, 1), (2, 1), (4, 1))]:
        e20 = _fe(name, md.n, 20).freq_hz[md.m] / md.frequency_hz - 1.0
        e40 = _fe(name, md.n, 40).freq_hz[md.m] / md.frequency_hz - 1.0
        assert e20 > 0 and e40 > 0
        assert 10.0 < e20 / e40 < 22.0, (md.n, md.m, e20, e40)


# ------------------------------------------------------------------ exact vs FE


@pytest.mark.parametrize("name", sorted(DISCS))
def test_frequencies_match_fe(name):
    """Every (n, m) mode below 20 kHz against the FE model within REL_TOL_FREQ (module
    docstring), FE above exact (Rayleigh-Ritz), and lambda^2 = omega a^2 sqrt(rho h / D)."""
    modes = _exact(name)
    assert modes, "no modes found"
    worst = 0.0
    for md in modes:
        f_fe = _fe(name, md.n).freq_hz[md.m]
        rel = (f_fe - md.frequency_hz) / md.frequency_hz
        worst = max(worst, abs(rel))
        assert abs(rel) < REL_TOL_FREQ, (md.n, md.m, md.frequency_hz, f_fe)
        assert rel > -1e-9, ("FE below exact: not an upper bound", md.n, md.m, rel)
        # lambda^2 = omega a^2 sqrt(rho h / D)
        p = DISCS[name]
        lam2 = md.omega * p.outer_radius**2 * np.sqrt(p.mass_per_area / p.flexural_rigidity)
        assert lam2 == pytest.approx(md.lam**2, rel=1e-12)
    assert worst < REL_TOL_FREQ


@pytest.mark.parametrize("name", sorted(DISCS))
def test_no_missing_or_extra_modes(name):
    """Per n, the FE finds exactly as many modes below F_MAX as plate_modes, m = 0..k-1."""
    modes = _exact(name)
    n_max = max(md.n for md in modes)
    for n in range(n_max + 2):
        ms = sorted(md.m for md in modes if md.n == n)
        assert ms == list(range(len(ms))), (n, ms)
        n_fe = int(np.count_nonzero(_fe(name, n).freq_hz <= F_MAX))
        assert n_fe == len(ms), (n, n_fe, len(ms))
    assert [md.omega for md in modes] == sorted(md.omega for md in modes)


@pytest.mark.parametrize("name", sorted(DISCS))
def test_shapes_match_fe(name):
    """Mass-normalised R(r) and R'(r) equal the FE shapes up to sign at a few radii."""
    p = DISCS[name]
    a, b = p.outer_radius, p.inner_radius
    radii = b + (a - b) * np.array([0.05, 0.1, 0.25, 0.5, 0.75, 0.9, 1.0])
    grid = np.linspace(b, a, 2001)
    for md in _exact(name):
        fe = _fe(name, md.n)
        R, W = md.radial(radii), fe.radial(md.m, radii)
        s = np.sign(R @ W)
        assert s != 0
        scale = np.max(np.abs(md.radial(grid)))
        dscale = np.max(np.abs(md.radial(grid, derivative=1)))
        assert np.max(np.abs(R - s * W)) < TOL_SHAPE * scale, (md.n, md.m)
        dR, dW = md.radial(radii, derivative=1), fe.radial(md.m, radii, derivative=1)
        assert np.max(np.abs(dR - s * dW)) < TOL_SLOPE * dscale, (md.n, md.m)
        # documented sign convention: R(a) > 0 (the FE uses the same one)
        assert md.radial(a) > 0 and s > 0


# ------------------------------------------------------- normalisation, nodal circles


@pytest.mark.parametrize("name", sorted(DISCS))
def test_mass_normalisation_and_orthogonality(name):
    """rho h c_n int_b^a R_i R_j r dr = delta_ij by adaptive quadrature (scipy quad)."""
    p = DISCS[name]
    a, b = p.outer_radius, p.inner_radius
    modes = _exact(name)

    def inner(m1, m2):
        val, _ = integrate.quad(lambda r: m1.radial(r) * m2.radial(r) * r, b, a, limit=200, epsabs=1e-13, epsrel=1e-10)
        return p.mass_per_area * _cn(m1.n) * val

    for md in modes:
        assert inner(md, md) == pytest.approx(1.0, abs=1e-9), (md.n, md.m)
    for n in sorted({md.n for md in modes}):
        same = [md for md in modes if md.n == n]
        for i in range(len(same)):
            for j in range(i + 1, len(same)):
                assert abs(inner(same[i], same[j])) < 1e-8, (n, i, j)


@pytest.mark.parametrize("name", sorted(DISCS))
def test_nodal_circles(name):
    """m = number of sign changes of R(r) in (b, a).

    Samples with |R| < 1e-4 max|R| are ignored: for high n the exact mode is
    ~(r/a)^n tiny near the hub, where plate.py's R carries round-off of order
    1e-7 max|R| (see test_clamped_edge_residual_high_n) that would otherwise
    create spurious sign changes. A genuine nodal circle has large |R| on both
    sides and is unaffected by the threshold.
    """
    p = DISCS[name]
    grid = np.linspace(p.inner_radius, p.outer_radius, 4001)[1:]
    for md in _exact(name):
        R = md.radial(grid)
        R = R[np.abs(R) > 1e-4 * np.max(np.abs(R))]
        changes = int(np.count_nonzero(np.sign(R[1:]) != np.sign(R[:-1])))
        assert changes == md.m, (md.n, md.m, changes)


# ---------------------------------------------------------------- literature check

# Blevins, R. D., *Formulas for Natural Frequency and Mode Shape*, Van Nostrand
# Reinhold, 1979, Ch. 11 (plates), annular-plate frequency table, case "inner edge
# clamped, outer edge free", b/a = 0.5, nu = 0.3, lambda^2 = omega a^2 sqrt(rho h/D)
# for the fundamental (no nodal circle) of n = 0, 1, 2, 3 nodal diameters.
# NOTE: the printed table was not accessible; the numbers are as transcribed in the
# FeenoX test suite, seamplex/feenox tests/annulus-modal.fee (commit 319e7590),
# "table of squared lambda for b/a = 0.5 and nu = 0.3", BC "inner fixed". The
# table number inside Ch. 11 is therefore not verified.
# Tabulated to 3 significant figures -> accept one unit in the last digit (0.1),
# which covers both rounding and truncation of the tabulated values (the n=3 value
# 18.5 vs exact 18.56 looks truncated). The check still discriminates nu: with
# nu = 0.25 or 1/3 the n = 2, 3 values move by 0.15 - 0.36.
BLEVINS_CF_BA05_NU03 = {0: 13.0, 1: 13.3, 2: 14.7, 3: 18.5}


def test_literature_blevins_clamped_free_annulus_b_over_a_0p5():
    """Blevins' lambda^2 for the clamped-free annulus b/a = 0.5, nu = 0.3 (table above), to
    one unit in the last tabulated digit."""
    p = AnnularPlate(
        outer_radius=1.0, inner_radius=0.5, thickness=0.01, youngs_modulus=1e9, density=1000.0, poisson_ratio=0.3
    )
    f_max = float(p.omega_from_lambda(np.sqrt(20.0))) / (2 * np.pi)
    lam2 = {md.n: md.lam**2 for md in plate_modes(p, f_max) if md.m == 0}
    for n, ref in BLEVINS_CF_BA05_NU03.items():
        assert abs(lam2[n] - ref) <= 0.1, (n, lam2[n], ref)


# --------------------------------------------------------- problems found in plate.py


def test_low_cutoff_keeps_n1_fundamental():
    """Regression: the n=1 fundamental (685.8 Hz) lies below the n=0 one (879.7 Hz),
    so a cut-off between them must still return (1, 0) (found by the FE cross-check)."""
    modes = plate_modes(DISCS["thesis_steel"], 800.0)
    assert [(md.n, md.m) for md in modes] == [(1, 0)]


def test_clamped_edge_residual_high_n():
    """Clamped BC R(b) = 0 is met to round-off for all modes below 20 kHz.

    The 4x4 boundary matrix is ill-conditioned: Y_n(kb) and K_n(kb) grow like
    (kb)^-n; plate.py normalises the columns before the SVD (before that fix the
    residual reached 1.5e-3 at n = 12 and 0.11 at n = 13 of the aluminium disc).
    """
    for name in DISCS:
        p = DISCS[name]
        grid = np.linspace(p.inner_radius, p.outer_radius, 2001)
        for md in _exact(name):
            scale = np.max(np.abs(md.radial(grid)))
            assert abs(md.radial(p.inner_radius)) < 1e-5 * scale, (name, md.n, md.m)


def test_clamped_edge_residual_above_20khz():
    """Regression for the column scaling: high-n modes (to 31 kHz) meet R(b) = 0."""
    p = DISCS["ch2_aluminium"]
    grid = np.linspace(p.inner_radius, p.outer_radius, 2001)
    for md in plate_modes(p, 31e3):
        scale = np.max(np.abs(md.radial(grid)))
        assert abs(md.radial(p.inner_radius)) < 1e-6 * scale, (md.n, md.m)
