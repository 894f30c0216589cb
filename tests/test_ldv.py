"""LDV measurements and ODS analysis (thesis Secs. 2.3.4, 5.4.1, 6.3, 7.4.1).

Every expected number below comes from a synthetic field whose truth is known in closed
form; the derivations are in the docstrings of brakesqueal/analysis/ods.py.
"""

import math
from fractions import Fraction

import numpy as np
import pytest

from brakesqueal.analysis.ods import (
    amplitude_spectrum,
    circular_ods,
    line_scan_forward_matrix,
    line_scan_ods,
    line_scan_transform,
    nd_content,
    sidebands,
)
from brakesqueal.components.disc import Disc
from brakesqueal.components.ldv import LDV, NI4452_SAMPLE_RATE, CircularScan, LineScan, PointMeasurement
from brakesqueal.errors import ParameterError
from brakesqueal.modal.plate import AnnularPlate

pytestmark = pytest.mark.validation

PLATE = AnnularPlate(youngs_modulus=212e9)  # thesis Sec. 4.3 disc: a = 0.150 m, b = 0.0114 m, E = 212 GPa


@pytest.fixture(scope="module")
def disc():
    return Disc.from_plate(PLATE, 3000.0)


def travelling_field(n, f0, F, B, n2=None, F2=0.0, B2=0.0):
    """v = F cos(n th - w t) + B cos(n th + w t) (+ a second order n2): forward wave F
    travels towards +theta (the disc's direction), backward wave B towards -theta."""
    w = 2 * math.pi * f0

    def field(r, th, t):
        v = F * np.cos(n * th - w * t) + B * np.cos(n * th + w * t)
        if n2 is not None:
            v = v + F2 * np.cos(n2 * th - w * t) + B2 * np.cos(n2 * th + w * t)
        return v

    return field


# --- default sample rate ------------------------------------------------------------------
def test_default_sample_rate_is_ni4452():
    # Sec. 6.3: NI 4452, maximum sampling rate 204.8 kS/s
    assert NI4452_SAMPLE_RATE == 204800.0
    assert LDV(PointMeasurement(0.1)).sample_rate == 204800.0


# --- eq. (7.7) ----------------------------------------------------------------------------
def test_transform_p3_is_thesis_eq_7_7():
    # thesis eq. (7.7), copied from Sec. 7.4.1:
    # [T] = [[1, 0, -2, 0], [0, 2, 0, -6], [0, 0, 4, 0], [0, 0, 0, 8]]
    eq_7_7 = [[1, 0, -2, 0], [0, 2, 0, -6], [0, 0, 4, 0], [0, 0, 0, 8]]
    T = line_scan_transform(3, exact=True)
    assert [[Fraction(x) for x in row] for row in T.tolist()] == [[Fraction(x) for x in row] for row in eq_7_7]
    assert np.array_equal(line_scan_transform(3), np.array(eq_7_7, float))


@pytest.mark.parametrize("p", [0, 1, 2, 5, 8, 15])
def test_transform_inverts_cos_power_expansion(p):
    # T B = I exactly, and B reproduces cos^j(a) = sum_k B[k, j] * (2 - [k == 0]) cos(k a)
    B = line_scan_forward_matrix(p, exact=True)
    T = line_scan_transform(p, exact=True)
    assert (T.dot(B) == np.eye(p + 1, dtype=int)).all()
    a = np.linspace(0, 2 * np.pi, 37)
    Bf = line_scan_forward_matrix(p)
    for j in range(p + 1):
        rec = sum(Bf[k, j] * (1 if k == 0 else 2) * np.cos(k * a) for k in range(p + 1))
        assert np.allclose(rec, np.cos(a) ** j, atol=1e-12)


