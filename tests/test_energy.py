"""Energy flow of the complex modes (brakesqueal.analysis.energy, thesis Sec. 4.4.2):
energy balance identity, direct quadrature of the work, the model against eq. (4.18) built
node by node (tests/_eq418.py), the default scenario's unstable mode, and the initially-damped
case of Sec. 4.3.4 (mu where the net work changes sign: thesis 0.1106, this model 0.11034)."""

from dataclasses import replace

import numpy as np
import pytest
from scipy import linalg

from brakesqueal.analysis.energy import (
    FORCES,
    LinearContactModel,
    dominant_components,
    mode_energy,
    modes_energy,
    select_mode,
    with_changes,
)
from brakesqueal.analysis.energy_tracking import growth_sign_change, track_mode, work_sign_change

import _reference as ref
from _eq418 import eq_4_18, first_order


def _two_dof(mu_skew=1e5):
    """2-DOF friction model: one disc mode (normal and in-plane shape) and one pin mode
    (x and y components), 2 contact nodes, 10 deg inclination, contact springs and dampers
    in both directions, modal damping with a gyroscopic part and a skew (circulatory)
    structural stiffness, so that every term of the energy balance is exercised. At
    mu = 0.6 it has one unstable and one stable mode (eigenvalues checked in the test)."""
    w1, w2 = 2 * np.pi * 1000.0, 2 * np.pi * 1100.0
    a = np.deg2rad(10.0)
    px, py = np.array([0.6, 0.5]), np.array([0.8, 0.9])
    dn, dt = np.array([1.0, 0.9]), np.array([0.4, 0.35])
    Wn = np.column_stack([dn, px * np.cos(a) - py * np.sin(a)])
    Vt = np.column_stack([dt, -(px * np.sin(a) + py * np.cos(a))])
    C = np.diag([2 * 0.002 * w1, 2 * 0.003 * w2]) + np.array([[0.0, 50.0], [-50.0, 0.0]])
    K = np.diag([w1**2, w2**2]) + mu_skew * np.array([[0.0, 1.0], [-1.0, 0.0]])
    return LinearContactModel(
        np.eye(2),
        C,
        K,
        Wn,
        Vt,
        np.full(2, 1e7),
        np.array([20.0, 15.0]),
        np.full(2, 1e6),
        np.full(2, 5.0),
        nd=1,
        labels=("disc", "pin"),
    )


def _check_balance(energies):
    """W_net = 2 Re(lambda) T E_bar (module docstring): 1e-8 relative where the mode is
    coupled to the contact, and within 1e-12 J per J of mean energy for every mode (the
    disc modes with a nodal line on the contact have Re(lambda) ~ 1e-12 from rounding)."""
    n_rel = 0
    for e in energies:
        bal = e.energy_balance
        assert e.mean_energy == pytest.approx(1.0, rel=1e-12)
        assert abs(e.net_work - bal) <= 1e-12 * e.mean_energy, e.frequency_hz
        if abs(bal) > 1e-6:
            assert e.net_work == pytest.approx(bal, rel=1e-8), e.frequency_hz
            assert np.sign(e.net_work) == np.sign(e.growth_rate)
            n_rel += 1
    return n_rel


@pytest.mark.validation
def test_balance_identity_two_dof():
    """2-DOF model: net work = 2 Re(lambda) T E_bar to 1e-8 for both modes at several mu,
    and the sign follows Re(lambda) on both sides (one unstable, one stable at mu = 0.6)."""
    m = _two_dof()
    lam, _ = m.modes(0.6)
    assert lam.size == 2 and lam.real.max() > 1.0 and lam.real.min() < -1.0
    for mu in (0.0, 0.3, 0.6, 0.9):
        assert _check_balance(modes_energy(m, mu)) == 2


