"""Frequency response functions (FRFs) of the linear pin-on-disc model (thesis Ch. 7,
Figs. 7.2, 7.4, 7.6, 7.7).

The model is the second-order system of eq. (4.18), M q'' + C q' + K q = F f(t), with
the force f at excitation points distributed by F (mode shapes at the point, n x n_in)
and the responses y = D q (n_out x n). Receptance, mobility and accelerance:
    H(omega) = D (K - omega^2 M + i omega C)^-1 F,   Y = i omega H,   A = -omega^2 H.
It is evaluated (:mod:`brakesqueal.analysis.frf_poles`, re-exported here) from the poles and
residues of the first-order form x' = A x + B f (eigen-decomposition A = V diag(lambda) V^-1,
exact for a diagonalisable A):
    H(omega) = sum_r R_r / (i omega - lambda_r),  R_r = (D V)[:, r] (V^-1 B)[r, :];
:func:`direct_frf` solves the second-order equations at each frequency (the reference;
used instead where A is defective, e.g. a free pin's undamped rigid axial mode, which
:func:`compute_frf` detects by checking the modal sum against it at seven frequencies).

Configurations: disc at rest (mu = 0, no sliding: Sec. 7.3) or rotating at the drive
speed (rotation terms E, J of eqs. 2.6-2.8, mu frozen at mu(V = 1), optionally the
friction slope P0 dmu/dV / V0); pin in contact (the contact springs and dampers at the
scenario's values, i.e. at its static load) or free (no contact: disc and pin apart).
A rotating model with friction may be unstable (Re(lambda) > 0): its FRF is then not a
measurable steady state, and :class:`FrfResult` says so (``unstable``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..assembly.pin_on_disc import PinOnDisc
from ..components.contact import contact_matrices
from ..errors import ParameterError, check_choice
from .frf_poles import direct_frf, frequency_grid, frf_from_poles, poles_residues

__all__ = [
    "QUANTITIES",
    "FrfPoint",
    "FrfResult",
    "model_matrices",
    "force_distribution",
    "poles_residues",
    "frf_from_poles",
    "direct_frf",
    "frequency_grid",
    "compute_frf",
    "convert",
    "peak_frequencies",
    "frequency_table",
]

#: FRF kind -> (power of i omega applied to the receptance, unit)
QUANTITIES = {"receptance": (0, "m/N"), "mobility": (1, "m/(s N)"), "accelerance": (2, "m/(s^2 N)")}
_PIN_DIRECTIONS = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class FrfPoint:
    """A force or response point. ``kind`` 'disc': out-of-plane (z) at ``radius`` [m],
    ``angle_deg`` theta_S from the pin (stationary frame; an LDV point reads here);
    'pin': at ``position`` [m] from the clamp (default: the tip), ``direction`` x (axial),
    y (sliding) or z (radial), on the pin axis."""

    kind: str = "disc"
    radius: float = 0.0
    angle_deg: float = 0.0
    position: float = -1.0  # pin: < 0 = the tip (pin length)
    direction: str = "z"
    name: str = ""

    def __post_init__(self):
        check_choice("frf.point.kind", self.kind, ("disc", "pin"))
        if self.kind == "disc" and self.direction != "z":
            raise ParameterError("frf.point.direction", self.direction, "a disc point is out-of-plane: 'z'")
        if self.kind == "pin":
            check_choice("frf.point.direction", self.direction, tuple(_PIN_DIRECTIONS))

    @property
    def label(self) -> str:
        if self.name:
            return self.name
        if self.kind == "disc":
            return f"disc r={self.radius:g} m th={self.angle_deg:g} deg z"
        pos = "tip" if self.position < 0 else f"x={self.position:g} m"
        return f"pin {pos} {self.direction}"


def force_distribution(system: PinOnDisc, point: FrfPoint) -> np.ndarray:
    """Generalised force per unit point force (n,): [phi_d(r, theta), 0] for a disc point,
    [0, phi_p(x, direction)] for a pin point (mass-normalised shapes, 1/sqrt(kg)).

    Parameters
    ----------
    system : PinOnDisc
        The model.
    point : FrfPoint
        A disc point (radius [m], angle [deg]) or a pin point (position [m], direction).

    Returns
    -------
    ndarray, shape (n,)
        Generalised force per unit point force [1/sqrt(kg)].

    Raises
    ------
    ParameterError
        A pin position beyond the pin.
    """
    out = np.zeros(system.n)
    if point.kind == "disc":
        out[: system.nd] = system.disc.normal_shapes(
            np.array([point.radius]), np.array([math.radians(point.angle_deg)])
        )[0]
    else:
        x = system.pin.length if point.position < 0 else point.position
        if not 0.0 <= x <= system.pin.length + 1e-12:
            raise ParameterError(
                "frf.point.position",
                point.position,
                f"must lie on the pin, in [0, {system.pin.length:g}] m (or < 0: the tip)",
            )
        out[system.nd :] = system.pin.point_shapes([[x, 0.0, 0.0]])[0, :, _PIN_DIRECTIONS[point.direction]]
    return out


def model_matrices(
    system: PinOnDisc,
    *,
    contact: bool = True,
    rotating: bool = False,
    friction_slope: bool = False,
    mu: float | None = None,
):
    """(M, C, K) of the FRF configuration. At rest: speed 0, mu 0 (eq. 4.18 without
    friction); rotating: drive speed at t = 0, ``mu`` (default mu(V = 1)) and, with
    ``friction_slope``, the damping P0 dmu/dV / V0 of the sliding equilibrium. Without
    ``contact`` the structural matrices of disc and pin alone.

    Parameters
    ----------
    system : PinOnDisc
        The model.
    contact : bool
        Include the contact's stiffness and damping (and friction when rotating).
    rotating : bool
        Disc at its drive speed at t = 0 with friction ``mu`` (else at rest, mu = 0).
    friction_slope : bool
        Include the damping of the friction law's slope (rotating only).
    mu : float or None
        Friction coefficient [-] (None: mu(V = 1)).

    Returns
    -------
    M, C, K : ndarray, shape (n, n)
        Mass, damping and stiffness in modal coordinates (eq. 4.18).
    """
    speed = system.drive.speed(0.0) if rotating else 0.0
    if not contact:
        return system.structural_matrices(speed=speed)
    law = system.contact.friction
    mu0 = (float(law.mu(np.array(1.0))) if mu is None else float(mu)) if rotating else 0.0
    M, C, K = system.structural_matrices(speed=speed)
    fd = None
    if rotating and friction_slope:
        q0 = system.sliding_initial_state(0.0)[: system.n]
        p0 = system.contact_state(0.0, q0, np.zeros(system.n)).normal_force
        fd = p0 * float(law.dmu(np.array(1.0))) / system.reference_speed(0.0)
    Cc, Kc = contact_matrices(system.Wn, system.Vt, system.kn, system.cn, system.kt, system.ct, mu0, fd)
    return M, C + Cc, K + Kc


def convert(receptance: np.ndarray, omega, kind: str) -> np.ndarray:
    """Receptance -> ``kind`` (receptance, mobility, accelerance): times (i omega)^p.

    Parameters
    ----------
    receptance : ndarray, shape (..., n_freq)
        Receptance [m/N].
    omega : array_like, shape (n_freq,)
        Angular frequencies [rad/s].
    kind : str
        'receptance' [m/N], 'mobility' [m/(s N)] or 'accelerance' [m/(s^2 N)].

    Returns
    -------
    ndarray

    Raises
    ------
    ParameterError
        An unknown ``kind``.
    """
    check_choice("frf.quantity", kind, tuple(QUANTITIES))
    return receptance * (1j * np.asarray(omega)) ** QUANTITIES[kind][0]


@dataclass(frozen=True, eq=False)
class FrfResult:
    """Receptance ``receptance`` (n_out, n_in, n_freq) [m/N] on ``frequency_hz`` with its
    points, the model's poles [1/s] and the configuration it was computed for."""

    frequency_hz: np.ndarray
    receptance: np.ndarray
    excitations: tuple
    responses: tuple
    poles: np.ndarray
    configuration: dict = field(default_factory=dict)

    @property
    def omega(self) -> np.ndarray:
        return 2 * np.pi * self.frequency_hz

    @property
    def unstable(self) -> bool:
        return bool(np.any(self.poles.real > 1e-9 * np.abs(self.poles)))

    def quantity(self, kind: str) -> np.ndarray:
        return convert(self.receptance, self.omega, kind)

    def modes_in_band(self):
        """(natural frequency [Hz], damped frequency [Hz], damping ratio) of the poles with
        Im > 0 inside the computed band, by frequency."""
        p = self.poles[self.poles.imag > 0]
        wn = np.abs(p)
        fd = p.imag / (2 * np.pi)
        sel = (fd >= self.frequency_hz[0]) & (fd <= self.frequency_hz[-1])
        order = np.argsort(fd[sel])
        return wn[sel][order] / (2 * np.pi), fd[sel][order], (-p.real / wn)[sel][order]


