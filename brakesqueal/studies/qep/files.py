"""Reading the system matrices of a QEP model (:mod:`brakesqueal.analysis.qep`) from files.

FILE is one of

* a MATLAB ``.mat`` file, v4-v7 (scipy.io) or v7.3 (HDF5; h5py), dense or sparse variables;
* a NumPy ``.npz`` archive: dense arrays under the matrix names, or a sparse matrix X as the
  four arrays ``X_data``, ``X_indices``, ``X_indptr`` (CSR) and ``X_shape``;
* a folder of MatrixMarket files ``M.mtx``, ``K1.mtx``, ... (scipy.io.mmread).

The variables read are M, D1, DR, DG, K1, KR, KGEO, KW (``D`` and ``K`` accepted for D1 and K1);
others are listed as ignored. A file written by ``brakesqueal linearize`` (format
``brakesqueal-linear-model/1``) holds a state space too, whose A, B, C, D are not read: its
speed matrices are read, or for a file written before they existed its M, Cd, K as M, D1, K1
(one speed). Faults of the file are :class:`~brakesqueal.errors.DataFileError`; faults of the
matrices (shape, NaN, mass) are checked by :func:`~brakesqueal.analysis.qep.check_matrices`.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import scipy.io
import scipy.sparse as sparse

from ...analysis.qep import ALIASES, NAMES, SpeedMatrices, check_matrices
from ...errors import DataFileError, ParameterError

__all__ = ["read_matrices", "load_speed_matrices", "OWN_FORMAT"]

OWN_FORMAT = "brakesqueal-linear-model/1"
_WANTED = set(NAMES) | set(ALIASES)


def _is_hdf5(path: Path) -> bool:
    with open(path, "rb") as fh:
        head = fh.read(520)
    return head[512:520] == b"\x89HDF\r\n\x1a\n" or head[:8] == b"\x89HDF\r\n\x1a\n"


def _h5_value(path: Path, obj):
    """A v7.3 variable: dense dataset (stored transposed) or sparse group (CSC: data, ir, jc)."""
    if hasattr(obj, "keys"):  # an h5py Group
        if "MATLAB_sparse" not in obj.attrs:
            raise DataFileError(path, obj.name, "is a struct or cell, not a matrix")
        rows = int(obj.attrs["MATLAB_sparse"])
        jc = np.asarray(obj["jc"], np.int64)
        data = np.asarray(obj["data"]) if "data" in obj else np.zeros(0)
        ir = np.asarray(obj["ir"], np.int64) if "ir" in obj else np.zeros(0, np.int64)
        if data.dtype.names:  # complex compound (real, imag)
            raise DataFileError(path, obj.name, "is complex; the matrices must be real")
        return sparse.csc_matrix((data, ir, jc), shape=(rows, jc.size - 1))
    arr = np.asarray(obj)
    if arr.dtype.names:
        raise DataFileError(path, obj.name, "is complex; the matrices must be real")
    return arr.T


def _read_mat73(path: Path) -> dict:
    try:
        import h5py
    except ImportError:
        raise ParameterError(
            "FILE", str(path), "is a MATLAB v7.3 (HDF5) file: reading it needs h5py (pip install 'brakesqueal[qep]')"
        ) from None

    out = {}
    with h5py.File(path, "r") as fh:
        for key in fh.keys():
            if key.startswith("#"):
                continue
            cls = fh[key].attrs.get("MATLAB_class", b"")
            cls = cls.decode() if isinstance(cls, bytes) else str(cls)
            if key in _WANTED or key in ("format", "Cd", "speed_rad_per_s"):
                if cls == "char":
                    out[key] = "".join(chr(int(c)) for c in np.asarray(fh[key]).ravel())
                else:
                    out[key] = _h5_value(path, fh[key])
            else:
                out[key] = None
    return out


def _read_mat(path: Path) -> dict:
    if _is_hdf5(path):
        return _read_mat73(path)
    raw = scipy.io.loadmat(path, chars_as_strings=True)
    out = {}
    for key, val in raw.items():
        if key.startswith("__"):
            continue
        if key == "format":
            out[key] = str(np.asarray(val).ravel()[0]) if np.size(val) else ""
        else:
            out[key] = val
    return out


def _read_npz(path: Path) -> dict:
    out = {}
    with np.load(path, allow_pickle=False) as raw:
        files = set(raw.files)
        for key in sorted(files):
            base, _, part = key.rpartition("_")
            if (
                part in ("data", "indices", "indptr", "shape")
                and base
                and {f"{base}_{p}" for p in ("data", "indices", "indptr", "shape")} <= files
            ):
                if part == "data":
                    shape = tuple(int(v) for v in raw[f"{base}_shape"])
                    out[base] = sparse.csr_matrix(
                        (raw[f"{base}_data"], raw[f"{base}_indices"], raw[f"{base}_indptr"]), shape=shape
                    )
                continue
            out[key] = str(raw[key]) if key == "format" else raw[key]
    return out


def _read_mtx(folder: Path) -> dict:
    out = {}
    for p in sorted(folder.glob("*.mtx")):
        out[p.stem] = scipy.io.mmread(p)
    if not out:
        raise ParameterError("FILE", str(folder), "is a folder without MatrixMarket (.mtx) files")
    return out


def read_matrices(path) -> tuple[dict, dict]:
    """(matrices by name, notes) from ``path`` (module docstring); raises ParameterError for a
    path that does not exist or has another suffix, DataFileError for a damaged file.

    Parameters
    ----------
    path : str or Path
        .mat, .npz or a folder of .mtx files.

    Returns
    -------
    (dict, dict)
        Matrices (not yet checked) and notes: 'format', 'ignored' variables and, when the
        file gives it, 'speed_rad_per_s' (the speed of an exported model).

    Raises
    ------
    ParameterError
        No such path, or not a .mat / .npz file or a folder of .mtx files.
    DataFileError
        A file that cannot be read or a variable that is not a numeric matrix.
    """
    p = Path(path)
    if not p.exists():
        raise ParameterError("FILE", str(p), "does not exist")
    try:
        if p.is_dir():
            raw = _read_mtx(p)
        elif p.suffix.lower() == ".mat":
            raw = _read_mat(p)
        elif p.suffix.lower() == ".npz":
            raw = _read_npz(p)
        else:
            raise ParameterError("FILE", str(p), "must be a .mat or .npz file or a folder of .mtx files")
    except (
        ValueError,
        OSError,
        EOFError,
        zipfile.BadZipFile,
        NotImplementedError,
        scipy.io.matlab.MatReadError,
    ) as exc:
        raise DataFileError(p, "file", f"cannot be read ({exc})") from None
    fmt = raw.pop("format", "")
    own = fmt == OWN_FORMAT
    mats = {k: v for k, v in raw.items() if k in _WANTED}
    if own:  # the state space's D and the one-speed K are not the QEP's D1 / K1
        mats = {k: v for k, v in raw.items() if k in NAMES}
        if not ({"D1", "K1"} & set(mats)):
            mats = {"M": raw["M"], "D1": raw["Cd"], "K1": raw["K"]} if {"M", "Cd", "K"} <= set(raw) else mats
    ignored = sorted(k for k in raw if k not in mats)
    speed = raw.get("speed_rad_per_s")
    notes = {"format": fmt or ("MatrixMarket folder" if p.is_dir() else p.suffix), "ignored": ignored}
    if speed is not None and not isinstance(speed, str) and np.size(speed) == 1:
        notes["speed_rad_per_s"] = float(np.asarray(speed, float).ravel()[0])  # the exported model's own speed
    for k, v in mats.items():
        if v is None or isinstance(v, str):
            raise DataFileError(p, f"variable {k}", "is not a numeric matrix")
        if not sparse.issparse(v):
            mats[k] = np.atleast_2d(np.asarray(v))
    return mats, notes


def load_speed_matrices(path, *, mass_check: bool = True) -> SpeedMatrices:
    """:func:`read_matrices` then :func:`~brakesqueal.analysis.qep.check_matrices` (sparse
    input stays sparse). Raises ParameterError naming the matrix for a bad one.

    Parameters
    ----------
    path : str or os.PathLike
        The matrix file.
    mass_check : bool
        Check that M is symmetric positive definite.

    Returns
    -------
    SpeedMatrices

    Raises
    ------
    ParameterError
        A bad file or matrix.
    """
    mats, notes = read_matrices(path)
    sm = check_matrices(mats, source=str(path), mass_check=mass_check)
    return SpeedMatrices(**{k: getattr(sm, k) for k in NAMES}, source=sm.source, notes=notes)
