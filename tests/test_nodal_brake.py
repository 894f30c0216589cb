"""The nonlinear model of a disc with several stator bodies and contact nodes anywhere
(assembly/nodal_brake.py, eq. 5.3 with unilateral contact) on the exponential kernel: the reduction
to the pin-on-disc rig (same model, second path through the code), the symmetries of a tuned
disc (rotation, mirror) and scipy's solve_ivp on the same ODE (second implementation) for two
bodies on both faces with more nodes than the default kernel build holds."""

from dataclasses import replace

import _disc_brake_build as B
import numpy as np
import pytest

from brakesqueal.assembly.kernel import DEFAULT_SIZES, MAXNC_LIMIT, KernelSizes
from brakesqueal.assembly.monolithic import SimulationOptions, simulate
from brakesqueal.assembly.nodal_brake import NodalBrake, NodeSet, StatorBody
from brakesqueal.assembly.stepper import PinOnDiscStepper, StepperOptions
from brakesqueal.components.contact import ContactLine
from brakesqueal.errors import ParameterError

pytestmark = pytest.mark.validation

_REF = dict(
    solver="scipy", method="LSODA", rtol=1e-8, atol_displacement=1e-16, atol_velocity=1e-13, progress=False
)  # as tests/test_exponential_solver.py (its error budget there: 5.4e-7 of the peak)


def _run(system, stop=0.3, dt=1e-3, **kw):
    """Nodal normal forces every dt from the static equilibrium, and the stepper."""
    st = PinOnDiscStepper(system, **kw)
    st.set_state(np.concatenate([system.static_equilibrium(), np.zeros(system.n)]))
    out = []
    for _ in range(int(round(stop / dt))):
        st.advance(dt)
        out.append(st.contact_outputs().normal_force.copy())
    return np.array(out), st


def _moved(brake: NodalBrake, theta: float, face: float) -> NodalBrake:
    ns = brake.node_sets[0]
    k = ns.radius.size
    nodes = NodeSet(ns.radius, np.full(k, theta), np.full(k, face), ns.kn, ns.cn, ns.kt, ns.ct)
    return NodalBrake(
        brake.disc,
        brake.bodies,
        (nodes,),
        brake.contact,
        brake.static_load,
        brake.drive,
        brake.disc_tangential_coupling,
    )


def test_pin_as_a_nodal_brake_gives_the_rig_to_round_off(fig55_system):
    """Reduction to the rig: the pin as one body with its row of 13 nodes on the +1 face at
    theta = 0 has the rig's Wn, Vt, coefficients, load and matrices (bit for bit), so its
    eigenvalues (eq. 4.18) and its limit cycle (Fig. 5.5 case, 0.3 s from rest: the cycle is
    reached at ~0.15 s) are those of :class:`PinOnDiscStepper` on the rig to round-off
    (measured: identical)."""
    s = fig55_system
    nb = NodalBrake.from_pin_on_disc(s)
    for key in ("Wn", "Vt", "kn", "cn", "kt", "ct", "radii", "phi_load", "phi_dn", "f_load"):
        np.testing.assert_array_equal(getattr(nb, key), getattr(s, key), err_msg=key)
    np.testing.assert_allclose(nb.eigenvalues(0.6)[0], s.eigenvalues(0.6)[0], rtol=1e-12)
    P0, st0 = _run(s)
    P1, st1 = _run(nb)
    assert st0.stats == st1.stats
    np.testing.assert_allclose(P1, P0, rtol=0, atol=1e-12 * np.abs(P0).max())
    assert np.std(P0[-100:].sum(axis=1)) > 10.0  # a limit cycle, not a rest state (std ~37 N)


def test_rotated_and_mirrored_pin_keep_the_limit_cycle(fig55_system):
    """A tuned disc is rotationally symmetric and its two faces are mirror images: the same pin
    at another angle or on the -1 face has the rig's nodal forces in time (the disc's modal
    coordinates turn, resp. change sign). On the -1 face at theta = 0 the arithmetic is the same
    up to signs: identical. At other angles the propagators' eigenbasis differs by round-off, and
    the adaptive step control may then take other steps (rtol = atol = 1e-3): measured 8.5e-10 of
    the peak force where the steps coincide (0.7 rad), 1.7e-4 where they do not (2.1 rad on the
    -1 face, 4.0 rad); the limit cycle's RMS total-force fluctuation within 1.6e-5. Bounds: 2e-3
    of the peak (the solver tolerance) and 1e-4 on the RMS."""
    s = fig55_system
    nb = NodalBrake.from_pin_on_disc(s)
    o = StepperOptions(rtol=1e-3, atol=1e-3)
    P0, _ = _run(s, options=o)
    P_mirror, _ = _run(_moved(nb, 0.0, -1.0), options=o)
    np.testing.assert_array_equal(P_mirror, P0)
    rms0 = np.std(P0[-100:].sum(axis=1))
    for theta, face in ((0.7, 1.0), (2.1, -1.0)):
        P, _ = _run(_moved(nb, theta, face), options=o)
        assert np.max(np.abs(P - P0)) < 2e-3 * np.abs(P0).max(), (theta, face)
        assert abs(np.std(P[-100:].sum(axis=1)) / rms0 - 1.0) < 1e-4, (theta, face)