def compute_frf(
    system: PinOnDisc,
    excitations,
    responses,
    f_min: float,
    f_max: float,
    *,
    step: float = 1.0,
    points_per_peak: int = 40,
    contact: bool = True,
    rotating: bool = False,
    friction_slope: bool = False,
    mu: float | None = None,
    frequencies=None,
) -> FrfResult:
    """FRFs between ``excitations`` and ``responses`` (FrfPoint sequences) of the model
    configuration (see :func:`model_matrices`), on :func:`frequency_grid` or the given
    ``frequencies`` [Hz].

    Parameters
    ----------
    system : PinOnDisc
        The model.
    excitations, responses : sequence of FrfPoint
        Force and response points (at least one each).
    f_min, f_max : float
        Band [Hz].
    step : float
        Uniform grid spacing [Hz].
    points_per_peak : int
        Points added around each pole.
    contact, rotating, friction_slope, mu
        The configuration (:func:`model_matrices`).
    frequencies : array_like or None
        Frequencies [Hz] instead of :func:`frequency_grid`.

    Returns
    -------
    FrfResult
        Receptance [m/N] (n_out, n_in, n_freq), poles [1/s] and the configuration.

    Raises
    ------
    ParameterError
        No excitation or response, or a bad band or point.
    """
    exc, rsp = tuple(excitations), tuple(responses)
    if not exc or not rsp:
        raise ParameterError("frf.points", (len(exc), len(rsp)), "needs at least one excitation and one response")
    M, C, K = model_matrices(system, contact=contact, rotating=rotating, friction_slope=friction_slope, mu=mu)
    F = np.column_stack([force_distribution(system, p) for p in exc])
    D = np.vstack([force_distribution(system, p) for p in rsp])
    lam, R = poles_residues(M, C, K, F, D)
    f = (
        frequency_grid(lam, f_min, f_max, step, points_per_peak)
        if frequencies is None
        else np.asarray(frequencies, float)
    )
    H = frf_from_poles(lam, R, 2 * np.pi * f)
    probe = np.unique(np.linspace(0, f.size - 1, 7).astype(int))
    ref = direct_frf(M, C, K, F, D, 2 * np.pi * f[probe])
    method = "poles and residues"
    if not np.allclose(H[:, :, probe], ref, rtol=1e-6, atol=1e-9 * np.abs(ref).max()):
        # defective A (e.g. a free pin's rigid axial mode without damping: a Jordan block at 0)
        H = direct_frf(M, C, K, F, D, 2 * np.pi * f)
        method = "direct solve (defective state matrix)"
    cfg = {
        "contact": bool(contact),
        "rotating": bool(rotating),
        "friction_slope": bool(friction_slope),
        "speed_rad_per_s": float(system.drive.speed(0.0)) if rotating else 0.0,
        "friction_coefficient": 0.0
        if not (rotating and contact)
        else (float(system.contact.friction.mu(np.array(1.0))) if mu is None else float(mu)),
        "static_load_N": float(system.static_load),
        "method": method,
    }
    return FrfResult(f, H, exc, rsp, lam, cfg)


