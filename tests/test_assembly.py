"""Assembled pin-on-disc model: eq. (4.18)-(4.21), statics, Jacobian, energy balance,
build-up against the eigenvalues, loss-of-contact detection."""

from dataclasses import replace

import numpy as np
import pytest
from scipy import linalg
from scipy.integrate import simpson

from brakesqueal.assembly.monolithic import SimulationOptions, simulate
from brakesqueal.assembly.pin_on_disc import PinOnDisc
from brakesqueal.components.drive import SpeedProfile

from _eq418 import contact_terms

pytestmark = pytest.mark.validation


def test_linear_matrices_are_eq_4_18(fig55_scenario):
    """(M, C, K) of the assembly equal I, diag + the sums of k G + k_t H (eq. 4.18) built
    literally from eqs. (4.20)-(4.21) node by node (tests/_eq418.py); checked with tangential stiffness, damping and
    disc tangential coupling switched on so that every term is exercised."""
    sc = replace(
        fig55_scenario,
        contact=replace(fig55_scenario.contact, tangential_stiffness_per_length=4e7, tangential_damping_per_length=1e3),
        disc=replace(fig55_scenario.disc, tangential_coupling=True, max_frequency=6000.0),
        pin=replace(fig55_scenario.pin, max_frequency=6000.0),
    )
    s = sc.build_system()
    mu = 0.15
    M, C, K = s.linear_matrices(mu)
    M0, C0, K0 = s.structural_matrices(speed=0.0)
    Kc, Cc = contact_terms(s, mu, s.kn, s.kt, s.cn, s.ct)
    np.testing.assert_allclose(M, np.eye(s.n), atol=0)
    scale = np.abs(K).max()
    np.testing.assert_allclose(K, K0 - Kc, atol=1e-12 * scale)
    np.testing.assert_allclose(C, C0 - Cc, atol=1e-12 * np.abs(C).max())


def test_static_equilibrium_balances_the_load(fig55_system):
    """At rest (no friction) the pin is held axially only by the contact: sum P cos(alpha) = N."""
    s = fig55_system
    q0 = s.static_equilibrium()
    cs = s.contact_state(0.0, q0, np.zeros_like(q0))
    assert cs.normal_force.sum() * np.cos(s.contact.alpha) == pytest.approx(s.static_load, rel=1e-9)
    assert np.all(cs.normal_force > 0)


@pytest.mark.parametrize("rpm", [4.0, -4.0])
def test_sliding_state_is_an_equilibrium_of_the_rhs(fig55_system, rpm):
    """The sliding initial state without perturbation, [q0, 0], is an equilibrium of PinOnDisc.rhs
    with the disc turning forwards and backwards (there V = (Omega r + s') / V0 = sign(Omega), the
    friction mu(V = -1) = -mu(1) of the thesis law, odd in V). Expected: eqs. (5.3)-(5.4) at rest
    in the pin (round-off of K q0)."""
    s0 = fig55_system
    s = PinOnDisc(
        s0.disc, s0.pin, s0.contact, s0.static_load, SpeedProfile((0.0, 1.0), (rpm, rpm)), s0.disc_tangential_coupling
    )
    x0 = s.sliding_initial_state(0.0)
    _, _, K = s.structural_matrices(speed=s.drive.speed(0.0))
    assert np.all(s.Wn @ x0[: s.n] > 0)
    assert np.abs(s.rhs(0.0, x0)).max() <= 1e-12 * np.abs(K @ x0[: s.n]).max()


def test_jacobian_matches_finite_differences(fig55_system):
    """PinOnDisc.jacobian against central differences of PinOnDisc.rhs near the sliding
    state (second route: the definition of the derivative)."""
    s = fig55_system
    rng = np.random.default_rng(1)
    x = s.sliding_initial_state()
    x = x + np.concatenate([1e-7 * rng.standard_normal(s.n), 2e-3 * rng.standard_normal(s.n)])
    J = s.jacobian(0.01, x)
    Jfd = np.zeros_like(J)
    for k in range(x.size):
        h = 1e-7 * max(abs(x[k]), 1e-6)
        e = np.zeros_like(x)
        e[k] = h
        Jfd[:, k] = (s.rhs(0.01, x + e) - s.rhs(0.01, x - e)) / (2 * h)
    np.testing.assert_allclose(J, Jfd, rtol=1e-4, atol=1e-6 * np.abs(J).max())


