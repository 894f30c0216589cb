"""The pin-on-disc linear model split into the speed-dependent matrices of the QEP form
(:mod:`brakesqueal.analysis.qep`): M q'' + D(W) q' + K(W) q = 0 with
    D(W) = D1 + DR / W + W DG,   K(W) = K1 + KR + W^2 KGEO + W KW,
each matrix at unit speed, in the model's coordinates q = [q_d, q_p] (disc modes, pin modes).

From the model's physics (disc: eqs. 2.5-2.8, C.5-C.7 as in :mod:`brakesqueal.components.disc`;
contact: eqs. 4.12-4.18 as in :func:`brakesqueal.components.contact.contact_matrices`):

====== =====================================================================================
M      blkdiag(I + L, I): unit modal masses, L the mistuning masses at angle 0 (eq. C.5)
D1     blkdiag(D, C_pin) + C_c(mu, 0): modal damping D = diag(2 zeta omega) of the disc, the
       pin's damping, the contact dampers with their friction part (Wn + mu Vt)^T c_n Wn
DR     Vt^T diag(P0 dmu/dV / r) Vt: the friction's velocity dependence, P0 dmu/dV / V0 with
       V0 = W r (only with the friction slope, and only at nodes where V0 = W r is above the
       contact's minimum reference speed; elsewhere the term is speed-independent and in D1)
DG     blkdiag(2 G + P / W, 0): the E term of eq. 2.6 and the masses' Coriolis term (eq. C.6)
K1     blkdiag(F + dW/dt G + S_dot, K_pin) + K_c(0): the stationary stiffness, the drive's
       acceleration term (zero at constant speed) and the contact springs
KR     mu Vt^T diag(k_n) Wn: the non-symmetric friction stiffness (eq. 4.18's mu part)
KGEO   blkdiag(-N2 + S / W^2, 0): the J term of eq. 2.8 and the masses' centripetal term (C.7)
KW     blkdiag(D G, 0): modal damping acting in the rotating disc (not in the Graebner form)
====== =====================================================================================

mu is frozen at the operating point (mu(V = 1): the relative sliding speed is the disc speed
at every W) and P0 is the nodal normal force of the steady sliding equilibrium at the model's
own speed; both are taken as speed-independent (the equilibrium's speed dependence through the
disc's J term moves P0 by 2.3e-7 relative at 10.5 rad/s and 2.3e-5 at 105 rad/s against the
default scenario's 0.42 rad/s).
:func:`reassembly_error` checks the split against :func:`~.linear.linear_model` at the model's speed.
"""

from __future__ import annotations

import numpy as np
from scipy import linalg

from ..components.contact import contact_matrices
from .linear import linear_model, second_order_form
from .pin_on_disc import PinOnDisc

__all__ = ["speed_matrices", "reassembly_error"]


def _disc_parts(s: PinOnDisc) -> dict:
    """Disc blocks (nd x nd) at unit speed."""
    d = s.disc
    nd = s.nd
    G = d._G
    Dm = np.diag(2.0 * d.zeta * d.omega)
    acc, ang = s.drive.acceleration(0.0), 0.0
    L, P1, S1 = d.mistuning_matrices(1.0, 0.0, ang)
    _, _, Sa = d.mistuning_matrices(0.0, acc, ang)
    return {
        "M": np.eye(nd) + L,
        "D1": Dm,
        "DG": 2.0 * G + P1,
        "K1": np.diag(d.omega**2) + acc * G + Sa,
        "KGEO": -np.diag(d.n.astype(float) ** 2) + S1,
        "KW": Dm @ G,
    }


