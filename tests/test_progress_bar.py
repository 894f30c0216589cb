"""The progress bars over simulated time (exponential solver, scipy reference, co-simulation master)
end exactly at 100 %: no tqdm "clamping frac" warning and no negative remaining time."""

import re
import warnings

import pytest

from brakesqueal.assembly.exponential_run import progress_bar
from brakesqueal.assembly.monolithic import SimulationOptions, simulate
from brakesqueal.cosim.master import CosimOptions, cosimulate

pytestmark = pytest.mark.validation


def _last_frame(err: str) -> str:
    """The bar's last drawn state (tqdm redraws the line after carriage returns)."""
    frames = [f.strip() for f in re.split(r"[\r\n]", err) if "s(sim)" in f or "|" in f]
    assert frames, f"no progress bar on stderr: {err[-300:]!r}"
    return frames[-1]


def _check_finished(err: str, caught) -> None:
    bad = [str(w.message) for w in caught if "clamping" in str(w.message) or "tqdm" in type(w.message).__module__]
    assert not bad, bad
    last = _last_frame(err)
    assert "100%" in last, last
    remaining = re.search(r"<([^\]]*)\]", last).group(1)
    assert not remaining.startswith("-"), last


def test_whole_steps_end_at_the_total(capsys):
    """Exact identity: the bar of `make demo` (0.3 s at H = 10 us, updated every 200 steps)
    counted in whole steps reaches its total exactly; the same times summed as floats reach
    0.3000000000000002 s > 30000 * 1e-5 = 0.30000000000000004 s (what made tqdm clamp and show
    a negative remaining time)."""
    summed = 0.0
    for _ in range(150):
        summed += 200 * 1e-5
    assert summed > 30000 * 1e-5  # the round-off the integer count avoids
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        bar = progress_bar(True, "test", 30000, 1e-5)
        for _ in range(150):
            bar.update(200)
        assert bar.n == bar.total == 30000
        bar.close()
    err = capsys.readouterr().err
    _check_finished(err, caught)
    assert "0.3000/0.3000 s" in _last_frame(err)


@pytest.mark.parametrize("solver", ["exponential", "scipy"])
def test_monolithic_bar_ends_at_100_percent(fig55_system, capsys, solver):
    """Documented interface (README: the bar of `brakesqueal run`): a short run of the
    exponential solver and of the scipy reference, with the bar, ends at 100 % without a warning."""
    opts = SimulationOptions(stop_time=2e-3, sample_rate=50e3, chunks=7, progress=True, solver=solver)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = simulate(fig55_system, opts)
    assert not r.interrupted
    _check_finished(capsys.readouterr().err, caught)


def test_cosim_bar_ends_at_100_percent(fig55_scenario, private_fmus, capsys):
    """Documented interface (README: the bar of `brakesqueal cosim`): 210 communication steps
    (the bar is updated every 200 steps, then by the rest) end at 100 % without a warning."""
    opts = CosimOptions(
        step=1e-5, stop_time=2.1e-3, progress=True, with_ldv=False, fmu_dir=str(private_fmus["BrakeDisc"].parent)
    )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = cosimulate(fig55_scenario, opts)
    assert not r.diverged and not r.interrupted
    err = capsys.readouterr().err
    _check_finished(err, caught)
    assert "0.0021/0.0021 s" in _last_frame(err)
