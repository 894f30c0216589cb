"""Parameter studies from a scenario's [study] table (brakesqueal.studies.study.run, thesis Ch. 4).

Validation by name, the seven fig4_* scenario files, small maps and sweeps end to end
(atomic output folder), and two thesis results: the onset of instability WITHOUT lock-in
of Fig. 4.14 (thesis Sec. 4.4.2.2: mode 14, pin 2nd y-bending, unstable for mu > 0.1106)
and the lock-in of Fig. 4.10 (pin 2nd y-bending locks into the disc's 3ND cosine mode;
the thesis gives no mu for it; this model's, 0.1507 at k_n = 2.4 GN/m^2, is the regression
value study.fig4_10.lock_in_mu).

All fig4_* files share one structure ([disc], [pin], contact geometry), so one system is
built per session and passed to run_study (every contact parameter comes from the file).
"""

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from brakesqueal.cli import main
from brakesqueal.errors import ParameterError
from brakesqueal.scenario import Scenario, load_scenario
from brakesqueal.studies.study import run as study_mod
from brakesqueal.studies.study.run import parse_study, run_study

import _reference as ref
from test_energy import THESIS_MU, THESIS_TOL

ROOT = Path(__file__).resolve().parents[1]
SCEN = ROOT / "scenarios"
FILES = [
    "fig4_7_alpha_kn",
    "fig4_9_kn_mu",
    "fig4_10_mu_sweep",
    "fig4_11_kn_sweep",
    "fig4_13_kn_kt",
    "fig4_14_damping",
    "fig4_23_corner_neutral",
]
SWEEP = {"kind": "sweep", "x": "mu", "x_range": [0.0, 0.5, 11]}
MAP = {"kind": "map", "x": "k_n", "x_range": [0.0, 1e10, 5], "y": "mu", "y_range": [0.0, 0.5, 5]}


@pytest.fixture(scope="session")
def fig4_system():
    return load_scenario(SCEN / "fig4_10_mu_sweep.toml").build_system()


def _sc(name) -> Scenario:
    return load_scenario(SCEN / f"{name}.toml")


# --------------------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------------------
BAD = [
    ({}, "study", "needs a [study] table"),
    ({"x": "mu", "x_range": [0, 1, 3]}, "study.kind = None", "must be one of"),
    ({**SWEEP, "kind": "plane"}, "study.kind = 'plane'", "must be one of"),
    ({**SWEEP, "xrange": [0, 1, 3]}, "study.xrange", "unknown key"),
    ({**SWEEP, "y": "k_n"}, "study.y", "applies only to kind = 'map'"),
    ({**MAP, "locations": ["corner"]}, "study.locations", "applies only to kind = 'sweep'"),
    ({**SWEEP, "x": "k_q"}, "study.x = 'k_q'", "unknown parameter; allowed: friction_coefficient"),
    ({"kind": "sweep", "x": "mu"}, "study.x_range", "is required"),
    ({**SWEEP, "x_range": [0.5, 0.0, 11]}, "study.x_range = [0.5, 0.0, 11]", "inverted or empty range"),
    ({**SWEEP, "x_range": [0.2, 0.2, 11]}, "study.x_range", "inverted or empty range"),
    ({**SWEEP, "x_range": [0.0, 0.5, 1]}, "study.x_range", "must be >= 2"),
    ({**SWEEP, "x_range": [0.0, 0.5, 2.5]}, "study.x_range", "must be an integer"),
    ({**SWEEP, "x_range": [0.0, 0.5]}, "study.x_range", "[start, stop, count]"),
    ({**SWEEP, "x_range": [0.0, float("nan"), 11]}, "study.x_range", "finite"),
    ({**SWEEP, "x_range": [-0.1, 0.5, 11]}, "study.x_range", "friction_coefficient must be >= 0"),
    ({**SWEEP, "x": "alpha", "x_range": [-90.0, 0.0, 11]}, "study.x_range", "in [-89, 89] deg"),
    ({**SWEEP, "band_hz": [3500.0, 2500.0]}, "study.band_hz", "0 <= lo < hi"),
    ({**SWEEP, "band_hz": [2500.0, float("inf")]}, "study.band_hz", "finite"),
    ({**SWEEP, "fixed": {"k_q": 1.0}}, "study.fixed.k_q", "unknown parameter"),
    ({**SWEEP, "fixed": {"k_n": float("nan")}}, "study.fixed.k_n = nan", "finite"),
    ({**SWEEP, "fixed": {"c_n": -1.0}}, "study.fixed.c_n = -1.0", "must be >= 0"),
    ({**SWEEP, "fixed": {"friction_coefficient": 0.2}}, "study.fixed.friction_coefficient", "is swept"),
    ({**SWEEP, "fixed": {"k_n": 1e9, "normal_stiffness_per_length": 2e9}}, "study.fixed", "given twice"),
    ({**SWEEP, "fixed": {"location": "corner"}}, "study.fixed.location", "study.locations"),
    ({**SWEEP, "locations": ["corner", "tip"]}, "study.locations", "must be one of"),
    ({**SWEEP, "locations": []}, "study.locations", "non-empty"),
    ({**MAP, "y": "normal_stiffness_per_length"}, "study.y", "must differ from study.x"),
    ({**MAP, "x_slices": [2e10]}, "study.x_slices", "must lie in the range"),
    ({**MAP, "y_slices": [float("nan")]}, "study.y_slices", "finite"),
    ({**MAP, "slice_count": 1}, "study.slice_count", "integer in [2,"),
    ({**MAP, "y_range": [0.0, 0.5, 1001], "x_range": [0.0, 1e10, 1001]}, "study.y_range", "at most 250000"),
]


