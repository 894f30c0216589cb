"""Tables in the layout of thesis Tables 3.1-3.4 and their comparison with the thesis.

The thesis tables are package data (``brakesqueal/data/table3_1.csv`` ... ``table3_4.csv``,
transcribed from the thesis text; '-' = no motion). Comparison pairs every thesis row with
the computed mode of the same Fourier order nearest in frequency (so a swap of two close
modes is not counted as two errors) and lists the frequency error and every nodal
variable that differs.
"""

from __future__ import annotations

import csv
import io
import os
from importlib import resources

import numpy as np

from .._io import atomic_path
from ..errors import ParameterError
from .identify import DISC_VARIABLES, TOPHAT_VARIABLES, fourier_order_of

__all__ = ["THESIS_TABLES", "thesis_table", "compare", "format_table", "write_table_csv"]

THESIS_TABLES = {"3.1": "table3_1.csv", "3.2": "table3_2.csv", "3.3": "table3_3.csv", "3.4": "table3_4.csv"}


def _value(text: str):
    text = text.strip()
    return "-" if text == "-" else int(text)


def thesis_table(name: str) -> list[dict]:
    """Rows of thesis Table ``name`` ('3.1' ... '3.4'): mode, frequency_hz, nodal variables.

    Parameters
    ----------
    name : str
        '3.1', '3.2', '3.3' or '3.4'.

    Returns
    -------
    list of dict
        One row per mode; frequency_hz [Hz].

    Raises
    ------
    ParameterError
        An unknown table name.
    """
    if name not in THESIS_TABLES:
        raise ParameterError("fe.table", name, "must be one of " + ", ".join(THESIS_TABLES))
    text = resources.files("brakesqueal.data").joinpath(THESIS_TABLES[name]).read_text()
    lines = [ln for ln in text.splitlines() if ln and not ln.startswith("#")]
    return [
        {k: (float(v) if k == "frequency_hz" else _value(v)) for k, v in row.items()}
        for row in csv.DictReader(io.StringIO("\n".join(lines)))
    ]


def _variables(rows: list[dict]) -> tuple:
    return TOPHAT_VARIABLES if "NR_r" in rows[0] else DISC_VARIABLES


def compare(computed: list[dict], reference: list[dict]) -> list[dict]:
    """One record per reference row: matched computed mode, frequency error [%] and the
    differing variables {name: (computed, thesis)}.

    Parameters
    ----------
    computed : list of dict
        Rows of :func:`~brakesqueal.fe.identify.identify` with 'order'.
    reference : list of dict
        Rows of :func:`thesis_table`.

    Returns
    -------
    list of dict
        mode, thesis_hz, computed_mode (None if no mode of that order), computed_hz, order,
        error_pct [%] and differs.
    """
    names = _variables(reference)
    out = []
    for ref in reference:
        n = fourier_order_of(ref)
        cand = [c for c in computed if c["order"] == n]
        if not cand:
            out.append(
                {
                    "mode": ref["mode"],
                    "thesis_hz": ref["frequency_hz"],
                    "computed_mode": None,
                    "computed_hz": np.nan,
                    "error_pct": np.nan,
                    "order": n,
                    "differs": {},
                }
            )
            continue
        best = min(cand, key=lambda c: abs(c["frequency_hz"] - ref["frequency_hz"]))
        diff = {k: (best[k], ref[k]) for k in names if best.get(k, "-") != ref[k]}
        out.append(
            {
                "mode": ref["mode"],
                "thesis_hz": ref["frequency_hz"],
                "computed_mode": best["mode"],
                "computed_hz": best["frequency_hz"],
                "order": n,
                "error_pct": 100.0 * (best["frequency_hz"] / ref["frequency_hz"] - 1.0),
                "differs": diff,
            }
        )
    return out


def format_table(rows: list[dict], title: str = "") -> str:
    """Plain-text table in the thesis layout (mode, frequency, nodal variables).

    Parameters
    ----------
    rows : list of dict
        Table rows (mode, frequency_hz, nodal variables).
    title : str
        First line ('' for none).

    Returns
    -------
    str
    """
    names = _variables(rows)
    head = ["Mode", "Freq (Hz)"] + list(names)
    lines = [title] if title else []
    lines.append("  ".join(f"{h:>9}" for h in head))
    for r in rows:
        cells = [str(r["mode"]), f"{r['frequency_hz']:05.0f}"] + [str(r[k]) for k in names]
        lines.append("  ".join(f"{c:>9}" for c in cells))
    return "\n".join(lines) + "\n"


def write_table_csv(path: str | os.PathLike, rows: list[dict]) -> None:
    """Computed table as CSV (same columns as the package-data tables), written atomically.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.
    rows : list of dict
        Table rows with mode, frequency_hz [Hz], order and nodal variables.

    Raises
    ------
    ParameterError
        The folder cannot hold a new file.
    """
    names = _variables(rows)
    with atomic_path(path, "fe.table_path") as tmp:
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["mode", "frequency_hz", "order"] + list(names))
            for r in rows:
                w.writerow([r["mode"], f"{r['frequency_hz']:.2f}", r["order"]] + [r[k] for k in names])
