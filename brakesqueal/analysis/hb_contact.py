"""The pin-on-disc model of eq. (5.3) condensed to its contact coordinates for harmonic balance.

Linear part: the structural matrices of disc and pin at the drive speed (rotation terms
included) plus the bilateral normal contact springs and dampers (eq. 4.7 with the contact's
k_n, c_n), so that every mode the contact sees is damped and the receptance stays finite on the
imaginary axis. Nonlinear part, per node, by the contact's own force law
(:meth:`~brakesqueal.components.contact.ContactNodes.forces` and its tangents): the friction
force mu(V) P + T along the slip direction and, for a unilateral contact, the difference between
the unilateral and the bilateral normal force (zero while every node stays pressed on).

Contact coordinates: Wn = Un Rn, Vt = Uv Rv (orthonormal Un, Uv; :func:`~brakesqueal.assembly.
modal_form.factor_rows`), y = [Rn q, Rv q] (rank of Wn plus rank of Vt, 11 for the thesis pin),
so that delta = Un y_n, s = Uv y_v and the contact force on q is -B^T g with B = [Rn; Rv],
g = [Un^T (P - P_bilateral), Uv^T (mu P + T)].
"""

from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np
from scipy import linalg

from ..assembly.modal_form import factor_rows
from ..assembly.pin_on_disc import PinOnDisc
from ..components.contact import contact_matrices
from ..errors import ParameterError
from .harmonic_balance import DirectReceptance, Receptance, to_time

__all__ = ["CondensedContact"]


