"""FRFs of the linear model (thesis Ch. 7): the pole-residue sum against a direct solve of
the second-order equations, against a simulated stepped-sine run in the time domain, the
adaptive grid against a closed-form peak, UFF 58 / CSV round trips, the [frf] command."""

import json
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

from brakesqueal._linalg import first_order
from brakesqueal.analysis.frf import (
    FrfPoint,
    compute_frf,
    direct_frf,
    force_distribution,
    frequency_grid,
    frf_from_poles,
    model_matrices,
    poles_residues,
)
from brakesqueal.cli import main
from brakesqueal.errors import ParameterError
from brakesqueal.modal.uff58 import FrfRecord, read_frf_csv, read_uff58, write_frf_csv, write_uff58
from brakesqueal.scenario import parse_scenario
from brakesqueal.studies.frf.run import parse_frf

DISC = FrfPoint("disc", 0.12, 20.0)
PIN_Y = FrfPoint("pin", direction="y")


def _FD(system, exc, rsp):
    F = np.column_stack([force_distribution(system, p) for p in exc])
    D = np.vstack([force_distribution(system, p) for p in rsp])
    return F, D


@pytest.mark.validation
@pytest.mark.parametrize(
    "config", [dict(), dict(rotating=True), dict(rotating=True, friction_slope=True), dict(contact=False)]
)
def test_frf_equals_direct_second_order_solve(fig55_system, config):
    """Expected: H = D (K - w^2 M + i w C)^-1 F solved frequency by frequency (exact identity
    with the pole-residue sum of a diagonalisable first-order form, to round-off; the free pin
    is defective and must fall back to the direct solve)."""
    s = fig55_system
    grid = np.linspace(10.0, 7000.0, 700) if config.get("contact") is False else None  # direct: slow
    r = compute_frf(s, [DISC, PIN_Y], [DISC, PIN_Y], 10.0, 7000.0, frequencies=grid, **config)
    M, C, K = model_matrices(s, **config)
    F, D = _FD(s, [DISC, PIN_Y], [DISC, PIN_Y])
    idx = np.linspace(0, r.frequency_hz.size - 1, 60).astype(int)
    ref = direct_frf(M, C, K, F, D, r.omega[idx])
    err = np.abs(r.receptance[:, :, idx] - ref).max() / np.abs(ref).max()
    assert err < 1e-7  # round-off of the eigenvectors (degenerate cos/sin pairs): ~1e-8 seen
    assert r.unstable == bool(config.get("rotating", False))  # the squeal mode (CEA: +70 1/s)


@pytest.mark.validation
def test_frf_equals_steady_state_of_stepped_sine_time_run(fig55_system):
    """Expected: the steady-state amplitude and phase of a time-domain run of
    M q'' + C q' + K q = F sin(w t) (scipy.signal.lsim, first-order-hold exact stepping at
    64 samples per period, last 20 periods fitted) equal H(w), at three frequencies. Extra
    mass-proportional damping 300 M (decay >= 150 1/s) lets the transient die in 0.08 s."""
    s = fig55_system
    M, C, K = model_matrices(s)
    C = C + 300.0 * M
    F, D = _FD(s, [DISC], [DISC, PIN_Y])
    lam, R = poles_residues(M, C, K, F, D)
    A, B = first_order(M, C, K, F)
    sysd = (A, B, np.hstack([D, np.zeros_like(D)]), np.zeros((2, 1)))
    for f in (1200.0, 2640.0, 4100.0):
        w = 2 * np.pi * f
        H = frf_from_poles(lam, R, [w])[:, 0, 0]
        t = np.arange(0.0, 0.1, 1.0 / (64 * f))
        _, y, _ = signal.lsim(sysd, np.sin(w * t), t)
        tail = t > t[-1] - 20 / f
        basis = np.column_stack([np.sin(w * t[tail]), np.cos(w * t[tail])])
        for k in range(2):
            a, b = np.linalg.lstsq(basis, y[tail, k], rcond=None)[0]
            measured = a + 1j * b  # y = Im(H e^{iwt}) = Re(H) sin + Im(H) cos
            assert abs(measured - H[k]) < 2e-3 * abs(H[k]), (f, k, measured, H[k])


@pytest.mark.validation
def test_adaptive_grid_resolves_a_light_peak():
    """Expected: closed-form SDOF receptance peak 1 / (2 zeta sqrt(1 - zeta^2) k) at
    f_n sqrt(1 - 2 zeta^2); zeta = 1e-4 (bandwidth 0.2 Hz on a 1 Hz grid)."""
    fn, z = 1343.5, 1e-4
    w0 = 2 * np.pi * fn
    M, C, K = np.eye(1), np.array([[2 * z * w0]]), np.array([[w0**2]])
    lam, R = poles_residues(M, C, K, np.eye(1), np.eye(1))
    f = frequency_grid(lam, 10.0, 3000.0, 1.0)
    H = np.abs(frf_from_poles(lam, R, 2 * np.pi * f)[0, 0])
    exact = 1 / (2 * z * np.sqrt(1 - z**2) * w0**2)
    assert H.max() == pytest.approx(exact, rel=2e-4)
    uniform = np.abs(frf_from_poles(lam, R, 2 * np.pi * np.arange(10.0, 3000.0, 1.0))[0, 0])
    assert uniform.max() < 0.5 * exact  # the 1 Hz grid alone misses it


