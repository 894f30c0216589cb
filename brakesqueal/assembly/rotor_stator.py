"""Rotating disc + stationary mass-spring-dashpot subsystem (thesis Ch. 2).

Stationary frame, eqs. (2.11)-(2.14), model ``"contact"`` (the default, eq. 2.1):
    A q'' + B q' + C q = 0,   A = I + m psi,  B = E + c psi,  C = F + J + k psi,
    psi = Phi Phi^T,  Phi = disc mode shapes at the subsystem point (eq. 2.10).
E, F + J (and any modal damping of the disc) come from
:meth:`brakesqueal.components.disc.Disc.structural_matrices` (E = 2 Omega G, J = -n^2 Omega^2).
The mass m moves with the disc point; spring and dashpot are grounded (no extra DOF).

Model ``"sprung"`` (the alternative reading, for comparison only): a mass m on a
spring k / dashpot c attached to the disc point, with its own coordinate y:
    [I 0; 0 m] [q; y]'' + [E + c psi, -c Phi; -c Phi^T, c] [q; y]'
        + [F + J + k psi, -k Phi; -k Phi^T, k] [q; y] = 0.

Travelling-wave convention (stationary frame, theta anticlockwise = direction of disc
rotation): a mode x(t) = Re(q e^{i omega t}), omega > 0, has n-ND displacement
    sum_m W_m(r) (q_c cos n theta + q_s sin n theta) = Re[e^{i omega t}(F e^{-i n theta} + B e^{+i n theta})]
with F = (q_c + i q_s)/2 the forward wave, cos(n theta - omega t), travelling towards
+theta, and B = (q_c - i q_s)/2 the backward wave. Pure forward: q_s = -i q_c; pure
backward: q_s = +i q_c. Checked against the free rotating disc, whose upper apparent
frequency omega + n Omega is the forward wave (Sec. 2.3.1.2, eq. 2.18).

Observer at (r0, theta_b0 + Omega_b t) (eq. 2.16) sees the forward wave of a mode at
omega - n Omega_b and the backward one at omega + n Omega_b: sidebands 2 n Omega_b apart
for a single combined mode (Sec. 2.3.4, Fig. 2.12). (For the free disc the two waves
are two modes, omega +- n Omega, and the observer sees them 2 n (Omega - Omega_b) apart.)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg, optimize

from .._linalg import dominant_index, first_order
from ..components.disc import Disc
from ..components.subsystem import StationarySubsystem
from ..errors import ParameterError, check_choice, check_finite, check_nonnegative, check_positive

__all__ = ["rotor_stator_matrices", "eigen", "RotorStatorModes", "wave_content", "classify_wave",
           "stiffness_sweep", "SweepResult", "pure_wave_stiffness", "impulse_response",
           "spectrum", "observer_sidebands", "MODELS"]

MODELS = ("contact", "sprung")


def _phi(disc: Disc, sub: StationarySubsystem) -> np.ndarray:
    sub.check_on(disc)
    return disc.normal_shapes(np.array([sub.radius]), np.array([sub.angle]))[0]


def rotor_stator_matrices(disc: Disc, subsystem: StationarySubsystem | None, speed: float = 0.0,
                          model: str = "contact"):
    """(M, C, K) of the combined system in the stationary frame at disc speed ``speed``
    [rad/s]. ``model="contact"``: eqs. (2.11)-(2.14), disc coordinates only.
    ``model="sprung"``: one more coordinate (the subsystem mass), module docstring."""
    check_finite("speed", speed)
    check_choice("subsystem.model", model, MODELS)
    M, C, K = disc.structural_matrices(speed)
    if subsystem is None:
        return M, C, K
    phi = _phi(disc, subsystem)
    psi = np.outer(phi, phi)
    m, c, k = subsystem.mass, subsystem.damping, subsystem.stiffness
    if model == "contact":
        return M + m * psi, C + c * psi, K + k * psi
    check_positive("subsystem.mass", m, "kg (the sprung model needs a mass)")
    N = disc.n_modes
    Ms = np.zeros((N + 1, N + 1))
    Cs = np.zeros_like(Ms)
    Ks = np.zeros_like(Ms)
    Ms[:N, :N], Ms[N, N] = M, m
    for big, small, val in ((Cs, C, c), (Ks, K, k)):
        big[:N, :N] = small + val * psi
        big[:N, N] = big[N, :N] = -val * phi
        big[N, N] = val
    return Ms, Cs, Ks


@dataclass(frozen=True, eq=False)
class RotorStatorModes:
    """Modes with positive frequency, ascending: ``frequencies_hz`` (imag(lambda)/2pi),
    ``real_parts`` (real(lambda) [1/s]), ``vectors`` (coordinates x columns, the disc's
    modal coordinates first, then the subsystem's in the sprung model; each column
    scaled to unit norm of its disc part with its largest disc entry real > 0)."""

    frequencies_hz: np.ndarray
    real_parts: np.ndarray
    vectors: np.ndarray
    speed: float
    model: str
    n_disc: int

    @property
    def disc_vectors(self) -> np.ndarray:
        return self.vectors[: self.n_disc]

    def nearest(self, frequency_hz: float) -> int:
        """Index of the mode whose frequency is nearest ``frequency_hz``."""
        return int(np.argmin(np.abs(self.frequencies_hz - frequency_hz)))


def _state_eig(M, C, K):
    A = first_order(M, C, K)
    lam, V = linalg.eig(A)
    return lam, V, A


def eigen(disc: Disc, subsystem: StationarySubsystem | None, speed: float = 0.0,
          model: str = "contact") -> RotorStatorModes:
    """Complex modes of the combined system (state-space eigenproblem of eq. 2.11)."""
    M, C, K = rotor_stator_matrices(disc, subsystem, speed, model)
    N = M.shape[0]
    lam, V, _ = _state_eig(M, C, K)
    scale = max(np.max(np.abs(lam.imag)), 1.0)
    keep = lam.imag > 1e-9 * scale
    lam, V = lam[keep], V[:N, keep]
    order = np.argsort(lam.imag)
    lam, V = lam[order], V[:, order]
    nd = disc.n_modes
    for j in range(V.shape[1]):
        v = V[:, j] / np.linalg.norm(V[:nd, j])
        i = dominant_index(v[:nd])
        V[:, j] = v * np.exp(-1j * np.angle(v[i]))
    return RotorStatorModes(lam.imag / (2 * np.pi), lam.real, V, float(speed), model, nd)


# travelling waves -------------------------------------------------------------------
def wave_content(disc: Disc, vector, n: int, radius: float | None = None):
    """(forward, backward, total) squared amplitudes of the n-ND content of a mode vector
    (module docstring: F = (q_c + i q_s)/2, B = (q_c - i q_s)/2).

    radius=None sums |F_m|^2, |B_m|^2 over the (n, m) pairs in modal coordinates; a radius
    sums W_m(radius) F_m first (the displacement seen at that radius). ``total`` is the
    squared norm of the disc part of ``vector`` (same weighting), for purity checks."""
    n = int(n)
    if n < 1:
        raise ParameterError("n", n, "must be >= 1 (travelling waves need nodal diameters)")
    q = np.asarray(vector)[: disc.n_modes]
    index = {(a, b, c): i for i, (a, b, c) in enumerate(zip(disc.n, disc.m, disc.kind))}
    ms = sorted({int(b) for a, b in zip(disc.n, disc.m) if a == n})
    if not ms:
        raise ParameterError("n", n, "the disc has no mode with this number of nodal diameters")
    if radius is None:
        F = np.array([(q[index[(n, b, 1)]] + 1j * q[index[(n, b, -1)]]) / 2 for b in ms])
        B = np.array([(q[index[(n, b, 1)]] - 1j * q[index[(n, b, -1)]]) / 2 for b in ms])
        return float(np.sum(np.abs(F) ** 2)), float(np.sum(np.abs(B) ** 2)), float(np.sum(np.abs(q) ** 2))
    W = disc._profile(np.array([float(radius)]))[0][:, 0]
    Fs = sum(W[index[(n, b, 1)]] * (q[index[(n, b, 1)]] + 1j * q[index[(n, b, -1)]]) / 2 for b in ms)
    Bs = sum(W[index[(n, b, 1)]] * (q[index[(n, b, 1)]] - 1j * q[index[(n, b, -1)]]) / 2 for b in ms)
    return float(abs(Fs) ** 2), float(abs(Bs) ** 2), float(np.sum(np.abs(W * q) ** 2))


def classify_wave(disc: Disc, vector, n: int, tol: float = 1e-2, radius: float | None = None):
    """("forward" | "backward" | "mixed" | "none", index) for the n-ND content of a mode.

    index = (|F|^2 - |B|^2) / (|F|^2 + |B|^2) in [-1, 1]; forward if index >= 1 - tol,
    backward if <= -1 + tol; "none" if the mode has no n-ND content (< 1e-12 of total)."""
    f, b, tot = wave_content(disc, vector, n, radius)
    if f + b <= 1e-12 * max(tot, 1e-300):
        return "none", 0.0
    idx = (f - b) / (f + b)
    if idx >= 1 - tol:
        return "forward", idx
    if idx <= -1 + tol:
        return "backward", idx
    return "mixed", idx


def observer_sidebands(frequency_hz: float, n: int, observer_speed: float):
    """(forward, backward) frequencies [Hz] at which an observer turning at
    ``observer_speed`` [rad/s] sees the n-ND waves of a mode at ``frequency_hz`` in the
    stationary frame: f - n Omega_b / 2pi and f + n Omega_b / 2pi."""
    d = n * observer_speed / (2 * np.pi)
    return frequency_hz - d, frequency_hz + d


# sweeps -----------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class SweepResult:
    """Modes against subsystem stiffness: arrays (len(stiffness), n_modes);
    ``wave_index`` the travelling-wave index of the ``n``-ND content (nan if n is None)."""

    stiffness: np.ndarray
    frequencies_hz: np.ndarray
    real_parts: np.ndarray
    wave_index: np.ndarray
    n: int | None


def stiffness_sweep(disc: Disc, subsystem: StationarySubsystem, speed: float, stiffnesses,
                    n: int | None = None, model: str = "contact") -> SweepResult:
    """Combined-system frequencies against the subsystem stiffness (Figs. 2.5, 2.7, 2.8)."""
    ks = np.asarray(stiffnesses, float)
    for k in ks:
        check_nonnegative("subsystem.stiffness", k, "N/m")
    fr, re, wi = [], [], []
    for k in ks:
        md = eigen(disc, subsystem.with_stiffness(float(k)), speed, model)
        fr.append(md.frequencies_hz)
        re.append(md.real_parts)
        if n is None:
            wi.append(np.full(md.frequencies_hz.shape, np.nan))
        else:
            wi.append([classify_wave(disc, md.vectors[:, j], n)[1] for j in range(md.vectors.shape[1])])
    width = min(len(f) for f in fr)
    cut = lambda rows: np.array([np.asarray(r)[:width] for r in rows])  # noqa: E731
    return SweepResult(ks, cut(fr), cut(re), cut(wi), n)


def _pure_defect(disc, subsystem, speed, k, n, m, direction, model):
    """1 - max over modes of |wave amplitude of pair (n, m)|^2 / |q_disc|^2: 0 when one
    combined mode is exactly the free disc's pure (n, m) travelling wave."""
    md = eigen(disc, subsystem.with_stiffness(k), speed, model)
    index = {(a, b, c): i for i, (a, b, c) in enumerate(zip(disc.n, disc.m, disc.kind))}
    ic, is_ = index[(n, m, 1)], index[(n, m, -1)]
    q = md.disc_vectors
    sgn = 1j if direction == "forward" else -1j
    amp = np.abs((q[ic] + sgn * q[is_]) / 2) ** 2 * 2  # = 1 for a unit pure wave
    j = int(np.argmax(amp))
    return 1.0 - float(amp[j]), md.frequencies_hz[j]