class CondensedContact:
    """Receptance, force law and full-state reconstruction of a constant-speed pin-on-disc model.

    ``friction_scale`` multiplies mu(V) (a homotopy parameter; 1 is the model); ``speed`` [rad/s]
    replaces the drive's (a continuation in speed: the structural matrices at that speed, the
    disc and pin not rebuilt); ``direct`` keeps the receptance as direct solves
    (:class:`.DirectReceptance`) instead of the pole-residue form, for a model built per
    parameter value."""

    def __init__(
        self, system: PinOnDisc, friction_scale: float = 1.0, speed: float | None = None, direct: bool = False
    ):
        if not system.drive.is_constant:
            raise ParameterError(
                "drive",
                type(system.drive).__name__,
                "must be a constant speed for a periodic solution (harmonic balance)",
            )
        if system.disc.masses:
            raise ParameterError(
                "disc.masses",
                len(system.disc.masses),
                "must be empty: mistuning masses make the equations time-periodic at the "
                "rotation rate; harmonic balance here needs a tuned disc",
            )
        self.system, self.friction_scale = system, float(friction_scale)
        self.force_law = system.force_law  # the nodes' force law (eqs. 4.7-4.8, 5.4)
        s = system
        self.speed = float(s.drive.speed(0.0) if speed is None else speed)
        M, C, K = s.structural_matrices(speed=self.speed)
        z = np.zeros_like(s.kn)
        Cc, Kc = contact_matrices(s.Wn, s.Vt, s.kn, s.cn, z, z, 0.0)
        self.M, self.C, self.K = M, C + Cc, K + Kc
        self.Un, Rn = factor_rows(s.Wn)
        self.Uv, Rv = factor_rows(s.Vt)
        self.B = np.vstack([Rn, Rv])
        self.rn, self.m = Rn.shape[0], Rn.shape[0] + Rv.shape[0]
        form = DirectReceptance if direct else Receptance
        self.receptance = form.from_second_order(self.M, self.C, self.K, self.B, s.f_load)
        self._weights = self._block_weights()
        self._speed_terms = None

    def at_speed(self, speed: float) -> "CondensedContact":
        """The same model at another constant disc speed [rad/s], receptance by direct solves:
        the structural matrices are quadratic in the speed (the disc's rotation terms,
        ``Disc.structural_matrices``: C linear, K quadratic), so they follow exactly from the
        three speeds 0, +1, -1 rad/s (computed once); disc, pin and contact rows are shared."""
        if self._speed_terms is None:
            M0, C0, K0 = self.system.structural_matrices(speed=0.0)
            _, Cp, Kp = self.system.structural_matrices(speed=1.0)
            _, Cm, Km = self.system.structural_matrices(speed=-1.0)
            dC, dK = (
                self.C - self.system.structural_matrices(speed=self.speed)[1],
                self.K - self.system.structural_matrices(speed=self.speed)[2],
            )
            self._speed_terms = (
                C0 + dC,
                0.5 * (Cp - Cm),
                0.5 * (Cp + Cm) - C0,
                K0 + dK,
                0.5 * (Kp - Km),
                0.5 * (Kp + Km) - K0,
            )
        c0, c1, c2, k0, k1, k2 = self._speed_terms
        out = copy.copy(self)
        out.speed = float(speed)
        out.C, out.K = c0 + speed * c1 + speed**2 * c2, k0 + speed * k1 + speed**2 * k2
        out.receptance = DirectReceptance.from_second_order(out.M, out.C, out.K, out.B, self.system.f_load)
        return out

    def with_friction(self, friction) -> "CondensedContact":
        """The same model with another friction law at the nodes (linear part shared)."""
        out = copy.copy(self)
        out.force_law = replace(self.force_law, contact=replace(self.force_law.contact, friction=friction))
        return out

    def scaled(self, friction_scale: float) -> "CondensedContact":
        """The same model with mu(V) scaled by ``friction_scale`` (the receptance is shared)."""
        out = copy.copy(self)
        out.friction_scale = float(friction_scale)
        return out

    # the nonlinear force in the time domain -----------------------------------------------
    def nodal(self, y: np.ndarray, yd: np.ndarray):
        """Per-node (delta, delta', s, s') for samples y, y' (N, m)."""
        rn = self.rn
        return y[:, :rn] @ self.Un.T, yd[:, :rn] @ self.Un.T, y[:, rn:] @ self.Uv.T, yd[:, rn:] @ self.Uv.T

    def _block_weights(self) -> np.ndarray:
        """W (3 nodes, m m): the per-node tangent rows [nn, vn, vv] placed in dg/dy flattened,
        W[h, a m + b] = U[h, a] U[h, b] of the block's bases (the tangents are X @ W)."""
        Un, Uv, rn, m = self.Un, self.Uv, self.rn, self.m
        nodes = Un.shape[0]
        W = np.zeros((3, nodes, m, m))
        W[0, :, :rn, :rn] = Un[:, :, None] * Un[:, None, :]
        W[1, :, rn:, :rn] = Uv[:, :, None] * Un[:, None, :]
        W[2, :, rn:, rn:] = Uv[:, :, None] * Uv[:, None, :]
        return W.reshape(3 * nodes, m * m)

    def forces(self, y: np.ndarray, yd: np.ndarray, tangents: bool = True, factored: bool = False):
        """(g, dg/dy, dg/dy') at samples y, y' (N, m): the nonlinear contact force (module notes);
        without ``tangents`` (g, None, None); with ``factored`` the tangents as (X (N, 3 nodes),
        W) with dg/dy = X W per sample (the form :func:`.harmonic_balance.residual_and_jacobian`
        transforms without expanding it)."""
        law = self.force_law
        d, dd, s, sd = self.nodal(y, yd)
        P, T, mu, vrel, v0 = law.forces(self.speed, d, dd, s, sd)
        mu = self.friction_scale * mu
        g = np.hstack([(P - law.kn * d - law.cn * dd) @ self.Un, (mu * P + T) @ self.Uv])
        if not tangents:
            return g, None, None
        kn_e, cn_e = (np.broadcast_to(v, d.shape) for v in law.normal_tangent(d, dd))
        on = law.in_contact(d, dd)
        fd = self.friction_scale * law.friction_damping(P, vrel, v0)
        N, m = y.shape[0], self.m
        Xy = np.hstack([kn_e - law.kn, mu * kn_e, on * law.kt])
        Xv = np.hstack([cn_e - law.cn, mu * cn_e, fd + on * law.ct])
        if factored:
            return g, (Xy, self._weights), (Xv, self._weights)
        return g, (Xy @ self._weights).reshape(N, m, m), (Xv @ self._weights).reshape(N, m, m)

    def law(self, y: np.ndarray, yd: np.ndarray, tangents: bool = True):
        """The force law of the harmonic balance: :meth:`forces` with factored tangents."""
        return self.forces(y, yd, tangents, factored=True)

    # the full model ------------------------------------------------------------------------
    def modal_response(self, Y: np.ndarray, omega: float, samples: int) -> np.ndarray:
        """Fourier coefficients Q_k (H + 1, n) of the modal coordinates for contact harmonics
        Y (H + 1, m): (-k^2 omega^2 M + i k omega C + K) Q_k = delta_k0 f - B^T g_k."""
        y, yd = to_time(Y, omega, samples)
        H = Y.shape[0] - 1
        gk = np.fft.rfft(self.forces(y, yd, False)[0], axis=0)[: H + 1] / samples
        F = -gk @ self.B
        F[0] += self.system.f_load
        Q = np.empty((H + 1, self.M.shape[0]), complex)
        for k in range(H + 1):
            s = 1j * k * omega
            Q[k] = linalg.solve(s * s * self.M + s * self.C + self.K, F[k])
        return Q

    def jacobian_rows(self, y: np.ndarray, yd: np.ndarray) -> np.ndarray:
        """State matrices A(t_n) (N, 2n, 2n) of the full first-order model linearised along the
        samples (the Jacobian of eq. 5.3 with the contact's tangent)."""
        _, gy, gv = self.forces(y, yd)
        n = self.M.shape[0]
        Mi = np.linalg.inv(self.M)
        MB = Mi @ self.B.T
        A = np.zeros((y.shape[0], 2 * n, 2 * n))
        A[:, :n, n:] = np.eye(n)
        A[:, n:, :n] = -Mi @ self.K - MB @ gy @ self.B
        A[:, n:, n:] = -Mi @ self.C - MB @ gv @ self.B
        return A
