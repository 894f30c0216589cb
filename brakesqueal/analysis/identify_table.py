"""Thesis Table 7.1 (Sec. 7.3): the measured natural frequencies and damping of the (2,0)c and
(3,0)c dominated modes of the pin-on-disc system at rest, per static load, as the package data
file ``brakesqueal/data/table7_1.csv`` holds them (values as printed in the thesis)."""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from ..errors import ParameterError, check_positive

__all__ = ["Table71Row", "load_table7_1", "TABLE_7_1"]


@dataclass(frozen=True)
class Table71Row:
    """One line of thesis Table 7.1. Damping in % of critical, as printed."""

    static_load: float  # [N]
    f20_hz: float  # (2,0) cosine mode natural frequency
    damping20_pct: float  # its "structural damping (% critical damping)"
    f30_hz: float
    damping30_pct: float

    @property
    def zeta20(self) -> float:
        """Viscous damping ratio of the (2,0)c mode (percent / 100)."""
        return self.damping20_pct / 100.0

    @property
    def zeta30(self) -> float:
        return self.damping30_pct / 100.0


def load_table7_1(source=None) -> tuple[Table71Row, ...]:
    """Rows of a Table 7.1 CSV (default: the package's ``data/table7_1.csv``); lines
    starting with '#' are comments; columns static_load_N, f20_Hz,
    damping20_pct_critical, f30_Hz, damping30_pct_critical.

    Parameters
    ----------
    source : str, os.PathLike or None
        The CSV file (None: the package's).

    Returns
    -------
    tuple of Table71Row
        Static load [N], f20 [Hz], damping20 [% critical], f30 [Hz], damping30 [% critical].

    Raises
    ------
    ParameterError
        Other columns, or a value that is not a number > 0.
    FileNotFoundError
        The package data is not installed.
    """
    if source is None:
        res = resources.files("brakesqueal.data").joinpath("table7_1.csv")
        if not res.is_file():
            raise FileNotFoundError(
                "brakesqueal/data/table7_1.csv is not installed: the package data must be "
                "listed in pyproject.toml ([tool.setuptools.package-data])"
            )
        text = res.read_text(encoding="utf-8")
    else:
        text = Path(source).read_text(encoding="utf-8")
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    cols = ("static_load_N", "f20_Hz", "damping20_pct_critical", "f30_Hz", "damping30_pct_critical")
    reader = csv.DictReader(io.StringIO("\n".join(lines)))
    if tuple(reader.fieldnames or ()) != cols:
        raise ParameterError("table7_1.columns", reader.fieldnames, "must be " + ", ".join(cols))
    rows = []
    for i, rec in enumerate(reader):
        try:
            vals = [float(rec[c]) for c in cols]
        except (TypeError, ValueError):
            raise ParameterError(f"table7_1.row[{i}]", rec, "must hold five numbers") from None
        for c, v in zip(cols, vals):
            check_positive(f"table7_1.row[{i}].{c}", v)
        rows.append(Table71Row(*vals))
    return tuple(rows)


#: thesis Table 7.1 (Sec. 7.3), from ``brakesqueal/data/table7_1.csv``
TABLE_7_1: tuple[Table71Row, ...] = load_table7_1()
