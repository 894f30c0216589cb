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


@pytest.mark.validation
def test_entry_points_are_wrapped():
    """The map / sweep, mode following, FE (Fourier and 3D) and monolithic entry points run under
    blas_threads (the decorator leaves ``__wrapped__``)."""
    from brakesqueal.analysis.maps import stability_map
    from brakesqueal.analysis.tracking import follow_mode
    from brakesqueal.assembly.monolithic import simulate
    from brakesqueal.fe.fourier import solve_fourier
    from brakesqueal.fe.solid import solve_solid
    for fn in (stability_map, follow_mode, solve_fourier, solve_solid, simulate):
        assert hasattr(fn, "__wrapped__"), fn.__name__
