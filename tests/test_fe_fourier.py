"""Fourier (axisymmetric-harmonic) FE path: thesis Tables 3.1-3.4, an analytic torsion check,
AutoMAC families of Sec. 3.4.6.2 and bad input."""

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import jv, yv

from brakesqueal.errors import ParameterError
from brakesqueal.fe.families import families
from brakesqueal.fe.fourier import solve_fourier, solve_harmonic
from brakesqueal.fe.geometry import (
    STEEL_CH3,
    TABLE_3_1_DISC,
    THESIS_TOPHATS,
    AnnularDisc,
    Material,
    Tophat,
    disc_section,
    tophat_section,
)
from brakesqueal.fe.identify import DISC_VARIABLES, identify
from brakesqueal.fe.tables import compare, thesis_table


@pytest.fixture(scope="module")
def table31():
    modes = solve_fourier(disc_section(TABLE_3_1_DISC), STEEL_CH3, n_modes=40)
    return modes, identify(modes)


@pytest.fixture(scope="module")
def tophats():
    out = {}
    for name, top in THESIS_TOPHATS.items():
        modes = solve_fourier(tophat_section(top), STEEL_CH3, max_frequency=20000.0)
        rows = identify(modes)
        out[name] = (modes, rows, compare(rows, thesis_table(name)))
    return out


@pytest.mark.validation
def test_table_3_1_frequencies_within_1_percent(table31):
    # expected: thesis Table 3.1 (10 x 120 x 4 hex20 of the thesis; here the same r-z mesh)
    modes, rows = table31
    ref = np.array([r["frequency_hz"] for r in thesis_table("3.1")])
    err = np.abs(modes.frequencies_hz / ref - 1.0)
    assert err.max() < 0.01, (np.argmax(err) + 1, err.max())


@pytest.mark.validation
def test_table_3_1_nodal_variables_identical(table31):
    # expected: thesis Table 3.1, all six nodal variables of all 40 modes, in table order
    _, rows = table31
    for mine, ref in zip(rows, thesis_table("3.1")):
        assert [mine[k] for k in DISC_VARIABLES] == [ref[k] for k in DISC_VARIABLES], ref["mode"]


@pytest.mark.calibration
@pytest.mark.parametrize("name", ["3.2", "3.3", "3.4"])
def test_tophat_frequencies_within_1_percent(tophats, name):
    # calibration: thesis Tables 3.2-3.4 (every listed mode 0-20 kHz) are what the tophat
    # heights of THESIS_TOPHATS (0.034 / 0.062 / 0.090 m, not the thesis' nominal 0.03 /
    # 0.06 / 0.09) were fitted to (fe/geometry.py: worst mode 0.14 %); each matched mode has
    # the thesis' Fourier order by construction
    _, _, cmp = tophats[name]
    err = np.array([abs(c["error_pct"]) for c in cmp])
    assert np.all(np.isfinite(err)) and err.max() < 1.0, [(c["mode"], c["error_pct"]) for c in cmp]
    assert len({c["computed_mode"] for c in cmp}) == len(cmp)  # no computed mode used twice


@pytest.mark.validation
@pytest.mark.parametrize("name", ["3.2", "3.3", "3.4"])
def test_tophat_nodal_diameters_match_except_thesis_typo(tophats, name):
    # ND_r, ND_theta, ND_z of Tables 3.2-3.4. Known thesis inconsistency: the torsional mode 8
    # of Tables 3.2 / 3.3 lists ND_z = 0 where Table 3.4 (same mode) and Sec. 3.3.5.2 give '-'.
    _, _, cmp = tophats[name]
    nd = {(c["mode"], k): v for c in cmp for k, v in c["differs"].items() if k.startswith("ND")}
    allowed = {(8, "ND_z"): ("-", 0)} if name in ("3.2", "3.3") else {}
    if name == "3.2":
        # Table 3.2 mode 18 (10336 Hz) lists ND 0 0 0, i.e. torsion and axisymmetric motion
        # at once, impossible at n = 0 (Sec. 3.3.5.2); the computed mode is axisymmetric
        allowed[(18, "ND_theta")] = ("-", 0)
    assert nd == allowed


@pytest.mark.validation
def test_tophat_step1_first_family_as_thesis(tophats):
    # expected: Sec. 3.4.6.2, "modes 1, 2, 3, 4, 5, 6, 7, 9, 12, 15, 21, 24, 27 and 31 all
    # belong to the same family" (Step 1)
    modes, _, cmp = tophats["3.2"]
    to_thesis = {c["computed_mode"] - 1: c["mode"] for c in cmp}
    fams = [sorted(to_thesis[k] for k in f) for f in families(modes)]
    assert [1, 2, 3, 4, 5, 6, 7, 9, 12, 15, 21, 24, 27, 31] in fams


