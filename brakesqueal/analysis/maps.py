"""Stability maps of the linear pin-on-disc model (thesis Ch. 4, Figs. 4.7, 4.9-4.14, 4.23).

:func:`stability_map` evaluates the eigenvalues of eq. (4.18) on a grid over two of

=================================  ========  ==========================================
parameter (alias)                  unit      allowed values
=================================  ========  ==========================================
friction_coefficient (mu)          -         >= 0
normal_stiffness_per_length (k_n)  N/m^2     >= 0
tangential_stiffness_per_length    N/m^2     >= 0
(k_t)
normal_damping_per_length (c_n)    N s/m^2   >= 0
tangential_damping_per_length      N s/m^2   >= 0
(c_t)
inclination_deg (alpha)            deg       [-89, 89] (changes the contact shapes)
=================================  ========  ==========================================

with the others held at ``fixed`` values (default: the system's contact, and for mu the
friction law at the sliding operating point V = 1); ``fixed`` may also set ``location``
('corner' | 'neutral_axis', Fig. 4.22-4.23). It returns a :class:`StabilityMap` with the
grid, all 2n eigenvalues per point, the unstable modes per point and, by default, the
modes tracked over the map (MAC + Hungarian, :mod:`brakesqueal.analysis.tracking`).

How it is fast (measured in ``benchmarks/bench_stability_map.py``):

1. *Affine precomputation.* With S = diag(node length shares) and the contact shapes
   Wn, Vt, eq. (4.18) is
       K = K0 + k_n (Gw + mu Gv) + k_t H,   C = C0 + c_n (Gw + mu Gv) + c_t H,
       Gw = Wn^T S Wn,  Gv = Vt^T S Wn,  H = Vt^T S Vt,
   so the state matrices of a whole batch of points are one (points x 4) @ (4 x m^2)
   product per block; M^-1 is applied to the four basis matrices once. Wn, Vt depend
   only on the inclination (mixing of the stored pin point shapes by cos/sin alpha, and
   the side of the pin face for 'corner'); they are rebuilt once per distinct alpha.
2. *Exact removal of decoupled modes.* A mode whose columns of Wn and Vt are zero for
   every alpha of the grid and whose rows/columns of M, C0, K0 are zero off the diagonal
   (the disc sine modes, which have a nodal diameter on the contact line when the disc's
   tangential coupling is off, Sec. 4.3.4) keeps its eigenvalues
   (-c +- sqrt(c^2 - 4 m k)) / (2 m) at every point; it is dropped from the eigenproblem
   and added back. Default model: 44 -> 30 DOF, state 88 -> 60.
3. *Eigenvalues only*, by ``numpy.linalg.eigvals`` on stacked batches (LAPACK dgeev,
   no vectors, no per-point Python overhead), in chunks spread over a thread pool
   (numpy's linalg gufuncs release the GIL).
4. *Eigenvectors only where tracking needs them*: with a frequency band, the tracked
   modes are a window of the frequency-sorted modes around the band, and their
   displacement vectors come from one step of inverse iteration on the quadratic pencil
   (lambda^2 I + lambda M^-1 C + M^-1 K) x = b at the computed lambda (batched complex
   solves of size m); without a band, batched ``numpy.linalg.eig`` is used.

:func:`reference_map` (:mod:`.map_reference`) is the naive loop (assemble each point with
:meth:`PinOnDisc.linear_matrices`, ``scipy.linalg.eig`` of the state matrix) used to
check the fast path point by point (tests, benchmark); the result class is in
:mod:`.map_result`, the reduced eigenproblem of points 1-3 in :mod:`.map_eigen` and the
vectors of point 4 in :mod:`.map_tracking`.
"""

from __future__ import annotations

import math
import os
import time
from typing import Any

import numpy as np

from .._linalg import dominant_index
from .._threads import blas_threads
from ..errors import ParameterError
from . import tracking as _tr
from .affine import (  # noqa: F401
    _LOCATIONS,
    ALIASES,
    PARAMETERS,
    AffineContactModel,
    _as_model,
    _canonical,
    _check_axis,
    _check_value,
)
from .map_eigen import _chunks, _eigenvalues, _grid, _reduce, _spectrum
from .map_reference import reference_map
from .map_result import DEFAULT_GROWTH_RTOL, StabilityMap, same_unstable_sets, unstable_set
from .map_tracking import track_vectors, track_window

