"""Checkpoints of long exponential-solver runs: interrupt, then resume where the run stopped.

The sampled states go into ``DIR/checkpoint_states.npy`` (a memory-mapped .npy file filled
chunk by chunk, so a 15 s run at 20 kHz does not rewrite its 200 MB per chunk) and the solver's
internal state, the number of samples done and the contact-loss time into
``DIR/checkpoint.npz`` (written to a temporary file and renamed, so an interruption never leaves
half a checkpoint). A checkpoint carries a fingerprint of the model (the kernel's arrays), the
start state and the options; resuming with anything else is refused. Both files are removed when
the run completes.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import fields
from pathlib import Path

import numpy as np

from ..errors import ParameterError

__all__ = ["Checkpoint", "fingerprint"]

_RUNTIME = {"progress", "checkpoint_dir", "resume", "chunks"}  # options that do not change the result


def fingerprint(arrays: dict, x0: np.ndarray, options) -> str:
    """sha256 over the kernel's model arrays, the start state and the result-relevant options.

    Parameters
    ----------
    arrays : dict
        The kernel model's arrays by field name (``PinOnDiscStepper._arrays``).
    x0 : numpy.ndarray
        The start state [q, q'].
    options : dataclass
        The run's options; those in ``_RUNTIME`` (progress, checkpoint folder, resume, chunks) do
        not enter.

    Returns
    -------
    str
        The hex digest.
    """
    h = hashlib.sha256()
    for name in sorted(arrays):
        h.update(name.encode())
        h.update(np.ascontiguousarray(arrays[name]).tobytes())
    h.update(np.ascontiguousarray(x0, float).tobytes())
    h.update(repr([(f.name, getattr(options, f.name)) for f in fields(options) if f.name not in _RUNTIME]).encode())
    return h.hexdigest()


class Checkpoint:
    """The checkpoint files of one run in ``directory``."""

    def __init__(self, directory: str | os.PathLike, key: str, shape: tuple[int, int]):
        self.dir = Path(directory)
        self.key, self.shape = key, tuple(int(s) for s in shape)
        self.meta_path = self.dir / "checkpoint.npz"
        self.states_path = self.dir / "checkpoint_states.npy"

    def states(self, resume: bool) -> tuple[np.ndarray, dict | None]:
        """The states array (memory-mapped) and, when resuming, the saved progress.

        Parameters
        ----------
        resume : bool
            Continue from the checkpoint in the folder if there is one (ParameterError if it is of
            another run); False: start afresh.

        Returns
        -------
        tuple
            (states, progress): the memory-mapped states array of ``shape`` and the saved
            ``{"done", "solver_state", "contact_lost_time"}``, or None for a fresh start.
        """
        self.dir.mkdir(parents=True, exist_ok=True)
        if resume and self.meta_path.exists():
            with np.load(self.meta_path, allow_pickle=False) as f:
                saved = {k: f[k] for k in f.files}
            if str(saved["key"]) != self.key or tuple(saved["shape"]) != self.shape:
                raise ParameterError(
                    "resume",
                    str(self.dir),
                    "the checkpoint there is from another scenario, start state or solver "
                    "settings; run without --resume (or into a new folder) to start afresh",
                )
            X = np.lib.format.open_memmap(self.states_path, mode="r+")
            lost = float(saved["contact_lost_time"])
            return X, {
                "done": int(saved["done"]),
                "solver_state": saved["solver_state"].tobytes(),
                "contact_lost_time": None if np.isnan(lost) else lost,
            }
        X = np.lib.format.open_memmap(self.states_path, mode="w+", dtype=float, shape=self.shape)
        return X, None

    def save(self, X: np.ndarray, done: int, solver_state: bytes, contact_lost_time: float | None) -> None:
        """Record that samples 0..done of X are final and the solver state after sample ``done``.

        Parameters
        ----------
        X : numpy.ndarray
            The memory-mapped states (flushed first).
        done : int
            Samples final.
        solver_state : bytes
            The stepper's state after them (``PinOnDiscStepper.get_state``).
        contact_lost_time : float or None
            When contact was first lost [s] (None: not yet).
        """
        X.flush()
        tmp = self.meta_path.with_name("checkpoint.tmp.npz")
        np.savez(
            tmp,
            key=np.array(self.key),
            shape=np.array(self.shape),
            done=np.array(done),
            solver_state=np.frombuffer(solver_state, dtype=np.uint8),
            contact_lost_time=np.array(np.nan if contact_lost_time is None else contact_lost_time),
        )
        os.replace(tmp, self.meta_path)

    def remove(self) -> None:
        """Delete the checkpoint files and the folder if that leaves it empty (the run completed)."""
        for p in (self.meta_path, self.states_path):
            p.unlink(missing_ok=True)
        if self.dir.exists() and not any(self.dir.iterdir()):
            self.dir.rmdir()