@pytest.mark.validation
def test_work_equals_quadrature_of_the_time_signals():
    """The closed form W = (T/2) Re(F conj(lambda x)) per force, and their sum, against a
    direct quadrature of int_0^T e^(-2 sigma t) F(t) x'(t) dt with F(t), x(t) rebuilt from
    q(t) = Re(phi e^(lambda t)): per force from the node formulas, in total from the
    generalised non-conservative force -(C q' + (K - K_c) q) of the coupled matrices (an
    independent route through eq. 4.18). Harmonic work and phases: Fig. 4.16 definitions."""
    m = _two_dof()
    mu = 0.6
    M, C, K = m.matrices(mu)
    Knc = K - m.conservative_stiffness()
    for e in modes_energy(m, mu):
        lam, phi, T = e.eigenvalue, e.phi, e.period
        t = np.linspace(0.0, T, 64, endpoint=False)  # periodic trapezoid rule: exact here
        z = np.exp(lam * t)
        weight = np.exp(-2 * lam.real * t)
        q = np.real(np.outer(z, phi))
        qd = np.real(np.outer(lam * z, phi))
        total = np.mean(weight * np.einsum("ti,ti->t", qd, -(qd @ C.T + q @ Knc.T))) * T
        assert e.net_work == pytest.approx(total, rel=1e-10)
        for name in FORCES:
            f = e.forces[name]
            Ft = np.real(np.outer(z, f.force))
            xdt = np.real(np.outer(lam * z, f.displacement))
            w = np.mean(weight[:, None] * Ft * xdt, axis=0) * T
            np.testing.assert_allclose(f.work, w, rtol=1e-10, atol=1e-14)
            dphase = np.angle(f.force) - np.angle(f.displacement)
            np.testing.assert_allclose(np.exp(1j * np.deg2rad(f.phase_deg)), np.exp(1j * dphase), atol=1e-12)
            assert np.all((f.phase_deg > -180) & (f.phase_deg <= 180))
            np.testing.assert_allclose(
                f.harmonic_work,
                np.pi * np.abs(f.force) * np.abs(f.displacement) * np.sin(np.deg2rad(f.phase_deg)),
                rtol=1e-10,
                atol=1e-14,
            )


@pytest.mark.validation
def test_model_is_eq_4_18_node_by_node(fig55_system):
    """LinearContactModel.from_system(s).matrices(mu) equals eq. (4.18) summed node by node
    from eqs. (4.20)-(4.21) (tests/_eq418.py, independent of the package's assembly), and its
    modes are scipy.linalg.eig of that first-order form (one per conjugate pair)."""
    s = fig55_system
    m = LinearContactModel.from_system(s)
    for a, b in zip(m.matrices(0.15), eq_4_18(s, 0.15)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * np.abs(b).max())
    lam, _ = m.modes(0.15)
    want = linalg.eigvals(first_order(*eq_4_18(s, 0.15)))
    want = want[want.imag > 0]

    def by_freq(z):  # real parts near 0 are round-off: order by frequency
        return z[np.argsort(z.imag)]

    np.testing.assert_allclose(by_freq(lam), by_freq(want), rtol=1e-9)


@pytest.mark.validation
def test_balance_identity_default_scenario(fig55_system):
    """Every oscillating mode of the default scenario's linear model at mu(V = 1) meets the
    identity W_net = 2 Re(lambda) T E_bar (module docstring of brakesqueal.analysis.energy)."""
    mu = float(fig55_system.contact.friction.mu(np.array(1.0)))
    energies = modes_energy(fig55_system, mu)
    assert len(energies) > 30
    assert _check_balance(energies) > 20


@pytest.mark.validation
def test_work_matches_the_system_power(fig55_scenario):
    """Sign conventions against PinOnDisc.power: for a tiny-amplitude real motion of the
    unstable mode, the cycle integral of e^(-2 sigma t) times its friction power equals the
    two friction works, and minus its dissipated power equals the dampers' and structural
    works (power() takes mu from the friction law at V = 1 + s'/v0, hence the 1e-6). The
    motion is about q = 0, so the bilateral contact of the linear model is used."""
    from dataclasses import replace

    s = replace(fig55_scenario, contact=replace(fig55_scenario.contact, unilateral=False)).build_system()
    mu = float(s.contact.friction.mu(np.array(1.0)))
    e = mode_energy(s, mu, *select_mode(s, mu, frequency_hz=2645.0))
    lam, T = e.eigenvalue, e.period
    eps = 1e-12
    t = np.linspace(0.0, T, 64, endpoint=False)
    pf, pd = [], []
    for tk in t:
        x = eps * e.phi * np.exp(lam * tk)
        a, b = s.power(0.0, np.real(x), np.real(lam * x))
        w = np.exp(-2 * lam.real * tk) / eps**2
        pf.append(a * w)
        pd.append(b * w)
    tot = e.totals
    assert np.mean(pf) * T == pytest.approx(tot["friction_pin"] + tot["friction_disc"], rel=1e-6)
    assert -np.mean(pd) * T == pytest.approx(
        tot["normal_damper"] + tot["tangential_damper"] + tot["structural_damping"] + tot["structural_circulatory"],
        rel=1e-6,
    )


