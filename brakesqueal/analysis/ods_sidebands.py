"""Amplitude spectra and sideband phasors of scanning-LDV signals, the common first step of
both scans of :mod:`brakesqueal.analysis.ods` (thesis Secs. 2.3.4, 7.4.1).

Phasors: a component at f is written Re[C exp(i 2 pi f t)] = A_R cos(2 pi f t) + A_I sin(2 pi f t),
so C = A_R - i A_I, with t the absolute time of the samples (the scans of
:mod:`brakesqueal.components.ldv` are referenced to t = 0). A scan at ``scan_hz`` modulates the
field at f0 into the sidebands f0 + k scan_hz, k = -n_max..n_max, whose phasors C_k are
fitted by least squares (``'lsq'``) or read from a Hann-windowed transform (``'hann'``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_finite, check_positive

__all__ = ["amplitude_spectrum", "Sidebands", "sidebands"]


def _tv(t, v):
    t = np.asarray(t, float)
    v = np.asarray(v, float)
    if t.ndim != 1 or t.shape != v.shape or t.size < 8:
        raise ParameterError("ods.signal", (t.shape, v.shape), "t and v must be 1-D of the same length >= 8")
    return t, v


def amplitude_spectrum(t, v, zero_pad: int = 8):
    """One-sided Hann amplitude spectrum: (f [Hz], amplitude [units of v]).

    Amplitude-calibrated: a sinusoid a cos(2 pi f t) on a bin reads a (2 |X| / sum(w)).
    ``zero_pad`` multiplies the FFT length (interpolates the spectrum; no new resolution).

    Parameters
    ----------
    t : array_like, shape (n,)
        Uniform sample times [s], n >= 8.
    v : array_like, shape (n,)
        The signal.
    zero_pad : int
        FFT length factor.

    Returns
    -------
    f : ndarray
        Frequencies [Hz].
    amplitude : ndarray
        Amplitudes [units of v].

    Raises
    ------
    ParameterError
        ``t`` and ``v`` not 1-D of the same length >= 8.
    """
    t, v = _tv(t, v)
    dt = float(np.mean(np.diff(t)))
    w = np.hanning(v.size)
    nfft = int(zero_pad) * int(2 ** math.ceil(math.log2(v.size)))
    X = np.fft.rfft((v - v.mean()) * w, nfft)
    return np.fft.rfftfreq(nfft, dt), 2.0 * np.abs(X) / np.sum(w)


def _phasors(t, v, freqs, method):
    """Complex amplitudes C at the given frequencies (v ~ Re sum C e^{i 2 pi f t})."""
    freqs = np.asarray(freqs, float)
    if method == "lsq":
        arg = 2.0 * math.pi * np.outer(t, freqs)
        A = np.hstack([np.cos(arg), np.sin(arg), np.ones((t.size, 1))])
        sol, *_ = np.linalg.lstsq(A, v, rcond=None)
        m = freqs.size
        return sol[:m] - 1j * sol[m : 2 * m]
    if method == "hann":
        w = np.hanning(t.size)
        vv = (v - v.mean()) * w
        return np.array([2.0 * np.sum(vv * np.exp(-2j * math.pi * f * t)) for f in freqs]) / np.sum(w)
    raise ParameterError("ods.method", method, "must be 'lsq' or 'hann'")


@dataclass(frozen=True)
class Sidebands:
    """Sidebands k = -n_max..n_max at f_centre + k scan_hz: ``phasors`` C_k (module doc)."""

    f_centre: float
    scan_hz: float
    k: np.ndarray
    frequencies: np.ndarray
    phasors: np.ndarray

    @property
    def amplitudes(self) -> np.ndarray:
        return np.abs(self.phasors)

    def at(self, k: int) -> complex:
        """Phasor of sideband k."""
        idx = np.nonzero(self.k == k)[0]
        if idx.size == 0:
            raise ParameterError("ods.sideband", k, f"must lie in [{self.k.min()}, {self.k.max()}]")
        return complex(self.phasors[idx[0]])


def sidebands(t, v, f_centre: float, n_max: int, scan_hz: float, method: str = "lsq") -> Sidebands:
    """Complex amplitudes at f_centre + k scan_hz, k = -n_max..n_max.

    ``method='lsq'``: joint least-squares fit of the 2 n_max + 1 sinusoids (and an offset),
    exact for signals made of these frequencies; ``'hann'``: Hann-windowed DFT evaluated at
    each frequency (amplitude-calibrated; needs the sidebands several 1/T apart).
    ``scan_hz`` is signed for a circular scan (see module doc); f_centre - n_max |scan_hz|
    must stay > 0.

    Parameters
    ----------
    t, v : array_like, shape (n,)
        Sample times [s] and signal, n >= 8.
    f_centre : float
        Centre frequency [Hz], > 0.
    n_max : int
        Highest sideband order, >= 0.
    scan_hz : float
        Scan frequency [Hz], non-zero (signed for a circular scan).
    method : str
        'lsq' or 'hann'.

    Returns
    -------
    Sidebands
        Orders k, frequencies [Hz] and complex phasors [units of v].

    Raises
    ------
    ParameterError
        A bad signal, ``f_centre``, ``scan_hz`` or ``n_max`` (a sideband at or below 0 Hz or above
        the Nyquist frequency).
    """
    t, v = _tv(t, v)
    f0 = check_positive("ods.f_centre", f_centre, "Hz")
    fs = check_finite("ods.scan_hz", scan_hz)
    if fs == 0.0:
        raise ParameterError("ods.scan_hz", scan_hz, "must be non-zero Hz")
    n_max = int(n_max)
    if n_max < 0:
        raise ParameterError("ods.n_max", n_max, "must be >= 0")
    if f0 - n_max * abs(fs) <= 0.0:
        raise ParameterError(
            "ods.n_max", n_max, f"f_centre - n_max |scan_hz| must be > 0 (f_centre = {f0:g} Hz, scan = {fs:g} Hz)"
        )
    nyq = 0.5 / float(np.mean(np.diff(t)))
    if f0 + n_max * abs(fs) >= nyq:
        raise ParameterError(
            "ods.n_max",
            n_max,
            f"highest sideband {f0 + n_max * abs(fs):g} Hz is above the Nyquist frequency {nyq:g} Hz",
        )
    k = np.arange(-n_max, n_max + 1)
    f = f0 + k * fs
    return Sidebands(f0, fs, k, f, _phasors(t, v, f, method))