__all__ = [
    "PARAMETERS",
    "ALIASES",
    "AffineContactModel",
    "StabilityMap",
    "stability_map",
    "sweep",
    "reference_map",
    "unstable_set",
    "same_unstable_sets",
    "DEFAULT_GROWTH_RTOL",
]


def _workers(workers):
    if workers is None:
        workers = min(2, os.cpu_count() or 1)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError("workers", workers, "must be an integer >= 1 (or None: up to 2)")
    return workers


@blas_threads()  # many small eigenproblems: one BLAS thread each (brakesqueal._threads)
def stability_map(
    system_or_model,
    x,
    y=None,
    fixed: dict | None = None,
    band_hz=None,
    *,
    speed: float | None = None,
    track: bool = True,
    workers: int | None = None,
    growth_rtol: float = DEFAULT_GROWTH_RTOL,
    chunk: int = 128,
    window_margin: int = 2,
) -> StabilityMap:
    """Eigenvalues of eq. (4.18) on the grid y x x (module docstring); all eigenvalues are
    always computed (the model is not truncated), after everything is validated.

    Parameters
    ----------
    system_or_model : PinOnDisc or AffineContactModel
        The model.
    x, y : (str, array_like)
        Parameter name (or alias) and strictly increasing values of each axis (y None: a
        one-row map, a 1-D sweep along x).
    fixed : dict or None
        Values of other parameters (and ``location``).
    band_hz : (float, float) or None
        (fmin, fmax) [Hz]: the band of the modes that are tracked and reported "in band".
    speed : float or None
        Disc speed [rad/s]: adds the disc rotation terms (None: 0, eq. 4.18).
    track : bool
        Follow modes over the map by MAC.
    workers : int or None
        Threads (None: min(2, cores)).
    growth_rtol : float
        A mode is unstable iff Re(lambda) > growth_rtol |lambda|.
    chunk : int
        Points per batched eigen-solution.
    window_margin : int
        Extra kept modes tracked on each side of the band.

    Returns
    -------
    StabilityMap
        Eigenvalues [1/s] (ny, nx, 2 n), tracks, labels, MACs, info and timings.

    Raises
    ------
    ParameterError
        A bad axis, fixed value, band or option (before any eigenvalue is computed).
    """
    t0 = time.perf_counter()
    model, values, axes, band_hz, workers = _setup(
        system_or_model, x, y, fixed, band_hz, speed, (growth_rtol, workers, chunk, window_margin)
    )
    stamps = [t0, time.perf_counter()]
    want_vectors = track and band_hz is None
    red, chunks, spectrum, eig_all = _solve_grid(model, values, axes, chunk, want_vectors, workers, stamps)
    options = (band_hz, window_margin, workers, want_vectors)
    tracking = _track(model, red, spectrum, chunks, options, (axes[3].size, axes[1].size), stamps) if track else None
    stamps.append(time.perf_counter())
    return _map_result(
        model,
        red,
        values,
        axes,
        band_hz,
        eig_all,
        growth_rtol,
        tracking,
        {"workers": workers, "chunks": len(chunks)},
        stamps,
    )


def _map_result(model, red, values, axes, band_hz, eig_all, growth_rtol, tracking, run, stamps) -> StabilityMap:
    """The :class:`StabilityMap` of :func:`stability_map`: ``tracking`` is the output of
    :func:`_track` (None: not tracked), ``run`` the worker threads and chunks of the info."""
    tracked, tvecs, tmac, cmac, labels, info_track = (None,) * 4 + ((), {}) if tracking is None else tracking
    info = {
        "n_dof": model.n,
        "n_solved": red.m,
        "state_size": 2 * red.m,
        "dropped": [model.dof_labels[j] for j in red.dropped],
        **run,
        "speed": model.speed,
        **info_track,
    }
    xname, xv, yname, yv = axes
    out_values = {k: (None if k in (xname, yname) else v) for k, v in values.items()}
    return StabilityMap(
        xname,
        xv,
        yname,
        yv,
        out_values,
        band_hz,
        eig_all,
        float(growth_rtol),
        tracked,
        labels,
        tmac,
        cmac,
        tvecs,
        info,
        _timings(stamps),
    )


