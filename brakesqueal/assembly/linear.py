"""Linear state-space models of the components and of the connected system.

Each component gives its analytic linearisation at an operating point as a
:class:`StateSpace` (A, B, C, D) with named, unit-labelled states, inputs and outputs:

* disc: x = [q_d, q_d'], inputs f_n[h], f_t[h] (normal / tangential force on the disc at
  node h), outputs w_d, w_d', v_d, v_d' at the nodes (eqs. 4.2, 4.10);
* pin: x = [q_p, q_p'], inputs f_x[h], f_y[h] (force on the pin in its frame) and the
  static load N, outputs u_x, u_x', u_y, u_y' at the nodes (eqs. 4.5, 4.10);
* contact (friction interface): no states; outputs the four forces from the motions of
  both bodies (eqs. 4.12-4.15) with the friction coefficient frozen at mu0 and, for the
  velocity-dependent laws, its slope dmu/dV at the operating point V = 1.

:func:`connect` closes a set of such models through a connection list (output name ->
input name), the same graph the co-simulation master uses. :func:`pin_on_disc_graph`
builds the three models and the connections for a :class:`PinOnDisc`, and
:func:`second_order_form` returns (M, C, K) of the coupled system (eq. 4.18).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..components.fmu_units import DiscUnit, FrictionInterfaceUnit, PinUnit
from ..errors import ParameterError
from .pin_on_disc import PinOnDisc

__all__ = [
    "StateSpace",
    "connect",
    "pin_on_disc_graph",
    "contact_loop_connections",
    "linear_model",
    "second_order_form",
    "state_space_structure",
    "second_order_blocks",
]


@dataclass(frozen=True, eq=False)
class StateSpace:
    """x' = A x + B u, y = C x + D u, with names and units of x, u, y."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    state_units: tuple[str, ...] = ()
    input_units: tuple[str, ...] = ()
    output_units: tuple[str, ...] = ()
    name: str = "model"
    parameters: dict = field(default_factory=dict)

    def __post_init__(self):
        n, m, p = len(self.states), len(self.inputs), len(self.outputs)
        for key, mat, shape in (
            ("A", self.A, (n, n)),
            ("B", self.B, (n, m)),
            ("C", self.C, (p, n)),
            ("D", self.D, (p, m)),
        ):
            if np.shape(mat) != shape:
                raise ParameterError(f"{self.name}.{key}", np.shape(mat), f"must have shape {shape}")
        for key, names in (("states", self.states), ("inputs", self.inputs), ("outputs", self.outputs)):
            if len(set(names)) != len(names):
                raise ParameterError(f"{self.name}.{key}", names[:4], "names must be unique")

    def eigenvalues(self) -> np.ndarray:
        return np.linalg.eigvals(self.A)


def _motion_units(nc: int, pairs: int) -> tuple[str, ...]:
    """Units of ``pairs`` blocks of (displacement, velocity) at nc nodes."""
    return tuple((["m"] * nc + ["m/s"] * nc) * pairs)


def _node_names(prefix: str, n: int) -> list[str]:
    return [f"{prefix}[{h}]" for h in range(n)]


def _disc_model(s: PinOnDisc) -> StateSpace:
    """The disc's co-simulation block (the disc FMU's model) frozen at the drive's start."""
    nd, nc = s.nd, s.contact.nodes
    unit = DiscUnit(s.disc, s.radii, s.disc_tangential_coupling)
    A, B = unit.state_space(s.drive.speed(0.0), s.drive.acceleration(0.0), 0.0)
    Cm = unit.output_matrix()
    states = [f"disc.q{lab}" for lab in s.disc.labels] + [f"disc.dq{lab}" for lab in s.disc.labels]
    outs = (
        _node_names("disc.w", nc) + _node_names("disc.dw", nc) + _node_names("disc.v", nc) + _node_names("disc.dv", nc)
    )
    return StateSpace(
        A,
        B,
        Cm,
        np.zeros((4 * nc, 2 * nc)),
        tuple(states),
        tuple(_node_names("disc.f_n", nc) + _node_names("disc.f_t", nc)),
        tuple(outs),
        ("m kg^0.5",) * nd + ("m/s kg^0.5",) * nd,
        ("N",) * (2 * nc),
        _motion_units(nc, 2),
        name="disc",
        parameters={"speed_rad_per_s": s.drive.speed(0.0)},
    )


