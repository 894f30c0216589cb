"""The disc brake (brakesqueal.assembly.disc_brake) against a second implementation in physical node
terms (tests/_disc_brake_reference.py, written from eqs. 2.5-2.8, 4.7-4.13, 4.18 and 5.3) and against
physical facts that the one-face reduction to the rig cannot show.

Configuration (tests/_disc_brake_build.py): a modal disc of seven modes given as arrays (an n = 0
mode and three cos / sin pairs, W(r) polynomials), two lumped pads (2 x 3 face nodes, a backplate
node behind each, 36 DOFs) on opposite faces at theta != 0, with different grids and actuation,
normal supports, abutments, an optional z-only caliper; area contact with normal and tangential
stiffness and damping per area and a pressure slope; static friction at the drive speed. The
package's brake gets the same disc modes and each pad's complete modal basis, so the two models are
one coordinate change x = T q apart: matrices agree entry by entry as T^T (.) T, eigenvalues and
static forces directly.
"""

import _disc_brake_build as B
import _disc_brake_reference as R
import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from brakesqueal._linalg import first_order as _first_order
from brakesqueal.assembly.disc_brake import DiscBrake
from brakesqueal.components.disc import Disc, MistuningMass
from brakesqueal.components.drive import ConstantSpeed
from brakesqueal.components.friction import ThesisFriction
from brakesqueal.components.pad import Pad
from brakesqueal.fe.pad3d import PadSupport
from brakesqueal.modal.plate import AnnularPlate

#: round-off bound of the comparisons: the reference and the package sum the same products in
#: other orders and the pad bases come from eigh (|Phi^T M Phi - I| ~ 1e-15); the largest
#: deviation seen is ~6e-15 (relative to the largest entry / eigenvalue)
ROUND_OFF = 1e-12
CASES = ((0.4, 0.0), (0.55, 150.0))  # (mu, disc speed [rad/s]) of the linear model


def _rel(a, b):
    return np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(b))


def _eig(brake, mu, speed):
    return brake.eigenvalues(mu, speed)[0]


def _eig_dev(a, b):
    """Largest distance between two eigenvalue sets, matched one to one (linear assignment: no
    dependence on the order of near-equal values), relative to the largest |lambda|."""
    cost = np.abs(np.asarray(a)[:, None] - np.asarray(b)[None, :])
    i, j = linear_sum_assignment(cost)
    return cost[i, j].max() / np.abs(b).max()


def _kin_rows(ref):
    """(delta rows, slip rows) per unit physical x of the reference, (nodes x n)."""
    E = np.eye(ref.n)
    return (
        np.array([ref._node(E, k)[0] for k in range(len(ref.nodes))]),
        np.array([ref._node(E, k)[1] for k in range(len(ref.nodes))]),
    )


