"""Modal data in Universal File Format (UFF): one dataset 2411 + one dataset 55 per mode.

Conventions (used when writing, assumed when reading files of other tools)
--------------------------------------------------------------------------
* 2411 (nodes, double precision): label = point id, coordinates [m] in one Cartesian
  frame; coordinate-system labels 1, colour 11. Format 1P3D25.16, i.e. exact doubles.
  Coordinate systems (dataset 2420) are not interpreted: mixed labels are refused.
* 55 (data at nodes), one per mode: model type 1 (structural), analysis type 2 (normal
  mode), data characteristic 2 (3-DOF translation vector; 3 = 6-DOF is read too, the
  rotations are dropped), specific data type 8 (displacement), real data. Record 7:
  load case = mode number = 1-based index. Record 8: frequency [Hz], modal mass 1.0
  (shapes are mass-normalised), viscous damping ratio, hysteretic ratio 0.
  r1, r2, r3 = x, y, z shape [1/sqrt(kg)]. Format 6E13.5: 6 significant digits,
  relative rounding error <= 5e-6 for frequency, damping and shapes.
* ID lines: 1 "brakesqueal modal data: <name>", 2 description (80 characters),
  3 "n=<n> m=<m> kind=<kind>", 4 "units length=m shape=1/sqrt(kg) frequency=Hz",
  5 the mode label and "mode <k> of <N>" (the count lets a reader see a file cut at a
  dataset boundary). Whitespace runs are collapsed to one space.
* Reading: 55 sets with analysis type 2, characteristic 2 or 3 and specific type 0, 1
  or 8 are mode shapes, other sets are ignored; modes keep file order. Without the
  line-3 tag n = m = -1, kind '-'. The modal mass m_r must be > 0 and is removed
  (shape / sqrt(m_r); 1 for mass-normalised shapes). Damping = viscous ratio (hysteretic
  ratio ignored).
* Checked before use (:mod:`.uff_check`; :class:`~brakesqueal.errors.DataFileError` names
  file, dataset and fault): a dataset without its closing delimiter (a truncated file),
  text between datasets, a dataset pyuff cannot parse, NaN / inf in any value, shape
  values at nodes no 2411 defines or not one per node, modal mass <= 0, frequency < 0,
  damping outside [0, 1), a repeated mode number or mode, modes not in ascending
  frequency, fewer modes than the "of N" tags announce, units other than SI (dataset 164
  units code or factors, or the units on ID line 4).
"""

from __future__ import annotations

import os
import re

import numpy as np

try:
    import pyuff
except ImportError:  # optional on an FMU host: only a modal_file needs it
    pyuff = None

from .._io import atomic_path
from ..errors import DataFileError, ParameterError
from .data import ModalData
from .uff_check import check_finite_values, check_si_units, read_sets

__all__ = ["write_uff", "read_uff"]

_TAG = "brakesqueal modal data: "
_MODE_RE = re.compile(r"n=(-?\d+)\s+m=(-?\d+)\s+kind=([cs0-])")
_COUNT_RE = re.compile(r"mode (\d+) of (\d+)$")
_SHAPE_TYPES = (0, 1, 8)  # specific data type: unknown, general, displacement


def _line(text: str) -> str:
    """One UFF ID line: whitespace collapsed, at most 80 characters, never blank."""
    text = re.sub(r"\s+", " ", str(text)).strip()[:80].strip()
    return text or "NONE"