@pytest.mark.validation
def test_default_scenario_unstable_and_stable_modes(fig55_system):
    """Default scenario at mu(V = 1): the unstable 2645 Hz mode (the one unstable eigenvalue
    of eq. 4.18 built node by node, tests/_eq418.py) has positive net work, and the friction force on the pin leads
    its displacement at every contact node (Fig. 4.16 a) and feeds energy; its 2632 Hz
    partner and the 2080 Hz mode are stable with negative net work. Without disc in-plane
    motion the friction on the disc does no work (its phase is undefined)."""
    s = fig55_system
    mu = float(s.contact.friction.mu(np.array(1.0)))
    e = mode_energy(s, mu, *select_mode(s, mu, frequency_hz=2645.0))
    lam = linalg.eigvals(first_order(*eq_4_18(s, mu)))
    top = lam[np.argmax(lam.real)]
    assert e.eigenvalue == pytest.approx(complex(top.real, abs(top.imag)), rel=1e-9)
    assert e.growth_rate > 0 and e.net_work > 0
    fp = e.forces["friction_pin"]
    assert np.all((fp.phase_deg > 0) & (fp.phase_deg < 180)) and fp.total > 0
    assert np.all(fp.work > 0)
    assert e.totals["normal_damper"] < 0 and e.totals["structural_damping"] < 0
    assert e.totals["friction_disc"] == 0.0 and np.all(np.isnan(e.forces["friction_disc"].phase_deg))
    nd = e.forces["normal_damper"]
    assert np.all((nd.phase_deg < 0) & (nd.phase_deg > -180))  # a damper always lags
    for f0 in (2632.0, 2080.0):
        st = mode_energy(s, mu, *select_mode(s, mu, frequency_hz=f0))
        assert st.growth_rate < 0 and st.net_work < 0, f0


THESIS_MU = 0.1106  # Sec. 4.4.2.2 / Fig. 4.21 (b): the net work of mode 14 changes sign here
THESIS_TOL = 3e-4  # the measured gap to this model (2.6e-4, test docstring) plus the thesis' rounding


def damped_case_track(system):
    """Sec. 4.3.4 case from the default system: c_n = 10 kNs/m^2, c_t = 0, k_n = 2.4 GN/m^2,
    k_t = 0.04 GN/m^2, alpha = 4 deg, no disc or pin damping (contact damping only, as in
    the thesis), disc in-plane motion on (the thesis' FE disc had it). Built by
    with_changes on the default system (equal to rebuilding the scenario with
    dataclasses.replace, identical matrices, checked when this test was written; saves the
    pin clamp calibration). Returns the model and the track, over mu in [0, 0.5] (26
    points), of the mode dominated by the pin's second y bending (the thesis' mode 14)."""
    contact = replace(
        system.contact,
        normal_damping_per_length=10e3,
        tangential_damping_per_length=0.0,
        normal_stiffness_per_length=2.4e9,
        tangential_stiffness_per_length=0.04e9,
        inclination_deg=4.0,
    )
    damped = with_changes(system, contact=contact, pin_damping=0.0, disc_damping=0.0, disc_tangential_coupling=True)
    m = LinearContactModel.from_system(damped)
    lam0, vec0 = m.modes(0.0)
    j = int(
        np.argmax(
            [dict(dominant_components(m, vec0[:, i], count=m.n)).get("pin bending_y 2", 0.0) for i in range(lam0.size)]
        )
    )
    return m, track_mode(m, np.linspace(0.0, 0.5, 26), reference=vec0[:, j])


@pytest.fixture(scope="module")
def damped_case(fig55_system):
    return damped_case_track(fig55_system)


