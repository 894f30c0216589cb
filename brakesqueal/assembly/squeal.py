"""The squeal measures of the brake unit and the run summaries: velocity level, the one
"squeal present" criterion and the squeal frequency.

Over an analysis window of samples of the disc out-of-plane velocity at the contact centre
[m/s]: the level is the RMS in dB re 1e-9 m/s (:func:`level_db`), squeal is present when the
level of every one of SQUEAL_PARTS equal parts of the window is at least SQUEAL_THRESHOLD and
the last part is at most SQUEAL_MAX_FALL_DB below the first (:func:`squeal_present`), and the
squeal frequency is the mean period between upward zero crossings with hysteresis
(:func:`crossing_frequency`). :mod:`brakesqueal.assembly.brake` re-exports these names.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "VELOCITY_REFERENCE",
    "SQUEAL_THRESHOLD",
    "SQUEAL_PARTS",
    "SQUEAL_MAX_FALL_DB",
    "level_db",
    "squeal_levels_db",
    "squeal_criterion",
    "squeal_present",
    "crossing_frequency",
]

VELOCITY_REFERENCE = 1e-9  # reference of the velocity level in dB [m/s] (ISO 1683)
# The "squeal present" criterion (see squeal_present). Threshold 1e-3 m/s RMS = 120 dB re 1e-9 m/s:
# above coincidence (~630 Hz for the 20 mm steel disc) a disc face radiates with efficiency ~1, so
# 1e-3 m/s RMS at the contact (a quarter of its mean square over both faces, 0.14 m^2) radiates
# ~72 dB re 1 pW, ~68 dB(A) at 0.5 m: the order of the 70 dB(A) from which SAE J2521 counts a
# squeal event. The thesis' smallest limit cycle (1 rev/min) is 13 dB above it, the suppressed
# twelve-mass residual (Fig. 5.16) ~90 dB below it.
SQUEAL_THRESHOLD = 1e-3  # [m/s] RMS
SQUEAL_PARTS = 4  # the analysis window is split into this many equal parts
SQUEAL_MAX_FALL_DB = 6.0  # largest fall from the first part's level to the last's [dB]


def level_db(level: float) -> float:
    """Velocity level 20 log10(level / 1e-9 m/s) [dB] (reference VELOCITY_REFERENCE, ISO 1683),
    floored at -60 dB (a zero level).

    Parameters
    ----------
    level : float
        RMS velocity [m/s], >= 0.

    Returns
    -------
    float
        The level [dB re 1e-9 m/s], >= -60.
    """
    return float(20 * np.log10(max(level, 1e-3 * VELOCITY_REFERENCE) / VELOCITY_REFERENCE))


def squeal_levels_db(v: np.ndarray, parts: int = SQUEAL_PARTS) -> list[float]:
    """RMS level [dB re 1e-9 m/s] (:func:`level_db`) of each of ``parts`` equal parts of the samples ``v``.

    Parameters
    ----------
    v : array_like, shape (k,)
        Samples of the disc out-of-plane velocity at the contact [m/s], equally spaced in time.
    parts : int
        Number of parts (``numpy.array_split``: the first ``k % parts`` one sample longer).

    Returns
    -------
    list of float
        The ``parts`` levels [dB], first part first.
    """
    return [level_db(float(np.sqrt(np.mean(p * p)))) for p in np.array_split(np.asarray(v, float), parts)]


def squeal_criterion(threshold: float = SQUEAL_THRESHOLD) -> dict:
    """The criterion of :func:`squeal_present` as reported in summaries.

    Parameters
    ----------
    threshold : float
        RMS level threshold [m/s] (default SQUEAL_THRESHOLD, 1e-3 m/s = 120 dB re 1e-9 m/s).

    Returns
    -------
    dict
        ``threshold_m_per_s``, ``threshold_db``, ``parts`` (SQUEAL_PARTS), ``max_fall_db``
        (SQUEAL_MAX_FALL_DB) and ``rule``, the criterion in words.
    """
    return {
        "threshold_m_per_s": threshold,
        "threshold_db": level_db(threshold),
        "parts": SQUEAL_PARTS,
        "max_fall_db": SQUEAL_MAX_FALL_DB,
        "rule": f"RMS disc out-of-plane velocity at the contact in each of {SQUEAL_PARTS} equal parts of the "
        f"analysis window >= threshold, last part at most {SQUEAL_MAX_FALL_DB:g} dB below the first",
    }


def squeal_present(v: np.ndarray, threshold: float = SQUEAL_THRESHOLD) -> bool:
    """The one "squeal present" criterion (brake FMU flag, run and stop summaries): over an
    analysis window of samples ``v`` of the disc out-of-plane velocity at the contact [m/s],
    (a) sustained: the RMS level of each of its SQUEAL_PARTS equal parts is at least
    ``threshold`` (default 1e-3 m/s = 120 dB re 1e-9 m/s), and (b) growing or a limit
    cycle: the last part's level is at most SQUEAL_MAX_FALL_DB below the first's (a dying
    transient or a decaying ringing fails, even while still loud).

    Parameters
    ----------
    v : array_like, shape (k,)
        Velocity samples [m/s] over the analysis window, equally spaced in time.
    threshold : float
        RMS level threshold [m/s].

    Returns
    -------
    bool
        Whether squeal is present; False for fewer than two samples per part.
    """
    v = np.asarray(v, float)
    if v.size < 2 * SQUEAL_PARTS:
        return False
    db = squeal_levels_db(v)
    return bool(min(db) >= level_db(threshold) and db[-1] >= db[0] - SQUEAL_MAX_FALL_DB)


def crossing_frequency(x: np.ndarray, dt: float) -> float:
    """Mean frequency of a sampled oscillation [Hz] from its upward zero crossings
    (mean removed); a crossing counts only after the signal has been below -a and before
    it reaches +a (a = 0.5 RMS), so harmonics and noise do not add crossings; crossing
    times by linear interpolation, f = (k - 1) / (t_k - t_1) over the k counted crossings.

    Parameters
    ----------
    x : array_like, shape (k,)
        Samples of the signal (any unit).
    dt : float
        Sample interval [s].

    Returns
    -------
    float
        The frequency [Hz]; 0 for fewer than three counted crossings or a constant signal.
    """
    x = np.asarray(x, float) - np.mean(x)
    a = 0.5 * np.sqrt(np.mean(x * x))
    if not a > 0:
        return 0.0
    up = np.flatnonzero((x[:-1] < a) & (x[1:] >= a)) + 1  # reaching +a
    down = np.flatnonzero((x[:-1] > -a) & (x[1:] <= -a)) + 1  # reaching -a
    events = np.concatenate([up, down])
    kinds = np.concatenate([np.ones(up.size, bool), np.zeros(down.size, bool)])
    order = np.argsort(events, kind="stable")
    events, kinds = events[order], kinds[order]
    armed = kinds[1:] & ~kinds[:-1]  # an up event right after a down event
    ups = events[1:][armed]
    zc = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))  # x[k] < 0 <= x[k+1]
    j = np.searchsorted(zc, ups, side="right") - 1  # last zero crossing before each counted up event
    k = zc[j[j >= 0]]
    if k.size < 3:
        return 0.0
    tc = (k + x[k] / (x[k] - x[k + 1])) * dt
    return float((k.size - 1) / (tc[-1] - tc[0]))