@pytest.mark.validation
@pytest.mark.parametrize("table,name,allowed", BAD, ids=[b[1] + ": " + b[2] for b in BAD])
def test_bad_study_tables_are_refused_by_name(table, name, allowed):
    """Documented interface: each bad [study] table (BAD) is refused with the key, the value
    and what is allowed."""
    with pytest.raises(ParameterError) as exc:
        parse_study(table)
    msg = str(exc.value)
    assert msg.startswith(name) and allowed in msg, msg


@pytest.mark.validation
def test_aliases_and_spec():
    """Parameter aliases resolve to the long names, ranges expand to linspace, the spec is
    JSON and frozen."""
    spec = parse_study(
        {**MAP, "band_hz": [2500, 3500], "fixed": {"alpha": 4, "k_t": 4e7}, "x_slices": [2.4e9], "y_slices": [0.15]}
    )
    assert spec.x.name == "normal_stiffness_per_length" and spec.y.name == "friction_coefficient"
    assert spec.fixed_dict == {"inclination_deg": 4.0, "tangential_stiffness_per_length": 4e7}
    np.testing.assert_allclose(spec.y.values, [0, 0.125, 0.25, 0.375, 0.5])
    assert spec.band_hz == (2500.0, 3500.0) and spec.x_slices == (2.4e9,)
    json.dumps(spec.as_dict())
    with pytest.raises(AttributeError):
        spec.kind = "sweep"  # frozen


