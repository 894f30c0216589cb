"""The speed-dependent QEP of a model's system matrices (brakesqueal.analysis.qep, the `qep`
command): round trip against `cea`, analytic cases, dense solvers against each other, the
matrix files, refused input, tracking."""

import json
from pathlib import Path

import numpy as np
import pytest
import scipy.io
import scipy.sparse as sparse

from brakesqueal.analysis.cea import cea
from brakesqueal.analysis.qep import SpeedMatrices, check_matrices, dense_modes
from brakesqueal.analysis.qep_tracking import track_modes
from brakesqueal.assembly.speed_matrices import reassembly_error, speed_matrices
from brakesqueal.cli import main
from brakesqueal.errors import ParameterError
from brakesqueal.studies.qep.files import load_speed_matrices, read_matrices
from brakesqueal.studies.qep.run import QepSettings, solve_speeds

ROOT = Path(__file__).resolve().parents[1]


def _random_qep(n=6, seed=3):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    M = A @ A.T + n * np.eye(n)
    B = rng.standard_normal((n, n))
    K1 = B @ B.T + n * np.eye(n)
    return {
        "M": M,
        "D1": 0.05 * np.eye(n),
        "KR": 0.3 * rng.standard_normal((n, n)),
        "K1": K1,
        "DG": 0.1 * (lambda S: S - S.T)(rng.standard_normal((n, n))),
        "KGEO": -0.01 * np.eye(n),
    }


@pytest.mark.validation
def test_speed_split_reassembles_the_linear_model(fig55_system):
    """The unit-speed split of the default model reassembled at its speed equals the second-order
    form of linear_model (second implementation: the connected co-simulation blocks) to round-off,
    with and without the friction slope term DR."""
    for slope in (False, True):
        mats = speed_matrices(fig55_system, with_friction_slope=slope)
        assert ("DR" in mats) == slope
        assert reassembly_error(fig55_system, mats, with_friction_slope=slope) < 1e-13


@pytest.mark.validation
def test_speed_split_of_a_mistuned_disc():
    """A 40 g mistuned disc (thesis Sec. 5.4 scenario): M = I + L (eq. C.5) and the masses'
    Coriolis / centripetal parts in DG / KGEO reassemble linear_model's M^-1 C, M^-1 K to round-off."""
    from brakesqueal.scenario import load_scenario

    system = load_scenario(ROOT / "scenarios" / "fig5_10_mistuned_40g.toml").build_system()
    mats = speed_matrices(system)
    assert not np.allclose(mats["M"], np.eye(system.n))
    assert reassembly_error(system, mats) < 1e-12


