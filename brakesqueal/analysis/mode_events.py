"""Events on a tracked sweep: onset, restabilisation, lock-in and lock-out (thesis Sec. 4.3.3-4.3.4).

The tracks come from :func:`brakesqueal.analysis.tracking.track_sweep` (or
:func:`~brakesqueal.analysis.tracking.track_states`); :class:`ModeTracks` holds them and
detects the events.

Two tracks a, b are *merged* at a point when their frequencies agree within ``gap_rtol``
(relative, default 1 %) and, when the displacement vectors are known, their amplitude overlap
    sum_j |phi_a,j| |phi_b,j| / (|phi_a| |phi_b|)
is at least ``overlap_min`` (default 0.5): coalescing modes share one shape (at the
exceptional point of an undamped lock-in phi_a = phi_b, after it phi_b = conj(phi_a),
overlap 1), while a mode that merely crosses in frequency without coupling (e.g. a
decoupled disc sine mode) has overlap ~0.

* **onset** / **restabilisation**: a track's real part crosses zero upwards / downwards
  between two grid points. ``coalesced`` (alias ``with_lock_in``) tells whether the track
  is merged with a partner at the unstable end;
* **lock-in**: an onset with a merged partner (frequencies merge AND one real part
  becomes positive, Fig. 4.10); **lock-out**: a restabilisation with a merged partner
  (the pair returns to the imaginary axis and separates, Fig. 4.11);
* an onset with ``coalesced = False`` is an instability WITHOUT lock-in (initially
  damped mode, Fig. 4.14).

Interpolation of the parameter value: when the stable end of the interval is marginal
(|Re| <= 10 tol, an undamped lock-in) the zero of d_ab = (Im a - Im b)^2 - (Re a - Re b)^2
is used: at an exceptional point Re and Im behave like square roots of the distance to
it, but d_ab is smooth (for the 2-DOF model M = I, K = [[k1, mu k], [-mu k, k2]]:
d = k1 + k2 - 2 sqrt(k1 k2 + mu^2 k^2)), so linear interpolation of d is second-order
accurate. Otherwise (damped onset, Re smooth) the zero of Re is interpolated linearly.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError

__all__ = ["ModeEvent", "ModeTracks"]


@dataclass(frozen=True)
class ModeEvent:
    """One event on a sweep. ``value``: parameter value (interpolated), ``interval``:
    grid indices (i, i + 1) it lies between, ``tracks``: track indices (a pair for
    lock-in / lock-out), ``frequency_hz`` and ``growth_rate`` (of the unstable track,
    1/s) at the event (interpolated)."""

    kind: str  # 'lock_in' | 'lock_out' | 'onset' | 'restabilisation'
    parameter: str | None
    value: float
    interval: tuple[int, int]
    tracks: tuple[int, ...]
    labels: tuple[str, ...]
    frequency_hz: float
    coalesced: bool = False  # onset / restabilisation: merged with a partner (lock-in / lock-out)

    @property
    def with_lock_in(self) -> bool:
        return self.coalesced

    def __str__(self) -> str:
        extra = ""
        if self.kind == "onset":
            extra = " (with lock-in)" if self.coalesced else " (WITHOUT lock-in)"
        if self.kind == "restabilisation":
            extra = " (lock-out)" if self.coalesced else " (without lock-out)"
        return (
            f"{self.kind} at {self.parameter} = {self.value:.6g}, {self.frequency_hz:.1f} Hz, "
            f"{' + '.join(self.labels)}{extra}"
        )


def _interp_zero(x0, x1, f0, f1):
    if f0 == f1:
        return 0.5 * (x0 + x1), 0.5
    t = float(np.clip(f0 / (f0 - f1), 0.0, 1.0))
    return x0 + t * (x1 - x0), t


@dataclass(eq=False)
class ModeTracks:
    """Tracked modes along one parameter: ``eigenvalues`` (P, T), column t = track t."""

    parameter: str | None
    values: np.ndarray
    eigenvalues: np.ndarray
    labels: tuple = ()
    mac: np.ndarray | None = None
    growth_rtol: float = 1e-9
    band_hz: tuple | None = None
    vectors: np.ndarray | None = None  # (P, n, T) displacement parts, optional
    gap_rtol: float = 0.01
    overlap_min: float = 0.5
    events: list = field(default_factory=list)

    def __post_init__(self):
        self.values = np.asarray(self.values, float)
        self.eigenvalues = np.asarray(self.eigenvalues, complex)
        if self.eigenvalues.ndim != 2 or self.eigenvalues.shape[0] != self.values.size:
            raise ParameterError(
                "eigenvalues",
                self.eigenvalues.shape,
                f"must be (points, tracks) with points = len(values) = {self.values.size}",
            )
        if not self.labels:
            self.labels = tuple(f"track {t}" for t in range(self.eigenvalues.shape[1]))
        self.events = self._detect()

    # views ---------------------------------------------------------------------------
    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.eigenvalues.imag / (2 * np.pi)

    @property
    def growth_rates(self) -> np.ndarray:
        return self.eigenvalues.real

    @property
    def unstable(self) -> np.ndarray:
        lam = self.eigenvalues
        return lam.real > self.growth_rtol * np.abs(lam)

    def of_kind(self, kind: str) -> list:
        return [e for e in self.events if e.kind == kind]

    @property
    def lock_ins(self) -> list:
        return self.of_kind("lock_in")

    @property
    def lock_outs(self) -> list:
        return self.of_kind("lock_out")

    @property
    def onsets(self) -> list:
        return self.of_kind("onset")

    @property
    def onsets_without_lock_in(self) -> list:
        return [e for e in self.onsets if not e.with_lock_in]

    def in_band(self, t: int) -> bool:
        """Track t is inside the band somewhere on the sweep (always True without band)."""
        if self.band_hz is None:
            return True
        f = self.frequencies_hz[:, t]
        return bool(np.any((f >= self.band_hz[0]) & (f <= self.band_hz[1])))

    def summary(self) -> str:
        if not self.events:
            return f"no events along {self.parameter} in [{self.values[0]:g}, {self.values[-1]:g}]"
        return "\n".join(str(e) for e in self.events)

    # detection -------------------------------------------------------------------------
    def _pairs(self):
        """(pairs, d, merged): d = dIm^2 - dRe^2 and the merged mask per pair (P, pairs)."""
        lam = self.eigenvalues
        T = lam.shape[1]
        a, b = np.triu_indices(T, 1)
        dw = lam.imag[:, a] - lam.imag[:, b]
        ds = lam.real[:, a] - lam.real[:, b]
        d = dw**2 - ds**2
        wbar = 0.5 * (np.abs(lam.imag[:, a]) + np.abs(lam.imag[:, b]))
        merged = (np.abs(dw) <= self.gap_rtol * wbar) & (wbar > 0)
        if self.vectors is not None and merged.any():
            merged &= self.overlap()[:, a, b] >= self.overlap_min
        return list(zip(a.tolist(), b.tolist())), d, merged

    def overlap(self) -> np.ndarray:
        """Amplitude overlap (P, T, T) of the tracks' displacement vectors:
        sum_j |phi_a,j| |phi_b,j| / (|phi_a| |phi_b|) (1: same shape up to phases)."""
        if self.vectors is None:
            raise ParameterError("vectors", None, "overlap needs the tracks' vectors")
        v = np.abs(np.asarray(self.vectors))
        nv = np.linalg.norm(v, axis=1)
        return np.einsum("pia,pib->pab", v, v) / np.maximum(nv[:, :, None] * nv[:, None, :], 1e-300)

    def _detect(self) -> list:
        lam = self.eigenvalues
        x = self.values
        P, T = lam.shape
        if P < 2:
            return []
        unst = self.unstable
        f = self.frequencies_hz
        re = lam.real
        tol = self.growth_rtol * np.abs(lam)
        pairs, d, merged = self._pairs()
        by_track = {t: [] for t in range(T)}
        for k, (ta, tb) in enumerate(pairs):
            by_track[ta].append((k, tb))
            by_track[tb].append((k, ta))
        events = []

        def crossing(t, p, q, partner):
            """Interpolated value between p and q (one stable, one unstable) of track t:
            d of the pair when the stable end is marginal (undamped lock-in: d is smooth
            through the exceptional point, Re is not), else the zero of Re."""
            stable = p if not unst[p, t] else q
            if partner is not None and abs(re[stable, t]) <= 10 * tol[stable, t] + 1e-300:
                k = partner[0]
                if d[p, k] * d[q, k] <= 0 and d[p, k] != d[q, k]:
                    return _interp_zero(x[p], x[q], d[p, k], d[q, k])
            return _interp_zero(x[p], x[q], re[p, t], re[q, t])

        def partner_at(t, p):
            cands = [(k, o) for k, o in by_track[t] if merged[p, k]]
            if not cands:
                return None
            return min(cands, key=lambda ko: abs(lam[p, t].imag - lam[p, ko[1]].imag))

        for t in range(T):
            if not self.in_band(t):
                continue
            u = unst[:, t]
            # onset (stable -> unstable) and restabilisation between p and p + 1; a coalesced
            # partner makes them a lock-in / lock-out (partner looked up on the unstable side)
            for mask, single, pair, side in (
                (~u[:-1] & u[1:], "onset", "lock_in", 1),
                (u[:-1] & ~u[1:], "restabilisation", "lock_out", 0),
            ):
                for p in np.flatnonzero(mask):
                    part = partner_at(t, p + side)
                    v, s = crossing(t, p, p + 1, part)
                    fr = float((1 - s) * f[p, t] + s * f[p + 1, t])
                    iv = (int(p), int(p + 1))
                    events.append(
                        ModeEvent(
                            single, self.parameter, v, iv, (t,), (self.labels[t],), fr, coalesced=part is not None
                        )
                    )
                    if part is not None:
                        o = part[1]
                        fr2 = float((1 - s) * 0.5 * (f[p, t] + f[p, o]) + s * 0.5 * (f[p + 1, t] + f[p + 1, o]))
                        events.append(
                            ModeEvent(
                                pair,
                                self.parameter,
                                v,
                                iv,
                                (t, o),
                                (self.labels[t], self.labels[o]),
                                fr2,
                                coalesced=True,
                            )
                        )
        order = {"lock_in": 0, "onset": 1, "lock_out": 2, "restabilisation": 3}
        events.sort(key=lambda e: (e.value, order[e.kind]))
        return events
