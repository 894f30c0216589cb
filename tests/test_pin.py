"""Pin: Timoshenko beam FE against beam theory, clamp calibration on Sec. 7.2, shapes."""

import numpy as np
import pytest

from brakesqueal.components.pin import Pin
from brakesqueal.errors import ParameterError
from brakesqueal.modal.beam import BeamSection, ClampSprings, _assemble, beam_modes, calibrate_clamp

RIGID = ClampSprings(axial=np.inf)


@pytest.mark.validation
def test_slender_cantilever_matches_euler_bernoulli():
    """Cantilever: f_k = (beta_k L)^2 / (2 pi L^2) sqrt(EI / rho A), beta_k L = 1.87510,
    4.69409, 7.85476 (e.g. Blevins, Formulas for Natural Frequency, Table 8-1). A slender
    beam (L/h = 100) has negligible shear and rotary inertia; with 200 linear elements the
    FE error is O(h^2) ~ 1e-4 for the third mode."""
    sec = BeamSection(length=1.3, width=0.013, depth=0.013, elements=200)
    m = beam_modes(sec, RIGID, 200.0)
    EI = sec.youngs_modulus * sec.second_moments[0]
    rhoA = sec.density * sec.area
    want = [(b / sec.length) ** 2 / (2 * np.pi) * np.sqrt(EI / rhoA) for b in (1.87510, 4.69409, 7.85476)]
    fy = m.frequencies_hz[np.array(m.family) == "bending_y"][:3]
    np.testing.assert_allclose(fy, want, rtol=2e-3)


@pytest.mark.validation
def test_axial_and_torsion_of_a_clamped_free_rod():
    """Clamped-free rod: f = c / (4 L), c = sqrt(E / rho) (axial) or sqrt(G J / (rho I_p)) (torsion)."""
    sec = BeamSection(elements=200)
    m = beam_modes(sec, RIGID, 20000.0)
    fam = np.array(m.family)
    c_ax = np.sqrt(sec.youngs_modulus / sec.density)
    G = sec.youngs_modulus / (2 * (1 + sec.poisson_ratio))
    c_t = np.sqrt(G * sec.torsion_constant / (sec.density * sum(sec.second_moments)))
    assert m.frequencies_hz[fam == "axial"][0] == pytest.approx(c_ax / (4 * sec.length), rel=1e-4)
    assert m.frequencies_hz[fam == "torsion"][0] == pytest.approx(c_t / (4 * sec.length), rel=1e-4)


@pytest.mark.validation
def test_shear_lowers_the_thick_pin_second_mode():
    """The 13 x 13 x 155 mm pin (L/h ~ 12): Timoshenko is below Euler-Bernoulli, by about
    3-4 % for the second bending mode (shear + rotary inertia, e.g. Han, Benaroya & Wei,
    JSV 225, 1999), and by < 1 % for the first."""
    sec = BeamSection(elements=120)
    m = beam_modes(sec, RIGID, 4000.0)
    EI = sec.youngs_modulus * sec.second_moments[0]
    f_eb = [(b / sec.length) ** 2 / (2 * np.pi) * np.sqrt(EI / (sec.density * sec.area)) for b in (1.87510, 4.69409)]
    fy = m.frequencies_hz[np.array(m.family) == "bending_y"]
    assert 0.99 < fy[0] / f_eb[0] < 1.0
    assert 0.95 < fy[1] / f_eb[1] < 0.98


@pytest.mark.validation
def test_shapes_are_mass_normalised():
    """Phi^T M Phi = I on the FE DOFs (carriage mass included)."""
    sec = BeamSection()
    clamp = ClampSprings(1e7, 1e4, 2e7, 5e3, np.inf, 0.0, 5.0)
    m = beam_modes(sec, clamp, 20000.0)
    K, M, free, _ = _assemble(sec, clamp)
    phi = m.shapes.reshape(m.n_modes, -1).T
    np.testing.assert_allclose(phi.T @ M @ phi, np.eye(m.n_modes), atol=1e-9)
    assert m.frequencies_hz[0] == 0.0  # free carriage: rigid-body axial mode


@pytest.mark.calibration
def test_clamp_calibration_on_measured_pairs():
    """Calibration targets of Sec. 7.2: the z pair 256/2050 Hz is met exactly (a unique
    point of the two springs); the y pair 390/2645 Hz lies outside what a spring-clamped
    241 GPa Timoshenko pin can reach, so 2645 Hz (the squealing mode) is met exactly with a
    rigid translation and the rotation spring alone, and the first mode misses by +8 %."""
    sec = BeamSection()
    fz = calibrate_clamp(sec, "z", 256.0, 2050.0)
    np.testing.assert_allclose(fz.frequencies_hz, (256.0, 2050.0), rtol=1e-12)
    assert fz.first_met and np.isfinite(fz.translation)
    fy = calibrate_clamp(sec, "y", 390.0, 2645.0)
    assert fy.frequencies_hz[1] == pytest.approx(2645.0, rel=1e-12)
    assert not fy.first_met and fy.translation == np.inf
    assert 0.07 < fy.misfit[0] < 0.09