# --- circular scan --------------------------------------------------------------------------
def test_stationary_3nd_two_equal_sidebands_60hz_apart():
    # Fig. 5.8 / 7.13: a pure stationary 3ND wave seen by an observer at 10 Hz (with the
    # disc) gives two equal sidebands 60 Hz apart. Truth: A cos(3 th) cos(w t) = A/2 cos(3th - wt)
    # + A/2 cos(3th + wt) -> sidebands A/2 at f0 -+ 30 Hz. With the measured centre 2656 Hz
    # (Fig. 7.13) they sit at 2626 and 2686 Hz; here f0 = 2650 Hz (the brief) -> 2620 / 2680 Hz.
    A = 2e-3
    for f0, lo, hi in ((2650.0, 2620.0, 2680.0), (2656.0, 2626.0, 2686.0)):
        ldv = LDV(CircularScan.from_frequency(0.12, 10.0, start_angle=0.4))
        t = ldv.times(0.5)
        w = 2 * math.pi * f0
        v = ldv.sample_field(t, lambda r, th, tt, w=w: A * np.cos(3 * th) * np.cos(w * tt))
        nd = nd_content(t, v, 10.0, n_max=6)
        assert nd.dominant_n == 3
        # Hann-DFT estimate agrees (sidebands 10 Hz = 5 bins of 1/T apart: no leakage)
        hann = sidebands(t, v, nd.f_centre, 6, 10.0, method="hann")
        assert np.allclose(hann.amplitudes, nd.sidebands.amplitudes, atol=1e-3 * A)
        assert nd.spacing_hz == pytest.approx(60.0)
        assert nd.f_centre == pytest.approx(f0, abs=0.05)
        assert nd.sidebands.frequencies[nd.sidebands.k == -3][0] == pytest.approx(lo, abs=0.05)
        assert nd.sidebands.frequencies[nd.sidebands.k == 3][0] == pytest.approx(hi, abs=0.05)
        fwd, bwd = nd.waves.forward[3], nd.waves.backward[3]
        assert fwd == pytest.approx(A / 2, rel=1e-3) and bwd == pytest.approx(A / 2, rel=1e-3)
        assert nd.waves.travelling[3] < 1e-3 * A
        # the Hann spectrum shows the same two peaks of height A/2 (amplitude-calibrated)
        f, amp = amplitude_spectrum(t, v)
        for fc in (lo, hi):
            sel = np.abs(f - fc) < 1.0
            assert amp[sel].max() == pytest.approx(A / 2, rel=0.01)


@pytest.mark.parametrize("scan_hz", [10.0, -7.5])
def test_travelling_wave_mix_recovered(scan_hz):
    # Truth: n = 4 with forward F = 1.0, backward B = 0.3, plus a weaker n = 2 (F2 = 0.2,
    # B2 = 0.05) at f0 = 1800 Hz. Sign convention (Sec. 2.3.4, Fig. 2.12): forward at
    # f0 - n scan_hz; with a clockwise observer (scan_hz < 0) the forward wave is the
    # *upper* sideband. Noise sigma = 0.05 over 0.5 s at 204.8 kS/s -> amplitude error
    # ~ sigma sqrt(2/N) ~ 2e-4, so 1e-2 absolute tolerances are generous.
    f0, F, B = 1800.0, 1.0, 0.3
    ldv = LDV(CircularScan.from_frequency(0.1, scan_hz, start_angle=1.1), noise_std=0.05, seed=3)
    t = ldv.times(0.5)
    v = ldv.sample_field(t, travelling_field(4, f0, F, B, n2=2, F2=0.2, B2=0.05))
    nd = nd_content(t, v, scan_hz, n_max=6)
    assert nd.dominant_n == 4
    assert nd.spacing_hz == pytest.approx(8 * abs(scan_hz))
    assert nd.f_centre == pytest.approx(f0, abs=0.1)
    tw = nd.waves
    assert tw.forward[4] == pytest.approx(F, abs=1e-2)
    assert tw.backward[4] == pytest.approx(B, abs=1e-2)
    assert tw.forward[2] == pytest.approx(0.2, abs=1e-2)
    assert tw.backward[2] == pytest.approx(0.05, abs=1e-2)
    assert tw.standing[4] == pytest.approx(2 * B, abs=2e-2)
    # the forward sideband is the lower one iff the observer turns with the disc
    f_fwd = nd.sidebands.frequencies[nd.sidebands.k == -4][0]
    assert (f_fwd < f0) == (scan_hz > 0)
    # ODS round the circle: V_R(th) = F cos(4th) + B cos(4th) + ..., V_I = (F - B) sin(4th) + ...
    th = np.linspace(0, 2 * np.pi, 50)
    vr, vi = circular_ods(nd.sidebands, th, start_angle=1.1)
    assert np.allclose(vr, (F + B) * np.cos(4 * th) + 0.25 * np.cos(2 * th), atol=3e-2)
    assert np.allclose(vi, (F - B) * np.sin(4 * th) + 0.15 * np.sin(2 * th), atol=3e-2)


def test_lone_travelling_wave_needs_centre():
    # a pure forward wave gives one sideband only: the centre is ambiguous without f0
    ldv = LDV(CircularScan.from_frequency(0.1, 10.0))
    t = ldv.times(0.25)
    v = ldv.sample_field(t, travelling_field(3, 2000.0, 1.0, 0.0))
    with pytest.raises(ParameterError, match="f_centre"):
        nd_content(t, v, 10.0, n_max=5)
    nd = nd_content(t, v, 10.0, n_max=5, f_centre=2000.0)
    assert nd.dominant_n == 3
    assert nd.waves.forward[3] == pytest.approx(1.0, rel=1e-6)
    assert nd.waves.backward[3] < 1e-6


