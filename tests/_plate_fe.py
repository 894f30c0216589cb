"""Independent 1-D finite-element reference solver for the annular Kirchhoff plate.

Used only by the tests to cross-check :mod:`brakesqueal.modal.plate` (exact Bessel
solution). Nothing is imported from ``plate.py``: geometry/material enter as plain
floats and the formulation below is derived from the plate energy functional, so
that the boundary conditions at the free rim are *natural* (they follow from the
variational statement and are not coded by hand, unlike the Bessel solver).

Formulation
-----------
Displacement ``w(r, theta) = W(r) cos(n theta)`` on ``b <= r <= a``.

Strain energy of a Kirchhoff plate, Cartesian form (the standard textbook form,
e.g. Timoshenko & Woinowsky-Krieger, *Theory of Plates and Shells*, 2nd ed., 1959;
Leissa, *Vibration of Plates*, NASA SP-160, 1969, Ch. 1)::

    U = D/2 int [ (del^2 w)^2 - 2 (1 - nu) (w_xx w_yy - w_xy^2) ] dA

In polar coordinates ``del^2 w = w_rr + w_r / r + w_tt / r^2`` and the Hessian
determinant (the Gaussian-curvature, "twisting" term) is the invariant::

    w_xx w_yy - w_xy^2 = w_rr (w_r / r + w_tt / r^2) - [ d/dr (w_t / r) ]^2

which gives the polar form of the plate strain energy quoted in plate-vibration
texts (Leissa, NASA SP-160, Ch. 1, is the usual reference). The printed polar
equation could not be re-checked here, so the form is *not* taken on trust: the
test
``tests/test_plate.py::test_fe_stiffness_matches_cartesian_energy`` integrates the
Cartesian energy density (second derivatives by finite differences in x, y)
over the annulus and checks it against q^T K q of this module to ~1e-7, which
fixes the sign of the twisting term (a sign error changes U by O(1)).

Substituting ``w = W cos(n theta)`` (``w_t = -n W sin``, ``w_tt = -n^2 W cos``) and
integrating over theta (int cos^2 = int sin^2 = pi for n >= 1, int 1 = 2 pi for
n = 0) gives::

    U = c_n D/2 int_b^a [ (W'' + W'/r - n^2 W/r^2)^2
                          - 2 (1-nu) ( W'' (W'/r - n^2 W/r^2) - n^2 (W'/r - W/r^2)^2 ) ] r dr
      = c_n D/2 int_b^a [ k1^2 + 2 nu k1 k2 + k2^2 + 2 (1-nu) n^2 k3^2 ] r dr

with ``k1 = W''``, ``k2 = W'/r - n^2 W/r^2``, ``k3 = W'/r - W/r^2`` and
``c_0 = 2 pi``, ``c_n = pi`` (n >= 1). Kinetic energy (reference):
``T = c_n rho h / 2 int W^2 r dr`` (omega^2 factored out).

Discretisation: Hermite-cubic elements in r, nodal unknowns (W, W'), element
integrals by Gauss-Legendre quadrature; nodes graded geometrically towards the
clamped edge r = b where the curvature gradients are largest. Clamped edge:
W(b) = W'(b) = 0 (essential, the two dofs are removed). Free edge r = a: nothing
imposed (natural BCs M_r = 0, V_r = 0 emerge from the variational form).

For this conforming Rayleigh-Ritz discretisation the eigenvalues converge
monotonically from above. With Hermite cubics (polynomial degree p = 3, a
4th-order problem) the energy-norm error of the modes is O(h^(p-1)) = O(h^2) and
the eigenvalue (omega^2) error is its square, O(h^4); so the relative frequency
error is also O(h^4) and halving the element size cuts it ~16x.
"""

from __future__ import annotations

import numpy as np
from scipy import linalg

__all__ = ["fe_plate_modes", "FEResult", "assemble", "graded_mesh"]


class FEResult:
    """FE eigen-solution for one Fourier order n.

    Attributes: ``freq_hz`` (ascending), ``nodes`` [m], ``vectors`` (full dof
    vectors incl. the clamped dofs, columns = modes, mass-normalised with the c_n
    factor), and :meth:`radial` to evaluate W or W' at arbitrary radii.
    """

    def __init__(self, n, nodes, freq_hz, vectors):
        self.n = n
        self.nodes = nodes
        self.freq_hz = freq_hz
        self.vectors = vectors

    def radial(self, mode: int, r, derivative: int = 0) -> np.ndarray:
        r = np.atleast_1d(np.asarray(r, float))
        out = np.empty_like(r)
        q = self.vectors[:, mode]
        idx = np.clip(np.searchsorted(self.nodes, r, side="right") - 1, 0, len(self.nodes) - 2)
        for j, (ri, e) in enumerate(zip(r, idx)):
            r1, r2 = self.nodes[e], self.nodes[e + 1]
            L = r2 - r1
            xi = (ri - r1) / L
            N, dN, _ = _hermite(np.array([xi]), L)
            qe = q[2 * e : 2 * e + 4]
            out[j] = (N if derivative == 0 else dN)[0] @ qe
        return out


