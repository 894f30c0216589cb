"""Run-summary quantities (squeal criterion, cycles per revolution, pin-tip checks) against signals built in closed
form."""

from types import SimpleNamespace

import numpy as np
import pytest

from brakesqueal.components.drive import ConstantSpeed
from brakesqueal.studies.run.summary import _cycles_per_revolution

pytestmark = pytest.mark.validation


def _fm_signal(cycles: float, swing_hz: float, rpm: float = 40.0, f0: float = 2640.0, fs: float = 20e3):
    """Disc velocity whose frequency f0 + swing cos(cycles * Omega t) oscillates ``cycles``
    times per revolution (the one-mass case of Sec. 5.4.2 has six); phase integrated exactly."""
    om = rpm * 2 * np.pi / 60
    t = np.arange(0.0, 2.2 * 2 * np.pi / om, 1 / fs)
    phase = 2 * np.pi * (f0 * t + swing_hz * np.sin(cycles * om * t) / (cycles * om))
    return {"time": t, "disc_normal_velocity": 0.02 * np.sin(phase)}, SimpleNamespace(drive=ConstantSpeed(rpm))


def test_frequency_cycles_per_revolution_of_a_modulated_signal():
    """Six and four cycles per revolution are counted as such (to 0.1, the frequency
    resolution of the zero-padded track over two revolutions)."""
    for cycles in (6.0, 4.0):
        ch, system = _fm_signal(cycles, 7.0)
        assert _cycles_per_revolution(ch, 2640.0, system) == pytest.approx(cycles, abs=0.1)


def test_no_cycles_for_a_constant_frequency():
    """A swing below 1e-4 of the frequency (the tuned disc) gives None, not a noise peak."""
    ch, system = _fm_signal(6.0, 0.01)
    assert _cycles_per_revolution(ch, 2640.0, system) is None
