"""Stability maps and mode tracking of the linear model (thesis Sec. 4.3.2-4.3.4).

Expected numbers come from closed forms of 2-DOF mode-coupling models (derived in the
docstrings), from the naive per-point loop (PinOnDisc.linear_matrices + scipy.linalg.eig),
from the regression values of the default scenario (tests/reference/regression.json: linear
model 2645.38 Hz, +70.41 1/s) and, for the damped instability without lock-in, from the
thesis (Sec. 4.4.2.2, Fig. 4.21: mode 14 unstable for mu > 0.1106). The speed of the map
against the naive loop is measured by benchmarks/bench_stability_map.py, not here.
"""

from dataclasses import replace

import numpy as np
import pytest
from scipy import linalg

from brakesqueal.analysis import tracking
from brakesqueal.analysis.maps import (
    AffineContactModel,
    reference_map,
    same_unstable_sets,
    stability_map,
    sweep,
    unstable_set,
)
from brakesqueal.assembly.pin_on_disc import PinOnDisc
from brakesqueal.errors import ParameterError

from _reference import value as regression_value
from test_energy import THESIS_MU, THESIS_TOL

BAND = (2500.0, 3500.0)
PARAMS0 = {
    "friction_coefficient": 0.0,
    "normal_stiffness_per_length": 1.0,
    "tangential_stiffness_per_length": 0.0,
    "normal_damping_per_length": 0.0,
    "tangential_damping_per_length": 0.0,
    "inclination_deg": 0.0,
}


def two_dof_contact_model(a1, a2, b=1.0, c=(0.0, 0.0), **params):
    """M = I, C0 = diag(c), K0 = diag(a1, a2) and two contact nodes (length shares 1):
    node 1 normal w = q2, tangential v = q1; node 2 normal w = b q1, tangential v = -q2.
    Then Gw = Wn^T Wn = diag(b^2, 1), Gv = Vt^T Wn = [[0, 1], [-b, 0]] and eq. (4.18) gives
        K = [[a1 + k_n b^2, mu k_n], [-mu k_n b, a2 + k_n]]  (+ k_t I).
    With b = 1 this is K = [[k1, mu k], [-mu k, k2]], k1 = a1 + k_n, k2 = a2 + k_n, k = k_n."""
    p = dict(PARAMS0)
    p.update(params)
    return AffineContactModel(
        np.eye(2), np.diag(c), np.diag([a1, a2]), [[0.0, 1.0], [b, 0.0]], [[1.0, 0.0], [0.0, -1.0]], [1.0, 1.0], p
    )


@pytest.mark.validation
def test_two_dof_lock_in_at_closed_form_mu():
    """M = I, C = 0, K = [[k1, mu k], [-mu k, k2]]: lambda = +-i sqrt(kappa) with kappa the
    eigenvalues of K, kappa = (k1 + k2)/2 +- sqrt(((k1 - k2)/2)^2 - mu^2 k^2). They are real
    and distinct (two stable modes, frequencies moving together) for mu < mu*, coincide at
    mu* = |k1 - k2| / (2k) (frequency sqrt((k1 + k2)/2)) and are complex conjugate beyond:
    then one lambda of the pair has Re > 0 (lock-in). Here k1 = 2, k2 = 2.5, k = 1: mu* = 0.25.
    The eigen-solutions come straight from scipy.linalg.eig (tracking tested on its own);
    the grid (step 0.0135) does not contain mu*."""
    k1, k2, k = 2.0, 2.5, 1.0
    mus = np.linspace(0.0, 0.5, 38)
    lams, vecs = [], []
    for mu in mus:
        K = np.array([[k1, mu * k], [-mu * k, k2]])
        lam, vec = linalg.eig(np.block([[np.zeros((2, 2)), np.eye(2)], [-K, np.zeros((2, 2))]]))
        lams.append(lam)
        vecs.append(vec)
    tr = tracking.track_states(mus, np.array(lams), np.array(vecs), parameter="mu")
    mu_star = abs(k1 - k2) / (2 * k)
    step = mus[1] - mus[0]
    assert len(tr.lock_ins) == 1 and not tr.lock_outs
    e = tr.lock_ins[0]
    assert abs(e.value - mu_star) < 0.05 * step  # interpolated, far inside the grid step
    assert e.interval[0] == np.searchsorted(mus, mu_star) - 1
    assert e.frequency_hz == pytest.approx(np.sqrt((k1 + k2) / 2) / (2 * np.pi), rel=1e-3)
    assert len(tr.onsets) == 1 and tr.onsets[0].with_lock_in
    # before mu* both tracks stable with distinct frequencies, after it one unstable
    before, after = mus < mu_star, mus > mu_star
    assert not tr.unstable[before].any()
    assert np.all(tr.unstable[after].sum(1) == 1)
    assert np.all(np.diff(tr.frequencies_hz[before], axis=1) != 0)


