"""Numbers of a run over whole disc revolutions, read back from its output folder
(``timeseries.csv``, ``summary.json``, ``scenario.json`` of ``brakesqueal run``): the columns
of the run, the positions of the mistuning masses relative to the pin, the extrema of the
squeal frequency track and the statistics written to ``revolution_summary.json`` (frequency
range, cycles per revolution and envelope range over the whole settled part of the run; the
run summary tracks only its second half).

A point mass splits the 3ND pair into a "cosine" and a "sine" mode; the pin excites the
cosine mode when the mass is 60 k deg from it (frequency minimum) and the sine mode at
30 + 60 k deg (maximum): six cycles per revolution (thesis Sec. 5.4.2). The figures drawn
from these numbers are in :mod:`brakesqueal.reports.revolution_plots`.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..analysis.signals import envelope
from .plots import frequency_track

__all__ = ["load_run", "mass_angles_deg", "frequency_extrema", "revolution_statistics"]

_COLUMNS = ("time", "disc_normal_velocity")
_TRACK_WINDOW_S = 0.05  # Hann window of the frequency track (as spectrogram.png)
_SMOOTH_S = 0.25  # moving average of the frequency track before picking extrema
_EDGE_S = 0.05  # envelope end effects dropped
_MIN_SWING_HZ = 1.0  # a smoothed frequency track varying less is flat (tuned disc): no cycles counted


def load_run(folder: str | Path) -> dict:
    """The columns of ``timeseries.csv`` named in ``_COLUMNS`` (header 'name [unit]'),
    with ``summary`` and ``scenario`` (the JSON files of the run).

    Parameters
    ----------
    folder : str or Path
        A run's results folder.

    Returns
    -------
    dict
        Column name to ndarray (SI units), 'summary' and 'scenario' dicts.
    """
    folder = Path(folder)
    path = folder / "timeseries.csv"
    with path.open() as fh:
        names = [h.split(" [")[0].strip() for h in fh.readline().split(",")]
    cols = [names.index(c) for c in _COLUMNS]
    data = np.loadtxt(path, delimiter=",", skiprows=1, usecols=cols)
    run = {c: data[:, i] for i, c in enumerate(_COLUMNS)}
    run["summary"] = json.loads((folder / "summary.json").read_text())
    run["scenario"] = json.loads((folder / "scenario.json").read_text())
    return run


def _speed_rad_s(scenario: dict) -> float:
    drive = scenario["drive"]
    if drive.get("profile"):
        raise ValueError("revolution plots need a constant drive speed (drive.profile is set)")
    return float(drive["speed_rpm"]) * 2 * np.pi / 60.0


def mass_angles_deg(scenario: dict, t: np.ndarray) -> np.ndarray:
    """Angle of each mistuning mass from the pin, anticlockwise, in [0, 360) deg:
    phi_k(t) = phi_k(0) + Omega t (the disc turns anticlockwise; phi = 180 deg is opposite
    the pin, Sec. 5.4.2). Shape (masses, len(t)).

    Parameters
    ----------
    scenario : dict
        The run's scenario.json.
    t : ndarray
        Times [s].

    Returns
    -------
    ndarray, shape (masses, len(t))
        Angles [deg].
    """
    om = _speed_rad_s(scenario)
    start = [float(m["angle_deg"]) for m in scenario["disc"].get("mistuning", [])]
    return np.array([np.mod(a + np.degrees(om * t), 360.0) for a in start]).reshape(len(start), np.size(t))


def _settled(t: np.ndarray, summary: dict) -> np.ndarray:
    """Samples after the build-up: 0.2 s past the end of the growth-rate window (or the
    first 10 % of the run when there is none)."""
    window = summary.get("growth_window_s")
    t0 = window[1] + 0.2 if window else 0.1 * t[-1]
    return t >= min(t0, 0.5 * t[-1])


def _edge(t: np.ndarray) -> int:
    """Samples dropped at the ends of the band-passed envelope (filter end effects): 50 ms."""
    return max(1, int(_EDGE_S / (t[1] - t[0])))


def _moving_average(x: np.ndarray, n: int) -> np.ndarray:
    n = max(1, min(n, x.size))
    pad = np.pad(x, (n // 2, n - 1 - n // 2), mode="edge")
    return np.convolve(pad, np.ones(n) / n, mode="valid")


def frequency_extrema(tt: np.ndarray, f: np.ndarray, min_swing_hz: float = _MIN_SWING_HZ):
    """Indices of the minima and maxima of the smoothed frequency track ``f`` (moving
    average over ``_SMOOTH_S``) with a prominence of at least a quarter of its swing and
    of ``min_swing_hz``; empty when the track is flat (tuned disc).

    Parameters
    ----------
    tt : ndarray
        Uniform times of the track [s].
    f : ndarray
        Frequency track [Hz].
    min_swing_hz : float
        Smallest prominence of an extremum [Hz].

    Returns
    -------
    fs : ndarray
        The smoothed track [Hz].
    lo, hi : ndarray of int
        Indices of its minima and maxima.
    """
    from scipy.signal import find_peaks

    fs = _moving_average(f, int(round(_SMOOTH_S / (tt[1] - tt[0]))))
    prom = max(0.25 * (fs.max() - fs.min()), min_swing_hz)
    lo, _ = find_peaks(-fs, prominence=prom)
    hi, _ = find_peaks(fs, prominence=prom)
    return fs, lo, hi


def _cycles_per_revolution(tt: np.ndarray, f: np.ndarray, om: float) -> float:
    """Dominant frequency of the detrended frequency track times the revolution time
    2 pi / Omega (the method of the run summary, here over the whole settled track)."""
    n = 8 * tt.size
    spec = np.abs(np.fft.rfft(f - np.polyval(np.polyfit(tt, f, 1), tt), n))
    cyc = np.fft.rfftfreq(n, tt[1] - tt[0])
    return float(cyc[1 + int(np.argmax(spec[1:]))] * 2 * np.pi / om)


def _centre_frequency(summary: dict) -> float:
    """The squeal frequency, or without squeal (``squeal_present`` false: null) the vibration's
    own dominant frequency, around which the tracks and harmonics are drawn [Hz]."""
    f0 = summary.get("squeal_frequency_hz")
    return float(f0 if f0 is not None else summary["vibration_frequency_hz"])


def revolution_statistics(run: dict) -> dict:
    """Headline numbers over the whole settled part of the run (after the build-up): range
    of the frequency track (raw and smoothed), cycles per revolution, envelope range, and
    the angles of mass 1 from the pin at the frequency minima and maxima [deg]. Cycles per
    revolution are None for a flat track (smoothed swing below ``_MIN_SWING_HZ``).

    Parameters
    ----------
    run : dict
        A run of :func:`load_run`.

    Returns
    -------
    dict
        Frequencies [Hz], cycles per revolution, envelope [m/s], mass angles [deg] and
        'track' (tt [s], f, fs [Hz], minima, maxima).
    """
    t, v, s = run["time"], run["disc_normal_velocity"], run["summary"]
    om = _speed_rad_s(run["scenario"])
    sel = _settled(t, s)
    f0 = _centre_frequency(s)
    tt, f, _ = frequency_track(t[sel], v[sel], f0, _TRACK_WINDOW_S)
    fs, lo, hi = frequency_extrema(tt, f)
    env = envelope(t, v, f0)[sel]
    edge = _edge(t)
    env = env[edge:-edge]
    phi = mass_angles_deg(run["scenario"], tt)
    return {
        "settled_from_s": float(t[sel][0]),
        "revolutions": float(om * (tt[-1] - tt[0]) / (2 * np.pi)),
        "squeal_frequency_min_hz": float(f.min()),
        "squeal_frequency_max_hz": float(f.max()),
        "smoothed_frequency_min_hz": float(fs.min()),
        "smoothed_frequency_max_hz": float(fs.max()),
        "frequency_cycles_per_revolution": (
            _cycles_per_revolution(tt, f, om) if fs.max() - fs.min() >= _MIN_SWING_HZ else None
        ),
        "envelope_min": float(env.min()),
        "envelope_max": float(env.max()),
        "envelope_median": float(np.median(env)),
        "frequency_minima_mass_angle_deg": phi[0, lo].tolist() if phi.size else [],
        "frequency_maxima_mass_angle_deg": phi[0, hi].tolist() if phi.size else [],
        "track": (tt, f, fs, lo, hi),
    }
