"""Rotating disc + stationary subsystem, thesis Ch. 2 (eqs. 2.1-2.18, Secs. 2.3.1-2.3.4).

Thesis case (Sec. 2.3): aluminium disc E = 70 GPa, rho = 2720 kg/m^3, nu = 0.33,
h = 22.7 mm, a = 179 mm, b = 8 mm; subsystem at r0 = a, theta_S = 0, m = 1 kg, c = 0.
Disc basis: Kirchhoff plate modes below 15 kHz (31 modes).
"""

import numpy as np
import pytest
from scipy.signal import find_peaks

from brakesqueal.assembly import rotor_stator as rs
from brakesqueal.components.disc import Disc
from brakesqueal.components.subsystem import StationarySubsystem
from brakesqueal.errors import ParameterError
from brakesqueal.modal.plate import AnnularPlate

pytestmark = pytest.mark.validation

A = 0.179
RPM1800 = 1800 / 60 * 2 * np.pi  # [rad/s]


@pytest.fixture(scope="module")
def disc():
    plate = AnnularPlate(
        outer_radius=A, inner_radius=0.008, thickness=0.0227, youngs_modulus=70e9, density=2720.0, poisson_ratio=0.33
    )
    return Disc.from_plate(plate, 15000.0)


@pytest.fixture(scope="module")
def sub():
    return StationarySubsystem(mass=1.0, stiffness=0.0, damping=0.0, radius=A, angle=0.0)


def _omega(disc, label):
    return disc.omega[disc.labels.index(label)]


# validation ---------------------------------------------------------------------------
@pytest.mark.parametrize("field", ["mass", "stiffness", "damping"])
def test_negative_values_rejected_by_name(field):
    """Documented interface: negative subsystem values refused by name."""
    kw = dict(mass=1.0, stiffness=1.0, damping=0.0, radius=A, angle=0.0)
    kw[field] = -1.0
    with pytest.raises(ParameterError, match=f"subsystem.{field}"):
        StationarySubsystem(**kw)


def test_radius_off_disc_rejected(disc):
    """Documented interface: a subsystem off the disc, a massless sprung subsystem and an
    unknown model are refused by name."""
    with pytest.raises(ParameterError, match="subsystem.radius"):
        rs.rotor_stator_matrices(disc, StationarySubsystem(1.0, 1e9, 0.0, radius=0.2), 0.0)
    with pytest.raises(ParameterError, match="subsystem.radius"):
        StationarySubsystem(radius=0.0)
    with pytest.raises(ParameterError, match="subsystem.mass"):
        rs.rotor_stator_matrices(disc, StationarySubsystem(0.0, 1e9), 0.0, model="sprung")
    with pytest.raises(ParameterError, match="subsystem.model"):
        rs.rotor_stator_matrices(disc, StationarySubsystem(), 0.0, model="other")


def test_matrices_are_eqs_2_12_to_2_14(disc):
    """A = I + m psi, B = E + c psi, C = F + J + k psi, psi = Phi Phi^T (eqs. 2.9-2.14)."""
    s = StationarySubsystem(mass=0.7, stiffness=2e9, damping=3.0, radius=A, angle=0.3)
    M, C, K = rs.rotor_stator_matrices(disc, s, RPM1800)
    M0, C0, K0 = disc.structural_matrices(RPM1800)
    phi = disc.normal_shapes([A], [0.3])[0]
    psi = np.outer(phi, phi)
    np.testing.assert_allclose(M, M0 + 0.7 * psi)
    np.testing.assert_allclose(C, C0 + 3.0 * psi)
    np.testing.assert_allclose(K, K0 + 2e9 * psi)


# Case A: free rotating disc --------------------------------------------------------------
def test_free_disc_splits_to_omega_pm_n_Omega_and_forward_is_upper(disc):
    """Eq. (2.18): omega_f,b = omega_nm +- n Omega; Sec. 2.3.1.2: upper = forward wave."""
    md = rs.eigen(disc, None, RPM1800)
    for lab in [l for l in disc.labels if l.endswith("c")]:
        n, m = (int(v) for v in lab[1:-2].split(","))
        w = _omega(disc, lab)
        for sign, direction in ((+1, "forward"), (-1, "backward")):
            f = (w + sign * n * RPM1800) / (2 * np.pi)
            j = md.nearest(f)
            assert md.frequencies_hz[j] == pytest.approx(f, rel=1e-9)
            kind, idx = rs.classify_wave(disc, md.vectors[:, j], n, tol=1e-9)
            assert kind == direction, (lab, sign, idx)