def test_modal_disc_travelling_wave_through_ldv(disc):
    # Disc.from_plate: modal velocities qdot_c = a cos(wt), qdot_s = a sin(wt) of the (3,0)
    # pair give v = a W(r) [cos 3th cos wt + sin 3th sin wt] = a W(r) cos(3th - wt): a pure
    # forward wave of amplitude a W(r_scan). The qdot is given on a coarser grid (20 points
    # a period at 2650 Hz would be 53 kS/s; use 40 pts/period) and interpolated linearly:
    # error <= (2 pi / 40)^2 / 8 ~ 0.3 %.
    i_c = [i for i in range(disc.n_modes) if disc.n[i] == 3 and disc.m[i] == 0 and disc.kind[i] == 1][0]
    i_s = [i for i in range(disc.n_modes) if disc.n[i] == 3 and disc.m[i] == 0 and disc.kind[i] == -1][0]
    f0, a, r_scan = 2650.0, 0.01, 0.12
    w = 2 * math.pi * f0
    tq = np.arange(0, 0.3 + 1e-9, 1 / (40 * f0))
    Q = np.zeros((tq.size, disc.n_modes))
    Q[:, i_c] = a * np.cos(w * tq)
    Q[:, i_s] = a * np.sin(w * tq)
    ldv = LDV(CircularScan.from_frequency(r_scan, 10.0), max_frequency=3000.0)
    t = ldv.times(0.25)
    v = ldv.sample(t, (tq, Q), disc)
    W = disc.normal_shapes(np.array([r_scan]), np.array([0.0]))[0, i_c]  # W(r) cos(0)
    nd = nd_content(t, v, 10.0, n_max=5, f_centre=f0)
    assert nd.dominant_n == 3
    assert nd.waves.forward[3] == pytest.approx(abs(a * W), rel=5e-3)
    assert nd.waves.backward[3] < 5e-3 * abs(a * W)

    # same with a callable qdot(t) (exact): rel 1e-6
    def qf(tt):
        return np.column_stack(
            [
                a * np.cos(w * tt) if j == i_c else a * np.sin(w * tt) if j == i_s else np.zeros_like(tt)
                for j in range(disc.n_modes)
            ]
        )

    v2 = ldv.sample(t, qf, disc)
    sb = sidebands(t, v2, f0, 5, 10.0)
    assert abs(sb.at(-3)) == pytest.approx(abs(a * W), rel=1e-6)


def test_point_measurement(disc):
    # a fixed beam sees the stationary-frame velocity phi(r, th) . qdot directly
    ldv = LDV(PointMeasurement(0.1, 0.7))
    t = ldv.times(1e-3)
    rng = np.random.default_rng(0)
    q = rng.normal(size=disc.n_modes)
    v = ldv.sample(t, lambda tt: np.outer(np.cos(tt), q), disc)
    expect = disc.normal_shapes(np.array([0.1]), np.array([0.7]))[0] @ q * np.cos(t)
    assert np.allclose(v, expect)


# --- straight-line scan ---------------------------------------------------------------------
@pytest.mark.parametrize("phase", [0.0, 0.9])
def test_line_scan_recovers_cubic_ods(phase):
    # Truth (eqs. 7.1-7.2, p = 3): V_R(x) = 1 + 0.5 x - 0.8 x^2 + 0.3 x^3,
    # V_I(x) = 0.2 - 0.1 x + 0.25 x^2 - 0.05 x^3 at f0 = 2650 Hz along a radius
    # 0.04 -> 0.14 m scanned at 20 Hz, x = cos(2 pi 20 t + phase) (eq. 7.3).
    VR = np.array([1.0, 0.5, -0.8, 0.3])
    VI = np.array([0.2, -0.1, 0.25, -0.05])
    f0, r1, r2 = 2650.0, 0.04, 0.14
    scan = LineScan.radial(r1, r2, angle=0.5, scan_hz=20.0, phase=phase)
    ldv = LDV(scan, noise_std=0.01, seed=11)
    t = ldv.times(0.5)
    w = 2 * math.pi * f0
    P = np.polynomial.polynomial.polyval

    def field(r, th, tt):
        x = (2 * r - r1 - r2) / (r2 - r1)
        return P(x, VR) * np.cos(w * tt) + P(x, VI) * np.sin(w * tt)

    r, th = ldv.beam_position(t)
    assert np.allclose(th, 0.5) and r.min() == pytest.approx(r1) and r.max() == pytest.approx(r2)
    assert np.allclose((2 * r - r1 - r2) / (r2 - r1), scan.normalised_position(t))
    v = ldv.sample_field(t, field)
    ods = line_scan_ods(t, v, f0, 20.0, p=3, phase=phase)
    # noise 0.01 -> sideband error ~ 3e-5, times |T| <= 8 -> coefficient error < 1e-3
    assert np.allclose(ods.V_R, VR, atol=2e-3)
    assert np.allclose(ods.V_I, VI, atol=2e-3)
    assert ods.mismatch < 1e-2
    x = np.linspace(-1, 1, 21)
    vr, vi = ods.evaluate(x)
    assert np.allclose(vr, P(x, VR), atol=5e-3) and np.allclose(vi, P(x, VI), atol=5e-3)
    # the sideband amplitudes follow A = B V (cos^j expansion)
    B = line_scan_forward_matrix(3)
    assert np.allclose(ods.A_R, B @ VR, atol=2e-4)


