"""Exceptions raised by brakesqueal.

Every error about input names the parameter, its value and what is allowed, so
that a user (or an FMU host) can act on the message without reading code.
"""

from __future__ import annotations

import math
import os
import sys
from typing import Any

__all__ = [
    "BrakeSquealError",
    "ParameterError",
    "NumericalError",
    "DataFileError",
    "RunStopped",
    "check_positive",
    "check_nonnegative",
    "check_finite",
    "check_range",
    "check_choice",
    "check_count",
    "memory_limit",
    "check_memory",
    "MAX_MODES",
    "LENGTH_RANGE",
    "YOUNGS_MODULUS_RANGE",
    "DENSITY_RANGE",
    "FINITE",
]

# Guard against work that would not finish: a modal body may hold at most this many
# modes below its max_frequency (the plate's root search costs ~4 s per 30 modes here, so the
# cap is a few minutes; the exponential solver holds at most 256 modes in all).
MAX_MODES = 1000
# Stated ranges shared by the disc and the pin (declared once here; the parameter schema,
# brakesqueal.schema, puts them in the plate and beam tables, whence the FMUs' min / max):
LENGTH_RANGE = (1e-6, 10.0)  # body dimensions [m], a micrometre to ten metres (scope guard:
#                              E h^3 and 1 / le^3 of the plate and beam stay inside double range)
YOUNGS_MODULUS_RANGE = (1e5, 1.2e12)  # [Pa]: softer than rubber is no structural solid; nothing
#                                       is stiffer than diamond (1.05-1.2 TPa)
DENSITY_RANGE = (1.0, 23000.0)  # [kg/m^3]: aerogel to osmium (22590)
# the range of an FMU input for which every finite value is valid (forces, motions, modal states,
# rates): [-DBL_MAX, DBL_MAX] holds exactly the finite doubles, so NaN and +-inf are outside it
FINITE = (-sys.float_info.max, sys.float_info.max)


class BrakeSquealError(Exception):
    """Base class of all errors raised on purpose by this package."""


class ParameterError(BrakeSquealError, ValueError):
    """An input parameter is missing, of the wrong type or out of range."""

    def __init__(self, name: str, value: Any, allowed: str):
        self.name = name
        self.value = value
        self.allowed = allowed
        super().__init__(f"{name} = {value!r} is invalid: {allowed}")


class DataFileError(ParameterError):
    """A data file (UFF, .mat/.npz model, SSP package) is damaged or not usable: names the
    file, the dataset (or entry) and what is wrong; ``value`` holds the offending value."""

    def __init__(self, path: Any, dataset: str, problem: str, value: Any = None):
        self.path, self.dataset, self.problem = str(path), dataset, problem
        BrakeSquealError.__init__(self, f"{path}: {dataset}: {problem}")
        self.name, self.value, self.allowed = f"{path}: {dataset}", value, problem


class NumericalError(BrakeSquealError, RuntimeError):
    """The numerical solution failed (NaN, divergence, solver failure)."""


class RunStopped(NumericalError):
    """A time integration stopped on numerical trouble (``status`` 'diverged': a non-finite
    or runaway state; 'failed': the solver found no solution) at ``time`` [s] with the
    last good state's norm ``state_norm``; ``partial`` holds the results up to the last
    good output sample (never the bad step), ``reason`` the solver's words."""

    def __init__(
        self,
        status: str,
        time: float,
        state_norm: float,
        reason: str,
        partial: Any = None,
        last_good_time: float | None = None,
    ):
        self.status, self.time, self.state_norm, self.reason = status, float(time), float(state_norm), reason
        self.partial, self.last_good_time = partial, last_good_time
        good = "" if last_good_time is None else f"; output kept up to t = {last_good_time:.6g} s"
        super().__init__(
            f"run {status} at t = {time:.6g} s (norm of the last good state {state_norm:.3g}): {reason}{good}"
        )

    def report(self) -> dict:
        """The summary entries of the stop."""
        return {
            "status": self.status,
            "failure_time_s": self.time,
            "state_norm": self.state_norm,
            "failure_reason": self.reason,
            "last_good_time_s": self.last_good_time,
        }


def _as_float(name: str, value: Any) -> float:
    if isinstance(value, bool):
        raise ParameterError(name, value, "expected a real number, got a boolean")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, value, "expected a real number") from None
    if not math.isfinite(x):
        raise ParameterError(name, value, "must be a finite real number (not NaN or inf)")
    return x


def check_finite(name: str, value: Any) -> float:
    """Return ``value`` as a finite float or raise :class:`ParameterError`.

    Parameters
    ----------
    name : str
        The parameter's name as the user wrote it (dotted scenario key or FMU variable).
    value : Any
        The value given.

    Returns
    -------
    float
    """
    return _as_float(name, value)


