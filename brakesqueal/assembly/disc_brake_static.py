"""The static clamp of a disc brake: the active-set solve of the contact nodes in compression.

The static state q0 of :class:`~brakesqueal.assembly.disc_brake.DiscBrake` (its module docstring)
solves (K_s - S + K_c(active, mu_s)) q0 = F Phi_F over the set of nodes in contact; the set is
found by iteration (solve, drop the nodes in tension, re-admit the compressed ones) until it
repeats. K_c(active, mu_s) is the contact tangent of eq. (4.18) (:func:`contact_matrices`) with
the normal and tangential stiffnesses of the active nodes and no damping. With a pressure slope
the nonlinear law is the tangent law about the static state, unloaded at the per-node
compression delta_off (:func:`normal_offset`); :func:`clamped_active_set` solves the static
state of that law under another clamp force.
"""

from __future__ import annotations

import numpy as np

from ..components.contact import contact_matrices
from ..errors import NumericalError

__all__ = ["MAX_ACTIVE_SET_PASSES", "static_solve", "static_active_set", "normal_offset", "clamped_active_set"]

#: active-set iterations of the static solve: each pass changes the set, a set cannot repeat
MAX_ACTIVE_SET_PASSES = 50


def static_solve(K, Wn, Vt, nodes, active, f, mu) -> np.ndarray:
    """q of (K + K_c(active, mu)) q = f: a direct solve, least squares where the pads' in-plane
    rigid motion is free (no abutment, no tangential contact stiffness: then f has no part along
    it).

    Parameters
    ----------
    K : numpy.ndarray, shape (n, n)
        Structural stiffness (modal coordinates) without the contact.
    Wn, Vt : numpy.ndarray, shape (nodes, n)
        Normal compression and tangential slip rows per unit q [m].
    nodes : ContactNodes
        The per-node law; its ``kn``, ``kt`` [N/m] are used (damping not: a static solve).
    active : numpy.ndarray of bool, shape (nodes,)
        Nodes in contact.
    f : numpy.ndarray, shape (n,)
        Generalised static force [N].
    mu : float
        Friction coefficient of the static friction term mu Vt^T kn Wn (0: no friction).

    Returns
    -------
    numpy.ndarray, shape (n,)
        The static displacement q.

    Raises
    ------
    NumericalError
        The system has no equilibrium (least-squares residual > 1e-6 of |f|).
    """
    _, Kc = contact_matrices(Wn, Vt, nodes.kn * active, nodes.cn * 0, nodes.kt * active, nodes.ct * 0, mu)
    A = K + Kc
    try:
        q = np.linalg.solve(A, f)
        if np.all(np.isfinite(q)) and np.linalg.norm(A @ q - f) <= 1e-8 * np.linalg.norm(f):
            return q
    except np.linalg.LinAlgError:
        pass
    q, *_ = np.linalg.lstsq(A, f, rcond=1e-12)
    if np.linalg.norm(A @ q - f) > 1e-6 * np.linalg.norm(f):
        raise NumericalError(
            "disc brake static solve: the clamp has no equilibrium (a pad is free "
            "in a direction the clamp or friction pushes: add support springs)"
        )
    return q


def static_active_set(K, Wn, Vt, nodes, f, mu, unilateral: bool):
    """The active set and static state of the clamp: all nodes active at first, then per pass
    the nodes with compression delta = Wn q > 0 (all of them for a bilateral contact), until the
    set is the previous one or one seen before.

    Parameters
    ----------
    K : numpy.ndarray, shape (n, n)
        Structural stiffness less the pads' normal support springs (they carry no static load).
    Wn, Vt : numpy.ndarray, shape (nodes, n)
        Normal and tangential rows per unit q.
    nodes : ContactNodes
        The per-node law at the static solve (``kn``, ``kt`` [N/m]).
    f : numpy.ndarray, shape (n,)
        Generalised clamp force [N] (F Phi_F).
    mu : float
        Static friction coefficient mu_s.
    unilateral : bool
        Nodes in tension leave the contact.

    Returns
    -------
    active : numpy.ndarray of bool, shape (nodes,)
        The settled active set.
    q0 : numpy.ndarray, shape (n,)
        The static state over that set (:func:`static_solve`).

    Raises
    ------
    NumericalError
        The set does not settle within :data:`MAX_ACTIVE_SET_PASSES`, or no node is in contact.
    """
    active = np.ones(Wn.shape[0], bool)
    seen = set()
    for _ in range(MAX_ACTIVE_SET_PASSES):
        q0 = static_solve(K, Wn, Vt, nodes, active, f, mu)
        delta = Wn @ q0
        new = delta > 0 if unilateral else np.ones_like(active)
        key = new.tobytes()
        if np.array_equal(new, active) or key in seen:
            active = new
            break
        seen.add(key)
        active = new
    else:
        raise NumericalError("disc brake static solve: the active set did not settle")
    if not np.any(active):
        raise NumericalError("disc brake static solve: no node is in contact (check the actuation shapes)")
    return active, static_solve(K, Wn, Vt, nodes, active, f, mu)


