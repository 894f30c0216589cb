"""Operating deflection shapes (ODS) from scanning-LDV signals (thesis Secs. 2.3.4, 5.4.1, 7.4.1).

Conventions
-----------
* Phasors: a component at f is written Re[C exp(i 2 pi f t)] = A_R cos(2 pi f t) + A_I sin(2 pi f t),
  so C = A_R - i A_I, with t the absolute time of the samples (the scans of
  :mod:`brakesqueal.components.ldv` are referenced to t = 0); spectra and sideband phasors are
  computed by :mod:`brakesqueal.analysis.ods_sidebands` (re-exported here).
* Circular scan (observer frame, eq. 2.16): theta_b(t) = theta_0 + Omega_b t, scan_hz =
  Omega_b / 2 pi signed (+ = anticlockwise = with the disc). A stationary-frame field at f0
      v(theta, t) = Re[ sum_n (P_n e^{-i n theta} + Q_n e^{+i n theta}) e^{i 2 pi f0 t} ]
  has a *forward* wave P_n (travelling towards +theta, the disc's direction) and a *backward*
  wave Q_n. The observer sees P_n at f0 - n scan_hz and Q_n at f0 + n scan_hz (Sec. 2.3.4,
  Fig. 2.12: an observer turning with the disc sees the forward wave at the lower
  frequency), i.e. sideband k = -n is forward and k = +n backward; the sideband spacing of
  order n is 2 n |scan_hz|. Amplitudes: |C_{-n}| = |P_n|, |C_{+n}| = |Q_n|; a stationary wave
  A cos(n theta) cos(2 pi f0 t) gives two equal sidebands A / 2. (The thesis' other remark, an
  observer slower than the disc sees the forward wave *of the rotating frame* higher, is the
  same rule applied to rotating-frame waves.)
* Straight-line scan (eqs. 7.1-7.7): x(t) = cos(Omega_s t + phase) and
  V_z = V_R(x) cos wt + V_I(x) sin wt with V_R, V_I polynomials of order p. The expansion
  cos^j = 2^-j sum_i C(j, i) cos((j - 2i) Omega_s t) gives the sideband amplitudes
  A_k (the same at w + k Omega_s and w - k Omega_s, k = 0..p) as A = B V with
  B[k, j] = 2^-j C(j, (j - k)/2) for j >= k, j - k even (0 otherwise); eq. (7.6) writes
  V = T A, so T = B^-1, upper triangular; p = 3 gives eq. (7.7) exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..errors import ParameterError, check_finite, check_positive
from .ods_sidebands import Sidebands, _tv, amplitude_spectrum, sidebands

__all__ = [
    "amplitude_spectrum",
    "Sidebands",
    "sidebands",
    "TravellingWaves",
    "travelling_waves",
    "NDContent",
    "nd_content",
    "circular_ods",
    "line_scan_forward_matrix",
    "line_scan_transform",
    "LineScanODS",
    "line_scan_ods",
]


# circular scan -------------------------------------------------------------------------
@dataclass(frozen=True)
class TravellingWaves:
    """Per nodal-diameter order n = 0..n_max: forward |P_n| (sideband -n), backward |Q_n|
    (sideband +n); for n = 0 both hold |C_0| / 2 and ``total`` = |C_0|."""

    n: np.ndarray
    forward: np.ndarray
    backward: np.ndarray

    @property
    def total(self) -> np.ndarray:
        return self.forward + self.backward

    @property
    def standing(self) -> np.ndarray:
        """Amplitude of the stationary-wave part, 2 min(F, B) (peak of A cos(n theta))."""
        return 2.0 * np.minimum(self.forward, self.backward)

    @property
    def travelling(self) -> np.ndarray:
        """Amplitude of the residual travelling wave, |F - B|."""
        return np.abs(self.forward - self.backward)


def travelling_waves(sb: Sidebands) -> TravellingWaves:
    """Forward/backward travelling-wave amplitudes of each n from the sideband pair.

    Parameters
    ----------
    sb : Sidebands
        The sidebands of a circular scan.

    Returns
    -------
    TravellingWaves
        Forward and backward amplitudes [units of v] of each n = 0..n_max.
    """
    n_max = int(sb.k.max())
    n = np.arange(n_max + 1)
    fwd = np.array([abs(sb.at(-i)) for i in n])
    bwd = np.array([abs(sb.at(i)) for i in n])
    fwd[0] = bwd[0] = 0.5 * abs(sb.at(0))
    return TravellingWaves(n, fwd, bwd)


def circular_ods(sb: Sidebands, theta, start_angle: float = 0.0):
    """Complex ODS around the scan circle, (V_R(theta), V_I(theta)), v = V_R cos wt + V_I sin wt.

    P_n = C_{-n} e^{i n theta_0}, Q_n = C_{+n} e^{-i n theta_0} (module doc), V = sum P_n e^{-in theta}
    + Q_n e^{in theta}; V_R = Re V, V_I = -Im V.

    Parameters
    ----------
    sb : Sidebands
        The sidebands of a circular scan.
    theta : array_like
        Angles on the scan circle [rad].
    start_angle : float
        Scan angle theta_0 at t = 0 [rad].

    Returns
    -------
    V_R, V_I : ndarray
        Real and imaginary ODS at ``theta`` [units of v].
    """
    th = np.atleast_1d(np.asarray(theta, float))
    V = np.full(th.shape, sb.at(0), complex)
    for n in range(1, int(sb.k.max()) + 1):
        P = sb.at(-n) * np.exp(1j * n * start_angle)
        Q = sb.at(n) * np.exp(-1j * n * start_angle)
        V += P * np.exp(-1j * n * th) + Q * np.exp(1j * n * th)
    return V.real, -V.imag


@dataclass(frozen=True)
class NDContent:
    """Nodal-diameter content of a circular-scan signal: ``dominant_n``, the centre frequency
    (stationary frame), the sidebands, the travelling waves and the spacing 2 n |scan_hz|."""

    dominant_n: int
    f_centre: float
    spacing_hz: float
    sidebands: Sidebands
    waves: TravellingWaves


def _peak_near(f, a, f_guess, half_width):
    sel = np.nonzero(np.abs(f - f_guess) <= half_width)[0]
    if sel.size == 0:
        return f_guess, 0.0
    i = int(sel[np.argmax(a[sel])])
    df = f[1] - f[0]
    if 0 < i < a.size - 1 and min(a[i - 1], a[i], a[i + 1]) > 0:
        y0, y1, y2 = np.log(a[i - 1 : i + 2])
        den = y0 - 2 * y1 + y2
        d = 0.5 * (y0 - y2) / den if den != 0 else 0.0
        return float(f[i] + d * df), float(a[i])
    return float(f[i]), float(a[i])


def nd_content(
    t, v, scan_hz: float, n_max: int = 8, f_centre: float | None = None, fmin: float = 50.0, method: str = "lsq"
) -> NDContent:
    """Dominant nodal-diameter order of a circular-scan signal.

    With ``f_centre`` given, n = argmax over n of |C_-n|^2 + |C_n|^2 (n = 0: |C_0|^2).
    Without it, the largest spectral peak above ``fmin`` is paired with the strongest peak
    at +-2 n |scan_hz| (n = 1..n_max); n comes from the spacing and f_centre is the midpoint.
    A lone sideband (a pure travelling wave) is ambiguous: then ``f_centre`` is required.

    Parameters
    ----------
    t, v : array_like, shape (n,)
        Sample times [s] and signal, n >= 8.
    scan_hz : float
        Scan frequency [Hz], non-zero.
    n_max : int
        Highest nodal-diameter order searched.
    f_centre : float or None
        Centre frequency [Hz] (None: found from the spectrum).
    fmin : float
        Lowest frequency of the peak search [Hz].
    method : str
        'lsq' or 'hann'.

    Returns
    -------
    NDContent
        Dominant n, centre frequency [Hz], sideband spacing [Hz], sidebands and waves.

    Raises
    ------
    ParameterError
        A bad signal or ``scan_hz``, or a lone sideband without ``f_centre``.
    """
    t, v = _tv(t, v)
    fs = check_finite("ods.scan_hz", scan_hz)
    if fs == 0.0:
        raise ParameterError("ods.scan_hz", scan_hz, "must be non-zero Hz")
    s = abs(fs)
    if f_centre is None:
        f, a = amplitude_spectrum(t, v)
        a = np.where(f < fmin, 0.0, a)
        f1, a1 = _peak_near(f, a, f[int(np.argmax(a))], 0.0)
        f1, a1 = _peak_near(f, a, f1, 2 * (f[1] - f[0]))
        best = None
        for n in range(1, int(n_max) + 1):
            for sgn in (-1.0, 1.0):
                g = f1 + sgn * 2 * n * s
                if g <= fmin:
                    continue
                fp, ap = _peak_near(f, a, g, 0.25 * s)
                if best is None or ap > best[2]:
                    best = (n, fp, ap)
        if best is None or best[2] < 0.05 * a1:
            raise ParameterError(
                "ods.f_centre", None, "only one sideband found (a travelling wave?): give f_centre explicitly"
            )
        f_centre = 0.5 * (f1 + best[1])
    sb = sidebands(t, v, f_centre, n_max, fs, method)
    tw = travelling_waves(sb)
    energy = tw.forward**2 + tw.backward**2
    energy[0] = abs(sb.at(0)) ** 2
    n_dom = int(np.argmax(energy))
    return NDContent(n_dom, float(f_centre), 2.0 * n_dom * s, sb, tw)


# straight-line scan ---------------------------------------------------------------------
def line_scan_forward_matrix(p: int, exact: bool = False):
    """B with A = B V (sideband amplitudes from polynomial coefficients), (p+1) x (p+1).

    Parameters
    ----------
    p : int
        Polynomial order, >= 0.
    exact : bool
        Return Fractions (object array) instead of floats.

    Returns
    -------
    ndarray, shape (p + 1, p + 1)
        Upper triangular B.

    Raises
    ------
    ParameterError
        ``p`` < 0.
    """
    p = int(p)
    if p < 0:
        raise ParameterError("ods.p", p, "polynomial order must be >= 0")
    B = [[Fraction(0)] * (p + 1) for _ in range(p + 1)]
    for j in range(p + 1):
        for k in range(j % 2, j + 1, 2):
            B[k][j] = Fraction(math.comb(j, (j - k) // 2), 2**j)
    return np.array(B, dtype=object) if exact else np.array(B, dtype=float)


def line_scan_transform(p: int, exact: bool = False):
    """[T] of eq. (7.6), V = T A, for polynomial order p (T = B^-1, back substitution in
    exact rational arithmetic). ``exact=True`` returns an object array of Fractions.

    Parameters
    ----------
    p : int
        Polynomial order, >= 0.
    exact : bool
        Return Fractions (object array) instead of floats.

    Returns
    -------
    ndarray, shape (p + 1, p + 1)
        T = B^-1 (eq. 7.6; p = 3: eq. 7.7).

    Raises
    ------
    ParameterError
        ``p`` < 0.
    """
    B = line_scan_forward_matrix(p, exact=True)
    m = B.shape[0]
    T = [[Fraction(0)] * m for _ in range(m)]
    for c in range(m):  # solve B x = e_c (upper triangular)
        x = [Fraction(0)] * m
        for i in range(m - 1, -1, -1):
            rhs = Fraction(1 if i == c else 0) - sum((B[i, j] * x[j] for j in range(i + 1, m)), Fraction(0))
            x[i] = rhs / B[i, i]
        for i in range(m):
            T[i][c] = x[i]
    return np.array(T, dtype=object) if exact else np.array(T, dtype=float)


@dataclass(frozen=True)
class LineScanODS:
    """Polynomial ODS along a straight-line scan: coefficients V_R, V_I (x^0..x^p), the
    sideband amplitudes A_R, A_I (k = 0..p) and the +/- sideband mismatch (a check of the
    model: 0 for a signal of the form of eq. 7.4)."""

    f_centre: float
    scan_hz: float
    V_R: np.ndarray
    V_I: np.ndarray
    A_R: np.ndarray
    A_I: np.ndarray
    sidebands: Sidebands
    mismatch: float

    def evaluate(self, x):
        """(V_R(x), V_I(x)) at normalised positions x in [-1, 1]."""
        x = np.asarray(x, float)
        return (np.polynomial.polynomial.polyval(x, self.V_R), np.polynomial.polynomial.polyval(x, self.V_I))

    def deflection(self, x, t):
        """Velocity pattern V_R(x) cos wt + V_I(x) sin wt at time(s) t (Fig. 7.15, 7.17)."""
        vr, vi = self.evaluate(x)
        w = 2 * math.pi * self.f_centre
        tt = np.asarray(t, float)[..., None]
        return vr * np.cos(w * tt) + vi * np.sin(w * tt)


def line_scan_ods(
    t, v, f_centre: float, scan_hz: float, p: int, phase: float = 0.0, method: str = "lsq"
) -> LineScanODS:
    """Real and imaginary ODS of a straight-line scan x(t) = cos(2 pi scan_hz t + phase).

    The sideband phasors C_{+-k} at f_centre +- k scan_hz are referred to the scan phase,
    A_k = (C_{+k} e^{-i k phase} + C_{-k} e^{+i k phase}) / 2 (both sidebands of eq. 7.5),
    A_R = Re A, A_I = -Im A, and V = T A (eq. 7.6) for each part.

    Parameters
    ----------
    t, v : array_like, shape (n,)
        Sample times [s] and signal, n >= 8.
    f_centre : float
        Centre frequency [Hz], > 0.
    scan_hz : float
        Scan frequency [Hz], > 0.
    p : int
        Polynomial order of the ODS along the line.
    phase : float
        Scan phase at t = 0 [rad].
    method : str
        'lsq' or 'hann'.

    Returns
    -------
    LineScanODS
        Polynomial coefficients V_R, V_I, sideband amplitudes A_R, A_I and the +/- mismatch.

    Raises
    ------
    ParameterError
        A bad signal, frequency, phase or order.
    """
    scan = check_positive("ods.scan_hz", scan_hz, "Hz")
    ph = check_finite("ods.phase", phase)
    sb = sidebands(t, v, f_centre, int(p), scan, method)
    k = np.arange(int(p) + 1)
    Cp = np.array([sb.at(i) for i in k]) * np.exp(-1j * k * ph)
    Cm = np.array([sb.at(-i) for i in k]) * np.exp(1j * k * ph)
    A = 0.5 * (Cp + Cm)
    scale = max(float(np.max(np.abs(A))), 1e-300)
    mismatch = float(np.max(np.abs(Cp - Cm))) / scale
    T = line_scan_transform(int(p))
    AR, AI = A.real, -A.imag
    return LineScanODS(float(f_centre), scan, T @ AR, T @ AI, AR, AI, sb, mismatch)