def check_positive(name: str, value: Any, unit: str = "") -> float:
    """Return ``value`` as a float > 0 or raise :class:`ParameterError`. A subnormal value
    (below the smallest normal double, 2.2e-308) is refused as well: the FMUs declare that
    double as the min of such a parameter (schema.Param.fmi_bounds), and both must agree.

    Parameters
    ----------
    name : str
        The parameter's name as the user wrote it (dotted scenario key or FMU variable).
    value : Any
        The value given.
    unit : str
        Unit named in the message.

    Returns
    -------
    float
    """
    x = _as_float(name, value)
    if x <= 0.0:
        raise ParameterError(name, value, f"must be > 0{(' ' + unit) if unit else ''}")
    if x < sys.float_info.min:
        raise ParameterError(
            name, value, f"must be > 0{(' ' + unit) if unit else ''} and a normal double (>= {sys.float_info.min:.17g})"
        )
    return x


def check_nonnegative(name: str, value: Any, unit: str = "") -> float:
    """Return ``value`` as a float >= 0 or raise :class:`ParameterError`.

    Parameters
    ----------
    name : str
        The parameter's name as the user wrote it (dotted scenario key or FMU variable).
    value : Any
        The value given.
    unit : str
        Unit named in the message.

    Returns
    -------
    float
    """
    x = _as_float(name, value)
    if x < 0.0:
        raise ParameterError(name, value, f"must be >= 0{(' ' + unit) if unit else ''}")
    return x


def check_range(
    name: str, value: Any, lo: float, hi: float, *, lo_open: bool = False, hi_open: bool = False, unit: str = ""
) -> float:
    """Return ``value`` as a float in the interval [lo, hi] or raise :class:`ParameterError`.

    Parameters
    ----------
    name : str
        The parameter's name as the user wrote it (dotted scenario key or FMU variable).
    value : Any
        The value given.
    lo, hi : float
        The interval's ends.
    lo_open, hi_open : bool
        Exclude that end.
    unit : str
        Unit named in the message.

    Returns
    -------
    float
    """
    x = _as_float(name, value)
    bad = x < lo or x > hi or (lo_open and x == lo) or (hi_open and x == hi)
    if bad:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        u = f" {unit}" if unit else ""
        raise ParameterError(name, value, f"must lie in {left}{lo:g}, {hi:g}{right}{u}")
    return x


def check_choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of ``choices`` or raise :class:`ParameterError`.

    Parameters
    ----------
    name : str
        The parameter's name as the user wrote it (dotted scenario key or FMU variable).
    value : Any
        The value given.
    choices : tuple of str
        The allowed values, listed in the message.

    Returns
    -------
    str
    """
    if value not in choices:
        raise ParameterError(name, value, "must be one of " + ", ".join(repr(c) for c in choices))
    return value


def check_count(name: str, value: Any, lo: int, hi: int) -> int:
    """Return ``value`` if it is an integer in [lo, hi] (not a bool) or raise
    :class:`ParameterError`.

    Parameters
    ----------
    name : str
        The parameter's name as the user wrote it (dotted scenario key or FMU variable).
    value : Any
        The value given.
    lo, hi : int
        The allowed range (inclusive).

    Returns
    -------
    int
    """
    if isinstance(value, bool) or not isinstance(value, int):
        raise ParameterError(name, value, f"must be an integer in [{lo}, {hi}]")
    check_range(name, value, lo, hi)
    return value


def memory_limit() -> int:
    """Bytes one model allocation may take: ``BRAKESQUEAL_MEMORY_LIMIT`` (bytes) if set, else
    half the physical memory (Linux sysconf; 4 GiB where unknown)."""
    env = os.environ.get("BRAKESQUEAL_MEMORY_LIMIT", "")
    if env.strip():
        return int(float(env))
    try:
        return int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")) // 2
    except (AttributeError, OSError, ValueError):
        return 4 << 30


def _size(nbytes: float) -> str:
    for unit, f in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if nbytes >= f:
            return f"{nbytes / f:.3g} {unit}"
    return f"{nbytes:.3g} B"


def check_memory(name: str, value: Any, nbytes: float, allowed: str) -> None:
    """Refuse ``value`` of ``name`` before an allocation of ``nbytes`` that exceeds
    :func:`memory_limit`.

    Parameters
    ----------
    name : str
        The parameter's name as the user wrote it (dotted scenario key or FMU variable).
    value : Any
        The value given.
    nbytes : float
        The allocation the value would cause [bytes].
    allowed : str
        The valid range, stated in the message.

    Raises
    ------
    ParameterError
        Where ``nbytes`` exceeds the limit.
    """
    limit = memory_limit()
    if not nbytes <= limit:
        raise ParameterError(
            name,
            value,
            f"{allowed} (would need {_size(nbytes)} of memory, "
            f"more than the {_size(limit)} allowed; BRAKESQUEAL_MEMORY_LIMIT)",
        )
