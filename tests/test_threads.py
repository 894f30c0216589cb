"""brakesqueal._threads.blas_threads: the BLAS pools are limited inside the
block or the decorated call and restored after; BRAKESQUEAL_BLAS_THREADS overrides; the
entry points of many small dense problems run under it. Validation against the module's
documented contract (the pool sizes are read back with threadpoolctl)."""

from __future__ import annotations

import pytest
from threadpoolctl import threadpool_info, threadpool_limits

from brakesqueal._threads import ENV_VAR, blas_thread_limit, blas_threads
from brakesqueal.errors import ParameterError


def _blas_threads() -> set[int]:
    return {p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"}


@pytest.mark.validation
def test_limit_inside_and_restored_after(monkeypatch):
    monkeypatch.delenv(ENV_VAR, raising=False)
    with threadpool_limits(limits=2, user_api="blas"):
        before = _blas_threads()
        with blas_threads():
            assert _blas_threads() == {1}
        assert _blas_threads() == before

        @blas_threads()
        def inside():
            return _blas_threads()

        assert inside() == {1} and _blas_threads() == before


@pytest.mark.validation
def test_environment_overrides(monkeypatch):
    monkeypatch.setenv(ENV_VAR, "2")
    assert blas_thread_limit() == 2 and blas_thread_limit(1) == 2
    monkeypatch.setenv(ENV_VAR, "default")
    assert blas_thread_limit() is None
    with threadpool_limits(limits=2, user_api="blas"):
        with blas_threads():
            assert _blas_threads() == {2}  # left as set outside
    for bad in ("0", "two", "-1"):
        monkeypatch.setenv(ENV_VAR, bad)
        with pytest.raises(ParameterError, match=ENV_VAR):
            blas_thread_limit()


class _Inside(Exception):
    """Raised by a probe inside an entry point, after it has read the BLAS pools."""


def _probe(seen: list):
    """A callable that records the BLAS pool sizes in force when it is called, then stops the call."""

    def probe(*args, **kwargs):
        seen.append(_blas_threads())
        raise _Inside

    return probe


class _ProbeObject:
    """Stands in for the first argument: its first attribute read records the pools and stops the call."""

    def __init__(self, seen: list):
        self._probe = _probe(seen)

    def __getattr__(self, name):
        self._probe()


def _entry_points(monkeypatch, seen):
    """(name, call) of each entry point, with a probe at the first thing the call touches: a
    module function it calls first (monkeypatched), the modes callback, or an attribute of its
    first argument."""
    import brakesqueal.analysis.maps as maps
    import brakesqueal.fe.fourier as fourier
    from brakesqueal.analysis.tracking import follow_mode
    from brakesqueal.assembly.monolithic import simulate
    from brakesqueal.fe.solid import solve_solid

    monkeypatch.setattr(maps, "_check_axes", _probe(seen))
    monkeypatch.setattr(fourier, "solve_harmonic", _probe(seen))
    return (
        ("stability_map", lambda: maps.stability_map(None, ("mu", [0.0, 1.0]))),
        ("follow_mode", lambda: follow_mode(_probe(seen), [0.0, 1.0], 1j, None)),
        ("solve_fourier", lambda: fourier.solve_fourier(None, None, n_modes=1)),
        ("solve_solid", lambda: solve_solid(_ProbeObject(seen), 1)),
        ("simulate", lambda: simulate(_ProbeObject(seen))),
    )


@pytest.mark.validation
def test_entry_points_run_with_one_blas_thread_and_restore_the_pools(monkeypatch):
    """The map / sweep, mode following, FE (Fourier and 3D) and monolithic entry points run
    under blas_threads (module docstring of brakesqueal._threads: one BLAS thread by default):
    a probe at the first thing each call touches reads the BLAS pools in force there
    (threadpoolctl.threadpool_info, independent of the decorator) and stops the call with an
    exception; expected inside {1}, and after the call (left by the exception) the pools as
    set outside, {2}."""
    monkeypatch.delenv(ENV_VAR, raising=False)
    with threadpool_limits(limits=2, user_api="blas"):
        before = _blas_threads()
        assert before == {2}
        seen: list = []
        for name, call in _entry_points(monkeypatch, seen):
            with pytest.raises(_Inside):
                call()
            assert len(seen) == 1 and seen.pop() == {1}, name
            assert _blas_threads() == before, name
