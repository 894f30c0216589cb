"""Sparse QEP solvers (brakesqueal.analysis.qep_sparse) on the FE brake in physical coordinates
(brakesqueal.assembly.fe_brake): band solve against the dense solution, against itself with
another shift layout, against the modal projection; the command on a MatrixMarket folder."""

import json

import numpy as np
import pytest
import scipy.io

from brakesqueal.analysis.qep import QepModes, check_matrices, dense_modes
from brakesqueal.analysis.qep_sparse import BandSettings, band_modes, compare_modes, project, projection_basis
from brakesqueal.assembly.fe_brake import FeBrake, fe_brake_matrices
from brakesqueal.cli import main

W = 10.0  # disc speed [rad/s] (DR / W enters)
TINY = FeBrake(
    radial_elements=2, circumferential_elements=6, thickness_elements=1, pin_length_elements=4, pin_section_elements=2
)  # 663 DOFs
MEDIUM = FeBrake(
    radial_elements=5, circumferential_elements=24, thickness_elements=2, pin_length_elements=10, pin_section_elements=2
)


def _model(cfg):
    mats = fe_brake_matrices(cfg)
    mats.pop("n_disc_dofs"), mats.pop("n_pin_dofs")
    return check_matrices(mats, source="fe_brake")


def _in_band(modes, f0, f1, zeta_max=0.1):
    z = modes.eigenvalues
    keep = (z.imag >= 2 * np.pi * f0) & (z.imag <= 2 * np.pi * f1) & (np.abs(z.real) <= zeta_max * np.abs(z))
    return QepModes(modes.speed, z[keep], None)


@pytest.fixture(scope="module")
def tiny():
    return _model(TINY)


@pytest.mark.validation
def test_band_solve_equals_dense(tiny):
    """All modes of the FE brake in 1-5 kHz by shift-invert Arnoldi equal the dense solution's
    (second implementation: LAPACK on the companion matrix), each to 1e-8 relative, none missing."""
    ref = _in_band(dense_modes(*tiny.at(W), W, vectors=False), 1000, 5000)
    got, info = band_modes(*tiny.at(W), BandSettings(1000, 5000), W)
    assert ref.eigenvalues.size >= 6
    assert got.eigenvalues.size == ref.eigenvalues.size
    cmp = compare_modes(ref, got)
    assert cmp["distinct_pairings"] == ref.eigenvalues.size
    assert cmp["max_relative_eigenvalue_error"] < 1e-8
    assert info["max_backward_error"] < 1e-10


@pytest.mark.validation
def test_band_solve_independent_of_the_shift_layout(tiny):
    """Few eigenvalues per shift (many shifts, overlaps deduplicated) give the same modes as many
    per shift (exact identity up to the solver's accuracy); a fixed start vector repeats bit for bit."""
    a, ia = band_modes(*tiny.at(W), BandSettings(1000, 5000, nev=40), W)
    b, ib = band_modes(*tiny.at(W), BandSettings(1000, 5000, nev=6), W)
    assert ib["n_shifts"] > ia["n_shifts"]
    assert a.eigenvalues.size == b.eigenvalues.size
    assert compare_modes(a, b)["max_relative_eigenvalue_error"] < 1e-8
    c, _ = band_modes(*tiny.at(W), BandSettings(1000, 5000, nev=6), W)
    assert np.array_equal(b.eigenvalues, c.eigenvalues)


@pytest.mark.validation
def test_nested_dissection_order_gives_the_same_modes(tiny):
    """The METIS nested-dissection order of the LU (SuperLU NATURAL on the permuted Q) and
    SuperLU's own MMD_AT_PLUS_A give the same band modes (second implementation of the same
    factorisation, 1e-8 relative) on the small FE brake; the order is deterministic (METIS'
    fixed seed). Its smaller fill shows from ~2e4 DOFs (at 5e3 DOFs the two fill alike:
    2.27e6 / 2.20e6 entries; the larger sizes are measured by benchmarks/bench_qep.py, docs/qep.md)."""
    pytest.importorskip("pymetis")
    sm = tiny
    nd, ind = band_modes(*sm.at(W), BandSettings(1000, 5000, ordering="METIS_ND"), W)
    mmd, immd = band_modes(*sm.at(W), BandSettings(1000, 5000, ordering="MMD_AT_PLUS_A"), W)
    assert ind["ordering"] == "METIS_ND" and immd["ordering"] == "MMD_AT_PLUS_A"
    assert nd.eigenvalues.size == mmd.eigenvalues.size >= 6
    assert compare_modes(mmd, nd)["max_relative_eigenvalue_error"] < 1e-8
    again, _ = band_modes(*sm.at(W), BandSettings(1000, 5000, ordering="METIS_ND"), W)
    assert np.array_equal(again.eigenvalues, nd.eigenvalues)