@pytest.mark.validation
@pytest.mark.parametrize("suffix, slope", [(".mat", False), (".npz", False), (".npz", True)])
def test_round_trip_linearize_qep_equals_cea(tmp_path, fig55_scenario, capsys, suffix, slope):
    """`qep` of the exported default scenario (.mat and .npz, with and without the friction slope
    term DR) equals `cea` (second implementation: eig of the connected state space): every
    eigenvalue to 1e-9 relative."""
    modes = cea(fig55_scenario.build_system(), with_friction_slope=slope)
    ref = np.array([m.eigenvalue for m in modes])
    flag = ["--friction-slope"] if slope else []
    path = tmp_path / f"lin{suffix}"
    assert main(["linearize", str(ROOT / "scenarios" / "fig5_5_tuned.toml"), "--out", str(path)] + flag) == 0
    capsys.readouterr()
    assert main(["qep", str(path), "--out", str(tmp_path / f"q{suffix[1:]}"), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["solver"]["method"] == "dense" and rep["n_dofs"] == 44
    assert rep["matrices"] == ["M", "D1"] + (["DR"] if slope else []) + ["DG", "K1", "KR", "KGEO", "KW"]
    f = np.array([r["frequency_hz"] for r in rep["modes"]])
    re = np.array([r["real_part_per_s"] for r in rep["modes"]])
    got = re + 2j * np.pi * f
    assert got.size == ref.size
    assert np.max(np.abs(got - ref) / np.abs(ref)) < 1e-9
    assert rep["unstable_count"] == sum(not m.stable for m in modes)
    for name in ("qep.json", "modes.csv", "stability_map.png"):
        assert (tmp_path / f"q{suffix[1:]}" / name).is_file()


@pytest.mark.validation
def test_rotating_mode_pair_splits_by_n_omega():
    """An undamped n-diameter mode pair of a rotating disc, eqs. 2.5-2.8 with E = 2 W G and
    J = -W^2 n^2: stationary-frame frequencies omega -+ n W exactly (thesis Sec. 2.3)."""
    n, omega = 3, 2 * np.pi * 1000.0
    G = np.array([[0.0, n], [-n, 0.0]])
    sm = check_matrices({"M": np.eye(2), "K": omega**2 * np.eye(2), "DG": 2 * G, "KGEO": -(n**2) * np.eye(2)})
    for w in (0.5, 20.0, 150.0):
        res = dense_modes(*sm.at(w), w)
        assert np.allclose(np.sort(res.eigenvalues.imag), [omega - n * w, omega + n * w], rtol=1e-12)
        assert np.all(np.abs(res.eigenvalues.real) < 1e-9 * omega)


@pytest.mark.validation
def test_dense_solvers_agree_and_one_dof_is_analytic():
    """Cholesky-reduced and QZ companion forms give the same eigenvalues (two implementations);
    one DOF m l^2 + c l + k = 0 gives (-c +- i sqrt(4mk - c^2)) / 2m."""
    sm = check_matrices(_random_qep(8))
    a = dense_modes(*sm.at(3.0), 3.0, method="cholesky").eigenvalues
    b = dense_modes(*sm.at(3.0), 3.0, method="qz").eigenvalues
    assert a.size == b.size == 8
    assert np.max(np.abs(a - b)) < 1e-11 * np.max(np.abs(a))
    m, c, k = 2.0, 3.0, 5e4
    z = dense_modes(np.array([[m]]), np.array([[c]]), np.array([[k]])).eigenvalues
    assert z.size == 1
    assert abs(z[0] - complex(-c, np.sqrt(4 * m * k - c * c)) / (2 * m)) < 1e-12 * abs(z[0])


def _write_all(tmp_path, mats):
    """The same matrices as .mat v5 (sparse K1), .mat v7.3 (HDF5 in MATLAB's layout), .npz
    (sparse K1 as CSR parts) and a MatrixMarket folder."""
    h5py = pytest.importorskip("h5py")
    sp = sparse.csr_matrix(mats["K1"])
    scipy.io.savemat(tmp_path / "v5.mat", {**mats, "K1": sparse.csc_matrix(sp), "other": np.ones(2)})
    with h5py.File(tmp_path / "v73.mat", "w", userblock_size=512) as fh:
        for k, v in mats.items():
            if k == "K1":
                csc = sparse.csc_matrix(v)
                g = fh.create_group(k)
                g.attrs["MATLAB_class"] = np.bytes_("double")
                g.attrs["MATLAB_sparse"] = np.uint64(v.shape[0])
                g["data"], g["ir"], g["jc"] = csc.data, csc.indices.astype(np.uint64), csc.indptr.astype(np.uint64)
            else:
                fh[k] = np.asarray(v).T
                fh[k].attrs["MATLAB_class"] = np.bytes_("double")
    with open(tmp_path / "v73.mat", "r+b") as fh:
        fh.write(b"MATLAB 7.3 MAT-file".ljust(116, b" "))
    parts = {"K1_data": sp.data, "K1_indices": sp.indices, "K1_indptr": sp.indptr, "K1_shape": np.array(sp.shape)}
    np.savez(tmp_path / "m.npz", **{k: v for k, v in mats.items() if k != "K1"}, **parts)
    (tmp_path / "mtx").mkdir()
    for k, v in mats.items():
        scipy.io.mmwrite(tmp_path / "mtx" / f"{k}.mtx", sparse.coo_matrix(v) if k == "K1" else v)
    return [tmp_path / "v5.mat", tmp_path / "v73.mat", tmp_path / "m.npz", tmp_path / "mtx"]


@pytest.mark.validation
def test_matrix_files_read_back(tmp_path):
    """Every supported file form (.mat v5 / v7.3, .npz, .mtx folder) gives back the matrices
    written (documented interface), sparse ones as sparse; other variables are listed as ignored."""
    mats = _random_qep(5)
    ref = dense_modes(*check_matrices(mats).at(2.0), 2.0).eigenvalues
    for path in _write_all(tmp_path, mats):
        sm = load_speed_matrices(path)
        assert set(sm.present()) == set(mats), path
        assert sm.is_sparse
        for k, v in mats.items():
            assert np.allclose(getattr(sm, k).toarray(), v, rtol=1e-15, atol=0), (path, k)
        assert np.allclose(dense_modes(*sm.at(2.0), 2.0).eigenvalues, ref, rtol=1e-12)
    assert read_matrices(tmp_path / "v5.mat")[1]["ignored"] == ["other"]


@pytest.mark.validation
@pytest.mark.parametrize(
    "bad, name",
    [
        ({"M": np.eye(3), "K1": np.ones((3, 2))}, "matrix K1"),
        ({"M": np.eye(3), "D1": np.eye(4)}, "matrix D1"),
        ({"M": np.eye(3), "KR": np.diag([1.0, np.nan, 0.0])}, "matrix KR"),
        ({"M": np.diag([1.0, -1.0, 1.0])}, "matrix M"),
        ({"M": np.array([[1.0, 0.5, 0], [0, 1, 0], [0, 0, 1]])}, "matrix M"),
        ({"K1": np.eye(3)}, "matrix M"),
        ({"M": np.eye(3), "K": np.eye(3), "K1": np.eye(3)}, "matrix K1"),
        ({"M": sparse.diags([1.0, -2.0, 1.0]).tocsr()}, "matrix M"),
    ],
)
def test_bad_matrices_refused_by_name(bad, name):
    """Non-square, mismatched, NaN, indefinite or non-symmetric M, missing M, a name given twice:
    ParameterError naming the matrix (documented interface)."""
    with pytest.raises(ParameterError) as exc:
        check_matrices(bad)
    assert exc.value.name == name


@pytest.mark.validation
def test_bad_file_refused_on_the_command_line(tmp_path, capsys):
    """The command exits with status 2 and one line naming the matrix; nothing is written."""
    np.savez(tmp_path / "bad.npz", M=np.diag([1.0, -1.0]), K=np.eye(2))
    assert main(["qep", str(tmp_path / "bad.npz"), "--out", str(tmp_path / "o"), "--speed", "1"]) == 2
    assert "matrix M" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
    assert check_matrices({"M": np.diag([1.0, -1.0]), "K": np.eye(2)}, mass_check=False).n == 2


@pytest.mark.validation
def test_tracking_is_phase_free_and_follows_the_split_pair():
    """MAC is phase-free (eq. 3.5): random phases on the eigenvectors give the same tracks; the
    rotating pair's two branches omega -+ n W stay on their tracks through the speed range."""
    n, omega = 2, 2 * np.pi * 500.0
    G = np.array([[0.0, n], [-n, 0.0]])
    sm = SpeedMatrices(M=np.eye(2), K1=omega**2 * np.eye(2), DG=2 * G, KGEO=-(n**2) * np.eye(2), D1=1.0 * np.eye(2))
    res, _ = solve_speeds(sm, QepSettings(tuple(np.linspace(1.0, 100.0, 12))))
    tracks = track_modes(res)
    assert len(tracks) == 2
    for tr in tracks:
        f = [res[s].frequency_hz[j] for s, j, _ in tr.points]
        assert np.all(np.diff(f) > 0) or np.all(np.diff(f) < 0)
    rng = np.random.default_rng(0)
    rotated = [
        type(r)(r.speed, r.eigenvalues, r.vectors * np.exp(2j * np.pi * rng.random(r.vectors.shape[1]))) for r in res
    ]
    again = track_modes(rotated)
    assert [[p[:2] for p in t.points] for t in again] == [[p[:2] for p in t.points] for t in tracks]
    assert np.allclose([p[2] for t in again for p in t.points[1:]], 1.0, atol=1e-12)


@pytest.mark.validation
def test_speed_settings_refused(tmp_path):
    """DR needs W > 0; a band is needed above the dense size; unknown method (documented interface)."""
    sm = check_matrices({"M": np.eye(2), "K": np.eye(2), "DR": np.eye(2)})
    with pytest.raises(ParameterError, match="speed"):
        solve_speeds(sm, QepSettings((0.0,)))
    with pytest.raises(ParameterError, match="--band"):
        QepSettings((1.0,), dense_max_dofs=1).resolved(2)
    with pytest.raises(ParameterError, match="--method"):
        QepSettings((1.0,), method="lanczos")