def _sets(data: ModalData) -> list[dict]:
    ids = data.point_ids.astype(int)
    if ids.min() < 1 or ids.max() > 2**31 - 1:
        raise ParameterError(
            "write_uff.data.point_ids",
            ids[(ids < 1) | (ids > 2**31 - 1)][:5],
            "UFF node labels must be integers in [1, 2147483647]",
        )
    one = np.ones(len(ids), int)
    xyz = data.point_coords
    sets = [
        pyuff.prepare_2411(
            node_nums=ids,
            def_cs=one,
            disp_cs=one,
            color=11 * one,
            x=xyz[:, 0].copy(),
            y=xyz[:, 1].copy(),
            z=xyz[:, 2].copy(),
        )
    ]
    units = "units " + " ".join(f"{k}={v}" for k, v in data.units.items())
    labels = data.mode_labels()
    for k in range(data.n_modes):
        s = data.shapes[k]
        sets.append(
            pyuff.prepare_55(
                id1=_line(_TAG + data.name),
                id2=_line(data.description),
                id3=f"n={data.mode_n[k]} m={data.mode_m[k]} kind={data.mode_kind[k]}",
                id4=_line(units),
                id5=_line(f"{labels[k]} mode {k + 1} of {data.n_modes}"),
                model_type=1,
                analysis_type=2,
                data_ch=2,
                spec_data_type=8,
                data_type=2,
                n_data_per_node=3,
                r1=s[:, 0].copy(),
                r2=s[:, 1].copy(),
                r3=s[:, 2].copy(),
                node_nums=ids,
                load_case=k + 1,
                mode_n=k + 1,
                freq=float(data.frequencies_hz[k]),
                modal_m=1.0,
                modal_damp_vis=float(data.damping_ratios[k]),
                modal_damp_his=0.0,
            )
        )
    return sets


def write_uff(path: str | os.PathLike, data: ModalData) -> None:
    """Write ``data`` to ``path`` (2411 + one 55 per mode), atomically.

    The file is written to a temporary file in the same folder and moved onto
    ``path`` with :func:`os.replace`; on failure the temporary file is removed and an
    existing file at ``path`` is left untouched.

    Parameters
    ----------
    path : str or os.PathLike
        The UFF file to write (its folder must exist).
    data : ModalData
        Nodes [m] and modes (frequencies [Hz], damping ratios, mass-normalised shapes).

    Raises
    ------
    ParameterError
        ``data`` is not a ModalData, the folder does not exist or ``path`` is a folder.
    """
    path = os.fspath(path)
    if not isinstance(data, ModalData):
        raise ParameterError("write_uff.data", type(data).__name__, "must be a ModalData")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ParameterError("write_uff.path", path, f"folder {folder!r} does not exist")
    if os.path.isdir(path):
        raise ParameterError("write_uff.path", path, "is a folder; give a file name")
    sets = _sets(data)
    with atomic_path(path, "write_uff.path") as tmp:
        pyuff.UFF(str(tmp)).write_sets(sets, mode="overwrite")


def _read(path: str) -> tuple[list, list[dict]]:
    if not os.path.isfile(path):
        raise ParameterError("read_uff.path", path, "no such file")
    if pyuff is None:
        raise ParameterError("modal_file", path, "needs the Python package pyuff on this host (pip install pyuff)")
    found, sets = read_sets(path, pyuff)
    check_si_units(path, found, sets)
    return found, sets


def _nodes(path: str, found: list, sets: list[dict]) -> tuple[np.ndarray, np.ndarray]:
    """Labels and coordinates of the 2411 datasets, checked."""
    nodes = [(b, s) for b, s in zip(found, sets) if b.type == 2411]
    if not nodes:
        raise ParameterError("read_uff.path", path, "the file has no dataset 2411 (nodes)")
    for b, s in nodes:
        check_finite_values(path, b, s, ("node_nums", "x", "y", "z"))
        if not len(s.get("node_nums", ())):
            raise DataFileError(path, b.label, "defines no node")
    ids = np.concatenate([s["node_nums"] for _, s in nodes]).astype(int)
    xyz = np.column_stack([np.concatenate([s[c] for _, s in nodes]) for c in "xyz"])
    cs = {(int(a), int(b)) for _, s in nodes for a, b in zip(s["def_cs"], s["disp_cs"])}
    if len(cs) > 1:
        raise ParameterError(
            f"{path}: 2411 coordinate systems",
            sorted(cs)[:4],
            "all nodes must use one coordinate system (2420 is not read)",
        )
    labels, counts = np.unique(ids, return_counts=True)
    if np.any(counts > 1):
        raise ParameterError(f"{path}: 2411 node labels", labels[counts > 1][:5], "labels must be unique")
    return ids, xyz