def test_two_bodies_on_both_faces_match_scipy(fig55_scenario):
    """Two pins, 13 nodes on the +1 face at theta = 0 and 21 nodes on the -1 face at
    theta = 1.2 rad (34 nodes: a larger kernel build than the default's 32), the disc's in-plane
    surface motion included (its sign flips with the face), 5 ms from the static equilibrium
    (the start transient): disc velocity at the first pin within 0.1 % of its peak of scipy's
    LSODA on the same ODE (NodalBrake.rhs / jacobian, second implementation), as for the rig in
    tests/test_exponential_solver.py. Steps of 5 us at rtol 1e-3."""
    sc = replace(fig55_scenario, disc=replace(fig55_scenario.disc, tangential_coupling=True))
    s13 = sc.build_system()
    s21 = replace(sc, contact=replace(sc.contact, nodes=21)).build_system()
    a, b = NodalBrake.from_pin_on_disc(s13), NodalBrake.from_pin_on_disc(s21)
    nb_b = b.node_sets[0]
    k = nb_b.radius.size
    moved = NodeSet(nb_b.radius, np.full(k, 1.2), -np.ones(k), nb_b.kn, nb_b.cn, nb_b.kt, nb_b.ct)
    two = NodalBrake(
        a.disc,
        a.bodies + b.bodies,
        a.node_sets + (moved,),
        a.contact,
        a.static_load,
        a.drive,
        disc_tangential_coupling=True,
    )
    assert two.radii.size == 34 and np.any(two.phi_dt)
    expo = simulate(
        two,
        SimulationOptions(
            stop_time=0.005,
            sample_rate=100e3,
            solver="exponential",
            progress=False,
            exponential=StepperOptions(max_step=5e-6, rtol=1e-3, atol=1e-3),
        ),
    )
    assert PinOnDiscStepper(two).sizes != DEFAULT_SIZES
    ref = simulate(two, SimulationOptions(stop_time=0.005, sample_rate=100e3, chunks=5, **_REF))
    row = two.phi_dn[two.centre]
    v, vr = expo.qd[:, : two.nd] @ row, ref.qd[:, : two.nd] @ row
    assert np.max(np.abs(v - vr)) < 1e-3 * np.max(np.abs(vr))


def test_kernel_sizes_change_no_arithmetic(fig55_system):
    """The rig in a larger kernel build (64 nodes, 200 unknowns) steps bit for bit as in the
    default build: the sizes enter only the array bounds (the loops run over the model's sizes)."""
    big = KernelSizes(maxm=200, maxnc=64, maxmass=32, maxn=256, maxnd=128)
    P0, st0 = _run(fig55_system, stop=0.05)
    P1, st1 = _run(fig55_system, stop=0.05, sizes=big)
    assert st1.sizes == big and st0.sizes == DEFAULT_SIZES
    np.testing.assert_array_equal(P1, P0)
    assert len(st1.get_state()) > len(st0.get_state())


def test_kernel_limits_are_named():
    """Models beyond the largest build are refused naming the limit; one that exceeds the
    default build gets the smallest fitting one (nodes rounded up to a power of two)."""
    with pytest.raises(ParameterError, match="MAXNC_LIMIT"):
        KernelSizes.fitting(60, 30, MAXNC_LIMIT + 1, 2 * (MAXNC_LIMIT + 1), 0)
    fit = KernelSizes.fitting(60, 30, 104, 208, 2)
    assert (fit.maxnc, fit.maxm) == (128, 3 * 128 + 32)
    assert KernelSizes.fitting(44, 31, 13, 26, 1) == DEFAULT_SIZES
    with pytest.raises(ParameterError, match="face"):
        NodeSet([0.1], [0.0], [0.5], [1.0], [0.0], [0.0])
    with pytest.raises(ParameterError):
        NodalBrake(None, (), (), ContactLine(), 1.0)


def test_nodal_brake_from_stator_bodies_keeps_the_static_state():
    """A NodalBrake assembled from DiscBrake.stator_bodies (two pads on both faces, pressure slope
    on: the tangent law about the static state through NodeSet.offset) is the disc brake's
    nonlinear model: the same rows, [q0, 0] an equilibrium of its right-hand side (round-off of
    K q0), and the kernel run from there without perturbation stays (forces constant to 1e-9).
    Expected: eq. (5.3) at rest in the pads; DiscBrake.rhs (second path through the code)."""
    _, b, _ = B.pair()
    assert b.normal_offset is not None
    bodies, node_sets = [], []
    for d in b.stator_bodies():
        bodies.append(StatorBody(d["name"], d["C"], d["K"], d["normal"], d["tangential"], d["load"]))
        node_sets.append(NodeSet(d["radius"], d["angle"], d["face"], d["kn"], d["cn"], d["kt"], d["ct"], d["offset"]))
    nb = NodalBrake(b.disc, bodies, node_sets, b.contact, b.static_load, b.drive, True)
    np.testing.assert_array_equal(nb.Wn, b.Wn)
    np.testing.assert_array_equal(nb.Vt, b.Vt)
    x0 = np.r_[b.q0, np.zeros(b.n)]
    _, _, K = nb.structural_matrices(speed=b.drive.speed(0.0))
    scale = np.abs(K @ b.q0).max()
    assert np.abs(nb.rhs(0.0, x0) - b.rhs(0.0, x0)).max() <= 1e-12 * scale
    assert np.abs(nb.rhs(0.0, x0)).max() <= 1e-12 * scale
    st = PinOnDiscStepper(nb)
    st.set_state(x0)
    P0 = st.contact_outputs().normal_force
    for _ in range(3):
        st.advance(1e-3)
        assert np.abs(st.contact_outputs().normal_force - P0).max() <= 1e-9 * P0.max()
