"""Numerical trouble in runs is detected at the step and reported.

Expected behaviour is the documented interface (brakesqueal.assembly.exponential_run / monolithic module
notes, docs/robustness.md): a run made to diverge raises RunStopped with the status, the
time, the last good state's norm and the samples up to the last good one (all finite, below
the divergence limit); `brakesqueal run` writes those samples and a summary saying so, and
nothing else. The models are made to diverge on purpose: a negative modal damping of
-2000 1/s (growth e^(2000 t)), a NaN in the drive speed, a NaN in the right-hand side.
"""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from brakesqueal.assembly import exponential_run
from brakesqueal.assembly.exponential_run import DIVERGENCE_ENERGY_J, DivergenceGuard
from brakesqueal.assembly.monolithic import simulate
from brakesqueal.errors import NumericalError, RunStopped
from brakesqueal.scenario import spec as scenario_mod
from brakesqueal.studies.run.runner import run_scenario

pytestmark = pytest.mark.validation


def _negative_damping(monkeypatch, system, c: float = 4000.0):
    """C - c I on the structure: every mode grows at c/2 per second (stepper and rhs read it)."""
    orig = system.structural_matrices

    def patched(*args, **kwargs):
        M, C, K = orig(*args, **kwargs)
        return M, C - c * np.eye(system.n), K

    monkeypatch.setattr(system, "structural_matrices", patched)


def _options(sc, **kw):
    return replace(sc.simulation_options(False), **kw)


def _check_partial(exc: RunStopped, system) -> None:
    r = exc.partial
    assert r is not None and r.t.size >= 2
    assert np.all(np.isfinite(r.q)) and np.all(np.isfinite(r.qd))
    assert all(np.all(np.isfinite(v)) for v in r.channels.values())
    assert r.t[-1] == exc.last_good_time <= exc.time
    X = np.hstack([r.q, r.qd])
    assert np.all(DivergenceGuard(system).energy(X) <= DIVERGENCE_ENERGY_J)
    assert exc.state_norm == pytest.approx(np.linalg.norm(X[-1]))


def test_exponential_run_with_negative_damping_stops_at_the_runaway(fig55_scenario, fig55_system, monkeypatch):
    """Growth at 2000 1/s from the static equilibrium passes 1 kJ within a few ms: the run stops at the
    first sample above the limit; everything before is returned, nothing after."""
    _negative_damping(monkeypatch, fig55_system)
    with pytest.raises(RunStopped, match="run diverged at t = .*vibration energy") as exc:
        simulate(fig55_system, _options(fig55_scenario, stop_time=0.02))
    e = exc.value
    assert e.status == "diverged" and 1e-3 < e.time < 0.02
    assert e.time - e.last_good_time == pytest.approx(1e-5)  # the next sample (100 kHz) is the bad one
    _check_partial(e, fig55_system)


@pytest.mark.filterwarnings("ignore:overflow:RuntimeWarning")  # channels of the 1e79 states (limit disabled)
def test_exponential_kernel_non_finite_state_keeps_every_good_sample(fig55_scenario, fig55_system, monkeypatch):
    """Without the energy limit the state runs away (norm ~1e72) until the kernel's step fails (its
    contact equations lose their solution, or the state overflows); the kernel keeps its last good
    step, the failing chunk is replayed sample by sample: the samples returned equal those of an
    uninterrupted run to the last good sample."""
    _negative_damping(monkeypatch, fig55_system, c=8e5)
    monkeypatch.setattr(exponential_run, "DIVERGENCE_ENERGY_J", np.inf)
    opts = _options(fig55_scenario, stop_time=0.004, chunks=4)
    with pytest.raises(RunStopped, match="exponential solver: ") as exc:
        simulate(fig55_system, opts)
    e = exc.value
    # the failing internal step starts at e.time, at or after the last good sample
    assert e.status in ("diverged", "failed") and e.last_good_time - 1e-12 <= e.time < e.last_good_time + 1e-5
    r = e.partial
    assert np.all(np.isfinite(r.q)) and r.t.size >= 2
    short = simulate(fig55_system, replace(opts, stop_time=float(r.t[-1]), chunks=1))
    np.testing.assert_array_equal(short.q, r.q)


def test_exponential_run_with_nan_in_the_drive_speed_fails_at_that_sample(fig55_scenario, fig55_system, monkeypatch):
    """A NaN input is refused at its sample (status 'failed'), the samples before it returned."""

    class NanAfter2ms:
        def __init__(self, inner):
            self.inner = inner

        def __getattr__(self, name):
            return getattr(self.inner, name)

        def speed(self, t):
            return np.nan if t >= 0.002 else self.inner.speed(t)

    monkeypatch.setattr(fig55_system, "drive", NanAfter2ms(fig55_system.drive))
    with pytest.raises(RunStopped, match="not finite at t = 0.002") as exc:
        simulate(fig55_system, _options(fig55_scenario, stop_time=0.004))
    e = exc.value
    assert e.status == "failed" and e.time == pytest.approx(0.002) and e.last_good_time == pytest.approx(0.00199)
    assert np.all(np.isfinite(e.partial.q))


