"""Write a linear model (:class:`~brakesqueal.assembly.linear.StateSpace`) to a MATLAB
``.mat`` file or a NumPy ``.npz`` archive, and read it back.

Both formats hold the same variables:

==================================  ==========================================================
``A``, ``B``, ``C``, ``D``          x' = A x + B u, y = C x + D u (double matrices)
``M``, ``Cd``, ``K``                second-order form M q'' + Cd q' + K q = (forces): ``Cd`` is
                                    the *damping* matrix (``C`` is taken by the output matrix);
                                    only when the states are [displacements, velocities] pairs
                                    (x_i' = x_j rows), else absent. M = I (modal coordinates).
``q_index``, ``v_index``            0-based state indices of q and q' (same condition)
``state_names``, ``state_units``    cell arrays of strings (MATLAB ``{'disc.q(1,0)c'; ...}``),
``input_names``, ``input_units``    ``.npz``: arrays of str; column cells (n x 1) in ``.mat``
``output_names``, ``output_units``
``coordinate_labels``               labels of the q coordinates ('disc (3,0)c', 'pin bending_y 2')
                                    if ``extra`` gives them
``name``                            model name (string)
``parameters``                      JSON string {"model": StateSpace.parameters, "extra": extra}
``D1``, ``DR``, ``DG``, ``K1``,     the speed matrices of the QEP form (:mod:`.speed_matrices`) at unit
``KR``, ``KGEO``, ``KW``            speed, when given; then ``M``, ``Cd``, ``K`` are M, D(W0), K(W0) of
                                    them at the model's speed W0 (``speed_rad_per_s``), which equal the
                                    blocks of A for a tuned disc (M = I) and carry the true mass
                                    matrix I + L of a mistuned one
``format``                          ``brakesqueal-linear-model/1``
scalar fields of ``extra``          numbers and strings of ``extra`` whose key is a valid MATLAB
                                    name and not one of the above, e.g. ``friction_coefficient``
==================================  ==========================================================

Reading checks the content before use: a truncated or corrupt file, a missing variable,
NaN / inf entries, matrix shapes that do not fit the name lists are refused
(:class:`~brakesqueal.errors.DataFileError` names file, variable and fault).

Writes are atomic: the file is written to a temporary file in the target folder and moved
into place with :func:`os.replace`; on any error the temporary file is removed and an
existing target is left untouched.
"""

from __future__ import annotations

import json
import re
import zipfile
from pathlib import Path

import numpy as np
import scipy.io

from .._io import atomic_path
from ..errors import DataFileError, NumericalError, ParameterError
from .linear import StateSpace, second_order_blocks, state_space_structure

__all__ = ["export_linear_model", "load_linear_model", "check_model_path", "FORMAT", "SUFFIXES"]

FORMAT = "brakesqueal-linear-model/1"
SUFFIXES = (".mat", ".npz")
_LIST_FIELDS = ("state_names", "state_units", "input_names", "input_units", "output_names", "output_units")
_ATTR = {"state_names": "states", "input_names": "inputs", "output_names": "outputs"}
SPEED_MATRICES = ("D1", "DR", "DG", "K1", "KR", "KGEO", "KW")
_RESERVED = (
    set(_LIST_FIELDS)
    | {"A", "B", "C", "D", "M", "Cd", "K", "q_index", "v_index", "coordinate_labels", "name", "parameters", "format"}
    | set(SPEED_MATRICES)
)
_MATLAB_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,62}$")