def _shape(path: str, b, s: dict, index: dict, n_nodes: int) -> np.ndarray:
    """The mass-normalised shape of one dataset 55 in 2411 node order, checked."""
    if s.get("data_type") != 2:
        raise DataFileError(
            path,
            b.label,
            f"data type {s.get('data_type')}: only real data (2) is supported for normal modes",
            s.get("data_type"),
        )
    check_finite_values(path, b, s, ("node_nums", "r1", "r2", "r3", "freq", "modal_m", "modal_damp_vis"))
    nums = np.asarray(s["node_nums"], int)
    missing = [int(i) for i in nums if int(i) not in index]
    if missing:
        raise DataFileError(
            path,
            b.label,
            f"shape values at node(s) {missing[:5]} that no dataset "
            "2411 defines (every node must be defined in dataset 2411)",
            missing[:5],
        )
    pos = np.array([index[int(i)] for i in nums], int)
    if len(pos) != n_nodes or len(np.unique(pos)) != n_nodes:
        absent = sorted(set(index) - {int(i) for i in nums})[:5]
        raise DataFileError(
            path,
            b.label,
            f"{len(pos)} node values for {n_nodes} nodes of dataset "
            f"2411 (absent: {absent or 'none'}, repeated: {len(pos) - len(np.unique(pos))}); "
            "needs one value per 2411 node, each node once",
            absent or "repeated labels",
        )
    shape = np.empty((n_nodes, 3))
    shape[pos] = np.column_stack([s["r1"], s["r2"], s["r3"]])
    mass = float(s.get("modal_m", 0.0))
    if mass <= 0:
        raise DataFileError(path, b.label, f"modal mass {mass:g}: must be > 0 (1.0 for mass-normalised shapes)", mass)
    freq, zeta = float(s["freq"]), float(s.get("modal_damp_vis", 0.0))
    if freq < 0 or not 0 <= zeta < 1:
        raise DataFileError(
            path,
            b.label,
            f"frequency {freq:g} Hz, damping ratio {zeta:g}: need frequency >= 0 and damping ratio in [0, 1)",
            (freq, zeta),
        )
    return shape / np.sqrt(mass)


def _check_modes(path: str, modes: list, freq: list[float], shapes: list[np.ndarray]) -> None:
    """Complete (the 'mode k of N' tags of our files), no duplicates, ascending frequency."""
    tags = [_COUNT_RE.search(s.get("id5", "")) for _, s in modes]
    if all(tags):
        total = {int(t[2]) for t in tags}
        numbers = [int(t[1]) for t in tags]
        if len(total) != 1 or len(modes) not in total:
            raise DataFileError(
                path,
                "datasets 55",
                f"the file announces {max(total)} modes and holds {len(modes)}: truncated or edited",
                len(modes),
            )
        if numbers != list(range(1, len(modes) + 1)):
            k = next(j for j, v in enumerate(numbers) if v != j + 1)
            raise DataFileError(
                path,
                modes[k][0].label,
                f"is tagged mode {numbers[k]} of {max(total)} "
                f"at position {k + 1}: modes missing, repeated or reordered",
                numbers[k],
            )
    numbers = [int(s.get("mode_n", 0)) for _, s in modes]
    for k in range(1, len(modes)):
        b, s = modes[k]
        if numbers[k] > 0 and numbers[k] in numbers[:k]:
            raise DataFileError(path, b.label, f"mode number {numbers[k]} appears twice (duplicated mode)", numbers[k])
        if freq[k] == freq[k - 1] and np.array_equal(shapes[k], shapes[k - 1]):
            raise DataFileError(
                path, b.label, "repeats the mode before it (same frequency and shape: duplicated mode)", freq[k]
            )
        if freq[k] < freq[k - 1] or 0 < numbers[k] < numbers[k - 1]:
            raise DataFileError(
                path,
                b.label,
                f"mode {numbers[k]} at {freq[k]:g} Hz follows mode "
                f"{numbers[k - 1]} at {freq[k - 1]:g} Hz: modes must be in ascending "
                "order of frequency (unsorted)",
                freq[k],
            )


