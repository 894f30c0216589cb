"""The exponential solver (compiled kernel, assembly/stepper.py) against independent references:
the Python friction laws (second implementation), scipy's solve_ivp on the same ODE (eq. 5.3)
on short windows (tuned from rest, mistuned at speed, a speed ramp), the exact solution of the
linear model (constant friction: the system is linear and its matrix exponential is exact),
the energy balance of the nonlinear model and the linearised growth rate (CEA, eq. 4.18)."""

from dataclasses import replace

import numpy as np
import pytest
from scipy import linalg

from brakesqueal.assembly.kernel import LAW_IDS, load_kernel
from brakesqueal.assembly.monolithic import SimulationOptions, simulate
from brakesqueal.assembly.stepper import PinOnDiscStepper, StepperOptions
from brakesqueal.components.drive import SpeedProfile
from brakesqueal.components.friction import FRICTION_LAWS, StribeckFriction
from brakesqueal.scenario import MistuningSpec

pytestmark = pytest.mark.validation

# tight scipy reference (LSODA + analytic Jacobian, rtol 1e-8): on each window below it differs from
# rtol 1e-10 by at most 5.4e-7 of the disc-velocity peak (tuned from rest 7e-9, separation 5.4e-7,
# mistuned 1.0e-7, speed ramp 3.3e-7; measured 2026-12-16), 500x below the tightest tolerance here
_REF = dict(solver="scipy", method="LSODA", rtol=1e-8, atol_displacement=1e-16, atol_velocity=1e-13, progress=False)


def _disc_velocity(system, qd):
    return qd[:, : system.nd] @ system.phi_dn[system.centre]


def _exponential(system, stop, fs=100e3, **kw):
    opts = SimulationOptions(
        stop_time=stop, sample_rate=fs, solver="exponential", progress=False, chunks=4, exponential=StepperOptions(**kw)
    )
    return simulate(system, opts)


def test_kernel_friction_laws_equal_the_python_laws():
    """mu(V) and dmu/dV of the five laws in C equal components.friction (the second
    implementation) to round-off, over both sliding directions and the steep region near V = 0."""
    lib = load_kernel()
    import ctypes

    ptr = ctypes.POINTER(ctypes.c_double)
    v = np.concatenate([-np.logspace(-7, 1, 200)[::-1], [0.0], np.logspace(-7, 1, 200)])
    laws = [cls() for cls in FRICTION_LAWS.values()] + [StribeckFriction(viscous_coefficient=0.01, exponent=1.5)]
    for law in laws:
        ident, names = LAW_IDS[law.name]
        p = np.array([getattr(law, k) for k in names], float)
        mu, dmu = np.empty_like(v), np.empty_like(v)
        lib.bs_friction(
            ident, p.ctypes.data_as(ptr), v.size, v.ctypes.data_as(ptr), mu.ctypes.data_as(ptr), dmu.ctypes.data_as(ptr)
        )
        np.testing.assert_allclose(mu, law.mu(v), rtol=1e-12, atol=1e-15, err_msg=law.name)
        np.testing.assert_allclose(dmu, law.dmu(v), rtol=1e-10, atol=1e-12 * np.abs(law.dmu(v)).max(), err_msg=law.name)


def test_tuned_start_from_rest_matches_scipy(fig55_system):
    """Default scenario (Fig. 5.5) from the static equilibrium at rest, first 5 ms: the start
    transient, where the pin tip twice reaches the disc speed (stick-like events, the stiffest
    part of the run). Disc velocity at the contact within 0.1 % of its peak of the reference;
    measured 2e-5 (h0 = 10 us, default tolerances)."""
    s = fig55_system
    ref = simulate(s, SimulationOptions(stop_time=0.005, sample_rate=100e3, chunks=5, **_REF))
    expo = _exponential(s, 0.005)
    v, vr = _disc_velocity(s, expo.qd), _disc_velocity(s, ref.qd)
    assert np.max(np.abs(v - vr)) < 1e-3 * np.max(np.abs(vr))
    assert expo.solver_stats["steps"] > 0