@pytest.mark.validation
def test_medium_band_solve_against_modal_projection():
    """A ~5e3-DOF FE brake: the band solve and the projection on 150 undamped modes of (K1, M)
    (second method, the highest kept mode above 3x the band) agree in 1-5 kHz to 0.05 % in frequency."""
    sm = _model(MEDIUM)
    assert 4000 < sm.n < 7000
    full, _ = band_modes(*sm.at(W), BandSettings(1000, 5000), W)
    freqs, Phi = projection_basis(sm, 150)
    assert freqs[-1] > 3 * 5000
    red = _in_band(dense_modes(*project(sm, Phi).at(W), W, vectors=False), 1000, 5000)
    cmp = compare_modes(full, red)
    assert full.eigenvalues.size >= 6 and cmp["distinct_pairings"] == full.eigenvalues.size
    assert cmp["max_frequency_error_pct"] < 0.05


@pytest.mark.validation
def test_qep_command_on_a_matrix_market_folder(tmp_path, tiny, capsys):
    """`qep DIR --band` on .mtx files (documented interface) gives the band solve's modes over a
    speed range, each speed tracked; the projection method reports its measured error."""
    (tmp_path / "m").mkdir()
    for name in tiny.present():
        scipy.io.mmwrite(tmp_path / "m" / f"{name}.mtx", getattr(tiny, name))
    ref, _ = band_modes(*tiny.at(5.0), BandSettings(1000, 5000), 5.0)
    assert (
        main(
            [
                "qep",
                str(tmp_path / "m"),
                "--out",
                str(tmp_path / "o"),
                "--speed-range",
                "5",
                "50",
                "3",
                "--band",
                "1000",
                "5000",
                "--json",
            ]
        )
        == 0
    )
    rep = json.loads(capsys.readouterr().out)
    assert rep["solver"]["method"] == "band"
    first = [r for r in rep["modes"] if r["speed_rad_per_s"] == 5.0]
    assert np.allclose([r["frequency_hz"] for r in first], ref.frequency_hz, rtol=1e-9)
    assert rep["n_tracks"] == len(first)
    assert (
        main(
            [
                "qep",
                str(tmp_path / "m"),
                "--out",
                str(tmp_path / "p"),
                "--speed",
                "5",
                "--band",
                "1000",
                "5000",
                "--method",
                "projection",
                "--modes",
                "80",
                "--json",
            ]
        )
        == 0
    )
    proj = json.loads(capsys.readouterr().out)["solver"]["projection"]
    assert proj["error_against_full_band_solve"]["reference_modes"] == ref.eigenvalues.size
    assert proj["error_against_full_band_solve"]["max_frequency_error_pct"] < 1.0


@pytest.mark.validation
@pytest.mark.slow
def test_large_band_solve_against_modal_projection():
    """A ~2.5e4-DOF FE brake (the benchmark's 'medium'): all modes in 1-5 kHz by the band solve
    and by the projection on 200 undamped modes (second method) agree to 0.05 % in frequency and
    0.5 1/s in real part; the projection's backward error in the full model is small."""
    sm = _model(
        FeBrake(
            radial_elements=10,
            circumferential_elements=60,
            thickness_elements=2,
            pin_length_elements=20,
            pin_section_elements=4,
        )
    )
    assert sm.n > 20000
    full, info = band_modes(*sm.at(W), BandSettings(1000, 5000), W)
    assert info["max_backward_error"] < 1e-10
    freqs, Phi = projection_basis(sm, 200)
    red = _in_band(dense_modes(*project(sm, Phi).at(W), W, vectors=False), 1000, 5000)
    cmp = compare_modes(full, red)
    assert full.eigenvalues.size >= 8 and cmp["distinct_pairings"] == full.eigenvalues.size
    assert cmp["max_frequency_error_pct"] < 0.05 and cmp["max_real_part_error_per_s"] < 0.5
