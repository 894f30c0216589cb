"""The harmonic-balance core (AFT residual, exact Jacobian, Newton, continuation, Floquet) on
self-excited oscillators whose limit cycles are known in closed form or published."""

import numpy as np
import pytest

from brakesqueal.analysis.continuation import ContinuationOptions, HBProblem, continue_branch
from brakesqueal.analysis.harmonic_balance import (
    HBLayout,
    Receptance,
    floquet,
    newton,
    residual_and_jacobian,
    samples_for,
)
from brakesqueal.errors import ParameterError

# all the oscillators below are written  x'' + x' + x + g(x, x') = 0: the linear part keeps a unit
# damper so that its receptance 1 / (s^2 + s + 1) is finite on the imaginary axis


def _oscillator(g, gx, gv):
    rec = Receptance.from_second_order(np.eye(1), np.eye(1), np.eye(1), np.eye(1), np.zeros(1))

    def law(y, yd, tangents=True):
        x, v = y[:, 0], yd[:, 0]
        return g(x, v)[:, None], gx(x, v)[:, None, None], gv(x, v)[:, None, None]

    def state_matrices(y, yd):
        x, v = y[:, 0], yd[:, 0]
        A = np.zeros((x.size, 2, 2))
        A[:, 0, 1] = 1.0
        A[:, 1, 0] = -1.0 - gx(x, v)
        A[:, 1, 1] = -1.0 - gv(x, v)
        return A

    return rec, law, state_matrices


def _circle(eps):
    """x'' + x = eps (1 - x^2 - x'^2) x': the unit circle x = cos t is the limit cycle for every eps."""
    return _oscillator(
        lambda x, v: -(1 + eps) * v + eps * (x**2 + v**2) * v,
        lambda x, v: 2 * eps * x * v,
        lambda x, v: -(1 + eps) + eps * (x**2 + 3 * v**2),
    )


def _start(lay, amplitude):
    Y = np.zeros((lay.harmonics + 1, 1), complex)
    Y[1, 0] = 0.5 * amplitude
    return lay.to_real(Y)


@pytest.mark.validation
def test_jacobian_matches_central_differences():
    """The analytic AFT Jacobian (dR/dx, dR/domega) against central differences of the residual
    (second implementation: the residual itself)."""
    rec, law, _ = _circle(0.3)
    lay = HBLayout(1, 5, 32)
    x = _start(lay, 0.8) + 0.01 * np.sin(np.arange(lay.size) + 1.0)
    w = 1.1
    _, J, Jw = residual_and_jacobian(x, w, lay, rec, law)
    h = 1e-7
    Jfd = np.column_stack(
        [
            (
                residual_and_jacobian(x + h * e, w, lay, rec, law, False)
                - residual_and_jacobian(x - h * e, w, lay, rec, law, False)
            )
            / (2 * h)
            for e in np.eye(lay.size)
        ]
    )
    Jwfd = (
        residual_and_jacobian(x, w + h, lay, rec, law, False) - residual_and_jacobian(x, w - h, lay, rec, law, False)
    ) / (2 * h)
    assert np.max(np.abs(J - Jfd)) < 1e-7
    assert np.max(np.abs(Jw - Jwfd)) < 1e-7


@pytest.mark.validation
@pytest.mark.parametrize("eps", [0.1, 1.0])
def test_circle_limit_cycle_and_floquet_multiplier(eps):
    """x'' + x = eps (1 - x^2 - x'^2) x' has the limit cycle x = cos t (closed form: frequency 1,
    amplitude 1, no higher harmonics) and, along it, the radial perturbation obeys
    dr'/dt = -2 eps sin^2(t) dr, so its Floquet multiplier is exp(-2 pi eps) (analytic)."""
    rec, law, A = _circle(eps)
    lay = HBLayout(1, 7, 64)
    x, w, res, _ = newton(_start(lay, 0.8), 1.05, lay, rec, law, 1.0, tol=1e-12)
    Y = lay.to_complex(x)
    assert w == pytest.approx(1.0, abs=1e-10)
    assert 2 * abs(Y[1, 0]) == pytest.approx(1.0, abs=1e-10)
    assert np.max(np.abs(Y[2:])) < 1e-10
    mult, trivial = floquet(A, Y, w, 2048)
    assert trivial < 1e-5
    assert abs(mult[0]) == pytest.approx(np.exp(-2 * np.pi * eps), rel=1e-4)


@pytest.mark.validation
def test_van_der_pol_period():
    """Van der Pol x'' - (1 - x^2) x' + x = 0: period 6.663286859 and amplitude 2.00861986 (the
    published values, e.g. Grasman, Asymptotic Methods for Relaxation Oscillations, 1987, and the
    NLvib van der Pol example); HB with 25 harmonics reproduces them."""
    rec, law, _ = _oscillator(lambda x, v: -2 * v + x**2 * v, lambda x, v: 2 * x * v, lambda x, v: -2 + x**2)
    H = 25
    lay = HBLayout(1, H, samples_for(H, 8))
    x, w, _, _ = newton(_start(lay, 2.0), 1.0, lay, rec, law, 1.0, tol=1e-12)
    y = np.fft.irfft(lay.to_complex(x)[:, 0], 4096) * 4096
    assert 2 * np.pi / w == pytest.approx(6.663286859, rel=1e-7)
    assert np.max(np.abs(y)) == pytest.approx(2.00861986, rel=1e-5)


@pytest.mark.validation
def test_continuation_from_hopf_point():
    """x'' - (p - x^2 - x'^2) x' + x = 0: a supercritical Hopf point at p = 0 and the limit cycle
    x = sqrt(p) cos t for p > 0 (closed form). The branch continued from the Hopf point along the
    critical mode meets amplitude^2 = p at every point, frequency 1."""

    def build(p):
        return _oscillator(
            lambda x, v: -(p + 1) * v + (x**2 + v**2) * v,
            lambda x, v: 2 * x * v,
            lambda x, v: -(p + 1) + x**2 + 3 * v**2,
        )[:2]

    lay = HBLayout(1, 3, 32)
    prob = HBProblem(lay, build, 1.0, 1.0, 1.0)
    u0 = prob.pack(np.zeros(lay.size), 1.0, 0.0)
    t0 = prob.pack(_start(lay, 1.0), 0.0, 0.0)
    pts = continue_branch(prob, u0, t0, (-0.1, 1.0), ContinuationOptions(step=0.05, max_step=0.1, tol=1e-12))
    assert len(pts) > 5 and pts[-1].p > 1.0
    for pt in pts:
        amp = 2 * abs(lay.to_complex(pt.x)[1, 0])
        assert amp**2 == pytest.approx(pt.p, abs=1e-9)
        assert pt.omega == pytest.approx(1.0, abs=1e-9)


@pytest.mark.validation
def test_too_few_samples_refused():
    """AFT aliasing guard: fewer than 4 samples per harmonic is refused naming the parameter
    (the documented interface)."""
    with pytest.raises(ParameterError, match="samples"):
        HBLayout(1, 16, 32)