def _pin_model(s: PinOnDisc) -> StateSpace:
    """The pin's co-simulation block (the pin FMU's model)."""
    n, nc = s.np_, s.contact.nodes
    unit = PinUnit(s.pin, s.pin.contact_points(s.zeta, s.contact.location, s.contact.inclination_deg), s.contact.alpha)
    A, B = unit.state_space()
    Cm = unit.output_matrix()
    states = [f"pin.q{k + 1}" for k in range(n)] + [f"pin.dq{k + 1}" for k in range(n)]
    outs = (
        _node_names("pin.u_x", nc)
        + _node_names("pin.du_x", nc)
        + _node_names("pin.u_y", nc)
        + _node_names("pin.du_y", nc)
    )
    return StateSpace(
        A,
        B,
        Cm,
        np.zeros((4 * nc, 2 * nc + 1)),
        tuple(states),
        tuple(_node_names("pin.f_x", nc) + _node_names("pin.f_y", nc) + ["pin.static_load"]),
        tuple(outs),
        ("m kg^0.5",) * n + ("m/s kg^0.5",) * n,
        ("N",) * (2 * nc + 1),
        _motion_units(nc, 2),
        name="pin",
    )


def _contact_model(s: PinOnDisc, mu0: float, dmu_dv: float, static_force: np.ndarray) -> StateSpace:
    """Forces from motions, linearised: f = D u with u = [w_d, w_d', v_d, v_d', u_x, u_x', u_y, u_y']:
    the friction-interface block's tangent at mu0 and, with the slope, d(mu P) = mu0 dP + P0 dmu/dV ds' / V0."""
    nc = s.contact.nodes
    unit = FrictionInterfaceUnit(s.contact, s.pin.depth)
    D = unit.jacobian(np.full(nc, mu0), static_force * dmu_dv / s.reference_speed(0.0))
    inputs = (
        _node_names("disc.w", nc)
        + _node_names("disc.dw", nc)
        + _node_names("disc.v", nc)
        + _node_names("disc.dv", nc)
        + _node_names("pin.u_x", nc)
        + _node_names("pin.du_x", nc)
        + _node_names("pin.u_y", nc)
        + _node_names("pin.du_y", nc)
    )
    inputs = tuple(f"contact.{nm}" for nm in inputs)
    outs = tuple(
        f"contact.{nm}"
        for nm in _node_names("f_n", nc) + _node_names("f_t", nc) + _node_names("f_x", nc) + _node_names("f_y", nc)
    )
    return StateSpace(
        np.zeros((0, 0)),
        np.zeros((0, 8 * nc)),
        np.zeros((4 * nc, 0)),
        D,
        (),
        inputs,
        outs,
        (),
        _motion_units(nc, 4),
        ("N",) * (4 * nc),
        name="contact",
        parameters={"mu0": mu0, "dmu_dV": dmu_dv},
    )


def pin_on_disc_graph(s: PinOnDisc, mu0: float | None = None, with_friction_slope: bool = False):
    """(models, connections) of the pin-on-disc system at the sliding operating point.

    ``mu0`` defaults to mu(V = 1) of the contact's friction law; with
    ``with_friction_slope`` the term P0 dmu/dV (P0: nodal normal force of the steady
    sliding equilibrium) is kept. The disc model carries its rotation terms (E, J of
    eqs. 2.6-2.8) at the drive speed; at speed zero and without the slope the model is
    exactly eq. (4.18).

    Parameters
    ----------
    s : PinOnDisc
        The assembled pin-on-disc model.
    mu0 : float, optional
        Friction coefficient [-] frozen in the contact model (default mu(V = 1)).
    with_friction_slope : bool
        Keep the friction law's slope term P0 dmu/dV / V0 in the tangential damping.

    Returns
    -------
    models : list of StateSpace
        The disc, pin and contact models (module docstring).
    connections : list of (str, str)
        The loop (output name -> input name), :func:`contact_loop_connections`.
    """
    law = s.contact.friction
    mu = float(law.mu(np.array(1.0))) if mu0 is None else float(mu0)
    slope = float(law.dmu(np.array(1.0))) if with_friction_slope else 0.0
    q0 = s.sliding_initial_state(0.0)[: s.n]  # steady sliding equilibrium: the operating point
    p0 = s.contact_state(0.0, q0, np.zeros(s.n)).normal_force
    models = [_disc_model(s), _pin_model(s), _contact_model(s, mu, slope, p0)]
    return models, contact_loop_connections(s.contact.nodes)