def test_mistuned_disc_at_speed_matches_scipy(fig55_scenario):
    """A 40 g rim mass (Sec. 5.4.2) on a disc turning at 300 rev/min, so that the mass moves by
    9 deg in the window and its periodic L(t), P(t), S(t) (Appendix C) all act; sliding start,
    5 ms. The kernel carries the mass as a point force at the moving point; scipy solves
    (I + L(t)) q'' = ... . Measured disc-velocity error / peak: 3.1e-3 at the default steps
    (10 us), 7.7e-4 at 5 us, 1.9e-4 at 2.5 us: second order (FOH of the mass forces), so the
    test checks the order and the error at 2.5 us."""
    sc = replace(
        fig55_scenario,
        drive=replace(fig55_scenario.drive, speed_rpm=300.0),
        disc=replace(fig55_scenario.disc, mistuning=(MistuningSpec(0.040, 0.150, 180.0),), max_frequency=8000.0),
        pin=replace(fig55_scenario.pin, max_frequency=8000.0),
    )
    s = sc.build_system()
    x0 = s.sliding_initial_state(1e-2)
    ref = simulate(s, SimulationOptions(stop_time=0.005, sample_rate=100e3, chunks=5, **_REF), x0)
    vr = _disc_velocity(s, ref.qd)
    errs = []
    for h in (5e-6, 2.5e-6):
        expo = simulate(
            s,
            SimulationOptions(
                stop_time=0.005,
                sample_rate=100e3,
                solver="exponential",
                progress=False,
                exponential=StepperOptions(max_step=h, rtol=1e-3, atol=1e-3),
            ),
            x0,
        )
        errs.append(np.max(np.abs(_disc_velocity(s, expo.qd) - vr)) / np.max(np.abs(vr)))
    assert 3.5 < errs[0] / errs[1] < 4.5, errs
    assert errs[1] < 3e-4, errs


def test_speed_ramp_matches_scipy(fig55_scenario):
    """Drive ramp 4 -> 60 rev/min in 4 ms (Omega_dot = 1.5e3 rad/s^2: the propagators are
    rebuilt as the speed moves, with the rotation residual in between); 5 ms from the sliding
    state, steps of 5 us (at the default 10 us the error is 1.1e-3 of the peak, second order).
    Disc velocity within 0.1 % of its peak."""
    sc = replace(fig55_scenario, drive=replace(fig55_scenario.drive, profile=((0.0, 4.0), (0.004, 60.0))))
    s = sc.build_system()
    assert isinstance(s.drive, SpeedProfile)
    x0 = s.sliding_initial_state(1e-2)
    ref = simulate(s, SimulationOptions(stop_time=0.005, sample_rate=100e3, chunks=5, **_REF), x0)
    expo = simulate(
        s,
        SimulationOptions(
            stop_time=0.005,
            sample_rate=100e3,
            solver="exponential",
            progress=False,
            exponential=StepperOptions(max_step=5e-6, rtol=1e-3, atol=1e-3),
        ),
        x0,
    )
    v, vr = _disc_velocity(s, expo.qd), _disc_velocity(s, ref.qd)
    assert np.max(np.abs(v - vr)) < 1e-3 * np.max(np.abs(vr))


def _linear_exact(s, mu, x0, t):
    """x(t) of M q'' + C q' + K q = f_load (eq. 4.18 with the static load) by the matrix
    exponential of the augmented affine system."""
    M, C, K = s.linear_matrices(mu, speed=s.drive.speed(0.0))
    n = s.n
    A = np.zeros((2 * n + 1, 2 * n + 1))
    A[:n, n : 2 * n] = np.eye(n)
    A[n : 2 * n, :n] = -K
    A[n : 2 * n, n : 2 * n] = -C
    A[n : 2 * n, -1] = s.f_load
    return linalg.expm(A * t) @ np.append(x0, 1.0)


def test_second_order_on_the_linear_model(fig55_scenario):
    """Constant friction mu = 0.15 (Amontons, the linear model of eq. 4.18 with rotation):
    fixed steps (one level, no error control) against the exact matrix exponential after
    2 ms from a perturbed sliding state. The FOH treatment of the friction force is the
    trapezoidal rule on it: error ~ h^2, i.e. / 4 per halving of the step."""
    sc = replace(
        fig55_scenario, contact=replace(fig55_scenario.contact, friction_law="constant", friction={"coefficient": 0.15})
    )
    s = sc.build_system()
    x0 = s.sliding_initial_state(1e-2)
    T = 0.002
    exact = _linear_exact(s, 0.15, x0, T)[:-1]
    errs = []
    for h in (4e-6, 2e-6, 1e-6):
        st = PinOnDiscStepper(s, StepperOptions(max_step=h, levels=1, rtol=1e9))
        st.set_state(x0)
        st.advance(T)
        errs.append(np.max(np.abs(st.x - exact)) / np.max(np.abs(exact[s.n :])))
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all((ratios > 3.8) & (ratios < 4.2)), (errs, ratios)
    assert errs[-1] < 1e-4