@pytest.mark.validation
@pytest.mark.parametrize("variant", ["grounded", "caliper", "lift_off", "mistuned"])
def test_matrices_entry_by_entry(variant):
    """Both faces, nodes at theta != 0, thickness rotation, area shares, static pressure, rotation
    terms and (``caliper``) a modal caliper on link springs; ``lift_off``: one-node piston on a soft
    backplate, a node leaves the contact in the static solve; ``mistuned``: two point masses on the
    disc (eqs. C.5-C.7 at t = 0, rotating and static state included). Node data, active set, static normal
    forces, q0 (x0 = T q0), Wn, Vt (= reference rows x T), the disc shapes at the nodes, the stator
    bodies of a nodal assembly (rows, stiffness, coefficients), M, C + C_c, K + K_c (= T^T (.) T) at
    two (mu, speed) and the eigenvalues agree to round-off. Expected: the second implementation
    (physical node terms, eqs. 2.5-2.8, 4.7-4.13, 4.18)."""
    kw = {
        "grounded": {},
        "caliper": {"caliper": True},
        "lift_off": {"inboard_load": ([0], [1.0]), "k_bpz": 2e6, "k_bp": 2e7},
        "mistuned": {"masses": (MistuningMass(0.3, 0.12, 2.0), MistuningMass(0.1, 0.08, -0.6))},
    }[variant]
    ref, b, T = B.pair(**kw)
    assert ref.active.sum() == (11 if variant == "lift_off" else 12)
    np.testing.assert_array_equal(b.active, ref.active)
    np.testing.assert_allclose(b.radii, ref.radii, rtol=1e-15)
    np.testing.assert_allclose(b.areas, ref.areas, rtol=1e-15)
    np.testing.assert_array_equal(b.node_face, np.repeat([1.0, -1.0], 6))
    assert _rel(b.normal_force0, ref.P0) <= ROUND_OFF
    assert _rel(T @ b.q0, ref.x0) <= 1e3 * ROUND_OFF  # a linear solve (condition ~1e3)
    dn, ds = _kin_rows(ref)
    assert _rel(b.Wn, dn @ T) <= ROUND_OFF and _rel(b.Vt, ds @ T) <= ROUND_OFF
    nodes = ref.nodes
    assert _rel(b.phi_dn, [ref.disc.w(nd[2], nd[3]) for nd in nodes]) <= ROUND_OFF
    assert _rel(b.phi_dt, [ref.disc.u_theta(nd[2], nd[3], 1) for nd in nodes]) <= ROUND_OFF
    # the stator bodies of a nodal assembly (the nonlinear stepping): rows, stiffness, load, coefficients
    for k, body in enumerate(b.stator_bodies()):
        rows, cols = b.node_pad == k, slice(b.offsets[k + 1], b.offsets[k + 2])
        _, Kp, Sp = ref.pads[k].matrices()  # the pad's own springs and supports (no caliper links)
        assert _rel(body["normal"], (dn @ T)[rows, cols]) <= ROUND_OFF  # toward the disc: compresses
        assert _rel(body["tangential"], -(ds @ T)[rows, cols]) <= ROUND_OFF
        phi = T[ref.off[k + 1] : ref.off[k + 2], cols]
        assert _rel(body["K"], phi.T @ (Kp + Sp) @ phi) <= ROUND_OFF
        assert _rel(body["load"], b.load_vector[cols]) == 0.0
        for name in ("kn", "cn", "kt", "ct"):
            assert _rel(body[name] * body["active"], getattr(ref, name)[rows]) <= ROUND_OFF
    for mu, speed in CASES:
        for a, m in zip(ref.linear_matrices(mu, speed), b.linear_matrices(mu, speed)):
            assert _rel(m, T.T @ a @ T) <= ROUND_OFF
        assert _eig_dev(_eig(b, mu, speed), ref.eigenvalues(mu, speed)) <= ROUND_OFF
    # the thickness rotation is not negligible here: without it the eigenvalues move far off
    nt = DiscBrake(b.disc, b.pads, b.contact, b.static_load, b.drive, False, True, b.caliper, b.links)
    assert _eig_dev(_eig(nt, *CASES[0]), ref.eigenvalues(*CASES[0])) > 1e-6


@pytest.mark.validation
def test_unstable_mode_agrees():
    """Undamped structure and contact: a pad mode couples with the disc's (2,0) pair near 1.63 kHz
    (mode-coupling instability, growth rate > 0 at mu = 0.5, also with rotation); the package's
    eigenvalues, the growth rate included, equal the reference's to round-off. Expected: the second
    implementation."""
    coef = dict(B.COEF, cn_hat=0.0, ct_hat=0.0)
    ref, b, _ = B.pair(coef=coef, disc_zeta=0.0, pad_zeta=0.0, mu=0.5)
    for speed in (0.0, 150.0):
        l_ref, l_pkg = ref.eigenvalues(0.5, speed), _eig(b, 0.5, speed)
        top = np.argmax(l_ref.real)
        assert l_ref[top].real > 10.0 and 1500.0 < abs(l_ref[top].imag) / (2 * np.pi) < 1800.0
        assert _eig_dev(l_pkg, l_ref) <= ROUND_OFF
        assert abs(l_pkg.real.max() - l_ref.real.max()) <= ROUND_OFF * np.abs(l_ref).max()


