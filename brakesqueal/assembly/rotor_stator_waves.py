"""Travelling waves of the modes of a rotating disc (thesis Secs. 2.3.1.2-2.3.4).

Travelling-wave convention (stationary frame, theta anticlockwise = direction of disc
rotation): a mode x(t) = Re(q e^{i omega t}), omega > 0, has n-ND displacement
    sum_m W_m(r) (q_c cos n theta + q_s sin n theta) = Re[e^{i omega t}(F e^{-i n theta} + B e^{+i n theta})]
with F = (q_c + i q_s)/2 the forward wave, cos(n theta - omega t), travelling towards
+theta, and B = (q_c - i q_s)/2 the backward wave. Pure forward: q_s = -i q_c; pure
backward: q_s = +i q_c. Checked against the free rotating disc, whose upper apparent
frequency omega + n Omega is the forward wave (Sec. 2.3.1.2, eq. 2.18).

Observer at (r0, theta_b0 + Omega_b t) (eq. 2.16) sees the forward wave of a mode at
omega - n Omega_b and the backward one at omega + n Omega_b: sidebands 2 n Omega_b apart
for a single combined mode (Sec. 2.3.4, Fig. 2.12). (For the free disc the two waves
are two modes, omega +- n Omega, and the observer sees them 2 n (Omega - Omega_b) apart.)
"""

from __future__ import annotations

import numpy as np

from ..components.disc import Disc
from ..errors import ParameterError

__all__ = ["wave_content", "classify_wave", "observer_sidebands"]


def wave_content(disc: Disc, vector, n: int, radius: float | None = None):
    """(forward, backward, total) squared amplitudes of the n-ND content of a mode vector
    (module docstring: F = (q_c + i q_s)/2, B = (q_c - i q_s)/2).

    radius=None sums |F_m|^2, |B_m|^2 over the (n, m) pairs in modal coordinates; a radius
    sums W_m(radius) F_m first (the displacement seen at that radius). ``total`` is the
    squared norm of the disc part of ``vector`` (same weighting), for purity checks.

    Parameters
    ----------
    disc : Disc
        The modal disc the vector's first ``disc.n_modes`` entries refer to.
    vector : array_like of complex
        A mode vector (disc modal coordinates first).
    n : int
        Number of nodal diameters, >= 1.
    radius : float, optional
        Radius [m] at which the waves are summed (None: modal coordinates).

    Returns
    -------
    (float, float, float)
        |F|^2, |B|^2 and the total (units of the vector squared, times W^2 with a radius).

    Raises
    ------
    ParameterError
        n < 1, or the disc has no n-ND mode.
    """
    n = int(n)
    if n < 1:
        raise ParameterError("n", n, "must be >= 1 (travelling waves need nodal diameters)")
    q = np.asarray(vector)[: disc.n_modes]
    index = {(a, b, c): i for i, (a, b, c) in enumerate(zip(disc.n, disc.m, disc.kind))}
    ms = sorted({int(b) for a, b in zip(disc.n, disc.m) if a == n})
    if not ms:
        raise ParameterError("n", n, "the disc has no mode with this number of nodal diameters")
    if radius is None:
        F = np.array([(q[index[(n, b, 1)]] + 1j * q[index[(n, b, -1)]]) / 2 for b in ms])
        B = np.array([(q[index[(n, b, 1)]] - 1j * q[index[(n, b, -1)]]) / 2 for b in ms])
        return float(np.sum(np.abs(F) ** 2)), float(np.sum(np.abs(B) ** 2)), float(np.sum(np.abs(q) ** 2))
    W = disc._profile(np.array([float(radius)]))[0][:, 0]
    Fs = sum(W[index[(n, b, 1)]] * (q[index[(n, b, 1)]] + 1j * q[index[(n, b, -1)]]) / 2 for b in ms)
    Bs = sum(W[index[(n, b, 1)]] * (q[index[(n, b, 1)]] - 1j * q[index[(n, b, -1)]]) / 2 for b in ms)
    return float(abs(Fs) ** 2), float(abs(Bs) ** 2), float(np.sum(np.abs(W * q) ** 2))


def classify_wave(disc: Disc, vector, n: int, tol: float = 1e-2, radius: float | None = None):
    """("forward" | "backward" | "mixed" | "none", index) for the n-ND content of a mode.

    index = (|F|^2 - |B|^2) / (|F|^2 + |B|^2) in [-1, 1]; forward if index >= 1 - tol,
    backward if <= -1 + tol; "none" if the mode has no n-ND content (< 1e-12 of total).

    Parameters
    ----------
    disc : Disc
        The modal disc.
    vector : array_like of complex
        A mode vector (disc modal coordinates first).
    n : int
        Number of nodal diameters, >= 1.
    tol : float
        Tolerance on the index for a pure wave.
    radius : float, optional
        Radius [m] at which the waves are summed (:func:`wave_content`).

    Returns
    -------
    (str, float)
        The kind and the travelling-wave index (0 for "none").
    """
    f, b, tot = wave_content(disc, vector, n, radius)
    if f + b <= 1e-12 * max(tot, 1e-300):
        return "none", 0.0
    idx = (f - b) / (f + b)
    if idx >= 1 - tol:
        return "forward", idx
    if idx <= -1 + tol:
        return "backward", idx
    return "mixed", idx


def observer_sidebands(frequency_hz: float, n: int, observer_speed: float):
    """(forward, backward) frequencies [Hz] at which an observer turning at
    ``observer_speed`` [rad/s] sees the n-ND waves of a mode at ``frequency_hz`` in the
    stationary frame: f - n Omega_b / 2pi and f + n Omega_b / 2pi (eq. 2.16, Sec. 2.3.4).

    Parameters
    ----------
    frequency_hz : float or numpy.ndarray
        Frequency of the mode in the stationary frame [Hz].
    n : int
        Number of nodal diameters.
    observer_speed : float
        Observer speed Omega_b [rad/s].

    Returns
    -------
    (float, float)
        The forward and the backward wave's frequency [Hz] seen by the observer.
    """
    d = n * observer_speed / (2 * np.pi)
    return frequency_hz - d, frequency_hz + d
