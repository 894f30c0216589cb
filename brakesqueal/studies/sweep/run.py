"""``brakesqueal sweep FILE --out DIR``: a sweep file's points on Dask, stored as they finish.

Execution (:func:`run_sweep`): the points of the design (:mod:`.spec`) that the store
(``DIR/points``, :mod:`.store`) does not hold yet are cut into tasks of ``chunk_size``
points and run on ``dask.distributed``: by default a ``LocalCluster`` of processes (one worker
per core, one thread each, BLAS pools of one thread: ``OPENBLAS_NUM_THREADS`` etc. = 1 in the
workers and :func:`brakesqueal._threads.blas_threads` around every task), or the cluster of
``--scheduler ADDRESS`` (its workers need this package and the base scenario's files at the
same paths). Every worker first builds the base system once (:func:`.points.warm_up`:
the disc's and the pin's modal models stay cached in the worker). Each finished task is
written to the store at once; a tqdm bar counts the points. A point that raises is stored
with its error and the others go on (a task lost with its worker too: its points are stored
as errors). Ctrl-C cancels the tasks and leaves the store with whole parts only; running the
same command again resumes (stored points are skipped; another spec in ``DIR`` is refused).
``--serial`` runs the same tasks in this process, in order (the reference of the tests).

Results in ``DIR`` (:mod:`.results`, figures :mod:`brakesqueal.reports.sweep_plots`):
``summary.json`` (counts, errors, squeal propensity with its intervals, distributions,
Spearman rank correlations, Sobol indices for a Saltelli design, timings),
``distributions.png``, ``sensitivity_<target>.png`` (random / Saltelli designs),
``modes_along_axis.png`` (a 1-axis grid: every mode in the band against the axis) and
``map_<column>.png`` (a 2-axis grid). Example files: ``scenarios/sweep_*.toml``.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import time
from pathlib import Path
from typing import Callable

import numpy as np

from ..._io import json_default
from ...errors import ParameterError
from .points import POINT_ERRORS, evaluate_points, warm_up, worker_id
from .results import analyse, column, grid_array
from .spec import SweepSpec, load_sweep

__all__ = ["run_sweep", "payload_of", "dask_client", "cmd_sweep", "BLAS_ENV"]

BLAS_ENV = {
    "OPENBLAS_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "BRAKESQUEAL_BLAS_THREADS": "1",
}


def payload_of(spec: SweepSpec, fail_points=()) -> dict:
    """What every task needs (plain data, sent once per worker); ``fail_points``: test hook.

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    fail_points : iterable of int
        Point ids that raise (tests only).

    Returns
    -------
    dict
        base_data, base_dir, analysis, band_hz [Hz], options, integer_keys and fail_points.
    """
    integer = tuple(a.key for a in spec.axes if a.is_grid and all(isinstance(v, int) for v in a.values))
    return {
        "base_data": spec.base_data,
        "base_dir": spec.base_dir,
        "analysis": spec.analysis,
        "band_hz": list(spec.band_hz),
        "options": spec.option_dict,
        "integer_keys": integer,
        "fail_points": tuple(fail_points),
    }


@contextlib.contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None):
    """A distributed Client on ``scheduler``, or on a new LocalCluster of ``workers`` processes
    (default: the number of cores), one thread each, BLAS pools of one thread.

    Parameters
    ----------
    scheduler : str or None
        Address of a running scheduler (None: a new LocalCluster).
    workers : int or None
        Worker processes of the LocalCluster (None: the number of cores).

    Yields
    ------
    distributed.Client

    Raises
    ------
    ParameterError
        ``workers`` < 1.
    """
    from distributed import Client, LocalCluster

    if scheduler:
        client = Client(scheduler)
        try:
            yield client
        finally:
            client.close()
        return
    n = workers or os.cpu_count() or 1
    if n < 1:
        raise ParameterError("--workers", n, "must be >= 1")
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0", env=BLAS_ENV)
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


def _error_rows(chunk, exc: BaseException) -> list[dict]:
    msg = f"{type(exc).__name__}: {exc}".splitlines()[0]
    return [
        {"point": pid, **point, "status": "error", "error": f"task lost: {msg}", "worker": None, "cpu_s": None}
        for pid, point in chunk
    ]


def _run_dask(client, payload, chunks, write, bar) -> dict:
    """Submit the chunks, store each as it finishes; returns timings."""
    from concurrent.futures import CancelledError

    from distributed import KilledWorker, as_completed

    lost = (KilledWorker, CancelledError, OSError, *POINT_ERRORS)

    t0 = time.perf_counter()
    workers = client.run(warm_up, payload)
    t_warm = time.perf_counter() - t0
    remote = client.scatter([payload], broadcast=True)[0]
    futures = {client.submit(evaluate_points, remote, ch, pure=False): ch for ch in chunks}
    try:
        for fut in as_completed(futures):
            try:
                rows = fut.result()
            except lost as exc:  # the task died with its worker (or raised past evaluate_points)
                rows = _error_rows(futures[fut], exc)
            write(rows)
            bar.update(len(rows))
    except KeyboardInterrupt:
        client.cancel(list(futures))
        raise
    return {"workers": len(workers), "warm_up_s": t_warm}


def _evaluate(
    payload: dict, chunks: list, write: Callable, bar, serial: bool, scheduler: str | None, workers: int | None
) -> dict:
    """Every chunk evaluated, in this process (``serial``) or on Dask, each stored by
    ``write(rows)`` as it finishes; returns the timings of the Dask run (``workers`` ...)."""
    if not chunks:
        return {}
    if serial:
        warm_up(payload)
        for ch in chunks:
            rows = evaluate_points(payload, ch)
            write(rows)
            bar.update(len(rows))
        return {"workers": 1}
    with dask_client(scheduler, workers) as client:
        return _run_dask(client, payload, chunks, write, bar)


def run_sweep(
    spec: SweepSpec,
    out_dir: str | Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    serial: bool = False,
    progress: bool = True,
    plots: bool = True,
    on_part: Callable[[int], None] | None = None,
    fail_points=(),
) -> dict:
    """Run (or resume) the sweep into ``out_dir`` and write its results; returns the summary.
    ``on_part(parts written in this call)``: called after each stored task (tests raise
    KeyboardInterrupt from it to interrupt a study).

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    out_dir : str or Path
        The results folder (its ``points`` store is resumed).
    scheduler : str or None
        Address of a dask scheduler (None: a LocalCluster).
    workers : int or None
        LocalCluster processes.
    serial : bool
        Evaluate in this process, without dask.
    progress : bool
        Show a progress bar.
    plots : bool
        Write the PNGs.
    on_part : callable or None
        Called with the number of parts written in this call.
    fail_points : iterable of int
        Point ids that raise (tests only).

    Returns
    -------
    dict
        The summary (:func:`~brakesqueal.studies.sweep.results.analyse` and timings [s]).

    Raises
    ------
    ParameterError
        ``out_dir`` is a file.
    """
    from tqdm import tqdm

    from .store import SweepStore

    t0 = time.perf_counter()
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ParameterError("--out", str(out), "must be a folder (it exists as a file)")
    store = SweepStore.open(out / "points", spec)
    points = spec.points()
    done = store.done()
    todo = [(i, p) for i, p in enumerate(points) if i not in done]
    chunks = [todo[k : k + spec.chunk_size] for k in range(0, len(todo), spec.chunk_size)]
    payload = payload_of(spec, fail_points)
    written = [0]

    def write(rows):
        store.write(rows)
        written[0] += 1
        if on_part is not None:
            on_part(written[0])

    bar = tqdm(total=len(points), initial=len(done), disable=not progress, unit="pt", desc=spec.name)
    timings: dict = {"resumed_from_points": len(done)}
    t1 = time.perf_counter()
    try:
        timings.update(_evaluate(payload, chunks, write, bar, serial, scheduler, workers))
    finally:
        bar.close()
    timings["evaluate_s"] = time.perf_counter() - t1
    return write_results(spec, store, out, plots, timings, t0, serial, scheduler)


def _figures(spec: SweepSpec, table, ok, summary: dict, out: Path) -> list[str]:
    """The PNGs of the module docstring; returns their names."""
    from ...reports import sweep_plots as sp

    title = f"{spec.name}: {spec.description}" if spec.description else spec.name
    names = []
    squeal = np.array([bool(v) for v in table.column("squeal").to_pylist()]) & ok
    cols = {k: column(table, k, ok) for k in ("growth_rate_per_s", "frequency_hz")}
    if spec.analysis != "cea":
        cols["limit_cycle_amplitude"] = column(table, "limit_cycle_amplitude", ok)
    names.append(
        sp.plot_distributions(cols, squeal, summary["squeal_propensity"], out / "distributions.png", title).name
    )
    numeric = [a for a in spec.axes if a.numeric]
    if spec.design != "grid" and numeric:
        for target, rho in summary["spearman"].items():
            sob = (summary.get("sobol", {}).get(target) or {}).get("indices")
            samples = {a.key: column(table, a.key, ok) for a in numeric}
            names.append(
                sp.plot_sensitivity(
                    samples, column(table, target, ok), target, rho, sob, out / f"sensitivity_{target}.png", title
                ).name
            )
    pts = np.array(table.column("point").to_pylist(), dtype=int)
    if spec.design == "grid" and len(spec.axes) == 1 and numeric:
        order = np.argsort(pts)
        x = column(table, spec.axes[0].key)[order]
        lists = [
            table.column(c).to_pylist() for c in ("band_frequency_hz", "band_growth_rate_per_s", "band_mode_label")
        ]
        lists = [[(v or []) if s else [] for v, s in zip(lst, ok)] for lst in lists]
        lists = [[lst[i] for i in order] for lst in lists]
        names.append(
            sp.plot_modes_along(
                spec.axes[0].key,
                x,
                *lists,
                cols["frequency_hz"][order],
                cols["growth_rate_per_s"][order],
                out / "modes_along_axis.png",
                title,
            ).name
        )
    if spec.design == "grid" and len(spec.axes) == 2 and len(numeric) == 2:
        xa, ya = spec.axes
        targets = ["growth_rate_per_s"] + (
            ["vibration_level_db", "limit_cycle_amplitude", "squeal_frequency_hz"]
            if spec.analysis != "cea"
            else ["frequency_hz"]
        )
        marks = None
        if spec.analysis != "cea":
            lost = np.array([bool(v) for v in table.column("contact_lost").to_pylist()], float)
            marks = grid_array(spec, pts, lost) > 0.5
        for t in targets:
            z = grid_array(spec, pts, column(table, t, ok))
            names.append(
                sp.plot_map(
                    xa.key,
                    np.array(xa.values, float),
                    ya.key,
                    np.array(ya.values, float),
                    z,
                    t,
                    out / f"map_{t}.png",
                    title,
                    marks,
                    "contact lost",
                ).name
            )
    return names


def write_results(
    spec: SweepSpec, store, out: Path, plots: bool, timings: dict, t0: float, serial: bool, scheduler: str | None
) -> dict:
    """summary.json and the figures from the whole store."""
    table = store.read()
    ok = np.array(table.column("status").to_pylist(), dtype=object) == "ok"
    summary = {
        "sweep": spec.name,
        "description": spec.description,
        "analysis": spec.analysis,
        "design": spec.design,
        "axes": [a.as_dict() for a in spec.axes],
        "store": "points/",
        **store.info,
        **analyse(spec, table),
    }
    summary.pop("spec")
    cpu = column(table, "cpu_s")
    timings.update(
        point_cpu_s_mean=float(np.nanmean(cpu)) if np.isfinite(cpu).any() else None,
        executor="serial" if serial else (scheduler or "LocalCluster"),
        driver=worker_id(),
    )
    summary["plots"] = _figures(spec, table, ok, summary, out) if plots and table.num_rows else []
    summary["timings_s"] = timings
    summary["wall_time_s"] = time.perf_counter() - t0
    tmp = out / ".summary.json.tmp"
    tmp.write_text(json.dumps(_finite(summary), indent=2, default=json_default, allow_nan=False))
    os.replace(tmp, out / "summary.json")
    return summary


def _finite(obj):
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def cmd_sweep(args) -> int:
    """``brakesqueal sweep FILE --out DIR [--scheduler ADDRESS] [--workers N] [--serial] [--quiet]``.

    Parameters
    ----------
    args : argparse.Namespace
        ``file``, ``out``, ``scheduler``, ``workers``, ``serial`` and ``quiet``.

    Returns
    -------
    int
        Exit status 0.
    """
    spec = load_sweep(args.file)
    try:
        s = run_sweep(
            spec, args.out, scheduler=args.scheduler, workers=args.workers, serial=args.serial, progress=not args.quiet
        )
    except KeyboardInterrupt:
        from .store import SweepStore

        n = len(SweepStore(Path(args.out) / "points", spec).done())
        print(
            f"brakesqueal: interrupted; {n} of {spec.n_points} points are in {args.out}/points "
            "(run the same command again to resume)"
        )
        raise
    p = s["squeal_propensity"]
    print(f"sweep {spec.name}: {s['points_ok']} points ok, {s['points_failed']} failed; results in {args.out}")
    if p["propensity"] is not None:
        lo, hi = p["wilson_interval"]
        print(
            f"  squeal propensity {p['squealing']}/{p['points']} = {p['propensity']:.3f} "
            f"(95 % Wilson {lo:.3f}-{hi:.3f})"
        )
    g = s["distributions"].get("growth_rate_per_s")
    if g:
        print(f"  growth rate [1/s]: median {g['median']:.2f}, 5-95 % {g['q05']:.2f} .. {g['q95']:.2f}")
    for target, rho in s["spearman"].items():
        txt = ", ".join(f"{k} {v['rho']:+.2f}" for k, v in rho.items() if v["rho"] is not None)
        if txt:
            print(f"  Spearman rho of {target}: {txt}")
    return 0