@pytest.mark.validation
def test_friction_slope_term():
    """With the thesis' velocity-dependent friction law (eq. 5.5) the linearisation at the sliding
    state adds P0 dmu/dV / V0 to the tangential damping of each node (V0 = Omega r_h, both faces);
    the static friction is mu(V = 1). The package's linear model with_friction_slope equals the
    reference's entry by entry (T^T (.) T) and in its eigenvalues. Expected: the second
    implementation (eq. 5.5 linearised about V = 1)."""
    law = ThesisFriction()
    mu1, dmu1 = float(law.mu(np.array(1.0))), float(law.dmu(np.array(1.0)))
    assert dmu1 != 0.0
    ref, b, T = B.pair(mu=mu1, law=law)
    speed = b.drive.speed(0.0)
    for a, m in zip(ref.linear_matrices(mu1, speed, dmu1), b.linear_matrices(mu1, speed, True)):
        assert _rel(m, T.T @ a @ T) <= ROUND_OFF
    _, C0, _ = b.linear_matrices(mu1, speed, False)
    _, C1, _ = b.linear_matrices(mu1, speed, True)
    assert np.abs(C1 - C0).max() > 1e-6 * np.abs(C0).max()


@pytest.mark.validation
@pytest.mark.parametrize("caliper", [False, True])
def test_supplier_pads_from_modal_data(caliper):
    """The supplier path: each pad's free lattice as Cartesian modal data in place
    (Pad.from_modal_data: cylindrical face shapes, trapezoidal area shares of the grid, support
    springs at the actuation nodes, abutments along e_theta / e_r, re-diagonalised), the caliper
    optional: area shares, static normal forces and eigenvalues equal the reference's to round-off.
    Expected: the second implementation (its springs in physical terms)."""
    ref, b, _ = B.pair(supplier=True, caliper=caliper)
    np.testing.assert_allclose(b.areas, ref.areas, rtol=1e-14)
    np.testing.assert_allclose(b.angles, [nd[3] for nd in ref.nodes], rtol=0, atol=1e-15)
    assert _rel(b.normal_force0, ref.P0) <= ROUND_OFF
    for mu, speed in CASES:
        assert _eig_dev(_eig(b, mu, speed), ref.eigenvalues(mu, speed)) <= ROUND_OFF


@pytest.mark.validation
def test_supplier_pads_found_in_place():
    """Pad.from_modal_data_in_place finds the friction-face nodes (z = +-h/2), the actuation nodes
    inside the footprints (force and supports shared by their trapezoidal areas), the abutment
    nodes (backplate, smallest and largest angle) from the geometry alone: the brake's static
    forces and eigenvalues equal the reference's with those nodes and shares. Expected: the second
    implementation."""
    a = np.array([0.092, 0.122]) / 0.214  # inboard piston nodes 1, 4: shares ~ r (same w_r, w_theta)
    ref, _, _ = B.pair(supplier=True, inboard_load=([1, 4], a))
    out = ref.pads[0]
    fingers = tuple((0.125, float(np.arctan2(y, x)), 0.005) for x, y in out.pos[out.load_nodes, :2])
    sups = [PadSupport(fingers, 2e8, 2e7, 2e7), PadSupport(((0.107, 0.36, 0.02),), 2e8, 2e7, 2e7)]
    pads = [
        Pad.from_modal_data_in_place(B.free_modal_data(p, nm), p.face, B.H, 0.015, sp, name=nm)
        for p, sp, nm in zip(ref.pads, sups, ("out", "in"))
    ]
    np.testing.assert_allclose(pads[1].link_weights, a, rtol=1e-12)
    b = DiscBrake(B.package_disc(ref.disc), pads, B.contact(), B.LOAD, ConstantSpeed(B.RPM_DRIVE), True, True)
    np.testing.assert_allclose(b.areas, ref.areas, rtol=1e-12)
    assert _rel(b.normal_force0, ref.P0) <= ROUND_OFF
    for mu, speed in CASES:
        assert _eig_dev(_eig(b, mu, speed), ref.eigenvalues(mu, speed)) <= ROUND_OFF


