"""Sweeps, the slow tier (brakesqueal.studies.sweep.run): the nonlinear analysis on a
two-process LocalCluster against the serial run, and `brakesqueal sweep` end to end on a small
Saltelli design (summary, figures, resume without work).

Where the expected numbers come from: the cluster's rows must equal the serial run's exactly (an
identity, as tests/test_sweep.py); the nonlinear point at the default scenario (98 N, 4 rev/min)
squeals at the frequency of its unstable mode: the linear model's eigenvalue (CEA of eq. 4.18
with the disc rotating, a second computation) to 0.2 % after 0.06 s (the grown vibration leaves
the linear range of the friction law and the contact, which shifts its frequency: the 0.3 s
default run's limit cycle is 6e-4 above it).
"""

import json
from pathlib import Path

import pytest

from brakesqueal.assembly.brake import level_db
from brakesqueal.cli import main
from brakesqueal.studies.sweep.run import run_sweep
from brakesqueal.studies.sweep.spec import parse_sweep
from brakesqueal.studies.sweep.store import SweepStore

SCEN = Path(__file__).resolve().parents[1] / "scenarios"


@pytest.mark.slow
@pytest.mark.validation
def test_nonlinear_sweep_cluster_equals_serial(tmp_path, fig55_system):
    """Two nonlinear points (0.06 s each, exponential solver) on two worker processes: the same rows as
    the serial run; the default point squeals at its unstable mode's frequency (module docstring)."""
    from brakesqueal.analysis.cea import cea

    top = max(cea(fig55_system), key=lambda m: m.real_part_per_s)
    spec = parse_sweep(
        {
            "base": "fig5_5_tuned.toml",
            "analysis": "nonlinear",
            "band_hz": [2000.0, 3500.0],
            "set": {"simulation": {"stop_time": 0.06, "sample_rate": 50000.0, "chunks": 2}},
            "nonlinear": {"squeal_threshold": 1e-4},
            "axis": [{"key": "load.static_load", "values": [98.0, 60.0]}],
        },
        str(SCEN),
    )
    run_sweep(spec, tmp_path / "serial", serial=True, progress=False, plots=False)
    run_sweep(spec, tmp_path / "dask", workers=2, progress=False, plots=False)
    a = SweepStore(tmp_path / "serial" / "points", spec).read().drop_columns(["worker", "cpu_s"]).to_pylist()
    b = SweepStore(tmp_path / "dask" / "points", spec).read().drop_columns(["worker", "cpu_s"]).to_pylist()
    assert a == b
    assert a[0]["status"] == "ok" and a[0]["squeal"]
    assert a[0]["squeal_frequency_hz"] == pytest.approx(top.frequency_hz, rel=2e-3)
    # squeal by squeal_present at 1e-4 m/s: the window's RMS level is above that threshold (100 dB)
    assert a[0]["vibration_level_db"] >= level_db(1e-4) and a[0]["limit_cycle_amplitude"] is not None


@pytest.mark.slow
@pytest.mark.validation
def test_cli_sweep_saltelli_end_to_end(tmp_path, capsys):
    """`brakesqueal sweep FILE --out DIR --workers 2` on a Saltelli design of 8 base samples over
    two keys (4 x 8 = 32 CEA points): summary.json with propensity from the 16 independent points,
    Spearman and Sobol entries for both keys, the distribution and sensitivity figures; a second
    call finds every point stored and only rewrites the results."""
    f = tmp_path / "mc.toml"
    f.write_text(
        f'base = "{(SCEN / "fig5_5_tuned.toml").as_posix()}"\n'
        'analysis = "cea"\ndesign = "saltelli"\nsamples = 8\nseed = 5\nband_hz = [2000.0, 3500.0]\n'
        "[set.disc]\nmax_frequency = 3000.0\n[set.pin]\nmax_frequency = 3000.0\n"
        '[[axis]]\nkey = "contact.friction.dynamic_coefficient"\ndistribution = "uniform"\n'
        "low = 0.05\nhigh = 0.25\n"
        '[[axis]]\nkey = "modal.pin_frequency_scale"\ndistribution = "lognormal"\n'
        "median = 1.0\nsigma = 0.02\n"
    )
    out = tmp_path / "out"
    assert main(["sweep", str(f), "--out", str(out), "--workers", "2", "--quiet"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["points_stored"] == 32 and s["squeal_propensity"]["points"] == 16
    assert set(s["spearman"]["growth_rate_per_s"]) == {
        "contact.friction.dynamic_coefficient",
        "modal.pin_frequency_scale",
    }
    assert s["sobol"]["growth_rate_per_s"]["indices"] is not None
    assert {"distributions.png", "sensitivity_growth_rate_per_s.png"} <= set(s["plots"])
    assert all((out / p).is_file() for p in s["plots"])
    assert main(["sweep", str(f), "--out", str(out), "--serial", "--quiet"]) == 0
    s2 = json.loads((out / "summary.json").read_text())
    assert s2["timings_s"]["resumed_from_points"] == 32 and s2["squeal_propensity"] == s["squeal_propensity"]
    assert "squeal propensity" in capsys.readouterr().out


@pytest.mark.slow
@pytest.mark.validation
def test_ctrl_c_leaves_whole_parts_and_resume_completes(tmp_path):
    """SIGINT to the process group of `brakesqueal sweep` (what Ctrl-C in a terminal does: the
    driver and its LocalCluster workers) once a few parts are stored: exit status 130, only whole
    parts (each readable, no temporary file left), and the same command with --serial stores the
    rest: every point exactly once, rows equal to an uninterrupted serial run."""
    import os
    import signal
    import subprocess
    import sys
    import time

    f = tmp_path / "s.toml"
    f.write_text(
        f'base = "{(SCEN / "fig5_5_tuned.toml").as_posix()}"\nanalysis = "cea"\nchunk_size = 1\n'
        "band_hz = [2000.0, 3500.0]\n[set.disc]\nmax_frequency = 3000.0\n[set.pin]\nmax_frequency = 3000.0\n"
        '[[axis]]\nkey = "contact.friction.dynamic_coefficient"\nrange = [0.05, 0.25, 120]\n'
    )
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "brakesqueal.cli", "sweep", str(f), "--out", str(out), "--workers", "2", "--quiet"]
    proc = subprocess.Popen(
        cmd,
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 600
    while len(list((out / "points").glob("part-*"))) < 3 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.2)
    assert proc.poll() is None, "the sweep ended before it could be interrupted"
    os.killpg(proc.pid, signal.SIGINT)
    assert proc.wait(timeout=300) == 130
    assert "interrupted" in proc.stdout.read().decode()
    spec = parse_sweep(__import__("tomllib").loads(f.read_text()), str(tmp_path))
    store = SweepStore(out / "points", spec)
    done = store.done()
    assert 3 <= len(done) < 120 and not list((out / "points").glob(".part-*"))
    run_sweep(spec, out, serial=True, progress=False, plots=False)
    run_sweep(spec, tmp_path / "ref", serial=True, progress=False, plots=False)
    a = store.read().drop_columns(["worker", "cpu_s"]).to_pylist()
    b = SweepStore(tmp_path / "ref" / "points", spec).read().drop_columns(["worker", "cpu_s"]).to_pylist()
    assert [r["point"] for r in a] == list(range(120)) and a == b
