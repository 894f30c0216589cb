"""Laser Doppler vibrometer (LDV): point, circular-scan and straight-line-scan measurements
of the disc's out-of-plane velocity (thesis Secs. 2.3.4, 5.4.1, 6.3, 7.4.1).

Coordinates are the disc's stationary frame (r, theta), theta = 0 at the pin, anticlockwise
positive (right-hand set, thesis eqs. 2.15-2.16); the disc turns at +Omega.

* :class:`PointMeasurement` - the beam fixed at (r, theta).
* :class:`CircularScan` - the beam runs round a circle of radius r at the observer speed
  Omega_b [rad/s] (signed, + = anticlockwise = with the disc), theta_b(t) = theta_0 + Omega_b t
  (eq. 2.16). Build with ``CircularScan(radius, speed)`` or ``CircularScan.from_frequency``.
* :class:`LineScan` - straight-line sinusoidal scan between two points of the disc (a radius
  or any chord): the normalised position x in [-1, 1] (x = -1 at ``start``, +1 at ``end``) is
  x(t) = cos(Omega_s t + phase), thesis eq. (7.3) (phase 0: the beam is at ``end`` at t = 0).

:class:`LDV` couples a configuration with a sample rate (default 204.8 kS/s, the NI 4452 card
of Sec. 6.3) and optional Gaussian noise. The measured quantity is the out-of-plane velocity
of the stationary-frame field at the beam point, v(t) = phi(r_b(t), theta_b(t)) . q'(t)
(Disc.normal_shapes @ qdot). The convective term Omega dw/dtheta of the material point under
the beam is not included. Time is absolute: the scans are referenced to t = 0, which is
also the phase reference used by :mod:`brakesqueal.analysis.ods`.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Callable, Union

import numpy as np

from ..errors import ParameterError, check_finite, check_nonnegative, check_positive
from ..schema import Param, ParamTable

__all__ = [
    "LDV_PARAMS",
    "PointMeasurement",
    "CircularScan",
    "LineScan",
    "LDV",
    "NI4452_SAMPLE_RATE",
    "CIRCULAR_SCAN_HZ",
    "LINE_SCAN_HZ",
    "rig_scan_radii",
]

NI4452_SAMPLE_RATE = 204800.0  # [S/s], thesis Sec. 6.3 (NI 4452, max. 204.8 kS/s)
CIRCULAR_SCAN_HZ = 10.0  # thesis Sec. 5.4.1, 7.4.1
# the vibrometer's settings as its FMU exposes them (the scans below check them under their own names)
LDV_PARAMS = ParamTable(
    "ldv",
    (
        Param("radius", None, "m", sign="positive", doc="Point / circular scan radius"),
        Param("angle", 0.0, "rad", doc="Point angle or circular start angle, stationary frame"),
        Param("scan_frequency", CIRCULAR_SCAN_HZ, "Hz", doc="Scan frequency, signed for circular (+ with the disc)"),
        Param("line_start_radius", None, "m", sign="nonnegative", doc="Straight-line scan: start radius"),
        Param("line_end_radius", None, "m", sign="nonnegative", doc="Straight-line scan: end radius"),
        Param("line_angle", 0.0, "rad", doc="Straight-line scan: angle of the scanned radius"),
        Param("noise_std", 0.0, "m/s", sign="nonnegative", doc="Standard deviation of white measurement noise"),
    ),
)
LINE_SCAN_HZ = 20.0  # Sec. 7.4.1 (straight-line scan)


def rig_scan_radii(inner_radius: float, outer_radius: float) -> tuple[float, float, float]:
    """Beam radii of the pin-on-disc system's two vibrometers: the circular scan at 0.9 a
    (Sec. 5.4.1) and the radial line scan from b + 0.1 (a - b) to 0.99 a.

    Parameters
    ----------
    inner_radius, outer_radius : float
        Disc radii b and a [m].

    Returns
    -------
    (float, float, float)
        The circular scan's radius, the line scan's start and end radius [m].
    """
    a, b = outer_radius, inner_radius
    return 0.9 * a, b + 0.1 * (a - b), 0.99 * a


def _disc_range_check(name: str, r: float, disc) -> None:
    lo, hi = float(disc.inner_radius), float(disc.outer_radius)
    if not (lo - 1e-12 <= r <= hi + 1e-12):
        raise ParameterError(name, r, f"must lie on the disc, in [{lo:g}, {hi:g}] m")


@dataclass(frozen=True)
class PointMeasurement:
    """The beam fixed at radius ``radius`` [m], angle ``angle`` [rad] (stationary frame)."""

    radius: float
    angle: float = 0.0

    def __post_init__(self):
        check_positive("ldv.point.radius", self.radius, "m")
        check_finite("ldv.point.angle", self.angle)

    def beam_position(self, t):
        t = np.atleast_1d(np.asarray(t, float))
        return np.full(t.shape, float(self.radius)), np.full(t.shape, float(self.angle))

    def validate(self, disc) -> None:
        _disc_range_check("ldv.point.radius", float(self.radius), disc)

    @property
    def scan_hz(self) -> float:
        return 0.0


@dataclass(frozen=True)
class CircularScan:
    """Circular scan of radius ``radius`` [m] at observer speed ``speed`` = Omega_b [rad/s]
    (signed, + anticlockwise = direction of disc rotation), starting at ``start_angle``."""

    radius: float
    speed: float
    start_angle: float = 0.0

    def __post_init__(self):
        check_positive("ldv.circular.radius", self.radius, "m")
        sp = check_finite("ldv.circular.speed", self.speed)
        if sp == 0.0:
            raise ParameterError(
                "ldv.circular.speed", self.speed, "must be non-zero rad/s (use PointMeasurement for a fixed beam)"
            )
        check_finite("ldv.circular.start_angle", self.start_angle)

    @classmethod
    def from_frequency(cls, radius: float, scan_hz: float, start_angle: float = 0.0) -> "CircularScan":
        """Scan at ``scan_hz`` revolutions per second (signed, like ``speed``)."""
        f = check_finite("ldv.circular.scan_hz", scan_hz)
        return cls(radius, 2.0 * math.pi * f, start_angle)

    @property
    def scan_hz(self) -> float:
        """Signed scan frequency Omega_b / (2 pi) [Hz]."""
        return self.speed / (2.0 * math.pi)

    def beam_position(self, t):
        t = np.atleast_1d(np.asarray(t, float))
        return np.full(t.shape, float(self.radius)), self.start_angle + self.speed * t

    def validate(self, disc) -> None:
        _disc_range_check("ldv.circular.radius", float(self.radius), disc)


@dataclass(frozen=True)
class LineScan:
    """Straight-line sinusoidal scan from ``start`` = (r, theta) to ``end`` = (r, theta) at
    ``scan_hz`` [Hz]: x(t) = cos(2 pi scan_hz t + phase), eq. (7.3); x = -1 at start, +1 at end."""

    start: tuple[float, float]
    end: tuple[float, float]
    scan_hz: float
    phase: float = 0.0

    def __post_init__(self):
        for key, p in (("start", self.start), ("end", self.end)):
            if len(p) != 2:
                raise ParameterError(f"ldv.line.{key}", p, "expected a pair (radius [m], angle [rad])")
            check_nonnegative(f"ldv.line.{key}.radius", p[0], "m")
            check_finite(f"ldv.line.{key}.angle", p[1])
        check_positive("ldv.line.scan_hz", self.scan_hz, "Hz")
        check_finite("ldv.line.phase", self.phase)
        if np.allclose(self._xy(self.start), self._xy(self.end), atol=1e-12):
            raise ParameterError("ldv.line.end", self.end, "must differ from ldv.line.start")

    @classmethod
    def radial(cls, r_start: float, r_end: float, angle: float, scan_hz: float, phase: float = 0.0) -> "LineScan":
        """Scan along the radius at ``angle`` between r_start and r_end."""
        return cls((r_start, angle), (r_end, angle), scan_hz, phase)

    @staticmethod
    def _xy(p):
        return np.array([p[0] * math.cos(p[1]), p[0] * math.sin(p[1])])

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self._xy(self.end) - self._xy(self.start)))

    def normalised_position(self, t):
        """x(t) = cos(2 pi scan_hz t + phase) in [-1, 1], eq. (7.3)."""
        t = np.atleast_1d(np.asarray(t, float))
        return np.cos(2.0 * math.pi * self.scan_hz * t + self.phase)

    def position_of(self, x):
        """(r, theta) of normalised positions x."""
        x = np.atleast_1d(np.asarray(x, float))
        a, b = self._xy(self.start), self._xy(self.end)
        mid, half = 0.5 * (a + b), 0.5 * (b - a)
        px = mid[0] + x * half[0]
        py = mid[1] + x * half[1]
        return np.hypot(px, py), np.arctan2(py, px)

    def beam_position(self, t):
        return self.position_of(self.normalised_position(t))

    def validate(self, disc) -> None:
        for key, p in (("start", self.start), ("end", self.end)):
            _disc_range_check(f"ldv.line.{key}.radius", float(p[0]), disc)
        # a chord may cross the central hole: check the closest point to the centre
        a, b = self._xy(self.start), self._xy(self.end)
        d = b - a
        s = float(np.clip(-a @ d / (d @ d), 0.0, 1.0))
        rmin = float(np.linalg.norm(a + s * d))
        if rmin < disc.inner_radius - 1e-12:
            raise ParameterError(
                "ldv.line",
                (self.start, self.end),
                f"the line passes r = {rmin:g} m, off the disc [{disc.inner_radius:g}, {disc.outer_radius:g}] m",
            )


ScanConfig = Union[PointMeasurement, CircularScan, LineScan]
QdotInput = Union[Callable, tuple]


class LDV:
    """A vibrometer: scan configuration, sample rate [S/s], optional noise.

    ``max_frequency`` [Hz] is the highest frequency of interest; if given (or, at
    :meth:`sample`, taken from the disc's highest mode plus the scan sidebands) and the
    sample rate is below twice it, a ``UserWarning`` names both numbers.
    ``noise_std`` [m/s] adds white Gaussian noise, reproducible with ``seed``.
    """

    def __init__(
        self,
        config: ScanConfig,
        sample_rate: float = NI4452_SAMPLE_RATE,
        noise_std: float = 0.0,
        seed: int | None = None,
        max_frequency: float | None = None,
        disc=None,
    ):
        if not isinstance(config, (PointMeasurement, CircularScan, LineScan)):
            raise ParameterError(
                "ldv.config", type(config).__name__, "must be PointMeasurement, CircularScan or LineScan"
            )
        self.config = config
        self.sample_rate = check_positive("ldv.sample_rate", sample_rate, "S/s")
        self.noise_std = check_nonnegative("ldv.noise_std", noise_std, "m/s")
        self.seed = seed
        self.max_frequency = None if max_frequency is None else check_positive("ldv.max_frequency", max_frequency, "Hz")
        if self.max_frequency is not None:
            self._check_nyquist(self.max_frequency)
        if disc is not None:
            config.validate(disc)

    # ------------------------------------------------------------------------------
    def _check_nyquist(self, f_max: float) -> None:
        if self.sample_rate < 2.0 * f_max:
            warnings.warn(
                f"ldv.sample_rate = {self.sample_rate:g} S/s is below twice the highest "
                f"frequency of interest {f_max:g} Hz (needs >= {2 * f_max:g} S/s): "
                "the signal will alias",
                UserWarning,
                stacklevel=3,
            )

    def times(self, duration: float, t0: float = 0.0) -> np.ndarray:
        """Sample times t0 + k / sample_rate covering ``duration`` [s]."""
        duration = check_positive("ldv.duration", duration, "s")
        n = int(round(duration * self.sample_rate))
        return t0 + np.arange(n) / self.sample_rate

    def beam_position(self, t):
        """(r, theta) of the beam at times t [s]."""
        return self.config.beam_position(t)

    def _noise(self, shape):
        if self.noise_std == 0.0:
            return 0.0
        return np.random.default_rng(self.seed).normal(0.0, self.noise_std, shape)

    @staticmethod
    def _qdot_at(t, qdot, n_modes):
        if callable(qdot):
            Q = np.asarray(qdot(t), float)
            if Q.ndim == 1 and t.size == 1 and Q.size == n_modes:
                Q = Q[None, :]
            if Q.shape == (n_modes, t.size) and Q.shape != (t.size, n_modes):
                Q = Q.T
            if Q.shape != (t.size, n_modes):
                raise ParameterError(
                    "ldv.qdot", Q.shape, f"qdot(t) must return shape ({t.size}, {n_modes}) or ({n_modes}, {t.size})"
                )
            return Q
        try:
            tq, Q = qdot
        except (TypeError, ValueError):
            raise ParameterError(
                "ldv.qdot", type(qdot).__name__, "must be a callable qdot(t) or a pair (t_grid, qdot_grid)"
            ) from None
        tq = np.asarray(tq, float)
        Q = np.asarray(Q, float)
        if Q.shape == (n_modes, tq.size) and Q.shape != (tq.size, n_modes):
            Q = Q.T
        if Q.shape != (tq.size, n_modes):
            raise ParameterError("ldv.qdot", Q.shape, f"qdot grid must have shape ({tq.size}, {n_modes})")
        if t.min() < tq[0] - 1e-12 or t.max() > tq[-1] + 1e-12:
            raise ParameterError(
                "ldv.t",
                (float(t.min()), float(t.max())),
                f"sample times must lie within the qdot grid [{tq[0]:g}, {tq[-1]:g}] s",
            )
        if tq.size == t.size and np.array_equal(tq, t):
            return Q
        # linear interpolation: keep the grid fine (>= ~20 points a period) for accuracy
        return np.column_stack([np.interp(t, tq, Q[:, j]) for j in range(n_modes)])

    def sample(self, t, qdot: QdotInput, disc) -> np.ndarray:
        """Measured out-of-plane velocity [m/s] at times t of a modal disc.

        ``qdot`` is a callable qdot(t) -> (len(t), n_modes) modal velocities, or a pair
        (t_grid, qdot_grid) that is interpolated (linearly) to t.
        """
        t = np.atleast_1d(np.asarray(t, float))
        self.config.validate(disc)
        f_max = self.max_frequency
        if f_max is None:
            nmax = float(np.max(disc.n)) if disc.n_modes else 0.0
            f_max = float(np.max(disc.omega)) / (2 * math.pi) + nmax * abs(self.config.scan_hz)
            if isinstance(self.config, LineScan):
                f_max += 4 * self.config.scan_hz  # a few straight-line sidebands
            self._check_nyquist(f_max)
        Q = self._qdot_at(t, qdot, disc.n_modes)
        r, th = self.beam_position(t)
        phi = disc.normal_shapes(r, th)
        return np.einsum("ij,ij->i", phi, Q) + self._noise(t.shape)

    def sample_field(self, t, field: Callable, disc=None) -> np.ndarray:
        """Measured velocity of a given field v(r, theta, t) [m/s] (stationary frame)."""
        t = np.atleast_1d(np.asarray(t, float))
        if disc is not None:
            self.config.validate(disc)
        r, th = self.beam_position(t)
        return np.asarray(field(r, th, t), float) + self._noise(t.shape)
