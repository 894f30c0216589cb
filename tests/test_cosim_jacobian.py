"""The implicit master's coupling Jacobian and its FMU call budget.

* The bodies' step compliance the master takes from fmi2GetDirectionalDerivative equals the
  finite-difference compliance with rollback (second implementation: one fmi2DoStep per force
  input from one saved FMU state; the bodies are linear in their inputs, so the difference
  quotient is exact to round-off), at a state that is not zero.
* The outputs the master does not read back after the corrector step (it predicts them from
  the compliance, eq. (1) of brakesqueal.cosim.implicit) equal the FMUs' own.
* Calls per communication step: at most 20 FMU calls (all five FMUs, sub-steps included) over
  the build-up is a property of the design (one fmi2SetReal, one fmi2GetReal per body per
  step, one repeat of the step, one or two interface evaluations from the interface linearized
  at the last step's end), counted in the master.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from brakesqueal.components.fmu_units import FrictionInterfaceUnit
from brakesqueal.cosim.coupling import finite_difference_compliance
from brakesqueal.cosim.implicit import ImplicitCoupling
from brakesqueal.cosim.linearize import linear_model_from_fmus
from brakesqueal.cosim.master import CosimOptions, _Master, _sliding_state, cosimulate
from brakesqueal.cosim.system import pin_on_disc_system

H = 2e-5  # [s] the benchmark's accurate step


@pytest.fixture(scope="module")
def fmu_dir(private_fmus):
    return str(private_fmus["BrakeDisc"].parent)


def _sliding(sc):
    return dataclasses.replace(sc, simulation=dataclasses.replace(sc.simulation, initial_state="sliding"))


@pytest.mark.validation
def test_directional_compliance_equals_finite_differences(fig55_scenario, private_fmus):
    """Disc and pin in the master (default scenario, sliding equilibrium, five implicit steps
    taken): S from fmi2GetDirectionalDerivative (one call per force input) equals the
    finite-difference compliance with rollback (first-order hold) to 1e-7 of its largest entry
    in every output the master reads (contact motions, sampled channels, modal state)."""
    sc = _sliding(fig55_scenario)
    system = pin_on_disc_system(sc, with_ldv=False)
    built = sc.build_system()
    lin = linear_model_from_fmus(system, private_fmus, built.drive.speed(0.0))
    m = _Master(system, private_fmus, CosimOptions(with_ldv=False), sc.contact.nodes)
    try:
        x0 = _sliding_state(lin, sc, built.nd, built.np_)
        m.initialise(x0 * 1e3, built.nd, built.np_)  # a larger state: the compliance must not depend on it
        disc, pin, _, (contact, c_in, c_out, c_out_z) = m.bodies(built.nd, built.np_, 0)
        c = ImplicitCoupling(
            disc, pin, contact, c_in, c_out, c_out_z, FrictionInterfaceUnit(built.contact, built.pin.depth)
        )
        speed = built.drive.speed(0.0)
        extra = (np.array([speed, 0.0, 0.0]), np.array([built.static_load]))
        for b, e in zip((disc, pin), extra):
            b.set_inputs(np.zeros(c.nf), e)
        ny = disc.y.n
        f = c.evaluate(np.concatenate([disc.y.get(), pin.y.get()]), speed, False)[0]
        for k in range(5):
            f = c.step(
                k * H,
                H,
                f,
                lambda tau, k=k: (np.array([speed, 0.0, speed * (k * H + tau)]), np.array([built.static_load])),
                speed,
                False,
            )[0]
        S = c.compliance(H, speed)
        assert c.refreshes == 1
        for b, Sb, e in zip((disc, pin), S["foh"], extra):
            fd = finite_difference_compliance(b, 5 * H, H, f, np.array([speed, 0.0, speed * 5 * H]) if b is disc else e)
            assert Sb.shape == fd.shape == (b.z.n, b.df.n)
            assert np.abs(Sb[:ny]).max() > 0
            assert np.abs(Sb - fd).max() <= 1e-7 * np.abs(fd).max(), np.abs(Sb - fd).max() / np.abs(fd).max()
    finally:
        m.close()


@pytest.mark.validation
def test_predicted_outputs_equal_the_fmus(fig55_scenario, fmu_dir):
    """Verify mode (the corrected outputs read back from the FMUs) gives the same run as the
    default mode that predicts them by the compliance (eq. (1)): equal to 1e-9 of the
    largest disc velocity over 2 ms; verified steps need no second corrector (2 body steps)."""
    sc = _sliding(fig55_scenario)
    opts = CosimOptions(step=H, stop_time=0.002, progress=False, with_ldv=False, fmu_dir=fmu_dir)
    a = cosimulate(sc, opts)
    b = cosimulate(sc, dataclasses.replace(opts, verify=True))
    v = a.channels["disc_normal_velocity"]
    assert np.abs(v - b.channels["disc_normal_velocity"]).max() <= 1e-9 * np.abs(v).max()
    assert np.all(b.iterations == 2)


@pytest.mark.conformance
def test_calls_per_step_at_most_20(fig55_scenario, fmu_dir):
    """The default scenario from the sliding equilibrium, 4 ms at H = 20 us, LDVs off: at most
    20 FMU calls per communication step in the master's count (all FMUs, the step compliance
    taken once: one fmi2GetDirectionalDerivative per force input and body), and the coupling
    residual within the Newton tolerance."""
    r = cosimulate(
        _sliding(fig55_scenario), CosimOptions(step=H, stop_time=0.004, progress=False, with_ldv=False, fmu_dir=fmu_dir)
    )
    assert not r.diverged and r.steps == 200
    assert r.compliance_refreshes == 1
    assert r.loop_calls / r.steps <= 20.0, (r.loop_calls / r.steps, r.fmu_calls)
    assert np.nanmax(r.residual) <= 1e-6