def test_energy_balance_of_the_nonlinear_model(fig55_system):
    """Work of friction minus dissipation equals the change of mechanical energy (tuned disc,
    constant speed: E does no work, F + J is symmetric). Window: the first 4 ms from rest, the
    strongest transient of the run; Simpson's rule on 2 MHz samples."""
    s = fig55_system
    opts = SimulationOptions(
        stop_time=0.004,
        sample_rate=2e6,
        rtol=1e-9,
        atol_displacement=1e-16,
        atol_velocity=1e-13,
        chunks=4,
        progress=False,
        solver="scipy",
    )
    r = simulate(s, opts)
    energy, pw = s.energy(r.q, r.qd), s.power(r.t, r.q, r.qd)
    work = simpson(pw[:, 0] - pw[:, 1], x=r.t)
    throughput = simpson(np.abs(pw[:, 0]) + np.abs(pw[:, 1]), x=r.t)
    assert throughput > 0
    assert energy[-1] - energy[0] == pytest.approx(work, abs=1e-4 * throughput)


def test_build_up_grows_at_the_linearised_rate(fig55_scenario):
    """From the sliding equilibrium x0 plus a 10 um/s perturbation, the unstable mode's
    amplitude a(t) = u_L^H (x(t) - x0) (u_L: left eigenvector of the Jacobian at x0, which
    includes rotation and the friction-law slope) grows as exp(Re(lambda) t); and lambda
    lies within 1 % (Re, measured 0.99 %) and 1e-4 (Im, measured 2.0e-5) of the CEA value of
    eq. (4.18), which omits those small terms."""
    s = fig55_scenario.build_system()
    x0 = s.sliding_initial_state(1e-5)
    lam, left = linalg.eig(s.jacobian(0.0, x0), left=True, right=False)
    k = int(np.argmax(lam.real))
    lam_op, u = lam[k], left[:, k]
    mu = float(s.contact.friction.mu(np.array(1.0)))
    lam_cea, _ = s.eigenvalues(mu)
    lam_cea = lam_cea[np.argmax(lam_cea.real)]
    r = simulate(s, SimulationOptions(stop_time=0.04, sample_rate=20e3, chunks=4, progress=False, solver="scipy"), x0)
    a = np.abs((np.hstack([r.q, r.qd]) - x0) @ u.conj())
    sel = r.t > 0.005
    rate = np.polyfit(r.t[sel], np.log(a[sel]), 1)[0]
    assert rate == pytest.approx(lam_op.real, rel=5e-3)
    assert lam_op.real == pytest.approx(lam_cea.real, rel=1e-2)
    assert abs(lam_op.imag) == pytest.approx(abs(lam_cea.imag), rel=1e-4)


def test_loss_of_contact_is_detected(fig55_system):
    """An initial disc velocity whose normal-force swing (k delta') exceeds the preload must
    be reported as loss of contact, at the first sample with a negative nodal force."""
    s = fig55_system
    x0 = np.concatenate([s.static_equilibrium(), np.zeros(s.n)])
    j = s.disc.labels.index("(3,0)c")
    x0[s.n + j] = 0.5  # modal velocity [m/s sqrt(kg)]: ~0.2 m/s at the contact
    r = simulate(s, SimulationOptions(stop_time=5e-4, sample_rate=1e6, chunks=1, progress=False), x0)
    assert r.contact_lost
    first = np.argmax(r.channels["min_node_normal_force"] < 0)
    assert r.contact_lost_time == pytest.approx(r.t[first])
    stopped = simulate(
        s, SimulationOptions(stop_time=5e-4, sample_rate=1e6, chunks=5, progress=False, on_contact_loss="stop"), x0
    )
    assert stopped.t[-1] < 5e-4 - 1e-12


def test_mistuned_fast_path_equals_the_direct_matrices(fig55_system):
    """The right-hand side of a mistuned run adds only the periodic L, P, S (eqs. C.5-C.7)
    to the tuned matrices built once; it must equal the direct assembly at any instant."""
    from brakesqueal.assembly.pin_on_disc import PinOnDisc
    from brakesqueal.components.disc import MistuningMass

    s0 = fig55_system
    masses = [MistuningMass(0.04, 0.15, np.pi), MistuningMass(0.025, 0.1, 0.3)]
    s = PinOnDisc(s0.disc.with_masses(masses), s0.pin, s0.contact, s0.static_load, s0.drive)
    for t in (0.0, 0.37, 2.2):
        M, C, K = s._linear_parts(t)
        M2, C2, K2 = s.structural_matrices(t)
        np.testing.assert_allclose(M, M2, atol=1e-15)
        np.testing.assert_allclose(C, C2, atol=1e-12 * np.abs(C2).max())
        np.testing.assert_allclose(K, K2, atol=1e-12 * np.abs(K2).max())