def test_chord_scan_geometry():
    # a chord between (0.1, 0) and (0.1, pi/2): midpoint at r = 0.1 / sqrt(2)
    sc = LineScan((0.1, 0.0), (0.1, np.pi / 2), scan_hz=5.0)
    r, th = sc.position_of(np.array([-1.0, 0.0, 1.0]))
    assert np.allclose(r, [0.1, 0.1 / math.sqrt(2), 0.1])
    assert np.allclose(th, [0.0, np.pi / 4, np.pi / 2])
    assert sc.length == pytest.approx(0.1 * math.sqrt(2))


# --- validation ------------------------------------------------------------------------------
def test_scan_radius_off_disc_errors(disc):
    """Documented interface: scan radii off the disc are refused by name."""
    with pytest.raises(ParameterError) as e:
        LDV(CircularScan.from_frequency(0.2, 10.0), disc=disc)
    msg = str(e.value)
    assert "ldv.circular.radius" in msg and "0.2" in msg and "0.0114" in msg and "0.15" in msg
    ldv = LDV(CircularScan.from_frequency(0.005, 10.0))
    with pytest.raises(ParameterError, match="ldv.circular.radius"):
        ldv.sample(ldv.times(1e-3), lambda tt: np.zeros((tt.size, disc.n_modes)), disc)
    with pytest.raises(ParameterError, match="ldv.line.end.radius"):
        LDV(LineScan.radial(0.05, 0.16, 0.0, 10.0), disc=disc)
    with pytest.raises(ParameterError, match="off the disc"):  # chord through the hole
        LDV(LineScan((0.1, 0.0), (0.1, np.pi), 10.0), disc=disc)


@pytest.mark.parametrize("fs", [0.0, -1000.0, float("nan")])
def test_bad_sample_rate_errors(fs):
    """Documented interface: zero, negative and NaN sample rates are refused."""
    with pytest.raises(ParameterError, match="ldv.sample_rate"):
        LDV(PointMeasurement(0.1), sample_rate=fs)


def test_other_bad_inputs():
    """Documented interface: other bad scan parameters are refused by name."""
    with pytest.raises(ParameterError, match="ldv.circular.speed"):
        CircularScan(0.1, 0.0)
    with pytest.raises(ParameterError, match="ldv.line.scan_hz"):
        LineScan.radial(0.05, 0.1, 0.0, -5.0)
    with pytest.raises(ParameterError, match="ldv.config"):
        LDV("circle")
    t = np.arange(1000) / 10000.0
    with pytest.raises(ParameterError, match="ods.n_max"):
        sidebands(t, np.sin(t), 100.0, 20, 10.0)  # f0 - 20*10 < 0


def test_nyquist_warning(disc):
    """A sample rate below twice the highest disc frequency gives a warning (Nyquist)."""
    with pytest.warns(UserWarning, match=r"5000 S/s.*3000 Hz") as record:
        LDV(PointMeasurement(0.1), sample_rate=5000.0, max_frequency=3000.0)
    assert len(record) == 1
    # no explicit max_frequency: the disc's highest mode (+ n_max |scan_hz|) is used at sample()
    f_top = float(disc.omega.max() / (2 * np.pi))
    ldv = LDV(PointMeasurement(0.1), sample_rate=f_top)
    with pytest.warns(UserWarning, match="below twice"):
        ldv.sample(np.arange(10) / f_top, lambda tt: np.zeros((tt.size, disc.n_modes)), disc)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        LDV(PointMeasurement(0.1), max_frequency=3000.0)  # 204.8 kS/s is plenty