@pytest.mark.validation
def test_two_dof_lock_in_and_lock_out_along_kn():
    """K = [[a1 + k_n b^2, mu k_n], [-mu k_n b, a2 + k_n]] (helper docstring): the eigenvalues of
    K are complex (one unstable mode) where the discriminant (D - (1 - b^2) k_n)^2 - 4 mu^2 b k_n^2
    < 0, D = a1 - a2 > 0: between k_in = D / ((1 - b^2) + 2 mu sqrt(b)) (lock-in) and
    k_out = D / ((1 - b^2) - 2 mu sqrt(b)) (lock-out, the pair returns to the imaginary axis).
    a1 = 2, a2 = 1, b = 0.5, mu = 0.3: k_in = 0.85160, k_out = 3.06997. Through the map engine."""
    a1, a2, b, mu = 2.0, 1.0, 0.5, 0.3
    model = two_dof_contact_model(a1, a2, b, friction_coefficient=mu)
    M, C, K = model.matrices({**model.parameters, "normal_stiffness_per_length": 1.7})
    np.testing.assert_allclose(K, [[a1 + 1.7 * b**2, mu * 1.7], [-mu * 1.7 * b, a2 + 1.7]], rtol=1e-15)
    D = a1 - a2
    k_in = D / ((1 - b**2) + 2 * mu * np.sqrt(b))
    k_out = D / ((1 - b**2) - 2 * mu * np.sqrt(b))
    kn = np.linspace(0.1, 4.0, 40)
    step = kn[1] - kn[0]
    tr = sweep(model, "k_n", kn)
    assert len(tr.lock_ins) == 1 and len(tr.lock_outs) == 1
    assert abs(tr.lock_ins[0].value - k_in) < 0.05 * step
    assert abs(tr.lock_outs[0].value - k_out) < 0.05 * step
    assert [e.kind for e in tr.events] == ["lock_in", "onset", "lock_out", "restabilisation"]
    assert tr.onsets[0].with_lock_in and tr.of_kind("restabilisation")[0].coalesced
    # the map's unstable set agrees with the closed-form interval at every grid point
    res = stability_map(model, x=("k_n", kn), y=("mu", [0.0, mu]))
    np.testing.assert_array_equal(res.n_unstable[1] > 0, (kn > k_in) & (kn < k_out))
    assert not res.n_unstable[0].any()  # no friction, no instability
    # the map's row is the same sweep
    assert [e.kind for e in res.row(1).events] == [e.kind for e in tr.events]


