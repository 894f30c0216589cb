"""Full 3D hex20 path (scikit-fem) against the Fourier path; the 3D pin (Sec. 4.2.2); UFF
export of the Ch. 4 disc and pin into the components and the linear pin-on-disc model."""

from pathlib import Path

import numpy as np
import pytest

from brakesqueal.analysis.cea import cea_report
from brakesqueal.components.disc import Disc
from brakesqueal.errors import ParameterError
from brakesqueal.fe.eigen import EigenSolver
from brakesqueal.fe.export import disc_modal_data, fe_system, pin_modal_data
from brakesqueal.fe.fourier import solve_fourier
from brakesqueal.fe.geometry import CH4_DISC, DISC_CH4, STEEL_CH3, AnnularDisc, disc_section
from brakesqueal.fe.solid import PinModel, SolidModes, fourier_orders, pin_model, revolve, solve_solid
from brakesqueal.modal.uff import read_uff, write_uff
from brakesqueal.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def _both(n_circ):
    d = AnnularDisc(radial_elements=4, circumferential_elements=n_circ, thickness_elements=2)
    three = solve_solid(revolve(disc_section(d), STEEL_CH3), 20)
    four = solve_fourier(disc_section(d), STEEL_CH3, n_modes=14)
    f4 = np.repeat(four.frequencies_hz, four.multiplicity())[:20]
    n4 = np.repeat(four.order, four.multiplicity())[:20]
    return three, f4, n4


@pytest.mark.validation
def test_full_3d_agrees_with_fourier_path_and_converges():
    # second implementation: the full hex20 model differs from the Fourier path only by the
    # quadratic interpolation in theta, so the gap must shrink ~h^4 (>= 8x per halving)
    three24, f4, n4 = _both(24)
    assert list(fourier_orders(three24)) == list(n4)
    gap24 = np.abs(three24.frequencies_hz / f4 - 1)
    three48, f4b, _ = _both(48)
    gap48 = np.abs(three48.frequencies_hz / f4b - 1)
    assert gap24.max() < 0.02 and gap48.max() < gap24.max() / 8, (gap24.max(), gap48.max())
    # mass normalisation of the 3D shapes (eq. 4.2: Phi^T M Phi = I)
    S, M = three24.shapes, three24.model.M
    assert np.allclose(S @ (M @ S.T), np.eye(20), atol=1e-8)


@pytest.mark.validation
def test_assembly_equals_scikit_fem_vector_forms():
    """Second implementation: K and M of fe.solid (scalar basis, element matrices by einsum)
    equal scikit-fem's own linear_elasticity and vector mass forms on the same basis and
    quadrature to rounding (measured 4.4e-16 / 3.6e-16 of the largest entry), for the pin
    and a revolved disc."""
    from skfem import BilinearForm, asm
    from skfem.helpers import dot
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    pin_m = PinModel(length_elements=6, width_elements=2, depth_elements=2)
    disc = AnnularDisc(radial_elements=2, circumferential_elements=6, thickness_elements=1)
    for model, mat in ((pin_model(pin_m), pin_m.material), (revolve(disc_section(disc), STEEL_CH3), STEEL_CH3)):
        lam, mu = lame_parameters(mat.youngs_modulus, mat.poisson_ratio)

        @BilinearForm
        def mass(u, v, w, mat=mat):
            return mat.density * dot(u, v)

        basis = model.vector_basis()
        K, M = asm(linear_elasticity(lam, mu), basis), asm(mass, basis)
        assert abs(model.K - K).max() <= 1e-14 * abs(K).max()
        assert abs(model.M - M).max() <= 1e-14 * abs(M).max()


@pytest.fixture(scope="module")
def pin():
    pm = PinModel(chuck_length=0.03)
    modes = solve_solid(pin_model(pm), 16)
    keep = modes.frequencies_hz < 20000.0
    return pm, SolidModes(modes.model, modes.frequencies_hz[keep], modes.shapes[keep])


