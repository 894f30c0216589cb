"""The Ch. 4 disc in full 3D hex20 against the Fourier reduction (brakesqueal.fe.disc3d), the
sparse eigen-solver backends and the block method (brakesqueal.fe.eigen).

Where the expected numbers come from: the Fourier reduction is a second implementation of the
same cross-section, exact in theta, so the 3D frequencies differ from it by the quadratic
theta interpolation only, of order ((n + 1) dtheta)^4 (quadratic elements, eigenvalue error
O(h^4); the Cartesian components of an order-n mode carry orders n - 1 and n + 1); the
constant of that order is measured on the coarse mesh and predicts the fine one; the eigenpairs of the different
solvers are the same problem's, so they agree to the solvers' tolerances; the canonical form must not depend on the
rotation an eigen-solver returns within a pair (checked with random rotations).
"""

from __future__ import annotations

import numpy as np
import pytest

from brakesqueal.errors import ParameterError
from brakesqueal.fe.disc3d import canonical_disc_modes, compare_with_fourier, solve_disc_3d
from brakesqueal.fe.eigen import EigenSolver, available_backends
from brakesqueal.fe.fourier import solve_fourier
from brakesqueal.fe.geometry import CH4_DISC, DISC_CH4, AnnularDisc, disc_section
from brakesqueal.fe.solid import SolidModes, revolve, solve_solid

COARSE = AnnularDisc(radial_elements=4, circumferential_elements=24, thickness_elements=2)
N_COARSE = 21  # eigenpairs: 6 pairs of n >= 1 and the n = 0 modes below 7.94 kHz, no pair cut


@pytest.fixture(scope="module")
def coarse():
    model = revolve(disc_section(COARSE), DISC_CH4)
    plain = solve_solid(model, N_COARSE)
    return model, plain, canonical_disc_modes(plain)


@pytest.mark.validation
def test_coarse_3d_against_fourier(coarse):
    """Second implementation (Fourier path, same section): every 3D mode has its (order, rank)
    twin and lies within 0.03 ((n + 1) dtheta)^4 of it (dtheta = 2 pi / 24; measured
    factor 0.0008-0.019 on this mesh, the largest for the first torsional mode)."""
    _, _, three = coarse
    four = solve_fourier(disc_section(COARSE), DISC_CH4, max_frequency=12000.0)
    order, _, _, diff = compare_with_fourier(three, four)
    bound = 0.03 * ((order + 1) * 2 * np.pi / 24) ** 4
    assert np.all(np.abs(diff) < bound), (diff, bound)
    assert list(three.member[:2]) == ["c", "s"] and three.order[0] == 1


@pytest.mark.validation
def test_canonical_form_independent_of_the_rotation_in_a_pair(coarse):
    """The canonical modes are a function of the eigenspaces only: rotating each pair by a
    random angle (and flipping signs) before the rule gives the same modes to 1e-9."""
    model, plain, three = coarse
    rng = np.random.default_rng(1)
    V = plain.shapes.copy()
    f = plain.frequencies_hz
    k = 0
    while k < f.size:
        if k + 1 < f.size and abs(f[k + 1] / f[k] - 1) < 1e-6:
            a = rng.uniform(0, 2 * np.pi)
            R = np.array([[np.cos(a), np.sin(a)], [-np.sin(a), np.cos(a)]])
            V[k : k + 2] = R @ V[k : k + 2]
            k += 2
        else:
            V[k] *= -1
            k += 1
    again = canonical_disc_modes(SolidModes(model, f, V))
    assert again.member == three.member
    assert np.max(np.abs(again.modes.shapes - three.modes.shapes)) < 1e-9 * np.abs(three.modes.shapes).max()


@pytest.mark.validation
@pytest.mark.parametrize("backend", available_backends())
def test_backends_and_block_method_give_the_same_modes(coarse, backend):
    """Second implementation: scipy's eigsh with its own SuperLU (the plain path) against the
    block Krylov method on each installed factorisation: frequencies to 1e-9, canonical
    shapes to 1e-6 of their largest entry."""
    model, _, three = coarse
    other = canonical_disc_modes(
        solve_solid(model, N_COARSE, 10.0, EigenSolver(backend=backend, method="block", block=8))
    )
    assert np.allclose(other.modes.frequencies_hz, three.modes.frequencies_hz, rtol=1e-9, atol=0)
    assert np.max(np.abs(other.modes.shapes - three.modes.shapes)) < 1e-6 * np.abs(three.modes.shapes).max()


@pytest.mark.validation
def test_eigen_solver_rejects_bad_options():
    """Bad input names the parameter (brakesqueal.errors.ParameterError)."""
    for kw in ({"backend": "mumps"}, {"method": "lobpcg"}, {"block": 0}, {"tol": -1.0}):
        with pytest.raises(ParameterError):
            EigenSolver(**kw)


@pytest.mark.validation
@pytest.mark.slow
@pytest.mark.skipif(
    available_backends() == ("superlu",),
    reason="needs pypardiso or scikit-sparse (SuperLU: ~100 s and ~6.7 GB for this mesh)",
)
def test_ch4_disc_full_3d_equals_fourier():
    """Sec. 4.2.1 / 4.3: the thesis' disc mesh (16 x 120 x 4 hex20, bore clamped, E 212 GPa)
    in full 3D gives the 56 eigenpairs below 20 kHz of the Fourier reduction (6 of order 0,
    25 pairs), each within 0.03 ((n + 1) dtheta)^4 of its Fourier twin (dtheta = 2 pi / 120;
    the constant of the coarse-mesh test; the measured factor: docs/thesis_comparison.md)."""
    three = solve_disc_3d(CH4_DISC, DISC_CH4, 56)
    four = solve_fourier(disc_section(CH4_DISC), DISC_CH4, max_frequency=20000.0)
    assert int(np.sum(four.multiplicity())) == 56
    order, _, _, diff = compare_with_fourier(three, four)
    assert np.all(three.modes.frequencies_hz < 20000.0)
    bound = 0.03 * ((order + 1) * 2 * np.pi / 120) ** 4
    assert np.all(np.abs(diff) < bound), (diff.max(), (np.abs(diff) / bound).max())