def _symmetric_brake(mu):
    """Mirror-image pads (same grid, actuation, springs) on the two faces, no damping anywhere."""
    coef = dict(B.COEF, cn_hat=0.0, ct_hat=0.0)
    rd = B.ref_disc(zeta=0.0)
    pads = [
        R.lattice_pad(
            f,
            [0.09, 0.125],
            0.3 + np.array([-0.35, 0.0, 0.35]),
            f * B.H / 2,
            0.015,
            [1, 4],
            [0.5, 0.5],
            zeta=0.0,
            m_back=0.3,
        )
        for f in (1, -1)
    ]
    return DiscBrake(
        B.package_disc(rd),
        [B.pad_from_ref(p, nm)[0] for p, nm in zip(pads, ("out", "in"))],
        B.contact(mu, coef),
        B.LOAD,
        ConstantSpeed(B.RPM_DRIVE),
        True,
        True,
    )


@pytest.mark.validation
def test_symmetric_pads_without_friction_are_conservative():
    """(a) Mirror-image pads, mu = 0, no damping: K + K_c is symmetric (a potential: springs only),
    at rest and rotating (the disc's J = -n^2 Omega^2 is diagonal, E = 2 Omega G skew); the
    eigenvalues are purely imaginary (a conservative gyroscopic system with positive definite
    stiffness); with mu = 0.5 the friction makes K non-symmetric, by mu (Vt^T k_n Wn)
    antisymmetrised. Expected: Lagrange's equations (energy of the springs), Thomson-Tait."""
    b = _symmetric_brake(0.0)
    for speed in (0.0, 150.0):
        _, C, K = b.linear_matrices(0.0, speed)
        assert _rel(K, K.T) <= ROUND_OFF and np.abs(C + C.T).max() <= ROUND_OFF * max(np.abs(C).max(), 1.0)
        assert np.all(np.linalg.eigvalsh(0.5 * (K + K.T)) > 0)
        lam = _eig(b, 0.0, speed)
        assert np.max(np.abs(lam.real)) <= ROUND_OFF * np.abs(lam).max()
    b = _symmetric_brake(0.5)
    _, _, K = b.linear_matrices(0.5, 0.0)
    kn = b.linear_coefficients()[0]
    skew = 0.5 * 0.5 * (b.Vt.T @ (kn[:, None] * b.Wn) - b.Wn.T @ (kn[:, None] * b.Vt))
    assert _rel(0.5 * (K - K.T), skew) <= ROUND_OFF and np.abs(skew).max() > 1e-3 * np.abs(K).max()


@pytest.mark.validation
def test_mirrored_brake_gives_the_same_eigenvalues():
    """(b) The brake mirrored in the disc's mid-plane: the outboard pad becomes the inboard one
    (u_z -> -u_z, faces swapped) on the mirrored disc (w -> -w; the thickness rotation
    -(z/r) dw/dtheta keeps its sign at the mirrored face): same eigenvalues, at rest and rotating,
    the sliding direction unchanged. A sign slip on one face's normal or tangential row would break
    it. Expected: mirror symmetry of the physical problem."""
    _, b0, _ = B.pair()
    _, bm, _ = B.pair(mirror=True)
    assert bm.pads[0].face == -1 and bm.pads[1].face == 1
    np.testing.assert_allclose(bm.normal_force0, b0.normal_force0, rtol=1e-12)
    for mu, speed in CASES + ((0.9, 200.0),):
        assert _eig_dev(_eig(bm, mu, speed), _eig(b0, mu, speed)) <= ROUND_OFF


