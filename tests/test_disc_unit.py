"""The disc unit's step for a mistuned disc and a changing speed (components/fmu_units.py,
DiscUnit.step: the tuned disc's exact step with the mistuning and speed change as an implicit,
linear-over-the-step modal force) against an independent integration of the same equations,
M(t) q'' + C(t) q' + K(t) q = F u(t) (eqs. 2.5-2.8, C.5-C.7), by scipy's DOP853 at rtol 1e-12."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from brakesqueal.components.disc import MistuningMass
from brakesqueal.components.fmu_units import DiscUnit

pytestmark = pytest.mark.validation


def _unit(fig55_system, masses):
    d = fig55_system.disc.with_masses(masses)
    return DiscUnit(d, fig55_system.radii, fig55_system.disc_tangential_coupling)


def _inputs(unit, steps, h, seed=3):
    """Nodal forces linear over each step (FOH), continuous: values at the step ends."""
    rng = np.random.default_rng(seed)
    m = 2 * unit.nc
    t = np.arange(steps + 1) * h
    return np.outer(np.sin(2 * np.pi * 2600 * t), rng.normal(size=m)) + 0.3 * rng.normal(size=(steps + 1, m))


def _drive(t, speed, acc):
    return speed + acc * t, acc, speed * t + 0.5 * acc * t * t


def _run(unit, U, h, speed, acc):
    unit.x = np.zeros(2 * unit.n)
    for k in range(len(U) - 1):
        unit.step(k * h, h, U[k], (U[k + 1] - U[k]) / h, *_drive(k * h, speed, acc))
    return unit.x.copy()


def _reference(unit, U, h, speed, acc):
    """DOP853 step by step (the forces' slope changes at each step end), rtol 1e-13."""
    n, F, disc = unit.n, unit._F, unit.disc
    x = np.zeros(2 * n)
    for k in range(len(U) - 1):

        def rhs(t, x, k=k):
            u = U[k] + (t - k * h) / h * (U[k + 1] - U[k])
            M, C, K = disc.structural_matrices(*_drive(t, speed, acc))
            return np.concatenate([x[n:], np.linalg.solve(M, F @ u - C @ x[n:] - K @ x[:n])])

        x = solve_ivp(rhs, (k * h, (k + 1) * h), x, method="DOP853", rtol=1e-13, atol=1e-18).y[:, -1]
    return x


_ONE = (MistuningMass(mass=0.040, radius=0.150, angle=np.pi),)
_TWELVE = tuple(
    MistuningMass(mass=0.025 + 0.001 * (i % 2), radius=0.150, angle=np.radians(30.0 * i)) for i in range(12)
)


@pytest.mark.parametrize(
    "masses, rpm, acc, bound",
    [
        (_ONE, 4.0, 0.0, 1e-6),
        (_ONE, 300.0, 50.0, 1e-4),
        pytest.param(_TWELVE, 300.0, 50.0, 1e-4, marks=pytest.mark.slow),
    ],
    ids=["40g_4rpm", "40g_300rpm_accelerating", "twelve_25_26g_300rpm_accelerating"],
)
def test_mistuned_disc_step_matches_dop853(fig55_system, masses, rpm, acc, bound):
    """1 ms at 10 us steps under random FOH nodal forces exciting every mode (to 20 kHz):
    the state against DOP853, relative to its largest entry. The method is second order in
    the change of M, C, K over a step (error ~ h^2 |dR/dt|, R growing with the speed and the
    modes' omega^2): measured 3.5e-5 at 300 rev/min accelerating at 50 rad/s^2 (the frozen
    disc rebuilt every step), ratio 3.9 when the step is halved; at the thesis' 4 rev/min
    3.7e-7 (rebuilt every 1e-5 rad of rotation; the error scales with that tolerance: 4.6e-6
    at 1e-4 rad). DiscUnit replaced DOP853 at rtol 1e-10 (2 orders of magnitude slower)."""
    unit = _unit(fig55_system, masses)
    h, speed = 10e-6, rpm * 2 * np.pi / 60
    U = _inputs(unit, 100, h)
    ref = _reference(unit, U, h, speed, acc)
    scale = np.abs(ref).max()
    e1 = np.abs(_run(unit, U, h, speed, acc) - ref).max() / scale
    print(f"{rpm} rev/min: relative error {e1:.3g} at 10 us")
    assert e1 < bound
    if acc:  # second order: the error falls ~4x when the step is halved
        U2 = np.empty((2 * len(U) - 1, U.shape[1]))
        U2[::2], U2[1::2] = U, 0.5 * (U[:-1] + U[1:])  # the same piecewise-linear force at h / 2
        e2 = np.abs(_run(unit, U2, h / 2, speed, acc) - ref).max() / scale
        print(f"  {e2:.3g} at 5 us, ratio {e1 / e2:.2f}")
        assert e1 / e2 > 3.5