@pytest.mark.validation
def test_damped_two_dof_unstable_without_lock_in():
    """K as in the first test (k1 = 1, k2 = 1.5, k = 1: undamped lock-in at mu* = 0.25) with
    C = diag(c1, c2) = diag(0.05, 0.01). det(s^2 I + s C + K) = (s^2 + c1 s + k1)(s^2 + c2 s + k2)
    + mu^2 k^2 = s^4 + a3 s^3 + a2 s^2 + a1 s + a0 with a3 = c1 + c2, a2 = k1 + k2 + c1 c2,
    a1 = c1 k2 + c2 k1, a0 = k1 k2 + mu^2 k^2. Routh-Hurwitz: stable iff (all a > 0, a3 a2 > a1)
    a3 a2 a1 - a1^2 - a3^2 a0 > 0, so the onset is at
        mu_c = sqrt((a3 a2 a1 - a1^2 - a3^2 k1 k2) / (a3^2 k^2)) = 0.18823 < mu*,
    with s = i omega_c, omega_c^2 = a1 / a3: a flutter onset while the two frequencies are still
    12 % apart (damping-induced instability, the thesis' Fig. 4.14 behaviour)."""
    k1, k2, k, c1, c2 = 1.0, 1.5, 1.0, 0.05, 0.01
    model = two_dof_contact_model(k1 - k, k2 - k, 1.0, (c1, c2), normal_stiffness_per_length=k)
    a3, a2, a1 = c1 + c2, k1 + k2 + c1 * c2, c1 * k2 + c2 * k1
    mu_c = np.sqrt((a3 * a2 * a1 - a1**2 - a3**2 * k1 * k2) / (a3**2 * k**2))
    mus = np.linspace(0.0, 0.4, 41)
    tr = sweep(model, "mu", mus)
    assert len(tr.onsets) == 1
    e = tr.onsets[0]
    assert not e.with_lock_in and e in tr.onsets_without_lock_in
    assert abs(e.value - mu_c) < 0.05 * (mus[1] - mus[0])
    assert e.frequency_hz == pytest.approx(np.sqrt(a1 / a3) / (2 * np.pi), rel=1e-3)
    assert not tr.lock_ins  # the damped pair never merges in [0, 0.4]
    p = e.interval[1]
    f = np.sort(tr.frequencies_hz[p])
    assert f[1] / f[0] - 1 > 0.1
    # the same model without damping: lock-in at mu* = 0.25, later than the damped onset
    und = sweep(replace(model, damping=np.zeros((2, 2))), "mu", mus)
    assert und.lock_ins[0].value == pytest.approx(0.25, abs=1e-3) and und.lock_ins[0].value > e.value


def _compare_with_naive(res, ref):
    bad = [
        (i, j)
        for i in range(res.shape[0])
        for j in range(res.shape[1])
        if not same_unstable_sets(res.unstable_modes(i, j), unstable_set(ref.eigenvalues[i, j]))
    ]
    assert not bad, f"unstable sets differ at {bad[:5]}"
    rel = np.abs(res.eigenvalues - ref.eigenvalues) / np.maximum(np.abs(ref.eigenvalues), 1.0)
    assert rel.max() < 1e-9


@pytest.mark.validation
def test_default_map_matches_naive_loop(fig55_system):
    """Fig. 4.9 axes on a 9 x 11 grid: every eigenvalue and every unstable set equals the
    naive loop's; the decoupled disc sine modes are dropped from the eigenproblem."""
    s = fig55_system
    kn, mu = np.linspace(0.0, 10e9, 11), np.linspace(0.0, 0.5, 9)
    res = stability_map(s, x=("k_n", kn), y=("mu", mu), band_hz=BAND)
    ref = reference_map(s, x=("k_n", kn), y=("mu", mu))
    _compare_with_naive(res, ref)
    assert res.info["n_solved"] < res.info["n_dof"]
    assert all("s" in lab.split()[-1] for lab in res.info["dropped"])  # the sine modes
    assert res.n_unstable.sum() > 10 and not res.n_unstable[0].any()  # mu = 0: stable


@pytest.mark.validation
def test_inclination_location_and_damping_maps_match_naive_loop(fig55_system):
    """Inclination (digging and leaning, shapes rebuilt per alpha, Fig. 4.7) with the neutral-axis
    contact (Fig. 4.23) and k_t on; the contact dampings (Fig. 4.14); a system with the disc's
    tangential coupling on and a rotating disc (nothing can be dropped): all equal to the
    naive loop."""
    s = fig55_system
    alpha = np.linspace(-30.0, 30.0, 7)
    kn = np.linspace(0.5e9, 3e9, 4)
    for loc in ("corner", "neutral_axis"):
        fixed = {"mu": 0.15, "k_t": 40e6, "location": loc}
        res = stability_map(s, x=("k_n", kn), y=("alpha", alpha), fixed=fixed, band_hz=BAND)
        _compare_with_naive(res, reference_map(s, x=("k_n", kn), y=("alpha", alpha), fixed=fixed))
    cn, ct = np.linspace(0.0, 40e3, 4), np.linspace(0.0, 20e3, 3)
    fixed = {"mu": 0.3, "k_t": 40e6, "k_n": 2.4e9}
    res = stability_map(s, x=("c_n", cn), y=("c_t", ct), fixed=fixed)
    _compare_with_naive(res, reference_map(s, x=("c_n", cn), y=("c_t", ct), fixed=fixed))
    st = PinOnDisc(s.disc, s.pin, s.contact, s.static_load, s.drive, disc_tangential_coupling=True)
    kn2, mu2 = np.linspace(0.0, 8e9, 4), np.linspace(0.0, 0.4, 3)
    res = stability_map(st, x=("k_n", kn2), y=("mu", mu2), band_hz=BAND)
    assert res.info["dropped"] == []
    _compare_with_naive(res, reference_map(st, x=("k_n", kn2), y=("mu", mu2)))
    # rotating disc (gyroscopic coupling of the sine and cosine modes): nothing dropped either
    res = stability_map(s, x=("k_n", kn2), y=("mu", mu2), speed=50.0)
    assert res.info["dropped"] == []
    _compare_with_naive(res, reference_map(s, x=("k_n", kn2), y=("mu", mu2), speed=50.0))


