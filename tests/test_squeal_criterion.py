"""The one "squeal present" criterion (``brakesqueal.assembly.brake.squeal_present``):
the brake FMU's squeal flag and the run summary (``summary.json``: ``squeal_present``, the
squeal frequency and limit-cycle amplitude null without squeal, the vibration's own
frequency and envelope labelled as such).

Sources of the expected values: the criterion's definition (RMS level of each quarter of the
analysis window >= 1e-3 m/s = 120 dB re 1e-9 m/s, last quarter at most 6 dB below the
first) applied to signals of known level and decay; the level arithmetic 20 log10(v / 1e-9);
short runs of the Fig. 5.5 brake: from rest it squeals within 40 ms (measured 129-132 dB in
the last 8 ms, growing), from the steady sliding equilibrium it does not (no disturbance:
round-off level); the twelve-mass revolution (Fig. 5.16), in which the thesis finds squeal
suppressed (stored run: residual 1e-8..1e-7 m/s, reported before as squeal at 6671 Hz).
"""

import json
import time
from dataclasses import replace

import numpy as np
import pytest

from brakesqueal.assembly.brake import SQUEAL_THRESHOLD, level_db, squeal_levels_db, squeal_present
from brakesqueal.assembly.monolithic import simulate

T = np.arange(4000) * 1e-5  # 40 ms at 100 kHz, the FMU's window
TONE = np.sin(2 * np.pi * 2647.0 * T)


@pytest.mark.validation
@pytest.mark.parametrize(
    "signal, present",
    [
        (0.01 * TONE, True),  # limit cycle at 137 dB RMS
        (2.0 * SQUEAL_THRESHOLD * TONE, True),  # sqrt(2) x the threshold RMS: 123 dB
        (1.2 * SQUEAL_THRESHOLD * TONE, False),  # RMS 0.85e-3 m/s: 118.6 dB < 120 dB
        (1e-7 * TONE, False),  # the twelve-mass residual level
        (0.01 * np.exp(-40.0 * T) * TONE, False),  # free decay: -10.4 dB from the first quarter to the last
        (0.01 * np.exp(-20.0 * T) * TONE, True),  # slow fall, -5.2 dB: still a (shrinking) squeal
        (0.01 * np.exp(100.0 * (T - T[-1])) * TONE, False),  # growing, but the first quarter still below
        (0.01 * np.exp(10.0 * (T - T[-1])) * TONE, True),  # growing, every quarter above
        (np.where(T > 0.03, 0.01, 0.0) * TONE, False),  # a burst in the last quarter only
    ],
)
def test_criterion_on_signals_of_known_level(signal, present):
    """Levels by definition: RMS of a tone of amplitude A is A / sqrt(2); an exponential
    exp(-s t) falls by 20 log10(e) s dt = 8.686 s dt dB between quarters dt = 30 ms apart."""
    assert squeal_present(signal) is present


@pytest.mark.validation
def test_levels_and_threshold():
    """120 dB re 1e-9 m/s is 1e-3 m/s (20 log10(1e6)); the quarters of a tone of amplitude
    sqrt(2) mm/s are each at 120 dB (to 0.01 dB: 26.47 cycles per quarter)."""
    assert level_db(SQUEAL_THRESHOLD) == pytest.approx(120.0, abs=1e-12)
    assert squeal_levels_db(np.sqrt(2) * 1e-3 * TONE) == pytest.approx([120.0] * 4, abs=0.01)
    assert squeal_present(np.zeros(3)) is False


def _short_run(scenario, system, x0, tmp_path, monkeypatch):
    """40 ms, analysed and written by the runner (summary.json); its plots left out (they
    cost seconds and are not what is tested)."""
    from brakesqueal.studies.run import runner

    for name in ("plot_fig5_5", "plot_spectrogram", "plot_ldv_spectrum", "plot_line_scan_ods"):
        monkeypatch.setattr(runner, name, lambda *args, **kwargs: None)
    result = simulate(system, replace(scenario.simulation_options(False), stop_time=0.04), x0)
    out = tmp_path / "run"
    runner.write_results(scenario, system, result, out, {"solver": "exponential"}, time.perf_counter())
    return json.loads((out / "summary.json").read_text())


