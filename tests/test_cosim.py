"""Co-simulation: units against the monolithic model, slaves in-process, the FMUs under the
fmpy master against the monolithic and linear references.

Expected values come from a second implementation (the monolithic PinOnDisc right-hand
side and linear model, scipy's solve_ivp for the step), from exact identities (FMU state
round trip, FD of the interface tangent) or from the order of the coupling scheme
(trapezoidal interface: at most second order, measured 1.75; explicit Jacobi with a hold:
first order).
"""
from __future__ import annotations

import importlib
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from brakesqueal.assembly.linear import linear_model
from brakesqueal.assembly.monolithic import SimulationOptions, simulate
from brakesqueal.components.fmu_units import (
    DiscUnit,
    FrictionInterfaceUnit,
    LinearModalUnit,
    PinUnit,
    foh_discretisation,
)
from brakesqueal.cosim.build import slaves_dir
from brakesqueal.cosim.linearize import linear_model_from_fmus, static_state
from brakesqueal.cosim.master import CosimOptions, cosimulate
from brakesqueal.cosim.system import pin_on_disc_system
from brakesqueal.errors import ParameterError

pytestmark = pytest.mark.validation


@pytest.fixture(scope="module")
def units(fig55_system):
    s = fig55_system
    d = DiscUnit(s.disc, s.radii, s.disc_tangential_coupling)
    pts = s.pin.contact_points(s.zeta, s.contact.location, s.contact.inclination_deg)
    return s, d, PinUnit(s.pin, pts, s.contact.alpha), FrictionInterfaceUnit(s.contact, s.pin.depth)


@pytest.fixture(scope="module")
def fmu_paths(private_fmus):
    """The FMUs in the session's private folder (conftest)."""
    return private_fmus


def test_units_reproduce_the_monolithic_right_hand_side(units):
    """Disc + pin + interface units, connected by hand, give PinOnDisc.rhs (eq. 5.3)."""
    s, d, p, c = units
    x = np.random.default_rng(1).normal(size=2 * s.n) * 1e-7
    t, nd, n, nc = 0.01, s.nd, s.n, s.contact.nodes
    ref = s.rhs(t, x)
    d.x = np.concatenate([x[:nd], x[n:n + nd]])
    p.x = np.concatenate([x[nd:n], x[n + nd:]])
    f = c.evaluate(np.concatenate([d.outputs(), p.outputs()]), s.drive.speed(t))["forces"]
    Ad, Bd = d.state_space(s.drive.speed(t))
    Ap, Bp = p.state_space()
    xd = Ad @ d.x + Bd @ f[:2 * nc]
    xp = Ap @ p.x + Bp @ np.concatenate([f[2 * nc:], [s.static_load]])
    mine = np.concatenate([xd[:nd], xp[:s.np_], xd[nd:], xp[s.np_:]])
    assert np.max(np.abs(mine - ref)) <= 1e-12 * np.max(np.abs(ref))


def test_first_order_hold_step_is_exact():
    """Augmented-expm step = solve_ivp of x' = A x + B (u0 + s du) to 1e-10."""
    rng = np.random.default_rng(2)
    A = np.array([[0.0, 1.0], [-(2 * np.pi * 300) ** 2, -20.0]])
    B = np.array([[0.0], [1.0]])
    unit = LinearModalUnit(A, B, "test")
    unit.x = rng.normal(size=2) * 1e-3
    x0 = unit.x.copy()
    u0, du, h = np.array([2.0]), np.array([3e3]), 1e-3
    unit.advance(h, u0, du)
    sol = solve_ivp(lambda s, x: A @ x + B @ (u0 + s * du), (0, h), x0, rtol=1e-12, atol=1e-15)
    assert np.allclose(unit.x, sol.y[:, -1], rtol=1e-9, atol=1e-14)
    Phi, G0, G1 = foh_discretisation(A, B, h)
    assert np.allclose(Phi @ x0 + G0 @ u0 + G1 @ du, unit.x, rtol=1e-14, atol=0)


