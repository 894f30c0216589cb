"""Complex eigenvalue analysis of a disc brake (:class:`~brakesqueal.assembly.disc_brake.DiscBrake`):
unstable modes, their participation of disc / pads, mode shapes on the disc and pads, and maps
of the growth rate over mu x clamp force and mu x contact stiffness.

Linear model: eq. (4.18) generalised to several stator bodies (DiscBrake.linear_matrices) at
constant mu (default mu(V = 1) of the friction law; a magnitude along the sliding direction, so
with a disc turning backwards it enters as -mu where the law is odd, mu(V = -1) < 0), optionally
with the disc's rotation terms at the drive speed and the friction-slope term P0 dmu/dV / V0. Modes and their dominant
coordinates come from :func:`~brakesqueal.analysis.cea.cea` on (M, C, K) with the brake's
coordinate labels (same conventions: one mode per conjugate pair, unstable iff Re lambda >
neutral_tol |lambda|). Participation of a body: the share sum_{j in body} |x_j|^2 / sum |x_j|^2
of the displacement part of the right eigenvector (unit modal masses: the kinetic-energy share
of the mode's motion).

Mode shapes (for plots): the eigenvector's phase is fixed so that its largest coordinate
(:func:`~brakesqueal._linalg.dominant_index`) is real and positive; the disc's out-of-plane
displacement Re(Phi_d^n x_d) on a polar grid and each pad's friction-face normal displacement
Re(u_z x_pad) on its node grid, both scaled together by the largest magnitude.

Maps: for each clamp force the static state (active set, pressure, pressure-dependent tangent
stiffness) is solved again (DiscBrake.with_changes); the eigenvalues at every mu then come
from numpy's batched ``eigvals``.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy import linalg

from .._linalg import dominant_index, first_order
from ..assembly.disc_brake import DiscBrake
from ..errors import NumericalError, ParameterError, check_nonnegative
from .cea import cea

__all__ = [
    "brake_cea",
    "brake_mode_vectors",
    "participation",
    "mode_shapes",
    "growth_map",
    "growth_over_mu",
    "mu_sweep",
]


def _mu(brake: DiscBrake, mu):
    if mu is None:
        return float(brake.contact.friction.mu(np.array(1.0)))
    return check_nonnegative("mu", mu)


def _matrices(brake: DiscBrake, mu: float, rotation: bool, with_friction_slope: bool):
    speed = brake.drive.speed(0.0) if rotation else 0.0
    # mu is a magnitude along the sliding direction: a disc turning backwards reverses the friction
    # where its law does (mu(V = -1) < 0, as in DiscBrake.rhs; ConstantFriction assumes one direction)
    back = brake.drive.speed(0.0) < 0 and float(brake.contact.friction.mu(np.array(-1.0))) < 0
    return brake.linear_matrices(-mu if back else mu, speed, with_friction_slope)


def participation(brake: DiscBrake, x: np.ndarray) -> dict:
    """Body participation of a mode (module docstring).

    Parameters
    ----------
    brake : DiscBrake
    x : ndarray
        Displacement part (n,) of an eigenvector.

    Returns
    -------
    dict
        {'disc': share, pad name: share, ...}, summing to 1.
    """
    w = np.abs(np.asarray(x)) ** 2
    tot = w.sum()
    return {name: float(w[sl].sum() / tot) if tot > 0 else 0.0 for name, sl in brake.body_slices().items()}


def brake_mode_vectors(
    brake: DiscBrake, mu: float | None = None, *, rotation: bool = True, with_friction_slope: bool = False
):
    """(eigenvalues with Im >= 0 by frequency, displacement eigenvectors (n, k)) of the linear model.

    Parameters
    ----------
    brake : DiscBrake
    mu : float, optional
        Friction coefficient (default mu(V = 1)).
    rotation, with_friction_slope : bool
        Disc rotation terms at the drive speed; the P0 dmu/dV term.

    Returns
    -------
    (ndarray, ndarray)
    """
    A = first_order(*_matrices(brake, _mu(brake, mu), rotation, with_friction_slope))
    if not np.all(np.isfinite(A)):
        raise NumericalError("disc brake CEA: the system matrix holds NaN or inf")
    lam, vec = linalg.eig(A)
    keep = np.flatnonzero(lam.imag >= 0.0)
    order = keep[np.lexsort((lam[keep].real, np.abs(lam[keep].imag)))]
    return lam[order], vec[: brake.n, order]


def brake_cea(
    brake: DiscBrake,
    mu: float | None = None,
    *,
    rotation: bool = True,
    with_friction_slope: bool = False,
    neutral_tol: float = 1e-9,
    min_share: float = 0.05,
) -> dict:
    """CEA report of a disc brake: counts, every mode (frequency, growth rate, damping ratio,
    stability, dominant coordinates, body participation) and the unstable ones by growth rate.

    Parameters
    ----------
    brake : DiscBrake
    mu : float, optional
        Friction coefficient (default mu(V = 1) of the friction law).
    rotation : bool
        Include the disc's rotation terms at the drive speed.
    with_friction_slope : bool
        Include P0 dmu/dV / V0.
    neutral_tol, min_share : float
        As :func:`~brakesqueal.analysis.cea.cea`.

    Returns
    -------
    dict
        JSON-able.
    """
    mu_v = _mu(brake, mu)
    M, C, K = _matrices(brake, mu_v, rotation, with_friction_slope)
    modes = cea((M, C, K), labels=brake.coordinate_labels(), neutral_tol=neutral_tol, min_share=min_share)
    lam, X = brake_mode_vectors(brake, mu_v, rotation=rotation, with_friction_slope=with_friction_slope)
    rows = []
    for md in modes:
        k = int(np.argmin(np.abs(lam - md.eigenvalue)))
        d = md.as_dict()
        d["participation"] = participation(brake, X[:, k])
        rows.append(d)
    unstable = sorted((r for r in rows if not r["stable"]), key=lambda r: -r["real_part_per_s"])
    return {
        "model": "eq. (4.18) with the pads (DiscBrake.linear_matrices)"
        + (", disc rotation terms at the drive speed" if rotation else ", non-rotating"),
        "friction_coefficient": mu_v,
        "friction_slope_included": bool(with_friction_slope),
        "speed_rad_per_s": float(brake.drive.speed(0.0)) if rotation else 0.0,
        "n_states": 2 * brake.n,
        "neutral_tolerance": neutral_tol,
        "min_share": min_share,
        "brake": brake.describe(),
        "unstable_count": len(unstable),
        "unstable_modes": unstable,
        "modes": rows,
    }


def mode_shapes(brake: DiscBrake, x: np.ndarray, n_r: int = 24, n_theta: int = 180) -> dict:
    """Real, phase-fixed shapes of displacement vector ``x`` for plots (module docstring).

    Parameters
    ----------
    brake : DiscBrake
    x : ndarray
        Displacement part (n,) of an eigenvector.
    n_r, n_theta : int
        The disc's polar grid.

    Returns
    -------
    dict
        'disc': (r, theta, w) on an (n_r, n_theta + 1) grid; per pad name (r, theta, u_z) on its node
        grid (N_r, N_theta) or (nodes, 1); all divided by their common largest magnitude.
    """
    x = np.asarray(x, complex)
    x = x * np.exp(-1j * np.angle(x[dominant_index(x)]))
    d = brake.disc
    r = np.linspace(d.inner_radius, d.outer_radius, n_r)
    th = np.linspace(0.0, 2 * np.pi, n_theta + 1)
    R, TH = np.meshgrid(r, th, indexing="ij")
    w = (d.normal_shapes(R.ravel(), TH.ravel()) @ x[: brake.nd]).real.reshape(R.shape)
    out = {"disc": (R, TH, w)}
    for p, sl in zip(brake.pads, list(brake.body_slices().values())[1:]):
        uz = (p.face_shapes[:, :, 2] @ x[sl]).real * p.face
        shape = p.grid if p.grid is not None and int(np.prod(p.grid)) == p.n_nodes else (p.n_nodes, 1)
        out[p.name] = tuple(a.reshape(shape) for a in (p.node_radius, p.node_angle, uz))
    scale = max(float(np.max(np.abs(v[2]))) for v in out.values()) or 1.0
    return {k: (a, b, c / scale) for k, (a, b, c) in out.items()}


def _check_axis(name: str, values) -> np.ndarray:
    v = np.asarray(values, float)
    if v.ndim != 1 or v.size < 1 or not np.all(np.isfinite(v)) or np.any(v < 0):
        raise ParameterError(name, values, "must be a 1-D array of finite values >= 0")
    return v


def growth_over_mu(brake: DiscBrake, mus, *, rotation: bool = True, neutral_tol: float = 1e-9):
    """One row of :func:`growth_map` (for maps over a parameter that needs the brake rebuilt,
    e.g. the pads' material).

    Parameters
    ----------
    brake : DiscBrake
    mus : array_like
        Friction coefficients (>= 0).
    rotation : bool
        Disc rotation terms at the drive speed.
    neutral_tol : float
        As in the CEA.

    Returns
    -------
    (ndarray, ndarray, ndarray)
        Largest Re lambda [1/s], number of unstable modes, frequency [Hz] of the least stable mode,
        each per mu.
    """
    return _growth(brake, _check_axis("mu", mus), rotation, neutral_tol)


def _growth(brake: DiscBrake, mus: np.ndarray, rotation: bool, neutral_tol: float):
    """(largest Re lambda, number of unstable modes, frequency of the least stable) at each mu."""
    As = np.stack([first_order(*_matrices(brake, float(m), rotation, False)) for m in mus])
    lam = np.linalg.eigvals(As)
    top = np.where(lam.imag >= 0, lam.real, -np.inf)
    k = np.argmax(top, axis=1)
    lk = lam[np.arange(len(mus)), k]
    unstable = ((lam.real > neutral_tol * np.abs(lam)) & (lam.imag >= 0)).sum(axis=1)
    return lk.real, unstable, np.abs(lk.imag) / (2 * np.pi)


def growth_map(
    brake: DiscBrake, mus, parameter: str, values, *, rotation: bool = True, neutral_tol: float = 1e-9
) -> dict:
    """Growth rate of the least stable mode over mu x ``parameter``.

    Parameters
    ----------
    brake : DiscBrake
    mus : array_like
        Friction coefficients (>= 0).
    parameter : str
        'clamp_force' [N] (static state solved again at each value) or 'stiffness_scale' (factor
        on the contact's normal stiffness per area and its pressure slope).
    values : array_like
        The parameter's values (>= 0).
    rotation : bool
        Disc rotation terms at the drive speed.
    neutral_tol : float
        As in the CEA.

    Returns
    -------
    dict
        mu, parameter values, ``max_real_part_per_s``, ``unstable_count``, ``frequency_hz``
        (least stable mode), each (len(values), len(mus)).
    """
    mus = _check_axis("mu", mus)
    vals = _check_axis(parameter, values)
    if parameter not in ("clamp_force", "stiffness_scale"):
        raise ParameterError("parameter", parameter, "must be 'clamp_force' or 'stiffness_scale'")
    re, cnt, fq = (np.zeros((vals.size, mus.size)) for _ in range(3))
    c = brake.contact
    for i, v in enumerate(vals):
        if parameter == "clamp_force":
            b = brake.with_changes(static_load=float(v))
        else:
            b = brake.with_changes(
                contact=replace(
                    c,
                    normal_stiffness_per_area=c.normal_stiffness_per_area * v,
                    normal_stiffness_pressure_slope=c.normal_stiffness_pressure_slope * v,
                )
            )
        re[i], cnt[i], fq[i] = _growth(b, mus, rotation, neutral_tol)
    return {
        "mu": mus,
        parameter: vals,
        "parameter": parameter,
        "max_real_part_per_s": re,
        "unstable_count": cnt.astype(int),
        "frequency_hz": fq,
    }


def mu_sweep(brake: DiscBrake, mus, *, rotation: bool = True, band_hz=None) -> dict:
    """All eigenvalues (Im > 0) at each mu, for lock-in plots.

    Parameters
    ----------
    brake : DiscBrake
    mus : array_like
        Friction coefficients (>= 0).
    rotation : bool
        Disc rotation terms at the drive speed.
    band_hz : (float, float), optional
        Keep this frequency range (others NaN).

    Returns
    -------
    dict
        ``mu`` (k,), ``frequency_hz`` and ``real_part_per_s`` (k, modes), by frequency at each mu.
    """
    mus = _check_axis("mu", mus)
    As = np.stack([first_order(*_matrices(brake, float(m), rotation, False)) for m in mus])
    lam = np.linalg.eigvals(As)
    f_all, r_all = [], []
    for row in lam:
        row = row[row.imag > 0]
        row = row[np.lexsort((row.real, row.imag))]
        f_all.append(row.imag / (2 * np.pi))
        r_all.append(row.real)
    m = min(len(f) for f in f_all)
    f, r = np.array([x[:m] for x in f_all]), np.array([x[:m] for x in r_all])
    if band_hz is not None:
        inside = (f >= band_hz[0]) & (f <= band_hz[1])
        f, r = np.where(inside, f, np.nan), np.where(inside, r, np.nan)
    return {"mu": mus, "frequency_hz": f, "real_part_per_s": r}
