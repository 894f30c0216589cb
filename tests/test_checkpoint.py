"""Checkpoint and resume of exponential-solver runs (assembly/checkpoint.py): an interrupted run that
is resumed gives the same states, bit for bit, as the run without interruption (the kernel is
deterministic and its whole state is saved), and a checkpoint of another model is refused."""

from dataclasses import replace

import numpy as np
import pytest

from brakesqueal.assembly import stepper as stepper_module
from brakesqueal.assembly.monolithic import SimulationOptions, simulate
from brakesqueal.errors import ParameterError

pytestmark = pytest.mark.validation

_OPTS = SimulationOptions(stop_time=0.01, sample_rate=50e3, chunks=5, progress=False)


def _interrupt_at_call(monkeypatch, k):
    """Make the k-th PinOnDiscStepper.run call raise KeyboardInterrupt (a user's Ctrl-C)."""
    original, calls = stepper_module.PinOnDiscStepper.run, []

    def run(self, *a, **kw):
        calls.append(1)
        if len(calls) == k:
            raise KeyboardInterrupt
        return original(self, *a, **kw)

    monkeypatch.setattr(stepper_module.PinOnDiscStepper, "run", run)


def test_interrupted_run_resumes_to_the_same_states(fig55_system, tmp_path, monkeypatch):
    """Exact identity: uninterrupted run = run interrupted in its third chunk + resumed."""
    s = fig55_system
    x0 = s.sliding_initial_state(1e-2)
    full = simulate(s, _OPTS, x0)
    opts = replace(_OPTS, checkpoint_dir=str(tmp_path / "ck"))
    with monkeypatch.context() as m:
        _interrupt_at_call(m, 3)
        part = simulate(s, opts, x0)
    assert part.interrupted and part.t.size < full.t.size
    assert (tmp_path / "ck" / "checkpoint.npz").exists()
    rest = simulate(s, replace(opts, resume=True), x0)
    assert not rest.interrupted
    np.testing.assert_array_equal(rest.q, full.q)
    np.testing.assert_array_equal(rest.qd, full.qd)
    assert rest.solver_stats["steps"] == full.solver_stats["steps"]
    assert not (tmp_path / "ck").exists()  # removed when the run completed


def test_checkpoint_of_another_start_is_refused(fig55_system, tmp_path, monkeypatch):
    """A checkpoint made from one start state is not continued from another."""
    s = fig55_system
    opts = replace(_OPTS, checkpoint_dir=str(tmp_path / "ck"))
    with monkeypatch.context() as m:
        _interrupt_at_call(m, 2)
        simulate(s, opts, s.sliding_initial_state(1e-2))
    with pytest.raises(ParameterError, match="resume"):
        simulate(s, replace(opts, resume=True), s.sliding_initial_state(2e-2))
