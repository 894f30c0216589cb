"""FRFs in Universal File Format dataset 58 (function at nodal DOF) and in CSV.

UFF 58 conventions (written; assumed when reading other tools' files)
--------------------------------------------------------------------
* One dataset per (response, reference) pair, binary 58b (double precision, exact
  round trip) by default, ASCII on request. Function type 4 (frequency response
  function), complex data; abscissa frequency [Hz] (specific type 18), even spacing
  when the grid is uniform to 1e-9, else uneven (x stored per point).
* Ordinate numerator: 8 displacement / 11 velocity / 12 acceleration for receptance /
  mobility / accelerance, denominator 13 (excitation force); SI units (m, s, N).
* Nodes: one label per distinct point (first responses, then further excitations),
  directions 1 / 2 / 3 = +x / +y / +z of the point's own frame (disc: z out of plane;
  pin: x axial, y sliding, z radial). ID line 1 "brakesqueal FRF", 2 response label,
  3 reference label, 4 "<quantity> [unit]", 5 free text.
* Reading: every 58 set with function type 4 (or 0/1 with complex data) is an FRF;
  the quantity comes from the ordinate specific type (8/11/12), labels from ID lines
  2-3 when present, else "node<N>:<dir>". Checked before use (:mod:`.uff_check`): a
  truncated or unparsable dataset, NaN / inf abscissa or values, abscissa and values of
  different lengths, a dataset 164 other than SI are refused
  (:class:`~brakesqueal.errors.DataFileError`).

CSV: a header line ``frequency_Hz`` then per FRF ``<label> re [unit]``, ``<label> im
[unit]`` columns; :func:`read_frf_csv` also reads magnitude/phase columns
(``<label> mag [unit]``, ``<label> phase [deg]``).
"""

from __future__ import annotations

import csv
import os
import re
from dataclasses import dataclass

import numpy as np
import pyuff

from .._io import atomic_path
from ..errors import DataFileError, ParameterError
from .uff_check import check_finite_values, check_si_units, read_sets

__all__ = ["FrfRecord", "write_uff58", "read_uff58", "write_frf_csv", "read_frf_csv", "SPECIFIC_TYPES"]

#: quantity -> (UFF ordinate specific data type, SI unit)
SPECIFIC_TYPES = {"receptance": (8, "m/N"), "mobility": (11, "m/(s N)"), "accelerance": (12, "m/(s^2 N)")}
_DIRS = {"x": 1, "y": 2, "z": 3}


@dataclass(frozen=True, eq=False)
class FrfRecord:
    """One FRF: frequencies [Hz], complex values in SI ``unit`` of ``quantity``, labels
    and (node, direction) of response and reference."""

    frequency_hz: np.ndarray
    values: np.ndarray
    quantity: str
    response: str
    reference: str
    response_node: int = 1
    response_dir: int = 3
    reference_node: int = 1
    reference_dir: int = 3

    @property
    def unit(self) -> str:
        return SPECIFIC_TYPES[self.quantity][1]


def _line(text) -> str:
    return (re.sub(r"\s+", " ", str(text)).strip()[:80].strip()) or "NONE"


def write_uff58(path: str | os.PathLike, records, *, binary: bool = True, note: str = "") -> None:
    """Write FrfRecords to ``path`` (one dataset 58 each), atomically.

    Parameters
    ----------
    path : str or os.PathLike
        The UFF file to write.
    records : iterable of FrfRecord
        The FRFs (frequencies [Hz], complex values in SI units of their quantity).
    binary : bool
        Write binary 58b datasets (else ASCII 58).
    note : str
        Text of each dataset's id5 line.

    Raises
    ------
    ParameterError
        An unknown quantity, a NaN or inf value, or no record.
    """
    sets = [_dataset58(r, binary, note) for r in records]
    if not sets:
        raise ParameterError("uff58.records", 0, "needs at least one FRF")
    with atomic_path(path) as tmp:
        os.unlink(tmp)  # pyuff appends to a file it creates itself
        uff = pyuff.UFF(str(tmp))
        for s in sets:
            uff.write_sets(s, mode="add")