@pytest.mark.validation
def test_damped_case_work_sign_change(damped_case):
    """The thesis' mode 14 (Sec. 4.3.4) starts damped and becomes unstable without lock-in.
    The net work computed from the forces changes sign exactly once in (0, 0.5), from - to
    +, at the mu where its Re(lambda) crosses zero (to 1e-6; identity of the module
    docstring of brakesqueal.analysis.energy); there the mode is the pin's second y bending
    with the (3,0)c disc mode."""
    m, track = damped_case
    assert track.mac.min() > 0.9
    assert track.growth_rate[0] < 0 < track.growth_rate[-1]
    np.testing.assert_allclose(track.net_work, [e.energy_balance for e in track.energies], rtol=1e-8, atol=1e-12)
    work = work_sign_change(track)
    growth = growth_sign_change(track)
    assert len(work) == 1 and len(growth) == 1
    w, g = work[0], growth[0]
    assert w.direction == 1 and 0.0 < w.mu < 0.5
    assert w.mu == pytest.approx(g.mu, abs=1e-6)
    e = mode_energy(m, w.mu, w.eigenvalue, w.phi)
    assert abs(e.growth_rate) < 1e-6 * abs(e.eigenvalue)
    top = dict(dominant_components(m, w.phi, count=2))
    assert set(top) == {"pin bending_y 2", "disc (3,0)c"}


@pytest.mark.validation
def test_damped_case_sign_change_at_the_thesis_mu(damped_case):
    """Thesis Sec. 4.4.2.2 / Fig. 4.21 (b): the net work of mode 14 changes sign at
    mu = 0.1106. This model: 0.110340 (tests/reference/regression.json), 2.6e-4 (0.24 %)
    below. Why it differs (measured by shifting one modal frequency of this model at a time
    and recomputing the zero): the value is set almost only by the pin's second y bending,
    +-1 % in its frequency moves it by +1.0e-4 / -1.0e-4 (0.110435 / 0.110230); +-1 % in the
    (3,0)c disc mode moves it by 2e-8, in the pin's first y bending by 2e-6. This pin is a
    Timoshenko beam with its clamp calibrated to the measured 2645 Hz (Sec. 7.2); the
    thesis' Ch. 4 FE pin is a solid model whose frequencies are not tabulated (the solid pin
    of brakesqueal.fe gives 2629 Hz). The gap is what a 2.6 % difference in that one mode
    gives, so the agreement is checked at THESIS_TOL = 3e-4 (gap plus the thesis' 4-digit
    rounding); the model's own value is pinned by the regression test below. Without the
    disc in-plane motion (scenarios/fig4_14_damping.toml) the model gives 0.110382."""
    _, track = damped_case
    (w,) = work_sign_change(track)
    assert w.mu == pytest.approx(THESIS_MU, abs=THESIS_TOL)


@pytest.mark.regression
def test_damped_case_sign_change_regression(damped_case):
    """The model's sign-change mu of the Sec. 4.3.4 case, 0.1103395 (regression.json
    energy.sec4_3_4.work_sign_change_mu; the zero is refined to 1e-12, 26 and 101 grid
    points give the same value)."""
    _, track = damped_case
    (w,) = work_sign_change(track)
    assert w.mu == ref.approx("energy.sec4_3_4.work_sign_change_mu")


@pytest.mark.validation
def test_track_over_kn_two_dof():
    """k_n sweep at fixed mu (Fig. 4.17-4.18 layout): at every point the eigenvalue is that of
    the model rebuilt with the nodal k_n scaled (second computation, direct eig), the energy
    balance identity holds, and the net-work and Re(lambda) sign changes (one onset, one
    offset: lock-in and lock-out of this model) coincide and have Re(lambda) = 0 there."""
    from brakesqueal.analysis.energy_tracking import track_mode_kn

    m = _two_dof()
    kns = np.linspace(0.0, 2e7, 41)
    tr = track_mode_kn(m, kns, 0.6, 1e7, 1100.0)
    assert tr.parameter == "normal_stiffness_per_length" and np.array_equal(tr.x, kns)
    for kn, lam in zip(kns[::8], tr.eigenvalue[::8]):
        direct, _ = replace(m, kn=m.kn * kn / 1e7).modes(0.6)
        assert np.min(np.abs(direct - lam)) <= 1e-9 * abs(lam)
    assert _check_balance(tr.energies) > 10
    grow, work = growth_sign_change(tr), work_sign_change(tr)
    assert [c.direction for c in grow] == [1, -1] == [c.direction for c in work]
    for g, w in zip(grow, work):
        assert g.mu == pytest.approx(w.mu, rel=1e-9)
        assert abs(g.eigenvalue.real) < 1e-9 * abs(g.eigenvalue)
