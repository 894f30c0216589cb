"""Checks of UFF files before their data is used: structure, finiteness, units.

pyuff pairs the ``    -1`` delimiter lines of a file into datasets and silently drops an
unpaired last one, so a file cut short (a broken transfer) reads as a shorter, valid file.
:func:`blocks` scans the delimiters itself (pyuff's rule: ``    -1`` followed by the end of
the file, a line end or blanks to column 80) and refuses an odd count (the last dataset has
no closing line) and text between datasets; :func:`read_sets` then reads the datasets one by
one, so that a dataset pyuff cannot parse is named. Errors are
:class:`~brakesqueal.errors.DataFileError` (file, dataset, what is wrong).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import DataFileError

__all__ = ["Block", "blocks", "read_sets", "check_finite_values", "check_si_units"]

_TAG = b"    -1"
_BLANKS = b" " * 74


@dataclass(frozen=True)
class Block:
    """One dataset: its type, 1-based number in the file, first line and byte range."""

    type: int
    number: int
    line: int
    start: int = 0
    end: int = 0

    @property
    def label(self) -> str:
        return f"dataset {self.type} (no. {self.number} in the file, line {self.line})"


def _tags(data: bytes) -> list[int]:
    out, ind, n = [], -1, len(data)
    while True:
        ind = data.find(_TAG, ind + 1)
        if ind == -1:
            return out
        end = ind + 6
        if end == n or (end < n and data[end] in (10, 13)) or (ind + 80 < n and data[end : ind + 80] == _BLANKS):
            out.append(ind)


def _type(data: bytes, start: int) -> tuple[int | None, int]:
    """Dataset type and line number of the block opened by the tag at ``start``."""
    line = data.count(b"\n", 0, start) + 2
    rest = data[start : start + 200].splitlines()
    try:
        return int(rest[1][:6]), line
    except (IndexError, ValueError):
        return None, line


def blocks(path, data: bytes) -> list[Block]:
    """The datasets of the file's bytes ``data``; refuses a truncated or garbled layout.

    Parameters
    ----------
    path : str or os.PathLike
        The file's name, for the messages.
    data : bytes
        The file's content.

    Returns
    -------
    list of Block
        Each dataset's type, number, first line and byte range, in file order.

    Raises
    ------
    DataFileError
        No dataset, a dataset cut off or without number, or text between datasets.
    """
    tags = _tags(data)
    if not tags:
        raise DataFileError(
            path,
            "file",
            "holds no UFF dataset (no '    -1' delimiter line); "
            "empty, not a UFF file, or cut off before its first dataset",
        )
    out = []
    for k in range(0, len(tags), 2):
        kind, line = _type(data, tags[k])
        number = k // 2 + 1
        if k + 1 == len(tags):
            what = f"dataset {kind}" if kind is not None else "the last dataset"
            raise DataFileError(
                path,
                f"{what} (no. {number} in the file, line {line})",
                f"is cut off: no closing '    -1' line before the end of the file "
                f"(byte {len(data)}); the file is truncated",
            )
        if kind is None:
            raise DataFileError(
                path, f"dataset no. {number} (line {line})", "has no dataset number after its '    -1' line"
            )
        gap_end = tags[k + 2] if k + 2 < len(tags) else len(data)
        gap = data[tags[k + 1] + 6 : gap_end]
        if gap.strip():
            raise DataFileError(
                path,
                f"after dataset {kind} (no. {number}, line {line})",
                "text outside any dataset: a '    -1' delimiter line is missing (the file was edited or spliced)",
            )
        out.append(Block(kind, number, line, tags[k], tags[k + 1]))
    return out


def _int_line(text: bytes, count: int) -> bool:
    parts = text.split()
    return len(parts) == count and all(p.lstrip(b"-").isdigit() for p in parts)


def check_layout(path, data: bytes, b: Block) -> None:
    """Record layout of an ASCII 2411 (node line of 4 integers, coordinate line of 3
    numbers) or 55 (after the 8 header records: node line of 1 integer, value line)
    dataset: a deleted or inserted line shifts the pairs, which pyuff would read wrongly."""
    if b.type not in (2411, 55):
        return
    lines = data[b.start : b.end].splitlines()[2:]
    head, node_ints = (0, 4) if b.type == 2411 else (8, 1)
    body = [ln for ln in lines[head:] if ln.strip()]
    if b.type == 55 and len(lines) < head:
        raise DataFileError(path, b.label, f"has {len(lines)} of its 8 header records")
    for j in range(0, len(body), 2):
        line = b.line + 1 + head + j
        if not _int_line(body[j], node_ints) or j + 1 == len(body) or _int_line(body[j + 1], node_ints):
            raise DataFileError(
                path,
                b.label,
                f"record at line {line} is not a node record followed "
                "by its values: a line is missing or added (damaged file)",
            )


def read_sets(path, pyuff) -> tuple[list[Block], list[dict]]:
    """The datasets of the UFF file ``path`` (checked by :func:`blocks`), parsed one by one.

    Parameters
    ----------
    path : str or os.PathLike
        The UFF file.
    pyuff : module
        The pyuff module (imported by the caller).

    Returns
    -------
    found : list of Block
        The datasets' layout (:func:`blocks`).
    sets : list of dict
        pyuff's record of each dataset, in the same order.

    Raises
    ------
    DataFileError
        A damaged layout, a dataset pyuff cannot parse, or a shape record with a bad layout.
    """
    with open(path, "rb") as fh:
        data = fh.read()
    found = blocks(path, data)
    uff = pyuff.UFF(str(path))
    if uff.get_n_sets() != len(found):
        raise DataFileError(
            path,
            "file",
            f"holds {len(found)} delimited datasets but pyuff finds {uff.get_n_sets()}: damaged delimiter lines",
        )
    sets = []
    for k, b in enumerate(found):
        try:
            s = uff.read_sets(k)
        except Exception as exc:  # noqa: BLE001 - pyuff raises bare Exception on malformed data
            raise DataFileError(path, b.label, f"cannot be parsed ({exc}): damaged or truncated records") from None
        if not isinstance(s, dict):
            raise DataFileError(path, b.label, "cannot be parsed (no record)")
        if b.type == 2411 or (b.type == 55 and s.get("analysis_type") == 2 and s.get("data_type") == 2):
            check_layout(path, data, b)  # the layouts read as mode shapes; others are ignored later
        sets.append(s)
    return found, sets


def check_finite_values(path, block: Block, s: dict, keys) -> None:
    """Refuse NaN, inf or non-numbers in the fields ``keys`` of dataset ``s``.

    Parameters
    ----------
    path : str or os.PathLike
        The file's name, for the messages.
    block : Block
        The dataset's layout, for the messages.
    s : dict
        pyuff's record of the dataset.
    keys : iterable of str
        The fields to check (missing ones are skipped).

    Raises
    ------
    DataFileError
        A field is not numeric or holds NaN or inf.
    """
    for key in keys:
        if key not in s:
            continue
        try:
            v = np.asarray(s[key], dtype=complex if np.iscomplexobj(s[key]) else float)
        except (TypeError, ValueError):
            raise DataFileError(path, block.label, f"field {key} is not numeric") from None
        bad = ~np.isfinite(v)
        if np.any(bad):
            where = np.flatnonzero(bad.ravel())
            raise DataFileError(
                path,
                block.label,
                f"field {key} holds {where.size} NaN or inf value(s) (first at entry {int(where[0])})",
                v.ravel()[where[:3]].tolist(),
            )


def check_si_units(path, found: list[Block], sets: list[dict]) -> None:
    """Refuse a dataset 164 (units) other than SI: units code 1 (metre, newton, second) with
    length and force conversion factors 1.

    Parameters
    ----------
    path : str or os.PathLike
        The file's name, for the messages.
    found : list of Block
        The datasets' layout.
    sets : list of dict
        pyuff's record of each dataset.

    Raises
    ------
    DataFileError
        A units code other than 1, or a length or force factor other than 1.
    """
    for b, s in zip(found, sets):
        if b.type != 164:
            continue
        code = s.get("units_code", 1)
        if int(code) != 1:
            name = str(s.get("units_description", "")).strip()
            raise DataFileError(
                path,
                b.label,
                f"units code {code} ({name}) is not SI; only code 1 (metre, newton, second) is supported",
                code,
            )
        for key in ("length", "force"):
            if key in s and not np.isclose(float(s[key]), 1.0, rtol=1e-9, atol=0.0):
                raise DataFileError(path, b.label, f"SI units code with {key} factor {s[key]} (must be 1)", s[key])