def peak_frequencies(frequency_hz, frf, *, prominence_db: float = 3.0) -> np.ndarray:
    """Resonance peaks of |frf|: local maxima standing ``prominence_db`` above both
    neighbouring minima, refined by a parabola through the three dB points [Hz].

    Parameters
    ----------
    frequency_hz : array_like, shape (n,)
        Frequencies [Hz].
    frf : array_like, shape (n,)
        Complex or real FRF.
    prominence_db : float
        Smallest prominence of a peak [dB].

    Returns
    -------
    ndarray
        Peak frequencies [Hz].
    """
    from scipy.signal import find_peaks

    f = np.asarray(frequency_hz, float)
    db = 20 * np.log10(np.maximum(np.abs(frf), 1e-300))
    idx, _ = find_peaks(db, prominence=prominence_db)
    out = []
    for i in idx:
        if 0 < i < len(f) - 1:
            x, y = f[i - 1 : i + 2], db[i - 1 : i + 2]
            c = np.polyfit(x - x[1], y, 2)
            out.append(x[1] - c[1] / (2 * c[0]) if c[0] < 0 else x[1])
        else:
            out.append(f[i])
    return np.array(out)


def frequency_table(predicted_hz, measured_hz, tolerance: float = 0.05) -> list[dict]:
    """Measured vs predicted natural frequencies: each measured peak paired with the
    nearest predicted one (relative distance <= ``tolerance``, else unpaired).

    Parameters
    ----------
    predicted_hz, measured_hz : array_like
        Natural frequencies [Hz].
    tolerance : float
        Largest relative distance of a pair [-].

    Returns
    -------
    list of dict
        mode, measured_hz, predicted_hz and difference_pct [%] (None if unpaired), by measured
        frequency.
    """
    pred = np.asarray(predicted_hz, float)
    rows = []
    for k, fm in enumerate(np.sort(np.asarray(measured_hz, float))):
        row = {"mode": k + 1, "measured_hz": float(fm), "predicted_hz": None, "difference_pct": None}
        if pred.size:
            j = int(np.argmin(np.abs(pred - fm)))
            if abs(pred[j] - fm) <= tolerance * fm:
                row["predicted_hz"] = float(pred[j])
                row["difference_pct"] = float(100 * (pred[j] - fm) / fm)
        rows.append(row)
    return rows
