"""The generic disc brake's nonlinear build-up against its complex eigenvalue analysis.

Validation: the squeal of the nonlinear model (eq. 5.3 with the pads' modes and unilateral area
contact, stepped by the compiled kernel) starts, while its amplitude is small, as the CEA's most
unstable mode: the spectral peak of the disc's out-of-plane velocity at the first pad's centre
node over 5-15 ms from the sliding clamp against Im(lambda) / 2 pi of the least stable eigenvalue
of the linearised model at the drive speed (a different code path: the eigenvalues of the linear
matrices, no time stepping). Later the amplitude reaches the static compression, about half of the
friction-face nodes lift at any instant and the spectrum becomes lines at multiples of a
subharmonic (docs/disc_brake_nonlinear.md), which the CEA does not predict.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from brakesqueal.assembly.stepper import PinOnDiscStepper
from brakesqueal.scenario.disc_brake import load_disc_brake_scenario

BRAKE = Path(__file__).resolve().parents[1] / "scenarios" / "disc_brake_generic.toml"
SAMPLE = 1e-5  # [s] the stepping interval of the record (100 kHz, 5 samples a period at 20 kHz)


def _peak_frequency(x: np.ndarray, dt: float) -> float:
    """Frequency [Hz] of the largest peak of the Hann-windowed spectrum of ``x`` (zero-padded to
    2^16 points: 1.5 Hz bins at 100 kHz, well below the tolerance)."""
    x = np.asarray(x, float) - np.mean(x)
    spectrum = np.abs(np.fft.rfft(x * np.hanning(x.size), 2**16))
    return float(np.fft.rfftfreq(2**16, dt)[np.argmax(spectrum)])


@pytest.mark.validation
def test_build_up_frequency_is_the_cea_mode():
    """Expected: the least stable CEA eigenvalue of the same model at the drive speed (9830 Hz,
    +455 1/s at mu 0.4, 1 MPa; docs/disc_brake.md). Tolerance 0.3 %: the 10 ms window's peak is
    biased by the growth (the envelope rises by e^4.5 over it) and by the next unstable mode
    1 kHz away by well under that; the run gives 9828 Hz (-0.02 %)."""
    sc = load_disc_brake_scenario(BRAKE)
    system = sc.build()
    speed = system.drive.speed(0.0)
    lam, _ = system.eigenvalues(system.static_mu, speed=speed)
    lead = lam[np.argmax(np.where(lam.imag > 0, lam.real, -np.inf))]
    assert lead.real > 0, "the generic brake's static state is unstable (the squeal case)"
    stepper = PinOnDiscStepper(system)
    stepper.set_state(system.sliding_initial_state(1e-3))
    row = system.phi_dn[system.centre]
    v = np.empty(1500)
    for k in range(v.size):
        stepper.advance(SAMPLE)
        v[k] = row @ stepper.x[system.n : system.n + system.nd]
    assert np.all(np.isfinite(v))
    window = v[500:]  # 5-15 ms: past the start transient, amplitude still far below the static compression
    f_cea = lead.imag / (2 * np.pi)
    assert _peak_frequency(window, SAMPLE) == pytest.approx(f_cea, rel=3e-3)
    # the amplitude grows over the window (the mode is unstable): the RMS of the second half above the first
    assert np.std(window[500:]) > 2.0 * np.std(window[:500])
