"""A second implementation of the disc brake's linear model, in physical node terms (tests only).

Written from the thesis' equations, not from :mod:`brakesqueal.assembly.disc_brake`:

* disc: modal, stationary frame (eqs. 2.4-2.8): cos / sin pairs w = W(r) cos n theta, W(r) sin n theta
  with W a polynomial given as an array, M = I, C = E + D (E[c, s] = 2 n Omega, eq. 2.6),
  K = F + J + Omega D G (J = -n^2 Omega^2, eq. 2.8; modal damping D in the rotating disc);
  the surface theta-displacement of the Kirchhoff plate at z is u_theta = -(z / r) dw/dtheta,
  z = +h/2 on the outboard face and -h/2 on the inboard one, dw/dtheta taken analytically;
* pads: lumped masses on a polar (N_r x N_theta) grid, a friction-face node and a backplate node
  per grid point, 3 Cartesian DOFs each, springs along fixed directions (friction material
  columns, backplate truss and shear, abutments along e_theta / e_r, normal supports at the
  actuation nodes), modal damping mapped to physical C = M Phi diag(2 zeta omega) Phi^T M;
* caliper (optional): z-only lumped masses behind every actuation node, a bridge spring between
  each inboard and each outboard one, guide springs to ground; link springs along z;
* contact (eqs. 4.7-4.13 on each face): at face node h of a pad on face f,
  compression delta = f (w_d - u_z), slip s = u_theta,disc(z = f h/2) - e_theta . u,
  P = k_n delta + c_n delta', T = k_t s + c_t s'; on the pad P f e_z + (mu P + T) e_theta,
  on the disc -f P phi_n - (mu P + T) phi_theta (virtual work); the tangents K_c, C_c are read off
  column by column from the generalised force (it is linear at constant mu);
* statics: the clamp F pushes each pad toward the disc at its actuation nodes (shares w), the
  caliper takes the reaction; the supports and links carry no static load; friction mu_s at the
  drive speed; nodes in tension leave the contact until the set repeats.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import linalg

__all__ = ["RefDisc", "RefPad", "RefCaliper", "RefBrake", "trapezoid_weights", "lattice_pad"]


def _ez():
    return np.array([0.0, 0.0, 1.0])


def _etheta(th):
    return np.array([-np.sin(th), np.cos(th), 0.0])


def _er(th):
    return np.array([np.cos(th), np.sin(th), 0.0])


@dataclass
class RefDisc:
    """Modal disc: per mode n, kind (+1 cos, -1 sin, 0), omega, zeta, W(r) = sum_k coef[k] r^k."""

    n: np.ndarray
    kind: np.ndarray
    omega: np.ndarray
    zeta: np.ndarray
    coef: np.ndarray  # (modes, order)
    thickness: float
    inner: float
    outer: float

    @property
    def size(self):
        return len(self.n)

    def W(self, r):
        return np.array([np.polyval(c[::-1], r) for c in self.coef])

    def _ang(self, th):
        n, k = self.n, self.kind
        f = np.where(k == 1, np.cos(n * th), np.where(k == -1, np.sin(n * th), 1.0))
        df = np.where(k == 1, -n * np.sin(n * th), np.where(k == -1, n * np.cos(n * th), 0.0))
        return f, df

    def w(self, r, th):
        """phi_n (modes,): out-of-plane displacement (+z) per unit q at (r, theta)."""
        return self.W(r) * self._ang(th)[0]

    def u_theta(self, r, th, face):
        """phi_theta (modes,): surface theta-displacement at z = face h/2, -(z/r) dw/dtheta."""
        z = face * 0.5 * self.thickness
        return -(z / r) * self.W(r) * self._ang(th)[1]

    def _dd(self, r, th):
        """d2w/dtheta2 (modes,) at (r, theta)."""
        return -(self.n**2.0) * self.w(r, th)

    def matrices(self, speed, masses=()):
        """(M, C, K) of eqs. (2.5)-(2.8) with modal damping in the disc frame, plus point masses
        (m, r, theta at t = 0) riding on the disc: their inertia m d^2 w/dt^2 along the path
        theta + Omega t, w_tt + 2 Omega w_theta,t + Omega^2 w_theta,theta (eqs. C.5-C.7)."""
        M, C, K = self._tuned(speed)
        for m, r, th in masses:
            phi = self.w(r, th)
            dphi = self.W(r) * self._ang(th)[1]
            M = M + m * np.outer(phi, phi)
            C = C + m * np.outer(phi, 2 * speed * dphi)
            K = K + m * np.outer(phi, speed**2 * self._dd(r, th))
        return M, C, K

    def _tuned(self, speed):
        N = self.size
        G = np.zeros((N, N))
        for i in range(N):
            for j in range(N):
                partners = self.n[i] == self.n[j] and self.omega[i] == self.omega[j]
                if self.kind[i] == 1 and self.kind[j] == -1 and partners:
                    G[i, j], G[j, i] = self.n[i], -self.n[i]
        D = np.diag(2 * self.zeta * self.omega)
        return np.eye(N), 2 * speed * G + D, np.diag(self.omega**2) - speed**2 * np.diag(self.n**2.0) + speed * D @ G


@dataclass
class RefPad:
    """Lumped pad: node positions (k, 3), masses (k,), springs [(i, j or -1, direction, k)], the
    face nodes (indices, grid r-major), actuation nodes and shares, modal damping ratio."""

    face: int
    pos: np.ndarray
    mass: np.ndarray
    springs: list
    supports: list  # springs to ground that carry no static load
    face_nodes: np.ndarray
    areas: np.ndarray
    load_nodes: np.ndarray
    load_weights: np.ndarray
    zeta: float
    grid: tuple
    abutments: list = field(default_factory=list)  # (node, tangential k, radial k)

    @property
    def dofs(self):
        return 3 * len(self.mass)

    def _stiff(self, springs):
        K = np.zeros((self.dofs, self.dofs))
        for i, j, e, k in springs:
            B = np.zeros(self.dofs)
            B[3 * i : 3 * i + 3] = e
            if j >= 0:
                B[3 * j : 3 * j + 3] -= e
            K += k * np.outer(B, B)
        return K

    def abutment_springs(self):
        out = []
        for node, kt, kr in self.abutments:
            th = np.arctan2(self.pos[node, 1], self.pos[node, 0])
            out += [(node, -1, _etheta(th), kt), (node, -1, _er(th), kr)]
        return out

    def matrices(self):
        """(M, K without supports, S supports) physical."""
        M = np.diag(np.repeat(self.mass, 3))
        return M, self._stiff(self.springs + self.abutment_springs()), self._stiff(self.supports)

    def modes(self, with_supports=True, with_abutments=True):
        """(omega, Phi) mass-normalised, of the physical pad (eigh, ascending)."""
        M = np.diag(np.repeat(self.mass, 3))
        springs = self.springs + (self.abutment_springs() if with_abutments else [])
        K = self._stiff(springs) + (self._stiff(self.supports) if with_supports else 0.0)
        lam, Phi = linalg.eigh(K, M)
        return np.sqrt(np.clip(lam, 0.0, None)), Phi

    def damping(self):
        """Physical C of modal damping zeta on the held pad's modes."""
        M = np.diag(np.repeat(self.mass, 3))
        om, Phi = self.modes()
        return M @ Phi @ np.diag(2 * self.zeta * om) @ Phi.T @ M

    def load(self):
        """Physical force of 1 N clamp: shares w along -face e_z (toward the disc)."""
        f = np.zeros(self.dofs)
        for n, w in zip(self.load_nodes, self.load_weights):
            f[3 * n + 2] -= self.face * w
        return f