def check_model_path(path, param: str = "path", must_exist: bool = False) -> Path:
    """``path`` as a Path if its suffix is .mat / .npz and its folder exists (or, with
    ``must_exist``, the file exists).

    Parameters
    ----------
    path : str or os.PathLike
        File path of a linear model.
    param : str
        Name of the path in error messages (e.g. the CLI's '--out').
    must_exist : bool
        Require an existing file (reading) instead of an existing folder (writing).

    Returns
    -------
    pathlib.Path
        The checked path.

    Raises
    ------
    ParameterError
        Another suffix, a missing folder or (with ``must_exist``) a missing file, naming ``param``.
    """
    p = Path(path)
    if p.suffix.lower() not in SUFFIXES:
        raise ParameterError(param, str(p), "must end in .mat (MATLAB) or .npz (NumPy)")
    if must_exist:
        if not p.is_file():
            raise ParameterError(param, str(p), "must be an existing .mat or .npz file")
    elif not p.parent.is_dir():
        raise ParameterError(param, str(p), f"its folder {str(p.parent)!r} does not exist")
    return p


def _json_default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"{type(obj).__name__} is not JSON serialisable")


def _speed_content(out: dict, mats: dict) -> None:
    """The speed matrices and the second-order form M, D(W0), K(W0) assembled from them."""
    w = float(mats["speed_rad_per_s"])
    for k in ("M",) + SPEED_MATRICES:
        if k in mats:
            v = np.asarray(mats[k], float)
            if not np.all(np.isfinite(v)):
                raise NumericalError(f"speed matrix {k} holds NaN or inf; nothing written")
            out[k] = v
    zero = np.zeros_like(out["M"])
    out["Cd"] = mats.get("D1", zero) + w * mats.get("DG", zero) + (mats["DR"] / w if "DR" in mats else zero)
    out["K"] = mats.get("K1", zero) + mats.get("KR", zero) + w * w * mats.get("KGEO", zero) + w * mats.get("KW", zero)


