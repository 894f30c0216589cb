"""Tests of brakesqueal.modal.uff (UFF datasets 2411 + 55 via pyuff).

Precision: dataset 2411 coordinates are written as %25.16e (17 significant digits),
which identifies every double exactly, so ids and coordinates must round-trip exactly.
Dataset 55 values (frequency, modal mass, damping, shape components) are written by
pyuff as %13.5e (the UFF 6E13.5 format): 6 significant digits, i.e. a relative
rounding error below 0.5e-5. The requested 1e-10 is impossible for those fields, so
they are compared with rtol = 5e-6 (the bound of round-to-nearest at 6 digits).
"""

from __future__ import annotations

import builtins
import errno
import os

import numpy as np
import pytest
import pyuff

from brakesqueal.errors import ParameterError
from brakesqueal.modal.data import ModalData
from brakesqueal.modal.uff import read_uff, write_uff

pytestmark = pytest.mark.validation

RTOL_E13_5 = 5e-6  # relative rounding bound of the 6E13.5 format (see module docstring)


def _synthetic() -> ModalData:
    """Disc-like data: 12 ring points with non-consecutive, unsorted labels; disc
    modes (2,0)c/s, (0,1) axisymmetric, (3,0)c/s and two untagged modes; shapes are
    seeded random numbers spanning 5 decades (exercises the exponent of E13.5)."""
    rng = np.random.default_rng(20240613)
    ids = rng.permutation(np.arange(101, 101 + 3 * 12, 3))
    phi = np.linspace(0.0, 2 * np.pi, 12, endpoint=False)
    xyz = np.column_stack([0.15 * np.cos(phi), 0.15 * np.sin(phi), 0.011 + 0 * phi])
    scale = 10.0 ** rng.uniform(-3, 2, size=(7, 1, 1))
    return ModalData(
        frequencies_hz=np.array([812.345678, 812.901234, 1540.1, 2301.77, 2302.5, 3999.9, 5123.4]),
        damping_ratios=np.array([1.234567e-3, 1.1e-3, 0.0, 2.5e-3, 2.5e-3, 0.0123456, 0.05]),
        point_ids=ids,
        point_coords=xyz,
        shapes=scale * rng.standard_normal((7, 12, 3)),
        mode_n=np.array([2, 2, 0, 3, 3, -1, -1]),
        mode_m=np.array([0, 0, 1, 0, 0, -1, -1]),
        mode_kind=("c", "s", "0", "c", "s", "-", "-"),
        name="disc",
        description="FE model of the test disc,\nmesh v2 (ring of contact nodes); " + "x" * 80,
    )


def test_round_trip(tmp_path):
    """write_uff then read_uff: ids and coordinates exactly, the 6-digit fields to
    RTOL_E13_5 (module docstring)."""
    data = _synthetic()
    path = tmp_path / "disc.uff"
    write_uff(path, data)
    back = read_uff(path)
    assert os.listdir(tmp_path) == ["disc.uff"]  # no temporary file left behind
    np.testing.assert_array_equal(back.point_ids, data.point_ids)  # 2411 order kept
    np.testing.assert_array_equal(back.point_coords, data.point_coords)  # %25.16e: exact
    np.testing.assert_allclose(back.frequencies_hz, data.frequencies_hz, rtol=RTOL_E13_5, atol=0)
    np.testing.assert_allclose(back.damping_ratios, data.damping_ratios, rtol=RTOL_E13_5, atol=0)
    np.testing.assert_allclose(back.shapes, data.shapes, rtol=RTOL_E13_5, atol=0)
    np.testing.assert_array_equal(back.mode_n, data.mode_n)
    np.testing.assert_array_equal(back.mode_m, data.mode_m)
    assert back.mode_kind == data.mode_kind
    assert back.name == "disc"
    # ID line 2: newline collapsed to one space, cut to the 80 columns of the record
    expected = " ".join(data.description.split())[:80]
    assert back.description == expected and len(expected) == 80
    assert back.units == data.units


