"""Finite-element model of the pin: a straight Timoshenko beam with a compliant clamp.

Coordinates (thesis Sec. 4.2.2, Fig. 4.4-4.5): x along the pin from the chuck (x = 0)
to the tip (x = L), y the sliding direction, z along the contact line. Each node has
six DOFs ``(u, v, psi_v, w, psi_w, phi)``: axial displacement, deflections in y and z
with their cross-section rotations (psi ~ dv/dx, dw/dx) and the torsion angle.
A point (eta, zeta) of a cross-section moves by

    u_x = u - eta psi_v - zeta psi_w,   u_y = v - zeta phi,   u_z = w + eta phi.

Elements: 2-node Timoshenko elements with linear interpolation, one-point (reduced)
integration of the shear energy (free of shear locking), consistent translational
and rotary inertia. Bending energy: 1/2 int EI psi'^2 + 1/2 int kappa G A (v' - psi)^2.

The chuck (four line contacts, Fig. 4.4) is represented by translational and
rotational springs at x = 0 in each bending plane, separately for y and z so that
the measured split pairs (Sec. 7.2) can be matched (:func:`calibrate_clamp`).
Axially the pin sits in a chuck on a rail platform that slides freely and carries
the dead-weight load (Sec. 6.2.3): a lumped ``carriage_mass`` on the axial DOF of
node 0 with no spring (a rigid-body axial mode at 0 Hz), or a finite axial spring.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from scipy import linalg, optimize

from ..errors import ParameterError, check_positive
from .beam_section import (
    _PHI,
    _PV,
    _PW,
    _U,
    _V,
    _W,
    BEAM_MODES_PARAMS,
    BEAM_PARAMS,
    DOF_NAMES,
    MAX_ELEMENTS,
    MAX_FREQUENCY,
    MAX_SLENDERNESS,
    N_NODE_DOF,
    BeamModes,
    BeamSection,
    ClampSprings,
)

__all__ = [
    "MAX_ELEMENTS",
    "MAX_SLENDERNESS",
    "MAX_FREQUENCY",
    "BeamSection",
    "ClampSprings",
    "BeamModes",
    "beam_modes",
    "calibrate_clamp",
    "ClampFit",
    "DOF_NAMES",
    "N_NODE_DOF",
    "BEAM_PARAMS",
    "BEAM_MODES_PARAMS",
]


def _element_matrices(sec: BeamSection, le: float):
    """12 x 12 element stiffness and mass in node-DOF order (see DOF_NAMES)."""
    E, rho = sec.youngs_modulus, sec.density
    G = E / (2.0 * (1.0 + sec.poisson_ratio))
    A = sec.area
    Iv, Iw = sec.second_moments
    kap = sec.shear_coefficient
    K = np.zeros((12, 12))
    M = np.zeros((12, 12))
    lin_k = np.array([[1.0, -1.0], [-1.0, 1.0]]) / le
    lin_m = np.array([[2.0, 1.0], [1.0, 2.0]]) * le / 6.0

    def put(mat, d, block):
        idx = [d, d + N_NODE_DOF]
        mat[np.ix_(idx, idx)] += block

    put(K, _U, E * A * lin_k)
    put(M, _U, rho * A * lin_m)
    put(K, _PHI, G * sec.torsion_constant * lin_k)
    put(M, _PHI, rho * (Iv + Iw) * lin_m)
    for dv, dp, inertia in ((_V, _PV, Iv), (_W, _PW, Iw)):
        put(K, dp, E * inertia * lin_k)
        put(M, dv, rho * A * lin_m)
        put(M, dp, rho * inertia * lin_m)
        idx = [dv, dp, dv + N_NODE_DOF, dp + N_NODE_DOF]
        bs = np.array([-1.0 / le, -0.5, 1.0 / le, -0.5])
        K[np.ix_(idx, idx)] += kap * G * A * le * np.outer(bs, bs)
    return K, M


def _assemble(sec: BeamSection, clamp: ClampSprings):
    ne = sec.elements
    nn = ne + 1
    ndof = nn * N_NODE_DOF
    le = sec.length / ne
    ke, me = _element_matrices(sec, le)
    K = np.zeros((ndof, ndof))
    M = np.zeros((ndof, ndof))
    for e in range(ne):
        s = slice(e * N_NODE_DOF, (e + 2) * N_NODE_DOF)
        K[s, s] += ke
        M[s, s] += me
    springs = {
        _V: clamp.translation_y,
        _PV: clamp.rotation_y,
        _W: clamp.translation_z,
        _PW: clamp.rotation_z,
        _PHI: clamp.torsion,
        _U: clamp.axial,
    }
    fixed = []
    for d, kval in springs.items():
        if np.isinf(kval):
            fixed.append(d)
        else:
            K[d, d] += kval
    M[_U, _U] += clamp.carriage_mass
    free = np.setdiff1d(np.arange(ndof), fixed)
    return K, M, free, np.linspace(0.0, sec.length, nn)


def _classify(shape: np.ndarray, M: np.ndarray) -> str:
    """Family with the largest share of modal kinetic energy."""
    fam = {"axial": [_U], "bending_y": [_V, _PV], "bending_z": [_W, _PW], "torsion": [_PHI]}
    flat = shape.reshape(-1)
    share = {}
    for name, dofs in fam.items():
        mask = np.zeros_like(flat)
        for d in dofs:
            mask[d::N_NODE_DOF] = 1.0
        v = flat * mask
        share[name] = v @ M @ v
    return max(share, key=share.get)


def beam_modes(sec: BeamSection, clamp: ClampSprings, max_frequency: float) -> BeamModes:
    """All modes of the clamped beam with frequency <= ``max_frequency`` [Hz].

    Parameters
    ----------
    sec : BeamSection
        Geometry, material and element count of the pin.
    clamp : ClampSprings
        Clamp springs at x = 0 [N/m, N m/rad] (inf: rigid) and carriage mass [kg].
    max_frequency : float
        Highest natural frequency kept [Hz], in (0, 1e9].

    Returns
    -------
    BeamModes
        Frequencies [Hz], mass-normalised shapes (n_modes, n_nodes, 6), families, nodes x [m].

    Raises
    ------
    ParameterError
        ``max_frequency`` outside (0, 1e9].
    """
    BEAM_MODES_PARAMS.check("max_frequency", max_frequency)
    K, M, free, x = _assemble(sec, clamp)
    Kf = K[np.ix_(free, free)]
    Mf = M[np.ix_(free, free)]
    wmax = (2.0 * np.pi * max_frequency) ** 2
    # shift at a tenth of max_frequency: the relative round-off of a mode at f is ~eps (f_s / f)^2
    # below f_s and ~eps above it (_low_modes), ~1e-14 for the pin's 256 Hz mode; at least
    # (2 pi 1 Hz)^2 so that a max_frequency near 0 still gives a positive definite K + s M
    lam, vec = _low_modes(Kf, Mf, max(wmax / 100.0, (2.0 * np.pi) ** 2), lam_max=wmax)
    # rigid-body axial mode (free carriage): round-off around zero
    lam = np.where(lam < 1e-9 * wmax, 0.0, lam)
    full = np.zeros((K.shape[0], lam.shape[0]))
    full[free, :] = vec
    shapes = full.T.reshape(lam.shape[0], -1, N_NODE_DOF)
    fam = tuple(_classify(full[:, k], M) for k in range(lam.shape[0]))
    # sign convention: tip deflection in the dominant direction positive
    for k in range(lam.shape[0]):
        d = {"axial": _U, "bending_y": _V, "bending_z": _W, "torsion": _PHI}[fam[k]]
        ref = shapes[k, -1, d] if abs(shapes[k, -1, d]) > 0 else shapes[k, 0, d]
        if ref < 0:
            shapes[k] *= -1.0
    return BeamModes(np.sqrt(lam) / (2.0 * np.pi), shapes, fam, x)


@functools.lru_cache(maxsize=32)
def _plane_matrices(sec: BeamSection, plane: str):
    """Stiffness and mass of one bending plane ('y' or 'z'), clamp DOFs first, no springs."""
    K, M, _, _ = _assemble(sec, ClampSprings(axial=np.inf))
    dv, dp = (_V, _PV) if plane == "y" else (_W, _PW)
    dofs = np.sort(np.concatenate([np.arange(dv, K.shape[0], N_NODE_DOF), np.arange(dp, K.shape[0], N_NODE_DOF)]))
    return K[np.ix_(dofs, dofs)], M[np.ix_(dofs, dofs)]


def _low_modes(K: np.ndarray, M: np.ndarray, shift: float, lam_max: float | None = None, count: int | None = None):
    """Lowest eigenpairs of K v = lam M v through the shifted inverse pencil M v = mu (K + shift M) v.

    The direct pencil gives each eigenvalue with an absolute error of ~eps lam_top, the
    largest eigenvalue of the mesh (~1e6 Hz here), so a 256 Hz mode carries ~1e-9 relative
    round-off and moves with the BLAS kernel. With mu = 1 / (lam + shift) the error of lam is
    ~eps (lam + shift)^2 / (shift lam) relative: ~1e-14 over the modes of interest when the
    shift lies among them (Golub & Van Loan, Matrix Computations, 4th ed., Sec. 8.7.2).
    Returns (lam ascending, M-normalised vectors); ``lam_max`` or ``count`` selects.
    """
    if count is not None:
        n = K.shape[0]
        mu, vec = linalg.eigh(M, K + shift * M, subset_by_index=(n - count, n - 1))
    else:
        mu, vec = linalg.eigh(M, K + shift * M, subset_by_value=(1.0 / (lam_max + shift), np.inf))
    mu, vec = mu[::-1], vec[:, ::-1]
    lam = 1.0 / mu - shift
    vec = vec / np.sqrt(np.einsum("ik,ij,jk->k", vec, M, vec))
    return lam, vec


def _plane_frequencies(sec: BeamSection, plane: str, k_trans: float, k_rot: float, count: int = 2):
    """Lowest bending frequencies [Hz] in one plane ('y' or 'z') with given clamp springs.

    Reproducible to ~1e-14 relative (shifted inverse pencil, :func:`_low_modes`; shift
    77 EI / (rho A L^4), the geometric mean of the clamped beam's first two eigenvalues,
    12.4 and 485 EI / (rho A L^4), Blevins, Formulas for Natural Frequency and Mode Shape, Table 8-1).
    """
    Kp, Mp = _plane_matrices(sec, plane)
    Kp = Kp.copy()
    keep = np.ones(Kp.shape[0], bool)
    for i, kval in enumerate((k_trans, k_rot)):
        if np.isinf(kval):
            keep[i] = False
        else:
            Kp[i, i] += kval
    Kp, Mp = Kp[np.ix_(keep, keep)], Mp[np.ix_(keep, keep)]
    EI = sec.youngs_modulus * sec.second_moments[0 if plane == "y" else 1]
    shift = 77.0 * EI / (sec.density * sec.area * sec.length**4)
    lam, _ = _low_modes(Kp, Mp, shift, count=count)
    return np.sqrt(np.maximum(lam, 0.0)) / (2.0 * np.pi)


@dataclass(frozen=True)
class ClampFit:
    """Result of :func:`calibrate_clamp` for one bending plane.

    ``translation`` is ``inf`` where the translation spring is rigid (the end of the
    f2-constant curve chosen when f1 cannot be met, see :func:`calibrate_clamp`).
    """

    translation: float  # [N/m]
    rotation: float  # [N m/rad]
    frequencies_hz: tuple[float, float]  # achieved first two bending frequencies
    targets_hz: tuple[float, float]
    first_met: bool = True  # False: f1 unreachable with f2 met, misfit on f1 (f2 always met)

    @property
    def misfit(self) -> tuple[float, float]:
        """Relative frequency errors (achieved / target - 1)."""
        return tuple(float(f / t - 1.0) for f, t in zip(self.frequencies_hz, self.targets_hz))


# Bracket of the clamp springs searched by :func:`calibrate_clamp`, in units of the beam's own
# stiffness (EI / L^3 for translation, EI / L for rotation): 1e-6 is a clamp that leaves the end
# practically free (pinned-free / free-free frequencies to < 1e-5), 1e6 one that is practically
# rigid (clamped frequencies to < 1e-5). Wider brackets only add springs that swamp the beam's
# stiffness entries (~1e10 N/m for 60 elements) and make the eigenvalues round-off limited.
_SPRING_BRACKET = (1e-6, 1e6)
# root-finding tolerance on log(spring): 1e-13 makes the springs reproducible to ~1e-13 relative
# (the frequency functions carry ~1e-15 relative round-off of LAPACK's dsygvx)
_LOG_XTOL = 1e-13


def _log_root(fun, lo: float, hi: float) -> float:
    """Root of ``fun`` on [lo, hi] (sign change required) by Brent's method (deterministic)."""
    return optimize.brentq(fun, lo, hi, xtol=_LOG_XTOL, rtol=4.0 * np.finfo(float).eps, maxiter=200)


