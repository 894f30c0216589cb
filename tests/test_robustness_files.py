"""Damaged supplier files are refused before use: UFF 2411 / 55.

Expected behaviour is the documented interface (brakesqueal.modal.uff module notes,
docs/robustness.md): a damaged file raises a one-line DataFileError naming the file, the dataset and
the fault; an intact one reads as before. The generated cases (hypothesis) hold the property
"read equal to the intact file, or refused cleanly".
"""

from __future__ import annotations

import re
import struct
from pathlib import Path

import numpy as np
import pytest
import pyuff
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from brakesqueal.errors import BrakeSquealError, DataFileError, ParameterError
from brakesqueal.modal.data import ModalData
from brakesqueal.modal.uff import read_uff, write_uff

pytestmark = pytest.mark.validation


def _disc_like(n_modes: int = 31, n_points: int = 384) -> ModalData:
    """Synthetic data of the size of the default disc's UFF (31 modes, 384 nodes), ascending
    frequencies, seeded shapes."""
    rng = np.random.default_rng(14)
    phi = np.linspace(0, 2 * np.pi, n_points, endpoint=False)
    xyz = np.column_stack([0.15 * np.cos(phi), 0.15 * np.sin(phi), 0.01 + 0 * phi])
    return ModalData(
        np.linspace(600.0, 19000.0, n_modes),
        np.full(n_modes, 1e-3),
        np.arange(1, n_points + 1),
        xyz,
        rng.standard_normal((n_modes, n_points, 3)),
        np.full(n_modes, -1),
        np.full(n_modes, -1),
        ("-",) * n_modes,
        "disc",
        "synthetic disc",
    )


def _small() -> ModalData:
    return _disc_like(4, 6)


def _same(a: ModalData, b: ModalData) -> bool:
    return (
        a.n_modes == b.n_modes
        and np.array_equal(a.point_ids, b.point_ids)
        and np.array_equal(a.point_coords, b.point_coords)
        and np.allclose(a.shapes, b.shapes, rtol=5e-6, atol=0)
        and np.allclose(a.frequencies_hz, b.frequencies_hz, rtol=5e-6, atol=0)
    )


def _refused(path, exc: BaseException) -> None:
    """A clean refusal: one of ours, one line, naming the file."""
    assert isinstance(exc, BrakeSquealError), repr(exc)
    assert "\n" not in str(exc) and str(path) in str(exc), str(exc)


def test_reported_case_disc_cut_to_half_is_refused(tmp_path):
    """A reported case: a disc UFF (31 modes) cut to half its length read 14 modes without a
    word; now refused, naming the file, the cut dataset and the truncation."""
    path = tmp_path / "disc.uff"
    write_uff(path, _disc_like())
    raw = path.read_bytes()
    path.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(DataFileError, match=r"dataset 55 \(no\. \d+ in the file, line \d+\): is cut off") as exc:
        read_uff(path)
    _refused(path, exc.value)


def test_cut_at_a_dataset_boundary_is_refused(tmp_path):
    """A cut exactly after a closing delimiter leaves a valid-looking file; our 'mode k of N'
    tags show the missing modes."""
    path = tmp_path / "disc.uff"
    write_uff(path, _small())
    raw = path.read_bytes()
    ends = [m.end() for m in re.finditer(rb"    -1\n", raw)]
    path.write_bytes(raw[: ends[5]])  # 2411 + two of the four modes
    with pytest.raises(DataFileError, match="announces 4 modes and holds 2"):
        read_uff(path)