@pytest.mark.validation
def test_tophat_step2_families_joined_by_correlation(tophats):
    # expected: Sec. 3.4.6.2 / Fig. 3.16: 7, 10, 13 join 23, 31, 35, 39 and 14, 15, 16, 18
    # join 20, 24, 30, 34, 37 although the end points 13 and 20 correlate best
    modes, _, cmp = tophats["3.3"]
    to_thesis = {c["computed_mode"] - 1: c["mode"] for c in cmp}
    fams = [sorted(to_thesis[k] for k in f if k in to_thesis) for f in families(modes)]
    assert [7, 10, 13, 23, 31, 35, 39] in fams
    assert [14, 15, 16, 18, 20, 24, 30, 34, 37] in fams


@pytest.mark.validation
def test_torsion_modes_match_bessel_solution():
    # analytic: u_theta = A J1(kr) + B Y1(kr), u(b) = 0, tau_r_theta(a) = 0 -> J2/Y2 at a;
    # f = k c_s / 2 pi with c_s = sqrt(G / rho) (exact 3D solution, independent of z)
    d, mat = TABLE_3_1_DISC, STEEL_CH3
    a, b = d.outer_radius, d.inner_radius
    cs = np.sqrt(mat.youngs_modulus / (2 * (1 + mat.poisson_ratio)) / mat.density)

    def det(k):
        return jv(1, k * b) * yv(2, k * a) - yv(1, k * b) * jv(2, k * a)

    ks = np.linspace(1.0, 600.0, 6000)
    vals = det(ks)
    roots = [brentq(det, ks[i], ks[i + 1]) for i in range(ks.size - 1) if vals[i] * vals[i + 1] < 0]
    exact = np.array(roots[:2]) * cs / (2 * np.pi)
    errors = []
    for ne in (10, 20, 40):  # the 1/r part of u_theta near the small bore needs radial refinement
        sec = disc_section(AnnularDisc(radial_elements=ne, thickness_elements=1))
        hm = solve_harmonic(sec, mat, 0, max_frequency=20000.0)
        torsion = [
            f for f, U in zip(hm.frequencies_hz, hm.shapes) if np.abs(U[:, [0, 2]]).max() < 1e-9 * np.abs(U).max()
        ]
        errors.append(abs(torsion[0] / exact[0] - 1))
    assert np.allclose(torsion[:2], exact, rtol=5e-5), (torsion[:2], exact)
    assert errors[0] > 4 * errors[1] > 16 * errors[2]  # converges at least as h^2 (here ~h^3)
    assert abs(exact[0] - 739.0) / 739.0 < 0.01  # and thesis Table 3.1 mode 2


@pytest.mark.validation
def test_mass_normalisation_of_section_shapes():
    # definition: c_n * U^T M_section U = 1 with c_n = pi (n >= 1) -> 3D modal mass 1 kg
    from brakesqueal.fe.fourier import harmonic_matrices

    sec = disc_section(AnnularDisc(radial_elements=3, thickness_elements=2))
    hm = solve_harmonic(sec, STEEL_CH3, 2, count=3)
    _, M = harmonic_matrices(sec, STEEL_CH3, 2)
    U = hm.shapes.reshape(3, -1)
    assert np.allclose(U @ M @ U.T, np.eye(3), atol=1e-9)


@pytest.mark.validation
@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(thickness=0.0), "disc.thickness"),
        (dict(inner_radius=0.2), "disc.inner_radius"),
        (dict(inner_radius=0.15), "disc.inner_radius"),
        (dict(circumferential_elements=2), "disc.circumferential_elements"),
        (dict(radial_elements=0), "disc.radial_elements"),
        (dict(boundary="hinged"), "disc.boundary"),
    ],
)
def test_bad_disc_input(kwargs, name):
    """Documented interface: each bad disc field is refused with its name."""
    with pytest.raises(ParameterError) as exc:
        AnnularDisc(**kwargs)
    assert exc.value.name == name


@pytest.mark.validation
@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(thickness=0.0), "tophat.thickness"),
        (dict(inner_radius=0.2), "tophat.inner_radius"),
        (dict(circumferential_elements=1), "tophat.circumferential_elements"),
        (dict(boundary="clamped_bore"), "tophat.boundary"),
        (dict(cylinder_length=0.005), "tophat.cylinder_length"),
    ],
)
def test_bad_tophat_input(kwargs, name):
    """Documented interface: each bad tophat field is refused with its name."""
    with pytest.raises(ParameterError) as exc:
        Tophat(**kwargs)
    assert exc.value.name == name


@pytest.mark.validation
def test_bad_material_and_request():
    """Documented interface: nu = 0.5, too few elements and an unknown table are refused."""
    with pytest.raises(ParameterError):
        Material(poisson_ratio=0.5)
    with pytest.raises(ParameterError):
        solve_fourier(disc_section(AnnularDisc(radial_elements=2)), STEEL_CH3)
    with pytest.raises(ParameterError):
        thesis_table("3.9")


@pytest.mark.validation
def test_fe_modes_refuses_unknown_model(tmp_path):
    """Documented interface: an unknown model is refused by name and no output folder is
    created."""
    from brakesqueal.studies.model.fe_report import run_fe_modes

    with pytest.raises(ParameterError) as exc:
        run_fe_modes("table3.9", tmp_path / "out")
    assert exc.value.name == "fe-modes.model" and not (tmp_path / "out").exists()
