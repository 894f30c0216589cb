"""A sampled nonlinear run with the fast solver (:class:`.stepper.PinOnDiscStepper`).

The run is cut into ``options.chunks`` pieces for the progress bar; Ctrl-C returns what was
done (``interrupted``); a non-finite state or an unsolvable contact step raises
:class:`~brakesqueal.errors.NumericalError`. With ``options.checkpoint_dir`` the run saves a
checkpoint after every chunk (:mod:`.checkpoint`) and ``options.resume`` continues from it. The internal step h0 is the largest divisor of
the sample interval not above ``options.fast.max_step``.
"""
from __future__ import annotations

import time

import numpy as np

from .checkpoint import Checkpoint, fingerprint
from .pin_on_disc import PinOnDisc
from .results import SimulationOptions, SimulationResult, derive_channels
from .stepper import PinOnDiscStepper

__all__ = ["simulate_fast", "contact_loss_time", "progress_bar"]


def contact_loss_time(system: PinOnDisc, t: np.ndarray, X: np.ndarray) -> float | None:
    """First sample time at which a node's spring-damper force is negative (tension, or
    the node has left the disc), or None."""
    n = system.n
    P = system.kn * (X[:, :n] @ system.Wn.T) + system.cn * (X[:, n:] @ system.Wn.T)
    bad = np.any(P < 0, axis=1)
    return float(t[np.argmax(bad)]) if np.any(bad) else None


def simulate_fast(system: PinOnDisc, options: SimulationOptions, x0: np.ndarray,
                  friction_scale: float = 1.0) -> SimulationResult:
    """Integrate from x0 over ``options.stop_time`` with the compiled kernel."""
    n = system.n
    dt = 1.0 / options.sample_rate
    n_samples = int(round(options.stop_time * options.sample_rate)) + 1
    t_all = np.arange(n_samples) * dt
    fast = options.fast
    stepper = PinOnDiscStepper(system, fast, h0=PinOnDiscStepper.step_for(dt, fast.max_step),
                               speed=system.drive.speed(0.0), friction_scale=friction_scale)
    stepper.set_state(x0, 0.0)
    speeds = np.array([system.drive.speed(t) for t in t_all])
    angles = np.array([system.drive.angle(t) for t in t_all])
    loads = np.full(n_samples, system.static_load)
    edges = np.unique(np.linspace(0, n_samples - 1, options.chunks + 1).round().astype(int))
    X, done, lost, ckpt = _start(stepper, options, x0, n_samples)
    bar = progress_bar(options, "fast")
    if bar is not None and done:
        bar.update(t_all[done])
    interrupted = False
    start = time.perf_counter()
    try:
        for i1 in edges[1:]:
            if i1 <= done:
                continue
            i0 = done
            X[i0 + 1:i1 + 1] = stepper.run(dt, speeds[i0:i1 + 1], loads[i0:i1 + 1], angles[i0:i1 + 1])
            done = i1
            if lost is None:
                lost = contact_loss_time(system, t_all[i0:i1 + 1], X[i0:i1 + 1])
            if ckpt is not None:
                ckpt.save(X, done, stepper.get_state(), lost)
            if lost is not None and options.on_contact_loss == "stop":
                break
            if bar is not None:
                bar.update(t_all[i1] - t_all[i0])
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - start
    t, X = t_all[:done + 1], np.array(X[:done + 1])
    if ckpt is not None and not interrupted:
        ckpt.remove()
    q, qd = X[:, :n], X[:, n:]
    channels = derive_channels(system, t, q, qd, friction_scale)
    return SimulationResult(t, q, qd, channels, 0, 0, wall, interrupted, lost is not None, lost,
                            stepper.unilateral, {**stepper.stats, "max_step_s": stepper.h0,
                                                 "min_step_s": stepper.h_min})


def _start(stepper: PinOnDiscStepper, options: SimulationOptions, x0: np.ndarray, n_samples: int):
    """States array, samples done, contact-loss time and checkpoint (None without one)."""
    shape = (n_samples, x0.size)
    if options.checkpoint_dir is None:
        X = np.empty(shape)
        X[0] = x0
        return X, 0, None, None
    ckpt = Checkpoint(options.checkpoint_dir, fingerprint(stepper._arrays, x0, options), shape)
    X, saved = ckpt.states(options.resume)
    if saved is None:
        X[0] = x0
        return X, 0, None, ckpt
    stepper.restore(saved["solver_state"])
    return X, saved["done"], saved["contact_lost_time"], ckpt


def progress_bar(options: SimulationOptions, desc: str):
    """A tqdm bar over simulated time, or None."""
    if not options.progress:
        return None
    from tqdm import tqdm
    return tqdm(total=options.stop_time, unit="s(sim)", desc=desc, bar_format=
                "{l_bar}{bar}| {n:.4f}/{total:.4f} s [{elapsed}<{remaining}]")
