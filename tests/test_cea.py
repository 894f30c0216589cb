"""Complex eigenvalue analysis (brakesqueal.analysis.cea) and ``brakesqueal cea``.

(a) a 2-DOF friction mode-coupling model whose eigenvalues and eigenvectors are known in
    closed form (below, at and above the lock-in point; undamped and damped), real
    eigenvalues, the neutral tolerance;
(b) the default scenario (thesis Fig. 5.5) against scipy.linalg.eig of eq. (4.18) built node
    by node (tests/_eq418.py), and its unstable modes (regression values,
    tests/reference/regression.json);
(c) the command line.
"""

import json
from pathlib import Path

import numpy as np
import pytest
from scipy import linalg
from scipy.optimize import linear_sum_assignment

from brakesqueal.analysis.cea import Mode, cea, cea_report
from brakesqueal.assembly.linear import StateSpace, linear_model
from brakesqueal.cli import main
from brakesqueal.errors import ParameterError

import _reference as ref
from _eq418 import eq_4_18

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "scenarios" / "fig5_5_tuned.toml"


# helpers ---------------------------------------------------------------------------------
def _full_set(modes: list[Mode]) -> np.ndarray:
    """All eigenvalues back from the one-per-pair list: each mode and, if complex, its conjugate."""
    lam = [md.eigenvalue for md in modes] + [np.conj(md.eigenvalue) for md in modes if md.eigenvalue.imag > 0]
    return np.array(lam)


def _first_order(M, C, K):
    n = M.shape[0]
    Mi = np.linalg.inv(M)
    return np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ C]])


def _max_rel_mismatch(a: np.ndarray, b: np.ndarray) -> float:
    """Largest |a_i - b_pi(i)| / |b_pi(i)| over the best one-to-one matching pi."""
    assert a.shape == b.shape
    cost = np.abs(a[:, None] - b[None, :]) / np.abs(b)[None, :]
    r, c = linear_sum_assignment(cost)
    return float(cost[r, c].max())


# (a) 2-DOF mode-coupling model ---------------------------------------------------------------
W = 2 * np.pi * 1000.0  # [rad/s]
K1, K2, KC = W**2, 1.44 * W**2, W**2  # k1, k2 and the friction coupling stiffness k


def _two_dof(mu, c=0.0):
    """M = I, C = c I, K = [[k1, mu k], [-mu k, k2]] (a follower-force / friction coupling)."""
    return np.eye(2), c * np.eye(2), np.array([[K1, mu * KC], [-mu * KC, K2]])


def _closed_form(mu, c=0.0):
    """The four roots by hand.

    det(lambda^2 I + c lambda I + K) = (z + k1)(z + k2) + mu^2 k^2 = 0 with z = lambda^2 + c lambda, so
        z = -p +- sqrt(d^2 - mu^2 k^2),   p = (k1 + k2)/2,  d = (k2 - k1)/2,
        lambda = -c/2 +- sqrt(c^2/4 + z).
    With k1 = W^2, k2 = 1.44 W^2, k = W^2 (W = 2 pi 1000 rad/s): p = 1.22 W^2, d = 0.22 W^2.
    * mu < mu* = d/k = 0.22: z real, c = 0 gives lambda = +-i omega_{1,2},
      omega^2 = p -+ sqrt(d^2 - mu^2 k^2); mu = 0.1: omega^2 = (1.22 -+ 0.195959) W^2,
      f = 1011.95 Hz and 1189.94 Hz, both neutral.
    * mu = mu*: the frequencies merge (lock-in), omega^2 = p, f = sqrt(1.22) kHz = 1104.54 Hz.
    * mu > mu*: z = -p +- i r, r = sqrt(mu^2 k^2 - d^2); c = 0: lambda = +-a +- i b with
      b = sqrt((|z| + p)/2), a = sqrt((|z| - p)/2), |z| = sqrt(p^2 + r^2); mu = 0.3:
      r = 0.203961 W^2, |z| = sqrt(1.53) W^2, b = 1.108362 W, a = 0.092010 W: both modes at
      1108.36 Hz, Re = +-578.1 1/s (one unstable, one stable: flutter).
    """
    p, d = 0.5 * (K1 + K2), 0.5 * (K2 - K1)
    root = np.sqrt(complex(d**2 - (mu * KC) ** 2))
    lam = []
    for z in (-p + root, -p - root):
        s = np.sqrt(c**2 / 4 + z)
        lam += [-c / 2 + s, -c / 2 - s]
    return np.array(lam)