@pytest.mark.validation
@pytest.mark.parametrize("variant", ["grounded", "caliper", "supplier"])
def test_clamp_balance_and_friction_torque(variant):
    """(c) Static clamp F = 2 kN with static friction mu = 0.4: the nodal normal forces of each face
    sum to F (the supports, links and caliper carry no static load); without tangential contact
    springs the abutments hold the friction: their reaction moment about the disc axis, from the
    package's static state mapped to the physical pads (x0 = T q0), equals minus the friction torque
    mu F (r_eff,out + r_eff,in), r_eff = sum P_h r_h / F per face, and their in-plane force minus
    the vector sum of mu P_h e_theta(theta_h). Expected: the pads' equilibrium (force along the axis,
    in the plane, moment about the axis)."""
    kw = {"grounded": {}, "caliper": {"caliper": True}, "supplier": {"supplier": True}}[variant]
    coef = dict(B.COEF, kt_hat=0.0, ct_hat=0.0)
    ref, b, T = B.pair(coef=coef, **kw)
    for k in range(2):
        assert b.normal_force0[b.node_pad == k].sum() == pytest.approx(B.LOAD, rel=1e-12)
    r_eff = [b.normal_force0[b.node_pad == k] @ b.radii[b.node_pad == k] / B.LOAD for k in range(2)]
    assert 0.09 < min(r_eff) and max(r_eff) < 0.125
    torque = B.MU * B.LOAD * sum(r_eff)
    x0 = ref.x0 if T is None else T @ b.q0
    reactions = ref.abutment_reactions(x0)
    assert -sum(m for _, m in reactions) == pytest.approx(torque, rel=1e-10)
    for k, (force, _) in enumerate(reactions):  # in-plane: the friction forces along each node's e_theta
        rows = b.node_pad == k
        th = b.angles[rows]
        friction = B.MU * b.normal_force0[rows] @ np.stack([-np.sin(th), np.cos(th)], 1)
        np.testing.assert_allclose(-force[:2], friction, rtol=1e-10, atol=1e-10 * np.abs(friction).max())


@pytest.mark.validation
def test_disc_turning_backwards():
    """A disc turning backwards (Omega < 0, the thesis friction law, odd in V): the friction of the
    sliding equilibrium is mu(V = -1) = -mu(V = 1), so the static state is an equilibrium of the
    brake's own right-hand side (eq. 5.3: V = (Omega r + s') / V0 = -1 at rest in the pads) and the
    abutments' moment reverses: it equals +mu(1) F (r_eff,out + r_eff,in); the static forces equal
    the reference's. Expected: eq. 5.4-5.5 with V = -1, the pads' moment balance, the second
    implementation."""
    law = ThesisFriction()
    mu_back = float(law.mu(np.array(-1.0)))
    assert mu_back == pytest.approx(-float(law.mu(np.array(1.0))), rel=1e-12)
    coef = dict(B.COEF, kt_hat=0.0, ct_hat=0.0, slope=0.0)
    ref, b, T = B.pair(mu=mu_back, law=law, coef=coef, drive_rpm=-B.RPM_DRIVE)
    assert b.drive.speed(0.0) < 0 and b.static_mu == mu_back
    assert _rel(b.normal_force0, ref.P0) <= ROUND_OFF
    x0 = np.r_[b.q0, np.zeros(b.n)]
    M, _, K = b.structural_matrices(0.0)
    assert np.abs(b.rhs(0.0, x0)).max() <= ROUND_OFF * np.abs(np.linalg.solve(M, K @ b.q0)).max()
    r_eff = sum(b.normal_force0[b.node_pad == k] @ b.radii[b.node_pad == k] / B.LOAD for k in range(2))
    moment = sum(m for _, m in ref.abutment_reactions(T @ b.q0))
    assert moment == pytest.approx(-mu_back * B.LOAD * r_eff, rel=1e-10)


