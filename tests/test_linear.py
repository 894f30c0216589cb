"""Component linearisations connected through the graph equal the assembled models."""

from dataclasses import replace

import numpy as np
import pytest

from brakesqueal.assembly.linear import StateSpace, connect, linear_model, pin_on_disc_graph, second_order_form
from brakesqueal.errors import ParameterError

pytestmark = pytest.mark.validation


@pytest.fixture(scope="module")
def full_system(fig55_scenario):
    """Every coupling term switched on: tangential springs and dampers, disc in-plane motion."""
    sc = replace(
        fig55_scenario,
        contact=replace(fig55_scenario.contact, tangential_stiffness_per_length=4e7, tangential_damping_per_length=1e3),
        disc=replace(fig55_scenario.disc, tangential_coupling=True, max_frequency=8000.0),
        pin=replace(fig55_scenario.pin, max_frequency=8000.0),
    )
    return sc.build_system()


def test_graph_equals_eq_4_18(full_system):
    """Disc, pin and contact models connected by name give the (M, C, K) of eq. (4.18)
    assembled directly (PinOnDisc.linear_matrices, itself checked against eqs. 4.20-4.21)."""
    s = full_system
    ss = linear_model(s, 0.15)
    M, C, K = second_order_form(ss, s.nd, s.np_)
    M0, C0, K0 = s.linear_matrices(0.15, speed=s.drive.speed(0.0))
    np.testing.assert_allclose(K, K0, atol=1e-12 * np.abs(K0).max())
    np.testing.assert_allclose(C, C0, atol=1e-12 * np.abs(C0).max())
    assert ss.inputs == ("pin.static_load",)
    assert len(ss.states) == 2 * s.n and ss.state_units[0] == "m kg^0.5"


def test_graph_with_friction_slope_equals_the_jacobian(full_system):
    """With the friction-law slope at V = 1 the connected model is the analytic Jacobian of
    the nonlinear model (eq. 5.3) at the steady sliding equilibrium."""
    s = full_system
    ss = linear_model(s, None, with_friction_slope=True)
    J = s.jacobian(0.0, s.sliding_initial_state(0.0))
    nd, npn = s.nd, s.np_
    perm = np.r_[0:nd, 2 * nd : 2 * nd + npn, nd : 2 * nd, 2 * nd + npn : 2 * (nd + npn)]
    np.testing.assert_allclose(ss.A[np.ix_(perm, perm)], J, atol=1e-12 * np.abs(J).max())


def test_connect_rejects_bad_graphs(full_system):
    """Documented interface: unknown outputs, double connections and mis-shaped matrices are
    refused by name."""
    models, conns = pin_on_disc_graph(full_system)
    with pytest.raises(ParameterError, match="connection.output"):
        connect(models, conns + [("disc.nothing", "pin.static_load")])
    with pytest.raises(ParameterError, match="connected twice"):
        connect(models, conns + [conns[0]])
    with pytest.raises(ParameterError, match="model.A"):
        StateSpace(np.zeros((2, 3)), np.zeros((2, 0)), np.zeros((0, 2)), np.zeros((0, 0)), ("a", "b"), (), ())


def test_series_connection_of_two_first_order_systems():
    """Analytic check of connect(): x1' = -x1 + u1, y1 = x1; x2' = -2 x2 + u2, y2 = x2;
    u2 = y1, u1 = -k y2 gives A = [[-1, -k], [1, -2]]."""
    k = 3.0
    s1 = StateSpace(
        np.array([[-1.0]]), np.array([[1.0]]), np.array([[1.0]]), np.zeros((1, 1)), ("x1",), ("u1",), ("y1",)
    )
    s2 = StateSpace(
        np.array([[-2.0]]), np.array([[1.0]]), np.array([[1.0]]), np.zeros((1, 1)), ("x2",), ("u2",), ("y2",)
    )
    gain = StateSpace(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[-k]]), (), ("g_in",), ("g_out",))
    ss = connect([s1, s2, gain], [("y1", "u2"), ("y2", "g_in"), ("g_out", "u1")])
    np.testing.assert_allclose(ss.A, [[-1.0, -k], [1.0, -2.0]])
