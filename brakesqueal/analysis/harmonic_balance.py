"""Autonomous harmonic balance with alternating frequency-time (AFT) evaluation of the forces.

The system is condensed to m coordinates y (e.g. the contact-node motions):

    y(t) = y_st - G(d/dt) g(y, y'),

with G(s) the receptance of the linear part from the nonlinear forces to y (pole-residue form,
:class:`Receptance`) and y_st the static response to the constant external load. A periodic
solution y(t) = sum_k Y_k exp(i k omega t), k = -H..H, Y_-k = conj(Y_k), satisfies per harmonic

    R_k = Y_k + G(i k omega) g_k - delta_k0 y_st = 0,          k = 0..H,

g_k the Fourier coefficients of g evaluated at N samples of one period (AFT: synthesis by inverse
FFT, the force law in the time domain, analysis by FFT). The frequency omega is an unknown; the
phase condition Im Y_1[c] = 0 (coordinate c) makes the system square. The Jacobian is exact for
the sampled (aliased) operator: with A_l, B_l the N-point Fourier coefficients of dg/dy and
dg/dy', dg_k / dY_j = A_(k-j) + i j omega B_(k-j) (indices mod N).

Real unknown layout per coordinate block: [Y_0 (m), Re Y_1..H (H m), Im Y_1..H (H m)].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import NumericalError, ParameterError, check_count
from .hb_receptance import DirectReceptance, Receptance

__all__ = [
    "Receptance",
    "DirectReceptance",
    "HBLayout",
    "residual_and_jacobian",
    "newton",
    "to_time",
    "samples_for",
    "floquet",
    "MIN_SAMPLES_PER_HARMONIC",
]

#: time samples per period at least this many times the number of harmonics (AFT aliasing of the
#: force's harmonics above H onto those kept; 4 is the smallest power of two above the 3H that a
#: quadratic nonlinearity needs free of aliasing)
MIN_SAMPLES_PER_HARMONIC = 4

ForceLaw = Callable[[np.ndarray, np.ndarray], tuple]


@dataclass(frozen=True)
class HBLayout:
    """Sizes of the problem: m coordinates, H harmonics, N samples a period, phase coordinate c."""

    m: int
    harmonics: int
    samples: int
    phase_coordinate: int = 0

    def __post_init__(self):
        check_count("harmonics", self.harmonics, 1, 4096)
        if self.samples < MIN_SAMPLES_PER_HARMONIC * self.harmonics:
            raise ParameterError(
                "samples",
                self.samples,
                f"must be >= {MIN_SAMPLES_PER_HARMONIC} x harmonics = {MIN_SAMPLES_PER_HARMONIC * self.harmonics}",
            )
        check_count("phase_coordinate", self.phase_coordinate, 0, self.m - 1)

    @property
    def size(self) -> int:
        """Real Fourier unknowns (2H + 1) m."""
        return (2 * self.harmonics + 1) * self.m

    @property
    def phase_index(self) -> int:
        """Index of Im Y_1[c] in the real vector (fixed to 0, replaced by omega)."""
        return (self.harmonics + 1) * self.m + self.phase_coordinate

    def to_complex(self, x: np.ndarray) -> np.ndarray:
        """Real vector -> Y (H + 1, m) complex."""
        m, H = self.m, self.harmonics
        Y = np.zeros((H + 1, m), complex)
        Y[0] = x[:m]
        Y[1:] = x[m : m + H * m].reshape(H, m) + 1j * x[m + H * m :].reshape(H, m)
        return Y

    def to_real(self, Y: np.ndarray) -> np.ndarray:
        """Y (H + 1, m) -> real vector (Im Y_0 dropped)."""
        return np.concatenate([Y[0].real, Y[1:].real.ravel(), Y[1:].imag.ravel()])

    def resized(self, harmonics: int, samples: int) -> "HBLayout":
        return HBLayout(self.m, harmonics, samples, self.phase_coordinate)

    def convert(self, x: np.ndarray, other: "HBLayout") -> np.ndarray:
        """Vector x of this layout in ``other`` (harmonics cut or padded with zeros)."""
        Y = self.to_complex(x)
        Z = np.zeros((other.harmonics + 1, self.m), complex)
        h = min(self.harmonics, other.harmonics)
        Z[: h + 1] = Y[: h + 1]
        return other.to_real(Z)


def to_time(Y: np.ndarray, omega: float, samples: int) -> tuple[np.ndarray, np.ndarray]:
    """(y, y') at the N = ``samples`` instants t_n = n T / N of one period (inverse FFT).

    Parameters
    ----------
    Y : ndarray
        Fourier coefficients Y_0..Y_H (H + 1, m), y(t) = sum_k Y_k exp(i k omega t), k = -H..H.
    omega : float
        Angular frequency [rad/s].
    samples : int
        Samples N of the period.

    Returns
    -------
    tuple of ndarray
        (y, y'), each (N, m).
    """
    H = Y.shape[0] - 1
    k = np.arange(H + 1)[:, None]
    both = np.fft.irfft(np.concatenate([Y, 1j * k * omega * Y], axis=1), samples, axis=0) * samples
    y, yd = both[:, : Y.shape[1]], both[:, Y.shape[1] :]
    return y, yd


def samples_for(harmonics: int, per_harmonic: int = 8) -> int:
    """Samples a period: the power of two >= ``per_harmonic`` x harmonics (at least 8).

    Parameters
    ----------
    harmonics : int
        Harmonics H.
    per_harmonic : int
        Samples wanted per harmonic.

    Returns
    -------
    int
        Samples N of the period.
    """
    return int(2 ** np.ceil(np.log2(max(per_harmonic * harmonics, 8))))


def _forces(law: ForceLaw, Y, omega, N, tangents: bool = True):
    y, yd = to_time(Y, omega, N)
    out = law(y, yd, tangents)
    g = out[0]
    if not np.all(np.isfinite(g)):
        raise NumericalError("harmonic balance: the nonlinear force is not finite at the current iterate")
    return y, yd, out


def _fourier_tangents(gy, H: int, m: int) -> np.ndarray:
    """N-point Fourier coefficients A_l (l = -2H..2H, index l + 2H; (4H + 1, m, m)) of a real
    tangent: an array (N, m, m), or a factored one (X (N, r), W (r, m m)) with dg/dy = X W per
    sample, whose coefficients are those of X times W (r FFTs instead of m^2). rfft for l >= 0,
    the conjugates for l < 0 (N >= 4H: no index wraps beyond N / 2)."""
    if isinstance(gy, tuple):
        X, W = gy
        A = (np.fft.rfft(X, axis=0)[: 2 * H + 1] / X.shape[0]) @ W
        A = A.reshape(2 * H + 1, m, m)
    else:
        A = np.fft.rfft(gy, axis=0)[: 2 * H + 1] / gy.shape[0]
    return np.concatenate([A[:0:-1].conj(), A])


def residual_and_jacobian(
    x: np.ndarray, omega: float, lay: HBLayout, rec: Receptance, law: ForceLaw, jacobian: bool = True
):
    """Residual R_k = Y_k + G(i k omega) g_k - delta_k0 y_st of the module notes, AFT, and its
    exact derivatives for the sampled operator.

    Parameters
    ----------
    x : ndarray
        Real Fourier vector in the layout ``lay``.
    omega : float
        Angular frequency [rad/s].
    lay : HBLayout
        Coordinates, harmonics, samples.
    rec : Receptance or DirectReceptance
        The linear part G(s) and the static response y_st.
    law : callable
        ``law(y, yd, tangents)`` -> (g, dg/dy, dg/dy') with shapes (N, m), (N, m, m), (N, m, m);
        the tangents may be factored as (X, W) (:func:`_fourier_tangents`) and are None
        without ``tangents``.
    jacobian : bool
        Also return the derivatives.

    Returns
    -------
    ndarray or tuple of ndarray
        R (real, layout size); with ``jacobian`` (R, dR/dx (size, size), dR/domega (size,)).
    """
    m, H, N = lay.m, lay.harmonics, lay.samples
    Y = lay.to_complex(x)
    _, yd, (g, gy, gv) = _forces(law, Y, omega, N, jacobian)
    gk = np.fft.rfft(g, axis=0)[: H + 1] / N
    k = np.arange(H + 1)
    Gk, dGk = rec.harmonics(omega, H, jacobian)
    R = Y + (Gk @ gk[:, :, None])[:, :, 0]
    R[0] -= rec.static
    if not jacobian:
        return lay.to_real(R)
    A, Bv = _fourier_tangents(gy, H, m), _fourier_tangents(gv, H, m)
    j = np.arange(1, H + 1)
    km, kp = k[:, None] - j[None, :] + 2 * H, k[:, None] + j[None, :] + 2 * H
    jw = 1j * j[None, :, None, None] * omega
    P = A[km] + jw * Bv[km]  # (H+1, H, m, m)
    Q = A[kp] - jw * Bv[kp]
    GP, GQ = Gk[:, None] @ P, Gk[:, None] @ Q  # G_k dg_k / dY_j: (H+1, H, m, m)
    J = np.empty((H + 1, m, 2 * H + 1, m), complex)  # d R_k[a] / d (block b, coordinate)
    J[:, :, 0, :] = Gk @ A[k + 2 * H]
    J[:, :, 1 : H + 1, :] = (GP + GQ).transpose(0, 2, 1, 3)
    J[:, :, H + 1 :, :] = (1j * (GP - GQ)).transpose(0, 2, 1, 3)
    Jr = np.concatenate([J[0].real.reshape(m, -1), J[1:].real.reshape(H * m, -1), J[1:].imag.reshape(H * m, -1)])
    Jr[np.diag_indices(lay.size)] += 1.0
    # d g_k / d omega = FFT_k(dg/dy' y' / omega) = sum_j B_(k-j) i j Y_j (j = -H..H; exact for
    # the sampled product, y' having no harmonic above H)
    jj = np.arange(-H, H + 1)
    Yf = np.concatenate([Y[:0:-1].conj(), Y]) * (1j * jj)[:, None]
    dgw = (Bv[k[:, None] - jj[None, :] + 2 * H] @ Yf[None, :, :, None])[..., 0].sum(axis=1)
    dRw = (dGk @ gk[:, :, None])[:, :, 0] + (Gk @ dgw[:, :, None])[:, :, 0]
    return lay.to_real(R), Jr, lay.to_real(dRw)


def newton(
    x: np.ndarray,
    omega: float,
    lay: HBLayout,
    rec: Receptance,
    law: ForceLaw,
    scale: float,
    tol: float = 1e-9,
    max_iter: int = 40,
):
    """Solve R(x, omega) = 0 with Im Y_1[c] = 0 by damped Newton (backtracking).

    Parameters
    ----------
    x : ndarray
        Start: real Fourier vector in ``lay`` (its entry Im Y_1[c] is set to 0).
    omega : float
        Start angular frequency [rad/s].
    lay : HBLayout
        Coordinates, harmonics, samples, phase coordinate c.
    rec : Receptance or DirectReceptance
        The linear part.
    law : callable
        The nonlinear force law (:func:`residual_and_jacobian`).
    scale : float
        Length scale of y: residual and unknowns are measured in it.
    tol : float
        Residual norm / ``scale`` accepted.
    max_iter : int
        Newton iterations at most.

    Returns
    -------
    tuple
        (x, omega, residual norm / scale, iterations).

    Raises
    ------
    NumericalError
        Without convergence in ``max_iter`` iterations, or where the force is not finite.
    """
    x = x.copy()
    x[lay.phase_index] = 0.0
    free = np.ones(lay.size, bool)
    free[lay.phase_index] = False
    R, J, Rw = residual_and_jacobian(x, omega, lay, rec, law)
    res = np.linalg.norm(R) / scale
    for it in range(1, max_iter + 1):
        if res < tol:
            return x, omega, res, it - 1
        Jz = np.column_stack([J[:, free], Rw * omega])
        dz = np.linalg.solve(Jz, -R)
        step = 1.0
        for _ in range(12):
            xt = x.copy()
            xt[free] += step * dz[:-1]
            wt = omega * (1.0 + step * dz[-1])
            Rt, Jt, Rwt = residual_and_jacobian(xt, wt, lay, rec, law)
            rt = np.linalg.norm(Rt) / scale
            if np.isfinite(rt) and rt < (1.0 - 0.25 * step) * res or rt < tol:
                break
            step *= 0.5
        x, omega, R, J, Rw, res = xt, wt, Rt, Jt, Rwt, rt
    if res < tol:
        return x, omega, res, max_iter
    raise NumericalError(
        f"harmonic balance: Newton did not converge in {max_iter} iterations "
        f"(residual {res:.3g} of the length scale, tolerance {tol:g})"
    )


def floquet(
    state_matrices: Callable[[np.ndarray, np.ndarray], np.ndarray], Y: np.ndarray, omega: float, samples: int
) -> tuple[np.ndarray, float]:
    """Floquet multipliers of a periodic orbit: monodromy = prod_n (I - A_n h/2)^-1 (I + A_n h/2),
    h = T / N, A_n at the midpoint of interval n (trapezoidal rule: second order and A-stable,
    so stiff phases need no smaller step).

    Parameters
    ----------
    state_matrices : callable
        ``state_matrices(y, y')`` -> the linearised first-order state matrices A_n (N, n, n) at
        samples of the orbit.
    Y : ndarray
        Fourier coefficients of the orbit (H + 1, m).
    omega : float
        Angular frequency [rad/s].
    samples : int
        Intervals N of the product.

    Returns
    -------
    tuple
        (multipliers by decreasing modulus without the trivial one, |trivial multiplier - 1|).
    """
    T = 2 * np.pi / omega
    H = Y.shape[0] - 1
    shift = np.exp(1j * np.arange(H + 1) * np.pi / samples)
    y, yd = to_time(Y * shift[:, None], omega, samples)
    Ah = state_matrices(y, yd) * (0.5 * T / samples)
    eye = np.eye(Ah.shape[1])
    E = np.linalg.solve(eye - Ah, eye + Ah)
    Phi = E[0]
    for En in E[1:]:
        Phi = En @ Phi
    mu = np.linalg.eigvals(Phi)
    i = int(np.argmin(np.abs(mu - 1.0)))
    rest = np.delete(mu, i)
    return rest[np.argsort(-np.abs(rest))], float(abs(mu[i] - 1.0))