def _hermite(xi: np.ndarray, L: float):
    """Cubic Hermite shape functions on [0, 1] for dofs (W1, W1', W2, W2').

    Returns N, dN/dr, d2N/dr2 with shape (len(xi), 4).
    """
    N = np.stack(
        [1 - 3 * xi**2 + 2 * xi**3, L * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3, L * (-(xi**2) + xi**3)], axis=1
    )
    dN = (
        np.stack(
            [-6 * xi + 6 * xi**2, L * (1 - 4 * xi + 3 * xi**2), 6 * xi - 6 * xi**2, L * (-2 * xi + 3 * xi**2)], axis=1
        )
        / L
    )
    d2N = np.stack([-6 + 12 * xi, L * (-4 + 6 * xi), 6 - 12 * xi, L * (-2 + 6 * xi)], axis=1) / L**2
    return N, dN, d2N


def graded_mesh(a: float, b: float, n_el: int, ratio: float = 8.0) -> np.ndarray:
    """Nodes on [b, a], geometric grading: last element ``ratio`` x the first (at b)."""
    q = ratio ** (1.0 / max(n_el - 1, 1))
    lengths = q ** np.arange(n_el)
    lengths *= (a - b) / lengths.sum()
    nodes = b + np.concatenate([[0.0], np.cumsum(lengths)])
    nodes[-1] = a
    return nodes


def assemble(n: int, nodes: np.ndarray, D: float, rho_h: float, nu: float, n_gauss: int = 6):
    """Global stiffness and mass matrices (all dofs, c_n included)."""
    cn = 2.0 * np.pi if n == 0 else np.pi
    ndof = 2 * len(nodes)
    K = np.zeros((ndof, ndof))
    M = np.zeros((ndof, ndof))
    gx, gw = np.polynomial.legendre.leggauss(n_gauss)
    xi = 0.5 * (gx + 1.0)
    wq = 0.5 * gw
    n2 = float(n * n)
    for e in range(len(nodes) - 1):
        r1, r2 = nodes[e], nodes[e + 1]
        L = r2 - r1
        r = r1 + xi * L
        N, dN, d2N = _hermite(xi, L)
        B1 = d2N  # W''
        B2 = dN / r[:, None] - n2 * N / r[:, None] ** 2  # W'/r - n^2 W / r^2
        B3 = dN / r[:, None] - N / r[:, None] ** 2  # W'/r - W / r^2
        wr = (wq * L * r)[:, None]
        Ke = (
            B1.T @ (wr * B1)
            + nu * (B1.T @ (wr * B2) + B2.T @ (wr * B1))
            + B2.T @ (wr * B2)
            + 2.0 * (1.0 - nu) * n2 * B3.T @ (wr * B3)
        )
        Me = N.T @ (wr * N)
        s = slice(2 * e, 2 * e + 4)
        K[s, s] += cn * D * Ke
        M[s, s] += cn * rho_h * Me
    return K, M


def fe_plate_modes(
    n: int,
    *,
    a: float,
    b: float,
    h: float,
    E: float,
    rho: float,
    nu: float,
    n_el: int = 70,
    ratio: float = 8.0,
    n_modes: int | None = None,
) -> FEResult:
    """Natural frequencies [Hz] and mass-normalised radial shapes for Fourier order n.

    Clamped at r = b (W = W' = 0), free at r = a. Shapes are normalised so that
    ``rho h c_n int_b^a W^2 r dr = 1`` (discrete: q^T M q = 1) and signed so W(a) > 0.
    """
    D = E * h**3 / (12.0 * (1.0 - nu**2))
    rho_h = rho * h
    nodes = graded_mesh(a, b, n_el, ratio)
    K, M = assemble(n, nodes, D, rho_h, nu)
    free = np.arange(2, 2 * len(nodes))  # drop W(b), W'(b)
    Kf = K[np.ix_(free, free)]
    Mf = M[np.ix_(free, free)]
    Kf = 0.5 * (Kf + Kf.T)
    Mf = 0.5 * (Mf + Mf.T)
    # Full dense solve with the divide-and-conquer driver: the subset driver
    # ('gvx', used by eigh when subset_by_index is given) was found to lose ~1e-5
    # relative accuracy on these ill-conditioned (cond ~1e10) Hermite matrices.
    lam, vec = linalg.eigh(Kf, Mf, driver="gvd")
    if n_modes is not None:
        lam, vec = lam[:n_modes], vec[:, :n_modes]
    # eigh returns M-orthonormal vectors: vec^T Mf vec = I
    full = np.zeros((2 * len(nodes), vec.shape[1]))
    full[free] = vec
    sign = np.sign(full[-2])  # W(a)
    sign[sign == 0] = 1.0
    full *= sign
    freq = np.sqrt(np.maximum(lam, 0.0)) / (2.0 * np.pi)
    return FEResult(n, nodes, freq, full)
