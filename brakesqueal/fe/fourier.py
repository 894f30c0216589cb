"""Fourier (axisymmetric-harmonic) reduction: one r-z cross-section per Fourier order n.

For a body of revolution the 3D displacement field separates exactly into harmonics,
    u_r = U_r(r, z) cos n theta,  u_theta = U_theta(r, z) sin n theta,  u_z = U_z(r, z) cos n theta
(the "cosine" member; the "sine" member is the same field turned by pi / (2n)). With these,
the 3D strains are (Voigt rr, theta theta, zz, rz, r theta, theta z)
    [U_r,r ; (U_r + n U_theta)/r ; U_z,z ; U_r,z + U_z,r] cos n theta,
    [(-n U_r + r U_theta,r - U_theta)/r ; U_theta,z - n U_z / r] sin n theta,
and integrating over theta gives K_n = c_n int B_n^T D B_n r dr dz, M_n = c_n int rho N^T N r dr dz
with c_n = pi (n >= 1) or 2 pi (n = 0). At n = 0 the problem splits into the axisymmetric
(U_r, U_z) and the torsional (U_theta) families. Each eigenpair with n >= 1 is a double mode
(cos and sin) of the 3D body; the Fourier order is exact by construction. The cross-section
is meshed with 8-node serendipity quads (the r-z face of a hex20 ring), integrated with
3 x 3 Gauss points; theta is exact (no circumferential discretisation error), so the full
hex20 model converges to these frequencies as the elements around are refined.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .._threads import blas_threads
from ..errors import NumericalError, ParameterError
from .geometry import Material, Section

__all__ = ["HarmonicModes", "SectionModes", "harmonic_matrices", "solve_harmonic", "solve_fourier", "q8_shape"]

_XI = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [0, -1], [1, 0], [0, 1], [-1, 0]], float)


def q8_shape(xi: np.ndarray, eta: np.ndarray):
    """Q8 serendipity shape functions and derivatives at points (k,): N (k, 8), dN/dxi, dN/deta.

    Parameters
    ----------
    xi, eta : array_like, shape (k,)
        Natural coordinates in [-1, 1].

    Returns
    -------
    N, dN_dxi, dN_deta : ndarray, shape (k, 8)
        Shape functions and their derivatives (corners, then mid-sides).
    """
    xi, eta = np.atleast_1d(xi)[:, None], np.atleast_1d(eta)[:, None]
    a, b = _XI[:, 0][None, :], _XI[:, 1][None, :]
    corner = (np.arange(8) < 4)[None, :]
    N = np.where(
        corner,
        0.25 * (1 + a * xi) * (1 + b * eta) * (a * xi + b * eta - 1),
        np.where(a == 0, 0.5 * (1 - xi**2) * (1 + b * eta), 0.5 * (1 + a * xi) * (1 - eta**2)),
    )
    dxi = np.where(
        corner,
        0.25 * a * (1 + b * eta) * (2 * a * xi + b * eta),
        np.where(a == 0, -xi * (1 + b * eta), 0.5 * a * (1 - eta**2)),
    )
    deta = np.where(
        corner,
        0.25 * b * (1 + a * xi) * (a * xi + 2 * b * eta),
        np.where(a == 0, 0.5 * b * (1 - xi**2), -eta * (1 + a * xi)),
    )
    return N, dxi, deta


def _gauss(order: int = 3):
    g, w = np.polynomial.legendre.leggauss(order)
    xi, eta = np.meshgrid(g, g, indexing="ij")
    return xi.ravel(), eta.ravel(), np.outer(w, w).ravel()


def _geometry(section: Section):
    xi, eta, w = _gauss()
    N, dxi, deta = q8_shape(xi, eta)
    X = section.nodes[section.elements]  # (E, 8, 2)
    J = np.stack([np.einsum("gk,ekd->egd", dxi, X), np.einsum("gk,ekd->egd", deta, X)], axis=2)
    det = J[..., 0, 0] * J[..., 1, 1] - J[..., 0, 1] * J[..., 1, 0]  # (E, G)
    if np.any(det <= 0):
        raise NumericalError("degenerate cross-section element (non-positive Jacobian)")
    inv = np.empty_like(J)
    inv[..., 0, 0], inv[..., 1, 1] = J[..., 1, 1] / det, J[..., 0, 0] / det
    inv[..., 0, 1], inv[..., 1, 0] = -J[..., 0, 1] / det, -J[..., 1, 0] / det
    dN = np.stack([dxi, deta], axis=1)  # (G, 2, 8)
    dNx = np.einsum("egij,gjk->egik", inv, dN)  # (E, G, 2, 8): d/dr, d/dz
    r = np.einsum("gk,ek->eg", N, X[..., 0])
    return N, dNx, r, det * w[None, :]


def harmonic_matrices(section: Section, material: Material, n: int):
    """Dense (K, M) of Fourier order ``n`` for the free section (3 DOFs per node: r, theta, z),
    including the theta integral c_n (module docstring).

    Parameters
    ----------
    section : Section
        The r-z cross-section mesh [m].
    material : Material
        Elasticity and density [kg/m^3].
    n : int
        Fourier order, >= 0.

    Returns
    -------
    K, M : ndarray, shape (3 N, 3 N)
        Stiffness [N/m] and mass [kg] matrices (theta integral c_n = 2 pi for n = 0, pi otherwise).

    Raises
    ------
    ParameterError
        ``n`` is not an integer >= 0.
    """
    if isinstance(n, bool) or int(n) != n or n < 0:
        raise ParameterError("fourier.order", n, "must be an integer >= 0")
    N, dNx, r, wdet = _geometry(section)
    E, G = r.shape
    Nr, Nz = dNx[:, :, 0, :], dNx[:, :, 1, :]
    Nn = np.broadcast_to(N, (E, G, 8)) / r[..., None]
    B = np.zeros((E, G, 6, 8, 3))
    B[..., 0, :, 0] = Nr
    B[..., 1, :, 0] = Nn
    B[..., 1, :, 1] = n * Nn
    B[..., 2, :, 2] = Nz
    B[..., 3, :, 0] = Nz
    B[..., 3, :, 2] = Nr
    B[..., 4, :, 0] = -n * Nn
    B[..., 4, :, 1] = Nr - Nn
    B[..., 5, :, 1] = Nz
    B[..., 5, :, 2] = -n * Nn
    B = B.reshape(E, G, 6, 24)
    c = 2 * np.pi if n == 0 else np.pi
    wr = c * wdet * r
    D = material.elasticity()
    # Ke = sum_g wr B^T D B, Me = rho sum_g wr Nm Nm^T as batched products (the four-operand
    # einsum without a contraction order cost ~20x more)
    WB = (B * wr[..., None, None]).reshape(E, G * 6, 24)
    DB = np.matmul(D, B).reshape(E, G * 6, 24)
    Ke = np.matmul(WB.transpose(0, 2, 1), DB)
    Nm = np.einsum("gk,ab->gkab", N, np.eye(3)).reshape(G, 24, 3)
    Me = material.density * (wr @ np.matmul(Nm, Nm.transpose(0, 2, 1)).reshape(G, 576)).reshape(E, 24, 24)
    dofs = (3 * section.elements[:, :, None] + np.arange(3)[None, None, :]).reshape(E, 24)
    nd = 3 * section.n_nodes
    K = np.zeros((nd, nd))
    M = np.zeros((nd, nd))
    rows = np.repeat(dofs, 24, axis=1).ravel()
    cols = np.tile(dofs, (1, 24)).ravel()
    np.add.at(K, (rows, cols), Ke.ravel())
    np.add.at(M, (rows, cols), Me.ravel())
    return K, M


@dataclass(frozen=True, eq=False)
class HarmonicModes:
    """Modes of one Fourier order: ``frequencies_hz`` (k,), ``shapes`` (k, N, 3) section
    amplitudes (U_r, U_theta, U_z) normalised to unit 3D modal mass of the cosine member."""

    order: int
    frequencies_hz: np.ndarray
    shapes: np.ndarray


def solve_harmonic(
    section: Section, material: Material, n: int, max_frequency: float | None = None, count: int | None = None
) -> HarmonicModes:
    """Eigenpairs of order ``n``: all below ``max_frequency`` [Hz] and/or the lowest ``count``.

    Parameters
    ----------
    section : Section
        The r-z cross-section mesh [m] with its fixed nodes.
    material : Material
        Elasticity and density.
    n : int
        Fourier order, >= 0.
    max_frequency : float or None
        Keep modes at or below this frequency [Hz].
    count : int or None
        Keep the lowest ``count`` modes.

    Returns
    -------
    HarmonicModes
        Frequencies [Hz] and section amplitudes (k, N, 3), largest component positive.

    Raises
    ------
    NumericalError
        The eigen-solution failed.
    """
    K, M = harmonic_matrices(section, material, n)
    free = np.setdiff1d(np.arange(K.shape[0]), (3 * section.fixed[:, None] + np.arange(3)).ravel())
    Kf, Mf = K[np.ix_(free, free)], M[np.ix_(free, free)]
    kw = {}
    if count is not None:
        kw["subset_by_index"] = [0, min(count, free.size) - 1]
    elif max_frequency is not None:
        kw["subset_by_value"] = [-np.inf, (2 * np.pi * max_frequency) ** 2]
    try:
        lam, vec = scipy.linalg.eigh(Kf, Mf, **kw)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise NumericalError(f"harmonic eigen-solution failed for n = {n}: {exc}") from exc
    if count is not None and max_frequency is not None:
        keep = lam <= (2 * np.pi * max_frequency) ** 2
        lam, vec = lam[keep], vec[:, keep]
    lam = np.clip(lam, 0.0, None)
    shapes = np.zeros((lam.size, section.n_nodes * 3))
    shapes[:, free] = vec.T
    # a consistent sign: largest |component| positive
    idx = np.argmax(np.abs(shapes), axis=1)
    shapes *= np.sign(shapes[np.arange(lam.size), idx])[:, None]
    return HarmonicModes(int(n), np.sqrt(lam) / (2 * np.pi), shapes.reshape(lam.size, section.n_nodes, 3))


@dataclass(frozen=True, eq=False)
class SectionModes:
    """Distinct modes of a body of revolution, ascending; ``order`` (Fourier order) and
    ``rank`` (index within its order, from 0) per mode; ``shapes`` (k, N, 3) as HarmonicModes.
    A mode with order >= 1 stands for a cos/sin pair of the 3D body."""

    section: Section
    material: Material
    frequencies_hz: np.ndarray
    order: np.ndarray
    rank: np.ndarray
    shapes: np.ndarray

    @property
    def n_modes(self) -> int:
        return int(self.frequencies_hz.size)

    def multiplicity(self) -> np.ndarray:
        return np.where(self.order == 0, 1, 2)


@blas_threads()  # one small dense eigh per Fourier order (brakesqueal._threads)
def solve_fourier(
    section: Section,
    material: Material,
    n_modes: int | None = None,
    max_frequency: float | None = None,
    max_order: int = 60,
) -> SectionModes:
    """The first ``n_modes`` distinct modes (pairs counted once, as Tables 3.1-3.4) and/or all
    modes below ``max_frequency`` [Hz], collected over Fourier orders 0, 1, 2, ...

    Parameters
    ----------
    section : Section
        The r-z cross-section mesh [m].
    material : Material
        Elasticity and density.
    n_modes : int or None
        Number of distinct modes (>= 1).
    max_frequency : float or None
        Highest frequency kept [Hz] (> 0).
    max_order : int
        Highest Fourier order searched.

    Returns
    -------
    SectionModes
        The modes by ascending frequency with their Fourier order and rank.

    Raises
    ------
    ParameterError
        Neither ``n_modes`` nor ``max_frequency`` given, or one out of range.
    NumericalError
        Orders up to ``max_order`` do not cover the requested modes.
    """
    if n_modes is None and max_frequency is None:
        raise ParameterError("fourier.n_modes", None, "give n_modes and/or max_frequency")
    if n_modes is not None and (isinstance(n_modes, bool) or int(n_modes) != n_modes or n_modes < 1):
        raise ParameterError("fourier.n_modes", n_modes, "must be an integer >= 1")
    if max_frequency is not None and not max_frequency > 0:
        raise ParameterError("fourier.max_frequency", max_frequency, "must be > 0 Hz")
    found: list[HarmonicModes] = []
    rising = 0
    for n in range(max_order + 1):
        hm = solve_harmonic(section, material, n, max_frequency, n_modes)
        found.append(hm)
        pool = np.sort(np.concatenate([h.frequencies_hz for h in found]))
        limit = max_frequency if n_modes is None or pool.size < n_modes else pool[n_modes - 1]
        if max_frequency is not None:
            limit = min(limit, max_frequency)
        lowest = hm.frequencies_hz[0] if hm.frequencies_hz.size else np.inf
        rising = rising + 1 if lowest > limit else 0
        if rising >= 3 and n >= 2:
            break
    else:
        raise NumericalError(f"Fourier orders up to {max_order} do not cover the requested modes")
    f = np.concatenate([h.frequencies_hz for h in found])
    order = np.concatenate([np.full(h.frequencies_hz.size, h.order) for h in found])
    rank = np.concatenate([np.arange(h.frequencies_hz.size) for h in found])
    shapes = np.concatenate([h.shapes for h in found], axis=0)
    idx = np.lexsort((order, f))
    if max_frequency is not None:
        idx = idx[f[idx] <= max_frequency]
    if n_modes is not None:
        idx = idx[:n_modes]
    return SectionModes(section, material, f[idx], order[idx], rank[idx], shapes[idx])