def _foreign(
    path,
    *,
    modal_m=(1.0, 1.0),
    freqs=(100.0, 200.0),
    mode_n=(1, 2),
    nodes55=(1, 2),
    values=None,
    units_code=None,
    xyz=None,
):
    """A two-mode file as another tool writes it (pyuff directly, untagged ID lines)."""
    one = np.ones(2, int)
    xyz = np.array([[0.0, 0, 0], [0.1, 0, 0]]) if xyz is None else np.asarray(xyz)
    sets = (
        []
        if units_code is None
        else [
            pyuff.prepare_164(
                units_code=units_code,
                units_description="u",
                temp_mode=1,
                length=1.0,
                force=1.0,
                temp=1.0,
                temp_offset=273.15,
            )
        ]
    )
    sets.append(
        pyuff.prepare_2411(
            node_nums=np.array([1, 2]),
            def_cs=one,
            disp_cs=one,
            color=one,
            x=xyz[:, 0].copy(),
            y=xyz[:, 1].copy(),
            z=xyz[:, 2].copy(),
        )
    )
    for k in range(2):
        v = np.ones((len(nodes55), 3)) if values is None else values[k]
        sets.append(
            pyuff.prepare_55(
                model_type=1,
                analysis_type=2,
                data_ch=2,
                spec_data_type=8,
                data_type=2,
                n_data_per_node=3,
                r1=v[:, 0].copy(),
                r2=v[:, 1].copy(),
                r3=v[:, 2].copy(),
                node_nums=np.array(nodes55),
                load_case=k + 1,
                mode_n=mode_n[k],
                freq=freqs[k],
                modal_m=modal_m[k],
                modal_damp_vis=0.01,
            )
        )
    pyuff.UFF(str(path)).write_sets(sets, mode="overwrite")


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(modal_m=(1.0, 0.0)), r"dataset 55 \(no\. 3 .*modal mass 0: must be > 0"),
        (dict(modal_m=(-2.0, 1.0)), r"dataset 55 \(no\. 2 .*modal mass -2: must be > 0"),
        (dict(freqs=(200.0, 100.0), mode_n=(1, 2)), r"no\. 3 .*ascending order of frequency \(unsorted\)"),
        (dict(mode_n=(1, 1)), r"no\. 3 .*mode number 1 appears twice"),
        (dict(freqs=(100.0, 100.0), mode_n=(0, 0)), r"no\. 3 .*repeats the mode before it"),
        (dict(nodes55=(1, 3)), r"no\. 2 .*node\(s\) \[3\] that no dataset 2411 defines"),
        (dict(nodes55=(1,)), r"no\. 2 .*1 node values for 2 nodes of dataset 2411"),
        (dict(units_code=2), r"dataset 164 \(no\. 1 .*units code 2 \(u\) is not SI"),
        (dict(values=[np.array([[1.0, np.nan, 0], [1, 1, 1]]), np.ones((2, 3))]), r"no\. 2 .*field r2 holds 1 NaN"),
        (
            dict(values=[np.ones((2, 3)), np.array([[1.0, 0, 0], [1, np.inf, 1]])]),
            r"no\. 3 .*field r2 holds 1 NaN or inf",
        ),
        (dict(xyz=[[0.0, 0, 0], [np.nan, 0, 0]]), r"dataset 2411 \(no\. 1 .*field x holds 1 NaN"),
    ],
)
def test_damaged_supplier_file_refused(tmp_path, kwargs, match):
    """Each fault of a damaged supplier file, refused naming file, dataset and fault (one line)."""
    path = tmp_path / "supplier.unv"
    _foreign(path, **kwargs)
    with pytest.raises(DataFileError, match=match) as exc:
        read_uff(path)
    _refused(path, exc.value)


def test_intact_foreign_file_still_reads(tmp_path):
    """Control for the table above: the same writer without a fault reads (two modes)."""
    path = tmp_path / "supplier.unv"
    _foreign(path, units_code=1)
    assert read_uff(path).n_modes == 2


def test_units_on_id_line_refused(tmp_path):
    """Our files state their units on ID line 4; millimetres are refused."""
    path = tmp_path / "disc.uff"
    write_uff(path, _small())
    path.write_bytes(path.read_bytes().replace(b"units length=m ", b"units length=mm "))
    with pytest.raises(DataFileError, match=r"units \{'length': 'mm'\}"):
        read_uff(path)


def test_line_deleted_in_node_records_refused(tmp_path):
    """One line deleted in dataset 2411 shifts the node / coordinate pairs: refused with the line."""
    path = tmp_path / "disc.uff"
    write_uff(path, _small())
    lines = path.read_bytes().splitlines(keepends=True)
    path.write_bytes(b"".join(lines[:4] + lines[5:]))
    with pytest.raises(DataFileError, match=r"dataset 2411 .*record at line 5 is not a node record"):
        read_uff(path)