def contact_loop_connections(nc: int) -> list[tuple[str, str]]:
    """The disc-pin-contact loop (output -> input) over nc nodes: nodal motions of disc and
    pin into the contact, its forces back. The same list closes the linear model and wires
    the FMUs (:mod:`brakesqueal.cosim.system`).

    Parameters
    ----------
    nc : int
        Number of contact nodes.

    Returns
    -------
    list of (str, str)
        (output name, input name) pairs: 8 nc motions into the contact, then its 4 nc forces to
        the disc (f_n, f_t) and the pin (f_x, f_y).
    """
    conns = []
    for kind in ("w", "dw", "v", "dv"):
        conns += [(f"disc.{kind}[{h}]", f"contact.disc.{kind}[{h}]") for h in range(nc)]
    for kind in ("u_x", "du_x", "u_y", "du_y"):
        conns += [(f"pin.{kind}[{h}]", f"contact.pin.{kind}[{h}]") for h in range(nc)]
    for kind in ("f_n", "f_t"):
        conns += [(f"contact.{kind}[{h}]", f"disc.{kind}[{h}]") for h in range(nc)]
    for kind in ("f_x", "f_y"):
        conns += [(f"contact.{kind}[{h}]", f"pin.{kind}[{h}]") for h in range(nc)]
    return conns


def connect(models: list[StateSpace], connections: list[tuple[str, str]], name: str = "system") -> StateSpace:
    """Close the loops u = L y of ``connections`` (output -> input); the remaining inputs
    stay inputs, all outputs stay outputs. Algebraic loops through D are solved exactly:
    y = S (C x + D E w), S = (I - D L)^-1, w the free inputs.

    Parameters
    ----------
    models : list of StateSpace
        The models, block-diagonally stacked in this order (states, inputs, outputs).
    connections : list of (str, str)
        (output name, input name) pairs; every input at most once.
    name : str
        Name of the connected model.

    Returns
    -------
    StateSpace
        The closed model: A + B L C_c, its free inputs and all outputs; ``parameters`` holds each
        model's parameters under its name.

    Raises
    ------
    ParameterError
        A connection names an unknown output or input, or an input twice.
    """
    A = _block([m.A for m in models])
    B = _block([m.B for m in models])
    C = _block([m.C for m in models])
    D = _block([m.D for m in models])
    states = sum((list(m.states) for m in models), [])
    inputs = sum((list(m.inputs) for m in models), [])
    outputs = sum((list(m.outputs) for m in models), [])
    iu = {nm: k for k, nm in enumerate(inputs)}
    iy = {nm: k for k, nm in enumerate(outputs)}
    L = np.zeros((len(inputs), len(outputs)))
    used = set()
    for out, inp in connections:
        if out not in iy:
            raise ParameterError("connection.output", out, "is not an output of any model")
        if inp not in iu:
            raise ParameterError("connection.input", inp, "is not an input of any model")
        if inp in used:
            raise ParameterError("connection.input", inp, "is connected twice")
        used.add(inp)
        L[iu[inp], iy[out]] = 1.0
    # y = C x + D (L y + E w)  ->  y = S (C x + D E w),  S = (I - D L)^-1
    free = [k for k, nm in enumerate(inputs) if nm not in used]
    E = np.eye(len(inputs))[:, free]
    S = np.linalg.inv(np.eye(len(outputs)) - D @ L)
    Cc = S @ C
    Dc = S @ D @ E
    Ac = A + B @ L @ Cc
    Bc = B @ (L @ Dc + E)
    su = sum((list(m.state_units) for m in models), [])
    uu = sum((list(m.input_units) for m in models), [])
    yu = sum((list(m.output_units) for m in models), [])
    return StateSpace(
        Ac,
        Bc,
        Cc,
        Dc,
        tuple(states),
        tuple(inputs[k] for k in free),
        tuple(outputs),
        tuple(su),
        tuple(uu[k] for k in free) if uu else (),
        tuple(yu),
        name=name,
        parameters={m.name: m.parameters for m in models},
    )