def _share_x1(lam, mu):
    """Share of coordinate 1 in the eigenvector: row 1 of (lambda^2 + c lambda + k1) x1 + mu k x2 = 0
    gives x2/x1 = -(z + k1)/(mu k), share = 1/(1 + |x2/x1|^2)."""
    return 1.0 / (1.0 + abs((lam + K1) / (mu * KC)) ** 2)


@pytest.mark.validation
def test_two_dof_below_lock_in_is_neutral_with_two_frequencies():
    """mu = 0.1 < mu* = 0.22, c = 0: two neutral modes at 1011.95 and 1189.94 Hz (docstring
    of _closed_form); their real parts are round-off and count as stable. Each mode is
    94.5 % its own coordinate and 5.5 % the other (x2/x1 = (omega^2 - k1)/(mu k) = 0.2404)."""
    modes = cea(_two_dof(0.1), labels=["x1", "x2"])
    assert len(modes) == 2
    exact = sorted((z for z in _closed_form(0.1) if z.imag > 0), key=lambda z: z.imag)
    assert [m.frequency_hz for m in modes] == pytest.approx([1011.95, 1189.94], abs=0.01)
    for md, z in zip(modes, exact):
        assert md.eigenvalue == pytest.approx(z, rel=1e-12)
        assert md.stable and abs(md.real_part_per_s) < 1e-9 * abs(z) and abs(md.damping_ratio) < 1e-9
    s1 = _share_x1(-((2 * np.pi * modes[0].frequency_hz) ** 2), 0.1)
    assert s1 == pytest.approx(1 / (1 + 0.24041**2), rel=1e-4)
    assert [(c.name, c.share) for c in modes[0].components] == [
        ("x1", pytest.approx(s1, rel=1e-9)),
        ("x2", pytest.approx(1 - s1, rel=1e-9)),
    ]
    assert [c.name for c in modes[1].components] == ["x2", "x1"]
    assert modes[1].components[0].share == pytest.approx(s1, rel=1e-9)  # symmetric pair
    assert modes[0].components[1].share > 0.05  # 5.5 % is above the 5 % cut ...
    assert len(cea(_two_dof(0.1), min_share=0.06)[0].components) == 1  # ... and drops out at 6 %


@pytest.mark.validation
def test_two_dof_lock_in_point_frequencies_merge():
    """At mu* = d/k = 0.22 the two frequencies merge at sqrt(p) = sqrt(1.22) kHz = 1104.54 Hz
    (double, defective eigenvalue). Round-off splits a defective double root by ~sqrt(eps)
    |lambda| ~ 1e-8 |lambda|, so the merge is checked to 1e-6 and the stability flag not at all."""
    modes = cea(_two_dof(0.22))
    assert len(modes) == 2
    f = np.sqrt(1.22) * 1000.0
    for md in modes:
        assert md.frequency_hz == pytest.approx(f, rel=1e-6)
        assert abs(md.real_part_per_s) < 1e-6 * abs(md.eigenvalue)


@pytest.mark.validation
@pytest.mark.parametrize("c", [0.0, 100.0])
def test_two_dof_above_lock_in_flutter(c):
    """mu = 0.3 > mu*: c = 0 gives both modes at 1108.36 Hz with Re = +-578.1 1/s
    (_closed_form docstring); with c = 100 1/s, lambda = -c/2 +- sqrt(c^2/4 + z) from the same
    z (closed form evaluated in _closed_form). One mode unstable, damping ratio -Re/|lambda|,
    and the eigenvector shares from x2/x1 = -(z + k1)/(mu k)."""
    mu = 0.3
    modes = cea(_two_dof(mu, c), labels=["x1", "x2"])
    exact = sorted((z for z in _closed_form(mu, c) if z.imag > 0), key=lambda z: z.real)
    got = sorted(modes, key=lambda m: m.real_part_per_s)
    assert len(modes) == 2
    for md, z in zip(got, exact):
        assert md.eigenvalue == pytest.approx(z, rel=1e-12)
        assert md.frequency_hz == pytest.approx(z.imag / (2 * np.pi), rel=1e-12)
        assert md.damping_ratio == pytest.approx(-z.real / abs(z), rel=1e-9)
        zz = z**2 + c * z
        share = _share_x1(zz, mu)
        by_name = {comp.name: comp.share for comp in md.components}
        assert by_name["x1"] == pytest.approx(share, rel=1e-9)
    assert [m.stable for m in got] == [True, False]
    if c == 0.0:
        assert got[1].frequency_hz == pytest.approx(1108.36, abs=0.01) == got[0].frequency_hz
        assert got[1].real_part_per_s == pytest.approx(2 * np.pi * 1000 * 0.092010, rel=1e-4)  # 578.1 1/s
        assert got[0].real_part_per_s == pytest.approx(-got[1].real_part_per_s, rel=1e-9)
    else:
        assert got[1].real_part_per_s == pytest.approx(578.12 - 50.0, rel=1e-4)


