"""Model updating (thesis Sec. 7.2-7.3): least squares with finite-difference sensitivities
recovers known parameters from synthetic 'measurements' made with other values."""

import numpy as np
import pytest

from brakesqueal.analysis.frf import FrfPoint
from brakesqueal.analysis.identify import Table71Row
from brakesqueal.analysis.updating import TargetMode, UpdatingModel, _pair, model_modes, update
from brakesqueal.analysis.updating_law import identify_contact_law, law_values
from brakesqueal.errors import ParameterError

POINTS = [
    FrfPoint("disc", 0.12, 20.0),
    FrfPoint("disc", 0.14, 55.0),
    FrfPoint("disc", 0.10, 100.0),
    FrfPoint("pin", direction="y"),
]
COORDS = ["(2,0)s", "(2,0)c", "(3,0)s", "(3,0)c", "pin bending_y 2", "pin bending_z 2"]


def _synthetic(model, truth, coords=COORDS):
    fn, z, V, sh = model_modes(model, truth)
    idx = _pair(model, [TargetMode(1.0, None, c) for c in coords], fn, V)
    return [
        TargetMode(float(fn[i]), float(z[i]) if z[i] > 1e-6 else None, c, tuple(sh[:, i])) for i, c in zip(idx, coords)
    ]


@pytest.fixture(scope="module")
def model(fig55_system):
    return UpdatingModel(fig55_system, POINTS, e_ref=200e9)


@pytest.mark.validation
def test_updating_recovers_known_parameters(model):
    """Expected: the parameter values the synthetic modes were made with (E 208 GPa, k_n
    2.5, k_t 0.45 GN/m^2, c_n 16, c_t 1.5 kNs/m^2), from a start 4-50 % away, to 1e-6
    (exact data); MAC 1 against the synthetic shapes; residuals ~ 0."""
    truth = {
        "disc.youngs_modulus": 208e9,
        "contact.kn": 2.5e9,
        "contact.kt": 0.45e9,
        "contact.cn": 16e3,
        "contact.ct": 1.5e3,
    }
    start = {
        "disc.youngs_modulus": 200e9,
        "contact.kn": 2.9e9,
        "contact.kt": 0.3e9,
        "contact.cn": 19e3,
        "contact.ct": 1e3,
    }
    r = update(model, _synthetic(model, truth), start)
    assert r.success
    for k, v in truth.items():
        assert r.parameters[k] == pytest.approx(v, rel=1e-6)
    assert np.all(r.mac > 1 - 1e-9)
    assert np.abs(r.residuals).max() < 1e-8
    assert all(r.std[k] > 0 for k in truth)


@pytest.mark.slow
@pytest.mark.validation
def test_updating_uncertainty_matches_monte_carlo(model):
    """Expected: the linearised standard deviation sqrt(diag (J^T J)^-1) of ln E, ln k_n
    agrees with the scatter of 20 fits to data perturbed by the stated sigmas (0.1 % on
    frequency) within 40 % (sampling error of a 20-sample standard deviation ~ 16 %)."""
    truth = {"disc.youngs_modulus": 205e9, "contact.kn": 2.6e9}
    targets = [t for t in _synthetic(model, truth, ["(2,0)s", "(2,0)c", "(3,0)s", "(3,0)c"])]
    targets = [TargetMode(t.frequency_hz, None, t.coordinate) for t in targets]
    ref = update(model, targets, truth)
    rng = np.random.default_rng(5)
    fits = []
    for _ in range(20):
        noisy = [TargetMode(t.frequency_hz * (1 + 1e-3 * rng.standard_normal()), None, t.coordinate) for t in targets]
        fits.append([update(model, noisy, truth).parameters[k] for k in truth])
    scatter = np.std(np.log(np.array(fits)), axis=0, ddof=1)
    predicted = np.array([ref.std[k] / ref.parameters[k] for k in truth])
    np.testing.assert_allclose(scatter, predicted, rtol=0.4)


@pytest.mark.slow
@pytest.mark.validation
def test_contact_law_fits_a_synthetic_table(model):
    """Expected: a synthetic Table 7.1 made with s_2 = 1.30, s_3 = 1.04, k_n = 2.9 GN/m^2
    (N/98 N)^0.1, k_t = 0.5 GN/m^2 (N/98 N)^0.15, c_n = 19 kNs/m^2 (N/98 N)^0.1,
    c_t = 2 kNs/m^2 (N/98 N)^0.5 at five loads is fitted to < 0.3 % in frequency (seen 0.19 %), with
    k_n(98 N), k_t(98 N) within 10 % and c_n0 within 5 %. Not to 1e-4: from the default
    starts the fit ends in a neighbouring minimum (seen: s_2 = 1.316, k_n0 = 2.89 GN/m^2,
    k_t0 = 0.473 GN/m^2, p_t = 0.11 for 0.15), the disc's (2,0) stiffness and k_n, k_t trading off near the
    pin's veering mode (correlation up to 0.99999): the finding of docs/test_side.md 'Table 7.1 alone'."""
    law = {
        "disc.family_n2": 1.30,
        "disc.family_n3": 1.04,
        "kn0": 2.9e9,
        "pn": 0.1,
        "kt0": 0.5e9,
        "pt": 0.15,
        "cn0": 19e3,
        "qn": 0.1,
        "ct0": 2e3,
        "qt": 0.5,
    }
    rows = []
    for load in (9.8, 29.4, 49.0, 78.4, 98.0):
        fn, z, V, _ = model_modes(model, law_values(law, load, 98.0))
        i20, i30 = _pair(model, [TargetMode(1.0, None, "(2,0)c"), TargetMode(1.0, None, "(3,0)c")], fn, V)
        rows.append(Table71Row(load, fn[i20], 100 * z[i20], fn[i30], 100 * z[i30]))
    st1, st2, table = identify_contact_law(model, rows, passes=1)
    got = {**st1.parameters, **st2.parameters}
    for r in table:
        assert abs(r["f20_model_hz"] / r["f20_measured_hz"] - 1) < 3e-3
        assert abs(r["f30_model_hz"] / r["f30_measured_hz"] - 1) < 3e-3
    assert got["kn0"] == pytest.approx(law["kn0"], rel=0.1)
    assert got["kt0"] == pytest.approx(law["kt0"], rel=0.1)
    assert got["cn0"] == pytest.approx(law["cn0"], rel=0.05)


@pytest.mark.validation
def test_updating_refuses_unknown_parameters(model):
    """Expected: the documented interface: an unknown parameter is refused by name."""
    with pytest.raises(ParameterError, match="updating.parameters"):
        update(model, [TargetMode(1200.0, None, "(2,0)c")], {"disc.poisson": 0.3})


@pytest.mark.validation
def test_updating_section_is_strict(tmp_path, capsys):
    """Expected: the documented interface (scenarios/README.md, [updating]): unknown keys,
    kinds and start parameters are refused by name with exit status 2."""
    from brakesqueal.cli import main

    for text, key in (
        ("[updating]\nbogus = 1\n", "updating.bogus"),
        ("[updating]\nkind = 'modes'\n", "updating.kind"),
        ("[updating]\nstiffness_start = { kx = 1.0 }\n", "updating.stiffness_start.kx"),
    ):
        p = tmp_path / "u.toml"
        p.write_text(text)
        assert main(["update", str(p), "--out", str(tmp_path / "o")]) == 2
        assert key in capsys.readouterr().err