def test_scipy_run_with_nan_in_the_right_hand_side(fig55_scenario, fig55_system, monkeypatch):
    """The scipy path: a NaN from the right-hand side after 1 ms stops the run there."""
    rhs = fig55_system.rhs
    monkeypatch.setattr(fig55_system, "rhs", lambda t, x: rhs(t, x) * (np.nan if t > 0.001 else 1.0))
    with pytest.raises(RunStopped, match="diverged") as exc:
        simulate(fig55_system, _options(fig55_scenario, stop_time=0.002, solver="scipy", chunks=2))
    e = exc.value
    assert e.status == "diverged" and 0.001 <= e.time < 0.00101 and e.last_good_time <= 0.001
    assert np.all(np.isfinite(e.partial.q))


def test_run_command_writes_the_good_part_and_says_diverged(tmp_path, fig55_scenario, fig55_system, monkeypatch):
    """`run` of a diverging model: NumericalError naming time and folder; the folder holds exactly
    timeseries.csv (the good samples), scenario.json and summary.json with the status; no
    temporary folder is left."""
    _negative_damping(monkeypatch, fig55_system)
    monkeypatch.setattr(scenario_mod.Scenario, "build_system", lambda self: fig55_system)
    sc = replace(fig55_scenario, simulation=replace(fig55_scenario.simulation, stop_time=0.02))
    out = tmp_path / "run"
    with pytest.raises(
        NumericalError, match=r"run diverged at t = .*written to .*run \(summary.json status 'diverged'\)"
    ):
        run_scenario(sc, out, progress=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    assert sorted(p.name for p in out.iterdir()) == ["scenario.json", "summary.json", "timeseries.csv"]
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "diverged" and s["failure_time_s"] > s["last_good_time_s"] == s["simulated_time_s"]
    assert np.isfinite(s["state_norm"]) and "vibration energy" in s["failure_reason"]
    assert s["modal_inputs"]["disc"]["modes_used"] == fig55_system.nd
    data = np.loadtxt(out / "timeseries.csv", delimiter=",", skiprows=1)
    assert data.shape[0] == s["samples"] and np.all(np.isfinite(data))
    assert data[-1, 0] == pytest.approx(s["last_good_time_s"])


def test_brake_unit_refuses_a_runaway_step(fig55_system, monkeypatch):
    """The vehicle-level brake (assembly/brake.py, the PinOnDiscBrake FMU's numbers): a step whose
    samples run away raises NumericalError naming the vibration energy, the time of the first bad
    sample and the last good state's norm, instead of returning its outputs."""
    from brakesqueal.assembly.brake import BrakeOptions, BrakeUnit

    _negative_damping(monkeypatch, fig55_system, c=4e4)
    unit = BrakeUnit(fig55_system, BrakeOptions(), speed=fig55_system.drive.speed(0.0))
    with pytest.raises(NumericalError, match=r"brake: vibration energy .* at t = .* s \(norm of the last good state"):
        for _ in range(20):
            unit.step(1e-3, fig55_system.drive.speed(0.0))


@pytest.mark.slow  # builds the FMUs when stale (~70 s CPU) and co-simulates (~20 s CPU)
def test_cosim_with_nan_interface_forces_stops_and_writes_the_good_part(tmp_path, fig55_scenario, monkeypatch):
    """The co-simulation master: NaN interface forces from the 26th communication step on (10 us,
    Jacobi) stop the run at t = 0.26 ms; CosimResult holds the 26 good samples (0 .. 0.25 ms), the
    failure time and the state norm; `cosim` writes them with status 'diverged'."""
    from brakesqueal.cosim import master
    from brakesqueal.cosim.master import CosimOptions, cosimulate
    from brakesqueal.studies.run.cosim_runner import run_cosim

    orig, calls = master._couple, {"n": 0}

    def poisoned(*args):
        f1, z, channels, rep = orig(*args)
        calls["n"] += 1
        return (f1 * np.nan if calls["n"] > 25 else f1), z, channels, rep

    monkeypatch.setattr(master, "_couple", poisoned)
    opts = CosimOptions(method="jacobi", step=1e-5, stop_time=5e-4, progress=False, with_ldv=False)
    r = cosimulate(fig55_scenario, opts)
    assert "co-simulation diverged" in r.diverged and r.failure_time == pytest.approx(2.6e-4)
    assert r.t.size == 26 and r.t[-1] == pytest.approx(2.5e-4) and np.all(np.isfinite(r.q))
    assert all(np.all(np.isfinite(v)) for v in r.channels.values())
    assert r.state_norm == pytest.approx(np.linalg.norm(np.concatenate([r.q[-1], r.qd[-1]])))
    calls["n"] = 0
    out = tmp_path / "cosim"
    with pytest.raises(NumericalError, match="summary.json status 'diverged'"):
        run_cosim(fig55_scenario, out, opts, compare=False)
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "diverged" and s["failure_time_s"] == pytest.approx(2.6e-4) and s["samples"] == 26