@pytest.mark.regression
def test_default_point_holds_the_squeal_mode(fig55_system):
    """At mu = 0.1501, k_n = 2.9 GN/m^2 (the default scenario) the only unstable mode in
    2500-3500 Hz is the 2645.4 Hz, +70.4 1/s mode (regression values fig5_5.cea.*; the grid's
    mu = 0.1501 is 3.2e-5 below mu(V = 1) = 0.1501322, which moves the mode by +0.0013 Hz and
    -0.020 1/s, hence the bounds 0.01 Hz and 0.1 1/s) in which the pin's second y bending is locked in
    with the (3,0) cosine disc mode."""
    res = stability_map(fig55_system, x=("k_n", [2.5e9, 2.9e9, 3.3e9]), y=("mu", [0.1, 0.1501, 0.2]), band_hz=BAND)
    iy, ix = res.index(x=2.9e9, y=0.1501)
    un = res.unstable_modes(iy, ix, band=True)
    assert un.size == 1
    f0, g0 = regression_value("fig5_5.cea.frequency_hz"), regression_value("fig5_5.cea.growth_rate_per_s")
    assert un[0].imag / (2 * np.pi) == pytest.approx(f0, abs=0.01)
    assert un[0].real == pytest.approx(g0, abs=0.1)
    assert res.squeal_frequency_hz[iy, ix] == pytest.approx(un[0].imag / (2 * np.pi), rel=1e-12)
    t = int(np.argmin(np.abs(res.tracked[iy, ix] - un[0])))
    pair = {res.track_labels[t]} | {
        res.track_labels[u]
        for u in range(len(res.track_labels))
        if u != t and abs(res.tracked[iy, ix, u].imag - un[0].imag) < 2 * np.pi * 30
    }
    assert pair >= {"disc (3,0)c", "pin bending_y 2"}


@pytest.mark.validation
def test_default_model_lock_in_along_mu(fig55_system):
    """Slice of Fig. 4.10 (k_n = 2.4 GN/m^2) on the default model: one lock-in, of the (3,0)
    cosine disc mode with the pin's second y bending, and no lock-out up to mu = 0.5 (as in
    the thesis); the MAC of every tracking step stays high."""
    tr = sweep(fig55_system, "mu", np.linspace(0.0, 0.5, 101), fixed={"k_n": 2.4e9}, band_hz=BAND)
    assert len(tr.lock_ins) == 1 and not tr.lock_outs
    assert set(tr.lock_ins[0].labels) == {"disc (3,0)c", "pin bending_y 2"}
    assert 0.0 < tr.lock_ins[0].value < 0.15
    assert tr.mac.min() > 0.9