def _solve_grid(model, values, axes, chunk, want_vectors, workers, stamps):
    """Eigenvalues (and with ``want_vectors`` the vectors) of :func:`stability_map` at every
    point of the grid over ``axes`` (x name, x values, y name, y values): (reduced problem,
    chunks, spectrum (representatives' indices, values on the kept DOFs and on all DOFs,
    kept vectors), all eigenvalues (ny, nx, 2 n)). Appends three time stamps."""
    xname, xv, yname, yv = axes
    grid = _grid(values, xname, xv, yname, yv)
    red = _reduce(model, grid, values["location"])
    stamps.append(time.perf_counter())
    chunks = _chunks(grid["inclination_deg"], chunk)
    lam_red, vec_red = _eigenvalues(red, chunks, want_vectors, workers)
    stamps.append(time.perf_counter())
    rep_idx, rep_red, reps, eig_all = _spectrum(lam_red, red.drop_roots, (yv.size, xv.size, 2 * model.n))
    stamps.append(time.perf_counter())
    return red, chunks, (rep_idx, rep_red, reps, vec_red), eig_all


def _track(model, red, spectrum, chunks, options, shape, stamps):
    """Modes of :func:`stability_map` tracked over the grid (``shape``: ny, nx): (tracked
    eigenvalues, vectors, MACs along x and y, labels, info); ``spectrum``: the representatives'
    indices and values (kept DOFs, all DOFs) and the kept vectors; ``options``: band, window
    margin, worker threads and whether the vectors were computed. Appends two time stamps."""
    rep_idx, rep_red, reps, vec_red = spectrum
    band_hz, window_margin, workers, want_vectors = options
    ny, nx = shape
    src, lam_w = track_window(rep_red, reps, red, band_hz, window_margin)
    vecs = track_vectors(red, src, lam_w, rep_idx, vec_red, chunks, workers)
    stamps.append(time.perf_counter())
    vecs = vecs.reshape(ny, nx, model.n, src.shape[1])
    tracked, tvecs, tmac, cmac = _tr.track_grid(lam_w.reshape(ny, nx, src.shape[1]), vecs)
    # label each track by its dominant DOF at the first grid point
    labels = tuple(model.dof_labels[dominant_index(tvecs[0, 0, :, t])] for t in range(src.shape[1]))
    info_track = {"tracked_modes": src.shape[1], "vectors": "numpy.linalg.eig" if want_vectors else "inverse iteration"}
    stamps.append(time.perf_counter())
    return tracked, tvecs, tmac, cmac, labels, info_track


def _setup(system_or_model, x, y, fixed, band_hz, speed, options):
    """Everything :func:`stability_map` checks before it computes: (model, parameter values
    with ``location``, (x name, x values, y name, y values), band, worker threads)."""
    xname, xv, yname, yv = _check_axes(x, y)
    fixed_c = _check_fixed(fixed, xname, yname)
    band_hz = _check_band(band_hz)
    workers = _check_options(*options)
    model = _as_model(system_or_model, speed)
    if model.shape_function is None and "inclination_deg" in (xname, yname):
        raise ParameterError(
            "inclination_deg",
            "swept",
            "needs a model built from a PinOnDisc (the contact "
            "shapes depend on alpha); this AffineContactModel has fixed shapes",
        )
    values = dict(model.parameters)
    values["location"] = model.location
    values.update(fixed_c)
    if "inclination_deg" in fixed_c or "location" in fixed_c:
        model.shapes(values["inclination_deg"], values["location"])  # raises for fixed-shape models
    return model, values, (xname, xv, yname, yv), band_hz, workers


def _timings(stamps: list) -> dict:
    """Wall times [s] of the stages of :func:`stability_map` from its time stamps (start,
    validated, prepared, eigenvalues, sorted[, vectors, tracked], end)."""
    names = ("validate", "prepare", "eigenvalues", "sort", "vectors", "tracking")[: len(stamps) - 2]
    out = {name: b - a for name, a, b in zip(names, stamps, stamps[1:])}
    out["total"] = stamps[-1] - stamps[0]
    return out