def _second_mode_rotation(sec, plane, f2, kt, log_r):
    """Rotation spring [N m/rad] giving the second bending frequency f2 at translation ``kt``.

    Called only along the curve f2 = const between its ends, where the root lies in the
    bracket ``log_r``; at an end (the root on the bracket's edge to within the root
    tolerance) the edge is returned.
    """

    def g(lr):
        return _plane_frequencies(sec, plane, kt, np.exp(lr))[1] - f2

    lo, hi = log_r
    if g(lo) >= 0.0:
        return float(np.exp(lo))
    if g(hi) <= 0.0:
        return float(np.exp(hi))
    return float(np.exp(_log_root(g, lo, hi)))


@functools.lru_cache(maxsize=32)
def calibrate_clamp(sec: BeamSection, plane: str, f1: float, f2: float) -> ClampFit:
    """Clamp springs in ``plane`` ('y' or 'z') giving first two bending frequencies f1, f2 [Hz].

    The measured split pairs of the pin (thesis Sec. 7.2) are the targets. f2, the mode that
    squeals (Sec. 4.3.2), is always met: for each translation spring k_t the rotation spring
    k_r(k_t) that gives f2 is a bracketed 1-D root. Along that curve the translation spring
    is the root of f1(k_t, k_r(k_t)) = f1 (both targets met, a unique point). Where no k_t
    meets f1 (the pair lies outside what a spring-supported Timoshenko beam of this length
    and modulus can reach: f1 varies monotonically along the curve), the end of the curve
    nearest to f1 is taken (the rigid translation, ``inf``, for the thesis' y pair) and the
    misfit lands on f1 (:attr:`ClampFit.misfit`, ``first_met`` False). Every step is a
    bracketed root, so the springs do not depend on the round-off of the linear algebra.

    Parameters
    ----------
    sec : BeamSection
        The pin's beam.
    plane : str
        'y' (sliding direction) or 'z' (along the contact line).
    f1, f2 : float
        Target first and second bending frequencies [Hz], f1 < f2.

    Returns
    -------
    ClampFit
        Springs, achieved frequencies and targets.

    Raises
    ------
    ParameterError
        Targets not f1 < f2 below the rigidly clamped pin's, or an f2 below the softest clamp's.
    """
    check_positive(f"pin.frequency_{plane}1", f1, "Hz")
    check_positive(f"pin.frequency_{plane}2", f2, "Hz")
    rigid = _plane_frequencies(sec, plane, np.inf, np.inf)
    if not (f1 < f2 and f1 < rigid[0] and f2 < rigid[1]):
        raise ParameterError(
            f"pin.frequency_{plane}2",
            (f1, f2),
            f"needs f1 < f2 and each below the rigidly clamped pin's ({rigid[0]:.1f}, {rigid[1]:.1f}) Hz",
        )
    EI = sec.youngs_modulus * sec.second_moments[0 if plane == "y" else 1]
    log_t = tuple(np.log(EI / sec.length**3 * np.array(_SPRING_BRACKET)))
    log_r = tuple(np.log(EI / sec.length * np.array(_SPRING_BRACKET)))
    r_lo, r_hi = np.exp(log_r)

    def f2_gap(lt, kr):  # f2 reached at this translation with rotation kr, minus the target
        return _plane_frequencies(sec, plane, np.exp(lt), kr)[1] - f2

    # the curve k_r(k_t) exists for k_t between the end where k_r reaches the bracket's top
    # (stiffest rotation) and the end where it reaches its bottom, or up to a rigid translation
    if f2_gap(log_t[0], r_lo) > 0.0:
        raise ParameterError(
            f"pin.frequency_{plane}2",
            f2,
            f"is below what the pin reaches with the softest clamp in the bracket {_SPRING_BRACKET} x EI/L^3, EI/L",
        )
    lt_lo = log_t[0] if f2_gap(log_t[0], r_hi) >= 0.0 else _log_root(lambda lt: f2_gap(lt, r_hi), *log_t)
    rigid_end = _plane_frequencies(sec, plane, np.inf, r_lo)[1] <= f2
    lt_hi = log_t[1] if f2_gap(log_t[1], r_lo) <= 0.0 else _log_root(lambda lt: f2_gap(lt, r_lo), *log_t)

    def f1_gap(kt):
        kr = _second_mode_rotation(sec, plane, f2, kt, log_r)
        return _plane_frequencies(sec, plane, kt, kr)[0] - f1, kr

    ends = [np.exp(lt_lo), np.inf if rigid_end else np.exp(lt_hi)]
    gaps = [f1_gap(kt) for kt in ends]
    if gaps[0][0] * gaps[1][0] <= 0.0:
        # both ends of the curve inside the finite bracket here (the rigid end is approached
        # continuously: f1 at the bracket's top differs from the rigid value by < 1e-5)
        lt = _log_root(lambda lt: f1_gap(np.exp(lt))[0], np.log(ends[0]), lt_hi)
        kt, met = float(np.exp(lt)), True
        kr = f1_gap(kt)[1]
    else:
        k = int(np.argmin([abs(g[0]) for g in gaps]))
        kt, kr, met = float(ends[k]), gaps[k][1], False
    f = _plane_frequencies(sec, plane, kt, kr)
    return ClampFit(kt, float(kr), (float(f[0]), float(f[1])), (float(f1), float(f2)), met)
