"""Disc component: rotation (eqs. 2.5-2.8, 2.18), mistuning (Appendix C), modal-data path."""

import numpy as np
import pytest
from scipy import linalg

from brakesqueal.components.disc import Disc, MistuningMass
from brakesqueal.errors import ParameterError
from brakesqueal.modal.plate import AnnularPlate

pytestmark = pytest.mark.validation

PLATE = AnnularPlate(youngs_modulus=212e9)  # thesis Sec. 4.3 disc (the default is the calibrated 200e9)


@pytest.fixture(scope="module")
def disc():
    return Disc.from_plate(PLATE, 8000.0)


def _eig(M, C, K):
    n = M.shape[0]
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ C]])
    lam = linalg.eigvals(A)
    return np.sort(lam.imag[lam.imag > 0])


def test_rotating_disc_splits_into_forward_and_backward_waves(disc):
    """Eq. (2.18): in the stationary frame each (n, m) pair appears at omega +- n Omega."""
    speed = 30 * 2 * np.pi  # 30 rev/s, the speed of thesis Fig. 2.11
    got = _eig(*disc.structural_matrices(speed))
    want = []
    for n, w, k in zip(disc.n, disc.omega, disc.kind):
        if n == 0:
            want.append(w)
        elif k == 1:  # one entry per pair
            want += [w + n * speed, w - n * speed]
    want = np.sort(want)
    np.testing.assert_allclose(got, want, rtol=1e-10)


def test_E_is_skew_and_J_is_minus_n2_omega2(disc):
    """Eqs. (2.6), (2.8): E skew-symmetric with entries +-2 n Omega; J = -n^2 Omega^2."""
    speed = 5.0
    _, C, K = disc.structural_matrices(speed)
    np.testing.assert_allclose(C, -C.T, atol=0)
    assert np.max(np.abs(C)) == pytest.approx(2 * disc.n.max() * speed)
    np.testing.assert_allclose(np.diag(K), disc.omega**2 - disc.n**2 * speed**2, rtol=1e-14)


def test_point_mass_leaves_the_mode_with_a_nodal_line_through_it(disc):
    """A point mass on a tuned disc (Sec. 5.4.2): of each n >= 1 pair the mode with a nodal
    line through the mass keeps its frequency exactly (its shape is zero at the mass, so it
    stays an eigenvector of K - w^2 (I + m phi phi^T)); the other mode is lowered."""
    m = MistuningMass(0.040, PLATE.outer_radius, angle=0.0)  # on the cos antinode: sin mode unaffected
    md = disc.with_masses([m])
    got = _eig(*md.structural_matrices(0.0))
    tuned = _eig(*disc.structural_matrices(0.0))
    for n, w, k in zip(disc.n, disc.omega, disc.kind):
        if n >= 1 and k == -1:
            assert np.min(np.abs(got - w)) < 1e-9 * w
    assert got.min() < tuned.min()
    assert np.all(got <= tuned * (1 + 1e-12))  # Rayleigh: added mass never raises a frequency


def test_mistuning_mass_rotates_with_the_disc(disc):
    """Appendix C: the mass at theta_0 + Omega t; after the disc turns by 2 pi / (2 n) the
    matrices of the n-ND pair are those of a mass rotated by that angle."""
    m = MistuningMass(0.025, 0.1, angle=0.3)
    md = disc.with_masses([m])
    M1, _, _ = md.structural_matrices(speed=0.0, angle=0.5)
    M2, _, _ = disc.with_masses([MistuningMass(0.025, 0.1, angle=0.8)]).structural_matrices(0.0)
    np.testing.assert_allclose(M1, M2, atol=1e-14)
    # and the periodic L(t) matches eq. (C.5) written out for one cos mode
    j = int(np.nonzero((disc.n == 3) & (disc.kind == 1))[0][0])
    phi = disc.normal_shapes(np.array([0.1]), np.array([0.8]))[0, j]
    assert M1[j, j] - 1.0 == pytest.approx(0.025 * phi**2, rel=1e-12)


