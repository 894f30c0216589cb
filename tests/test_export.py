"""Export of the linear model (brakesqueal.assembly.export) and ``brakesqueal linearize``:
.mat / .npz round trip (eigenvalues, names, units), MATLAB compatibility of the .mat file,
atomic writes and refused input.

Expected numbers: the eigenvalues of the model before export (scipy.linalg.eigvals of its A),
the model's own names and units, second_order_form of the same model; for the command line the default scenario's
regression values (tests/reference/regression.json: mu(V=1), the unstable 2645.4 Hz mode).
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.io
from scipy import linalg
from scipy.optimize import linear_sum_assignment

from brakesqueal.analysis.cea import cea, coordinate_labels
from brakesqueal.assembly.export import FORMAT, export_linear_model, load_linear_model
from brakesqueal.assembly.linear import StateSpace, linear_model, second_order_form
from brakesqueal.cli import main
from brakesqueal.errors import NumericalError, ParameterError

import _reference as ref

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "scenarios" / "fig5_5_tuned.toml"


def _max_rel_mismatch(a, b):
    cost = np.abs(a[:, None] - b[None, :]) / np.abs(b)[None, :]
    r, c = linear_sum_assignment(cost)
    return float(cost[r, c].max())


@pytest.fixture(scope="module")
def model(fig55_system):
    s = fig55_system
    ss = linear_model(s)
    extra = {
        "coordinate_labels": coordinate_labels(s),
        "friction_coefficient": ss.parameters["contact"]["mu0"],
        "n_disc_modes": s.nd,
        "n_pin_modes": s.np_,
        "friction_slope_included": False,
        "scenario_name": "fig5_5_tuned",
        "nested": {"a": [1, 2.5], "b": "x"},
    }
    return s, ss, extra


@pytest.mark.validation
@pytest.mark.parametrize("suffix", [".mat", ".npz"])
def test_round_trip(tmp_path, model, suffix):
    """Write, load, rebuild: the loaded StateSpace has the same A, B, C, D, eigenvalues (to
    1e-9 relative; the doubles are stored exactly), names, units, name and parameters; the
    file's M, Cd, K equal second_order_form of the model and rebuild the same eigenvalues;
    cea of the loaded model names the pin modes from the stored coordinate labels."""
    s, ss, extra = model
    path = export_linear_model(tmp_path / f"model{suffix}", ss, extra)
    assert path == tmp_path / f"model{suffix}" and [p.name for p in tmp_path.iterdir()] == [path.name]
    back = load_linear_model(path)
    for k in ("A", "B", "C", "D"):
        np.testing.assert_array_equal(getattr(back, k), getattr(ss, k))
    for k in ("states", "inputs", "outputs", "state_units", "input_units", "output_units", "name"):
        assert getattr(back, k) == getattr(ss, k), k
    assert back.parameters["disc"] == ss.parameters["disc"] and back.parameters["contact"] == ss.parameters["contact"]
    assert back.parameters["extra"] == extra
    lam0 = linalg.eigvals(ss.A)
    assert _max_rel_mismatch(linalg.eigvals(back.A), lam0) < 1e-9
    # the second-order fields
    if suffix == ".mat":
        raw = scipy.io.loadmat(path)
    else:
        with np.load(path, allow_pickle=False) as z:
            raw = {k: z[k] for k in z.files}
    M, C, K = second_order_form(ss, s.nd, s.np_)
    for key, want in (("M", M), ("Cd", C), ("K", K)):
        np.testing.assert_array_equal(raw[key], want)
    n = s.n
    A2 = np.block(
        [[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(raw["M"], raw["K"]), -np.linalg.solve(raw["M"], raw["Cd"])]]
    )
    assert _max_rel_mismatch(linalg.eigvals(A2), lam0) < 1e-9
    np.testing.assert_array_equal(np.ravel(raw["q_index"]), np.r_[0 : s.nd, 2 * s.nd : 2 * s.nd + s.np_])
    assert float(np.ravel(raw["friction_coefficient"])[0]) == extra["friction_coefficient"]
    top = max(cea(back), key=lambda m: m.real_part_per_s)
    assert top.eigenvalue == max(cea(ss), key=lambda m: m.real_part_per_s).eigenvalue  # doubles stored exactly
    assert {(c.body, c.name) for c in top.components[:2]} == {("disc", "(3,0)c"), ("pin", "bending_y 2")}


@pytest.mark.validation
def test_mat_file_is_matlab_shaped(tmp_path, model):
    """What MATLAB sees (scipy.io.whosmat reads the MATLAB class of each variable): names and
    units are cell arrays (n x 1) of char, matrices double, name/format/parameters char, the
    scalar extras double; loadmat gives every cell entry as a str array; parameters is JSON."""
    s, ss, extra = model
    path = export_linear_model(tmp_path / "m.mat", ss, extra)
    info = {name: (shape, cls) for name, shape, cls in scipy.io.whosmat(path)}
    for key, names in (
        ("state_names", ss.states),
        ("state_units", ss.state_units),
        ("input_names", ss.inputs),
        ("output_names", ss.outputs),
        ("output_units", ss.output_units),
        ("coordinate_labels", extra["coordinate_labels"]),
    ):
        assert info[key] == ((len(names), 1), "cell"), key
    for key, shape in (
        ("A", (88, 88)),
        ("B", (88, 1)),
        ("C", (156, 88)),
        ("M", (44, 44)),
        ("Cd", (44, 44)),
        ("K", (44, 44)),
    ):
        assert info[key] == (shape, "double"), key
    for key in ("name", "format", "parameters", "scenario_name"):
        assert info[key][1] == "char", key
    assert info["friction_coefficient"] == ((1, 1), "double") and info["n_pin_modes"][0] == (1, 1)
    assert "nested" not in info and "coordinate_labels" in info  # non-scalar extras only in the JSON
    raw = scipy.io.loadmat(path)
    cell = raw["state_names"]
    assert cell.dtype == object and all(isinstance(x, np.ndarray) and x.dtype.kind == "U" for x in cell.ravel())
    assert [str(x[0]) for x in cell.ravel()] == list(ss.states)
    assert str(raw["format"][0]) == FORMAT
    params = json.loads(str(raw["parameters"][0]))
    assert params["extra"]["nested"] == {"a": [1, 2.5], "b": "x"} and params["model"]["contact"]["dmu_dV"] == 0.0


@pytest.mark.validation
@pytest.mark.parametrize("suffix", [".mat", ".npz"])
def test_small_model_with_no_inputs_and_empty_units(tmp_path, suffix):
    """Empty input lists (0-column B) and empty unit strings survive both formats."""
    A = np.array([[0.0, 1.0], [-4.0, -0.1]])
    ss = StateSpace(
        A,
        np.zeros((2, 0)),
        np.array([[1.0, 0.0]]),
        np.zeros((1, 0)),
        ("x", "v"),
        (),
        ("y",),
        ("", "m/s"),
        (),
        ("",),
        name="osc",
        parameters={"k": 4.0},
    )
    back = load_linear_model(export_linear_model(tmp_path / f"o{suffix}", ss))
    assert back.B.shape == (2, 0) and back.D.shape == (1, 0) and back.inputs == () and back.input_units == ()
    assert back.state_units == ("", "m/s") and back.output_units == ("",) and back.parameters["k"] == 4.0
    np.testing.assert_array_equal(back.A, A)


# (d) refused input and atomic writes -----------------------------------------------------------
@pytest.mark.validation
def test_bad_paths_are_refused_by_name(tmp_path, model):
    """Documented interface: wrong suffix, missing folder, unreadable, truncated or foreign
    files are refused by name and nothing is created."""
    _, ss, _ = model
    with pytest.raises(ParameterError, match=r"path = '.*model\.txt' is invalid: must end in \.mat"):
        export_linear_model(tmp_path / "model.txt", ss)
    missing = tmp_path / "no" / "such" / "model.mat"
    with pytest.raises(ParameterError, match=r"folder .*such' does not exist") as exc:
        export_linear_model(missing, ss)
    assert exc.value.name == "path" and exc.value.value == str(missing)
    assert list(tmp_path.iterdir()) == []  # nothing created, not even the folder
    with pytest.raises(ParameterError, match="must be an existing"):
        load_linear_model(tmp_path / "absent.npz")
    with pytest.raises(ParameterError, match="must end in"):
        load_linear_model(tmp_path / "model.h5")
    (tmp_path / "junk.mat").write_bytes(b"not a mat file at all" * 10)
    with pytest.raises(ParameterError, match="junk.mat"):
        load_linear_model(tmp_path / "junk.mat")
    for suffix in (".mat", ".npz"):  # truncated copies of good files
        good = export_linear_model(tmp_path / f"good{suffix}", model[1])
        (tmp_path / f"cut{suffix}").write_bytes(good.read_bytes()[:300])
        with pytest.raises(ParameterError, match=f"cut\\{suffix}' is invalid: cannot be read"):
            load_linear_model(tmp_path / f"cut{suffix}")
    np.savez(tmp_path / "other.npz", A=np.eye(2))
    with pytest.raises(ParameterError, match="not a brakesqueal linear model"):
        load_linear_model(tmp_path / "other.npz")


def _failing():
    """A writer that puts some bytes into the file and then fails (a full disc, a crash)."""

    def fake(fh, *a, **k):
        fh.write(b"half a file")
        raise OSError(28, "No space left on device")

    return fake


@pytest.mark.validation
@pytest.mark.parametrize(
    "suffix,target,exc",
    [
        (".mat", (scipy.io, "savemat"), OSError),
        (".npz", (np, "savez_compressed"), OSError),
        (".npz", (np, "savez_compressed"), KeyboardInterrupt),
    ],
)
def test_failed_write_leaves_nothing(tmp_path, monkeypatch, model, suffix, target, exc):
    """A write that fails half-way (simulated: the library writer writes bytes and raises)
    leaves no file and no temporary file; an existing file of that name is left as it was."""
    _, ss, extra = model
    mod, attr = target
    if exc is OSError:
        monkeypatch.setattr(mod, attr, _failing())
    else:

        def interrupt(fh, *a, **k):
            fh.write(b"x")
            raise KeyboardInterrupt

        monkeypatch.setattr(mod, attr, interrupt)
    with pytest.raises(exc):
        export_linear_model(tmp_path / f"m{suffix}", ss, extra)
    assert list(tmp_path.iterdir()) == []
    old = tmp_path / f"keep{suffix}"
    old.write_bytes(b"previous version")
    with pytest.raises(exc):
        export_linear_model(old, ss, extra)
    assert old.read_bytes() == b"previous version" and [p.name for p in tmp_path.iterdir()] == [old.name]


@pytest.mark.validation
def test_non_finite_or_unserialisable_model_is_refused(tmp_path, model):
    """Documented interface: a NaN in A and a non-JSON extra are refused before anything is
    written."""
    _, ss, _ = model
    A = ss.A.copy()
    A[3, 4] = np.nan
    bad = StateSpace(
        A,
        ss.B,
        ss.C,
        ss.D,
        ss.states,
        ss.inputs,
        ss.outputs,
        ss.state_units,
        ss.input_units,
        ss.output_units,
        name="bad",
    )
    with pytest.raises(NumericalError, match="NaN"):
        export_linear_model(tmp_path / "bad.mat", bad)
    with pytest.raises(ParameterError, match="extra"):
        export_linear_model(tmp_path / "bad.npz", ss, {"f": object()})
    assert list(tmp_path.iterdir()) == []


# command line -------------------------------------------------------------------------------
@pytest.fixture
def fast_build(monkeypatch, fig55_system):
    """Reuse the session's build of the default file inside the CLI (the build is tested elsewhere)."""
    from brakesqueal.scenario import Scenario

    monkeypatch.setattr(Scenario, "build_system", lambda self: fig55_system)


