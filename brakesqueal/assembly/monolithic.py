"""Monolithic time integration of the pin-on-disc system (eq. 5.3).

Starts from the static equilibrium under the load N with the disc at rest (zero
velocities, thesis Sec. 5.4.1); from t = 0 the disc turns at the drive speed.
``options.solver = "exponential"`` runs the compiled stepping kernel (:mod:`.exponential_run`);
``"scipy"`` the reference: the ODE integrated with scipy's implicit solvers and the analytic
Jacobian (the friction law makes it stiff near zero relative velocity), in chunks so that a
progress bar can be shown and Ctrl-C returns what was done. Numerical trouble (a non-finite or
runaway sample, :class:`.exponential_run.DivergenceGuard`; the integrator failing) stops the
run: :class:`~brakesqueal.errors.RunStopped` carries the samples up to the last good one.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from .._threads import blas_threads
from ..errors import RunStopped
from .exponential_run import DivergenceGuard, contact_loss_time, progress_bar, simulate_exponential
from .pin_on_disc import PinOnDisc
from .results import CHANNELS, SimulationOptions, SimulationResult, derive_channels

__all__ = ["SimulationOptions", "SimulationResult", "simulate", "CHANNELS"]


@blas_threads()  # small solves at every right-hand side (brakesqueal._threads)
def simulate(
    system: PinOnDisc, options: SimulationOptions = SimulationOptions(), x0: np.ndarray | None = None
) -> SimulationResult:
    """Integrate eq. (5.3) from the static equilibrium (or ``x0``) to ``options.stop_time``.

    Parameters
    ----------
    system : PinOnDisc
        The model.
    options : SimulationOptions, optional
        ``solver`` ("exponential": :func:`.exponential_run.simulate_exponential`; "scipy":
        ``solve_ivp`` with ``method``, ``rtol``, ``atol_*``, ``max_step``), stop time, sample
        rate, chunks, progress bar.
    x0 : numpy.ndarray, optional
        Initial state [q, q'], shape (2 n,); default: the static equilibrium under the load
        with zero velocities (Sec. 5.4.1).

    Returns
    -------
    SimulationResult
        The samples and derived channels; with scipy also the right-hand-side and Jacobian
        calls and ``solver_stats`` {method, rtol}.

    Raises
    ------
    RunStopped
        On numerical trouble, with the result up to the last good sample.
    """
    n = system.n
    if x0 is None:
        x0 = np.concatenate([system.static_equilibrium(), np.zeros(n)])
    if options.solver == "exponential":
        return simulate_exponential(system, options, x0)
    n_samples = int(round(options.stop_time * options.sample_rate)) + 1
    t_all = np.linspace(0.0, options.stop_time, n_samples)
    chunk = _ScipyChunks(system, options)
    ts, xs = [t_all[:1]], [x0[None, :]]
    interrupted = False
    lost_time = None
    stop = None
    bar = progress_bar(options.progress, "monolithic", options.chunks, options.stop_time / options.chunks)
    start = time.perf_counter()
    x = x0
    edges = np.linspace(0.0, options.stop_time, options.chunks + 1)
    try:
        for t0, t1 in zip(edges[:-1], edges[1:]):
            samples = t_all[(t_all > t0) & (t_all <= t1)]
            t_end, Y, stop = chunk.solve(x, t0, t1, samples)
            m = min(Y.shape[0], samples.size)
            if m:
                ts.append(t_end[:m])
                xs.append(Y[:m])
                if lost_time is None:
                    lost_time = contact_loss_time(system, t_end[:m], Y[:m])
            if stop is not None or (lost_time is not None and options.on_contact_loss == "stop"):
                break
            x = chunk.last
            if bar is not None:
                bar.update(1)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if bar is not None:
            bar.close()
    run = (time.perf_counter() - start, interrupted, lost_time)
    return _finish(system, options, np.concatenate(ts), np.vstack(xs), chunk, run, stop)


def _finish(
    system: PinOnDisc,
    options: SimulationOptions,
    t: np.ndarray,
    X: np.ndarray,
    chunk: "_ScipyChunks",
    run: tuple,
    stop: tuple | None,
) -> SimulationResult:
    """The result of the samples ``t``, ``X`` (``run``: wall time, interrupted, contact-loss
    time); :class:`~brakesqueal.errors.RunStopped` carrying it if the run stopped."""
    wall, interrupted, lost_time = run
    n = system.n
    q, qd = X[:, :n], X[:, n:]
    result = SimulationResult(
        t,
        q,
        qd,
        derive_channels(system, t, q, qd),
        chunk.nfev,
        chunk.njev,
        wall,
        interrupted,
        lost_time is not None,
        lost_time,
        bool(system.contact.unilateral),
        {"method": options.method, "rtol": options.rtol},
    )
    if stop is not None:
        raise RunStopped(stop[0], stop[1], float(np.linalg.norm(X[-1])), stop[2], result, float(t[-1]))
    return result


class _ScipyChunks:
    """One ``solve_ivp`` call per chunk of the run, with the divergence and failure checks and
    the counts of right-hand-side and Jacobian calls."""

    def __init__(self, system: PinOnDisc, options: SimulationOptions):
        n = system.n
        self.options = options
        self.atol = np.concatenate([np.full(n, options.atol_displacement), np.full(n, options.atol_velocity)])
        implicit = options.method in ("BDF", "Radau", "LSODA")
        self.kw = {"jac": system.jacobian} if implicit else {}
        self.guard, self.rhs = DivergenceGuard(system), _WatchedRhs(system.rhs)
        self.nfev = self.njev = 0
        self.last = None

    def solve(self, x: np.ndarray, t0: float, t1: float, samples: np.ndarray) -> tuple:
        """From state x at t0 to t1, output at ``samples`` (and t1): the times, states up to the
        last good one, and the stop (None, or (status, time, reason))."""
        o, rhs, stop = self.options, self.rhs, None
        t_eval = samples if samples.size and np.isclose(samples[-1], t1, rtol=0, atol=1e-15) else np.append(samples, t1)
        t_eval[-1] = t1
        with np.errstate(all="ignore"):
            sol = solve_ivp(
                rhs,
                (t0, t1),
                x,
                method=o.method,
                t_eval=t_eval,
                rtol=o.rtol,
                atol=self.atol,
                max_step=o.max_step,
                **self.kw,
            )
        self.nfev += int(sol.nfev)
        self.njev += int(sol.njev)
        Y = sol.y.T
        k = self.guard.first_runaway(Y)
        if k is not None:
            stop = ("diverged", rhs.first_bad if rhs.first_bad is not None else sol.t[k], self.guard.reason(Y[k]))
            Y = Y[:k]
        elif sol.status < 0 or sol.t.size != t_eval.size:
            t_bad = rhs.first_bad if rhs.first_bad is not None else rhs.last_good
            stop = (
                "diverged" if rhs.first_bad is not None else "failed",
                t_bad,
                f"integrator failed at t = {t_bad:.6g} s: {sol.message}",
            )
        self.last = sol.y[:, -1]
        return sol.t, Y, stop


class _WatchedRhs:
    """The right-hand side, noting the last time it saw a finite state and the first time
    it saw a non-finite one (where a scipy run diverged)."""

    def __init__(self, f):
        self.f, self.last_good, self.first_bad = f, 0.0, None

    def __call__(self, t, x):
        if np.all(np.isfinite(x)):
            self.last_good = float(t)
        elif self.first_bad is None:
            self.first_bad = float(t)
        return self.f(t, x)
