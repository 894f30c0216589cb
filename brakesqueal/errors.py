"""Exceptions raised by brakesqueal.

Every error about input names the parameter, its value and what is allowed, so
that a user (or an FMU host) can act on the message without reading code.
"""
from __future__ import annotations

import math
from typing import Any

__all__ = [
    "BrakeSquealError",
    "ParameterError",
    "NumericalError",
    "DataFileError",
    "check_positive",
    "check_nonnegative",
    "check_finite",
    "check_range",
    "check_choice",
]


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
    """Return ``value`` as a finite float or raise :class:`ParameterError`."""
    return _as_float(name, value)


def check_positive(name: str, value: Any, unit: str = "") -> float:
    """Return ``value`` as a float > 0 or raise :class:`ParameterError`."""
    x = _as_float(name, value)
    if x <= 0.0:
        raise ParameterError(name, value, f"must be > 0{(' ' + unit) if unit else ''}")
    return x


def check_nonnegative(name: str, value: Any, unit: str = "") -> float:
    """Return ``value`` as a float >= 0 or raise :class:`ParameterError`."""
    x = _as_float(name, value)
    if x < 0.0:
        raise ParameterError(name, value, f"must be >= 0{(' ' + unit) if unit else ''}")
    return x


def check_range(name: str, value: Any, lo: float, hi: float, *, lo_open: bool = False,
                hi_open: bool = False, unit: str = "") -> float:
    """Return ``value`` as a float in the interval [lo, hi] (ends open if asked)."""
    x = _as_float(name, value)
    bad = (x < lo or x > hi or (lo_open and x == lo) or (hi_open and x == hi))
    if bad:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        u = f" {unit}" if unit else ""
        raise ParameterError(name, value, f"must lie in {left}{lo:g}, {hi:g}{right}{u}")
    return x


def check_choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of ``choices`` or raise :class:`ParameterError`."""
    if value not in choices:
        raise ParameterError(name, value, "must be one of " + ", ".join(repr(c) for c in choices))
    return value
