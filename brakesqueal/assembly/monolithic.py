"""Monolithic time integration of the pin-on-disc system (eq. 5.3).

Starts from the static equilibrium under the load N with the disc at rest (zero
velocities, thesis Sec. 5.4.1); from t = 0 the disc turns at the drive speed.
``options.solver = "fast"`` runs the compiled stepping kernel (:mod:`.fast`); ``"scipy"``
the reference: the ODE integrated with scipy's implicit solvers and the analytic Jacobian
(the friction law makes it stiff near zero relative velocity), in chunks so that a
progress bar can be shown, NaNs are caught early and Ctrl-C returns what was done.
"""
from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from .._threads import blas_threads
from ..errors import NumericalError
from .fast import contact_loss_time, progress_bar, simulate_fast
from .pin_on_disc import PinOnDisc
from .results import CHANNELS, SimulationOptions, SimulationResult, derive_channels

__all__ = ["SimulationOptions", "SimulationResult", "simulate", "CHANNELS"]

@blas_threads()  # small solves at every right-hand side (brakesqueal._threads)
def simulate(system: PinOnDisc, options: SimulationOptions = SimulationOptions(),
             x0: np.ndarray | None = None) -> SimulationResult:
    """Integrate from the static equilibrium (or ``x0``) to ``options.stop_time``."""
    n = system.n
    if x0 is None:
        x0 = np.concatenate([system.static_equilibrium(), np.zeros(n)])
    if options.solver == "fast":
        return simulate_fast(system, options, x0)
    atol = np.concatenate([np.full(n, options.atol_displacement), np.full(n, options.atol_velocity)])
    edges = np.linspace(0.0, options.stop_time, options.chunks + 1)
    n_samples = int(round(options.stop_time * options.sample_rate)) + 1
    t_all = np.linspace(0.0, options.stop_time, n_samples)
    implicit = options.method in ("BDF", "Radau", "LSODA")
    kw = {"jac": system.jacobian} if implicit else {}
    ts, xs = [t_all[:1]], [x0[None, :]]
    nfev = njev = 0
    interrupted = False
    lost_time = None
    bar = progress_bar(options, "monolithic")
    start = time.perf_counter()
    x = x0
    try:
        for t0, t1 in zip(edges[:-1], edges[1:]):
            sel = (t_all > t0) & (t_all <= t1)
            samples = t_all[sel]
            t_eval = samples if samples.size and np.isclose(samples[-1], t1, rtol=0, atol=1e-15) \
                else np.append(samples, t1)
            t_eval[-1] = t1
            sol = solve_ivp(system.rhs, (t0, t1), x, method=options.method, t_eval=t_eval,
                            rtol=options.rtol, atol=atol, max_step=options.max_step, **kw)
            if sol.status < 0 or sol.t.size != t_eval.size:
                raise NumericalError(f"integrator failed at t = {sol.t[-1] if sol.t.size else t0:.6g} s: "
                                     f"{sol.message}")
            nfev += int(sol.nfev)
            njev += int(sol.njev)
            x = sol.y[:, -1]
            keep = slice(0, samples.size)
            sol.t, sol.y = sol.t[keep], sol.y[:, keep]
            system.check_state(t1, x)
            if sol.t.size:
                ts.append(sol.t)
                xs.append(sol.y.T)
                if lost_time is None:
                    lost_time = contact_loss_time(system, sol.t, sol.y.T)
                    if lost_time is not None and options.on_contact_loss == "stop":
                        break
            if bar is not None:
                bar.update(t1 - t0)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - start
    t = np.concatenate(ts)
    X = np.vstack(xs)
    q, qd = X[:, :n], X[:, n:]
    return SimulationResult(t, q, qd, derive_channels(system, t, q, qd), nfev, njev, wall, interrupted,
                            lost_time is not None, lost_time, bool(system.contact.unilateral), {"method": options.method, "rtol": options.rtol})