def pure_wave_stiffness(disc: Disc, subsystem: StationarySubsystem, speed: float, n: int,
                        direction: str = "forward", m: int = 0, bracket=(0.0, 8e9),
                        n_grid: int = 81, model: str = "contact"):
    """Stiffness [N/m] at which a combined mode is the pure (n, m) ``direction`` travelling
    wave of the free rotating disc (Sec. 2.3.3, Figs. 2.8-2.9).

    Scans ``bracket`` on ``n_grid`` points, then refines the best point with a bounded
    scalar minimisation of the defect (1 - share of that wave in the mode, 0 = pure).
    Returns (stiffness, defect, frequency_hz of that mode)."""
    check_choice("direction", direction, ("forward", "backward"))
    ks = np.linspace(bracket[0], bracket[1], n_grid)
    d = [_pure_defect(disc, subsystem, speed, k, n, m, direction, model)[0] for k in ks]
    i = int(np.argmin(d))
    lo, hi = ks[max(i - 1, 0)], ks[min(i + 1, n_grid - 1)]
    res = optimize.minimize_scalar(
        lambda k: _pure_defect(disc, subsystem, speed, k, n, m, direction, model)[0],
        bounds=(lo, hi), method="bounded", options={"xatol": 1e-7 * max(hi, 1.0)})
    defect, f = _pure_defect(disc, subsystem, speed, res.x, n, m, direction, model)
    return float(res.x), defect, float(f)