#: the fields of every dataset 58 written that do not depend on the FRF (module notes): an FRF
#: (function type 4), complex double ordinate (6), frequency abscissa (18), SI units, ordinate
#: numerator length (exponent 1) over force (denominator 13)
_FIXED_58 = dict(
    id1="brakesqueal FRF",
    func_type=4,
    ver_num=0,
    load_case_id=0,
    rsp_ent_name="resp",
    ref_ent_name="ref",
    ord_data_type=6,
    z_axis_value=0.0,
    abscissa_spec_data_type=18,
    abscissa_len_unit_exp=0,
    abscissa_force_unit_exp=0,
    abscissa_temp_unit_exp=0,
    abscissa_axis_units_lab="Hz",
    ordinate_len_unit_exp=1,
    ordinate_force_unit_exp=0,
    ordinate_temp_unit_exp=0,
    orddenom_spec_data_type=13,
    orddenom_len_unit_exp=0,
    orddenom_force_unit_exp=1,
    orddenom_temp_unit_exp=0,
    orddenom_axis_units_lab="N",
    z_axis_spec_data_type=0,
    z_axis_len_unit_exp=0,
    z_axis_force_unit_exp=0,
    z_axis_temp_unit_exp=0,
    z_axis_axis_units_lab="NONE",
)


def _dataset58(r: FrfRecord, binary: bool, note: str) -> dict:
    """The pyuff dataset 58 of the record ``r`` (its quantity and values checked first); even
    abscissa spacing when the frequencies are uniform to 1e-9."""
    if r.quantity not in SPECIFIC_TYPES:
        raise ParameterError("uff58.quantity", r.quantity, "must be one of " + ", ".join(SPECIFIC_TYPES))
    f = np.asarray(r.frequency_hz, float)
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(np.asarray(r.values, complex)))):
        raise ParameterError(
            f"uff58.{r.response} / {r.reference}",
            "NaN or inf",
            "frequencies and values must be finite (pyuff writes NaN as 0 in binary 58b)",
        )
    df = np.diff(f)
    even = f.size > 1 and np.allclose(df, df[0], rtol=1e-9, atol=0.0)
    kw = (
        dict(abscissa_spacing=1, abscissa_min=float(f[0]), abscissa_inc=float(df[0]))
        if even
        else dict(abscissa_spacing=0, abscissa_min=0.0, abscissa_inc=0.0)
    )
    return pyuff.prepare_58(
        binary=1 if binary else 0,
        id2=_line(r.response),
        id3=_line(r.reference),
        id4=_line(f"{r.quantity} [{r.unit}]"),
        id5=_line(note),
        rsp_node=int(r.response_node),
        rsp_dir=int(r.response_dir),
        ref_node=int(r.reference_node),
        ref_dir=int(r.reference_dir),
        num_pts=f.size,
        ordinate_spec_data_type=SPECIFIC_TYPES[r.quantity][0],
        ordinate_axis_units_lab=r.unit,
        data=np.asarray(r.values, complex),
        x=f,
        **_FIXED_58,
        **kw,
    )


def read_uff58(path: str | os.PathLike) -> list[FrfRecord]:
    """FRFs (datasets 58) of a UFF file, in file order; other datasets are ignored.

    Parameters
    ----------
    path : str or os.PathLike
        The UFF file.

    Returns
    -------
    list of FrfRecord
        The complex FRFs of the file (frequencies [Hz], SI values), in file order.

    Raises
    ------
    ParameterError
        No such file, no dataset 58, or an ordinate type other than displacement, velocity or
        acceleration.
    DataFileError
        A damaged, truncated or non-SI file.
    """
    if not os.path.isfile(path):
        raise ParameterError("frf_file", str(path), "must be an existing UFF file")
    found, sets = read_sets(path, pyuff)  # truncated or unparsable datasets refused (uff_check)
    check_si_units(path, found, sets)
    idx = [k for k, b in enumerate(found) if b.type == 58]
    if not idx:
        raise ParameterError("frf_file", str(path), "holds no dataset 58 (FRF)")
    inv = {v[0]: k for k, v in SPECIFIC_TYPES.items()}
    out = []
    for k in idx:
        s = sets[k]
        data = np.asarray(s["data"])
        if int(s.get("func_type", 4)) not in (0, 1, 4) or not np.iscomplexobj(data):
            continue
        check_finite_values(path, found[k], s, ("x", "data"))
        if np.asarray(s["x"]).shape != data.shape or data.size < 1:
            raise DataFileError(
                path,
                found[k].label,
                f"{np.asarray(s['x']).size} abscissa values for {data.size} ordinate values (damaged or truncated)",
                data.size,
            )
        spec = int(s.get("ordinate_spec_data_type", 8))
        if spec not in inv:
            raise ParameterError(
                "frf_file.ordinate_spec_data_type", spec, "must be 8 (displacement), 11 (velocity) or 12 (acceleration)"
            )
        rn, rd, fn, fd = (int(s.get(key, 0)) for key in ("rsp_node", "rsp_dir", "ref_node", "ref_dir"))
        own = str(s.get("id1", "")).strip() == "brakesqueal FRF"
        out.append(
            FrfRecord(
                np.asarray(s["x"], float),
                data.astype(complex),
                inv[spec],
                str(s["id2"]).strip() if own else f"node{rn}:{rd}",
                str(s["id3"]).strip() if own else f"node{fn}:{fd}",
                rn,
                rd,
                fn,
                fd,
            )
        )
    return out