def test_energy_balance(fig55_system):
    """Tuned disc, constant speed, from the sliding state through 20 ms of build-up: the change
    of mechanical energy equals the work of friction minus the dissipation, integrated over
    the samples (Simpson); PinOnDisc.energy / power are written independently of the kernel."""
    from scipy.integrate import simpson

    s = fig55_system
    x0 = s.sliding_initial_state(1e-2)
    res = simulate(
        s,
        SimulationOptions(
            stop_time=0.02,
            sample_rate=400e3,
            solver="exponential",
            progress=False,
        ),
        x0,
    )
    E, p = s.energy(res.q, res.qd), s.power(res.t, res.q, res.qd)
    work = simpson(p[:, 0] - p[:, 1], x=res.t)
    assert E[-1] - E[0] == pytest.approx(work, rel=2e-3, abs=1e-3 * simpson(np.abs(p[:, 0]), x=res.t))


def test_build_up_at_the_linearised_rate(fig55_system):
    """From the steady sliding equilibrium the unstable mode grows at Re(lambda) of the linear
    model at mu(V = 1) (CEA, eq. 4.18 with rotation): within 5 %; the envelope of the
    disc velocity is fitted over 0.02-0.08 s, before the limit cycle."""
    s = fig55_system
    mu0 = float(s.contact.friction.mu(np.array(1.0)))
    lam, _ = s.eigenvalues(mu0, speed=s.drive.speed(0.0))
    rate = lam.real.max()
    x0 = s.sliding_initial_state(1e-4)
    res = simulate(
        s,
        SimulationOptions(
            stop_time=0.08,
            sample_rate=50e3,
            solver="exponential",
            progress=False,
        ),
        x0,
    )
    v = _disc_velocity(s, res.qd)
    win = int(1.0 / 2645.0 * 50e3) * 2
    t_pk, a_pk = [], []
    for k in range(0, v.size - win, win):
        i = k + int(np.argmax(np.abs(v[k : k + win])))
        t_pk.append(res.t[i]), a_pk.append(abs(v[i]))
    t_pk, a_pk = np.array(t_pk), np.array(a_pk)
    sel = (t_pk > 0.02) & (t_pk < 0.08)
    fit = np.polyfit(t_pk[sel], np.log(a_pk[sel]), 1)[0]
    assert fit == pytest.approx(rate, rel=0.05)


def test_separation_and_landing_match_scipy(fig55_system):
    """Unilateral contact (ContactLine.unilateral): the disc surface is kicked away from the pin
    at 1 m/s from the static equilibrium, the pin loses contact, flies and lands again with
    impacts (and bounces off again), within 2 ms. Against scipy on the same unilateral law (PinOnDisc.rhs / jacobian):
    disc velocity at the contact within 0.5 % of its peak, nodes in contact identical at all
    but a few samples next to the switching instants."""
    s = fig55_system
    assert s.contact.unilateral
    x0 = np.concatenate([s.static_equilibrium(), np.zeros(s.n)])
    row = s.phi_dn[s.centre]
    x0[s.n : s.n + s.nd] = -1.0 * row / (row @ row)
    ref = simulate(s, SimulationOptions(stop_time=0.002, sample_rate=200e3, chunks=4, **_REF), x0)
    expo = simulate(s, SimulationOptions(stop_time=0.002, sample_rate=200e3, solver="exponential", progress=False), x0)
    on_ref, on = ref.channels["nodes_in_contact"], expo.channels["nodes_in_contact"]
    off = int(np.argmax(on_ref == 0))
    assert on_ref.min() == 0 and np.any(on_ref[off:] > 0)  # the pin left the disc and landed again
    assert np.sum(on != on_ref) <= 6
    v, vr = _disc_velocity(s, expo.qd), _disc_velocity(s, ref.qd)
    assert np.max(np.abs(v - vr)) < 5e-3 * np.max(np.abs(vr))
    assert expo.separation_modelled and expo.contact_lost


