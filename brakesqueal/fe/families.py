"""Mode families by AutoMAC of the cross-section DOFs (thesis Sec. 3.4.4, eq. 3.5, Sec. 3.4.6.2).

The cross-section is taken along an antinode of the disc's transverse displacement: for a
cosine member at theta = 0, where u_r = U_r, u_theta = 0, u_z = U_z (n >= 1); at n = 0 the
section is the same at every angle (U_r, U_theta, U_z). Eq. (3.5):
    AutoMAC(i, j) = |psi_j^T psi_i|^2 / ((psi_j^T psi_j)(psi_i^T psi_i)).
Families link modes of consecutive Fourier orders. Links are taken strongest first; two
family pieces are joined only if (a) the link's AutoMAC >= ``link`` and (b) the mean AutoMAC
over *all* member pairs of the two pieces >= ``join`` - the caveat of Sec. 3.4.6.2: pieces
are joined by their whole correlation, not by their end points alone.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from .fourier import SectionModes

__all__ = ["antinode_vectors", "automac", "families"]


def antinode_vectors(modes: SectionModes) -> np.ndarray:
    """psi of every mode (k, 3 N): section DOFs at the antinode of u_z.

    Parameters
    ----------
    modes : SectionModes
        Fourier-path modes (k modes, N section nodes).

    Returns
    -------
    ndarray, shape (k, 3 N)
        Section amplitudes (U_r, U_theta, U_z) of each mode with U_theta = 0 for n >= 1.
    """
    psi = modes.shapes.copy()
    psi[modes.order > 0, :, 1] = 0.0  # u_theta = U_theta sin(n * 0) = 0 at the antinode
    return psi.reshape(modes.n_modes, -1)


def automac(psi: np.ndarray) -> np.ndarray:
    """Eq. (3.5) for all pairs of rows of ``psi``.

    Parameters
    ----------
    psi : array_like, shape (k, d)
        One vector per mode.

    Returns
    -------
    ndarray, shape (k, k)
        AutoMAC values in [0, 1], eq. (3.5).

    Raises
    ------
    ParameterError
        A row of ``psi`` is zero.
    """
    psi = np.asarray(psi, float)
    g = psi @ psi.T
    d = np.diag(g)
    if np.any(d <= 0):
        raise ParameterError("automac.psi", int(np.argmin(d)), "every mode needs a non-zero cross-section vector")
    return g**2 / np.outer(d, d)


def families(modes: SectionModes, link: float = 0.6, join: float = 0.3) -> list[list[int]]:
    """Families as lists of mode indices ordered by Fourier order (module docstring).

    Pass 1 chains modes of consecutive orders through links >= ``link`` whose pieces also
    correlate on average (>= ``join``); pass 2 joins the remaining pieces whose last and
    first orders are consecutive, best mean AutoMAC first, if that mean is >= ``join``,
    whatever their end-point link (Step 2 of Sec. 3.4.6.2).

    Parameters
    ----------
    modes : SectionModes
        Fourier-path modes.
    link : float
        Smallest AutoMAC (eq. 3.5) of a chaining link between consecutive orders [-].
    join : float
        Smallest mean AutoMAC of two pieces to be joined [-].

    Returns
    -------
    list of list of int
        Mode indices of each family, by Fourier order; families sorted by their first mode's
        frequency.
    """
    mac = automac(antinode_vectors(modes))
    order = modes.order
    fam = {k: [k] for k in range(modes.n_modes)}
    owner = list(range(modes.n_modes))

    def merge(a, b):
        fam[a] = fam[a] + fam[b]
        for k in fam[b]:
            owner[k] = a
        del fam[b]

    pairs = [
        (mac[i, j], i, j)
        for i in range(modes.n_modes)
        for j in range(modes.n_modes)
        if order[j] == order[i] + 1 and mac[i, j] >= link
    ]
    for _, i, j in sorted(pairs, reverse=True):
        a, b = owner[i], owner[j]
        if a != b and fam[a][-1] == i and fam[b][0] == j and np.mean(mac[np.ix_(fam[a], fam[b])]) >= join:
            merge(a, b)
    while True:
        best = None
        for a, fa in fam.items():
            for b, fb in fam.items():
                if order[fb[0]] != order[fa[-1]] + 1:
                    continue
                score = float(np.mean(mac[np.ix_(fa, fb)]))
                if score >= join and (best is None or score > best[0]):
                    best = (score, a, b)
        if best is None:
            break
        merge(best[1], best[2])
    return sorted(fam.values(), key=lambda f: (modes.frequencies_hz[f[0]], f[0]))
