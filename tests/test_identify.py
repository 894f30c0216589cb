"""Contact-parameter identification from the modal tests at rest (brakesqueal.analysis.identify,
thesis Sec. 7.3, Table 7.1, Figs. 7.10-7.12).

Where the expected numbers come from:
(a) Table 7.1: the thesis text (../shared/reference/brake-squeal-thesis.txt next to the
    repository, Sec. 7.3; the 49 N / 1409.5 Hz value is also quoted in the paragraph on
    Fig. 7.10);
(b) the model's frequencies: an independent path, eq. (4.18) built node by node
    (tests/_eq418.py, mu = 0) -> cea on (M, 0, K), full model (no coordinates dropped),
    scipy eig of the first-order form, mode picked by the largest share of the coordinate;
(c) round trips: parameters chosen here (inside the thesis' ranges), their frequencies and
    damping ratios computed by the model, fed back, recovered;
(d) the default model on Table 7.1: no expected k_n; each load must be either an
    intersection that really matches or a flagged failure whose reported residuals are
    the real ones;
(e) one regression value (the default disc's own (2,0)c frequency, 1155.9 Hz).
"""

import math
from pathlib import Path

import numpy as np
import pytest

from brakesqueal.analysis import identify as idf
from brakesqueal.analysis.affine import AffineContactModel
from brakesqueal.analysis.cea import cea
from brakesqueal.errors import ParameterError
from brakesqueal.reports.identify_plots import plot_identified, plot_iso_frequency

import _reference as ref
from _eq418 import eq_4_18

THESIS = Path(__file__).resolve().parents[2] / "shared" / "reference" / "brake-squeal-thesis.txt"
# a thesis-like point: the middle of the Sec. 7.3 ranges
KN, KT, CN, CT = 2.6e9, 0.5e9, 17e3, 1.4e3


@pytest.fixture(scope="module")
def problem(fig55_system):
    return idf.ContactEigenproblem(fig55_system)


@pytest.fixture(scope="module")
def affine(fig55_system):
    return AffineContactModel.from_system(fig55_system)


@pytest.fixture(scope="module")
def table_rows(fig55_identification):
    """idf.identify_table(default system) on Table 7.1, once per session (conftest)."""
    return fig55_identification


def _independent(system, kn, kt, cn=0.0, ct=0.0, damped=False):
    """(frequency, damping ratio, share) of the (2,0)c and (3,0)c modes via cea of the full
    model of eq. (4.18) at mu = 0, summed node by node (tests/_eq418.py; the identification
    itself goes through AffineContactModel and a reduced eigenproblem)."""
    M, C, K = eq_4_18(system, 0.0, kn=kn, kt=kt, cn=cn, ct=ct)
    labels = [f"disc {lab}" for lab in system.disc.labels] + [f"pin {lab}" for lab in system.pin.labels]
    modes = cea((M, C if damped else np.zeros_like(C), K), labels=labels, min_share=0.0)
    out = []
    for name in idf.DEFAULT_MODES:
        best = max(
            (md for md in modes if md.frequency_hz > 0),
            key=lambda md: next(c.share for c in md.components if c.name == name),
        )
        out.append((best.frequency_hz, best.damping_ratio, next(c.share for c in best.components if c.name == name)))
    return np.array(out)


# (a) Table 7.1 ------------------------------------------------------------------------------
@pytest.mark.validation
def test_table_7_1_parsed_and_spot_checked():
    """Table 7.1 as printed in the thesis: ten loads 9.8-98 N, first, last and the 49 N
    line, the repeated 2709 Hz, % critical to damping ratio, frequencies rising with the
    load (Sec. 7.3)."""
    t = idf.TABLE_7_1
    assert len(t) == 10
    assert [r.static_load for r in t] == pytest.approx([9.8 * k for k in range(1, 11)])
    # first and last lines and the 49 N line as printed in Table 7.1
    assert (t[0].f20_hz, t[0].damping20_pct, t[0].f30_hz, t[0].damping30_pct) == (1343.5, 0.353, 2669.0, 0.650)
    assert (t[-1].f20_hz, t[-1].damping20_pct, t[-1].f30_hz, t[-1].damping30_pct) == (1439.0, 0.682, 2716.0, 0.939)
    assert t[4].static_load == 49.0 and t[4].f20_hz == 1409.5  # "at 49 N ... found at 1409.5 Hz"
    assert t[6].f30_hz == t[5].f30_hz == 2709.0  # the repeated value at 58.8 and 68.6 N
    assert t[0].zeta20 == pytest.approx(0.00353)  # % critical -> viscous damping ratio
    # the frequencies rise with the load (Sec. 7.3: stiffnesses increase with the load)
    assert np.all(np.diff([r.f20_hz for r in t]) > 0) and np.all(np.diff([r.f30_hz for r in t]) >= 0)