def trapezoid_weights(e):
    """Trapezoidal weights of the points e (one point: 1)."""
    if len(e) == 1:
        return np.ones(1)
    d = np.diff(e)
    w = np.zeros(len(e))
    w[:-1] += 0.5 * d
    w[1:] += 0.5 * d
    return w


def lattice_pad(
    face,
    radii,
    angles,
    z_face,
    thickness,
    load,
    weights,
    *,
    k_hat=5e11,
    shear=0.3,
    k_bp=2e9,
    k_bpz=2e8,
    k_sup=2e8,
    k_ab=2e7,
    k_rad=2e7,
    m_face=0.01,
    m_back=0.03,
    zeta=0.02,
    supports=True,
):
    """A lumped pad on the polar grid radii x angles (r-major): face nodes at z_face, back nodes a
    ``thickness`` further from the disc; a column of springs k_hat A_h (axial) and shear k_hat A_h
    (in-plane) per grid point (A_h the trapezoidal share r w_r w_theta); backplate truss k_bp
    between neighbours and both diagonals (symmetric in theta), z-shear k_bpz between neighbours; abutments at the end
    columns; normal supports k_sup w at the actuation back nodes ``load`` (grid indices)."""
    nr, nt = len(radii), len(angles)
    R, TH = np.meshgrid(radii, angles, indexing="ij")
    r, th = R.ravel(), TH.ravel()
    k = r.size
    areas = (trapezoid_weights(radii)[:, None] * trapezoid_weights(angles)[None, :]).ravel() * r
    xy = np.stack([r * np.cos(th), r * np.sin(th)], 1)
    pos = np.vstack([np.c_[xy, np.full(k, z_face)], np.c_[xy, np.full(k, z_face + face * thickness)]])
    springs = []
    for h in range(k):
        springs += [
            (h, k + h, _ez(), k_hat * areas[h]),
            (h, k + h, np.array([1.0, 0, 0]), shear * k_hat * areas[h]),
            (h, k + h, np.array([0, 1.0, 0]), shear * k_hat * areas[h]),
        ]
    idx = np.arange(k).reshape(nr, nt)
    pairs = [(idx[i, j], idx[i, j + 1]) for i in range(nr) for j in range(nt - 1)]
    pairs += [(idx[i, j], idx[i + 1, j]) for i in range(nr - 1) for j in range(nt)]
    diag = [(idx[i, j + a], idx[i + 1, j + 1 - a]) for i in range(nr - 1) for j in range(nt - 1) for a in (0, 1)]
    for a, b in pairs + diag:
        d = pos[k + a] - pos[k + b]
        springs.append((k + a, k + b, d / np.linalg.norm(d), k_bp))
    for a, b in pairs:
        springs.append((k + a, k + b, _ez(), k_bpz))
    ends = [k + idx[i, j] for i in range(nr) for j in (0, nt - 1)]
    abut = [(e, k_ab / len(ends), k_rad / len(ends)) for e in ends]
    load_nodes = k + np.asarray(load)
    sup = [(n, -1, _ez(), k_sup * w) for n, w in zip(load_nodes, weights)] if supports else []
    return RefPad(
        face,
        pos,
        np.r_[np.full(k, m_face), np.full(k, m_back)],
        springs,
        sup,
        np.arange(k),
        areas,
        load_nodes,
        np.asarray(weights, float),
        zeta,
        (nr, nt),
        abut,
    )


