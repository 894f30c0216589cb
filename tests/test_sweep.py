"""Sweeps on Dask (brakesqueal.studies.sweep.run): a real two-process LocalCluster against the
serial run, interruption and resume, a failing point, spec refusals, and the statistics against
closed forms.

Where the expected numbers come from: the cluster and the resumed store must equal the serial run
of the same points exactly (the same code on the same machine, BLAS pools of one thread: an
identity, not a tolerance); the interval ends are the closed forms of the binomial intervals at
k = 0 and k = n; the Sobol indices are the analytic ones of the Ishigami function (Saltelli et al.,
Global Sensitivity Analysis: The Primer, 2008, Sec. 4.9: S = 0.3139, 0.4424, 0; S_T = 0.5576,
0.4424, 0.2437 for a = 7, b = 0.1).

One LocalCluster of two processes is shared by the module (started once, about 3 s, and each
worker builds the small base system once); the base is the default scenario with the disc's and
the pin's modal models cut at 3 kHz to keep that build short (the 2.65 kHz squeal mode stays).
"""

import math
from pathlib import Path

import numpy as np
import pytest

from brakesqueal.errors import ParameterError
from brakesqueal.studies.sweep.results import clopper_pearson_interval, sobol_indices, wilson_interval
from brakesqueal.studies.sweep.run import BLAS_ENV, run_sweep
from brakesqueal.studies.sweep.spec import Axis, SweepSpec, parse_sweep
from brakesqueal.studies.sweep.store import SweepStore

SCEN = Path(__file__).resolve().parents[1] / "scenarios"
SMALL = {"disc": {"max_frequency": 3000.0}, "pin": {"max_frequency": 3000.0}}


def _doc(**extra):
    doc = {
        "base": "fig5_5_tuned.toml",
        "analysis": "cea",
        "band_hz": [2000.0, 3500.0],
        "chunk_size": 3,
        "set": SMALL,
        "axis": [
            {"key": "contact.friction.dynamic_coefficient", "values": [0.05, 0.1, 0.15, 0.2]},
            {"key": "load.static_load", "values": [98.0, -5.0]},
        ],
    }
    doc.update(extra)
    return doc


@pytest.fixture(scope="module")
def cluster():
    from distributed import LocalCluster

    c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0", env=BLAS_ENV)
    yield c
    c.close()


@pytest.fixture(scope="module")
def serial_store(tmp_path_factory):
    spec = parse_sweep(_doc(), str(SCEN))
    out = tmp_path_factory.mktemp("serial")
    summary = run_sweep(spec, out, serial=True, progress=False, plots=False)
    return spec, SweepStore(out / "points", spec).read(), summary


def _rows(table):
    return table.drop_columns(["worker", "cpu_s"]).to_pylist()


@pytest.mark.validation
def test_cluster_equals_serial_and_failing_point_recorded(cluster, serial_store, tmp_path):
    """Two worker processes of a real LocalCluster (reached through its scheduler address, the
    --scheduler route) store exactly the rows of the serial run; the four points at a negative
    static load raise (load.static_load must be >= 0) and are stored with that error while the
    other four finish."""
    spec, serial, summary = serial_store
    s = run_sweep(spec, tmp_path, scheduler=cluster.scheduler_address, progress=False, plots=False)
    table = SweepStore(tmp_path / "points", spec).read()
    assert _rows(table) == _rows(serial)
    workers = set(table.column("worker").to_pylist())  # which of the two took the tasks is the scheduler's choice
    assert 1 <= len(workers) <= 2 and not workers & set(serial.column("worker").to_pylist())
    status = table.column("status").to_pylist()
    errors = [e for e, st in zip(table.column("error").to_pylist(), status) if st == "error"]
    assert status.count("ok") == 4 and len(errors) == 4
    assert all("load.static_load = -5.0 is invalid" in e for e in errors)
    assert s["points_failed"] == 4 and s["squeal_propensity"]["points"] == 4
    meta = table.schema.metadata[b"brakesqueal.sweep"]
    assert b"brakesqueal_version" in meta and b"dynamic_coefficient" in meta


@pytest.mark.validation
def test_interrupt_and_resume_give_the_same_store(cluster, serial_store, tmp_path):
    """A study interrupted (KeyboardInterrupt, as Ctrl-C in the driver) after its first stored
    task keeps whole parts only; running it again stores the rest, and the store equals the
    serial run's row for row."""
    spec, serial, _ = serial_store

    def stop(parts):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, tmp_path, scheduler=cluster.scheduler_address, progress=False, plots=False, on_part=stop)
    store = SweepStore(tmp_path / "points", spec)
    assert len(store.parts()) == 1 and 0 < len(store.done()) < 8
    assert not list((tmp_path / "points").glob(".part-*"))
    k = len(store.done())
    s = run_sweep(spec, tmp_path, scheduler=cluster.scheduler_address, progress=False, plots=False)
    assert s["timings_s"]["resumed_from_points"] == k and s["points_stored"] == 8
    assert _rows(store.read()) == _rows(serial)


