"""The default scenario (thesis Fig. 5.5) end to end, against the regression values of the
stored run (tests/reference/regression.json, fig5_5_run.* and fig5_5.cea.*), its calibration
target (2648 Hz) and the thesis' observations. Runs ~2 minutes."""

import json

import numpy as np
import pytest

from brakesqueal.studies.run.runner import run_scenario

import _reference as ref


@pytest.fixture(scope="module")
def run(fig55_scenario, tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "fig5_5"
    return out, run_scenario(fig55_scenario, out, progress=False)


def _read_csv(path):
    """Column name -> values of a run's timeseries.csv (header 'name [unit]')."""
    names = [h.split(" [")[0] for h in path.read_text().split("\n", 1)[0].split(",")]
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return {n: data[:, i] for i, n in enumerate(names)}


def _zero_crossing_frequency(t, x):
    """Frequency [Hz] from the upward zero crossings of x - mean(x), each located by linear
    interpolation between its two samples: (crossings - 1) / (last - first crossing time)."""
    x = x - x.mean()
    k = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
    tc = t[k] - x[k] * (t[k + 1] - t[k]) / (x[k + 1] - x[k])
    return (tc.size - 1) / (tc[-1] - tc[0])


@pytest.mark.validation
def test_outputs_are_written(run, fig55_scenario):
    """Documented result folder (files, CSV header, summary keys, no temporary folder), and
    the files' contents against second computations: the CSV holds stop_time * sample_rate + 1
    rows at t = k / sample_rate (0.3 s at 100 kHz: 30001); the summary's squeal frequency
    (Hann-windowed FFT peak, parabolic interpolation, over the last 20 % of the samples) equals
    the frequency counted from the CSV's disc velocity over the same samples by upward zero
    crossings (a time-domain estimate) to 2e-5: the FFT estimate's bias is below ~1 % of its
    bin (1.5 Hz after x8 zero padding of 6000 samples), 6e-6 of 2647 Hz (measured 7e-8)."""
    out, summary = run
    for name in ("summary.json", "timeseries.csv", "scenario.json", "fig5_5.png"):
        assert (out / name).stat().st_size > 0
    header = (out / "timeseries.csv").read_text().splitlines()[0]
    assert header.startswith("time [s],") and "disc_normal_velocity [m/s]" in header
    stored = json.loads((out / "summary.json").read_text())
    for key in ("squeal_frequency_hz", "growth_rate_per_s", "limit_cycle_amplitude", "contact_lost", "wall_time_s"):
        assert key in stored
    assert not any(p.name.startswith(".") for p in out.parent.iterdir())  # no temporary folder left
    sim = fig55_scenario.simulation
    cols = _read_csv(out / "timeseries.csv")
    t = cols["time"]
    assert t.size == round(sim.stop_time * sim.sample_rate) + 1 == 30001
    assert np.abs(t - np.arange(t.size) / sim.sample_rate).max() <= 1e-9 * sim.stop_time
    n0 = int(0.8 * t.size)
    f_zc = _zero_crossing_frequency(t[n0:], cols["disc_normal_velocity"][n0:])
    assert stored["squeal_frequency_hz"] == pytest.approx(f_zc, rel=2e-5)


@pytest.mark.regression
def test_squeal_frequency(run):
    """The stored run's 2647.09 Hz (regression value fig5_5_run.squeal_frequency_hz, 0.1 %:
    deterministic solver, the tolerance covers solver and BLAS differences)."""
    assert run[1]["squeal_frequency_hz"] == ref.approx("fig5_5_run.squeal_frequency_hz")


@pytest.mark.calibration
def test_calibration_squeal_frequency_2648(run):
    """Thesis Sec. 5.4.1: squeal at 2648 Hz, the value the disc's Young's modulus and the
    contact radius were calibrated to reach (docs/model.md, Calibration). The stored run is 0.9 Hz
    (3.4e-4) below; 0.1 % allows the solver differences of the regression value."""
    assert run[1]["squeal_frequency_hz"] == pytest.approx(2648.0, rel=1e-3)


@pytest.mark.regression
def test_limit_cycle_amplitude(run):
    """The limit-cycle amplitude of the stored run, 0.025076 m/s (regression value
    fig5_5_run.limit_cycle_amplitude, 2 %: nonlinear limit cycle after 0.3 s of integration)."""
    s = run[1]
    assert s["limit_cycle_reached"]
    assert s["limit_cycle_amplitude"] == ref.approx("fig5_5_run.limit_cycle_amplitude")


@pytest.mark.validation
def test_limit_cycle(run):
    """A limit cycle is reached, contact is kept, and in the limit cycle (last 20 %) the pin's in-plane velocity stays
    bounded by the disc speed with no reversal (thesis Sec. 5.4.1, Fig. 5.5 a, e); the start from rest is not
    bounded (README)."""
    s = run[1]
    assert s["limit_cycle_reached"] and not s["contact_lost"]
    assert s["pin_speed_ratio_max_limit_cycle"] < 1.0 + 1e-3
    assert not s["velocity_reversal_limit_cycle"]


@pytest.mark.regression
def test_build_up_against_the_linear_model(run):
    """Fig. 5.5 c: the build-up follows the linear model's exponential approximately. The
    run's CEA eigenvalue is the regression value fig5_5.cea.* (1e-6 in frequency, 1e-4 in Re:
    they cover the 2.7e-7 / 3.4e-5 the disc rotation adds, tests/test_cea.py); the fitted rate lies within 20 % below
    it: starting from rest, the friction step drives the pin's first bending mode into the
    nonlinear range of the friction law during the first ~50 ms, which slows the build-up
    (from the sliding equilibrium the rate matches to 0.5 %, tests/test_assembly.py)."""
    s = run[1]
    lin = s["linear_model"]
    assert lin["growth_rate_per_s"] == pytest.approx(ref.value("fig5_5.cea.growth_rate_per_s"), rel=1e-4)
    assert lin["frequency_hz"] == pytest.approx(ref.value("fig5_5.cea.frequency_hz"), rel=1e-6)
    assert 0.8 * lin["growth_rate_per_s"] < s["growth_rate_per_s"] < 1.02 * lin["growth_rate_per_s"]
    assert len(lin["unstable_modes"]) == 1


@pytest.mark.validation
def test_circular_scanning_ldv_sees_a_stationary_3nd_wave(run):
    """Thesis Fig. 5.8 / 7.13: a 10 Hz circular scan during squeal shows two sidebands 60 Hz
    apart (3ND) of equal height (a stationary wave); tolerance 5 % on the height ratio (the
    disc rotation adds a small travelling part; measured 1.011 here)."""
    out, s = run
    rep = s["ldv_circular_scan"]
    assert rep["dominant_nodal_diameters"] == 3 and rep["sideband_spacing_hz"] == pytest.approx(60.0)
    assert rep["height_ratio"] == pytest.approx(1.0, abs=0.05)
    assert (out / "ldv_circular_scan.png").stat().st_size > 0


@pytest.mark.validation
def test_line_scan_ldv_recovers_the_radial_ods(run):
    """Eqs. 7.1-7.7: a 20 Hz straight-line scan along the radius through the pin, analysed
    with the polynomial / sideband transform (order 6), reproduces the model's own radial ODS
    (phasor of the disc velocity at the squeal frequency) to 1 % of its maximum (measured
    0.1 %); the (3,0) squeal ODS has no nodal circle (thesis Sec. 7.4.1, Fig. 7.14)."""
    out, s = run
    rep = s["ldv_line_scan"]
    assert rep["max_error_relative"] < 1e-2
    assert (out / "ldv_line_scan_ods.png").stat().st_size > 0
