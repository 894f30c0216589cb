"""One parameter of the declarative schema (:mod:`brakesqueal.schema`, which re-exports it):
:class:`Param` with its kind, unit, default, bounds, doc and source, and what is derived from
it alone: validation, the scenario files' type coercion, the FMU variable's bounds and the
allowed values in words."""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import Any

from .errors import ParameterError, check_choice, check_count, check_nonnegative, check_positive, check_range

__all__ = ["Param", "KINDS"]

KINDS = ("real", "int", "bool", "choice", "str", "array")


@dataclass(frozen=True)
class Param:
    """One parameter.

    ``lo`` / ``hi`` bound a real, an int or every element of an array (``lo_open`` /
    ``hi_open``: that end excluded); ``sign`` ('positive' or 'nonnegative') states the sign
    rule the component checks first, with its own message ("must be > 0 m"), before the
    range; ``choices`` are the labels of a choice; ``length`` the fixed size of an array
    (None: any); ``source`` says where the bound comes from.
    """

    name: str
    default: Any
    unit: str = "-"
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False
    hi_open: bool = False
    kind: str = "real"
    doc: str = ""
    source: str = ""
    sign: str = ""
    choices: tuple = ()
    length: int | None = None

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"Param {self.name}: kind {self.kind!r} is not one of {KINDS}")
        if self.sign not in ("", "positive", "nonnegative"):
            raise ValueError(f"Param {self.name}: sign {self.sign!r}")

    @property
    def _unit_text(self) -> str:
        return "" if self.unit in ("-", "1") else self.unit

    @property
    def bounded(self) -> bool:
        return math.isfinite(self.lo) or math.isfinite(self.hi)

    def check(self, value: Any, key: str | None = None) -> Any:
        """``value`` validated (a real as float) or :class:`ParameterError` naming ``key``.

        Parameters
        ----------
        value : any
            The value to check.
        key : str, optional
            The name in the error (default: :attr:`name`).

        Returns
        -------
        any
            The value (reals as float, arrays as tuple).
        """
        key = key or self.name
        if self.kind == "real":
            return self._check_real(key, value)
        if self.kind == "int":
            return check_count(key, value, int(self.lo), int(self.hi))
        if self.kind == "bool":
            if not isinstance(value, bool):
                raise ParameterError(key, value, "must be true or false")
            return value
        if self.kind == "choice":
            return check_choice(key, value, tuple(self.choices))
        if self.kind == "str":
            if not isinstance(value, str):
                raise ParameterError(key, value, "must be a string")
            return value
        values = tuple(value)
        if self.length is not None and len(values) != self.length:
            raise ParameterError(key, value, f"needs {self.length} values")
        return tuple(self._check_real(f"{key}[{k}]", v) for k, v in enumerate(values))

    def _check_real(self, key: str, value: Any) -> float:
        if self.sign == "positive":
            x = check_positive(key, value, self._unit_text)
        elif self.sign == "nonnegative":
            x = check_nonnegative(key, value, self._unit_text)
        else:
            x = None
        if self.bounded or x is None:
            x = check_range(
                key, value, self.lo, self.hi, lo_open=self.lo_open, hi_open=self.hi_open, unit=self._unit_text
            )
        return x

    def coerce(self, key: str, value: Any) -> Any:
        """The TOML value ``value`` of scenario key ``key`` as this parameter's type (range not
        checked): a bool is not a number, an int not a bool, NaN and inf are refused."""
        if self.kind == "bool":
            if not isinstance(value, bool):
                raise ParameterError(key, value, "must be true or false")
            return value
        if self.kind == "int":
            if isinstance(value, bool) or not isinstance(value, int):
                raise ParameterError(key, value, "must be an integer")
            return value
        if self.kind == "real":
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(key, value, "must be a number")
            if not math.isfinite(value):
                raise ParameterError(key, value, "must be a finite number (not nan or inf)")
            return float(value)
        if self.kind in ("str", "choice"):
            if not isinstance(value, str):
                raise ParameterError(key, value, "must be a string")
            return value
        if not isinstance(value, list):
            raise ParameterError(key, value, "must be an array")
        for v in value:
            if isinstance(v, float) and not math.isfinite(v):
                raise ParameterError(key, value, "must hold finite numbers (not nan or inf)")
        return tuple(value)

    def fmi_bounds(self) -> tuple:
        """(min, max) of the FMU variable (None: unbounded): an open end moves to the next
        double inside (the next integer for an int; above 0: the smallest normal double,
        which :func:`~brakesqueal.errors.check_positive` also requires); a choice is coded
        1..n."""
        if self.kind == "choice":
            return 1, len(self.choices)
        if self.kind not in ("real", "int", "array"):
            return None, None
        lo, hi = self.lo, self.hi
        if self.sign == "positive" and not lo > 0.0:
            lo, lo_open = 0.0, True
        elif self.sign == "nonnegative" and not lo >= 0.0:
            lo, lo_open = 0.0, False
        else:
            lo_open = self.lo_open
        lo = lo if math.isfinite(lo) else None
        hi = hi if math.isfinite(hi) else None
        integer = self.kind == "int"
        if lo is not None:
            lo = (math.floor(lo) + 1 if lo_open else math.ceil(lo)) if integer else (_above(lo) if lo_open else lo)
        if hi is not None:
            hi = (
                (math.ceil(hi) - 1 if self.hi_open else math.floor(hi))
                if integer
                else (math.nextafter(hi, -math.inf) if self.hi_open else hi)
            )
        return lo, hi

    def range_text(self) -> str:
        """The allowed values in words, as the tables of ``scenarios/README.md`` print them."""
        if self.kind == "choice":
            return ", ".join(f"`{c}`" for c in self.choices)
        if self.kind in ("bool", "str"):
            return {"bool": "true / false", "str": "text"}[self.kind]
        if self.kind == "array" and not self.bounded and not self.sign:
            return "array"
        lo, hi, lo_open = self.lo, self.hi, self.lo_open
        if self.sign == "positive" and not lo > 0.0:
            lo, lo_open = 0.0, True
        elif self.sign == "nonnegative" and not lo >= 0.0:
            lo, lo_open = 0.0, False
        if not math.isfinite(lo) and not math.isfinite(hi):
            return "any finite"
        left = "(" if lo_open or not math.isfinite(lo) else "["
        right = ")" if self.hi_open or not math.isfinite(hi) else "]"
        return f"{left}{_g(lo)}, {_g(hi)}{right}"


def _g(x: float) -> str:
    return "-inf" if x == -math.inf else "inf" if x == math.inf else f"{x:g}"


def _above(x: float) -> float:
    """The smallest double > x that XML readers parse without underflow: next to 0 that is
    the smallest normal double (2.2e-308; the subnormal 5e-324 makes strtod set ERANGE)."""
    return sys.float_info.min if x == 0.0 else math.nextafter(x, math.inf)
