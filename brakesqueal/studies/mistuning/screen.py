"""Linear screen of mistuning-mass patterns: frozen-angle CEA over the revolution and speeds.

For a pattern of point masses m_k at candidate positions (r_0, theta_k) on the disc (angles
at rotation angle 0, measured from the pin, anticlockwise) the linear model of eq. (4.18)
with the disc's rotation terms at speed Omega and the masses' periodic terms of Appendix C
frozen at the rotation angle theta (eqs. C.5-C.7)

    (I + L(theta)) q'' + (C_0(Omega) + P(theta, Omega)) q' + (K_0(Omega) + S(theta, Omega)) q = 0,
    L = sum_k m_k phi_k phi_k^T,  P = 2 Omega sum_k m_k phi_k phi_k'^T,  S = Omega^2 sum_k m_k phi_k phi_k''^T

(phi_k: disc mode shapes at the mass k turned by theta; C_0, K_0: the tuned model of
:func:`~brakesqueal.assembly.linear.linear_model`, contact at mu(V = 1), optionally with the
friction-law slope P_0 dmu/dV / (Omega r), the only place besides E, J, P, S where the speed
enters) gives eigenvalues lambda(theta, Omega). The objective of a pattern is its worst case

    g = max over theta in [0, 2 pi) and Omega in the speed set of max_j Re lambda_j(theta, Omega).

Why frozen-angle CEA and not Floquet analysis of the periodic system, measured on the thesis
disc at 24 rev/min with :meth:`FrozenAngleScreen.floquet_exponents` (360 frozen propagators
per revolution, 5 s CPU per pattern) against the frozen scan (5 deg grid, 72 eigenvalue
problems of 88 states, 0.5 s): tuned disc, Floquet 70.442 1/s, CEA 70.439 1/s; six 25 g
masses, leading pair 48.7 / 47.5 1/s (mean 48.1) = the revolution average of the frozen
growth rate (48.2), whose maximum is 70.1; nine 25 g masses (slots 1, 3-6, 8-11 of twelve),
leading exponents +0.30 / +0.08 1/s while the frozen growth reaches 12.6 1/s over 39 % of the
revolution. The masses turn slowly against the
squeal (Omega / omega = 1.6e-4 at 24 rev/min), so the frozen eigenvalues are the local ones,
and squeal builds up within 0.1-0.15 s (a rotation of 2.4-3.6 deg at 4 rev/min) while an
unstable window lasts seconds: whether a pattern squeals is decided by the largest local
growth rate, which a Floquet exponent (a revolution average) hides, at ten times the cost.

The patterns screened, their ranking and their continuous refinement: :mod:`.patterns`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize

from ..._linalg import first_order
from ...assembly.linear import linear_model, second_order_form
from ...assembly.pin_on_disc import PinOnDisc
from ...components.disc import MistuningMass
from ...components.drive import ConstantSpeed
from ...errors import ParameterError

__all__ = ["FrozenAngleScreen", "WorstCase", "rpm_to_rad_per_s"]

_TWO_PI = 2.0 * np.pi


def rpm_to_rad_per_s(rpm) -> np.ndarray:
    """Speed in rev/min as rad/s.

    Parameters
    ----------
    rpm : array_like
        Speeds [rev/min].

    Returns
    -------
    ndarray
        Speeds [rad/s].
    """
    return np.asarray(rpm, float) * _TWO_PI / 60.0


@dataclass(frozen=True)
class WorstCase:
    """The worst case of a pattern: growth rate [1/s] of the least stable mode, its
    frequency [Hz], the rotation angle [rad] and speed [rad/s] where it occurs."""

    growth_rate_per_s: float
    frequency_hz: float
    angle: float
    speed: float


class FrozenAngleScreen:
    """Frozen-angle CEA of mass patterns on a PinOnDisc (module docstring).

    ``positions``: candidate angles [rad] at rotation angle 0 (from the pin), ``radius``: their
    radius [m], ``speeds``: disc speeds [rad/s]. The system's own masses are ignored (the
    tuned disc is the base). Unit-mass matrices are cached per angle."""

    def __init__(self, system: PinOnDisc, positions, radius: float, speeds, with_friction_slope: bool = True):
        self.positions = np.atleast_1d(np.asarray(positions, float))
        self.speeds = np.atleast_1d(np.asarray(speeds, float))
        if self.positions.size == 0:
            raise ParameterError("mistuning_search.positions_deg", [], "needs at least one candidate position")
        if np.any(self.speeds <= 0):
            raise ParameterError("mistuning_search.speed_range_rpm", self.speeds.tolist(), "speeds must be > 0")
        self.radius = float(radius)
        disc = system.disc.with_masses(()) if system.disc.masses else system.disc
        self.disc = disc
        self.nd, self.n = system.nd, system.n
        self._base = []
        for om in self.speeds:
            s = PinOnDisc(
                disc,
                system.pin,
                system.contact,
                system.static_load,
                ConstantSpeed(om * 60.0 / _TWO_PI),
                system.disc_tangential_coupling,
            )
            _, C0, K0 = second_order_form(linear_model(s, None, with_friction_slope), s.nd, s.np_)
            self._base.append((C0, K0))
        self._unit = [
            disc.with_masses((MistuningMass(1.0, self.radius, float(p) % _TWO_PI),)) for p in self.positions
        ]  # one unit mass per position, turned by the angle below
        self._cache: dict[float, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self.evaluations = 0

    # matrices -------------------------------------------------------------------------
    def unit_matrices(self, angle: float):
        """(L1, P1, S1) per position, (positions, nd, nd): a unit mass at each position turned
        by ``angle``, with P and S at Omega = 1 rad/s (P scales as Omega, S as Omega^2)."""
        key = round(float(angle) % _TWO_PI, 12)
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        mats = [d.mistuning_matrices(1.0, 0.0, key) for d in self._unit]
        out = tuple(np.array([m[i] for m in mats]) for i in range(3))
        if len(self._cache) > 4096:
            self._cache.clear()
        self._cache[key] = out
        return out

    def _check(self, masses) -> np.ndarray:
        m = np.asarray(masses, float)
        if m.shape != self.positions.shape:
            raise ParameterError(
                "mistuning_search.pattern",
                list(np.atleast_1d(m)),
                f"needs one mass per candidate position ({self.positions.size})",
            )
        if np.any(m < 0) or not np.all(np.isfinite(m)):
            raise ParameterError("mistuning_search.pattern", m.tolist(), "masses must be finite and >= 0 kg")
        return m

    def eigenvalues(self, masses, angle: float, speed_index: int = 0) -> np.ndarray:
        """All eigenvalues [1/s] of the frozen model at rotation ``angle`` [rad]."""
        m = self._check(masses)
        om = self.speeds[speed_index]
        C0, K0 = self._base[speed_index]
        nd = self.nd
        M, C, K = np.eye(self.n), C0.copy(), K0.copy()
        if np.any(m > 0):
            L1, P1, S1 = self.unit_matrices(angle)
            M[:nd, :nd] += np.tensordot(m, L1, 1)
            C[:nd, :nd] += om * np.tensordot(m, P1, 1)
            K[:nd, :nd] += om * om * np.tensordot(m, S1, 1)
        self.evaluations += 1
        return np.linalg.eigvals(first_order(M, C, K))

    def least_stable(self, masses, angle: float, speed_index: int = 0) -> tuple[float, float]:
        """(max Re lambda [1/s], its frequency [Hz]) at one angle and speed."""
        lam = self.eigenvalues(masses, angle, speed_index)
        k = int(np.argmax(lam.real))
        return float(lam[k].real), float(abs(lam[k].imag) / _TWO_PI)

    def curve(self, masses, angles) -> tuple[np.ndarray, np.ndarray]:
        """(growth, frequency) arrays of shape (angles, speeds)."""
        angles = np.atleast_1d(np.asarray(angles, float))
        g = np.empty((angles.size, self.speeds.size))
        f = np.empty_like(g)
        for i, a in enumerate(angles):
            for j in range(self.speeds.size):
                g[i, j], f[i, j] = self.least_stable(masses, a, j)
        return g, f

    # worst case -----------------------------------------------------------------------
    def worst_case(self, masses, angles, refine: bool = False) -> WorstCase:
        """Worst case over the angle grid ``angles`` [rad] and the speeds; ``refine`` maximises
        over the angle (bounded Brent, 0.05 deg) within one grid step either side of the grid's
        worst point at its speed."""
        angles = np.atleast_1d(np.asarray(angles, float))
        g, f = self.curve(masses, angles)
        i, j = np.unravel_index(int(np.argmax(g)), g.shape)
        best = WorstCase(float(g[i, j]), float(f[i, j]), float(angles[i]), float(self.speeds[j]))
        if not refine or angles.size < 2:
            return best
        step = float(np.min(np.diff(np.sort(angles))))
        res = optimize.minimize_scalar(
            lambda a: -self.least_stable(masses, a, j)[0],
            bounds=(angles[i] - step, angles[i] + step),
            method="bounded",
            options={"xatol": np.deg2rad(0.05)},
        )
        if -res.fun > best.growth_rate_per_s:
            gr, fr = self.least_stable(masses, float(res.x), j)
            best = WorstCase(gr, fr, float(res.x) % _TWO_PI, float(self.speeds[j]))
        return best

    def floquet_exponents(
        self, masses, speed_index: int = 0, steps: int = 360, periods: int = 3, count: int = 3
    ) -> np.ndarray:
        """The ``count`` largest Floquet exponents' real parts [1/s] of the periodic system over
        one revolution (period 2 pi / Omega): the monodromy as a product of ``steps`` frozen
        propagators expm(A(theta_k) dt) (theta_k at the step midpoints), re-orthonormalised by
        QR every step (the exponents are e^(g T), far beyond floating point); the rates of the
        last of ``periods`` passes. For comparison with the frozen-angle screen only."""
        from scipy.linalg import expm, qr

        m = self._check(masses)
        om = float(self.speeds[speed_index])
        period = _TWO_PI / om
        dt = period / steps
        C0, K0 = self._base[speed_index]
        nd = self.nd
        Q = np.eye(2 * self.n)
        for _ in range(periods):
            logs = np.zeros(2 * self.n)
            for k in range(steps):
                M, C, K = np.eye(self.n), C0.copy(), K0.copy()
                L1, P1, S1 = self.unit_matrices((k + 0.5) * _TWO_PI / steps)
                M[:nd, :nd] += np.tensordot(m, L1, 1)
                C[:nd, :nd] += om * np.tensordot(m, P1, 1)
                K[:nd, :nd] += om * om * np.tensordot(m, S1, 1)
                Q, R = qr(expm(first_order(M, C, K) * dt) @ Q)
                logs += np.log(np.abs(np.diag(R)))
        return np.sort(logs / period)[::-1][:count]

    def bounded_worst(self, masses, angles, cutoff: float) -> tuple[float, bool, WorstCase]:
        """Scan the grid (speeds inner, angles in bit-reversed order so that a high value
        comes early) and stop once the running maximum exceeds ``cutoff``: (running maximum,
        complete, worst case so far)."""
        angles = np.atleast_1d(np.asarray(angles, float))
        best = WorstCase(-np.inf, 0.0, 0.0, 0.0)
        for i in _spread_order(angles.size):
            for j in range(self.speeds.size):
                g, f = self.least_stable(masses, angles[i], j)
                if g > best.growth_rate_per_s:
                    best = WorstCase(g, f, float(angles[i]), float(self.speeds[j]))
                if g > cutoff:
                    return g, False, best
        return best.growth_rate_per_s, True, best


def _spread_order(n: int) -> list[int]:
    """0..n-1 ordered coarse to fine: 0, then by the largest power of two dividing k, descending
    (n = 8: 0, 4, 2, 6, 1, 3, 5, 7)."""

    def level(k: int) -> int:
        return 64 if k == 0 else (k & -k).bit_length()

    return sorted(range(n), key=lambda k: (-level(k), k))