@pytest.mark.regression
def test_cli_linearize(tmp_path, fast_build, capsys, model):
    """linearize writes the model at mu(V=1); --mu and --friction-slope change it; the stored
    scenario, mu and least stable mode are in the file (regression values fig5_5.*: mu(V=1)
    0.1501322, the 2645.4 Hz mode, 2 unstable modes with the disc rotating)."""
    out = tmp_path / "model.npz"
    assert main(["linearize", str(DEFAULT), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    mu = ref.value("fig5_5.friction_coefficient_at_v1")
    f0 = ref.value("fig5_5.cea.frequency_hz")
    assert "88 states" in text and f"mu = {mu:.7f}" in text and f"{f0:.1f} Hz" in text
    back = load_linear_model(out)
    np.testing.assert_array_equal(back.A, model[1].A)
    ex = back.parameters["extra"]
    assert ex["scenario"]["contact"]["normal_stiffness_per_length"] == 2.9e9
    assert ex["friction_coefficient"] == ref.approx("fig5_5.friction_coefficient_at_v1")
    assert not ex["friction_slope_included"] and ex["unstable_count"] == 2
    # with the disc rotating the mode is 2.7e-7 above the regression value at rest (test_cea)
    assert ex["least_stable_frequency_hz"] == pytest.approx(f0, rel=1e-6)
    mat = tmp_path / "model_mu.mat"
    assert main(["linearize", str(DEFAULT), "--out", str(mat), "--mu", "0.3", "--friction-slope"]) == 0
    capsys.readouterr()
    b2 = load_linear_model(mat)
    assert b2.parameters["contact"]["mu0"] == 0.3 and b2.parameters["contact"]["dmu_dV"] != 0.0
    assert b2.parameters["extra"]["friction_slope_included"] is True


@pytest.mark.validation
@pytest.mark.parametrize(
    "out,extra_args,key",
    [
        ("model.txt", [], "--out = '{p}' is invalid: must end in .mat"),
        ("missing/model.mat", [], "--out = '{p}' is invalid: its folder"),
        ("model.mat", ["--mu", "inf"], "--mu = 'inf'"),
    ],
)
def test_cli_linearize_bad_input(tmp_path, capsys, out, extra_args, key):
    """Documented interface: exit 2, one line naming --out or --mu, nothing written."""
    p = tmp_path / out
    assert main(["linearize", str(DEFAULT), "--out", str(p), *extra_args]) == 2
    err = capsys.readouterr().err
    assert key.format(p=p) in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.validation
def test_cli_linearize_subprocess_exit_code(tmp_path):
    """The entry point as a user runs it: exit status 2, one line naming --out, no traceback."""
    r = subprocess.run(
        [sys.executable, "-m", "brakesqueal.cli", "linearize", str(DEFAULT), "--out", str(tmp_path / "m.csv")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "--out" in r.stderr and "m.csv" in r.stderr and "Traceback" not in r.stderr
    assert list(tmp_path.iterdir()) == []