def normal_offset(active, k0, kn, delta0):
    """Per node the compression delta_off at which the tangent law about the static state,
    P = P0 + k_n (delta - delta0) = k_n (delta - delta_off), is unloaded: P0 = k_hat_n A delta0
    (the static solve's law) and k_n = (k_hat_n + slope p0) A give
    delta_off = delta0 (k_n - k_hat_n A) / k_n.

    Parameters
    ----------
    active : numpy.ndarray of bool, shape (nodes,)
        The static active set.
    k0 : numpy.ndarray, shape (nodes,)
        k_hat_n A [N/m], the static solve's normal stiffness per node.
    kn : numpy.ndarray, shape (nodes,)
        The tangent normal stiffness (k_hat_n + slope p0) A [N/m] at the static pressure p0.
    delta0 : numpy.ndarray, shape (nodes,)
        Static compression [m].

    Returns
    -------
    numpy.ndarray, shape (nodes,), or None
        delta_off [m] (zero without a pressure slope and at nodes out of contact); None when zero
        everywhere.
    """
    off = np.where(active & (kn > 0), delta0 * (kn - k0) / np.where(kn > 0, kn, 1.0), 0.0)
    return off if np.any(off) else None


def clamped_active_set(
    K, Wn, Vt, law, active, offset, load_vector, load: float, mu: float, unilateral: bool
) -> np.ndarray:
    """Static state of the nonlinear (offset) law under a clamp ``load``:
    (K + K_c(active)) q = load ``load_vector`` + (Wn + mu Vt)^T diag(k_n active) delta_off over the
    nodes the law compresses (Wn q > delta_off), iterated from ``active`` until the set repeats.

    Parameters
    ----------
    K : numpy.ndarray, shape (n, n)
        Structural stiffness (support springs included: they act about q0).
    Wn, Vt : numpy.ndarray, shape (nodes, n)
        Normal and tangential rows per unit q.
    law : ContactNodes
        The per-node force law (``kn``, ``kt`` [N/m]).
    active : numpy.ndarray of bool, shape (nodes,)
        The starting active set (the static one).
    offset : numpy.ndarray, shape (nodes,)
        delta_off [m] of :func:`normal_offset`.
    load_vector : numpy.ndarray, shape (n,)
        Generalised force per 1 N of clamp.
    load : float
        Clamp force [N].
    mu : float
        Static friction coefficient mu_s.
    unilateral : bool
        Nodes out of compression leave the contact.

    Returns
    -------
    numpy.ndarray, shape (n,)
        The static state q.

    Raises
    ------
    NumericalError
        The set does not settle within :data:`MAX_ACTIVE_SET_PASSES`.
    """
    active, seen = active.copy(), set()
    for _ in range(MAX_ACTIVE_SET_PASSES):
        f = load * load_vector + (Wn + mu * Vt).T @ (law.kn * active * offset)
        q = static_solve(K, Wn, Vt, law, active, f, mu)
        new = (Wn @ q > offset) if unilateral else active
        if np.array_equal(new, active) or new.tobytes() in seen:
            return q
        seen.add(active.tobytes())
        active = new
    raise NumericalError("disc brake clamped state: the active set did not settle")