# generated damage ------------------------------------------------------------------------
_SETTINGS = dict(deadline=2000, database=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


#: what a damaged file may give: the intact data, or a clean refusal naming the file
OUTCOMES = ("equal", "refused")


def _check_case(path, raw: bytes, original: ModalData) -> str:
    """Write ``raw`` to ``path`` and read it: 'equal' (read as ``original``), 'refused' (a clean
    BrakeSquealError naming the file) or 'different' (read as other data: the fault)."""
    path.write_bytes(raw)
    try:
        back = read_uff(path)
    except BrakeSquealError as exc:
        _refused(path, exc)
        return "refused"
    return "equal" if _same(back, original) else "different"


def _property_truncation(tmp_path, offset_fraction: float) -> str:
    path = tmp_path / "cut.uff"
    write_uff(path, _small())
    raw = path.read_bytes()
    return _check_case(path, raw[: int(offset_fraction * len(raw))], _small())


def _property_injection(tmp_path, token_fraction: float, bad: str) -> str:
    path = tmp_path / "nan.uff"
    write_uff(path, _small())
    raw = path.read_bytes()
    numbers = [m for m in re.finditer(rb"-?\d\.\d+[eE][-+]\d+", raw)]
    m = numbers[min(int(token_fraction * len(numbers)), len(numbers) - 1)]
    return _check_case(path, raw[: m.start()] + bad.encode().rjust(m.end() - m.start()) + raw[m.end() :], _small())


def _property_node_deletion(tmp_path, dataset_fraction: float, node_fraction: float) -> str:
    path = tmp_path / "nodes.uff"
    write_uff(path, _small())
    lines = path.read_bytes().splitlines(keepends=True)
    heads = [j for j, ln in enumerate(lines) if ln.strip() in (b"2411", b"55")]
    h = heads[min(int(dataset_fraction * len(heads)), len(heads) - 1)]
    first = h + (1 if lines[h].strip() == b"2411" else 9)  # node records start here
    end = next(j for j in range(first, len(lines)) if lines[j].rstrip() == b"    -1")
    j = first + 2 * min(int(node_fraction * (end - first) / 2), (end - first) // 2 - 1)
    return _check_case(path, b"".join(lines[:j] + lines[j + 2 :]), _small())


@settings(max_examples=25, **_SETTINGS)
@given(st.floats(0.0, 1.0))
def test_generated_truncations(tmp_path, offset_fraction):
    """Property: a file cut at any byte reads equal to the intact one or is refused cleanly."""
    assert _property_truncation(tmp_path, offset_fraction) in OUTCOMES


@settings(max_examples=25, **_SETTINGS)
@given(st.floats(0.0, 1.0), st.sampled_from(["NaN", "nan", "inf", "-inf", "Infinity"]))
def test_generated_nan_injection(tmp_path, token_fraction, bad):
    """Property: NaN / inf written over any number of the file: equal data or refused cleanly."""
    assert _property_injection(tmp_path, token_fraction, bad) in OUTCOMES


@settings(max_examples=20, **_SETTINGS)
@given(st.floats(0.0, 1.0), st.floats(0.0, 1.0))
def test_generated_node_deletions(tmp_path, dataset_fraction, node_fraction):
    """Property: a node record (label and values) deleted in 2411 or a 55: refused cleanly."""
    assert _property_node_deletion(tmp_path, dataset_fraction, node_fraction) in OUTCOMES


@pytest.mark.slow
@settings(max_examples=400, **_SETTINGS)
@given(st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.sampled_from(["NaN", "inf", "-inf"]))
def test_generated_damage_long(tmp_path, a, b, c, bad):
    """The three properties above with a long budget (slow tier)."""
    outcomes = (
        _property_truncation(tmp_path, a),
        _property_injection(tmp_path, b, bad),
        _property_node_deletion(tmp_path, b, c),
    )
    assert all(o in OUTCOMES for o in outcomes), outcomes


# linear models read back (.mat / .npz) ----------------------------------------------------------
def _model_file(tmp_path, suffix: str, edit) -> Path:
    """A small exported model whose stored variables are changed by ``edit(dict)``."""
    import scipy.io

    from brakesqueal.assembly.export import export_linear_model
    from brakesqueal.assembly.linear import StateSpace

    ss = StateSpace(
        np.array([[0.0, 1.0], [-4.0, -0.1]]),
        np.array([[0.0], [1.0]]),
        np.array([[1.0, 0.0]]),
        np.zeros((1, 1)),
        ("x", "v"),
        ("f",),
        ("y",),
        ("m", "m/s"),
        ("N",),
        ("m",),
        name="osc",
    )
    path = export_linear_model(tmp_path / f"osc{suffix}", ss)
    if suffix == ".npz":
        with np.load(path, allow_pickle=False) as raw:
            data = {k: raw[k] for k in raw.files}
        edit(data)
        np.savez(path, **data)
    else:
        data = {k: v for k, v in scipy.io.loadmat(path).items() if not k.startswith("__")}
        edit(data)
        scipy.io.savemat(path, data)
    return path


@pytest.mark.parametrize("suffix", [".mat", ".npz"])
@pytest.mark.parametrize(
    "edit, match",
    [
        (
            lambda d: d["A"].__setitem__((1, 0), np.nan),
            r"variable A: holds 1 NaN or inf entries \(first at row 2, column 1\)",
        ),
        (lambda d: d.__setitem__("B", np.ones((3, 1))), r"variable B: is 3 x 1, but the name lists give 2 x 1"),
        (lambda d: d.__setitem__("D", np.array([[np.inf]])), r"variable D: holds 1 NaN or inf"),
    ],
)
def test_damaged_linear_model_refused(tmp_path, suffix, edit, match):
    """A model file with NaN entries or matrices that do not fit its names is refused naming the
    file and the variable (brakesqueal.assembly.export module notes)."""
    from brakesqueal.assembly.export import load_linear_model

    path = _model_file(tmp_path, suffix, edit)
    with pytest.raises(DataFileError, match=match) as exc:
        load_linear_model(path)
    _refused(path, exc.value)


# SSP packages ------------------------------------------------------------------------------------
_SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
  xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="s">
 <ssd:System name="s"><ssd:Elements>
  <ssd:Component name="rig" type="application/x-fmu-sharedlibrary" source="resources/Rig.fmu">
   <ssd:Connectors><ssd:Connector name="speed" kind="output"/></ssd:Connectors>
   <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
    <ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>
     <ssv:Parameter name="{name}"><ssv:Real value="{value}"/></ssv:Parameter>
    </ssv:Parameters></ssv:ParameterSet>
   </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
  </ssd:Component>
 </ssd:Elements></ssd:System>
</ssd:SystemStructureDescription>
"""
_MD = """<?xml version="1.0"?><fmiModelDescription fmiVersion="2.0" modelName="Rig" guid="x">
<CoSimulation modelIdentifier="Rig"/><ModelVariables>
<ScalarVariable name="speed_rpm" valueReference="0" causality="parameter" variability="tunable">
<Real start="4"/></ScalarVariable>
<ScalarVariable name="speed" valueReference="1" causality="output"><Real/></ScalarVariable>
</ModelVariables></fmiModelDescription>"""


def _package(path, name="speed_rpm", value="4.0", with_fmu=True):
    import io
    import zipfile

    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr("SystemStructure.ssd", _SSD.format(name=name, value=value))
        if with_fmu:
            fmu = io.BytesIO()
            with zipfile.ZipFile(fmu, "w") as inner:
                inner.writestr("modelDescription.xml", _MD)
            zf.writestr("resources/Rig.fmu", fmu.getvalue())
    return path


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(with_fmu=False), r"component rig: its FMU 'resources/Rig.fmu' names no file inside the package"),
        (
            dict(name="speed_rmp"),
            r"component rig parameter bindings: name 1 variable\(s\) that FMU "
            r"'resources/Rig.fmu' does not define: speed_rmp",
        ),
        (dict(value="NaN"), r"component rig parameter bindings: set speed_rpm to NaN or inf"),
    ],
)
def test_damaged_ssp_package_refused(tmp_path, kwargs, match):
    """A package with a missing FMU, a parameter set naming an unknown variable or a NaN value is
    refused naming package, component and fault (brakesqueal.cosim.ssp_read module notes)."""
    from brakesqueal.cosim.ssp_read import read_ssp

    path = _package(tmp_path / "rig.ssp", **kwargs)
    with pytest.raises(DataFileError, match=match) as exc:
        read_ssp(path)
    _refused(path, exc.value)


def test_intact_ssp_package_reads(tmp_path):
    """Control for the table above: the same package without a fault."""
    from brakesqueal.cosim.ssp_read import read_ssp

    system = read_ssp(_package(tmp_path / "rig.ssp"))
    assert system.instances[0].model == "Rig" and system.instances[0].parameters == {"speed_rpm": 4.0}


# FRFs (UFF 58) -----------------------------------------------------------------------------------
@pytest.mark.parametrize("binary", [True, False])
def test_damaged_frf_file_refused(tmp_path, binary):
    """A UFF 58 file cut short, or holding NaN values, is refused naming file and dataset
    (brakesqueal.modal.uff58 module notes); the intact file reads its two FRFs."""
    from brakesqueal.modal.uff58 import FrfRecord, read_uff58, write_uff58

    f = np.linspace(100.0, 200.0, 101)
    recs = [FrfRecord(f, (1 + 1j) / (1 + f), "mobility", f"r{k}", "f") for k in range(2)]
    path = tmp_path / "frf.uff"
    write_uff58(path, recs, binary=binary)
    assert len(read_uff58(path)) == 2
    raw = path.read_bytes()
    path.write_bytes(raw[: int(0.8 * len(raw))])
    with pytest.raises(DataFileError, match=r"dataset 58 \(no\. 2 .*is cut off") as exc:
        read_uff58(path)
    _refused(path, exc.value)
    write_uff58(path, recs, binary=binary)
    raw = path.read_bytes()
    if binary:  # an exact double of the FRFs
        old = struct.pack("<d", recs[1].values[60].real)
        assert raw.count(old) >= 1
        raw = raw.replace(old, struct.pack("<d", np.nan))
    else:  # a number near the end of the second dataset's values
        m = list(re.finditer(rb"-?\d\.\d+e[-+]\d\d", raw))[-5]
        raw = raw[: m.start()] + b"NaN".rjust(m.end() - m.start()) + raw[m.end() :]
    path.write_bytes(raw)
    with pytest.raises(DataFileError, match=r"dataset 58 \(no\. \d .*field data holds \d+ NaN"):
        read_uff58(path)
    with pytest.raises(ParameterError, match="must be finite"):  # and the writer refuses NaN (58b wrote 0)
        write_uff58(path, [FrfRecord(f, f * np.nan, "mobility", "r", "f")], binary=binary)


def test_modal_inputs_report_what_entered_the_model(tmp_path):
    """The summary's modal_inputs (brakesqueal.studies.run.status): the file, its SHA-256, the modes it
    holds and those used below max_frequency, with their frequency ranges."""
    import hashlib
    from types import SimpleNamespace

    from brakesqueal.studies.run.status import component_inputs

    path = tmp_path / "disc.uff"
    data = _disc_like()
    write_uff(path, data)
    used = data.frequencies_hz <= 5000.0
    comp = SimpleNamespace(omega=2 * np.pi * data.frequencies_hz[used], source="modal data: synthetic disc")
    rep = component_inputs(SimpleNamespace(max_frequency=5000.0), comp, path)
    assert rep["modal_file"] == str(path) and rep["modal_file_sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()
    assert rep["modes_in_file"] == 31 and rep["modes_used"] == int(used.sum()) == 8
    assert rep["frequency_range_hz"] == pytest.approx([600.0, data.frequencies_hz[used].max()], rel=5e-6)
    assert rep["file_frequency_range_hz"] == pytest.approx([600.0, 19000.0], rel=5e-6)