@pytest.mark.validation
def test_unreachable_first_target_takes_the_nearest_end_of_the_f2_curve():
    """Where f1 cannot be met with f2 met, the calibration takes the end of the f2 = const curve
    nearest to f1: checked against a brute-force scan of that curve (k_t over 1e-3 .. 1e6 EI/L^3,
    k_r solved for f2 at each; an independent search) that no point has a smaller f1 misfit than the
    chosen one, and that the rigid end reproduces f1 of a rigidly held translation."""
    from scipy import optimize

    from brakesqueal.modal.beam import _plane_frequencies

    sec = BeamSection()
    fy = calibrate_clamp(sec, "y", 390.0, 2645.0)
    EI = sec.youngs_modulus * sec.second_moments[0]
    f1_on_curve = []
    for kt in np.geomspace(1e-3, 1e6, 12) * EI / sec.length**3:

        def g(lr, kt=kt):
            return _plane_frequencies(sec, "y", kt, np.exp(lr))[1] - 2645.0

        lo, hi = np.log(1e-6 * EI / sec.length), np.log(1e6 * EI / sec.length)
        if g(lo) < 0 < g(hi):
            kr = np.exp(optimize.brentq(g, lo, hi, xtol=1e-12))
            f1_on_curve.append(_plane_frequencies(sec, "y", kt, kr)[0])
    assert len(f1_on_curve) >= 4
    assert min(abs(f - 390.0) for f in f1_on_curve) >= abs(fy.frequencies_hz[0] - 390.0) - 1e-9
    assert fy.frequencies_hz[0] == pytest.approx(_plane_frequencies(sec, "y", np.inf, fy.rotation)[0], rel=1e-14)


@pytest.mark.validation
def test_clamp_calibration_is_independent_of_round_off():
    """The springs are bracketed roots, not an optimiser's stopping point: perturbing the
    targets by 1e-13 relative (a stand-in for round-off) moves the springs by < 1e-9 relative
    (conditioning d log k / d log f ~ 30 for the rotation spring: 3e-12 expected), where the
    former least-squares fit moved k_t by x4 under another BLAS kernel."""
    sec = BeamSection()
    for plane, (f1, f2) in (("y", (390.0, 2645.0)), ("z", (256.0, 2050.0))):
        a = calibrate_clamp(sec, plane, f1, f2)
        b = calibrate_clamp(sec, plane, f1 * (1 + 1e-13), f2 * (1 - 1e-13))
        assert b.rotation == pytest.approx(a.rotation, rel=1e-9)
        assert (a.translation == b.translation == np.inf) or b.translation == pytest.approx(a.translation, rel=1e-9)


@pytest.mark.validation
def test_pin_from_beam_has_the_thesis_mode_count():
    """13 modes below 20 kHz (the thesis' FE pin also had 13, Sec. 4.3; not a fitted number)."""
    assert Pin.from_beam().n_modes == 13


@pytest.mark.calibration
def test_pin_from_beam_calibrated_modes_and_damping():
    """The calibrated modes of the default pin: first z bending at 256 Hz (matched exactly),
    second y bending at 2645 Hz (matched exactly), each with the damping measured on it
    (Sec. 7.2: 4 % and 1 %)."""
    pin = Pin.from_beam()
    by = {lab: (w / (2 * np.pi), z) for lab, w, z in zip(pin.labels, pin.omega, pin.zeta)}
    assert by["bending_z 1"][0] == pytest.approx(256.0, rel=1e-6) and by["bending_z 1"][1] == 0.04
    assert by["bending_y 2"][0] == pytest.approx(2645.0, rel=1e-9) and by["bending_y 2"][1] == 0.01


@pytest.mark.validation
def test_corner_contact_sees_the_tip_rotation():
    """Fig. 4.22-4.24: at the corner (eta = -w/2 for leaning) the axial shape picks up
    +(w/2) psi_v of the bending mode; on the neutral axis it does not."""
    pin = Pin.from_beam()
    k = pin.labels.index("bending_y 2")
    corner = pin.point_shapes(pin.contact_points([0.0], "corner", 8.0))[0, k]
    neutral = pin.point_shapes(pin.contact_points([0.0], "neutral_axis", 8.0))[0, k]
    assert abs(neutral[0]) < 1e-9 * abs(neutral[1])
    assert abs(corner[0]) > 0.05 * abs(corner[1])
    assert corner[1] == pytest.approx(neutral[1], rel=1e-12)


@pytest.mark.validation
def test_bad_pin_inputs():
    """Documented interface: zero length, an unreachable y pair and a contact without nodes
    are refused by name."""
    with pytest.raises(ParameterError, match="pin.length"):
        BeamSection(length=0.0)
    with pytest.raises(ParameterError, match="pin.frequency_y2"):
        calibrate_clamp(BeamSection(), "y", 500.0, 2645.0)
    with pytest.raises(ParameterError, match="contact.nodes"):
        Pin.from_beam().contact_points([0.02], "corner", 8.0)


@pytest.mark.validation
def test_unreachably_low_second_target_is_refused_by_name():
    """Documented interface: an f2 below what the pin reaches with the softest clamp of the
    bracket (springs of 1e-6 EI/L^3 and 1e-6 EI/L: the beam rocks on them as a rigid body, second
    frequency 0.54 Hz) is refused naming pin.frequency_y2, not left to a solver error."""
    with pytest.raises(ParameterError, match="pin.frequency_y2"):
        calibrate_clamp(BeamSection(), "y", 0.05, 0.3)