def test_forward_convention_pattern_moves_towards_plus_theta(disc):
    """Defines the convention physically: the upper 6ND mode's pattern w(theta, t) moves
    towards +theta (the direction of rotation) at phase speed omega / n."""
    md = rs.eigen(disc, None, RPM1800)
    w6 = _omega(disc, "(6,0)c")
    j = md.nearest((w6 + 6 * RPM1800) / (2 * np.pi))
    q, om = md.vectors[:, j], 2 * np.pi * md.frequencies_hz[j]

    def w(theta, t):
        return float((disc.displacement(q, [A], [theta]) * np.exp(1j * om * t)).real[0])

    dth = 0.05
    for t in (0.0, 1.3e-5, 4.1e-5):
        assert w(dth, t + 6 * dth / om) == pytest.approx(w(0.0, t), rel=1e-9, abs=1e-12)
        assert w(-dth, t + 6 * dth / om) != pytest.approx(w(0.0, t), rel=1e-3)


# Case B: non-rotating disc, stiff subsystem -------------------------------------------------
def test_nonrotating_stiff_subsystem_leaves_sine_modes(disc):
    """Sec. 2.3.2 / Fig. 2.5: theta_S = 0 lies on a nodal line of every sine mode, so the
    sine-mode frequencies stay put however stiff the subsystem; the cosine ones move."""
    md = rs.eigen(disc, StationarySubsystem(1.0, 8e9, 0.0, A, 0.0), 0.0)
    for lab in [l for l in disc.labels if l.endswith("s")]:
        f = _omega(disc, lab) / (2 * np.pi)
        j = md.nearest(f)
        assert md.frequencies_hz[j] == pytest.approx(f, rel=1e-9)
        v = np.abs(md.vectors[:, j])
        assert v[disc.labels.index(lab)] == pytest.approx(1.0, abs=1e-6)  # the pure sine mode
    f6c = _omega(disc, "(6,0)c") / (2 * np.pi)
    # the double (6,0) pair is split: only its sine member is left at f_60
    assert np.sum(np.abs(md.frequencies_hz - f6c) < 1e-6 * f6c) == 1


def test_sweep_at_rest_keeps_sine_mode(disc, sub):
    """At rest the subsystem at theta = 0 sits on a nodal line of the (6,0)s mode: its
    frequency stays at the free disc's for every stiffness (Sec. 2.3.2); the sweep's first
    row equals eigen at k = 0."""
    res = rs.stiffness_sweep(disc, sub, 0.0, [0.0, 1e9, 4e9], n=6)
    assert res.frequencies_hz.shape[0] == 3
    f6s = _omega(disc, "(6,0)s") / (2 * np.pi)
    for row in res.frequencies_hz:
        assert np.min(np.abs(row - f6s)) < 1e-6 * f6s
    md = rs.eigen(disc, sub, 0.0)
    np.testing.assert_allclose(res.frequencies_hz[0], md.frequencies_hz[: res.frequencies_hz.shape[1]])


# Case C: 1800 rev/min, pure travelling waves -------------------------------------------------
@pytest.mark.parametrize("direction, k_thesis, sign", [("forward", 2.77e9, +1), ("backward", 2.53e9, -1)])
def test_pure_wave_stiffness_1800rpm(disc, sub, direction, k_thesis, sign):
    """Sec. 2.3.3 / Figs. 2.8-2.9: pure 6ND forward wave at k = 2.77 GN/m, pure backward at
    2.53 GN/m. With eq. (2.1) as written (m moves with the disc point, grounded k) the
    subsystem's dynamic stiffness k - m omega^2 vanishes at sqrt(k/m), so the free
    disc's wave is an exact mode at k = m (omega_60 +- 6 Omega)^2. Found (15 kHz basis,
    f_60 = 8188.0 Hz): 2.764 GN/m forward, 2.532 GN/m backward; tolerance 1 % on the
    thesis' 3-digit values (the plate frequency is not tuned)."""
    k, defect, f = rs.pure_wave_stiffness(disc, sub, RPM1800, 6, direction)
    w6 = _omega(disc, "(6,0)c")
    k_exact = sub.mass * (w6 + sign * 6 * RPM1800) ** 2
    assert k == pytest.approx(k_exact, rel=1e-6)
    assert k == pytest.approx(k_thesis, rel=0.01)
    assert defect < 1e-9
    assert f == pytest.approx(np.sqrt(k / sub.mass) / (2 * np.pi), rel=1e-7)
    md = rs.eigen(disc, sub.with_stiffness(k), RPM1800)
    kind, _ = rs.classify_wave(disc, md.vectors[:, md.nearest(f)], 6, tol=1e-6)
    assert kind == direction
    # in between the two the nearby 6ND-dominated modes are mixed (Fig. 2.9 (a), (c))
    md = rs.eigen(disc, sub.with_stiffness(2.65e9), RPM1800)
    assert rs.classify_wave(disc, md.vectors[:, md.nearest(f)], 6)[0] == "mixed"