def test_interface_tangent_equals_finite_differences(units):
    """FrictionInterfaceUnit.jacobian (from mu and P dmu/dV / V0) = central differences."""
    s, d, p, c = units
    rng = np.random.default_rng(3)
    mot = rng.normal(size=8 * s.contact.nodes) * 1e-7
    mot[:13] += 3e-6  # compressed contact
    om = s.drive.speed(0.0)
    ev = c.evaluate(mot, om)
    J = c.jacobian(ev["mu"], ev["friction_damping"])
    Jfd = np.zeros_like(J)
    for j in range(mot.size):
        e = np.zeros_like(mot)
        e[j] = 1e-11
        Jfd[:, j] = (c.evaluate(mot + e, om)["forces"] - c.evaluate(mot - e, om)["forces"]) / 2e-11
    assert np.max(np.abs(J - Jfd)) <= 1e-6 * np.max(np.abs(J))


def _slave(module: str, cls: str):
    path = str(slaves_dir())
    if path not in sys.path:
        sys.path.insert(0, path)
    return getattr(importlib.import_module(module), cls)


def test_disc_slave_state_round_trip_is_bit_identical(fig55_scenario):
    """fmi2Get/SetFMUstate semantics in-process: modal state included, JSON serialization exact."""
    Disc = _slave("disc_fmu", "BrakeDisc")
    s = Disc(instance_name="disc")
    s.enter_initialization_mode()
    s._arrays["q0"][0] = 1e-6
    s._parameters_touched = True
    s.exit_initialization_mode()
    s.speed = 0.4
    s._arrays["f_n"][:] = -7.0
    s.do_step(0.0, 1e-5)
    state = s._get_fmu_state()
    blob = s._fmu_state_to_bytes(state)
    s.do_step(1e-5, 1e-5)
    first = (s._arrays["w"].copy(), s._arrays["q"].copy(), s.unit.x.copy())
    s._set_fmu_state(s._fmu_state_from_bytes(blob))
    s.do_step(1e-5, 1e-5)
    assert np.array_equal(first[0], s._arrays["w"]) and np.array_equal(first[2], s.unit.x)
    assert np.array_equal(first[1], s._arrays["q"])
    assert np.any(first[2] != state["__internal__"]["x"])  # the step did change the state


def test_slave_refuses_bad_parameter_by_variable_name():
    """Documented interface: the slave names the variable, its value and the rule."""
    Pin = _slave("pin_fmu", "BrakePin")
    s = Pin(instance_name="pin")
    s.length = -1.0
    assert "length = -1.0 is invalid" in s._check_parameters()


def test_linear_model_from_fmus_equals_monolithic(fig55_scenario, fig55_system, fmu_paths):
    """Eigenvalues of the FMU-exported, connected linear model equal the
    monolithic linear model's (same scenario, disc rotating, mu = mu(1)) to 1e-6."""
    s = fig55_system
    ss = linear_model_from_fmus(pin_on_disc_system(fig55_scenario), fmu_paths, s.drive.speed(0.0))
    lam = np.sort_complex(np.linalg.eigvals(ss.A))
    ref = np.sort_complex(np.linalg.eigvals(linear_model(s).A))
    assert np.max(np.abs(lam - ref) / np.abs(ref)) <= 1e-6
    rest = linear_model_from_fmus(pin_on_disc_system(fig55_scenario), fmu_paths, 0.0)
    x = static_state(rest, s.static_load)
    q0 = s.static_equilibrium()
    assert np.allclose(x[:s.nd], q0[:s.nd], rtol=0, atol=1e-12 * np.max(np.abs(q0)))
    assert np.allclose(x[2 * s.nd:2 * s.nd + s.np_], q0[s.nd:], rtol=0, atol=1e-12 * np.max(np.abs(q0)))


@pytest.fixture(scope="module")
def reference_5ms(fig55_system):
    return simulate(fig55_system, SimulationOptions(stop_time=0.005, progress=False, rtol=1e-9, solver="scipy",
                                                    atol_displacement=1e-15, atol_velocity=1e-12))


def _error(run, ref, key="disc_normal_velocity"):
    a = np.interp(run.t, ref.t, ref.channels[key])
    return float(np.max(np.abs(run.channels[key] - a)) / np.max(np.abs(ref.channels[key])))