def test_written_fields_follow_uff_conventions(tmp_path):
    """The raw pyuff view of our file: values fixed by the UFF 55 spec (SDRL)."""
    data = _synthetic()
    path = tmp_path / "disc.uff"
    write_uff(path, data)
    sets = pyuff.UFF(str(path)).read_sets()
    assert [s["type"] for s in sets] == [2411] + [55] * data.n_modes
    for k, s in enumerate(sets[1:], start=1):
        assert (
            s["model_type"],
            s["analysis_type"],
            s["data_ch"],
            s["spec_data_type"],
            s["data_type"],
            s["n_data_per_node"],
        ) == (1, 2, 2, 8, 2, 3)
        assert s["load_case"] == s["mode_n"] == k
        assert s["modal_m"] == 1.0
        assert s["id1"] == "brakesqueal modal data: disc"
    assert sets[3]["id3"] == "n=0 m=1 kind=0" and sets[6]["id3"] == "n=-1 m=-1 kind=-"


def _foreign(path, nodes55, modal_m, six_dof=False):
    """A file as another tool would write it, with pyuff directly: untagged ID lines,
    three nodes in 2411 and the 55 values given in the order ``nodes55``. Shape values
    are exactly representable in 6 digits, so expected results are exact."""
    nodes = np.array([10, 20, 30])
    xyz = {10: (0.0, 0.0, 0.0), 20: (0.1, 0.0, 0.0), 30: (0.2, 0.0, 0.0)}
    r = {10: (0.5, -1.25, 2.0), 20: (4.0, 0.0, -0.75), 30: (1.5, 3.0, -6.0)}
    one = np.ones(3, int)
    n2411 = pyuff.prepare_2411(
        node_nums=nodes,
        def_cs=one,
        disp_cs=one,
        color=one,
        x=np.array([xyz[i][0] for i in nodes]),
        y=np.array([xyz[i][1] for i in nodes]),
        z=np.array([xyz[i][2] for i in nodes]),
    )
    vals = np.array([r.get(i, (0.0, 0.0, 0.0)) for i in nodes55])
    extra = {f"r{j}": np.full(len(nodes55), 9.0) for j in (4, 5, 6)} if six_dof else {}
    d55 = pyuff.prepare_55(
        model_type=1,
        analysis_type=2,
        data_ch=3 if six_dof else 2,
        spec_data_type=8,
        data_type=2,
        n_data_per_node=6 if six_dof else 3,
        r1=vals[:, 0],
        r2=vals[:, 1],
        r3=vals[:, 2],
        node_nums=np.array(nodes55),
        load_case=1,
        mode_n=1,
        freq=1000.0,
        modal_m=modal_m,
        modal_damp_vis=0.02,
        **extra,
    )
    pyuff.UFF(str(path)).write_sets([n2411, d55], mode="overwrite")
    return np.array([r[i] for i in nodes])  # expected unscaled shape in 2411 order


@pytest.mark.parametrize("modal_m, factor", [(4.0, 0.5), (1.0, 1.0)])
def test_foreign_file_rescaled_and_reordered(tmp_path, modal_m, factor):
    """Mass normalisation: psi = phi / sqrt(m_r), so m_r = 4 halves the shape (m_r <= 0 is
    refused: tests/test_robustness_files.py).
    The 55 node order (30, 10, 20) differs from 2411 (10, 20, 30) and must be undone."""
    path = tmp_path / "supplier_pin.unv"
    expected = _foreign(path, [30, 10, 20], modal_m)
    data = read_uff(path)
    np.testing.assert_array_equal(data.point_ids, [10, 20, 30])
    np.testing.assert_array_equal(data.shapes[0], factor * expected)
    assert data.frequencies_hz[0] == 1000.0 and data.damping_ratios[0] == 0.02
    assert (data.mode_n[0], data.mode_m[0], data.mode_kind) == (-1, -1, ("-",))
    assert data.name == "supplier_pin" and "supplier_pin.unv" in data.description
    assert read_uff(path, name="pin").name == "pin"