@pytest.mark.validation
@pytest.mark.parametrize("binary", [True, False])
def test_uff58_round_trip(tmp_path, binary):
    """Expected: identity (binary 58b doubles exact; ASCII 58: pyuff writes an uneven
    abscissa with 7 significant digits, the values to 1e-10 relative), even and
    uneven abscissae, labels, quantities, nodes and directions kept."""
    f1 = np.arange(10.0, 500.0, 0.5)
    f2 = np.sort(np.r_[f1, 123.456, 321.0001])
    rng = np.random.default_rng(3)
    recs = [
        FrfRecord(
            f1,
            rng.standard_normal(f1.size) + 1j * rng.standard_normal(f1.size),
            "mobility",
            "disc r=0.12 m",
            "disc r=0.12 m",
            1,
            3,
            1,
            3,
        ),
        FrfRecord(f2, (rng.standard_normal(f2.size) + 1j) * 1e-7, "receptance", "pin tip y", "disc", 2, 2, 1, 3),
        FrfRecord(f1, np.exp(1j * f1), "accelerance", "a", "b", 3, 1, 4, 2),
    ]
    path = tmp_path / "frf.uff"
    write_uff58(path, recs, binary=binary)
    back = read_uff58(path)
    assert len(back) == 3
    for a, b in zip(recs, back):
        assert (b.quantity, b.response, b.reference) == (a.quantity, a.response, a.reference)
        assert (b.response_node, b.response_dir, b.reference_node, b.reference_dir) == (
            a.response_node,
            a.response_dir,
            a.reference_node,
            a.reference_dir,
        )
        np.testing.assert_allclose(b.frequency_hz, a.frequency_hz, rtol=0 if binary else 1e-6)
        np.testing.assert_allclose(b.values, a.values, rtol=0 if binary else 1e-10, atol=0)
    cpath = tmp_path / "frf.csv"
    write_frf_csv(cpath, f1, {"x / y": recs[0].values}, "m/(s N)")
    f, cols, units = read_frf_csv(cpath)
    assert np.array_equal(f, f1) and np.array_equal(cols["x / y"], recs[0].values)
    assert units == {"x / y": "m/(s N)"}


@pytest.mark.validation
def test_frf_section_is_strict():
    """Expected: the documented interface (scenarios/README.md, [frf]): unknown keys and
    bad values are refused by name."""
    for text, key in (
        ("[frf]\nbogus = 1\n", "frf.bogus"),
        ("[frf]\nquantity = 'velocity'\n", "frf.quantity"),
        ("[frf]\nf_min = 100.0\nf_max = 50.0\n", "frf.f_max"),
        ("[frf]\nexcitation = { kind = 'pad' }\n", "frf.point.kind"),
        ("[frf]\nextract = 'measured'\n", "frf.extract"),
    ):
        import tomllib

        with pytest.raises(ParameterError, match=key.replace(".", r"\.")):
            parse_frf(parse_scenario(tomllib.loads(text)))


@pytest.mark.validation
def test_frf_command_writes_files_and_matches_its_own_measurement(fig55_system, tmp_path, capsys):
    """Expected: identity. The command's UFF 58 output, read back as a 'measurement',
    gives measured peaks at the model's own natural frequencies (< 0.05 %) in the (2,0)
    band, where the peaks are apart (near (3,0) the (3,0)c and pin modes, 23 Hz apart, make
    one peak: peak picking cannot split them, the LSCF extraction can), and its CSV
    equals the UFF data."""
    sc = tmp_path / "f.toml"
    sc.write_text(
        "[frf]\nf_min = 1100.0\nf_max = 1350.0\nexcitation = { kind = 'disc', radius = 0.12, angle_deg = 20.0 }\n"
    )
    assert main(["frf", str(sc), "--out", str(tmp_path / "a")]) == 0
    out = tmp_path / "a"
    for name in ("frf.uff", "frf.csv", "frf_1.png", "summary.json"):
        assert (out / name).is_file()
    sc2 = tmp_path / "g.toml"
    sc2.write_text(sc.read_text() + f"measured_file = '{(out / 'frf.uff').as_posix()}'\n")
    assert main(["frf", str(sc2), "--out", str(tmp_path / "b")]) == 0
    summary = json.loads((tmp_path / "b" / "summary.json").read_text())
    rows = summary["measured_vs_predicted"][0]["rows"]
    assert rows and all(r["difference_pct"] is not None and abs(r["difference_pct"]) < 0.05 for r in rows)
    f, cols, _ = read_frf_csv(out / "frf.csv")
    rec = read_uff58(out / "frf.uff")[0]
    assert np.array_equal(f, rec.frequency_hz) and np.array_equal(next(iter(cols.values())), rec.values)
    capsys.readouterr()


@pytest.mark.validation
def test_scenario_files_parse():
    """Expected: the shipped scenarios/frf_*.toml files are valid [frf] tables."""
    import tomllib

    root = Path(__file__).resolve().parents[1] / "scenarios"
    files = sorted(root.glob("frf_*.toml"))
    assert files
    for p in files:
        parse_frf(parse_scenario(tomllib.loads(p.read_text()), str(root)))
