"""Helpers of tests/test_modelica.py: run the BrakeSqueal Modelica library under rumoca and
solve the same models with the Python components."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from brakesqueal._linalg import first_order
from brakesqueal.assembly.results import derive_channels

__all__ = [
    "LIBRARY",
    "RTOL",
    "simulate",
    "compile_model",
    "python_nonlinear",
    "python_linear_impulse",
    "matrix_pencil",
    "SMALL_SCENARIO",
]

LIBRARY = Path(__file__).resolve().parents[1] / "modelica"
# rumoca's default tolerances are loose. With the pin and disc modes up to 20 kHz
# rtol 1e-9 is not enough: the first 0.1 ms of the default scenario (3 nodes) is off by 2e-3 of
# the peak disc velocity at 1e-9 and agrees to 4e-9 at 1e-11 (same CPU time)
RTOL = 1e-11
# the default-run cross-check: the default scenario with the modes below 3 kHz (7 disc, 5 pin
# modes) and 3 contact nodes, so that one rumoca run takes seconds, not minutes; a1 differs
# from the law's default so that a friction law the example failed to pass on shows
SMALL_SCENARIO = """name = "small_tuned"
description = "Fig. 5.5 system with the disc and pin modes below 3 kHz and 3 contact nodes"
[disc]
max_frequency = 3000.0
{disc_extra}
[pin]
max_frequency = 3000.0
[contact]
nodes = 3
[contact.friction]
a1 = 0.025
[simulation]
stop_time = 0.001
"""


def _session(roots):
    import rumoca

    return rumoca.Session(roots=[str(LIBRARY)] + [str(r) for r in roots])


def compile_model(path, model: str, roots=()):
    """Compile ``model`` from ``path`` with the library (and ``roots``) on the path."""
    return _session(roots).load(str(path), model=model)


def simulate(path, model: str, stop_time: float, dt: float, roots=()):
    """(result, cpu seconds) of a rumoca run with rtol = RTOL (the experiment annotation is
    ignored by rumoca, so the stop time is passed)."""
    import rumoca

    t0 = time.process_time()
    m = compile_model(path, model, roots)
    r = m.simulate(t=(0.0, stop_time), dt=dt, config=rumoca.SimConfig(rtol=RTOL, atol=1e-14))
    return r, time.process_time() - t0


def python_nonlinear(system, x0, t):
    """Channels of eq. (5.3) (PinOnDisc.rhs, the Python monolithic model) at times t,
    Radau with the analytic Jacobian at rtol 1e-10."""
    sol = solve_ivp(
        system.rhs, (0.0, float(t[-1])), x0, method="Radau", jac=system.jacobian, t_eval=t, rtol=1e-10, atol=1e-15
    )
    n = system.n
    ch = derive_channels(system, sol.t, sol.y[:n].T, sol.y[n:].T)
    ch["disc_modal_velocity"] = sol.y[n : n + system.nd].T
    return ch


def python_linear_impulse(system, mu, dq0, t):
    """Exact (modal: eigenvectors of A) response of the linear model eq. (4.18) + rotation terms
    at the drive speed, x(t) = V exp(Lambda t) V^-1 x0 at the given times, from x0 = [0, dq0]."""
    A = first_order(*system.linear_matrices(mu, speed=system.drive.speed(0.0)))
    x0 = np.concatenate([np.zeros(system.n), dq0])
    lam, V = np.linalg.eig(A)
    c = np.linalg.solve(V, x0)
    x = np.real((V[None, :, :] * (np.exp(np.outer(t, lam)) * c)[:, None, :]).sum(axis=2))
    return x[:, : system.n], x[:, system.n :]


def matrix_pencil(y, dt: float, order: int) -> np.ndarray:
    """Continuous-time poles of a sum of ``order`` damped exponentials sampled at dt
    (matrix-pencil method, Hua and Sarkar 1990)."""
    y = np.asarray(y, float)
    L = y.size // 2
    H = np.array([y[i : i + L + 1] for i in range(y.size - L)])
    _, _, vh = np.linalg.svd(H, full_matrices=False)
    V = vh[:order].T
    z = np.linalg.eigvals(np.linalg.pinv(V[:-1]) @ V[1:])
    return np.log(z.astype(complex)) / dt
