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

from .. import schema
from ..errors import ParameterError, check_memory, check_nonnegative, check_positive
from ..schema import Param, ParamTable

__all__ = ["MAX_ELEMENTS", "MAX_SLENDERNESS", "MAX_FREQUENCY", "BeamSection", "ClampSprings", "BeamModes", "beam_modes",
           "calibrate_clamp", "ClampFit", "DOF_NAMES", "N_NODE_DOF", "BEAM_PARAMS", "BEAM_MODES_PARAMS"]

DOF_NAMES = ("u", "v", "psi_v", "w", "psi_w", "phi")
N_NODE_DOF = 6
_U, _V, _PV, _W, _PW, _PHI = range(6)

# Torsion constant of a rectangle, J = beta b t^3 (b >= t); beta for b/t = 1 is 0.1406
# (Roark's Formulas for Stress and Strain, 7th ed., Table 10.7, case 4).
_TORSION_BETA_SQUARE = 0.1406
# most elements along the pin: the dense FE matrices have 6 (elements + 1) DOFs; at 1000 the
# generalized eigenproblem (6006 DOFs) takes about a minute and ~1.7 GB (guard against work that
# would not finish; the default 60 elements are converged to 0.1 % below 20 kHz)
MAX_ELEMENTS = 1000
# longest pin per smallest side: beyond, the elements' rotary inertia (rho I le) falls below the
# round-off of their translational mass and the mass matrix is no longer positive definite
MAX_SLENDERNESS = 1000.0
# highest max_frequency of a modal body [Hz]: (2 pi f)^2 stays inside double range (scope guard)
MAX_FREQUENCY = 1e9
# the beam's parameters (defaults: the thesis Sec. 4.3 pin)
BEAM_PARAMS = ParamTable("pin", (
    schema.length("length", 0.155, "Pin length from the chuck to the tip face"),
    schema.length("width", 0.013, "Pin cross-section width, sliding direction y"),
    schema.length("depth", 0.013, "Pin cross-section depth, radial direction z (contact line length)"),
    schema.youngs_modulus(241e9),
    schema.density(7843.0),
    schema.poisson_ratio(0.3),
    Param("elements", 60, kind="int", lo=4, hi=MAX_ELEMENTS, doc="Timoshenko beam elements",
          source="MAX_ELEMENTS: the dense eigenproblem of 6006 DOFs takes a minute and ~1.7 GB"),
))
BEAM_MODES_PARAMS = ParamTable("pin", (schema.max_frequency(20000.0, MAX_FREQUENCY),))
_B = BEAM_PARAMS.defaults()


@dataclass(frozen=True)
class BeamSection:
    """Uniform rectangular beam (SI units). Defaults: thesis Sec. 4.3 pin."""

    length: float = _B["length"]  # free length from the chuck front to the tip [m] (BEAM_PARAMS)
    width: float = _B["width"]  # extent in y (sliding direction) [m]
    depth: float = _B["depth"]  # extent in z (along the contact line) [m]
    youngs_modulus: float = _B["youngs_modulus"]  # [Pa]
    density: float = _B["density"]  # [kg/m^3]
    poisson_ratio: float = _B["poisson_ratio"]  # [-]
    elements: int = _B["elements"]  # number of finite elements along the length

    def __post_init__(self) -> None:
        BEAM_PARAMS.check_fields(self, ("length", "width", "depth"))
        for key in ("width", "depth"):
            if getattr(self, key) > self.length:
                raise ParameterError(f"pin.{key}", getattr(self, key), f"must be <= pin.length = {self.length:g} m "
                                     f"(a beam)")
        side = min(self.width, self.depth)
        if self.length > MAX_SLENDERNESS * side:
            raise ParameterError("pin.length", self.length, f"must be <= {MAX_SLENDERNESS:g} x the smaller side "
                                 f"{side:g} m = {MAX_SLENDERNESS * side:g} m (slenderness guard)")
        BEAM_PARAMS.check_fields(self, ("youngs_modulus", "density", "poisson_ratio", "elements"))
        ndof = N_NODE_DOF * (self.elements + 1)  # K, M, their free parts and the eigensolver's copies
        check_memory("pin.elements", self.elements, 6 * 8.0 * ndof**2,
                     f"must be an integer in [4, {MAX_ELEMENTS}]")

    @property
    def area(self) -> float:
        return self.width * self.depth

    @property
    def second_moments(self) -> tuple[float, float]:
        """(I for bending in y, I for bending in z) [m^4]."""
        return self.depth * self.width**3 / 12.0, self.width * self.depth**3 / 12.0

    @property
    def shear_coefficient(self) -> float:
        """kappa = 10 (1 + nu) / (12 + 11 nu), rectangle (Cowper, J. Appl. Mech. 33, 1966)."""
        nu = self.poisson_ratio
        return 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu)

    @property
    def torsion_constant(self) -> float:
        b, t = max(self.width, self.depth), min(self.width, self.depth)
        beta = 1.0 / 3.0 * (1.0 - 0.63 * t / b) if b / t > 1.0 + 1e-12 else _TORSION_BETA_SQUARE
        return beta * b * t**3

    @property
    def mass(self) -> float:
        return self.density * self.area * self.length