@pytest.mark.validation
def test_reversed_drive_is_the_reflected_brake():
    """Reflecting the whole brake theta -> -theta (pads at -theta, the disc's sine modes change sign)
    turns the disc backwards and the friction with it: the reflected brake with Omega < 0 and
    mu(V = -1) = -mu(1) (eq. 5.4-5.5, V = -1) has the original's static forces (node by node,
    mirrored) and eigenvalues, with and without the friction slope, and its CEA (friction along
    the sliding direction) gives the original's modes. Expected: reflection symmetry."""
    from brakesqueal.analysis.disc_brake import brake_cea

    law = ThesisFriction()
    mu1 = float(law.mu(np.array(1.0)))
    _, b0, _ = B.pair(mu=mu1, law=law, inboard_load=([1, 4], [0.5, 0.5]))
    _, br, _ = B.pair(mu=-mu1, law=law, inboard_load=([1, 4], [0.5, 0.5]), reflect=True, drive_rpm=-B.RPM_DRIVE)
    mirror = np.r_[np.arange(6).reshape(2, 3)[:, ::-1].ravel(), 6 + np.arange(6).reshape(2, 3)[:, ::-1].ravel()]
    np.testing.assert_allclose(br.angles[mirror], -b0.angles, rtol=1e-15)
    np.testing.assert_allclose(br.normal_force0[mirror], b0.normal_force0, rtol=1e-10)
    om = b0.drive.speed(0.0)
    for slope in (False, True):
        lr = np.linalg.eigvals(_first_order(*br.linear_matrices(-mu1, -om, slope)))
        assert _eig_dev(lr, np.linalg.eigvals(_first_order(*b0.linear_matrices(mu1, om, slope)))) <= ROUND_OFF
    c0, cr = brake_cea(b0, 0.5), brake_cea(br, 0.5)
    f0, fr = ([(m["frequency_hz"], m["real_part_per_s"]) for m in c["modes"]] for c in (c0, cr))
    np.testing.assert_allclose(np.array(fr), np.array(f0), rtol=1e-9, atol=1e-9 * np.abs(np.array(f0)).max())


@pytest.mark.validation
def test_rotated_pads_on_a_tuned_disc():
    """(d) Both pads turned by 0.7 rad on a tuned disc (every n >= 1 mode with its partner: the disc
    is axisymmetric): the same eigenvalues at rest and rotating, and the same static forces; on a
    mistuned disc the pads and the mass turned together give the same eigenvalues, the pads alone
    do not. Expected: axisymmetry of the tuned disc (eqs. 2.4-2.8), rotation of the whole brake."""
    _, b0, _ = B.pair()
    _, br, _ = B.pair(rotate=0.7)
    np.testing.assert_allclose(br.normal_force0, b0.normal_force0, rtol=1e-12)
    for mu, speed in CASES + ((0.9, 200.0),):
        assert _eig_dev(_eig(br, mu, speed), _eig(b0, mu, speed)) <= ROUND_OFF
    rd = B.ref_disc()
    mass = lambda a: (MistuningMass(0.3, 0.12, a),)  # noqa: E731
    m0 = b0.with_changes(disc=B.package_disc(rd, mass(2.0)))
    m1 = br.with_changes(disc=B.package_disc(rd, mass(2.7)))
    m2 = br.with_changes(disc=B.package_disc(rd, mass(2.0)))
    l0 = _eig(m0, 0.4, 0.0)
    assert _eig_dev(_eig(m1, 0.4, 0.0), l0) <= ROUND_OFF
    assert _eig_dev(_eig(m2, 0.4, 0.0), l0) > 1e-6


@pytest.mark.validation
def test_plate_thickness_rotation_on_both_faces():
    """The Kirchhoff plate's surface theta-displacement (Disc.from_plate) is u_theta = -(z/r) dw/dtheta
    at z = +h/2 (the brake's outboard face; the inboard face sees its negative, DiscBrake's face
    sign): checked against a central difference of the normal shapes in theta at points off theta = 0.
    Expected: Kirchhoff kinematics u = -z grad w."""
    plate = AnnularPlate(0.15, 0.06, 0.012, 125e9, 7200.0, 0.28)
    disc = Disc.from_plate(plate, 6000.0)
    assert set(disc.n) >= {0, 1, 2, 3}
    r = np.array([0.08, 0.1, 0.13, 0.145])
    th = np.array([0.3, -1.1, 2.0, 2.9])
    d = 1e-5
    dw = (disc.normal_shapes(r, th + d) - disc.normal_shapes(r, th - d)) / (2 * d)
    expect = -(0.5 * plate.thickness / r)[:, None] * dw
    np.testing.assert_allclose(disc.tangential_shapes(r, th), expect, rtol=1e-8, atol=1e-9 * np.abs(expect).max())