@pytest.mark.validation
def test_pin_modes(pin):
    # thesis Sec. 4.3: 13 pin modes in 0-20 kHz; free axially (+ torsion free at the four
    # centre-line contacts) -> two rigid-body modes; square section -> bending pairs
    _, modes = pin
    f = modes.frequencies_hz
    assert f.size == 13
    assert np.all(f[:2] < 1.0)
    assert abs(f[2] / f[3] - 1) < 1e-6 and abs(f[4] / f[5] - 1) < 1e-6
    # Euler-Bernoulli cantilever of 155 mm, E 241 GPa (rigid clamp, upper bound of the first pair)
    euler = 1.8751**2 / (2 * np.pi) * np.sqrt(241e9 * 0.013**2 / 12 / 7843) / 0.155**2
    assert 0.8 * euler < f[2] < euler


@pytest.mark.calibration
def test_pin_second_bending_reaches_the_measured_frequency(pin):
    # calibration: E = 241 GPa is the thesis' pin material updated to the measured second
    # bending 2645 Hz (Sec. 7.2); this solid pin (chuck length on the plateau, PinModel
    # docstring) gives 2629 Hz, 0.6 % below: within 1 %
    _, modes = pin
    assert abs(modes.frequencies_hz[4] / 2645.0 - 1) < 0.01


@pytest.mark.validation
def test_bad_pin_input():
    """Documented interface: bad element counts and chuck length are refused."""
    with pytest.raises(ParameterError):
        PinModel(width_elements=5)
    with pytest.raises(ParameterError):
        PinModel(chuck_length=0.0)


@pytest.mark.validation
def test_ch4_disc_and_pin_through_uff_into_the_linear_model(pin, tmp_path):
    # thesis Sec. 4.3: 56 disc modes below 20 kHz; eq. (4.18) on FE data has the lock-in
    # instability near the (3,0) disc mode (squeal ~2.65 kHz, Ch. 4-5)
    modes = solve_fourier(disc_section(CH4_DISC), DISC_CH4, max_frequency=20000.0)
    dd = disc_modal_data(modes)
    assert dd.n_modes == 56
    write_uff(tmp_path / "disc.uff", dd)
    pm, pmodes = pin
    write_uff(tmp_path / "pin.uff", pin_modal_data(pmodes, pm))
    back = read_uff(tmp_path / "disc.uff")
    disc = Disc.from_modal_data(back, CH4_DISC.thickness)
    # the component reproduces the FE surface shape of the (3,0)c mode at the contact radius
    k = int(np.flatnonzero((modes.order == 3) & (modes.rank == 0))[0])
    sec = modes.section
    top = sec.line("z", CH4_DISC.thickness)
    r = sec.nodes[top, 0]
    j = int(np.argmin(np.abs(r - 0.12)))
    col = [i for i, lab in enumerate(disc.labels) if lab == "(3,0)c"][0]
    assert np.isclose(
        disc.normal_shapes(np.array([r[j]]), np.array([0.0]))[0, col], modes.shapes[k][top[j], 2], rtol=1e-4
    )
    sc = load_scenario(ROOT / "scenarios" / "fig5_5_tuned.toml")
    system = fe_system(sc, str(tmp_path / "disc.uff"), str(tmp_path / "pin.uff"))
    rep = cea_report(system, 0.15)
    squeal = [u for u in rep["unstable_modes"] if 2500 < u["frequency_hz"] < 2750]
    assert squeal and squeal[0]["real_part_per_s"] > 1.0


@pytest.mark.regression
@pytest.mark.parametrize("method", ["plain", "arpack"])
def test_eigen_solutions_repeat_to_the_bit(method):
    """Expected: the modes of a coarse pin's second solve bit-identical to the first (the package's rule:
    no result depends on a random start). scipy's eigsh draws a new random start vector on every
    call when none is given, which moved the higher eigenvalues by ~1e-9 relative and the vectors
    by more from run to run (and with them the disc brake's pad modes and contact rows); every
    Lanczos run now starts from :func:`brakesqueal.fe.eigen.start_vector`."""
    coarse = pin_model(PinModel(chuck_length=0.03, length_elements=12, width_elements=2, depth_elements=2))
    solver = None if method == "plain" else EigenSolver(method="arpack")
    a, b = (solve_solid(coarse, 12, solver=solver) for _ in range(2))
    assert np.array_equal(a.frequencies_hz, b.frequencies_hz)
    assert np.array_equal(a.shapes, b.shapes)