def _content(ss: StateSpace, extra: dict, speed_matrices: dict | None = None) -> dict:
    """Variables of the file (numpy arrays / str / numbers; names as lists of str)."""
    mats = {k: np.asarray(getattr(ss, k), float) for k in ("A", "B", "C", "D")}
    for k, v in mats.items():
        if not np.all(np.isfinite(v)):
            raise NumericalError(f"linear model {ss.name!r}: matrix {k} holds NaN or inf; nothing written")
    out: dict = dict(mats)
    st = state_space_structure(mats["A"])
    if st is not None:
        q, v = st
        out["M"], out["Cd"], out["K"] = second_order_blocks(mats["A"], q, v)
        out["q_index"] = q.astype(np.int64)
        out["v_index"] = v.astype(np.int64)
    if speed_matrices is not None:
        _speed_content(out, speed_matrices)
    for key in _LIST_FIELDS:
        out[key] = [str(x) for x in getattr(ss, _ATTR.get(key, key))]
    labels = extra.get("coordinate_labels")
    if labels is not None:
        out["coordinate_labels"] = [str(x) for x in labels]
    out["name"] = str(ss.name)
    try:
        out["parameters"] = json.dumps({"model": ss.parameters, "extra": extra}, default=_json_default, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise ParameterError("extra", sorted(extra), f"must be JSON-serialisable ({exc})") from None
    out["format"] = FORMAT
    for k, v in extra.items():
        if k in _RESERVED or not _MATLAB_NAME.match(str(k)):
            continue
        if isinstance(v, (bool, np.bool_)):
            out[k] = int(v)
        elif isinstance(v, (int, float, np.integer, np.floating)) and np.isfinite(v):
            out[k] = float(v) if isinstance(v, (float, np.floating)) else int(v)
        elif isinstance(v, str):
            out[k] = v
    return out


def _cell(strings: list[str]) -> np.ndarray:
    """Column cell array for savemat: object array of str (empty cell for no entries)."""
    arr = np.empty((len(strings), 1), dtype=object)
    for i, s in enumerate(strings):
        arr[i, 0] = s
    return arr


def _write_mat(fh, content: dict) -> None:
    data = {}
    for k, v in content.items():
        if isinstance(v, list):
            data[k] = _cell(v)
        elif k in ("q_index", "v_index"):
            data[k] = np.asarray(v, float).reshape(-1, 1)  # MATLAB double column (0-based)
        else:
            data[k] = v
    scipy.io.savemat(fh, data, do_compression=True, oned_as="column")


def _write_npz(fh, content: dict) -> None:
    data = {}
    for k, v in content.items():
        if isinstance(v, list):
            data[k] = np.array(v, dtype=str) if v else np.zeros(0, dtype="<U1")
        else:
            data[k] = np.asarray(v)
    np.savez_compressed(fh, **data)


def export_linear_model(
    path, ss: StateSpace, extra: dict | None = None, *, param: str = "path", speed_matrices: dict | None = None
) -> Path:
    """Write ``ss`` (and the JSON-able dict ``extra``) to ``path`` (.mat or .npz, by suffix),
    atomically (module docstring for the variables); nothing is written when a matrix holds
    NaN or inf.

    Parameters
    ----------
    path : str or os.PathLike
        Target file, ending in .mat (MATLAB, scipy.io.savemat) or .npz (NumPy).
    ss : StateSpace
        The linear model x' = A x + B u, y = C x + D u.
    extra : dict, optional
        JSON-able metadata stored in ``parameters`` under 'extra'; its ``coordinate_labels`` and
        scalar fields with MATLAB names are also stored as variables of their own.
    param : str
        Name of the path in error messages (the CLI passes '--out').
    speed_matrices : dict, optional
        :func:`~.speed_matrices.speed_matrices`' dict: adds the QEP form (D1, DR, DG, K1, KR,
        KGEO, KW at unit speed, and M, Cd, K at its ``speed_rad_per_s``).

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ParameterError
        ``ss`` is not a StateSpace, or the path is refused (:func:`check_model_path`).
    NumericalError
        A matrix holds NaN or inf.
    """
    if not isinstance(ss, StateSpace):
        raise ParameterError("ss", type(ss).__name__, "must be a StateSpace")
    extra = dict(extra or {})
    p = check_model_path(path, param, must_exist=False)
    content = _content(ss, extra, speed_matrices)
    writer = _write_mat if p.suffix.lower() == ".mat" else _write_npz
    with atomic_path(p, param) as tmp, open(tmp, "wb") as fh:
        writer(fh, content)
    return p


# reading -------------------------------------------------------------------------------
def _mat_strings(value) -> list[str]:
    arr = np.asarray(value, dtype=object).ravel(order="F")
    out = []
    for item in arr:
        a = np.asarray(item)
        out.append(str(a.ravel()[0]) if a.size else "")
    return out


def _mat_string(value) -> str:
    a = np.asarray(value)
    return str(a.ravel()[0]) if a.size else ""


def _read(p: Path, param: str) -> dict:
    keys = ("A", "B", "C", "D", "name", "parameters", "format") + _LIST_FIELDS
    try:
        if p.suffix.lower() == ".mat":
            raw = scipy.io.loadmat(p, chars_as_strings=True)
            get = {k: raw[k] for k in raw if not k.startswith("__")}
            missing = [k for k in keys if k not in get]
            if missing:
                raise KeyError(missing[0])
            data = {k: np.atleast_2d(np.asarray(get[k], float)) for k in ("A", "B", "C", "D")}
            for k in _LIST_FIELDS:
                data[k] = _mat_strings(get[k])
            for k in ("name", "parameters", "format"):
                data[k] = _mat_string(get[k])
        else:
            with np.load(p, allow_pickle=False) as raw:
                missing = [k for k in keys if k not in raw.files]
                if missing:
                    raise KeyError(missing[0])
                data = {k: np.asarray(raw[k], float) for k in ("A", "B", "C", "D")}
                for k in _LIST_FIELDS:
                    data[k] = [str(x) for x in raw[k].tolist()]
                for k in ("name", "parameters", "format"):
                    data[k] = str(raw[k])
    except KeyError as exc:
        raise ParameterError(param, str(p), f"is not a brakesqueal linear model: no variable {exc.args[0]!r}") from None
    except (ValueError, OSError, EOFError, zipfile.BadZipFile, scipy.io.matlab.MatReadError) as exc:
        # corrupt or truncated file, or not a .mat / .npz at all
        raise ParameterError(param, str(p), f"cannot be read as a {p.suffix} file ({exc})") from None
    if data["format"] != FORMAT:
        raise ParameterError(param, str(p), f"has format {data['format']!r}, expected {FORMAT!r}")
    return data


def _shaped(mat: np.ndarray, rows: int, cols: int) -> np.ndarray:
    """MATLAB stores an empty matrix as 0 x 0: give it back its intended shape."""
    return np.zeros((rows, cols)) if mat.size == 0 else mat


def _check_content(p: Path, d: dict, n: int, m: int, q: int) -> None:
    """Refuse a damaged model before use: non-finite matrix entries, matrix shapes that do not
    fit the name lists, unit lists of another length (:class:`DataFileError`)."""
    for key, (rows, cols) in (("A", (n, n)), ("B", (n, m)), ("C", (q, n)), ("D", (q, m))):
        mat = d[key]
        if mat.size and mat.shape != (rows, cols):
            raise DataFileError(
                p,
                f"variable {key}",
                f"is {mat.shape[0]} x {mat.shape[1]}, but the name lists "
                f"give {rows} x {cols} (states {n}, inputs {m}, outputs {q})",
                mat.shape,
            )
        if mat.size == 0 and rows * cols:
            raise DataFileError(p, f"variable {key}", f"is empty, but the name lists give {rows} x {cols}")
        bad = ~np.isfinite(mat)
        if np.any(bad):
            i, j = np.argwhere(bad)[0]
            raise DataFileError(
                p,
                f"variable {key}",
                f"holds {int(bad.sum())} NaN or inf entries (first at row {i + 1}, column {j + 1})",
                float(mat[i, j]),
            )
    for names, units in (
        ("state_names", "state_units"),
        ("input_names", "input_units"),
        ("output_names", "output_units"),
    ):
        if len(d[units]) != len(d[names]):
            raise DataFileError(p, f"variable {units}", f"has {len(d[units])} entries for {len(d[names])} {names}")


def load_linear_model(path, *, param: str = "path") -> StateSpace:
    """Read a file written by :func:`export_linear_model` (.mat or .npz) as a StateSpace,
    its content checked before use (module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        An existing .mat or .npz file.
    param : str
        Name of the path in error messages.

    Returns
    -------
    StateSpace
        The model; its ``parameters`` are the stored model parameters plus the stored ``extra``
        under the key 'extra'.

    Raises
    ------
    ParameterError
        Not a readable file of this format (suffix, corrupt or truncated, a missing variable,
        another ``format``, invalid JSON).
    DataFileError
        Non-finite entries, or matrix shapes or unit lists that do not fit the name lists.
    """
    p = check_model_path(path, param, must_exist=True)
    d = _read(p, param)
    n, m, q = len(d["state_names"]), len(d["input_names"]), len(d["output_names"])
    _check_content(p, d, n, m, q)
    try:
        params = json.loads(d["parameters"])
    except json.JSONDecodeError as exc:
        raise ParameterError(param, str(p), f"holds invalid JSON in 'parameters' ({exc})") from None
    model_params = dict(params.get("model") or {})
    model_params["extra"] = params.get("extra") or {}
    return StateSpace(
        _shaped(d["A"], n, n),
        _shaped(d["B"], n, m),
        _shaped(d["C"], q, n),
        _shaped(d["D"], q, m),
        tuple(d["state_names"]),
        tuple(d["input_names"]),
        tuple(d["output_names"]),
        tuple(d["state_units"]),
        tuple(d["input_units"]),
        tuple(d["output_units"]),
        name=d["name"],
        parameters=model_params,
    )