@pytest.mark.validation
@pytest.mark.parametrize(
    "change, name",
    [
        ({"bogus": 1}, "bogus"),
        ({"analysis": "frf"}, "analysis"),
        ({"base": "no_such_file.toml"}, "base"),
        ({"samples": 10}, "samples"),
        ({"cea": {"friction_slope": True}}, "cea.friction_slope"),
        ({"cea": {"min_growth_rate": -1.0}}, "cea.min_growth_rate"),
        ({"nonlinear": {"squeal_threshold": 1e-3}}, "nonlinear"),
        ({"analysis": "nonlinear", "nonlinear": {"squeal_amplitude": 1e-3}}, "nonlinear.squeal_amplitude"),
        ({"analysis": "nonlinear", "nonlinear": {"squeal_threshold": 0.0}}, "nonlinear.squeal_threshold"),
        ({"axis": [{"key": "contact.no_such_key", "values": [1.0]}]}, "axis[0].key"),
        ({"axis": [{"key": "disc.mistuning[0].angle_deg", "values": [1.0]}]}, "axis[0].key"),
        ({"axis": [{"key": "load.static_load", "values": [1.0], "range": [0.0, 1.0, 2]}]}, "axis[0]"),
        ({"axis": [{"key": "load.static_load", "range": [1.0, 0.0, 5]}]}, "axis[0].range"),
        (
            {"axis": [{"key": "load.static_load", "values": [1.0]}, {"key": "load.static_load", "values": [2.0]}]},
            "axis",
        ),
        (
            {
                "design": "random",
                "samples": 10,
                "axis": [{"key": "load.static_load", "distribution": "normal", "mean": 98.0, "std": 0.0}],
            },
            "axis[0].std",
        ),
        (
            {"design": "random", "samples": 10, "axis": [{"key": "load.static_load", "distribution": "gamma"}]},
            "axis[0].distribution",
        ),
        (
            {
                "design": "random",
                "samples": 10,
                "axis": [{"key": "load.static_load", "distribution": "uniform", "low": 1.0, "high": 2.0, "mean": 1.0}],
            },
            "axis[0].mean",
        ),
    ],
)
def test_spec_refusals(change, name):
    """Bad sweep files are refused with one line naming the key (the scenario loader's rule,
    scenarios/README.md)."""
    with pytest.raises(ParameterError) as err:
        parse_sweep(_doc(**change), str(SCEN))
    assert err.value.name == name and "\n" not in str(err.value)


@pytest.mark.validation
def test_binomial_intervals_closed_forms():
    """Wilson at k = 0: [0, z^2 / (n + z^2)]; Clopper-Pearson at k = 0: [0, 1 - (a/2)^(1/n)],
    at k = n: [(a/2)^(1/n), 1]; both contain p and Wilson is the narrower at p = 0.5."""
    z2 = 1.959963984540054**2
    assert wilson_interval(0, 20) == pytest.approx((0.0, z2 / (20 + z2)), abs=1e-12)
    assert clopper_pearson_interval(0, 20) == pytest.approx((0.0, 1 - 0.025 ** (1 / 20)), rel=1e-9)
    assert clopper_pearson_interval(20, 20) == pytest.approx((0.025 ** (1 / 20), 1.0), rel=1e-9)
    w, c = wilson_interval(10, 20), clopper_pearson_interval(10, 20)
    assert c[0] < w[0] < 0.5 < w[1] < c[1]


@pytest.mark.validation
def test_sobol_indices_of_the_ishigami_function():
    """The Saltelli design of SweepSpec.points and the estimators of sobol_indices recover the
    analytic indices of the Ishigami function (module docstring) within 0.03 at N = 8192 (seed 3:
    at most 0.013 off)."""
    axes = tuple(Axis(f"x{i}", (), "uniform", (-math.pi, math.pi)) for i in range(3))
    n = 8192
    spec = SweepSpec("ishigami", "", "", {}, ".", "cea", "saltelli", axes, samples=n, seed=3)
    x = np.array([[p[a.key] for a in axes] for p in spec.points()])
    f = np.sin(x[:, 0]) + 7 * np.sin(x[:, 1]) ** 2 + 0.1 * x[:, 2] ** 4 * np.sin(x[:, 0])
    s = sobol_indices(f, n, spec.keys, bootstrap=20)["indices"]
    for k, s1, st in zip(spec.keys, (0.3139, 0.4424, 0.0), (0.5576, 0.4424, 0.2437)):
        assert s[k]["first_order"] == pytest.approx(s1, abs=0.03)
        assert s[k]["total"] == pytest.approx(st, abs=0.03)