@pytest.mark.validation
def test_table_7_1_equals_the_thesis_text():
    """The package's Table 7.1 equals the table in the thesis text, line by line (skipped
    when the text is not next to the repository)."""
    if not THESIS.is_file():
        pytest.skip(f"thesis text not found at {THESIS} (../shared/reference/ next to the repository)")
    lines = THESIS.read_text(encoding="utf-8").splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("(N)\t(Hz)"))
    rows = []
    for ln in lines[start + 1 :]:
        if not ln.strip():
            break
        rows.append(tuple(float(x) for x in ln.split("\t")))
    assert rows == [(r.static_load, r.f20_hz, r.damping20_pct, r.f30_hz, r.damping30_pct) for r in idf.TABLE_7_1]


@pytest.mark.validation
def test_table_is_package_data_and_loader_checks_columns(tmp_path):
    """The table ships as package data; a file without the columns is refused by name."""
    from importlib import resources

    assert resources.files("brakesqueal.data").joinpath("table7_1.csv").is_file()
    bad = tmp_path / "bad.csv"
    bad.write_text("load,f20\n9.8,1343.5\n")
    with pytest.raises(ParameterError, match="columns"):
        idf.load_table7_1(bad)


# (b) the model's frequencies and the mode selection ------------------------------------------------
@pytest.mark.validation
@pytest.mark.parametrize("kn, kt", [(KN, KT), (2.9e9, 0.0), (1e10, 1e8), (5.58e9, 1.4e7), (1e9, 5e9)])
def test_frequencies_match_an_independent_eigen_solution(problem, fig55_system, kn, kt):
    """Reduced symmetric eigenproblem == full first-order cea, including points where a mode
    shares its coordinate about 50/50 with a pin mode (1e10, 1e8; 5.58e9, 1.4e7)."""
    f, share, second, _ = problem.undamped(kn, kt)
    ref = _independent(fig55_system, kn, kt)
    assert f == pytest.approx(ref[:, 0], rel=1e-9)
    assert share == pytest.approx(ref[:, 2], abs=1e-8)
    assert np.all(share >= second)


@pytest.mark.validation
def test_damped_modes_match_an_independent_eigen_solution(problem, fig55_system):
    """Damped frequencies and damping ratios of the reduced problem against cea of the full
    eq. (4.18) built node by node (_independent); MAC > 0.99 to the undamped modes."""
    f, z, share, mac = problem.damped(KN, KT, CN, CT)
    ref = _independent(fig55_system, KN, KT, CN, CT, damped=True)
    assert f == pytest.approx(ref[:, 0], rel=1e-9)
    assert z == pytest.approx(ref[:, 1], rel=1e-7)
    assert np.all(mac > 0.99)  # light damping: the damped modes are the undamped ones


@pytest.mark.validation
def test_grid_equals_pointwise_values(problem):
    """The iso-frequency grid holds the point-by-point values of the same problem (1e-12)."""
    g = idf.iso_frequency_grid(problem, [1e9, 3e9], [1e8, 5e8, 2e9])
    assert g.frequency_hz.shape == (2, 2, 3)
    assert g.frequency("(3,0)c")[1, 2] == pytest.approx(problem.frequencies(3e9, 2e9)[1], rel=1e-12)
    assert g.share[0, 0, 1] == pytest.approx(problem.undamped(1e9, 5e8)[1][0], rel=1e-12)


# (c) round trips --------------------------------------------------------------------------------
@pytest.mark.validation
def test_round_trip_stiffness_then_damping(problem):
    """Round trip (c): frequencies and damping ratios computed at a chosen (k_n, k_t, c_n,
    c_t) are identified back (1e-6 / 1e-4; at the exact stiffness 1e-6)."""
    f20, f30 = problem.frequencies(KN, KT)
    st = idf.identify_stiffness(problem, f20, f30)
    assert st.intersects and st.status == "intersection", st.message
    assert st.kn == pytest.approx(KN, rel=1e-6)
    assert st.kt == pytest.approx(KT, rel=1e-6)
    assert max(abs(r) for r in st.residuals_hz) < 1e-6
    _, (z20, z30), _, _ = problem.damped(KN, KT, CN, CT)
    dm = idf.identify_damping(problem, st.kn, st.kt, z20, z30)
    assert dm.status == "match", dm.message
    assert dm.cn == pytest.approx(CN, rel=1e-4)
    assert dm.ct == pytest.approx(CT, rel=1e-4)
    # at the exact stiffness the damping comes back to round-off
    exact = idf.identify_damping(problem, KN, KT, z20, z30)
    assert exact.cn == pytest.approx(CN, rel=1e-6) and exact.ct == pytest.approx(CT, rel=1e-6)


