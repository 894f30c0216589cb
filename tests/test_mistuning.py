"""Mass-mistuned disc (thesis Sec. 5.4.2): frozen-angle eigenvalues of the linear model with
the masses at a series of angles relative to the pin (the masses turn with the disc at
4 rev/min, slowly against the 2.6 kHz squeal, so each angle is a quasi-static state)."""

import numpy as np
import pytest

from brakesqueal.assembly.pin_on_disc import PinOnDisc
from brakesqueal.components.disc import MistuningMass

import _reference as ref

ANGLES = np.deg2rad(np.arange(0.0, 60.1, 5.0))  # one period of the 3ND pattern relative to the pin
REVOLUTION = np.deg2rad(np.arange(0.0, 360.0, 15.0))  # one revolution, 24 frozen angles


def squeal(system, masses, angles):
    """(frequency [Hz], Re(lambda) [1/s]) of the least stable 2-3 kHz mode per angle of the
    mass pattern (mass i at pi + angle + 2 pi i / k from the pin), at mu(V = 1)."""
    mu = float(system.contact.friction.mu(np.array(1.0)))
    out = []
    for ang in angles:
        k = len(masses)
        mm = [MistuningMass(m, system.disc.outer_radius, np.pi + ang + 2 * np.pi * i / k) for i, m in enumerate(masses)]
        s = PinOnDisc(system.disc.with_masses(mm), system.pin, system.contact, system.static_load, system.drive)
        lam, _ = s.eigenvalues(mu)
        lam = lam[(lam.imag > 2 * np.pi * 2000) & (lam.imag < 2 * np.pi * 3000)]
        i = int(np.argmax(lam.real))
        out.append((lam[i].imag / (2 * np.pi), lam[i].real))
    return np.array(out)


@pytest.fixture(scope="module")
def results(fig55_system):
    return {
        "one 40 g": squeal(fig55_system, [0.040], ANGLES),
        "six 25 g": squeal(fig55_system, [0.025] * 6, ANGLES),
        "twelve 25/26 g": squeal(fig55_system, [0.025, 0.026] * 6, ANGLES),
    }


@pytest.mark.validation
def test_single_mass_makes_the_squeal_frequency_oscillate_six_times_per_revolution(fig55_system):
    """Thesis Sec. 5.4.2 / Fig. 5.11: with one 40 g mass at the rim the squeal frequency
    oscillates six times per revolution. A point mass splits the 3ND pair by the angle
    between the mass and the pin's contact, through cos^2(3 theta): period 60 deg. Frozen
    angles over one revolution at 15 deg: six maxima and six minima (circularly); the 6th
    harmonic of f(theta) is the largest, and the harmonics of a 60 deg period (6th and
    12th) carry more than 98 % of the variation's power (measured 91.7 % + 7.4 % = 99.1 %;
    the other disc orders, coupled through the pin, add the remaining 0.9 %)."""
    f, g = squeal(fig55_system, [0.040], REVOLUTION).T
    assert np.all(g > 0)  # squeal at every angle
    maxima = (f > np.roll(f, 1)) & (f > np.roll(f, -1))
    minima = (f < np.roll(f, 1)) & (f < np.roll(f, -1))
    assert maxima.sum() == 6 and minima.sum() == 6
    power = np.abs(np.fft.rfft(f - f.mean())) ** 2
    assert np.argmax(power) == 6 and power[6::6].sum() > 0.98 * power.sum()


@pytest.mark.validation
def test_single_mass_on_a_nodal_line_leaves_the_squeal_mode(results, fig55_system):
    """With the mass at 30 deg from the pin it sits on a nodal line of the 3ND cosine mode
    that squeals (cos(3 x 30 deg) = 0), so that mode keeps the tuned eigenvalue: the highest
    squeal frequency over the period, at 30 deg, equals the tuned disc's (measured
    1.4e-3 Hz below; 0.01 Hz allows for the other disc orders, coupled through the pin)."""
    f, g = results["one 40 g"].T
    tuned = squeal(fig55_system, [], [0.0])[0, 0]
    assert f[ANGLES.size // 2] == f.max()  # 30 deg
    assert f.max() == pytest.approx(tuned, abs=0.01)


@pytest.mark.regression
def test_single_mass_frequency_range(results):
    """Range of the squeal frequency over one period: 19.24 Hz (regression value
    mistuning.one_40g.frequency_range_hz; 2626.1-2645.4 Hz). The thesis (Fig. 5.11) gives
    2634-2648 Hz, a range of 14 Hz: this model's mass effect is 37 % larger. Not fitted:
    the range is set by the mass-normalised (3,0) shape of the Kirchhoff plate at the rim
    (the thesis used its FE disc) and was not a calibration target."""
    f = results["one 40 g"][:, 0]
    assert f.max() - f.min() == ref.approx("mistuning.one_40g.frequency_range_hz")


@pytest.mark.validation
def test_six_masses_widen_the_range(results):
    """Fig. 5.14-5.15: six 25 g masses make the dips deeper and the frequency range wider.
    With the pattern at 0 or 60 deg a mass sits under the pin, on a nodal line of the 3ND
    sine mode and an antinode of the cosine: the pair is split and the contact sees the
    cosine mode only, so nothing squeals there (Re(lambda) = 0 to round-off, measured
    1.4e-12 1/s against |lambda| = 1.6e4 1/s)."""
    f1 = results["one 40 g"][:, 0]
    f6, g6 = results["six 25 g"].T
    unstable = g6 > 1e-9 * 2 * np.pi * f6
    assert np.ptp(f6[unstable]) > np.ptp(f1)
    assert not unstable[0] and not unstable[-1] and unstable[1:-1].all()


@pytest.mark.validation
def test_twelve_alternating_masses_suppress_squeal(results):
    """Fig. 5.16: twelve masses alternating 25 g / 26 g split the 3ND pair for good; no mode
    between 2 and 3 kHz is unstable at any angle (measured max Re(lambda) 2.7e-12 1/s,
    round-off; the bound 1e-6 1/s is 1e-10 |lambda|)."""
    assert np.all(results["twelve 25/26 g"][:, 1] <= 1e-6)
