"""Modes followed over the friction coefficient and the sign changes of their net work
(thesis Sec. 4.4.2, Fig. 4.12-4.14): :func:`track_mode` follows one mode of the linear
model (eq. 4.18) over mu with the energy flow of :mod:`brakesqueal.analysis.energy` at each
point, :func:`track_mode_kn` over the normal contact stiffness at a fixed mu (Fig. 4.17-4.18);
:func:`work_sign_change` and :func:`growth_sign_change` locate where W_net and Re(lambda) change sign (lock-in /
lock-out), which the identity W_net = 2 Re(lambda) T E_bar makes the same points.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize

from .._linalg import mac
from ..errors import NumericalError, ParameterError
from .energy import FORCES, LinearContactModel, as_linear_model, mode_energy, select_mode
from .tracking import follow_mode

__all__ = ["ModeTrack", "WorkCrossing", "track_mode", "track_mode_kn", "work_sign_change", "growth_sign_change"]


@dataclass(frozen=True, eq=False)
class ModeTrack:
    """One mode followed over mu (or over ``parameter``, then ``values``, with ``at(value)`` =
    (model, mu) there). Arrays over the sweep points; phases (points, nodes)."""

    mu: np.ndarray
    eigenvalue: np.ndarray
    net_work: np.ndarray  # [J per J of mean energy]
    totals: dict  # force name -> (points,) work per cycle
    phases: dict  # force name -> (points, nodes) relative phase [deg]
    mac: np.ndarray  # MAC of each point with the previous one (1 at the start)
    energies: list  # ModeEnergy per point
    model: LinearContactModel = field(repr=False, default=None)
    parameter: str = "mu"
    values: np.ndarray | None = None
    at: object = field(repr=False, default=None)

    @property
    def x(self) -> np.ndarray:
        """The swept values (mu, or those of ``parameter``)."""
        return self.mu if self.values is None else self.values

    def model_at(self, value: float):
        """(model, mu) at a swept value."""
        return (self.model, float(value)) if self.at is None else self.at(value)

    @property
    def growth_rate(self) -> np.ndarray:
        return self.eigenvalue.real

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.eigenvalue.imag / (2 * np.pi)


def track_mode(
    model,
    mus,
    frequency_hz: float | None = None,
    reference: np.ndarray | None = None,
    speed: float = 0.0,
    mac_min: float = 0.9,
    ambiguity: float = 0.05,
    max_refine: int = 8,
    keep_refined: bool = False,
) -> ModeTrack:
    """Follow one mode over the increasing friction coefficients ``mus``.

    The mode is chosen at mus[0] by frequency closeness to ``frequency_hz`` (or best MAC
    with ``reference``) and followed by :func:`~brakesqueal.analysis.tracking.follow_mode`
    (largest MAC with the previous point, step halved up to ``max_refine`` times where the
    MAC is below ``mac_min`` or within ``ambiguity`` of the runner-up). ``keep_refined``
    keeps the intermediate points in the result.

    Parameters
    ----------
    model : LinearContactModel or PinOnDisc
        The linear model.
    mus : array_like, shape (k,)
        Strictly increasing friction coefficients [-].
    frequency_hz : float or None
        Frequency of the mode at mus[0] [Hz].
    reference : ndarray or None
        Eigenvector of the mode at mus[0] (instead of ``frequency_hz``).
    speed : float
        Disc speed [rad/s] (PinOnDisc only).
    mac_min : float
        Smallest MAC accepted between consecutive points [-].
    ambiguity : float
        Smallest MAC margin over the runner-up [-].
    max_refine : int
        Most step halvings between two points.
    keep_refined : bool
        Keep the intermediate points.

    Returns
    -------
    ModeTrack
        Eigenvalues, net work [J per J of mean energy], work totals and phases over mu.

    Raises
    ------
    ParameterError
        ``mus`` is not a strictly increasing 1-D array, or no mode is chosen.
    """
    m = as_linear_model(model, speed)
    mus = np.asarray(mus, float)
    if mus.ndim != 1 or mus.size < 1 or np.any(np.diff(mus) <= 0):
        raise ParameterError("mus", mus[:4].tolist(), "must be a strictly increasing 1-D array")
    lam0, phi0 = select_mode(m, mus[0], frequency_hz, reference)
    path = follow_mode(
        m.modes, mus, lam0, phi0, mac_min=mac_min, ambiguity=ambiguity, max_refine=max_refine, keep_refined=keep_refined
    )
    energies = [mode_energy(m, mu, lam, phi) for mu, lam, phi, _ in path]
    totals = {k: np.array([e.totals[k] for e in energies]) for k in energies[0].totals}
    phases = {k: np.array([e.forces[k].phase_deg for e in energies]) for k in FORCES}
    return ModeTrack(
        np.array([p[0] for p in path]),
        np.array([p[1] for p in path]),
        np.array([e.net_work for e in energies]),
        totals,
        phases,
        np.array([p[3] for p in path]),
        energies,
        m,
    )


def track_mode_kn(
    model, kns, mu: float, kn_ref: float, frequency_hz: float, speed: float = 0.0, **follow_options
) -> ModeTrack:
    """Follow one mode over the normal contact stiffness at a fixed friction coefficient
    (thesis Fig. 4.17-4.18, the k_n sweep of Fig. 4.11): the nodal k_n of ``model`` scaled by
    kn / kn_ref at each of the increasing ``kns``.

    Parameters
    ----------
    model : LinearContactModel or PinOnDisc
        The model at k_n = ``kn_ref`` (its contact stiffness per length [N/m^2]).
    kns : array_like
        Increasing k_n per length [N/m^2], >= 0.
    mu : float
        Friction coefficient (eq. 4.13).
    kn_ref : float
        k_n per length of ``model`` [N/m^2], > 0.
    frequency_hz : float
        The mode is the nearest in frequency at kns[0].
    speed : float
        Disc speed [rad/s] (PinOnDisc only).
    **follow_options
        ``mac_min``, ``ambiguity``, ``max_refine``, ``keep_refined`` of :func:`track_mode`.

    Returns
    -------
    ModeTrack
        With ``parameter`` "normal_stiffness_per_length" and ``values`` the k_n reached.

    Raises
    ------
    ParameterError
        ``kns`` not a strictly increasing 1-D array >= 0, or ``kn_ref`` not > 0.
    """
    m = as_linear_model(model, speed)
    kns = np.asarray(kns, float)
    if kns.ndim != 1 or kns.size < 1 or np.any(np.diff(kns) <= 0) or kns[0] < 0:
        raise ParameterError("kns", kns[:4].tolist(), "must be a strictly increasing 1-D array >= 0")
    if not kn_ref > 0:
        raise ParameterError("kn_ref", kn_ref, "must be > 0 N/m^2")

    def at(kn):
        return dataclasses.replace(m, kn=m.kn * (float(kn) / kn_ref)), float(mu)

    lam0, phi0 = select_mode(at(kns[0])[0], mu, frequency_hz)
    path = follow_mode(lambda kn: at(kn)[0].modes(mu), kns, lam0, phi0, **follow_options)
    energies = [mode_energy(at(kn)[0], mu, lam, phi) for kn, lam, phi, _ in path]
    totals = {k: np.array([e.totals[k] for e in energies]) for k in energies[0].totals}
    phases = {k: np.array([e.forces[k].phase_deg for e in energies]) for k in FORCES}
    return ModeTrack(
        np.full(len(path), float(mu)),
        np.array([p[1] for p in path]),
        np.array([e.net_work for e in energies]),
        totals,
        phases,
        np.array([p[3] for p in path]),
        energies,
        m,
        "normal_stiffness_per_length",
        np.array([p[0] for p in path]),
        at,
    )


@dataclass(frozen=True)
class WorkCrossing:
    """A sign change of the net work (or of Re(lambda)) of a tracked mode."""

    mu: float  # the swept value at the sign change (mu, or the track's parameter, e.g. k_n)
    direction: int  # +1: negative -> positive with increasing value (the mode becomes unstable)
    eigenvalue: complex
    phi: np.ndarray = field(repr=False, default=None)

    @property
    def frequency_hz(self) -> float:
        return float(self.eigenvalue.imag / (2 * np.pi))


def _crossings(track: ModeTrack, values: np.ndarray, quantity, xtol: float) -> list[WorkCrossing]:
    out = []
    for k in np.nonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)[0]:
        a, b = track.x[k], track.x[k + 1]
        ref = track.energies[k].phi

        def f(x, ref=ref):
            m, mu = track.model_at(x)
            lam, phi = select_mode(m, mu, reference=ref)
            return quantity(mode_energy(m, mu, lam, phi))

        root = optimize.brentq(f, a, b, xtol=xtol * max(1.0, abs(b)), rtol=4 * np.finfo(float).eps)
        m, mu = track.model_at(root)
        lam, phi = select_mode(m, mu, reference=ref)
        if mac(ref, phi) < 0.5:
            raise NumericalError(
                f"crossing near {track.parameter} = {root:.6g}: the mode changed too much within the "
                f"bracket [{a:.6g}, {b:.6g}] (MAC {mac(ref, phi):.2f}); use a finer mu grid"
            )
        out.append(WorkCrossing(float(root), int(np.sign(values[k + 1])), complex(lam), phi))
    return out


def work_sign_change(
    model_or_track, mus=None, frequency_hz: float | None = None, xtol: float = 1e-12, **track_options
) -> list[WorkCrossing]:
    """The friction coefficients where the net work per cycle of a tracked mode changes
    sign: brackets from the sweep, then a direct root solve (brentq) of the net work
    computed from the forces (:attr:`ModeEnergy.net_work`, mode re-selected in the bracket
    by MAC with the bracket's left end). Pass a :class:`ModeTrack`, or a model with ``mus``
    and ``frequency_hz`` (and :func:`track_mode` options).

    Parameters
    ----------
    model_or_track : ModeTrack, LinearContactModel or PinOnDisc
        A tracked mode, or the model to track it on.
    mus : array_like or None
        Friction coefficients of the track (model only).
    frequency_hz : float or None
        Frequency of the mode at mus[0] [Hz] (model only).
    xtol : float
        Absolute tolerance of the root in mu.
    **track_options
        Further :func:`track_mode` options.

    Returns
    -------
    list of WorkCrossing
        mu, direction (+1: becomes unstable), eigenvalue and eigenvector at each sign change.
    """
    track = (
        model_or_track
        if isinstance(model_or_track, ModeTrack)
        else track_mode(model_or_track, mus, frequency_hz, **track_options)
    )
    return _crossings(track, track.net_work, lambda e: e.net_work, xtol)


def growth_sign_change(
    model_or_track, mus=None, frequency_hz: float | None = None, xtol: float = 1e-12, **track_options
) -> list[WorkCrossing]:
    """As :func:`work_sign_change` for Re(lambda) of the tracked mode.

    Parameters
    ----------
    model_or_track, mus, frequency_hz, xtol, **track_options
        As :func:`work_sign_change`.

    Returns
    -------
    list of WorkCrossing
    """
    track = (
        model_or_track
        if isinstance(model_or_track, ModeTrack)
        else track_mode(model_or_track, mus, frequency_hz, **track_options)
    )
    return _crossings(track, track.growth_rate, lambda e: e.growth_rate, xtol)