@pytest.mark.validation
def test_real_eigenvalues_appear_once_and_stability_rule():
    """M = I, C = diag(c, 0), K = diag(0, w^2): DOF 1 is a damped rigid body, lambda (lambda + c) = 0
    -> lambda = 0 and -c (real, one entry each, frequency 0, zeta 0 by convention and 1);
    DOF 2 gives +-i w once. K = diag(-w^2, w^2), C = 0: divergence lambda = +-w (real; the
    positive one unstable, zeta = -1)."""
    c, w = 30.0, 2 * np.pi * 50.0
    modes = cea((np.eye(2), np.diag([c, 0.0]), np.diag([0.0, w**2])), labels=["rigid", "spring"])
    assert len(modes) == 3
    assert [m.eigenvalue for m in modes[:2]] == [pytest.approx(-c, abs=1e-12), pytest.approx(0.0, abs=1e-12)]
    for md in modes[:2]:
        assert md.frequency_hz == 0.0 and md.stable and md.components[0].name == "rigid"
        assert md.damping_ratio == pytest.approx(1.0 if md.real_part_per_s < -1 else 0.0, abs=1e-9)
    assert modes[2].frequency_hz == pytest.approx(50.0, rel=1e-12) and modes[2].stable
    div = cea((np.eye(2), np.zeros((2, 2)), np.diag([-(w**2), w**2])))
    real = sorted((m for m in div if m.frequency_hz == 0.0), key=lambda m: m.real_part_per_s)
    assert [m.real_part_per_s for m in real] == [pytest.approx(-w, rel=1e-12), pytest.approx(w, rel=1e-12)]
    assert [m.stable for m in real] == [True, False] and real[1].damping_ratio == pytest.approx(-1.0)
    # neutral tolerance: Re = 1e-10 |lambda| counts as stable, 1e-8 |lambda| as unstable
    for eps, stable in ((1e-10, True), (1e-8, False)):
        lam = w * (eps + 1j)
        A = np.array([[lam.real, -lam.imag], [lam.imag, lam.real]])  # eigenvalues lam, conj(lam)
        ss = StateSpace(A, np.zeros((2, 0)), np.zeros((0, 2)), np.zeros((0, 0)), ("a", "b"), (), ())
        (md,) = cea(ss)
        assert md.stable is stable and md.eigenvalue == pytest.approx(lam, rel=1e-12)


@pytest.mark.validation
def test_report_is_json_and_inputs_are_checked():
    """cea_report of the closed-form 2-DOF case (one unstable mode at mu = 0.3,
    _closed_form) is plain JSON; bad inputs are refused by name (documented interface)."""
    rep = cea_report(_two_dof(0.3), labels=["x1", "x2"])
    text = json.dumps(rep, allow_nan=False)
    back = json.loads(text)
    assert back["unstable_count"] == 1 and back["n_modes"] == 2 and back["n_states"] == 4
    assert back["least_stable"]["real_part_per_s"] > 0 and back["modes"][0]["components"][0]["name"] in ("x1", "x2")
    with pytest.raises(ParameterError, match="mu"):
        cea(_two_dof(0.3), mu=0.2)  # mu only for a PinOnDisc
    with pytest.raises(ParameterError, match="cea.model"):
        cea("model.mat")
    with pytest.raises(ParameterError, match="cea.labels"):
        cea(_two_dof(0.3), labels=["x1"])


# (b) default scenario -----------------------------------------------------------------------
@pytest.fixture(scope="module")
def default(fig55_system):
    s = fig55_system
    mu = float(s.contact.friction.mu(np.array(1.0)))
    return s, mu, cea(s), cea(s, rotation=False)


