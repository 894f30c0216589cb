"""Revolution figures (brakesqueal.reports.revolution_plots) on synthetic runs: the windowed
level and peak frequency of the Fig. 5.16 layout (expected values: the RMS of a sine is its
amplitude / sqrt(2), its peak at its frequency), the layout chosen for a run without squeal,
and the Fig. 5.7 harmonics folding rule (k f0 above Nyquist folds to |k f0 - fs round(k f0 / fs)|)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from brakesqueal.reports import revolution_plots as rp
from brakesqueal.reports import revolution_stats


def _run(tmp_path, squeal: bool):
    t = np.arange(0, 3.0, 1 / 20000.0)
    v = 1e-7 * np.sin(2 * np.pi * 2500.0 * t)
    masses = [{"mass": 0.025 + 0.001 * (k % 2), "radius": 0.15, "angle_deg": 30.0 * k} for k in range(12)]
    scenario = {
        "disc": {"outer_radius": 0.15, "inner_radius": 0.0114, "mistuning": masses},
        "contact": {"radius": 0.12},
        "drive": {"speed_rpm": 4.0},
    }
    summary = {
        "scenario": "synthetic",
        "squeal_present": squeal,
        "squeal_frequency_hz": 2500.0 if squeal else None,
        "vibration_frequency_hz": 2500.0,
        "squeal_criterion": {"threshold_m_per_s": 1e-3},
    }
    header = ",".join(f"{c} [-]" for c in revolution_stats._COLUMNS)
    np.savetxt(tmp_path / "timeseries.csv", np.column_stack([t, v]), delimiter=",", header=header, comments="")
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    (tmp_path / "scenario.json").write_text(json.dumps(scenario))
    return t, v


@pytest.mark.validation
def test_window_levels_of_a_sine(tmp_path):
    """RMS = amplitude / sqrt(2) and peak frequency = 2500 Hz (10 Hz bins of 0.1 s windows)."""
    t, v = _run(tmp_path, False)
    tw, rms, fpk = rp._window_levels(t, v)
    assert tw.size == 30
    assert np.allclose(rms, 1e-7 / np.sqrt(2), rtol=1e-3)
    assert np.all(np.abs(fpk - 2500.0) <= 10.0)


@pytest.mark.validation
def test_run_without_squeal_gets_the_fig5_16_layout(tmp_path):
    """squeal_present false: fig5_16_suppressed.png instead of the frequency-tracking figures."""
    _run(tmp_path, False)
    paths = rp.write_revolution_plots(tmp_path)
    assert [p.name for p in paths] == ["fig5_16_suppressed.png", "revolution_summary.json"]
    assert paths[0].stat().st_size > 10000


@pytest.mark.validation
def test_harmonic_folding_rule():
    """f0 = 2647 Hz at 20 kHz output: 4 f0 ... 8 f0 fold (5 f0 = 13235 -> 6765 Hz); at 50 kHz none."""
    below, folded = rp._harmonic_lines(2647.0, 10000.0)
    assert [k for k, _ in below] == [1, 2, 3] and dict(folded)[5] == pytest.approx(6765.0)
    below, folded = rp._harmonic_lines(2647.0, 25000.0)
    assert len(below) == 8 and not folded