def test_implicit_coupling_error_falls_faster_than_first_order(fig55_scenario, fmu_paths, reference_5ms):
    """Start-up from rest through the FMUs (disc velocity over 5 ms) against the monolithic
    model (second implementation). The trapezoidal (FOH) interface is at most second order
    asymptotically; over this start from rest the error does not follow one power law.
    Measured (largest difference of the disc velocity over its peak, default scenario):
    2.53e-3 at 10 us, 2.39e-3 at 5 us, 1.26e-3 at 3.33 us, 4.47e-4 at 2.5 us, 4.44e-4 at
    2 us, 3.18e-4 at 1.25 us: plateaus (10 -> 5 us and 2.5 -> 2 us) where one event of the
    transient (the friction law's steep rise at small sliding speed) dominates, and steep
    falls between them; a smaller step never increases the error. Asserted: from 5 to 2.5 us the
    error falls by more than first order would (ratio > 2; measured 5.4) and stays below the
    values measured here with a margin of 25 % (3e-3 and 6e-4). (Before the pin's clamp
    calibration was made well-posed, the 5 us error was 1.51e-3 with ratio 3.4: the 0.5 Hz shift
    of the squealing pin mode moved the 5 us point onto the plateau.)"""
    errs = []
    for h in (5e-6, 2.5e-6):
        r = cosimulate(fig55_scenario, CosimOptions(step=h, stop_time=0.005, progress=False,
                                                    fmu_dir=str(fmu_paths["BrakeDisc"].parent), with_ldv=False))
        assert not r.diverged and np.nanmax(r.residual) <= 1e-6
        errs.append(_error(r, reference_5ms))
    assert errs[0] < 3e-3 and errs[1] < 6e-4
    assert errs[0] / errs[1] > 2.0


def test_jacobi_is_first_order_and_less_accurate(fig55_scenario, fmu_paths, reference_5ms):
    """Explicit Jacobi with a zero-order hold: error ~ H (the force delay), far above the
    implicit coupling's at the same step (measured 2026-12-16: 2.02e-2 at 2 us, 9.47e-3 at
    1 us, ratio 2.13; first order gives 2)."""
    errs = []
    for h in (2e-6, 1e-6):
        r = cosimulate(fig55_scenario, CosimOptions(method="jacobi", step=h, stop_time=0.005, progress=False,
                                                    fmu_dir=str(fmu_paths["BrakeDisc"].parent), with_ldv=False))
        errs.append(_error(r, reference_5ms))
    assert 1.6 < errs[0] / errs[1] < 2.6
    assert errs[1] > 5e-3


def test_cosim_options_are_validated():
    """Documented interface: unknown method and negative step refused by name."""
    with pytest.raises(ParameterError, match="cosim.method"):
        CosimOptions(method="newmark")
    with pytest.raises(ParameterError, match="cosim.step"):
        CosimOptions(step=-1e-6)


def test_step_must_divide_the_sample_interval(fig55_scenario, fmu_paths):
    """Documented interface: a step that does not divide the sample interval is refused by
    name."""
    with pytest.raises(ParameterError, match="cosim.step"):
        cosimulate(fig55_scenario, CosimOptions(step=3e-6, stop_time=1e-4, progress=False,
                                                fmu_dir=str(fmu_paths["BrakeDisc"].parent)))


def test_fmus_take_supplier_modal_files(tmp_path, fig55_scenario, fig55_system, fmu_paths):
    """Disc and pin FMUs built from UFF modal files (``modal_file``; here the scenario's own
    modes exported with ``brakesqueal export-modes``) give the same coupled linear model as
    the analytic disc and beam pin: the unstable eigenvalue to 1e-5 (UFF keeps 6 digits)."""
    import dataclasses

    from brakesqueal.cli import main

    assert main(["export-modes", "scenarios/fig5_5_tuned.toml", "--out", str(tmp_path)]) == 0
    sc = fig55_scenario
    sc_file = dataclasses.replace(sc, disc=dataclasses.replace(sc.disc, modal_file=str(tmp_path / "disc.uff")),
                                  pin=dataclasses.replace(sc.pin, modal_file=str(tmp_path / "pin.uff")))
    ss = linear_model_from_fmus(pin_on_disc_system(sc_file), fmu_paths, fig55_system.drive.speed(0.0))
    lam = np.linalg.eigvals(ss.A)
    ref = np.linalg.eigvals(linear_model(fig55_system).A)
    top, top_ref = lam[np.argmax(lam.real)], ref[np.argmax(ref.real)]
    assert abs(abs(top.imag) - abs(top_ref.imag)) <= 1e-5 * abs(top_ref.imag)  # measured 4.8e-7
    assert abs(top.real - top_ref.real) <= 1e-3 * abs(top_ref.real)  # measured 4.5e-5