@pytest.mark.validation
def test_initially_damped_pin_mode_unstable_without_lock_in(fig55_system):
    """Thesis Sec. 4.3.4 / 4.4.2.2 (Figs. 4.14, 4.21): undamped structure, c_n = 10 kNs/m^2,
    c_t = 0, k_n = 2.4 GN/m^2, k_t = 40 MN/m^2, alpha = 4 deg: mode 14 (pin 2nd y bending)
    becomes unstable WITHOUT lock-in when mu exceeds 0.1106. This model gives 0.110373 on
    this 81-point grid (linear interpolation of Re(lambda); 0.110382 on 801 points), 2.3e-4
    below: the tolerance THESIS_TOL = 3e-4 and why the model differs are explained in
    tests/test_energy.py (test_damped_case_sign_change_at_the_thesis_mu)."""
    m = AffineContactModel.from_system(fig55_system)
    und = replace(m, damping=np.zeros_like(m.damping))
    fixed = {"c_n": 10e3, "c_t": 0.0, "k_n": 2.4e9, "k_t": 40e6, "alpha": 4.0}
    tr = sweep(und, "mu", np.linspace(0.0, 0.2, 81), fixed=fixed, band_hz=BAND)
    first = tr.onsets[0]
    assert first.labels == ("pin bending_y 2",) and not first.with_lock_in
    assert first.value == pytest.approx(THESIS_MU, abs=THESIS_TOL)
    f = tr.frequencies_hz[first.interval[1]]
    others = np.delete(f, first.tracks[0])
    assert np.min(np.abs(others - first.frequency_hz)) / first.frequency_hz > 0.01


@pytest.fixture
def no_eigensolver(monkeypatch):
    """Make every eigensolver raise: a ParameterError must come before any computation."""

    def boom(*a, **k):
        raise AssertionError("an eigensolver was called before validation finished")

    monkeypatch.setattr(np.linalg, "eigvals", boom)
    monkeypatch.setattr(np.linalg, "eig", boom)
    monkeypatch.setattr(linalg, "eig", boom)


@pytest.mark.validation
@pytest.mark.parametrize(
    "kwargs, name, fragment",
    [
        (dict(x=("stiffness", [0.0, 1.0])), "x[0]", "unknown parameter"),
        (dict(x=("k_n", [2.0, 1.0])), "normal_stiffness_per_length", "strictly increasing"),
        (dict(x=("k_n", [])), "normal_stiffness_per_length", "empty"),
        (dict(x=("k_n", [0.0, np.nan])), "normal_stiffness_per_length", "finite"),
        (dict(x=("k_n", [0.0, np.inf])), "normal_stiffness_per_length", "finite"),
        (dict(y=("mu", [-0.1, 0.2])), "friction_coefficient", ">= 0"),
        (dict(y=("alpha", [0.0, 95.0])), "inclination_deg", "[-89, 89]"),
        (dict(y=("k_n", [0.0, 1.0])), "y", "must differ"),
        (dict(fixed={"k_n": 1.0}), "fixed.k_n", "swept"),
        (dict(fixed={"damping": 1.0}), "fixed", "unknown parameter"),
        (dict(fixed={"c_n": -1.0}), "normal_damping_per_length", ">= 0"),
        (dict(fixed={"location": "edge"}), "location", "corner"),
        (dict(band_hz=(3500.0, 2500.0)), "band_hz", "fmin < fmax"),
        (dict(x=("k_n", None)), "x", "needs values"),
    ],
)
def test_bad_inputs_are_refused_before_computation(fig55_system, no_eigensolver, kwargs, name, fragment):
    """Documented interface: each bad argument is refused with its parameter name before any
    eigensolver runs (the table above)."""
    args = dict(x=("k_n", [0.0, 1e9]), y=("mu", [0.0, 0.2]))
    args.update(kwargs)
    with pytest.raises(ParameterError) as exc:
        stability_map(fig55_system, **args)
    assert exc.value.name == name and fragment in str(exc.value)


@pytest.mark.validation
def test_bad_models_are_refused(no_eigensolver):
    """Documented interface: a singular mass matrix, and inclination or location changes on
    a model without pin shapes, are refused by name."""
    with pytest.raises(ParameterError, match="mass_matrix.*non-singular"):
        AffineContactModel(
            np.diag([1.0, 0.0]), np.zeros((2, 2)), np.eye(2), [[0, 1], [1, 0]], [[1, 0], [0, -1]], [1, 1], PARAMS0
        )
    model = two_dof_contact_model(1.0, 2.0)
    with pytest.raises(ParameterError, match="inclination_deg"):
        stability_map(model, x=("alpha", [0.0, 4.0]), y=("mu", [0.0, 0.1]))
    with pytest.raises(ParameterError, match="location"):
        stability_map(model, x=("k_n", [0.0, 4.0]), fixed={"location": "neutral_axis"})
    with pytest.raises(ParameterError, match="system_or_model"):
        stability_map("not a system", x=("k_n", [0.0, 1.0]))