@dataclass
class RefCaliper:
    """z-only caliper: one mass per (pad, actuation node), bridge springs between inboard and
    outboard nodes, guide springs to ground on the inboard nodes, link springs k_link w to the pads."""

    nodes: list  # (pad index, actuation node of that pad, weight)
    mass: float
    k_bridge: float
    k_guide: float
    k_link: float
    zeta: float
    faces: tuple  # face of each pad

    def matrices(self):
        k = len(self.nodes)
        K = np.zeros((k, k))
        for a, (pa, _, _) in enumerate(self.nodes):
            if self.faces[pa] == -1:
                K[a, a] += self.k_guide
            for b, (pb, _, _) in enumerate(self.nodes):
                if self.faces[pa] == -1 and self.faces[pb] == 1:
                    B = np.zeros(k)
                    B[a], B[b] = 1.0, -1.0
                    K += self.k_bridge * np.outer(B, B)
        M = self.mass * np.eye(k)
        lam, Phi = linalg.eigh(K, M)
        om = np.sqrt(np.clip(lam, 0, None))
        return M, K, M @ Phi @ np.diag(2 * self.zeta * om) @ Phi.T @ M, om, Phi


class RefBrake:
    """Physical assembly x = [q_d, x_pad1, x_pad2, ..., (x_caliper)] (module docstring)."""

    def __init__(
        self,
        disc: RefDisc,
        pads,
        *,
        kn_hat,
        cn_hat=0.0,
        kt_hat=0.0,
        ct_hat=0.0,
        slope=0.0,
        load=2000.0,
        mu_static=0.0,
        static_speed=0.0,
        caliper: RefCaliper | None = None,
        masses=(),
    ):
        self.disc, self.pads, self.caliper, self.masses = disc, list(pads), caliper, tuple(masses)
        self.coef = (kn_hat, cn_hat, kt_hat, ct_hat)
        sizes = [disc.size] + [p.dofs for p in self.pads] + ([len(caliper.nodes)] if caliper else [])
        self.off = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        self.n = int(self.off[-1])
        # contact node data: (pad, radius, angle, area, delta row, slip row)
        self.nodes = []
        for p_i, p in enumerate(self.pads):
            for h, a in zip(p.face_nodes, p.areas):
                x, y, _ = p.pos[h]
                r, th = np.hypot(x, y), np.arctan2(y, x)
                self.nodes.append((p_i, h, r, th, a))
        self.areas = np.array([nd[4] for nd in self.nodes])
        self.radii = np.array([nd[2] for nd in self.nodes])
        self._solve_static(load, mu_static, static_speed, slope)

    # kinematics ------------------------------------------------------------------------
    def _node(self, x, k):
        """(delta, slip) at contact node k for physical x (n,) or columns x (n, m)."""
        p_i, h, r, th, _ = self.nodes[k]
        p = self.pads[p_i]
        qd = x[: self.disc.size]
        u = x[self.off[p_i + 1] + 3 * h : self.off[p_i + 1] + 3 * h + 3]
        delta = p.face * (self.disc.w(r, th) @ qd - u[2])
        slip = self.disc.u_theta(r, th, p.face) @ qd - _etheta(th) @ u
        return delta, slip

    def contact_force(self, x, xd, mu, kn, cn, kt, ct, fd=None):
        """Generalised contact force on x (bilateral, constant mu), by virtual work; x, xd (n,) or (n, m);
        ``fd`` per node: the friction law's slope P0 dmu/dV / V0, friction mu P + fd s'."""
        fd = np.zeros(len(self.nodes)) if fd is None else fd
        Q = np.zeros(np.shape(x))
        nd = self.disc.size
        for k, (p_i, h, r, th, _) in enumerate(self.nodes):
            p = self.pads[p_i]
            d, s = self._node(x, k)
            dd, sd = self._node(xd, k)
            P = kn[k] * d + cn[k] * dd
            T = kt[k] * s + ct[k] * sd + fd[k] * sd
            i0 = self.off[p_i + 1] + 3 * h
            Q[i0 : i0 + 3] += np.multiply.outer(p.face * _ez(), P) + np.multiply.outer(_etheta(th), mu * P + T)
            Q[:nd] += -p.face * np.multiply.outer(self.disc.w(r, th), P) - np.multiply.outer(
                self.disc.u_theta(r, th, p.face), mu * P + T
            )
        return Q

    def contact_tangents(self, mu, kn, cn, kt, ct, fd=None):
        """(C_c, K_c) = -dQ/dx', -dQ/dx, column by column (unit states)."""
        E, Z = np.eye(self.n), np.zeros((self.n, self.n))
        return -self.contact_force(Z, E, mu, kn, cn, kt, ct, fd), -self.contact_force(E, Z, mu, kn, cn, kt, ct, fd)

    # structure ---------------------------------------------------------------------------
    def structural(self, speed):
        """(M, C, K (supports and links included), S (supports + links), f (clamp of 1 N))."""
        Md, Cd, Kd = self.disc.matrices(speed, self.masses)
        Ms, Cs, Ks, Ss, fs = [Md], [Cd], [Kd], [np.zeros_like(Kd)], [np.zeros(self.disc.size)]
        for p in self.pads:
            M, K, S = p.matrices()
            Ms.append(M), Cs.append(p.damping()), Ks.append(K + S), Ss.append(S), fs.append(p.load())
        if self.caliper is not None:
            M, K, C, _, _ = self.caliper.matrices()
            Ms.append(M), Cs.append(C), Ks.append(K), Ss.append(np.zeros_like(K)), fs.append(np.zeros(len(M)))
        M, C, K, S = (linalg.block_diag(*b) for b in (Ms, Cs, Ks, Ss))
        f = np.concatenate(fs)
        if self.caliper is not None:
            L = np.zeros((self.n, self.n))
            c0 = self.off[-2]
            for a, (p_i, node, w) in enumerate(self.caliper.nodes):
                p = self.pads[p_i]
                B = np.zeros(self.n)
                B[self.off[p_i + 1] + 3 * node + 2] = 1.0
                B[c0 + a] = -1.0
                L += self.caliper.k_link * w * np.outer(B, B)
                f[c0 + a] += p.face * w  # reaction: away from the pad's disc face
            K, S = K + L, S + L
        return M, C, K, S, f

    def _solve_static(self, F, mu_s, speed, slope):
        _, _, K, S, f = self.structural(speed)
        kn_hat, _, kt_hat, _ = self.coef
        kn, kt = kn_hat * self.areas, kt_hat * self.areas
        active = np.ones(len(self.nodes), bool)
        seen = set()
        for _ in range(100):
            x0, delta, A = self._static_state(K - S, F * f, mu_s, kn * active, kt * active)
            new = delta > 0
            if np.array_equal(new, active) or new.tobytes() in seen:
                active = new
                break
            seen.add(new.tobytes())
            active = new
        x0, delta, A = self._static_state(K - S, F * f, mu_s, kn * active, kt * active)
        self.active, self.x0, self.delta0 = active, x0, delta
        self.P0 = kn * delta * active
        self.p0 = self.P0 / self.areas
        self.static_matrix, self.static_force = A, F * f
        kn_hat, cn_hat, kt_hat, ct_hat = self.coef
        a = self.active * self.areas
        self.kn, self.cn = (kn_hat + slope * self.p0) * a, cn_hat * a
        self.kt, self.ct = kt_hat * a, ct_hat * a

    def _static_state(self, K, f, mu_s, kn, kt):
        z = np.zeros_like(kn)
        _, Kc = self.contact_tangents(mu_s, kn, z, kt, z)
        A = K + Kc
        x0 = np.linalg.lstsq(A, f, rcond=1e-13)[0]
        return x0, np.array([self._node(x0, k)[0] for k in range(len(self.nodes))]), A

    # linear model --------------------------------------------------------------------------
    def linear_matrices(self, mu, speed=0.0, dmu=None, v_min=1e-4):
        """(M, C + C_c, K + K_c) of eq. (4.18) with the pads and the disc's rotation terms; with
        ``dmu`` = dmu/dV at V = 1 the friction slope P0 dmu/dV / V0, V0 = max(|Omega| r, v_min)."""
        M, C, K, _, _ = self.structural(speed)
        fd = None if dmu is None else self.P0 * dmu / np.maximum(abs(speed) * self.radii, v_min)
        Cc, Kc = self.contact_tangents(mu, self.kn, self.cn, self.kt, self.ct, fd)
        return M, C + Cc, K + Kc

    def eigenvalues(self, mu, speed=0.0):
        M, C, K = self.linear_matrices(mu, speed)
        n = self.n
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -np.linalg.solve(M, K)
        A[n:, n:] = -np.linalg.solve(M, C)
        return np.sort_complex(np.linalg.eigvals(A))

    def abutment_reactions(self, x):
        """Per pad, (force (3,), moment about the disc axis) of its abutment springs at state x."""
        out = []
        for p_i, p in enumerate(self.pads):
            force, moment = np.zeros(3), 0.0
            for i, _, e, k in p.abutment_springs():
                u = x[self.off[p_i + 1] + 3 * i : self.off[p_i + 1] + 3 * i + 3]
                Fv = -k * (e @ u) * e
                force += Fv
                moment += p.pos[i, 0] * Fv[1] - p.pos[i, 1] * Fv[0]
            out.append((force, moment))
        return out