@pytest.mark.validation
def test_unreachable_frequencies_are_a_flagged_failure_not_an_answer(problem):
    """No (k_n, k_t) in the box lifts the (2,0)c mode to 3000 Hz."""
    st = idf.identify_stiffness(problem, 3000.0, 2669.0, points=15)
    assert not st.intersects and st.status == "no_intersection"
    assert "NO INTERSECTION" in st.message
    f = problem.frequencies(st.kn, st.kt)
    assert st.residuals_hz == pytest.approx(tuple(f - np.array([3000.0, 2669.0])), abs=1e-9)
    assert abs(st.residuals_hz[0]) > 100.0
    assert 1e8 <= st.kn <= 1e11 and 1e6 <= st.kt <= 1e10


@pytest.mark.validation
def test_log_sensitivities_equal_central_differences(problem):
    """Expected: the eigenvalue derivative d omega^2 / d k = x^T dK/dk x of a mass-normalised
    mode (K affine in k_n, k_t, eq. 4.18) equals a central difference of the frequencies
    (step 1e-5 in ln k: truncation ~1e-10) to 1e-7."""
    kn, kt = 3.9e9, 9.6e7
    f, dn, dt = problem.log_sensitivities(kn, kt)
    h = 1e-5
    for d, (a, b) in ((dn, (math.exp(h), 1.0)), (dt, (1.0, math.exp(h)))):
        up, down = problem.frequencies(kn * a, kt * b), problem.frequencies(kn / a, kt / b)
        np.testing.assert_allclose(d, (np.log(up) - np.log(down)) / (2 * h), rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(f, problem.frequencies(kn, kt), rtol=1e-14)


@pytest.mark.validation
def test_no_intersection_meets_the_second_mode_and_minimises_the_first_misfit(table_rows, problem):
    """Expected, by the stated rule (brakesqueal/analysis/identify_closest.py): where the
    curves do not meet, the (3,0)c frequency equals its target (to 1e-9 relative) and no
    point of the (3,0)c iso-curve sampled independently (k_n by bisection at 25 k_t values
    over the box) has a smaller |(2,0)c misfit|."""
    rows = [r for r in table_rows if not r.stiffness.intersects and r.stiffness.closest_rule == "second_met"]
    assert rows
    for r in rows[:2]:
        st = r.stiffness
        assert abs(st.frequencies_hz[1] / st.targets_hz[1] - 1) <= 1e-9
        best = abs(st.residuals_hz[0])
        for kt in np.geomspace(1e6, 1e10, 25):
            a, b = math.log(1e8), math.log(1e11)
            fa = problem.frequencies(math.exp(a), kt)[1] - st.targets_hz[1]
            fb = problem.frequencies(math.exp(b), kt)[1] - st.targets_hz[1]
            if fa * fb > 0:
                continue
            for _ in range(60):
                m = 0.5 * (a + b)
                fm = problem.frequencies(math.exp(m), kt)[1] - st.targets_hz[1]
                a, b, fa = (m, b, fm) if fa * fm > 0 else (a, m, fa)
            f = problem.frequencies(math.exp(0.5 * (a + b)), kt)
            if abs(f[1] / st.targets_hz[1] - 1) <= 1e-9:
                assert abs(f[0] - st.targets_hz[0]) >= best - 1e-6


@pytest.mark.validation
def test_damping_below_the_model_own_damping_is_flagged(problem):
    """A target below the damping without contact dampers needs c < 0."""
    _, z0, _, _ = problem.damped(KN, KT, 0.0, 0.0)
    dm = idf.identify_damping(problem, KN, KT, 0.5 * z0[0], z0[1] * 2.0)
    assert dm.status in ("negative", "no_match") and not dm.matched
    assert dm.cn >= 0 and dm.ct >= 0
    assert max(abs(r) for r in dm.residuals_zeta) > 1e-5


@pytest.mark.validation
def test_required_disc_frequencies_round_trip(problem):
    """Round trip: disc frequencies moved to 1300 / 2650 Hz give combined frequencies from
    which the what-if recovers them (1e-8)."""
    moved = problem.with_modal_frequencies({"(2,0)c": 1300.0, "(3,0)c": 2650.0})
    f20, f30 = moved.frequencies(KN, KT)
    out = idf.required_disc_frequencies(problem, KN, KT, f20, f30)
    assert out["ok"]
    assert out["required_disc_hz"] == pytest.approx([1300.0, 2650.0], rel=1e-8)


@pytest.mark.regression
def test_default_disc_20c_frequency(problem):
    """The default disc's own (2,0)c frequency as the what-if reports it: 1155.9 Hz
    (regression value identify.model_disc_20c_hz; the fig5_5_tuned.toml comment / README)."""
    f20, f30 = problem.with_modal_frequencies({"(2,0)c": 1300.0, "(3,0)c": 2650.0}).frequencies(KN, KT)
    out = idf.required_disc_frequencies(problem, KN, KT, f20, f30)
    assert out["model_disc_hz"][0] == ref.approx("identify.model_disc_20c_hz")


@pytest.mark.validation
def test_bad_inputs_are_refused(problem):
    """Documented interface: one mode, negative frequency, unknown coordinate and a damping
    ratio above 1 are refused."""
    with pytest.raises(ParameterError):
        idf.identify_stiffness(problem, 1400.0, 2700.0, modes=("(2,0)c",))
    with pytest.raises(ParameterError):
        idf.identify_stiffness(problem, -1.0, 2700.0)
    with pytest.raises(ParameterError, match="available"):
        idf.ContactEigenproblem(problem.model, modes=("(9,9)c", "(3,0)c"))
    with pytest.raises(ParameterError):
        idf.identify_damping(problem, KN, KT, 1.5, 0.01)


# (d) the default model on Table 7.1 -----------------------------------------------------------------
@pytest.mark.validation
def test_table_identification_is_honest(table_rows, affine, fig55_system):
    """(d): every load of Table 7.1 is either an intersection whose frequencies (node-by-
    node eq. 4.18) really match, or a flagged failure whose reported residuals are the real
    ones; the same for the damping match."""
    assert len(table_rows) == 10
    for row in table_rows:
        st, dm = row.stiffness, row.damping
        targets = np.array([row.measured.f20_hz, row.measured.f30_hz])
        ref = _independent(fig55_system, st.kn, st.kt)[:, 0]
        assert np.array(st.frequencies_hz) == pytest.approx(ref, rel=1e-9)
        assert np.array(st.residuals_hz) == pytest.approx(ref - targets, abs=1e-6)
        if st.intersects:
            assert np.max(np.abs(ref - targets)) < 1e-6, row.static_load
            assert "intersect" in st.message
        else:
            assert np.max(np.abs(ref - targets)) > 1e-3, row.static_load
            assert "NO INTERSECTION" in st.message
            assert row.damping_at_closest_point and not row.ok
        _, z, _, _ = idf.ContactEigenproblem(affine).damped(st.kn, st.kt, dm.cn, dm.ct)
        assert np.array(dm.zeta) == pytest.approx(z, rel=1e-9)
        if dm.matched:
            assert z == pytest.approx([row.measured.zeta20, row.measured.zeta30], rel=1e-6)
        else:
            assert np.max(np.abs(z - [row.measured.zeta20, row.measured.zeta30])) > 1e-8
            assert "NO" in dm.message
        assert row.ok == (st.intersects and dm.matched)


@pytest.mark.validation
def test_default_model_cannot_reach_table_7_1_at_the_thesis_stiffness(problem):
    """Why the identification on the default (Kirchhoff) disc differs from the thesis: at the
    thesis' own k_n, k_t (Sec. 7.3 ranges) its (2,0)c mode stays > 100 Hz below Table 7.1.
    Characterises the default model; revisit when the disc model changes."""
    low = problem.frequencies(2.3e9, 0.43e9)[0]
    high = problem.frequencies(2.9e9, 0.58e9)[0]
    assert low < idf.TABLE_7_1[0].f20_hz - 100.0
    assert high < idf.TABLE_7_1[-1].f20_hz - 100.0


@pytest.mark.validation
def test_plots_are_written(table_rows, tmp_path):
    """The Fig. 7.10-7.12 plots are PNG files of real content; the text table has one line per
    load of Table 7.1 (thesis: 9.8 to 98 N in steps of 9.8 N) holding that row's identified
    k_n, k_t [GN/m^2] and c_n, c_t [kNs/m^2] to the printed digits
    (expected: the identification results it is made from, rounded half a unit of the last digit)."""
    p1 = plot_iso_frequency(table_rows[4].stiffness, tmp_path / "fig7_10.png", title="49 N")
    p2 = plot_identified(table_rows, tmp_path / "fig7_11_12.png")
    for p in (p1, p2):
        data = p.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    text = idf.format_table(table_rows)
    lines = text.splitlines()
    assert len(lines) == 2 + 10 + 2
    for k, (line, r) in enumerate(zip(lines[2:12], table_rows)):
        f = line.split()
        load, kn, kt, cn, ct = (float(x) for x in f[:5])
        assert load == pytest.approx(9.8 * (k + 1), abs=0.05)
        want = (r.stiffness.kn / 1e9, r.stiffness.kt / 1e9, r.damping.cn / 1e3, r.damping.ct / 1e3)
        assert all(abs(g - w) <= 0.5 * u for g, w, u in zip((kn, kt, cn, ct), want, (1e-4, 1e-4, 1e-3, 1e-3)))
