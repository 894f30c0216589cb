"""The linear part of the harmonic balance (:mod:`.harmonic_balance`): the receptance
G(s) = B (s^2 M + s C + K)^-1 B^T from the nonlinear forces to the condensed coordinates and the
static response, in pole-residue form (one eigen-decomposition, :class:`Receptance`) or by direct
solves (:class:`DirectReceptance`), and the homotopy weight of the harmonics above a level.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

__all__ = ["Receptance", "DirectReceptance"]


class _Harmonics:
    """G_k of the harmonics and the homotopy weight, for receptances with ``at`` and ``derivative``.

    ``higher_harmonic_weight`` is lambda of the harmonic homotopy: G(i k omega) of the harmonics
    k > ``weighted_above`` scaled by it (1: the model; 0: those harmonics vanish, the lower ones
    solve the truncated balance)."""

    higher_harmonic_weight: float
    weighted_above: int

    def harmonics(self, omega: float, H: int, derivative: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        """(G_k, d G_k / d omega) at s = i k omega, k = 0..H, the harmonics above
        :attr:`weighted_above` scaled by :attr:`higher_harmonic_weight` (without ``derivative``
        the second is None)."""
        k = np.arange(H + 1)
        G = self.at(1j * k * omega)
        dG = 1j * k[:, None, None] * self.derivative(1j * k * omega) if derivative else None
        if self.higher_harmonic_weight != 1.0:
            G[self.weighted_above + 1 :] *= self.higher_harmonic_weight
            if derivative:
                dG[self.weighted_above + 1 :] *= self.higher_harmonic_weight
        return G, dG

    def weighted(self, weight: float, above: int = 1) -> "Receptance":
        """A copy with the harmonics above ``above`` weighted by ``weight``."""
        return replace(self, higher_harmonic_weight=float(weight), weighted_above=int(above))


@dataclass(frozen=True, eq=False)
class Receptance(_Harmonics):
    """G(s) = R diag(1 / (s - poles)) L (m x m) of a linear system, and the static response.

    Built by :meth:`from_second_order` from M q'' + C q' + K q = B^T u + f with outputs y = B q."""

    poles: np.ndarray  # (p,)
    right: np.ndarray  # (m, p)
    left: np.ndarray  # (p, m)
    static: np.ndarray  # y_st (m,)
    static_gain: np.ndarray  # G(0) (m, m), real
    higher_harmonic_weight: float = 1.0  # :class:`_Harmonics`
    weighted_above: int = 1

    @classmethod
    def from_second_order(cls, M, C, K, B, f) -> "Receptance":
        """Pole-residue form of y = B q for M q'' + C q' + K q = -B^T g + f (modal decomposition
        of the first-order state matrix; G(0) and y_st from K directly)."""
        M, C, K, B = (np.asarray(x, float) for x in (M, C, K, B))
        n = M.shape[0]
        Mi = np.linalg.inv(M)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ C]])
        lam, V = np.linalg.eig(A)
        Vi = np.linalg.inv(V)
        b = np.vstack([np.zeros((n, B.shape[0])), Mi @ B.T])
        c = np.hstack([B, np.zeros_like(B)])
        G0 = B @ np.linalg.solve(K, B.T)
        return cls(lam, c @ V, Vi @ b, B @ np.linalg.solve(K, f), G0)

    def at(self, s: np.ndarray) -> np.ndarray:
        """G(s) for s (k,): array (k, m, m); s = 0 gives the exact static gain."""
        s = np.atleast_1d(np.asarray(s, complex))
        G = (self.right[None] * (1.0 / (s[:, None] - self.poles[None, :]))[:, None, :]) @ self.left
        G[s == 0] = self.static_gain
        return G

    def derivative(self, s: np.ndarray) -> np.ndarray:
        """dG/ds at s (k,): (k, m, m)."""
        s = np.atleast_1d(np.asarray(s, complex))
        return -(self.right[None] * (1.0 / (s[:, None] - self.poles[None, :]) ** 2)[:, None, :]) @ self.left


@dataclass(frozen=True, eq=False)
class DirectReceptance(_Harmonics):
    """G(s) = B (s^2 M + s C + K)^-1 B^T by direct solves at each s (no eigen-decomposition):
    the cheaper form for a model rebuilt at every parameter value of a continuation (a few
    harmonics, n ~ 50), where :class:`Receptance`'s decomposition would dominate."""

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    B: np.ndarray
    static: np.ndarray
    static_gain: np.ndarray
    higher_harmonic_weight: float = 1.0
    weighted_above: int = 1

    @classmethod
    def from_second_order(cls, M, C, K, B, f) -> "DirectReceptance":
        """y = B q for M q'' + C q' + K q = -B^T g + f (as :meth:`Receptance.from_second_order`)."""
        M, C, K, B = (np.asarray(x, float) for x in (M, C, K, B))
        X = B @ np.linalg.solve(K, np.column_stack([f, B.T]))  # [y_st, G(0)] from one factorisation
        return cls(M, C, K, B, X[:, 0], X[:, 1:])

    def _solve(self, s: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        Z = s[:, None, None] ** 2 * self.M + s[:, None, None] * self.C + self.K
        return np.linalg.solve(Z, rhs)

    def at(self, s: np.ndarray) -> np.ndarray:
        """G(s) for s (k,): (k, m, m)."""
        s = np.atleast_1d(np.asarray(s, complex))
        return self.B @ self._solve(s, np.broadcast_to(self.B.T, (s.size,) + self.B.T.shape))

    def derivative(self, s: np.ndarray) -> np.ndarray:
        """dG/ds = -B Z^-1 (2 s M + C) Z^-1 B^T at s (k,): (k, m, m)."""
        return self._with_derivative(np.atleast_1d(np.asarray(s, complex)))[1]

    def _with_derivative(self, s: np.ndarray):
        """(G, dG/ds) at s (k,) from one inverse of Z(s) per s."""
        Zi = np.linalg.inv(s[:, None, None] ** 2 * self.M + s[:, None, None] * self.C + self.K)
        left, right = self.B @ Zi, Zi @ self.B.T
        return self.B @ right, -(left @ ((2 * s[:, None, None] * self.M + self.C) @ right))

    def harmonics(self, omega: float, H: int, derivative: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        """:meth:`_Harmonics.harmonics` with G and dG/ds from one inverse per harmonic."""
        if not derivative:
            return super().harmonics(omega, H, False)
        k = np.arange(H + 1)
        G, dG = self._with_derivative(1j * k * omega)
        dG = 1j * k[:, None, None] * dG
        if self.higher_harmonic_weight != 1.0:
            G[self.weighted_above + 1 :] *= self.higher_harmonic_weight
            dG[self.weighted_above + 1 :] *= self.higher_harmonic_weight
        return G, dG
