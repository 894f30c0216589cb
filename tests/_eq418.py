"""Eq. (4.18) written out node by node (eqs. 4.16, 4.17, 4.20, 4.21): the independent
reference that the package's assembled linear contact models are checked against.

Only the modal shapes at the contact nodes (``phi_dn``, ``phi_dt``, ``phi_px``, ``phi_py``),
the structural matrices and the nodal contact coefficients are taken from the system; the
contact terms are summed here node by node, as printed in the thesis.
"""

import numpy as np

__all__ = ["contact_terms", "eq_4_18", "first_order", "nodal_coefficients"]


def nodal_coefficients(s, kn=None, kt=None, cn=None, ct=None):
    """Nodal contact coefficients [N/m, N s/m]: per-length values times the nodes' length
    shares (the system's own when a per-length value is not given)."""
    share = s.contact.length_shares(s.pin.depth)
    own = (s.kn, s.kt, s.cn, s.ct)
    return tuple(o if v is None else v * share for o, v in zip(own, (kn, kt, cn, ct)))


def contact_terms(s, mu, kn, kt, cn, ct):
    """(K_c, C_c) = sum over nodes h of (k_h G_h + k_t,h H_h, c_h G_h + c_t,h H_h), with
    G_h = left_h right_h^T (c1 = mu sin a - cos a, c2 = mu cos a + sin a) and
    H_h = -t_h t_h^T (eqs. 4.20-4.21)."""
    a = s.contact.alpha
    c1, c2 = mu * np.sin(a) - np.cos(a), mu * np.cos(a) + np.sin(a)
    K = np.zeros((s.n, s.n))
    C = np.zeros((s.n, s.n))
    for h in range(s.contact.nodes):
        left = np.concatenate([-mu * s.phi_dt[h] - s.phi_dn[h], c1 * s.phi_px[h] + c2 * s.phi_py[h]])
        right = np.concatenate([s.phi_dn[h], s.phi_px[h] * np.cos(a) - s.phi_py[h] * np.sin(a)])
        G = np.outer(left, right)
        tv = np.concatenate([-s.phi_dt[h], s.phi_px[h] * np.sin(a) + s.phi_py[h] * np.cos(a)])
        H = -np.outer(tv, tv)
        K += kn[h] * G + kt[h] * H
        C += cn[h] * G + ct[h] * H
    return K, C


def eq_4_18(s, mu, speed=0.0, **per_length):
    """(M, C, K) of eq. (4.18): structural matrices at disc speed ``speed`` minus the contact
    terms; ``per_length`` may override k_n, k_t, c_n, c_t (keys kn, kt, cn, ct)."""
    M0, C0, K0 = s.structural_matrices(speed=speed)
    Kc, Cc = contact_terms(s, mu, *nodal_coefficients(s, **per_length))
    return M0, C0 - Cc, K0 - Kc


def first_order(M, C, K):
    """State matrix of M q'' + C q' + K q = 0 in x = (q, q')."""
    n = M.shape[0]
    Mi = np.linalg.inv(M)
    return np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ C]])