def test_sprung_alternative_gives_no_pure_wave_there(disc, sub):
    """The other reading (mass on a spring attached to the disc, extra DOF) blocks the
    disc point at sqrt(k/m) instead of freeing it: no pure 6ND wave in 1..8 GN/m
    (the best defect is ~0.42 forward, ~0.55 backward), so it does not match the thesis."""
    for direction in ("forward", "backward"):
        _, defect, _ = rs.pure_wave_stiffness(
            disc, sub, RPM1800, 6, direction, bracket=(1e9, 8e9), n_grid=15, model="sprung"
        )
        assert defect > 0.3


# Case D: observer frame ------------------------------------------------------------------
def _peak_near(fr, Y, target, half_width):
    sel = np.nonzero(np.abs(fr - target) <= half_width)[0]
    return fr[sel[np.argmax(Y[sel])]], float(np.max(Y[sel]))


def test_free_disc_observer_sidebands_2n_Omega_minus_Omegab(disc):
    """Sec. 2.3.4 / Fig. 2.10: free disc, observer at Omega_b: the 6ND forward / backward
    waves appear 2 n (Omega - Omega_b) apart (240 Hz for 30 / 10 Hz), one peak at omega
    for a co-rotating observer."""
    Om, f6 = 60 * np.pi, _omega(disc, "(6,0)c") / (2 * np.pi)
    t, w = rs.impulse_response(
        disc, None, Om, force_point=(A, 0.13), observer_speed=20 * np.pi, duration=0.5, sample_rate=40000.0
    )
    fr, Y = rs.spectrum(t, w)
    lo, _ = _peak_near(fr, Y, f6 - 120, 10)
    hi, _ = _peak_near(fr, Y, f6 + 120, 10)
    assert hi - lo == pytest.approx(240.0, abs=4.0)
    t, w = rs.impulse_response(
        disc, None, Om, force_point=(A, 0.13), observer_speed=Om, duration=0.5, sample_rate=40000.0
    )
    fr, Y = rs.spectrum(t, w)
    fc, yc = _peak_near(fr, Y, f6, 10)
    assert fc == pytest.approx(f6, abs=2.0)
    assert _peak_near(fr, Y, f6 + 180, 10)[1] < 1e-3 * yc


def test_case_d_mode_near_8218_and_observer_sidebands(disc, sub):
    """Sec. 2.3.4 / Figs. 2.11-2.12: disc at 30 Hz, m = 1 kg, c = k = 0, impulse at r = a,
    theta = 7.5 deg; thesis mode 13 at 8218 Hz; 10 Hz observer sees its 6ND sidebands at
    8158 (forward) and 8278 Hz (backward), 2 n Omega_b = 120 Hz apart. Found: mode 18 of
    this 31-mode basis at 8207.2 Hz (tolerance 20 Hz: the point mass converges slowly with
    the basis, 8229 / 8207 / 8199 / 8194 Hz for 10 / 15 / 25 / 40 kHz)."""
    Om, Ob = 60 * np.pi, 20 * np.pi
    md = rs.eigen(disc, sub, Om)
    j = md.nearest(8218.0)
    f = md.frequencies_hz[j]
    assert f == pytest.approx(8218.0, abs=20.0)
    fwd, bwd = rs.observer_sidebands(f, 6, Ob)
    assert bwd - fwd == pytest.approx(120.0)
    assert fwd == pytest.approx(8158.0, abs=20.0) and bwd == pytest.approx(8278.0, abs=20.0)
    t, w = rs.impulse_response(
        disc,
        sub,
        Om,
        force_point=(A, np.deg2rad(7.5)),
        observer_radius=A,
        observer_speed=Ob,
        duration=0.5,
        sample_rate=40000.0,
    )
    fr, Y = rs.spectrum(t, w)
    pf, yf = _peak_near(fr, Y, fwd, 3.0)
    pb, yb = _peak_near(fr, Y, bwd, 3.0)
    assert pf == pytest.approx(fwd, abs=2.0) and pb == pytest.approx(bwd, abs=2.0)
    pk, _ = find_peaks(Y)
    assert np.min(np.abs(fr[pk] - fwd)) <= 2.0 and np.min(np.abs(fr[pk] - bwd)) <= 2.0
    # sideband amplitudes: forward / backward wave amplitudes of the mode at the rim
    F, B, _ = rs.wave_content(disc, md.vectors[:, j], 6, radius=A)
    assert yf / yb == pytest.approx(np.sqrt(F / B), rel=0.05)
    assert rs.classify_wave(disc, md.vectors[:, j], 6)[0] == "mixed"