def speed_matrices(s: PinOnDisc, mu0: float | None = None, with_friction_slope: bool = False) -> dict:
    """The matrices M, D1, DR, DG, K1, KR, KGEO, KW of ``s`` at unit speed (module docstring).

    Parameters
    ----------
    s : PinOnDisc
        The system; its drive gives the operating speed (for P0 and the minimum reference speed).
    mu0 : float or None
        Friction coefficient (default mu(V = 1) of the friction law).
    with_friction_slope : bool
        Include DR (the P0 dmu/dV term).

    Returns
    -------
    dict
        Name -> dense ndarray (n x n); DR only with the slope; plus 'speed_rad_per_s' (float).
    """
    law = s.contact.friction
    mu = float(law.mu(np.array(1.0))) if mu0 is None else float(mu0)
    npn = s.np_
    disc = _disc_parts(s)
    Mp, Cp, Kp = s.pin.structural_matrices()
    zp = np.zeros((npn, npn))
    Cc, Kc0 = contact_matrices(s.Wn, s.Vt, s.kn, s.cn, s.kt, s.ct, mu)
    _, Kc_mu = contact_matrices(s.Wn, s.Vt, s.kn, s.cn, s.kt, s.ct, 0.0)
    out = {
        "M": linalg.block_diag(disc["M"], Mp),
        "D1": linalg.block_diag(disc["D1"], Cp) + Cc,
        "DG": linalg.block_diag(disc["DG"], zp),
        "K1": linalg.block_diag(disc["K1"], Kp) + Kc_mu,
        "KR": Kc0 - Kc_mu,
        "KGEO": linalg.block_diag(disc["KGEO"], zp),
        "KW": linalg.block_diag(disc["KW"], zp),
    }
    speed = float(s.drive.speed(0.0))
    if with_friction_slope:
        q0 = s.sliding_initial_state(0.0)[: s.n]
        p0 = s.contact_state(0.0, q0, np.zeros(s.n)).normal_force
        slope = float(law.dmu(np.array(1.0)))
        v0 = s.reference_speed(0.0)
        scales = abs(speed) * s.radii >= s.contact.min_reference_speed  # V0 = |W| r at these nodes
        unit = np.where(scales, p0 * slope / s.radii, 0.0)  # P0 dmu/dV / r: DR / W = P0 dmu/dV / V0
        fixed = np.where(scales, 0.0, p0 * slope / v0)
        out["DR"] = s.Vt.T @ (unit[:, None] * s.Vt)
        out["D1"] = out["D1"] + s.Vt.T @ (fixed[:, None] * s.Vt)
    out["speed_rad_per_s"] = speed
    return out


def reassembly_error(s: PinOnDisc, mats: dict, mu0: float | None = None, with_friction_slope: bool = False) -> float:
    """max |M^-1 X(W0) - X_lin| / max |X_lin| over X = D, K at the model's speed W0, against the
    second-order form of :func:`~.linear.linear_model` (its M = I, forces divided by the masses):
    D(W) = D1 + W DG + DR / W, K(W) = K1 + KR + W^2 KGEO + W KW.

    Parameters
    ----------
    s : PinOnDisc
        The model the matrices were built from.
    mats : dict
        :func:`speed_matrices`' dict (M, D1, DG (, DR), K1, KR, KGEO, KW, speed_rad_per_s).
    mu0 : float, optional
        Friction coefficient [-] of the reference linear model (default mu(V = 1)).
    with_friction_slope : bool
        Keep the friction law's slope term in the reference.

    Returns
    -------
    float
        The larger of the two relative errors [-] (rounding level when the forms agree).
    """
    w = float(mats["speed_rad_per_s"])
    D = mats["D1"] + w * mats["DG"] + (mats["DR"] / w if "DR" in mats else 0.0)
    K = mats["K1"] + mats["KR"] + w * w * mats["KGEO"] + w * mats["KW"]
    law = s.contact.friction
    mu = float(law.mu(np.array(1.0))) if mu0 is None else float(mu0)
    _, C_lin, K_lin = second_order_form(linear_model(s, mu, with_friction_slope), s.nd, s.np_)
    err = 0.0
    for mine, ref in ((D, C_lin), (K, K_lin)):
        err = max(err, float(np.max(np.abs(np.linalg.solve(mats["M"], mine) - ref)) / np.max(np.abs(ref))))
    return err
