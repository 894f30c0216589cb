"""The result of a stability map (thesis Ch. 4, Figs. 4.7, 4.9-4.14): :class:`StabilityMap`,
the eigenvalues of eq. (4.18) on a grid of two contact parameters, with the unstable-mode
masks and counts, the most unstable in-band mode per point and the tracked modes; and the
unstable set of one point (Re(lambda) > growth_rtol |lambda|, Im >= 0).

Computed by :func:`brakesqueal.analysis.maps.stability_map` (fast path) and
:func:`brakesqueal.analysis.map_reference.reference_map` (naive loop).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError
from . import tracking as _tr

__all__ = ["StabilityMap", "unstable_set", "same_unstable_sets", "DEFAULT_GROWTH_RTOL"]

#: an eigenvalue counts as unstable when Re > DEFAULT_GROWTH_RTOL * |lambda|; the
#: round-off of dgeev on the default model is ~1e-14 |lambda| (Re of the exactly
#: undamped disc sine modes), physically relevant growth rates are > 1e-5 |lambda|.
DEFAULT_GROWTH_RTOL = 1e-9


def unstable_set(eigenvalues: np.ndarray, growth_rtol: float = DEFAULT_GROWTH_RTOL) -> np.ndarray:
    """Unstable modes among ``eigenvalues`` of one point: the eigenvalues with
    Re > growth_rtol |lambda| and Im >= 0 (one per conjugate pair), sorted by frequency.

    Parameters
    ----------
    eigenvalues : ndarray
        The eigenvalues of one point [1/s].
    growth_rtol : float
        Relative growth threshold [-].

    Returns
    -------
    ndarray
        The unstable eigenvalues with Im >= 0, by frequency.
    """
    lam = np.asarray(eigenvalues).ravel()
    sel = (lam.real > growth_rtol * np.abs(lam)) & (lam.imag >= 0)
    out = lam[sel]
    return out[np.lexsort((out.real, out.imag))]


def same_unstable_sets(a: np.ndarray, b: np.ndarray, rtol: float = 1e-6) -> bool:
    """Two unstable sets (from :func:`unstable_set`) hold the same modes: equal count and
    pairwise |a - b| <= rtol |a| after sorting by frequency.

    Parameters
    ----------
    a, b : ndarray
        Unstable sets of :func:`unstable_set`.
    rtol : float
        Relative tolerance [-] (absolute below |lambda| = 1).

    Returns
    -------
    bool
    """
    if a.shape != b.shape:
        return False
    return bool(np.all(np.abs(a - b) <= rtol * np.maximum(np.abs(a), 1.0)))


@dataclass(eq=False)
class StabilityMap:
    """Eigenvalues of the linear model on a grid ``y_values`` x ``x_values``.

    Arrays are indexed [iy, ix, ...]. ``eigenvalues``: all 2n per point, sorted by
    (Im, Re). ``tracked``: eigenvalues of the tracked modes [iy, ix, track] (Im >= 0
    representatives), ``track_labels`` their dominant DOF at the first grid point,
    ``track_mac`` / ``column_mac`` the MAC of each assignment to the neighbour along x /
    along y (every point is matched to both, :func:`~brakesqueal.analysis.tracking.track_grid`).
    ``values`` gives the full parameter set used, ``info`` what the
    solver did, ``timings`` where the time went [s].
    """

    x_name: str | None
    x_values: np.ndarray
    y_name: str | None
    y_values: np.ndarray
    values: dict
    band_hz: tuple | None
    eigenvalues: np.ndarray
    growth_rtol: float = DEFAULT_GROWTH_RTOL
    tracked: np.ndarray | None = None
    track_labels: tuple = ()
    track_mac: np.ndarray | None = None
    column_mac: np.ndarray | None = None
    track_vectors: np.ndarray | None = None  # [iy, ix, n, track] displacement parts
    info: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)

    @property
    def shape(self) -> tuple[int, int]:
        return self.eigenvalues.shape[:2]

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.eigenvalues.imag / (2 * np.pi)

    @property
    def unstable_mask(self) -> np.ndarray:
        """[iy, ix, k]: eigenvalue k is an unstable mode (Re > tol, Im >= 0)."""
        lam = self.eigenvalues
        return (lam.real > self.growth_rtol * np.abs(lam)) & (lam.imag >= 0)

    @property
    def in_band_mask(self) -> np.ndarray:
        f = self.frequencies_hz
        if self.band_hz is None:
            return f >= 0
        return (f >= self.band_hz[0]) & (f <= self.band_hz[1])

    @property
    def n_unstable(self) -> np.ndarray:
        """Number of unstable modes per point (whole spectrum)."""
        return self.unstable_mask.sum(-1)

    @property
    def n_unstable_in_band(self) -> np.ndarray:
        return (self.unstable_mask & self.in_band_mask).sum(-1)

    def unstable_modes(self, iy: int, ix: int, band: bool = False) -> np.ndarray:
        """Unstable eigenvalues at grid point (iy, ix), Im >= 0, sorted by frequency."""
        lam = self.eigenvalues[iy, ix]
        if band:
            lam = lam[self.in_band_mask[iy, ix]]
        return unstable_set(lam, self.growth_rtol)

    @property
    def max_growth_rate(self) -> np.ndarray:
        """Largest real part [1/s] per point among the modes in the band."""
        re = np.where(self.in_band_mask, self.eigenvalues.real, -np.inf)
        return re.max(-1)

    @property
    def squeal_frequency_hz(self) -> np.ndarray:
        """Frequency [Hz] of the most unstable in-band mode per point (nan if stable)."""
        mask = self.unstable_mask & self.in_band_mask
        re = np.where(mask, self.eigenvalues.real, -np.inf)
        k = re.argmax(-1)
        f = np.take_along_axis(self.frequencies_hz, k[..., None], -1)[..., 0]
        return np.where(mask.any(-1), f, np.nan)

    def index(self, x=None, y=None) -> tuple[int, int]:
        """Nearest grid indices (iy, ix) of parameter values x, y."""
        ix = 0 if x is None else int(np.argmin(np.abs(self.x_values - x)))
        iy = 0 if y is None else int(np.argmin(np.abs(self.y_values - y)))
        return iy, ix

    def row(self, iy: int, **event_options) -> "_tr.ModeTracks":
        """Tracked modes along x at y_values[iy] (with lock-in / lock-out events)."""
        self._need_tracks()
        return _tr.ModeTracks(
            self.x_name,
            self.x_values,
            self.tracked[iy],
            self.track_labels,
            None if self.track_mac is None else self.track_mac[iy],
            self.growth_rtol,
            self.band_hz,
            vectors=self.track_vectors[iy],
            **event_options,
        )

    def column(self, ix: int, **event_options) -> "_tr.ModeTracks":
        """Tracked modes along y at x_values[ix] (tracks follow the row-wise labelling)."""
        self._need_tracks()
        return _tr.ModeTracks(
            self.y_name,
            self.y_values,
            self.tracked[:, ix],
            self.track_labels,
            None if self.column_mac is None else self.column_mac[:, ix],
            self.growth_rtol,
            self.band_hz,
            vectors=self.track_vectors[:, ix],
            **event_options,
        )

    def _need_tracks(self):
        if self.tracked is None:
            raise ParameterError("track", False, "the map was computed without tracking; use track=True")

    def summary(self) -> str:
        nu = self.n_unstable_in_band if self.band_hz else self.n_unstable
        lines = [
            f"stability map {self.y_name} x {self.x_name}: {self.shape[0]} x {self.shape[1]} points, "
            f"{int((nu > 0).sum())} unstable" + (f" in {self.band_hz} Hz" if self.band_hz else ""),
            f"  dof: {self.info.get('n_dof')} (eigenproblem {self.info.get('n_solved')}, dropped "
            f"{len(self.info.get('dropped', ()))} decoupled)",
            "  timings: " + ", ".join(f"{k} {v:.3f} s" for k, v in self.timings.items()),
        ]
        return "\n".join(lines)