@pytest.mark.validation
def test_cli_bad_study_one_line_exit_2_nothing_written(tmp_path, capsys):
    """Documented interface: exit 2, one line naming the key, no output folder; a file
    without [study] is refused too."""
    text = (
        (SCEN / "fig4_10_mu_sweep.toml").read_text().replace("x_range = [0.0, 0.5, 201]", "x_range = [0.5, 0.0, 201]")
    )
    path = tmp_path / "bad.toml"
    path.write_text(text)
    code = main(["study", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith("brakesqueal: error: study.x_range = [0.5, 0.0, 201]") and "inverted" in err
    assert err.strip().count("\n") == 0 and "Traceback" not in err
    assert not (tmp_path / "out").exists()
    path.write_text((SCEN / "fig5_5_tuned.toml").read_text())  # no [study] table at all
    assert main(["study", str(path), "--out", str(tmp_path / "out")]) == 2
    assert "needs a [study] table" in capsys.readouterr().err


# --------------------------------------------------------------------------------------
# the scenario files
# --------------------------------------------------------------------------------------
@pytest.mark.validation
@pytest.mark.parametrize("name", FILES)
def test_scenario_files_parse_with_the_thesis_values(name):
    """The seven fig4_* files hold the parameters of the thesis' figures (Ch. 4 captions:
    axes, ranges and fixed values, table inside) on the calibrated structure without
    structural damping."""
    sc = _sc(name)
    spec = parse_study(sc.study)
    vals = study_mod.base_values(sc, spec)
    assert sc.name == name
    # Ch. 4: no structural damping; the structure is the calibrated default's
    assert sc.pin.damping_y == (0.0, 0.0) and sc.pin.damping_z == (0.0, 0.0) and sc.pin.other_damping_ratio == 0.0
    assert sc.disc.damping_ratio == 0.0 and sc.disc.youngs_modulus == 200e9 and sc.contact.radius == 0.120
    assert vals["tangential_damping_per_length"] == 0.0
    swept = {spec.x.name} | ({spec.y.name} if spec.y else set())
    expect = {
        "fig4_7_alpha_kn": (
            "map",
            {"normal_stiffness_per_length": (0, 3e9), "inclination_deg": (-30, 30)},
            {"friction_coefficient": 0.15, "tangential_stiffness_per_length": 40e6, "normal_damping_per_length": 0.0},
        ),
        "fig4_9_kn_mu": (
            "map",
            {"normal_stiffness_per_length": (0, 10e9), "friction_coefficient": (0, 0.5)},
            {"inclination_deg": 4.0, "tangential_stiffness_per_length": 40e6, "normal_damping_per_length": 0.0},
        ),
        "fig4_10_mu_sweep": (
            "sweep",
            {"friction_coefficient": (0, 0.5)},
            {
                "normal_stiffness_per_length": 2.4e9,
                "inclination_deg": 4.0,
                "tangential_stiffness_per_length": 40e6,
                "normal_damping_per_length": 0.0,
            },
        ),
        "fig4_11_kn_sweep": (
            "sweep",
            {"normal_stiffness_per_length": (0, 10e9)},
            {
                "friction_coefficient": 0.15,
                "inclination_deg": 4.0,
                "tangential_stiffness_per_length": 40e6,
                "normal_damping_per_length": 0.0,
            },
        ),
        "fig4_13_kn_kt": (
            "map",
            {"normal_stiffness_per_length": (0, 10e9), "tangential_stiffness_per_length": (0, 0.8e9)},
            {"friction_coefficient": 0.15, "inclination_deg": 8.0, "normal_damping_per_length": 0.0},
        ),
        "fig4_14_damping": (
            "sweep",
            {"friction_coefficient": (0, 0.5)},
            {
                "normal_stiffness_per_length": 2.4e9,
                "inclination_deg": 4.0,
                "tangential_stiffness_per_length": 40e6,
                "normal_damping_per_length": 10e3,
            },
        ),
        "fig4_23_corner_neutral": (
            "sweep",
            {"inclination_deg": (-20, 20)},
            {
                "friction_coefficient": 0.15,
                "normal_stiffness_per_length": 2.4e9,
                "tangential_stiffness_per_length": 40e6,
                "normal_damping_per_length": 0.0,
            },
        ),
    }[name]
    kind, axes, fixed = expect
    assert spec.kind == kind and swept == set(axes)
    for ax in [spec.x] + ([spec.y] if spec.y else []):
        assert (ax.start, ax.stop) == axes[ax.name] and ax.count <= (61 if kind == "map" else 201)
    for k, v in fixed.items():
        assert vals[k] == v, k
    if name == "fig4_23_corner_neutral":
        assert spec.locations == ("corner", "neutral_axis")
    if name in ("fig4_9_kn_mu",):
        assert spec.band_hz == (2500.0, 3500.0) and spec.x_slices == (2.4e9,) and spec.y_slices == (0.15,)


# --------------------------------------------------------------------------------------
# end to end
# --------------------------------------------------------------------------------------
@pytest.mark.validation
def test_small_map_end_to_end(tmp_path, fig4_system):
    """A 9 x 7 map end to end: the documented output files and summary keys, counts, the
    lock-in slice of the (3,0)c disc and pin bending_y 2 modes (thesis Fig. 4.10), array
    shapes in study.npz, no temporary folder."""
    sc = replace(
        _sc("fig4_9_kn_mu"),
        study={
            **MAP,
            "x_range": [0.0, 1e10, 9],
            "y_range": [0.0, 0.5, 7],
            "band_hz": [2500.0, 3500.0],
            "x_slices": [2.4e9],
            "y_slices": [0.15],
            "slice_count": 41,
        },
    )
    out = tmp_path / "map"
    summary = run_study(sc, out, system=fig4_system)
    names = {p.name for p in out.iterdir()}
    assert {
        "study.npz",
        "summary.json",
        "map.png",
        "map_surfaces.png",
        "slice_mu_at_k_n_2.4.png",
        "slice_k_n_at_mu_0.15.png",
    } == names
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temp folder left
    js = json.loads((out / "summary.json").read_text())
    assert js["kind"] == "map" and js["plots"] == summary["plots"]
    for key in (
        "counts",
        "max_growth_rate",
        "squeal_frequency_hz",
        "unstable_extent",
        "critical",
        "slices",
        "parameters",
        "grid",
        "band_hz",
        "unstable_tracks",
    ):
        assert key in js, key
    assert js["counts"]["points"] == 63 and 0 < js["counts"]["unstable_points"] < 63
    g = js["max_growth_rate"]
    assert g["value_per_s"] > 0 and 2500 <= g["frequency_hz"] <= 3500
    assert {"normal_stiffness_per_length", "friction_coefficient"} <= set(g)
    assert js["parameters"]["friction_coefficient"] is None and js["parameters"]["inclination_deg"] == 4.0
    assert len(js["slices"]) == 2
    sl = js["slices"][0]
    for key in ("lock_ins", "lock_outs", "onsets_without_lock_in", "unstable_ranges", "max_growth_rate"):
        assert key in sl
    assert sl["lock_ins"] and {c["name"] for m in sl["lock_ins"][0]["modes"] for c in m["components"]} >= {
        "disc (3,0)c",
        "pin bending_y 2",
    }
    with np.load(out / "study.npz") as d:
        assert d["eigenvalues"].shape[:2] == (7, 9) and d["tracked"].shape[:2] == (7, 9)
        assert d["unstable_mask"].shape == d["eigenvalues"].shape
        assert str(d["x_name"]) == "normal_stiffness_per_length"
        params = json.loads(str(d["parameters"]))
        assert params["study"]["kind"] == "map" and params["values"]["normal_stiffness_per_length"] is None
        assert d["slice0.tracked"].shape[0] == 41


@pytest.mark.validation
def test_small_sweep_through_the_cli(tmp_path, capsys, monkeypatch, fig4_system):
    """`brakesqueal study` end to end (the system build is replaced by the session's
    system: same structure; every contact parameter still comes from the file)."""
    text = (
        (SCEN / "fig4_23_corner_neutral.toml")
        .read_text()
        .replace("x_range = [-20.0, 20.0, 161]", "x_range = [-20.0, 20.0, 41]")
    )
    path = tmp_path / "s.toml"
    path.write_text(text)
    monkeypatch.setattr(Scenario, "build_system", lambda self: fig4_system)
    out = tmp_path / "o"
    assert main(["study", str(path), "--out", str(out)]) == 0
    cap = capsys.readouterr()
    assert "results in" in cap.out and "contact at neutral_axis" in cap.out and "lock-in at alpha" in cap.out
    assert "sweep alpha: 41 points" in cap.err  # progress lines
    assert {p.name for p in out.iterdir()} == {
        "study.npz",
        "summary.json",
        "sweep_corner.png",
        "sweep_neutral_axis.png",
        "locations.png",
    }
    js = json.loads((out / "summary.json").read_text())
    assert js["locations"] == ["corner", "neutral_axis"] and len(js["results"]) == 2
    with np.load(out / "study.npz") as d:
        assert d["corner.eigenvalues"].shape[0] == 41 and d["neutral_axis.tracked"].shape[0] == 41


@pytest.mark.validation
def test_nothing_left_on_failure_and_old_result_kept(tmp_path, monkeypatch, fig4_system):
    """Atomic output: a failing plot leaves no folder, an earlier result survives a failed
    re-run, foreign folders and systems of another geometry are refused before anything
    runs."""
    sc = replace(_sc("fig4_10_mu_sweep"), study=dict(SWEEP))
    out = tmp_path / "o"

    def boom(*a, **k):
        raise RuntimeError("plot failed")

    monkeypatch.setattr("brakesqueal.reports.study_plots.plot_sweep", boom)
    with pytest.raises(RuntimeError, match="plot failed"):
        run_study(sc, out, system=fig4_system)
    assert list(tmp_path.iterdir()) == []  # no output folder, no temporary folder
    monkeypatch.undo()
    run_study(sc, out, system=fig4_system)
    before = (out / "summary.json").read_text()
    monkeypatch.setattr("brakesqueal.reports.study_plots.plot_sweep", boom)
    with pytest.raises(RuntimeError):
        run_study(sc, out, system=fig4_system)
    assert (out / "summary.json").read_text() == before  # the previous result is intact
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o"]
    # a folder with foreign files is refused before anything runs
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    with pytest.raises(ParameterError, match="out_dir"):
        run_study(sc, tmp_path / "mine", system=fig4_system)
    # a system of another contact geometry is refused
    other = replace(sc, contact=replace(sc.contact, nodes=7))
    with pytest.raises(ParameterError, match="system"):
        run_study(other, tmp_path / "x", system=fig4_system)
    assert not (tmp_path / "x").exists()


# --------------------------------------------------------------------------------------
# thesis results
# --------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def fig4_14(tmp_path_factory, fig4_system):
    out = tmp_path_factory.mktemp("fig4_14") / "o"
    return run_study(_sc("fig4_14_damping"), out, system=fig4_system, plots=False)["results"][0]


@pytest.mark.validation
def test_fig4_14_onset_without_lock_in(fig4_14):
    """Thesis Sec. 4.3.4 / 4.4.2.2: with c_n = 10 kNs/m^2 the mode dominated by the pin's
    2nd y-bending becomes unstable without lock-in, at mu = 0.1106. This model: 0.110373
    (201 points, interpolated), 2.3e-4 below; THESIS_TOL = 3e-4 and why the model differs:
    tests/test_energy.py (test_damped_case_sign_change_at_the_thesis_mu)."""
    r = fig4_14
    assert not r["lock_ins"]
    ons = r["onsets_without_lock_in"]
    assert len(ons) == 1
    e = ons[0]
    assert e["value"] == pytest.approx(THESIS_MU, abs=THESIS_TOL) and e["with_lock_in"] is False
    assert e["modes"][0]["components"][0]["name"] == "pin bending_y 2"
    assert r["unstable_ranges"][0]["from"] == pytest.approx(e["value"])
    assert 2600 < e["frequency_hz"] < 2750


@pytest.mark.regression
def test_fig4_14_onset_regression(fig4_14):
    """The model's onset mu of Fig. 4.14: 0.1103731 (regression value study.fig4_14.onset_mu)."""
    assert fig4_14["onsets_without_lock_in"][0]["value"] == ref.approx("study.fig4_14.onset_mu")


@pytest.fixture(scope="module")
def fig4_10_study(tmp_path_factory, fig4_system):
    return run_study(_sc("fig4_10_mu_sweep"), tmp_path_factory.mktemp("fig4_10") / "o", system=fig4_system, plots=False)


@pytest.mark.validation
def test_fig4_10_lock_in(fig4_10_study):
    """Thesis Sec. 4.3.2, Fig. 4.10: undamped, k_n = 2.4 GN/m^2 - the pin's 2nd y-bending
    locks into the disc's 3ND cosine mode; stable before it. The thesis gives no mu for it
    (the FE model of docs/thesis_comparison.md: 0.127); this model's value is the regression
    test below."""
    s = fig4_10_study
    r = s["results"][0]
    assert len(r["lock_ins"]) == 1
    e = r["lock_ins"][0]
    names = {m["components"][0]["name"] for m in e["modes"]} | {c["name"] for m in e["modes"] for c in m["components"]}
    assert {"disc (3,0)c", "pin bending_y 2"} <= names
    assert r["unstable_ranges"][0]["from"] == pytest.approx(e["value"]) and not r["onsets_without_lock_in"]
    assert math.isclose(s["parameters"]["normal_stiffness_per_length"], 2.4e9)


@pytest.mark.regression
def test_fig4_10_lock_in_mu(fig4_10_study):
    """The mu of that lock-in, 0.1507 (regression value study.fig4_10.lock_in_mu)."""
    assert fig4_10_study["results"][0]["lock_ins"][0]["value"] == ref.approx("study.fig4_10.lock_in_mu")


@pytest.mark.validation
def test_fig4_23_neutral_axis_squeals_only_digging(tmp_path, fig4_system):
    """Thesis Sec. 4.4.3: contact on the neutral axis - squeal only in digging positions
    (alpha < 0); at the corner both leaning and digging."""
    s = run_study(_sc("fig4_23_corner_neutral"), tmp_path / "o", system=fig4_system, plots=False)
    by = {r["location"]: r for r in s["results"]}
    corner, neutral = by["corner"]["unstable_ranges"], by["neutral_axis"]["unstable_ranges"]
    assert neutral and all(r["to"] < 0 for r in neutral)
    assert any(r["to"] < 0 for r in corner) and any(r["from"] > 0 for r in corner)
