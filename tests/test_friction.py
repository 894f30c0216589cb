"""Friction laws (thesis eqs. 1.5, 1.6, 5.5): limits, symmetry, peak, derivatives."""

import numpy as np
import pytest

from brakesqueal.components.friction import (
    ConstantFriction,
    PilipchukIbrahimFriction,
    SmoothCoulombFriction,
    StribeckFriction,
    ThesisFriction,
    make_friction_law,
)
from brakesqueal.errors import ParameterError

pytestmark = pytest.mark.validation

ODD_LAWS = [SmoothCoulombFriction(), StribeckFriction(), PilipchukIbrahimFriction(), ThesisFriction()]


def test_thesis_law_peak_matches_fig_5_4():
    """Fig. 5.3-5.4: a1 = 0.023, alpha = 100, beta = 1e-4, eta = 1000, mu_d = 0.15 give mu_s ~ 0.2.

    Expected peak location from the first term alone: V = sqrt(beta/alpha) = 1e-3 (shifted
    to larger V by the rising arctan term), so 1e-3 < V_peak < 2e-3."""
    v, mu = ThesisFriction().peak()
    assert mu == pytest.approx(0.2, abs=2e-3)
    assert 1e-3 < v < 2e-3


@pytest.mark.parametrize("law", ODD_LAWS, ids=lambda law: law.name)
def test_odd_symmetry(law):
    """Friction reverses with the sliding direction: mu(-V) = -mu(V)."""
    v = np.logspace(-6, 2, 200)
    np.testing.assert_allclose(law.mu(-v), -law.mu(v), rtol=1e-13, atol=1e-15)
    assert law.mu(np.array(0.0)) == 0.0


@pytest.mark.parametrize("law", ODD_LAWS, ids=lambda law: law.name)
def test_high_speed_limit_is_dynamic_coefficient(law):
    """Far from zero relative velocity every law tends to mu_d (eqs. 1.5, 1.6, 5.5)."""
    assert float(law.mu(np.array(1e3))) == pytest.approx(law.dynamic_coefficient, rel=1e-3)


def test_stribeck_low_speed_limit_is_static_coefficient():
    """Eq. (1.5): for smoothing << V << v_s, mu -> mu_s."""
    law = StribeckFriction(stribeck_velocity=0.1, smoothing=1e-6)
    assert float(law.mu(np.array(1e-4))) == pytest.approx(law.static_coefficient, rel=1e-3)


def test_pilipchuk_peak_exceeds_dynamic():
    """Eq. (1.6): the maximum lies between mu_d and mu_s and must be found numerically."""
    v, mu = PilipchukIbrahimFriction().peak()
    assert 0.15 < mu < 0.2 and v > 0


@pytest.mark.parametrize("law", ODD_LAWS + [ConstantFriction()], ids=lambda law: law.name)
def test_derivative_matches_finite_difference(law):
    """dmu/dV (used in the Jacobian) against central differences."""
    v = np.array([-0.5, -2e-3, 3e-4, 1.3e-3, 0.02, 1.0, 7.0])
    h = 1e-7 * np.maximum(np.abs(v), 1e-3)
    fd = (law.mu(v + h) - law.mu(v - h)) / (2 * h)
    np.testing.assert_allclose(law.dmu(v), fd, rtol=1e-5, atol=1e-6)


def test_from_static_round_trip():
    """The helper inverts the law: the peak of Fig. 5.4's law gives back a1 and beta."""
    ref = ThesisFriction()
    vp, mus = ref.peak()
    fit = ThesisFriction.from_static(mus, 0.15, vp, alpha=100.0, eta=1000.0)
    assert fit.a1 == pytest.approx(0.023, rel=1e-6)
    assert fit.beta == pytest.approx(1e-4, rel=1e-6)
    v2, mu2 = fit.peak()
    assert mu2 == pytest.approx(mus, rel=1e-9) and v2 == pytest.approx(vp, rel=1e-5)


def test_from_static_other_targets():
    """from_static inverts the law for another peak (mu_s 0.3 at 5 mm/s): the law's own
    peak() finds it."""
    law = ThesisFriction.from_static(0.3, 0.1, 5e-3)
    v, mu = law.peak()
    assert mu == pytest.approx(0.3, rel=1e-9) and v == pytest.approx(5e-3, rel=1e-5)


def test_from_static_refuses_unreachable_peak():
    """A static coefficient below what the law can reach is refused by name."""
    with pytest.raises(ParameterError, match="contact.friction.static_coefficient"):
        ThesisFriction.from_static(0.05, 0.15, 1e-3)


def test_unknown_law_and_parameter():
    """Documented interface: unknown law, unknown and negative parameters are refused by
    name."""
    with pytest.raises(ParameterError, match="contact.friction_law = 'magic'"):
        make_friction_law("magic")
    with pytest.raises(ParameterError, match="contact.friction.gamma"):
        make_friction_law("thesis", gamma=1.0)
    with pytest.raises(ParameterError, match="contact.friction.beta"):
        ThesisFriction(beta=-1.0)