def _units(path: str, b, id4: str) -> dict:
    """Units stated on ID line 4 of our files; anything but SI is refused."""
    if not id4.startswith("units "):
        return {}
    units = dict(re.findall(r"(\w+)=(\S+)", id4))
    si = {"length": "m", "shape": "1/sqrt(kg)", "frequency": "Hz"}
    bad = {k: v for k, v in units.items() if k in si and v != si[k]}
    if bad:
        raise DataFileError(path, b.label, f"units {bad} on ID line 4: only SI ({si}) is supported", bad)
    return {"units": units}


def read_uff(path: str | os.PathLike, name: str | None = None) -> ModalData:
    """Read nodes (2411) and real normal modes (55) from ``path``.

    ``name`` overrides the component name; default: the name written by
    :func:`write_uff`, else the file name without extension. Shapes are returned in
    the 2411 node order and mass-normalised (see the module notes on modal mass).
    The file is checked first (:mod:`.uff_check`, module notes); a damaged one raises
    :class:`~brakesqueal.errors.DataFileError` naming the file, the dataset and the fault.

    Parameters
    ----------
    path : str or os.PathLike
        The UFF file.
    name : str or None
        Component name (None: the written one, else the file name without extension).

    Returns
    -------
    ModalData
        Nodes, frequencies [Hz], damping ratios, mass-normalised shapes and mode labels.

    Raises
    ------
    ParameterError
        The file holds no real normal-mode dataset 55, or its modes are refused by ModalData.
    DataFileError
        A damaged, truncated or non-SI file.
    """
    path = os.fspath(path)
    found, sets = _read(path)
    ids, xyz = _nodes(path, found, sets)
    index = {int(i): j for j, i in enumerate(ids)}
    modes = [
        (b, s)
        for b, s in zip(found, sets)
        if b.type == 55
        and s.get("analysis_type") == 2
        and s.get("data_ch") in (2, 3)
        and s.get("spec_data_type") in _SHAPE_TYPES
    ]
    if not modes:
        raise ParameterError(
            "read_uff.path",
            path,
            "the file has no dataset 55 with real "
            "normal-mode shapes (analysis type 2, data characteristic 2 "
            "or 3, specific data type 0, 1 or 8)",
        )
    freq, zeta, n, m, kind, shapes = [], [], [], [], [], []
    for b, s in modes:
        shapes.append(_shape(path, b, s, index, len(ids)))
        tag = _MODE_RE.search(s.get("id3", ""))
        n.append(int(tag[1]) if tag else -1)
        m.append(int(tag[2]) if tag else -1)
        kind.append(tag[3] if tag else "-")
        freq.append(float(s["freq"]))
        zeta.append(float(s.get("modal_damp_vis", 0.0)))
    _check_modes(path, modes, freq, shapes)
    name, description, id4 = _names(path, modes[0][1], name)
    extra = _units(path, modes[0][0], id4)
    try:
        return ModalData(
            np.array(freq),
            np.array(zeta),
            ids,
            xyz,
            np.array(shapes),
            np.array(n),
            np.array(m),
            tuple(kind),
            name,
            description,
            **extra,
        )
    except ParameterError as exc:
        raise ParameterError(f"{path}: {exc.name}", exc.value, exc.allowed) from exc


def _names(path: str, first: dict, name: str | None) -> tuple[str, str, str]:
    """(component name, description, id4 line) of :func:`read_uff` from the first mode's
    dataset 55: the name written by :func:`write_uff` unless ``name`` is given, else the file
    name without extension."""
    id1, id2, id4 = (first.get(f"id{i}", "NONE") for i in (1, 2, 4))
    ours = id1.startswith(_TAG.strip())
    if name is None:
        name = id1[len(_TAG) :].strip() if ours else os.path.splitext(os.path.basename(path))[0]
    if ours:
        description = "" if id2 == "NONE" else id2
    else:
        description = f"read from UFF file {os.path.basename(path)}" + (f": {id1}" if id1 != "NONE" else "")
    return name, description, id4