# impulse response -------------------------------------------------------------------
def impulse_response(disc: Disc, subsystem: StationarySubsystem | None, speed: float, *,
                     force_point=(None, 0.0), observer_radius: float | None = None,
                     observer_speed: float = 0.0, observer_angle: float = 0.0,
                     duration: float = 0.5, sample_rate: float = 40000.0,
                     model: str = "contact"):
    """Response w(t) [m per N s] to a unit impulse at ``force_point`` = (r, theta_S)
    (r None -> rim), sampled by an observer at ``observer_radius`` (None -> rim) and
    angle observer_angle + observer_speed t (eq. 2.16). Exact modal superposition of the
    state-space solution x(t) = V e^{Lambda t} V^{-1} x(0+). Returns (t, w)."""
    check_positive("duration", duration, "s")
    check_positive("sample_rate", sample_rate, "Hz")
    check_finite("observer_speed", observer_speed)
    a = disc.outer_radius
    rf = a if force_point[0] is None else float(force_point[0])
    ro = a if observer_radius is None else float(observer_radius)
    M, C, K = rotor_stator_matrices(disc, subsystem, speed, model)
    N, nd = M.shape[0], disc.n_modes
    f = np.zeros(N)
    f[:nd] = disc.normal_shapes(np.array([rf]), np.array([float(force_point[1])]))[0]
    x0 = np.concatenate([np.zeros(N), np.linalg.solve(M, f)])
    lam, V, _ = _state_eig(M, C, K)
    coef = np.linalg.solve(V, x0)
    t = np.arange(int(round(duration * sample_rate))) / sample_rate
    Vq = V[:nd] * coef[None, :]
    w = np.empty(t.size)
    disc._check_points(np.array([ro]), "observer_radius")
    W = disc._profile(np.array([ro]))[0][:, 0]
    chunk = 4096
    for s in range(0, t.size, chunk):
        tt = t[s:s + chunk]
        q = (Vq @ np.exp(np.outer(lam, tt))).real  # (nd, len(tt))
        cw = disc._angular(observer_angle + observer_speed * tt)[0]  # (nd, len(tt))
        w[s:s + chunk] = np.einsum("j,jt,jt->t", W, cw, q)
    return t, w


def spectrum(t, y, window: str = "hann"):
    """One-sided amplitude spectrum (frequencies [Hz], |Y|) of a uniformly sampled signal,
    with a Hann window (``window="hann"``) or none (``"none"``)."""
    check_choice("window", window, ("hann", "none"))
    y = np.asarray(y, float)
    dt = float(t[1] - t[0])
    win = np.hanning(y.size) if window == "hann" else np.ones(y.size)
    Y = np.fft.rfft(y * win) * 2 / np.sum(win)
    return np.fft.rfftfreq(y.size, dt), np.abs(Y)