@pytest.mark.validation
def test_default_matches_eq_4_18_node_by_node(default):
    """cea(system) analyses the linear model with the disc rotating at the drive speed
    (4 rev/min). Its eigenvalue set equals scipy.linalg.eig of eq. (4.18) summed node by
    node from eqs. (4.20)-(4.21) (tests/_eq418.py) with the disc's structural matrices at that
    speed, to 1e-9 relative; cea(rotation=False) equals the same at speed 0 (eq. 4.18
    exactly). One entry per conjugate pair: 44 modes for 88 states."""
    s, mu, modes, modes0 = default
    assert len(modes) == len(modes0) == s.n == 44
    rot = linalg.eigvals(_first_order(*eq_4_18(s, mu, speed=s.drive.speed(0.0))))
    rest = linalg.eigvals(_first_order(*eq_4_18(s, mu)))
    assert _max_rel_mismatch(_full_set(modes), rot) < 1e-9
    assert _max_rel_mismatch(_full_set(modes0), rest) < 1e-9
    assert [m.frequency_hz for m in modes] == sorted(m.frequency_hz for m in modes)


@pytest.mark.regression
def test_default_unstable_mode_and_its_components(default):
    """The squealing mode: 2645.38 Hz, Re = +70.41 1/s, mu(V = 1) = 0.1501322 (regression
    values fig5_5.cea.*, fig5_5.friction_coefficient_at_v1), the pin's 2nd y bending mode
    locked in with the (3,0) cosine disc mode (as in thesis Sec. 5.4.2). Eq. (4.18) exactly
    (rotation=False): it is the only unstable mode; with rotation the (3,0)s partner is
    weakly unstable too (next test)."""
    s, mu, modes, modes0 = default
    assert mu == ref.approx("fig5_5.friction_coefficient_at_v1")
    for ms in (modes, modes0):
        big = [m for m in ms if m.real_part_per_s > 1.0]
        assert len(big) == 1
        md = big[0]
        assert not md.stable
        # the rotation (4 rev/min) moves the mode by 2.7e-7 in frequency and 3.4e-5 in Re
        assert md.frequency_hz == pytest.approx(ref.value("fig5_5.cea.frequency_hz"), rel=1e-6)
        assert md.real_part_per_s == pytest.approx(ref.value("fig5_5.cea.growth_rate_per_s"), rel=1e-4)
        names = [(c.body, c.name) for c in md.components]
        assert set(names[:2]) == {("disc", "(3,0)c"), ("pin", "bending_y 2")}
        assert all(c.share > 0.4 for c in md.components[:2])
        disc = next(c for c in md.components if c.body == "disc")
        assert (disc.n, disc.m, disc.kind) == (3, 0, "c")
    assert [m.frequency_hz for m in modes0 if not m.stable] == [ref.approx("fig5_5.cea.frequency_hz")]
    assert [m.real_part_per_s for m in modes0 if not m.stable] == [ref.approx("fig5_5.cea.growth_rate_per_s")]


@pytest.mark.regression
def test_rotation_makes_the_sine_partner_weakly_unstable(default):
    """With the disc turning at the drive speed (4 rev/min = 0.419 rad/s), the gyroscopic term
    2 Omega G couples (3,0)s to the unstable (3,0)c: the (3,0)s mode at 2610.2 Hz gets
    Re = +7.8e-4 1/s (Re/|lambda| = 4.7e-8, above the 1e-9 neutral tolerance; regression
    values fig5_5.cea_rotating.sine_partner.*). It is not round-off: it scales with
    Omega^2 (eq. 4.18 at half the speed gives 1/4, the leading order of a gyroscopic
    perturbation) and is zero at speed 0. So the rotating model has two unstable modes,
    eq. (4.18) one."""
    s, mu, modes, modes0 = default
    weak = [m for m in modes if not m.stable and m.real_part_per_s < 1.0]
    assert len(weak) == 1
    md = weak[0]
    assert md.frequency_hz == ref.approx("fig5_5.cea_rotating.sine_partner.frequency_hz")
    assert (md.components[0].name, md.components[0].body) == ("(3,0)s", "disc") and md.components[0].share > 0.99
    assert md.real_part_per_s == ref.approx("fig5_5.cea_rotating.sine_partner.real_part_per_s")
    om = s.drive.speed(0.0)
    half = cea(eq_4_18(s, mu, speed=om / 2), labels=[f"c{k}" for k in range(s.n)])
    h = min(half, key=lambda m: abs(m.frequency_hz - md.frequency_hz))
    assert md.real_part_per_s / h.real_part_per_s == pytest.approx(4.0, rel=2e-2)
    z = min(modes0, key=lambda m: abs(m.frequency_hz - md.frequency_hz))
    assert z.stable and abs(z.real_part_per_s) < 1e-9 * abs(z.eigenvalue)