@pytest.mark.validation
def test_area_shares_integrate_exactly():
    """Area shares of a non-uniform r x theta face grid (Pad.from_modal_data, trapezoidal): sum_h A_h f_h
    equals the integral of f over the annular sector (dA = r dr dtheta) for f = 1, theta, 1/r,
    theta/r (f r bilinear in r, theta: the product trapezoidal rule is exact) and not for f = r.
    Expected: analytic integrals."""
    radii, angles = np.array([0.09, 0.1, 0.125]), np.array([0.0, 0.2, 0.5, 0.6])
    p = R.lattice_pad(1, radii, angles, B.H / 2, 0.015, [0], [1.0])
    pad = B.pad_from_modal_data(p, "grid")
    r, th, A = pad.node_radius, pad.node_angle, pad.node_area
    ri, ro, t0, t1 = radii[0], radii[-1], angles[0], angles[-1]
    exact = {
        "1": 0.5 * (ro**2 - ri**2) * (t1 - t0),
        "theta": 0.25 * (ro**2 - ri**2) * (t1**2 - t0**2),
        "1/r": (ro - ri) * (t1 - t0),
        "theta/r": 0.5 * (ro - ri) * (t1**2 - t0**2),
    }
    vals = {"1": A.sum(), "theta": A @ th, "1/r": A @ (1 / r), "theta/r": A @ (th / r)}
    for k in exact:
        assert vals[k] == pytest.approx(exact[k], rel=1e-13), k
    assert abs(A @ r / ((ro**3 - ri**3) / 3 * (t1 - t0)) - 1) > 1e-3


@pytest.mark.validation
@pytest.mark.parametrize("slope", [0.0, B.COEF["slope"]])
@pytest.mark.parametrize("caliper", [False, True])
def test_static_state_is_an_equilibrium_of_the_rhs(caliper, slope):
    """With and without a pressure slope, DiscBrake.rhs vanishes at the static state [q0, 0]
    (friction mu(V = 1) at the drive speed, supports or caliper links unstretched; with the slope
    the law is the tangent law about the static state, P = k_n (delta - delta_off)), the nodal
    forces of that law on each pad sum to the clamp, and its Jacobian there is the linear model at
    the drive speed (the tangent stiffness k_hat_n + slope p0; the law is linear while every node
    stays compressed), whose matrices are the second implementation's. Expected: eq. (5.3) with
    constant mu, linearised (central differences of a linear function: round-off only); the
    pads' force balance; the second implementation."""
    ref, b, T = B.pair(coef=dict(B.COEF, slope=slope), caliper=caliper)
    n = b.n
    assert (b.normal_offset is None) == (slope == 0.0)
    x0 = np.r_[b.q0, np.zeros(n)]
    M, C, K = b.linear_matrices(B.MU, b.drive.speed(0.0))
    assert np.abs(b.rhs(0.0, x0)).max() <= ROUND_OFF * np.abs(np.linalg.solve(M, K @ b.q0)).max()
    zero = np.zeros(b.n_nodes)
    P = b.force_law.forces(b.drive.speed(0.0), b.Wn @ b.q0, zero, b.Vt @ b.q0, zero)[0]
    for k in range(len(b.pads)):
        assert P[b.node_pad == k].sum() == pytest.approx(B.LOAD, rel=ROUND_OFF)
    for a, m in zip(ref.linear_matrices(B.MU, b.drive.speed(0.0)), (M, C, K)):
        assert _rel(m, T.T @ a @ T) <= ROUND_OFF
    step = np.r_[np.full(n, 1e-4 * np.abs(b.q0).max()), np.full(n, np.abs(b.q0).max())]
    J = np.column_stack(
        [(b.rhs(0.0, x0 + s * e) - b.rhs(0.0, x0 - s * e)) / (2 * s) for s, e in zip(step, np.eye(2 * n))]
    )
    assert _rel(J[n:, :n], -np.linalg.solve(M, K)) <= 1e-10
    assert _rel(J[n:, n:], -np.linalg.solve(M, C)) <= 1e-10