def test_six_dof_set_uses_translations(tmp_path):
    """Data characteristic 3 (6 values per node): r1..r3 are the translations."""
    path = tmp_path / "six.uff"
    expected = _foreign(path, [10, 20, 30], 1.0, six_dof=True)
    np.testing.assert_array_equal(read_uff(path).shapes[0], expected)


def test_55_node_missing_from_2411(tmp_path):
    """A dataset 55 node missing from dataset 2411 is refused, naming the file and the node."""
    path = tmp_path / "bad.uff"
    _foreign(path, [10, 20, 30, 40], 1.0)
    with pytest.raises(ParameterError, match="2411") as exc:
        read_uff(path)
    assert str(path) in str(exc.value) and exc.value.value == [40]


def test_missing_file(tmp_path):
    """Documented interface: a missing file is refused with its path."""
    path = tmp_path / "nope.uff"
    with pytest.raises(ParameterError) as exc:
        read_uff(path)
    assert str(path) in str(exc.value)


def test_file_with_only_2411(tmp_path):
    """A file without dataset 55 is refused with its path."""
    path = tmp_path / "nodes_only.uff"
    one = np.ones(2, int)
    pyuff.UFF(str(path)).write_sets(
        pyuff.prepare_2411(
            node_nums=np.array([1, 2]),
            def_cs=one,
            disp_cs=one,
            color=one,
            x=np.array([0.0, 0.1]),
            y=np.zeros(2),
            z=np.zeros(2),
        ),
        mode="overwrite",
    )
    with pytest.raises(ParameterError, match="dataset 55") as exc:
        read_uff(path)
    assert str(path) in str(exc.value)


def test_write_to_missing_folder(tmp_path):
    """Documented interface: writing into a missing folder is refused and nothing is
    created."""
    path = tmp_path / "no_such_dir" / "disc.uff"
    with pytest.raises(ParameterError, match="does not exist") as exc:
        write_uff(path, _synthetic())
    assert str(path) in str(exc.value)
    assert os.listdir(tmp_path) == []


def test_write_to_unwritable_folder(tmp_path, monkeypatch):
    """Documented interface: an unwritable folder is refused with the target path and
    nothing is left."""
    folder = tmp_path / "readonly"
    folder.mkdir()
    folder.chmod(0o555)
    target = folder / "disc.uff"
    try:
        (folder / "probe").touch()  # succeeds when running as root (permissions ignored)
        (folder / "probe").unlink()
        real_open = builtins.open

        def deny(file, *args, **kwargs):  # then emulate the EACCES the OS would give
            if isinstance(file, (str, os.PathLike)) and os.path.dirname(os.path.abspath(file)) == str(folder):
                raise PermissionError(errno.EACCES, "Permission denied", str(file))
            return real_open(file, *args, **kwargs)

        monkeypatch.setattr(builtins, "open", deny)
    except PermissionError:
        pass
    try:
        with pytest.raises(ParameterError, match="cannot create") as exc:
            write_uff(target, _synthetic())
    finally:
        monkeypatch.undo()
        folder.chmod(0o755)
    assert str(target) in str(exc.value)
    assert os.listdir(folder) == []


def test_failed_write_leaves_nothing(tmp_path, monkeypatch):
    """pyuff's 55 writer fails after writing part of a set: no partial file at the
    target, no temporary file, and an existing file is left untouched."""

    def broken(fh, dset):
        fh.write("    -1\n    55\npartial")
        raise RuntimeError("disk full (simulated)")

    monkeypatch.setattr(pyuff.pyuff, "_write55", broken)
    path = tmp_path / "disc.uff"
    with pytest.raises(RuntimeError, match="simulated"):
        write_uff(path, _synthetic())
    assert os.listdir(tmp_path) == []
    path.write_text("previous good file")
    with pytest.raises(RuntimeError, match="simulated"):
        write_uff(path, _synthetic())
    assert os.listdir(tmp_path) == ["disc.uff"]
    assert path.read_text() == "previous good file"
