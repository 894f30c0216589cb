"""The exponential solver's mistuning-mass columns (assembly/_kernel_mass.c): their Taylor expansions in
the rotation angle against the direct evaluation of the exact formula every step, the state
round trip with the expansions' reference angles in the state, and the modal form with masses."""

from dataclasses import replace

import numpy as np
import pytest

from brakesqueal.assembly.stepper import PinOnDiscStepper, StepperOptions
from brakesqueal.scenario import MistuningSpec

pytestmark = pytest.mark.validation


@pytest.fixture(scope="module")
def mistuned_60rpm(fig55_scenario):
    """The Fig. 5.5 system with the 40 g rim mass of Fig. 5.10 at 60 rev/min: 0.031 rad of
    rotation in 5 ms, ~70 reference angles per step level at the default tolerance, while a
    10 us step (6.3e-5 rad) stays within the expansions' range (dtheta / 2 = 1.1e-4 rad)."""
    sc = replace(
        fig55_scenario,
        drive=replace(fig55_scenario.drive, speed_rpm=60.0),
        disc=replace(fig55_scenario.disc, mistuning=(MistuningSpec(0.040, 0.150, 180.0),)),
    )
    return sc.build_system()


def _run(system, stop=0.005, dt=1e-5, ramp=0.0, **kw):
    """Disc velocity at the contact from the sliding state; speed linear from Omega to
    (1 + ramp) Omega over the run (the angle its integral)."""
    st = PinOnDiscStepper(system, StepperOptions(**kw))
    st.set_state(system.sliding_initial_state(1e-2))
    k = int(round(stop / dt))
    speeds, loads = st.speed * (1.0 + ramp * np.arange(k + 1) / k), np.full(k + 1, st.load)
    angles = st.angle + np.concatenate([[0.0], np.cumsum(0.5 * (speeds[1:] + speeds[:-1]) * dt)])
    X = st.run(dt, speeds, loads, angles)
    return X[:, system.n : system.n + system.nd] @ system.phi_dn[system.centre], st


@pytest.mark.parametrize("modal, ramp", [(True, 0.0), (False, 0.0), (False, 0.5)])
def test_mass_taylor_columns_equal_the_direct_columns(mistuned_60rpm, modal, ramp):
    """mass_taylor_tol bounds the third-order remainder (n_max |d|)^3 / 6 of the expansions
    relative to the columns' scale; 0 evaluates the exact formula at every step's angles. With
    the Newton tolerance at 1e-11 N (so that the iterations do not hide the difference) the disc
    velocity of the expanded columns is within tol of the peak of the direct run's (measured
    1.4e-12 at 1e-9, 2.0e-8 at 1e-5: about 1e-3 tol), and the difference falls with the tolerance
    (1e-5 -> 1e-7: 63x, the remainder's d^3 ~ tol), so the expansion converges to the exact
    columns; same steps and Newton iterations. In the modal form (rotation terms folded in at
    the propagators' speed), the physical one at constant speed, and over a ramp 60 -> 90 rev/min
    in the 5 ms (628 rad/s^2; physical steps, the rotation terms at each step's speed and
    acceleration; 3.7e-12 at 1e-9, 3.1e-8 at 1e-5). Checked that the test sees a wrong sign of
    the acceleration term of a_j . x (its term in a_j^T GeBu, O(h^2), is below what it sees)."""
    s = mistuned_60rpm
    kw = dict(ramp=ramp, newton_tol=1e-11, modal=modal, speed_tolerance=1.0)
    v_direct, st_direct = _run(s, mass_taylor_tol=0.0, **kw)
    peak = np.max(np.abs(v_direct))
    err = {}
    for tol in (1e-5, 1e-7, 1e-9):
        v, st = _run(s, mass_taylor_tol=tol, **kw)
        err[tol] = np.max(np.abs(v - v_direct)) / peak
        assert err[tol] < tol, err
        assert st.stats == st_direct.stats
    assert err[1e-5] > 10 * err[1e-7], err
    assert st_direct.model.modal == int(modal)


def test_mistuned_state_round_trip_is_bit_identical(mistuned_60rpm):
    """The expansions' reference angles are state (get_state / restore); their coefficients are
    recomputed from them where the stepper's work array does not hold them (a fresh stepper, or
    one that has moved on): the restored run equals the uninterrupted one bit for bit."""
    s = mistuned_60rpm
    om, x0 = s.drive.speed(0.0), s.sliding_initial_state(1e-2)
    st = PinOnDiscStepper(s)
    st.set_state(x0)
    st.advance(2e-3, om, s.static_load)
    blob = st.get_state()
    st.advance(2e-3, om, s.static_load)
    straight = st.x
    st.advance(1e-3, om, s.static_load)  # the work array now holds later reference angles
    st.restore(blob)
    st.advance(2e-3, om, s.static_load)
    fresh = PinOnDiscStepper(s)
    fresh.restore(blob)
    fresh.advance(2e-3, om, s.static_load)
    assert np.array_equal(st.x, straight)
    assert np.array_equal(fresh.x, straight)


def test_mistuned_modal_step_equals_the_physical_step(mistuned_60rpm):
    """StepperOptions.modal with masses: the masses' columns in the modal basis (T_inv Ge psi,
    T_inv Gs psi, T^T a with the rotation terms at the propagators' speed). From the sliding state
    over 5 ms at constant speed (modal steps), then stepper by stepper a speed ramp (physical
    steps: the rotation residual needs x; the columns' slots change form) and constant speed
    again: within 1e-9 of the peak of the physical run's (measured 9.2e-11 over the first
    5 ms, 6.8e-11 over the mixed run: rounding times cond(T), as for the tuned disc)."""
    s = mistuned_60rpm
    v_modal, st_modal = _run(s)
    v_plain, st_plain = _run(s, modal=False)
    assert st_modal.model.modal == 1 and st_plain.model.modal == 0
    assert np.max(np.abs(v_modal - v_plain)) < 1e-9 * np.max(np.abs(v_plain))
    assert st_modal.stats == st_plain.stats
    om, x0 = s.drive.speed(0.0), s.sliding_initial_state(1e-2)
    runs = []
    for opts in (StepperOptions(), StepperOptions(modal=False)):
        st = PinOnDiscStepper(s, opts)
        st.set_state(x0)
        st.advance(1e-3, om, s.static_load)
        st.advance(1e-3, 1.1 * om, s.static_load)
        st.advance(1e-3, 1.1 * om, s.static_load)
        runs.append(st.x)
    assert np.max(np.abs(runs[0] - runs[1])) < 1e-9 * np.max(np.abs(runs[1]))
