"""Signal analysis of simulated (or measured) responses: squeal frequency, envelope,
build-up growth rate and limit-cycle amplitude."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize, signal

__all__ = [
    "dominant_frequency",
    "envelope",
    "fit_periodic",
    "fit_growth_rate",
    "SquealMetrics",
    "squeal_metrics",
    "LIMIT_CYCLE_SHARE",
]

LIMIT_CYCLE_SHARE = 0.2  # the "limit cycle" window of run summaries and sweeps: the last 20 % of the samples


def dominant_frequency(t: np.ndarray, x: np.ndarray, fmin: float = 50.0) -> float:
    """Frequency [Hz] of the largest spectral peak above ``fmin``: Hann window, zero
    padding x8 and parabolic interpolation of the log-magnitude peak.

    Parameters
    ----------
    t : ndarray
        Sample times [s], equally spaced.
    x : ndarray
        The signal at ``t`` (any unit; its mean is removed).
    fmin : float
        Peaks below this frequency [Hz] are ignored.

    Returns
    -------
    float
        The peak's frequency [Hz].
    """
    dt = float(np.mean(np.diff(t)))
    x = np.asarray(x, float) - np.mean(x)
    nfft = 8 * int(2 ** np.ceil(np.log2(x.size)))
    spec = np.abs(np.fft.rfft(x * np.hanning(x.size), nfft))
    f = np.fft.rfftfreq(nfft, dt)
    spec[f < fmin] = 0.0
    k = int(np.argmax(spec))
    if 0 < k < spec.size - 1 and spec[k - 1] > 0 and spec[k + 1] > 0:
        a, b, c = np.log(spec[k - 1 : k + 2])
        k = k + 0.5 * (a - c) / (a - 2 * b + c)
    return float(k * (f[1] - f[0]))


def envelope(t: np.ndarray, x: np.ndarray, f0: float, bandwidth: float = 0.2) -> np.ndarray:
    """Amplitude envelope of ``x`` in the band f0 (1 +- bandwidth/2): zero-phase
    Butterworth band-pass, then the modulus of the analytic signal (Hilbert).

    Parameters
    ----------
    t : ndarray
        Sample times [s], equally spaced.
    x : ndarray
        The signal at ``t``.
    f0 : float
        Centre of the band [Hz] (the squeal frequency).
    bandwidth : float
        Relative width of the band [-].

    Returns
    -------
    ndarray
        The envelope at ``t``, in the unit of ``x``.
    """
    fs = 1.0 / float(np.mean(np.diff(t)))
    lo, hi = f0 * (1 - bandwidth / 2), min(f0 * (1 + bandwidth / 2), 0.45 * fs)
    sos = signal.butter(4, [lo, hi], btype="bandpass", fs=fs, output="sos")
    return np.abs(signal.hilbert(signal.sosfiltfilt(sos, x)))


def fit_growth_rate(t: np.ndarray, env: np.ndarray, lo: float, hi: float):
    """Least-squares slope [1/s] of log(env) where lo <= env <= hi in the first rise
    (from the last time env is below lo before it first exceeds hi).

    Parameters
    ----------
    t : ndarray
        Sample times [s].
    env : ndarray
        Envelope at ``t`` (:func:`envelope`).
    lo, hi : float
        The window's lower and upper envelope levels (unit of ``env``).

    Returns
    -------
    tuple or None
        (rate [1/s], t_start [s], t_end [s], fitted amplitude at t_start), or None where the
        envelope has no such window (of at least 10 samples).
    """
    above = np.nonzero(env >= hi)[0]
    if above.size == 0:
        return None
    i_hi = int(above[0])
    below = np.nonzero(env[:i_hi] <= lo)[0]
    if below.size == 0:
        return None
    i_lo = int(below[-1])
    if i_hi - i_lo < 10:
        return None
    tt, ee = t[i_lo : i_hi + 1], np.log(env[i_lo : i_hi + 1])
    p = np.polyfit(tt, ee, 1)
    return float(p[0]), float(tt[0]), float(tt[-1]), float(np.exp(np.polyval(p, tt[0])))


@dataclass(frozen=True)
class SquealMetrics:
    """Headline numbers of a run (see ``summary.json``)."""

    squeal_frequency_hz: float
    growth_rate_per_s: float | None
    growth_window_s: tuple[float, float] | None
    growth_fit_start_amplitude: float | None
    limit_cycle_amplitude: float
    limit_cycle_reached: bool


def squeal_metrics(
    t: np.ndarray, v: np.ndarray, tail_fraction: float = 0.2, lo: float = 0.05, hi: float = 0.3
) -> SquealMetrics:
    """Metrics of the disc out-of-plane velocity ``v`` [m/s].

    * squeal frequency: dominant frequency over the last ``tail_fraction`` of the run;
    * limit-cycle amplitude: median band-passed envelope over that tail [m/s]
      (a limit cycle is "reached" when the envelope there varies by < 10 %);
    * growth rate: log-linear fit of the envelope between ``lo`` and ``hi`` times the
      limit-cycle amplitude during the first build-up (None if the run has none); the
      window keeps clear of the start-up transient below and of saturation above.

    Parameters
    ----------
    t : ndarray
        Sample times [s], equally spaced.
    v : ndarray
        Disc out-of-plane velocity at ``t`` [m/s].
    tail_fraction : float
        Share of the run at its end taken as the limit cycle [-].
    lo, hi : float
        Growth-fit window as fractions of the limit-cycle amplitude [-].

    Returns
    -------
    SquealMetrics
        Frequency, growth rate and its window, limit-cycle amplitude.
    """
    n0 = int((1 - tail_fraction) * t.size)
    f0 = dominant_frequency(t[n0:], v[n0:])
    env = envelope(t, v, f0)
    tail = env[n0 + (t.size - n0) // 10 : t.size - (t.size - n0) // 10]
    amp = float(np.median(tail))
    reached = bool((tail.max() - tail.min()) < 0.1 * amp) if amp > 0 else False
    fit = fit_growth_rate(t, env, lo * amp, hi * amp)
    if fit is None:
        return SquealMetrics(f0, None, None, None, amp, reached)
    return SquealMetrics(f0, fit[0], (fit[1], fit[2]), fit[3], amp, reached)


def fit_periodic(t: np.ndarray, x: np.ndarray, f0: float, harmonics: int = 10):
    """Least-squares Fourier series of a periodic record, x(t) ~ sum_k X_k exp(i 2 pi k f t) + c.c.
    The frequency is refined from ``f0`` by minimising the fit's residual within f0 (1 +- 1e-3).

    Parameters
    ----------
    t : ndarray
        Sample times [s] of the record.
    x : ndarray
        The record at ``t``.
    f0 : float
        First estimate of the fundamental frequency [Hz].
    harmonics : int
        Highest harmonic of the series.

    Returns
    -------
    (float, ndarray)
        The refined frequency [Hz] and the coefficients X_k, k = 0 .. ``harmonics`` (complex,
        unit of ``x``).
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    tt = t - t[0]

    def basis(f):
        k = np.arange(-harmonics, harmonics + 1)
        return np.exp(2j * np.pi * f * np.outer(tt, k))

    def misfit(f):
        E = basis(f)
        c = np.linalg.lstsq(E, x, rcond=None)[0]
        return float(np.linalg.norm(E @ c - x))

    res = optimize.minimize_scalar(
        misfit, bounds=(f0 * (1 - 1e-3), f0 * (1 + 1e-3)), method="bounded", options={"xatol": 1e-9 * f0}
    )
    f = float(res.x)
    c = np.linalg.lstsq(basis(f), x, rcond=None)[0]
    return f, c[harmonics:]