def write_frf_csv(path: str | os.PathLike, frequency_hz, columns: dict, unit: str) -> None:
    """CSV with ``frequency_Hz`` and per label the real and imaginary part [unit].

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file to write (atomically).
    frequency_hz : array_like, shape (n,)
        Frequencies [Hz].
    columns : dict of str to array_like
        Complex values, shape (n,), per label.
    unit : str
        Unit of the values, written into the column headers.
    """
    f = np.asarray(frequency_hz, float)
    header = ["frequency_Hz"]
    cols = [f]
    for label, values in columns.items():
        v = np.asarray(values, complex)
        header += [f"{label} re [{unit}]", f"{label} im [{unit}]"]
        cols += [v.real, v.imag]
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for row in np.column_stack(cols):
            w.writerow([repr(float(x)) for x in row])


_COL = re.compile(r"^(?P<label>.+) (?P<part>re|im|mag|phase) \[(?P<unit>[^\]]*)\]$")


def read_frf_csv(path: str | os.PathLike) -> tuple[np.ndarray, dict, dict]:
    """(frequencies [Hz], {label: complex values}, {label: unit}) of a CSV written by
    :func:`write_frf_csv` or with ``<label> mag [unit]`` / ``<label> phase [deg]`` pairs.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.

    Returns
    -------
    frequency : ndarray, shape (n,)
        Frequencies [Hz].
    values : dict of str to ndarray
        Complex values, shape (n,), per label.
    units : dict of str to str
        Unit of each label's values.

    Raises
    ------
    ParameterError
        No such file, a first column other than ``frequency_Hz``, a non-numeric value or a column
        that is not a re / im or mag / phase pair.
    """
    if not os.path.isfile(path):
        raise ParameterError("frf_file", str(path), "must be an existing CSV file")
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows or rows[0][0].strip() != "frequency_Hz":
        raise ParameterError("frf_file", str(path), "first column must be 'frequency_Hz'")
    try:
        data = np.array([[float(x) for x in r] for r in rows[1:] if r], float)
    except ValueError as exc:
        raise ParameterError("frf_file", str(path), f"holds a non-numeric value ({exc})") from None
    parts: dict = {}
    units: dict = {}
    for k, name in enumerate(rows[0][1:], start=1):
        m = _COL.match(name.strip())
        if not m:
            raise ParameterError("frf_file.column", name, "must be '<label> re|im|mag|phase [unit]'")
        parts.setdefault(m["label"], {})[m["part"]] = data[:, k]
        if m["part"] != "phase":
            units[m["label"]] = m["unit"]
    out = {}
    for label, p in parts.items():
        if {"re", "im"} <= set(p):
            out[label] = p["re"] + 1j * p["im"]
        elif {"mag", "phase"} <= set(p):
            out[label] = p["mag"] * np.exp(1j * np.deg2rad(p["phase"]))
        else:
            raise ParameterError("frf_file.column", label, "needs re and im, or mag and phase columns")
    return data[:, 0], out, units