@pytest.mark.validation
def test_summary_without_squeal(fig55_scenario, fig55_system, tmp_path, monkeypatch):
    """40 ms of the Fig. 5.5 brake from the steady sliding equilibrium: nothing disturbs it,
    so the level stays at round-off, far below 120 dB: squeal_present false, squeal
    frequency, its range and the limit-cycle amplitude null; the vibration's dominant
    frequency and envelope are reported under their own names."""
    s = _short_run(fig55_scenario, fig55_system, fig55_system.sliding_initial_state(), tmp_path, monkeypatch)
    assert s["squeal_present"] is False
    assert max(s["squeal_criterion"]["part_levels_db"]) < 120.0
    assert s["squeal_criterion"]["threshold_db"] == 120.0
    for key in (
        "squeal_frequency_hz",
        "squeal_frequency_range_hz",
        "squeal_frequency_min_hz",
        "squeal_frequency_max_hz",
        "limit_cycle_amplitude",
        "frequency_cycles_per_revolution",
    ):
        assert s[key] is None, key
    assert s["limit_cycle_reached"] is False
    assert "vibration_frequency_hz" in s and "vibration_envelope_median_m_per_s" in s


@pytest.mark.validation
def test_summary_with_squeal_from_rest(fig55_scenario, fig55_system, tmp_path, monkeypatch):
    """40 ms of the Fig. 5.5 brake from rest: over the runner's window (the last 20 % of the
    samples) the squeal has grown past 120 dB in every quarter (measured 129-132 dB), so the
    summary reports it: squeal_present true, the amplitude = the vibration envelope, and the
    frequency that of the growing mode: the unstable eigenvalue of the linear model (CEA of
    eq. 4.18 at mu(V = 1), the summary's linear_model; a second computation, not from the
    time series) to 0.2 % (the build-up leaves the linear range: the friction law and the
    contact shift the frequency of the grown vibration; measured 7e-5 below). The default scenario's
    0.3 s run (tests/test_default_scenario.py) checks the values themselves."""
    s = _short_run(fig55_scenario, fig55_system, None, tmp_path, monkeypatch)
    levels = s["squeal_criterion"]["part_levels_db"]
    assert s["squeal_present"] is True
    assert min(levels) > 125.0 and levels[-1] > levels[0]  # growing
    assert s["squeal_frequency_hz"] == pytest.approx(s["linear_model"]["frequency_hz"], rel=2e-3)
    assert s["squeal_frequency_hz"] == s["vibration_frequency_hz"]
    assert s["limit_cycle_amplitude"] == s["vibration_envelope_median_m_per_s"] > SQUEAL_THRESHOLD


@pytest.mark.validation
@pytest.mark.slow
def test_twelve_mass_disc_does_not_squeal(tmp_path):
    """Fig. 5.16 (twelve alternating 25 / 26 g masses, 4 rev/min): squeal suppressed. Over
    0.2 s from rest the start-up transient is dying away (measured 105 -> 103 dB over the
    last 40 ms; the stored 15 s revolution ends at 1e-8..1e-7 m/s, 20-40 dB); the summary
    says squeal_present false with null squeal frequency and amplitude (the revolution's
    summary used to report 6671 Hz and 2.5e-8 m/s)."""
    from pathlib import Path

    from brakesqueal.scenario import load_scenario
    from brakesqueal.studies.run.runner import run_scenario

    sc = load_scenario(Path(__file__).resolve().parents[1] / "scenarios" / "fig5_16_revolution_twelve_25_26g.toml")
    sc = replace(sc, simulation=replace(sc.simulation, stop_time=0.2, checkpoint=False))
    s = run_scenario(sc, tmp_path / "twelve", progress=False)
    print("part levels", s["squeal_criterion"]["part_levels_db"])
    assert s["squeal_present"] is False
    assert s["squeal_frequency_hz"] is None and s["limit_cycle_amplitude"] is None
    levels = s["squeal_criterion"]["part_levels_db"]
    assert max(levels) < 110.0 and levels[-1] < levels[0]  # well below 120 dB and falling