def test_low_rank_contact_solve_equals_the_full_solve(fig55_system):
    """The 13 friction forces reach the modes only through Vt^T, of rank 2 for the thesis pin
    (its two tangential modes, frequencies_y: the tip translates and rocks), so in full contact
    the kernel solves the end-of-step equations for the two combinations Ur^T z
    (StepperOptions.low_rank). Over the 5 ms start from rest (stick-like events) it gives the
    full 26-unknown solve's result to the Newton tolerance: disc velocity within 1e-5 of the
    peak (measured 7.8e-7), with fewer Newton iterations (measured 1678 against 2713: a fresh
    2 x 2 Jacobian every iteration instead of the chord iterations). With mistuning masses their
    forces are unknowns of the reduced solve too (checked against scipy by
    test_mistuned_disc_at_speed_matches_scipy)."""
    s = fig55_system
    assert np.linalg.matrix_rank(s.Vt) == 2
    low, full = _exponential(s, 0.005), _exponential(s, 0.005, low_rank=False)
    v, vf = _disc_velocity(s, low.qd), _disc_velocity(s, full.qd)
    assert np.max(np.abs(v - vf)) < 1e-5 * np.max(np.abs(vf))
    assert low.solver_stats["steps"] == full.solver_stats["steps"]
    assert low.solver_stats["newton_iterations"] < 0.8 * full.solver_stats["newton_iterations"]


def test_modal_step_equals_the_physical_step(fig55_system):
    """StepperOptions.modal: the exact linear step in the real eigenbasis of A (x = T xi,
    block-diagonal Phi) is the same step. From rest (5 ms) and then, stepper by stepper,
    at constant speed (modal steps) and over a speed ramp (physical steps, the rotation
    residual needs x) with a state round trip in between: within 1e-9 of the peak of the
    physical run's (measured 1.3e-11 from rest, 1.2e-10 over the mixed run: rounding times
    cond(T) = 1.3e5)."""
    s = fig55_system
    modal, plain = _exponential(s, 0.005), _exponential(s, 0.005, modal=False)
    v, vp = _disc_velocity(s, modal.qd), _disc_velocity(s, plain.qd)
    assert np.max(np.abs(v - vp)) < 1e-9 * np.max(np.abs(vp))
    om, x0 = s.drive.speed(0.0), s.sliding_initial_state(1e-2)
    runs = []
    for opts in (StepperOptions(), StepperOptions(modal=False)):
        st = PinOnDiscStepper(s, opts)
        assert st.model.modal == int(opts.modal)
        st.set_state(x0)
        st.advance(1e-3, om, s.static_load)
        blob = st.get_state()
        st.advance(1e-3, 1.1 * om, s.static_load)
        st.restore(blob)
        st.advance(1e-3, 1.1 * om, s.static_load)
        runs.append(st.x)
    assert np.max(np.abs(runs[0] - runs[1])) < 1e-9 * np.max(np.abs(runs[1]))


def test_linear_start_gives_the_same_solution_with_fewer_iterations(fig55_system):
    """StepperOptions.linear_start: the reduced Newton starts from one Newton step of this step's
    equations with the friction law replaced by its tangent at the last solution (no law
    evaluation) instead of the linear extrapolation of the forces. The equations and their
    tolerance are unchanged, so the 5 ms start from rest (stick-like events) must give the
    extrapolated start's result to the Newton tolerance: disc velocity within 1e-5 of the peak
    (the bound of test_low_rank_contact_solve_equals_the_full_solve; measured 7.4e-7), with at
    least 10 % fewer Newton iterations (measured 1312 against 1678 here; over 50 ms of the limit
    cycle 4.32 -> 2.87 a step)."""
    s = fig55_system
    lin, ext = _exponential(s, 0.005), _exponential(s, 0.005, linear_start=False)
    v, ve = _disc_velocity(s, lin.qd), _disc_velocity(s, ext.qd)
    assert np.max(np.abs(v - ve)) < 1e-5 * np.max(np.abs(ve))
    assert lin.solver_stats["newton_iterations"] < 0.9 * ext.solver_stats["newton_iterations"]


def test_factored_contact_outputs_reproduce_wn_and_vt(fig55_system):
    """The modal form's outputs through W = U R (modal_form.factor_rows): the thesis pin's Wn
    (13 nodes) needs 9 directions, Vt 2 (rank 2: the tip translates and rocks), and U R equals
    W to rounding (the singular values dropped are below 1e-14 of the largest: 1.8e-15 and
    less for Wn); U orthonormal. The kernel's modal step with them equals the physical step
    (test_modal_step_equals_the_physical_step)."""
    from brakesqueal.assembly.modal_form import factor_rows

    s = fig55_system
    for W, rank in ((s.Wn, 9), (s.Vt, 2)):
        U, R = factor_rows(W)
        assert U.shape == (W.shape[0], rank)
        assert np.max(np.abs(U @ R - W)) < 1e-14 * np.max(np.abs(W)) * W.shape[0]
        assert np.allclose(U.T @ U, np.eye(rank), atol=1e-14)
    st = PinOnDiscStepper(s, StepperOptions())
    assert (st.model.rank_normal, st.model.rank_tangential) == (9, 2)
