"""The Ch. 4 parameter studies on the thesis' own FE disc and pin (``disc.model = "fe"``,
``pin.model = "fe"``; :mod:`brakesqueal.fe.ch4`, scenarios/fig4_*_fe.toml).

Where the numbers come from: the mode counts and the lock-in / lock-out of Fig. 4.11 are the
thesis' (Sec. 4.3: "56 modes for the disc and 13 modes for the pin"; Sec. 4.3.2: "not only
predicts lock-in behaviour but also a lock-out characteristic"); the thesis states no k_n of
either event, so only their existence and order are checked (the values are in
docs/thesis_comparison.md with the command that gives them). The canonical form of the pin's
double modes is checked against a second input: the same modes rotated at random within
each double pair must give the same canonical modes.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest

from brakesqueal.errors import ParameterError
from brakesqueal.fe.ch4 import canonical_pin_modes
from brakesqueal.fe.solid import PinModel, SolidModes, pin_model, solve_solid
from brakesqueal.scenario import load_scenario, parse_scenario, read_toml

ROOT = Path(__file__).resolve().parents[1]
FE_FILES = sorted((ROOT / "scenarios").glob("fig4_*_fe.toml"))


@pytest.fixture(scope="module")
def fe_cache(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    mp.setenv("BRAKESQUEAL_CACHE_DIR", str(tmp_path_factory.mktemp("fe_cache")))
    yield
    mp.undo()


@pytest.mark.conformance
def test_fe_scenarios_parse_and_name_their_model():
    """Every Ch. 4 figure has an FE twin next to its calibrated-Kirchhoff file (Figs. 4.7,
    4.9-4.14, 4.23), with the thesis' Sec. 4.3 moduli and the disc's tangential motion (eq. 4.10)."""
    stems = {p.name[: -len("_fe.toml")] for p in FE_FILES}
    assert {
        "fig4_7_alpha_kn",
        "fig4_9_kn_mu",
        "fig4_10_mu_sweep",
        "fig4_11_kn_sweep",
        "fig4_12_kn_kt_mu0",
        "fig4_13_kn_kt",
        "fig4_14_damping",
        "fig4_23_corner_neutral",
    } <= stems
    for p in FE_FILES:
        sc = load_scenario(p)
        assert (sc.disc.model, sc.pin.model) == ("fe", "fe"), p.name
        assert sc.disc.youngs_modulus == 212e9 and sc.pin.youngs_modulus == 241e9
        assert sc.disc.tangential_coupling
        assert (ROOT / "scenarios" / (p.name[: -len("_fe.toml")] + ".toml")).is_file()


@pytest.mark.conformance
@pytest.mark.parametrize(
    "table, key",
    [
        ({"disc": {"model": "plate"}}, "disc.model"),
        ({"pin": {"model": "solid"}}, "pin.model"),
        ({"disc": {"model": "fe", "modal_file": "d.uff"}}, "disc.modal_file"),
        ({"pin": {"model": "fe", "chuck_length": -0.01}}, "pin.chuck_length"),
    ],
)
def test_bad_model_keys_are_refused_by_name(table, key):
    """ParameterError names the key before anything is computed (scenarios/README.md rules)."""
    with pytest.raises(ParameterError) as err:
        parse_scenario(table)
    assert key in str(err.value)


@pytest.mark.validation
def test_canonical_pin_modes_do_not_depend_on_the_rotation_within_double_modes():
    """Second input: the eigenvectors of each double mode (square section: y / z bending; the two
    rigid modes) rotated by a random angle give the same canonical modes to 1e-9, pure y bending
    first; families bending_y / bending_z alternate within each pair (coarse 12 x 2 x 2 pin)."""
    pm = PinModel(length_elements=12, width_elements=2, depth_elements=2)
    modes = solve_solid(pin_model(pm), 8)
    ref, fam = canonical_pin_modes(modes, pm)
    rng = np.random.default_rng(7)
    V = modes.shapes.copy()
    for k in (0, 2, 4, 6):  # pairs: rigid (axial, torsion), bending 1, 2, 3
        theta = rng.uniform(0, 2 * np.pi)
        c, s = np.cos(theta), np.sin(theta)
        V[k : k + 2] = np.array([[c, s], [-s, c]]) @ V[k : k + 2]
    rot, fam2 = canonical_pin_modes(SolidModes(modes.model, modes.frequencies_hz, V), pm)
    scale = np.abs(ref.shapes).max()
    assert np.abs(rot.shapes - ref.shapes).max() <= 1e-9 * scale
    assert fam == fam2
    assert fam[2:6] == ("bending_y", "bending_z", "bending_y", "bending_z")
    assert ref.frequencies_hz[0] == ref.frequencies_hz[1] == 0.0
    assert ref.frequencies_hz[2] == ref.frequencies_hz[3]


@pytest.mark.validation
@pytest.mark.slow  # ~15 s for the FE disc and pin on first use
def test_fe_fig4_11_has_the_thesis_mode_counts_lock_in_and_lock_out(fe_cache):
    """Sec. 4.3: 56 disc and 13 pin modes below 20 kHz; Fig. 4.11 / Sec. 4.3.2: along k_n at
    mu = 0.15 the (3,0)c mode locks in with the pin's second y bending and locks out again
    below 10 GN/m^2 (reduced cost: 41 points instead of 201)."""
    from brakesqueal.analysis.affine import AffineContactModel
    from brakesqueal.studies.study.run import parse_study, run_study

    sc = load_scenario(ROOT / "scenarios" / "fig4_11_kn_sweep_fe.toml")
    system = sc.build_system()
    assert system.disc.omega.size == 56 and system.pin.n_modes == 13
    assert sum(lab.startswith("bending_y") for lab in system.pin.labels) == 4
    data = read_toml(ROOT / "scenarios" / "fig4_11_kn_sweep_fe.toml")
    data["study"]["x_range"] = [0.0, 10.0e9, 41]
    parse_study(data["study"])
    sc41 = parse_scenario(data, str(ROOT / "scenarios"))
    with tempfile.TemporaryDirectory() as tmp:
        summ = run_study(sc41, Path(tmp) / "o", system=AffineContactModel.from_system(system), plots=False)
    (res,) = summ["results"]
    ins = [e for e in res["lock_ins"] if "(3,0)c" in str(e)]
    outs = [e for e in res["lock_outs"] if "(3,0)c" in str(e)]
    assert ins and outs
    assert ins[0]["value"] < outs[0]["value"] < 10e9