@dataclass(frozen=True)
class ClampSprings:
    """Springs of the chuck at x = 0 [N/m, N m/rad]; ``inf`` means rigid."""

    translation_y: float = np.inf
    rotation_y: float = np.inf  # acts on psi_v (bending in y)
    translation_z: float = np.inf
    rotation_z: float = np.inf  # acts on psi_w (bending in z)
    torsion: float = np.inf
    axial: float = 0.0  # 0: free to slide on the rails (load carried by the contact)
    carriage_mass: float = 0.0  # lumped mass on the axial DOF at x = 0 [kg]

    def __post_init__(self) -> None:
        for name in ("translation_y", "rotation_y", "translation_z", "rotation_z", "torsion", "axial"):
            v = float(getattr(self, name))
            if np.isnan(v) or v < 0:
                raise ParameterError(f"pin.clamp_{name}", v, "must be >= 0 (inf for rigid)")
        check_nonnegative("pin.carriage_mass", self.carriage_mass, "kg")


@dataclass(frozen=True, eq=False)
class BeamModes:
    """Modes of the beam: frequencies [Hz], mass-normalised shapes on all DOFs."""

    frequencies_hz: np.ndarray
    shapes: np.ndarray  # (n_modes, n_nodes, 6)
    family: tuple[str, ...]  # 'axial', 'bending_y', 'bending_z', 'torsion'
    x: np.ndarray  # node positions [m]

    @property
    def n_modes(self) -> int:
        return int(self.frequencies_hz.shape[0])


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
    springs = {_V: clamp.translation_y, _PV: clamp.rotation_y, _W: clamp.translation_z,
               _PW: clamp.rotation_z, _PHI: clamp.torsion, _U: clamp.axial}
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
    dofs = np.sort(np.concatenate([np.arange(dv, K.shape[0], N_NODE_DOF),
                                   np.arange(dp, K.shape[0], N_NODE_DOF)]))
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
        raise ParameterError(f"pin.frequency_{plane}2", (f1, f2),
                             f"needs f1 < f2 and each below the rigidly clamped pin's "
                             f"({rigid[0]:.1f}, {rigid[1]:.1f}) Hz")
    EI = sec.youngs_modulus * sec.second_moments[0 if plane == "y" else 1]
    log_t = tuple(np.log(EI / sec.length**3 * np.array(_SPRING_BRACKET)))
    log_r = tuple(np.log(EI / sec.length * np.array(_SPRING_BRACKET)))
    r_lo, r_hi = np.exp(log_r)

    def f2_gap(lt, kr):  # f2 reached at this translation with rotation kr, minus the target
        return _plane_frequencies(sec, plane, np.exp(lt), kr)[1] - f2

    # the curve k_r(k_t) exists for k_t between the end where k_r reaches the bracket's top
    # (stiffest rotation) and the end where it reaches its bottom, or up to a rigid translation
    if f2_gap(log_t[0], r_lo) > 0.0:
        raise ParameterError(f"pin.frequency_{plane}2", f2, "is below what the pin reaches with the softest clamp "
                             f"in the bracket {_SPRING_BRACKET} x EI/L^3, EI/L")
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
