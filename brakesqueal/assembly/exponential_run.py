"""A sampled nonlinear run with the exponential solver (:class:`.stepper.PinOnDiscStepper`).

The name says the method: an exponential integrator. The linear modal part of eq. (5.3), with
the contact's springs and dampers, is stepped exactly by its matrix exponential with inputs
linear over the step (first-order-hold propagators, x1 = Phi x0 + Gs g0 + Ge g1); the nodal
contact and friction forces are solved at the end of each step by Newton (``_kernel.c``).
``[simulation] solver = "exponential"`` selects it (the former name "fast" is refused,
:mod:`.results`); docs/exponential_solver.md.

The run is cut into ``options.chunks`` pieces for the progress bar; Ctrl-C returns what was
done (``interrupted``). Numerical trouble stops the run at the step it happens and raises
:class:`~brakesqueal.errors.RunStopped` carrying the result up to the last good sample
(``partial``), the time, the last good state's norm and the status: 'diverged' for a
non-finite state (the kernel refuses the step) or a runaway one (:class:`DivergenceGuard`,
checked on every sample), 'failed' for an unsolvable contact step or a non-finite input.
The kernel writes every sample before the interval in which it fails (:class:`.stepper.KernelStop`),
so every good sample is kept. With ``options.checkpoint_dir`` the run
saves a checkpoint after every chunk (:mod:`.checkpoint`) and ``options.resume`` continues from
it. The internal step h0 is the largest divisor of the sample interval not above
``options.exponential.max_step``.
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import RunStopped
from .checkpoint import Checkpoint, fingerprint
from .pin_on_disc import PinOnDisc
from .results import SimulationOptions, SimulationResult, derive_channels
from .stepper import KernelStop, PinOnDiscStepper

__all__ = ["simulate_exponential", "contact_loss_time", "progress_bar", "DivergenceGuard", "DIVERGENCE_ENERGY_J"]

#: vibration energy [J] above which a run counts as diverged (a 1 kg body at 45 m/s)
DIVERGENCE_ENERGY_J = 1e3


def contact_loss_time(system: PinOnDisc, t: np.ndarray, X: np.ndarray) -> float | None:
    """First sample time at which a node's spring-damper force k_n delta + c_n delta' is negative
    (tension, or the node has left the disc).

    Parameters
    ----------
    system : PinOnDisc
        The model (its nodal normal rows ``Wn``, ``kn``, ``cn``).
    t : numpy.ndarray
        Sample times [s], shape (samples,).
    X : numpy.ndarray
        States [q, q'] at those times, shape (samples, 2 n).

    Returns
    -------
    float or None
        The first such time [s], or None if every node pushes at every sample.
    """
    n = system.n
    P = system.kn * (X[:, :n] @ system.Wn.T) + system.cn * (X[:, n:] @ system.Wn.T)
    bad = np.any(P < 0, axis=1)
    return float(t[np.argmax(bad)]) if np.any(bad) else None


def simulate_exponential(
    system: PinOnDisc, options: SimulationOptions, x0: np.ndarray, friction_scale: float = 1.0
) -> SimulationResult:
    """Integrate eq. (5.3) from x0 over ``options.stop_time`` with the compiled kernel (module notes).

    Parameters
    ----------
    system : PinOnDisc
        The model (mass-normalised modes).
    options : SimulationOptions
        Stop time, sample rate, chunks, progress bar, checkpoint and ``options.exponential``
        (the kernel's settings, :class:`~brakesqueal.assembly.stepper_options.StepperOptions`).
    x0 : numpy.ndarray
        Initial state [q, q'], shape (2 n,).
    friction_scale : float, optional
        Factor on the friction coefficient (1: the model's law).

    Returns
    -------
    SimulationResult
        The samples, derived channels and the kernel's statistics (``solver_stats``).

    Raises
    ------
    RunStopped
        On numerical trouble, with the result up to the last good sample.
    """
    dt = 1.0 / options.sample_rate
    n_samples = int(round(options.stop_time * options.sample_rate)) + 1
    t_all = np.arange(n_samples) * dt
    settings = options.exponential
    stepper = PinOnDiscStepper(
        system,
        settings,
        h0=PinOnDiscStepper.step_for(dt, settings.max_step),
        speed=system.drive.speed(0.0),
        friction_scale=friction_scale,
    )
    stepper.set_state(x0, 0.0)
    inputs = (
        np.array([system.drive.speed(t) for t in t_all]),
        np.full(n_samples, system.static_load),
        np.array([system.drive.angle(t) for t in t_all]),
    )  # speeds, loads, angles
    edges = np.unique(np.linspace(0, n_samples - 1, options.chunks + 1).round().astype(int))
    X, done, lost, ckpt = _start(stepper, options, x0, n_samples)
    chunk = _Chunks(stepper, DivergenceGuard(system), X, t_all, inputs, dt)
    stop = None
    bar = progress_bar(options.progress, "exponential", n_samples - 1, dt)
    if bar is not None and done:
        bar.update(done)
    interrupted = False
    start = time.perf_counter()
    try:
        for i1 in edges[1:]:
            if i1 <= done:
                continue
            i0 = done
            done, stop = chunk.advance(i0, i1)
            if lost is None:
                lost = contact_loss_time(system, t_all[i0 : done + 1], X[i0 : done + 1])
            if stop is not None:
                break
            if ckpt is not None:
                ckpt.save(X, done, stepper.get_state(), lost)
            if lost is not None and options.on_contact_loss == "stop":
                break
            if bar is not None:
                bar.update(done - i0)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - start
    t, X = t_all[: done + 1], np.array(X[: done + 1])  # a copy: X may map the checkpoint's file
    if ckpt is not None and not interrupted and stop is None:
        ckpt.remove()
    return _finish(system, stepper, t, X, (wall, interrupted, lost), stop, friction_scale)


class _Chunks:
    """Advances the stepper over chunks of the sample grid into the states array, with the
    input and divergence checks."""

    def __init__(
        self,
        stepper: PinOnDiscStepper,
        guard: "DivergenceGuard",
        X: np.ndarray,
        t_all: np.ndarray,
        inputs: tuple,
        dt: float,
    ):
        self.stepper, self.guard, self.X, self.t_all, self.inputs, self.dt = stepper, guard, X, t_all, inputs, dt
        self.bad_input = _first_bad_input(*inputs)

    def advance(self, i0: int, i1: int) -> tuple:
        """Samples i0 + 1 .. i1 written; the last good sample and the stop (None, or (status,
        time, reason))."""
        stepper, X, t_all, stop = self.stepper, self.X, self.t_all, None
        if self.bad_input is not None and self.bad_input <= i1:
            i1 = max(self.bad_input - 1, i0)
            t_bad = t_all[self.bad_input]
            stop = (
                "failed",
                t_bad,
                f"the drive speed, angle or load is not finite at t = {t_bad:.6g} s (an input of the run)",
            )
        speeds, loads, angles = (u[i0 : i1 + 1] for u in self.inputs)
        try:
            if i1 > i0:
                stepper.run(self.dt, speeds, loads, angles, out=X[i0 + 1 : i1 + 1])
        except KernelStop as exc:  # the samples before the failing interval are written
            i1 = i0 + exc.completed
            runaway = exc.status == "diverged" or self.guard.first_runaway(stepper.x[None, :]) is not None
            stop = ("diverged" if runaway else "failed", stepper.t, str(exc))
        k = self.guard.first_runaway(X[i0 + 1 : i1 + 1])
        if k is not None:
            i1 = i0 + k
            stop = ("diverged", t_all[i1 + 1], self.guard.reason(X[i1 + 1]))
        return i1, stop


def _finish(
    system: PinOnDisc,
    stepper: PinOnDiscStepper,
    t: np.ndarray,
    X: np.ndarray,
    run: tuple,
    stop: tuple | None,
    friction_scale: float,
) -> SimulationResult:
    """The result of the samples ``t``, ``X`` (``run``: wall time, interrupted, contact-loss
    time); :class:`~brakesqueal.errors.RunStopped` carrying it if the run stopped."""
    wall, interrupted, lost = run
    n = system.n
    q, qd = X[:, :n], X[:, n:]
    channels = derive_channels(system, t, q, qd, friction_scale)
    stats = {**stepper.stats, "max_step_s": stepper.h0, "min_step_s": stepper.h_min}
    result = SimulationResult(
        t, q, qd, channels, 0, 0, wall, interrupted, lost is not None, lost, stepper.unilateral, stats
    )
    if stop is not None:
        status, t_fail, reason = stop
        raise RunStopped(status, t_fail, float(np.linalg.norm(X[-1])), reason, result, float(t[-1]))
    return result


def _first_bad_input(*inputs: np.ndarray) -> int | None:
    """First sample at which an input (speed, angle, load) is not finite, or None."""
    bad = ~np.all(np.isfinite(np.vstack(inputs)), axis=0)
    return int(np.argmax(bad)) if np.any(bad) else None


class DivergenceGuard:
    """Runaway test of sampled states: not finite, or a vibration energy
    1/2 (q'^T q' + q^T K_s q) (mass-normalised modes, K_s the symmetric structural stiffness)
    above :data:`DIVERGENCE_ENERGY_J`, far outside the linear-elastic model."""

    def __init__(self, system: PinOnDisc):
        _, _, K = system.structural_matrices(0.0)
        self.K = np.abs(0.5 * (K + K.T))
        self.n = system.n

    def energy(self, X: np.ndarray) -> np.ndarray:
        q, qd = X[:, : self.n], X[:, self.n :]
        # (q K) . q row by row: one BLAS product (a three-operand einsum loops naively: 25x slower)
        return 0.5 * (np.einsum("ij,ij->i", qd, qd) + np.einsum("ij,ij->i", q @ self.K, q))

    def first_runaway(self, X: np.ndarray) -> int | None:
        """Index of the first bad row of X, or None."""
        if X.shape[0] == 0:
            return None
        with np.errstate(all="ignore"):
            bad = ~np.all(np.isfinite(X), axis=1) | ~(self.energy(X) <= DIVERGENCE_ENERGY_J)
        return int(np.argmax(bad)) if np.any(bad) else None

    def reason(self, x: np.ndarray) -> str:
        if not np.all(np.isfinite(x)):
            return "non-finite state (the integration diverged)"
        with np.errstate(all="ignore"):
            e = float(self.energy(x[None, :])[0])
        return f"vibration energy {e:.3g} J above the divergence limit {DIVERGENCE_ENERGY_J:g} J (the state runs away)"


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


def progress_bar(enabled: bool, desc: str, steps: int, step: float):
    """A tqdm bar over simulated time, counted in whole steps, or None.

    Parameters
    ----------
    enabled : bool
        False: no bar (None).
    desc : str
        The bar's label.
    steps : int
        The steps of the whole run (the bar's total).
    step : float
        Simulated time of one step [s]: the bar shows counts times ``step``.

    Returns
    -------
    tqdm.tqdm or None
        Update it with whole steps: integer counts end exactly at the total (float times
        summed step by step overshoot it by round-off: tqdm's "clamping frac" warning and a
        negative remaining time at the end).
    """
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(
        total=int(steps),
        unit="s(sim)",
        unit_scale=float(step),
        desc=desc,
        bar_format="{l_bar}{bar}| {n:.4f}/{total:.4f} s [{elapsed}<{remaining}]",
    )