@pytest.mark.validation
def test_state_space_input_naming_and_friction_options(default):
    """Input handling, not the eigenvalues (those are checked against eq. 4.18 node by node
    above): a StateSpace is analysed as it is (cea(system) goes through the same
    linear_model, so the modes are identical, not independently confirmed); pin coordinates
    are then named by their state ('pin.q5' -> '5') unless labels are stored or given. With
    mu = 0 nothing is unstable (no friction, no circulatory term in eq. 4.18); the friction
    slope changes the model and cannot go with rotation=False."""
    s, mu, modes, _ = default
    ss_modes = cea(linear_model(s))
    assert [m.eigenvalue for m in ss_modes] == [m.eigenvalue for m in modes]
    top = max(ss_modes, key=lambda m: m.real_part_per_s)
    assert {(c.body, c.name) for c in top.components[:2]} == {("disc", "(3,0)c"), ("pin", "5")}
    assert s.pin.labels[4] == "bending_y 2"
    slope = cea(s, with_friction_slope=True)
    assert max(m.real_part_per_s for m in slope) != pytest.approx(top.real_part_per_s, rel=1e-6)
    assert all(m.stable for m in cea(s, mu=0.0))  # no friction, no instability
    with pytest.raises(ParameterError, match="with_friction_slope"):
        cea(s, with_friction_slope=True, rotation=False)
    with pytest.raises(ParameterError, match="mu"):
        cea(s, mu=-0.1)


# (c) command line ----------------------------------------------------------------------------
@pytest.fixture
def fast_build(monkeypatch, fig55_system):
    """The CLI builds the system from the file; reuse the session's build of the same file
    (the build itself is tested elsewhere) to keep the run short."""
    from brakesqueal.scenario import Scenario

    monkeypatch.setattr(Scenario, "build_system", lambda self: fig55_system)


@pytest.mark.regression
def test_cli_cea_table_and_json(fast_build, capsys):
    """`brakesqueal cea` prints and writes the regression values of the default scenario
    (fig5_5.*: mu(V=1), the 2645.5 Hz / +70.74 1/s mode without rotation; 2 unstable with
    rotation, 1 without). The table row is checked on the --no-rotation run, the one the
    stored value comes from (the rotation terms move Re by -2.4e-3 1/s, enough to change the
    second decimal)."""
    f, g = ref.value("fig5_5.cea.frequency_hz"), ref.value("fig5_5.cea.growth_rate_per_s")
    assert main(["cea", str(DEFAULT)]) == 0
    out = capsys.readouterr().out
    mu = ref.value("fig5_5.friction_coefficient_at_v1")
    assert f"mu = {mu:.7f} (mu(V=1) of the friction law)" in out and "44 modes, 2 unstable" in out
    assert main(["cea", str(DEFAULT), "--no-rotation"]) == 0
    out = capsys.readouterr().out
    assert "44 modes, 1 unstable" in out
    line = next(ln for ln in out.splitlines() if ln.strip().startswith(f"{f:.1f}"))
    assert f"{g:+.2f}" in line and "NO" in line and "disc (3,0)c" in line and "pin bending_y 2" in line
    assert main(["cea", str(DEFAULT), "--json", "--no-rotation"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["scenario"] == "fig5_5_tuned" and rep["unstable_count"] == 1 and rep["speed_rad_per_s"] == 0.0
    assert rep["least_stable"]["frequency_hz"] == ref.approx("fig5_5.cea.frequency_hz")
    assert main(["cea", str(DEFAULT), "--json", "--mu", "0.3"]) == 0
    assert json.loads(capsys.readouterr().out)["friction_coefficient"] == 0.3


@pytest.mark.validation
@pytest.mark.parametrize(
    "argv,key",
    [
        (["--mu", "nan"], "--mu = 'nan'"),
        (["--mu", "abc"], "--mu = 'abc'"),
        (["--mu", "-0.2"], "--mu = '-0.2'"),
        (["--friction-slope", "--no-rotation"], "--friction-slope"),
    ],
)
def test_cli_cea_bad_input(capsys, argv, key):
    """Documented interface: a bad --mu or option clash gives exit 2 and one line naming the
    option."""
    assert main(["cea", str(DEFAULT), *argv]) == 2
    err = capsys.readouterr().err
    assert key in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