def test_tangential_shape_is_plate_rotation(disc):
    """u_theta at z = h/2 equals -(h/2)(1/r) dw/dtheta (Kirchhoff kinematics)."""
    r = np.array([0.1, 0.13])
    th = np.array([0.2, 1.1])
    h = 1e-6
    dw = (disc.normal_shapes(r, th + h) - disc.normal_shapes(r, th - h)) / (2 * h)
    np.testing.assert_allclose(
        disc.tangential_shapes(r, th), -(PLATE.thickness / 2) * dw / r[:, None], rtol=1e-6, atol=1e-9
    )


def test_modal_data_round_trip(disc):
    """Disc -> polar-grid modal data -> Disc: shapes at off-grid points agree (cubic spline
    in r over 31 radii; the angular functions are exact)."""
    data = disc.to_modal_data(radii=np.linspace(PLATE.inner_radius, PLATE.outer_radius, 31))
    d2 = Disc.from_modal_data(data, PLATE.thickness)
    r = np.array([0.05, 0.1234, 0.149])
    th = np.array([0.0, 0.7, 2.0])
    scale = np.abs(disc.normal_shapes(r, th)).max()
    np.testing.assert_allclose(d2.normal_shapes(r, th), disc.normal_shapes(r, th), atol=2e-4 * scale)
    np.testing.assert_allclose(
        d2.tangential_shapes(r, th),
        disc.tangential_shapes(r, th),
        atol=2e-4 * np.abs(disc.tangential_shapes(r, th)).max(),
    )
    np.testing.assert_allclose(d2.omega, disc.omega, rtol=1e-12)


def test_bad_inputs():
    """Documented interface: bad plate, mass and point inputs refused by name."""
    with pytest.raises(ParameterError, match="disc.thickness = -0.02"):
        AnnularPlate(thickness=-0.02)
    with pytest.raises(ParameterError, match="disc.inner_radius = 0.2 .*smaller than disc.outer_radius"):
        AnnularPlate(inner_radius=0.2)
    with pytest.raises(ParameterError, match="disc.mistuning\\[0\\].radius"):
        Disc.from_plate(PLATE, 3000.0, masses=[MistuningMass(0.01, 0.2)])
    with pytest.raises(ParameterError, match="disc.point.radius"):
        Disc.from_plate(PLATE, 3000.0).normal_shapes(np.array([0.3]), np.array([0.0]))


def test_time_varying_speed_and_rotating_damping_match_the_rotating_frame():
    """Exact check of E, J, the Omega_dot term and modal damping acting in the disc frame:
    a free (3,0) vibration that is a damped standing wave in the disc, q_R(t), seen in the
    stationary frame under an accelerating rotation phi(t) = Omega0 t + a t^2 / 2 is
    q_S = R(n phi) q_R (rotation of the cos/sin pair, from eq. 2.2). Integrate the
    stationary-frame equations of Disc.structural_matrices and compare."""
    from scipy.integrate import solve_ivp

    zeta = 0.01
    disc = Disc.from_plate(PLATE, 3000.0, damping_ratio=zeta)
    c = int(np.nonzero((disc.n == 3) & (disc.kind == 1))[0][0])
    s = int(np.nonzero((disc.n == 3) & (disc.kind == -1))[0][0])
    w, n = disc.omega[c], 3
    om0, acc = 40.0, 2000.0  # rad/s, rad/s^2 (a hard spin-up, to make every term count)
    N = disc.n_modes

    def rhs(t, x):
        M, C, K = disc.structural_matrices(om0 + acc * t, acc, om0 * t + 0.5 * acc * t**2)
        return np.concatenate([x[N:], np.linalg.solve(M, -C @ x[N:] - K @ x[:N])])

    wd = w * np.sqrt(1 - zeta**2)

    def q_rot(t):  # damped free vibration in the disc frame, q(0) = 1, q'(0) = 0
        return np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta * w / wd * np.sin(wd * t))

    x0 = np.zeros(2 * N)
    x0[c] = 1.0
    x0[N + s] = n * om0  # d/dt of q_S = R(n phi) q_R at t = 0
    T = 0.02
    sol = solve_ivp(rhs, (0, T), x0, method="DOP853", rtol=1e-11, atol=1e-12, dense_output=True)
    for t in np.linspace(0, T, 7):
        phi = om0 * t + 0.5 * acc * t**2
        want = q_rot(t) * np.array([np.cos(n * phi), np.sin(n * phi)])
        got = sol.sol(t)[[c, s]]
        np.testing.assert_allclose(got, want, atol=2e-7)
