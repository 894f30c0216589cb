"""The master's drive clock (brakesqueal.cosim.stepping.DriveClock): the drive stepped on a ~1 ms
period, its periods ending at the steps around each breakpoint of the speed profile, and
interpolated in between.

Expected values: the analytic piecewise-linear speed profile and its exact integral
(brakesqueal.components.drive.SpeedProfile), sampled by a stand-in of the drive FMU.
"""

from __future__ import annotations

import numpy as np
import pytest

from brakesqueal.components.drive import SpeedProfile
from brakesqueal.cosim.stepping import DRIVE_PERIOD, DriveClock


class _Drive:
    """Stand-in of the drive FMU: its outputs are the profile's at the time it was stepped to."""

    def __init__(self, profile: SpeedProfile):
        self.profile, self.t, self.steps = profile, 0.0, 0

    def step(self, t: float, h: float) -> None:
        assert t == pytest.approx(self.t, abs=1e-15)
        self.t, self.steps = t + h, self.steps + 1

    def get(self) -> np.ndarray:
        p, t = self.profile, self.t
        return np.array([p.speed(t), p.acceleration(t), p.angle(t), 98.0])


@pytest.mark.validation
def test_drive_clock_exact_between_breakpoints():
    """A ramp-hold-ramp profile with breakpoints off the step grid, H = 25 us over 0.03 s: the
    interpolated speed and angle equal the analytic profile (to 1e-12 relative) at every
    communication step that does not hold a breakpoint; the drive is stepped about once per
    DRIVE_PERIOD (plus the periods ended at the breakpoints)."""
    profile = SpeedProfile(times=(0.0, 0.0101237, 0.02003, 0.04), speeds_rpm=(4.0, 40.0, 40.0, -10.0))
    h, n = 25e-6, 1200
    drive = _Drive(profile)
    clock = DriveClock(drive, drive, h, n, profile.times)
    holds = {int(np.floor(t / h)) for t in profile.times[1:3]}
    worst = 0.0
    for k in range(n):
        clock.advance(k)
        if k in holds:
            continue
        for tau in (0.0, 0.4 * h):
            t = k * h + tau
            speed, _, angle, load = clock.at(t)
            worst = max(
                worst,
                abs(speed - profile.speed(t)) / abs(profile.speed(t)),
                abs(angle - profile.angle(t)) / abs(profile.angle(t) or 1.0),
            )
            assert load == 98.0
    assert worst <= 1e-12, worst
    expected = int(np.ceil(n * h / DRIVE_PERIOD)) + 2 * 2  # two breakpoints, each ending two periods
    assert drive.steps <= expected, (drive.steps, expected)
