"""Drive profiles (Sec. 6.2.4: ramps, stops, reversal) and their use by the nonlinear model."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import quad

from brakesqueal.assembly.monolithic import simulate
from brakesqueal.components.drive import RPM, SpeedProfile
from brakesqueal.errors import ParameterError
from brakesqueal.scenario import parse_scenario

pytestmark = pytest.mark.validation


def test_profile_speed_acceleration_and_angle():
    """Piecewise-linear speed; the angle is its exact integral (checked with quad) and the
    acceleration its slope."""
    p = SpeedProfile((0.0, 1.0, 2.5), (4.0, 0.0, -6.0))
    for t in (0.3, 1.0, 1.7, 2.5, 3.2):
        assert p.angle(t) == pytest.approx(quad(p.speed, 0.0, t, points=[1.0, 2.5])[0], rel=1e-10, abs=1e-14)
    assert p.speed(0.5) == pytest.approx(2.0 * RPM)
    assert p.acceleration(0.5) == pytest.approx(-4.0 * RPM)
    assert p.acceleration(2.0) == pytest.approx(-4.0 * RPM)
    assert p.acceleration(3.0) == 0.0 and p.speed(3.0) == pytest.approx(-6.0 * RPM)


def test_bad_profiles():
    """Documented interface: a profile with one point, non-increasing times or three
    columns, and a zero reference speed, are refused by name."""
    with pytest.raises(ParameterError, match="drive.profile"):
        SpeedProfile((0.0,), (4.0,))
    with pytest.raises(ParameterError, match="start at 0 and increase strictly"):
        SpeedProfile((0.0, 0.5, 0.5), (4.0, 2.0, 0.0))
    with pytest.raises(ParameterError, match="drive.profile"):
        parse_scenario({"drive": {"profile": [[0.0, 4.0, 1.0], [1.0, 2.0, 0.0]]}})
    with pytest.raises(ParameterError, match="contact.min_reference_speed"):
        parse_scenario({"contact": {"min_reference_speed": 0.0}}).build_contact()


def _run(scenario, profile, stop):
    """The scipy reference: near rest the floored reference speed makes the friction law a
    damper of ~1e7 N s/m per node, where the exponential solver stops with a NumericalError (README,
    Known limits)."""
    sc = replace(
        scenario,
        drive=replace(scenario.drive, profile=profile),
        simulation=replace(scenario.simulation, stop_time=stop, chunks=10, solver="scipy"),
    )
    return simulate(sc.build_system(), sc.simulation_options(False))


@pytest.mark.slow  # scipy to rest (the exponential solver cannot pass rest): ~55 s, the default run's slowest
def test_braking_stop_to_rest(fig55_scenario):
    """4 rev/min down to rest in 10 ms, then at rest: the run stays finite, the sliding stops
    (relative velocity -> 0) and the friction stays within the law's bounds |mu| <= mu_s ~ 0.2
    (Fig. 5.4), holding the pin's deflection like static friction."""
    r = _run(fig55_scenario, ((0.0, 4.0), (0.005, 4.0), (0.015, 0.0), (0.03, 0.0)), 0.03)
    ch = r.channels
    assert ch["disc_surface_speed"][-1] == 0.0
    assert np.max(np.abs(ch["relative_velocity"][r.t > 0.025])) < 1e-3
    assert np.max(np.abs(ch["friction_coefficient"])) <= 0.2007
    assert np.mean(ch["friction_force"][r.t > 0.025]) > 0  # the pin stays deflected in the sliding direction


@pytest.mark.slow  # scipy through rest: ~35 s
def test_reversal_reverses_the_friction(fig55_scenario):
    """Reversing the disc (Sec. 6.2.4) reverses the sliding and the friction force: V ~ -1."""
    r = _run(fig55_scenario, ((0.0, 4.0), (0.004, 4.0), (0.008, -4.0), (0.014, -4.0)), 0.014)
    ch = r.channels
    late = r.t > 0.010
    assert np.mean(ch["relative_velocity"][late]) < 0
    assert np.mean(ch["friction_force"][late]) < 0
    assert np.mean(ch["friction_force"][r.t < 0.004]) > 0
