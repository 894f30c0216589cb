"""Mode tracking over speed by the MAC of the eigenvectors (thesis eq. 3.5, complex, phase-free).

Between consecutive speeds the modes are paired by the assignment that maximises the summed
MAC (Hungarian method, scipy ``linear_sum_assignment``, deterministic) on the cost
1 - MAC + |Delta lambda| / (|lambda_a| + |lambda_b|) (the eigenvalue term only separates
exact MAC ties, e.g. a double mode's two shapes); a pair with MAC below ``mac_min`` is not a
continuation: the mode at the new speed starts a track of its own (modes also enter and leave
a frequency band). Tracks are numbered in order of their first appearance (speed, then the
mode order at that speed: frequency, then real part).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from .._linalg import mac
from ..errors import ParameterError, check_range
from .qep import QepModes

__all__ = ["Track", "track_modes"]


@dataclass(frozen=True)
class Track:
    """One tracked mode: ``points`` = ((speed index, mode index, MAC to the previous point), ...)."""

    number: int
    points: tuple[tuple[int, int, float], ...]


def _pairing(a: QepModes, b: QepModes, mac_min: float) -> dict[int, tuple[int, float]]:
    """Mode of ``b`` -> (mode of ``a``, MAC) for the accepted pairs."""
    if a.eigenvalues.size == 0 or b.eigenvalues.size == 0:
        return {}
    if a.vectors is None or b.vectors is None:
        raise ParameterError("tracking", "no eigenvectors", "needs the eigenvectors at every speed")
    m = mac(a.vectors, b.vectors)
    la, lb = a.eigenvalues[:, None], b.eigenvalues[None, :]
    cost = 1.0 - m + np.abs(la - lb) / (np.abs(la) + np.abs(lb) + 1e-300)
    rows, cols = linear_sum_assignment(cost)
    return {int(j): (int(i), float(m[i, j])) for i, j in zip(rows, cols) if m[i, j] >= mac_min}


def track_modes(results: list[QepModes], mac_min: float = 0.8) -> list[Track]:
    """Tracks through ``results`` (one :class:`QepModes` per speed, in speed order).

    Parameters
    ----------
    results : list of QepModes
        Modes with eigenvectors at each speed.
    mac_min : float
        Smallest MAC that continues a track.

    Returns
    -------
    list of Track
    """
    mac_min = check_range("tracking.mac_min", mac_min, 0.0, 1.0)
    tracks: list[list[tuple[int, int, float]]] = []
    owner: dict[int, int] = {}  # mode index at the previous speed -> track
    for s, res in enumerate(results):
        pairs = _pairing(results[s - 1], res, mac_min) if s else {}
        new_owner = {}
        for j in range(res.eigenvalues.size):
            if j in pairs and pairs[j][0] in owner:
                t = owner[pairs[j][0]]
                tracks[t].append((s, j, pairs[j][1]))
            else:
                t = len(tracks)
                tracks.append([(s, j, float("nan"))])
            new_owner[j] = t
        owner = new_owner
    return [Track(k, tuple(pts)) for k, pts in enumerate(tracks)]