# ---------------- validation (nothing is computed before it passes) ----------------
def _check_axes(x, y):
    """(x name, x values, y name or None, y values or [nan]) of the two axes."""
    if x is None or (isinstance(x, (tuple, list)) and len(x) == 2 and x[1] is None):
        raise ParameterError("x", x, "needs values: x=(parameter name, increasing values)")
    xname, xv = _check_axis(x, "x")
    if y is None:
        return xname, xv, None, np.array([np.nan])
    if isinstance(y, (tuple, list)) and len(y) == 2 and y[1] is None:
        raise ParameterError("y", y, "needs values: y=(parameter name, increasing values), or y=None")
    yname, yv = _check_axis(y, "y")
    if yname == xname:
        raise ParameterError("y", y[0], f"must differ from x ({xname})")
    return xname, xv, yname, yv


def _check_fixed(fixed, xname, yname) -> dict[str, Any]:
    """``fixed`` with canonical parameter names, values checked, none of them swept."""
    fixed = {} if fixed is None else fixed
    if not isinstance(fixed, dict):
        raise ParameterError("fixed", fixed, "must be a dict {parameter: value}")
    fixed_c: dict[str, Any] = {}
    for k, v in fixed.items():
        if k == "location":
            if v not in _LOCATIONS:
                raise ParameterError("location", v, "must be one of " + ", ".join(map(repr, _LOCATIONS)))
            fixed_c["location"] = v
            continue
        key = _canonical(k, "fixed")
        if key in (xname, yname):
            raise ParameterError(f"fixed.{k}", v, f"{key} is swept on an axis; it cannot also be fixed")
        fixed_c[key] = _check_value(key, v)
    return fixed_c


def _check_band(band_hz):
    """None, or (fmin, fmax) as floats with 0 <= fmin < fmax."""
    if band_hz is None:
        return None
    ok = isinstance(band_hz, (tuple, list)) and len(band_hz) == 2
    if ok:
        try:
            fb = (float(band_hz[0]), float(band_hz[1]))
        except (TypeError, ValueError):
            ok = False
    if not ok or not all(math.isfinite(f) for f in fb) or fb[0] < 0 or fb[1] <= fb[0]:
        raise ParameterError("band_hz", band_hz, "must be None or (fmin, fmax) finite, 0 <= fmin < fmax [Hz]")
    return fb


def _check_options(growth_rtol, workers, chunk, window_margin) -> int:
    """Check the solver options; returns the number of worker threads."""
    if isinstance(growth_rtol, bool) or not isinstance(growth_rtol, (int, float)) or not (0 <= growth_rtol < 1e-2):
        raise ParameterError("growth_rtol", growth_rtol, "must be a number in [0, 0.01)")
    workers = _workers(workers)
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise ParameterError("chunk", chunk, "must be an integer >= 1")
    if isinstance(window_margin, bool) or not isinstance(window_margin, int) or window_margin < 0:
        raise ParameterError("window_margin", window_margin, "must be an integer >= 0")
    return workers


def sweep(system_or_model, parameter, values, fixed: dict | None = None, band_hz=None, **options) -> _tr.ModeTracks:
    """Tracked 1-D sweep of one parameter of the linear pin-on-disc model (a one-row
    :func:`stability_map`), with lock-in / lock-out events (:class:`~.tracking.ModeTracks`).

    Parameters
    ----------
    system_or_model : PinOnDisc or AffineContactModel
        The model.
    parameter : str
        Swept parameter name or alias.
    values : array_like
        Strictly increasing values.
    fixed : dict or None
        Values of other parameters.
    band_hz : (float, float) or None
        Band of the tracked modes [Hz].
    **options
        :func:`stability_map` options and the event options ``gap_rtol``, ``overlap_min``.

    Returns
    -------
    ModeTracks
        Tracked modes over ``values`` with lock-in / lock-out events.
    """
    event_keys = {"gap_rtol", "overlap_min"}
    ev = {k: options.pop(k) for k in list(options) if k in event_keys}
    res = stability_map(
        system_or_model, x=(parameter, values), y=None, fixed=fixed, band_hz=band_hz, track=True, **options
    )
    return res.row(0, **ev)
