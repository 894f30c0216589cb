"""The predictive friction interface (components/predictive_contact.py, FMU
PredictiveFrictionInterface, cosim/predictive_system.py): the formulation of the contact with which a
plain fixed-step master (libcosim, a Jacobi exchange in which the interface's forces reach
the bodies one step after its own) carries the squeal case at H = 10 us.

Expected values: the monolithic model of the same scenario (exponential solver; the linear model
for the discrete-map analysis) and the measured errors of the plain interface under the
same exchange.
"""

from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import expm

from brakesqueal.assembly.linear import connect, pin_on_disc_graph
from brakesqueal.assembly.monolithic import simulate
from brakesqueal.components.fmu_units import DiscUnit, FrictionInterfaceUnit, PinUnit
from brakesqueal.components.predictive_contact import PredictiveContact


def _units(s):
    disc = DiscUnit(s.disc, s.radii, s.disc_tangential_coupling)
    pin = PinUnit(s.pin, s.pin.contact_points(s.zeta, s.contact.location, s.contact.inclination_deg), s.contact.alpha)
    return disc, pin, FrictionInterfaceUnit(s.contact, s.pin.depth)


def _plain_master(s, load: float, H: float, steps: int, predictive: bool):
    """libcosim's fixed-step exchange, emulated: every unit steps from the values of the last
    exchange; the bodies hold the interface's last output over their step. Returns the
    disc velocity at the contact centre and the held normal force after each step."""
    disc, pin, con = _units(s)
    pc = PredictiveContact(disc, pin, con)
    n, nd, nc = s.n, s.nd, s.contact.nodes
    x0 = np.concatenate([s.static_equilibrium()[:n], np.zeros(n)])
    disc.x, pin.x = np.concatenate([x0[:nd], x0[n : n + nd]]), np.concatenate([x0[nd:n], x0[n + nd :]])
    speed = s.drive.speed(0.0)
    pc.committed = con.evaluate(np.concatenate([disc.outputs(), pin.outputs()]), speed)["forces"]
    v, fn = np.empty(steps), np.empty(steps)
    for k in range(steps):
        held = pc.committed.copy()
        if predictive:
            pc.advance(disc.x, pin.x, H, speed, load)
        else:  # the plain FrictionInterface: forces from the motions at the start of its step
            pc.committed = con.evaluate(np.concatenate([disc.outputs(), pin.outputs()]), speed)["forces"]
        disc.step(k * H, H, held[: 2 * nc], np.zeros(2 * nc), speed, 0.0, speed * k * H)
        pin.step(H, np.append(held[2 * nc :], load), np.zeros(2 * nc + 1))
        v[k], fn[k] = disc.outputs()[nc + nc // 2], -held[:nc].sum()
    return np.arange(1, steps + 1) * H, v, fn


@pytest.mark.validation
def test_predictive_interface_under_a_plain_master_at_10us(fig55_system, fig55_scenario):
    """From the static equilibrium at rest (the friction switched on at t = 0 rings the pin
    through stick: the stiffest part of the run), 2 ms at H = 10 us under the emulated plain
    master, against the monolithic model: disc velocity within 0.5 % of its peak and the held
    normal force (the mean over the step before) within 0.5 % of N (measured 0.16 % and
    0.21 %; over 10 ms 0.29 %). The plain interface under the same exchange: off by more
    than 10 % of the peak (measured 36 %, as libcosim with the FrictionInterface package at
    10 us; 1.9 % at 1 us) and unstable beyond."""
    s = fig55_system
    opts = replace(fig55_scenario.simulation_options(False), stop_time=2e-3, sample_rate=1e6)
    ref = simulate(s, opts)
    H = 10e-6
    t, v, fn = _plain_master(s, 98.0, H, 200, predictive=True)
    peak = np.abs(ref.channels["disc_normal_velocity"]).max()
    dev = np.abs(v - np.interp(t, ref.t, ref.channels["disc_normal_velocity"])).max() / peak
    f_dev = np.abs(fn - np.interp(t - H / 2, ref.t, ref.channels["normal_force"])).max() / 98.0
    print(f"predictive, 10 us: disc velocity {dev:.4f} of peak, normal force {f_dev:.4f} of N")
    assert dev <= 5e-3 and f_dev <= 5e-3
    t, v, _ = _plain_master(s, 98.0, H, 200, predictive=False)
    plain = np.abs(v - np.interp(t, ref.t, ref.channels["disc_normal_velocity"])).max() / peak
    print(f"plain interface, 10 us: {plain:.3g} of peak")
    assert plain > 0.1


@pytest.mark.validation
def test_discrete_map_of_the_predictive_scheme(fig55_system):
    """Linear analysis at the sliding point (mu(1), no friction slope): the eigenvalues of
    one communication step of the plain master (bodies exact with held forces, 2H delay of
    the interface) against the continuous linear model's unstable mode (2645.38 Hz, +70.41
    1/s). Plain interface at 10 us: a spurious mode with |z| = 1.009 (~930 1/s); predictive
    interface: the squeal mode's growth within 0.5 % (measured -0.42 %) and frequency within
    0.01 % (-0.0016 %), every other mode damped."""
    models, conns = pin_on_disc_graph(fig55_system)
    disc, pin, con = models
    lam = np.linalg.eigvals(connect(models, conns).A)
    top = lam[np.argmax(lam.real)]
    A = np.block(
        [[disc.A, np.zeros((disc.A.shape[0], pin.A.shape[0]))], [np.zeros((pin.A.shape[0], disc.A.shape[0])), pin.A]]
    )
    B = np.block(
        [[disc.B, np.zeros((disc.B.shape[0], pin.B.shape[1]))], [np.zeros((pin.B.shape[0], disc.B.shape[1])), pin.B]]
    )
    C = np.block(
        [[disc.C, np.zeros((disc.C.shape[0], pin.A.shape[0]))], [np.zeros((pin.C.shape[0], disc.A.shape[0])), pin.C]]
    )
    ins, outs = list(disc.inputs) + list(pin.inputs), list(disc.outputs) + list(pin.outputs)
    L_in, L_out = np.zeros((len(ins), len(con.outputs))), np.zeros((len(con.inputs), len(outs)))
    for a, b in conns:
        if a.startswith("contact."):
            L_in[ins.index(b), con.outputs.index(a)] = 1.0
        else:
            L_out[con.inputs.index(b), outs.index(a)] = 1.0
    K = L_in @ con.D @ L_out @ C  # body inputs u = K x
    H, n, m = 10e-6, A.shape[0], B.shape[1]
    M = expm(np.block([[A, B], [np.zeros((m, n + m))]]) * H)
    Phi, Gam = M[:n, :n], M[:n, n:]
    plain = np.block([[Phi, Gam], [K, np.zeros((m, m))]])
    assert np.abs(np.linalg.eigvals(plain)).max() > 1.005  # 2H delay: unstable at 10 us
    MM = expm(np.block([[A + B @ K, np.eye(n)], [np.zeros((n, 2 * n))]]) * H)
    KS = K @ MM[:n, n:] / H  # mean force over the predicted step per state at its start
    z = np.linalg.eigvals(np.block([[Phi, Gam], [KS @ Phi, KS @ Gam]]))
    z = z[np.abs(z) > 1e-9]
    s = np.log(z.astype(complex)) / H
    i = np.argmax(s.real)
    assert abs(s[i].real / top.real - 1) < 5e-3
    assert abs(abs(s[i].imag) / abs(top.imag) - 1) < 1e-4


@pytest.fixture(scope="module")
def fmu_dir(private_fmus):
    """The folder of the session's private FMUs (conftest)."""
    return private_fmus["BrakeDisc"].parent


@pytest.mark.slow
@pytest.mark.validation
def test_libcosim_runs_predictive_package_at_10us(fig55_system, fig55_scenario, fmu_dir, tmp_path):
    """libcosim's plain fixed-step master runs the PredictiveFrictionInterface package as
    delivered (export-ssp --interface predictive: the five FMUs' places, vibrometers
    included, step 10 us from the package) from the static equilibrium at rest, 10 ms,
    against the monolithic model: disc velocity within 1 % of its peak, normal force within
    1 % of N (measured 0.30 % of the peak, 16.8 s CPU; the emulated exchange gives 0.29 % /
    0.21 %). The same package with the plain FrictionInterface at 10 us: off by 5x the peak
    within 10 ms."""
    from brakesqueal.cosim.ssp_export import export_ssp
    from brakesqueal.cosim.ssp_run import run_libcosim

    path = export_ssp(fig55_scenario, tmp_path / "pred.ssp", fmu_dir, interface="predictive")
    r = run_libcosim(
        path, 1e-2, ("disc.disc_normal_velocity", "contact.normal_force"), max_abs={"disc.disc_normal_velocity": 1.0}
    )
    assert not r.diverged and r.steps == 1000  # the package's 10 us step
    opts = replace(fig55_scenario.simulation_options(False), stop_time=1e-2, sample_rate=1e6)
    ref = simulate(fig55_system, opts)
    peak = np.abs(ref.channels["disc_normal_velocity"]).max()
    dev = np.abs(r.values["disc.disc_normal_velocity"] - np.interp(r.t, ref.t, ref.channels["disc_normal_velocity"]))
    print(
        f"libcosim + predictive interface, 10 us: disc velocity {dev.max() / peak:.4f} of peak, "
        f"{r.cpu_time_s:.1f} s CPU"
    )
    assert dev.max() <= 0.01 * peak
    # the interface's normal force is at the end of the step it predicts (t + H)
    f_dev = np.abs(r.values["contact.normal_force"] - np.interp(r.t + 1e-5, ref.t, ref.channels["normal_force"]))
    assert f_dev.max() <= 0.01 * 98.0