def _block(mats):
    rows = sum(m.shape[0] for m in mats)
    cols = sum(m.shape[1] for m in mats)
    out = np.zeros((rows, cols))
    r = c = 0
    for m in mats:
        out[r : r + m.shape[0], c : c + m.shape[1]] = m
        r += m.shape[0]
        c += m.shape[1]
    return out


def linear_model(s: PinOnDisc, mu0: float | None = None, with_friction_slope: bool = False) -> StateSpace:
    """The connected linear pin-on-disc model (state space, eq. 4.18 at speed zero without the
    friction slope); see :func:`pin_on_disc_graph`.

    Parameters
    ----------
    s : PinOnDisc
        The assembled pin-on-disc model.
    mu0 : float, optional
        Friction coefficient [-] (default mu(V = 1) of the contact's law).
    with_friction_slope : bool
        Keep the friction law's slope term.

    Returns
    -------
    StateSpace
        States [q_d, q_d', q_p, q_p'], the free input ``pin.static_load`` [N], all block outputs.
    """
    models, conns = pin_on_disc_graph(s, mu0, with_friction_slope)
    return connect(models, conns, name="pin_on_disc")


def second_order_form(ss: StateSpace, n_disc: int, n_pin: int):
    """(M, C, K) of the coupled system (eq. 4.18) from a state space whose states are
    [q_d, q_d', q_p, q_p'] (as :func:`linear_model` orders them); M = I (unit modal masses,
    tuned disc): q'' = -K q - C q'.

    Parameters
    ----------
    ss : StateSpace
        The connected model.
    n_disc, n_pin : int
        Numbers of disc and pin modes.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray, numpy.ndarray)
        M, C, K, each (n_disc + n_pin) square, disc modes first.
    """
    nd, npn = n_disc, n_pin
    idx_q = np.r_[0:nd, 2 * nd : 2 * nd + npn]
    idx_v = np.r_[nd : 2 * nd, 2 * nd + npn : 2 * (nd + npn)]
    return second_order_blocks(ss.A, idx_q, idx_v)


def second_order_blocks(A: np.ndarray, q_index: np.ndarray, v_index: np.ndarray):
    """(M, C, K) = (I, -A[v, v], -A[v, q]) of x' = A x whose states ``q_index`` are
    displacements with velocities ``v_index`` (unit masses): q'' = -K q - C q'.

    Parameters
    ----------
    A : array_like, shape (n, n)
        The state matrix.
    q_index, v_index : array_like of int, shape (m,)
        Indices of the displacement states and of their velocities, pair by pair.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray, numpy.ndarray)
        M = I, C, K, each (m, m).
    """
    A = np.asarray(A)
    return (np.eye(len(q_index)), -A[np.ix_(v_index, v_index)], -A[np.ix_(v_index, q_index)])


def state_space_structure(A: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """(displacement indices, velocity indices) if x' = A x is a second-order model, i.e.
    every displacement state i has the row A[i] = e_j of its velocity state j.

    Parameters
    ----------
    A : array_like, shape (n, n)
        The state matrix.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray) or None
        The displacement and velocity state indices (n / 2 each, pair by pair), or None when the
        rows do not have that structure.
    """
    A = np.asarray(A)
    n = A.shape[0]
    q, v = [], []
    for i in range(n):
        row = A[i]
        nz = np.flatnonzero(row)
        if nz.size == 1 and row[nz[0]] == 1.0 and nz[0] != i:
            q.append(i)
            v.append(int(nz[0]))
    if not q or 2 * len(q) != n or len(set(v)) != len(v) or set(q) & set(v):
        return None
    return np.array(q), np.array(v)
