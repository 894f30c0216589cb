"""Kirchhoff (classical) annular plate clamped at the inner radius, free at the rim.

Thesis eqs. (3.1)-(3.4): D del^4 w + rho h w_tt = 0, D = E h^3 / (12 (1 - nu^2)),
W(r) = A J_n(kr) + B Y_n(kr) + C I_n(kr) + D K_n(kr), k^4 = rho h omega^2 / D.

Boundary conditions (Leissa, *Vibration of Plates*, NASA SP-160, 1969, Sec. 2.3):
  r = b (clamped):  W = 0,  W' = 0
  r = a (free):     M_r ~ W'' + nu (W'/r - n^2 W/r^2) = 0
                    V_r ~ (del^2 W)' - (1 - nu) n^2 (W' - W/r) / r^2 = 0
The frequency equation is det(M(k)) = 0 for the 4 x 4 matrix of these conditions.
Roots are bracketed on a fine grid of lambda = k a and refined with Brent's method.
The modified Bessel functions are exponentially scaled so that the determinant
stays well conditioned up to high frequencies.

Mode shapes are mass-normalised: rho h int_b^a int_0^2pi phi^2 r dtheta dr = 1, i.e.
rho h c_n int_b^a R^2 r dr = 1 with c_0 = 2 pi and c_n = pi for n >= 1.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from scipy import optimize, special

from .. import schema
from ..errors import MAX_MODES, ParameterError
from ..schema import ParamTable

__all__ = [
    "AnnularPlate",
    "PlateMode",
    "plate_modes",
    "MIN_BORE_RATIO",
    "estimated_mode_count",
    "PLATE_PARAMS",
    "PLATE_MODES_PARAMS",
]

# smallest bore b / a: below it the Y_n, K_n columns of the frequency equation lose every digit
# and the root search finds spurious roots without end (b = 1.14e-8 m: hung); checked at 1e-3
# up to 20 kHz (17 modes, as at the default bore)
MIN_BORE_RATIO = 1e-3
MAX_FREQUENCY = 1e9  # highest max_frequency [Hz]: (2 pi f)^2 inside double range (scope guard)

# the plate's parameters (defaults: thesis Sec. 4.3; E: docs/model.md "Calibration", the calibrated effective
# modulus that puts the (3,0) pair at 2610 Hz and the squeal at 2645 Hz; the thesis' 3D FE model has 212 GPa)
PLATE_PARAMS = ParamTable(
    "disc",
    (
        schema.length("outer_radius", 0.150, "Disc outer radius a (Sec. 4.3)"),
        schema.length("inner_radius", 0.0114, "Disc inner (clamped) radius b (Sec. 4.3)"),
        schema.length("thickness", 0.020, "Disc thickness h (Sec. 4.3)"),
        schema.youngs_modulus(
            200e9,
            "Young's modulus E (default: calibrated effective modulus of the plate, docs/model.md "
            '"Calibration"; thesis Sec. 4.3: 212e9 in its 3D FE model)',
        ),
        schema.density(8330.0, "Density rho (Sec. 4.3, updated disc)"),
        schema.poisson_ratio(0.3),
    ),
)
PLATE_MODES_PARAMS = ParamTable("disc", (schema.max_frequency(20000.0, MAX_FREQUENCY),))
_P = PLATE_PARAMS.defaults()


@dataclass(frozen=True)
class AnnularPlate:
    """Geometry and material of a uniform annular Kirchhoff plate (SI units)."""

    outer_radius: float = _P["outer_radius"]  # a [m] (PLATE_PARAMS)
    inner_radius: float = _P["inner_radius"]  # b [m]
    thickness: float = _P["thickness"]  # h [m]
    youngs_modulus: float = _P["youngs_modulus"]  # E [Pa]
    density: float = _P["density"]  # rho [kg/m^3]
    poisson_ratio: float = _P["poisson_ratio"]  # nu [-]

    def __post_init__(self) -> None:
        a, b, h = (PLATE_PARAMS.check(k, getattr(self, k)) for k in ("outer_radius", "inner_radius", "thickness"))
        if b >= a:
            raise ParameterError(
                "disc.inner_radius", self.inner_radius, f"must be smaller than disc.outer_radius = {a:g} m"
            )
        if b < MIN_BORE_RATIO * a:
            raise ParameterError(
                "disc.inner_radius",
                self.inner_radius,
                f"must be >= {MIN_BORE_RATIO:g} disc.outer_radius = {MIN_BORE_RATIO * a:g} m (the "
                f"frequency equation is ill-conditioned for a smaller bore)",
            )
        if h > a - b:
            raise ParameterError(
                "disc.thickness",
                self.thickness,
                f"must be <= the annulus width disc.outer_radius - disc.inner_radius = {a - b:g} m (a plate)",
            )
        PLATE_PARAMS.check_fields(self, ("youngs_modulus", "density", "poisson_ratio"))

    @property
    def flexural_rigidity(self) -> float:
        """D = E h^3 / (12 (1 - nu^2)) [N m], eq. (3.2)."""
        return self.youngs_modulus * self.thickness**3 / (12.0 * (1.0 - self.poisson_ratio**2))

    @property
    def mass_per_area(self) -> float:
        """rho h [kg/m^2]."""
        return self.density * self.thickness

    def omega_from_lambda(self, lam: float | np.ndarray) -> float | np.ndarray:
        """omega = (lambda / a)^2 sqrt(D / (rho h)) [rad/s], from eq. (3.4)."""
        return (np.asarray(lam) / self.outer_radius) ** 2 * np.sqrt(self.flexural_rigidity / self.mass_per_area)

    def lambda_from_omega(self, omega: float) -> float:
        """Inverse of :meth:`omega_from_lambda`."""
        return self.outer_radius * np.sqrt(omega / np.sqrt(self.flexural_rigidity / self.mass_per_area))


@dataclass(frozen=True)
class PlateMode:
    """One (n, m) mode: frequency parameter and radial function coefficients.

    R(r) = A J_n(kr) + B Y_n(kr) + C e^{-k(a-r)} Ie_n(kr) + D e^{-k(r-b)} Ke_n(kr),
    with Ie, Ke the exponentially scaled modified Bessel functions, normalised so
    that the mode is mass-normalised (module docstring).
    """

    n: int
    m: int
    lam: float  # lambda = k a [-]
    omega: float  # natural frequency [rad/s]
    coeffs: tuple[float, float, float, float]
    a: float
    b: float

    @property
    def k(self) -> float:
        return self.lam / self.a

    @property
    def frequency_hz(self) -> float:
        return self.omega / (2.0 * np.pi)

    def radial(self, r: np.ndarray | float, derivative: int = 0) -> np.ndarray:
        """R(r) (derivative=0) or dR/dr (derivative=1) [1/sqrt(kg), per m for d/dr]."""
        return _radial(self.n, self.k, self.a, self.b, self.coeffs, np.asarray(r, float), derivative)


def _basis(n: int, k: float, a: float, b: float, r: np.ndarray, derivative: int) -> np.ndarray:
    """Scaled Bessel basis and its r-derivatives, shape (4, len(r)).

    derivative: 0 -> value, 1 -> d/dr, 2 -> d2/dr2, 3 -> d/dr (del^2 W) contribution
    handled by the caller. Uses I_n -> e^{-k(a-r)} ive, K_n -> e^{-k(r-b)} kve.
    """
    x = k * r
    ei = np.exp(-k * (a - r))
    ek = np.exp(-k * (r - b))
    if derivative == 0:
        return np.array([special.jv(n, x), special.yv(n, x), special.ive(n, x) * ei, special.kve(n, x) * ek])
    if derivative == 1:
        return k * np.array(
            [
                special.jvp(n, x, 1),
                special.yvp(n, x, 1),
                special.ivp(n, x, 1) * np.exp(-x) * ei,
                special.kvp(n, x, 1) * np.exp(x) * ek,
            ]
        )
    if derivative == 2:
        return k**2 * np.array(
            [
                special.jvp(n, x, 2),
                special.yvp(n, x, 2),
                special.ivp(n, x, 2) * np.exp(-x) * ei,
                special.kvp(n, x, 2) * np.exp(x) * ek,
            ]
        )
    raise ValueError("derivative must be 0, 1 or 2")


def _radial(n, k, a, b, coeffs, r, derivative):
    return np.tensordot(np.asarray(coeffs), _basis(n, k, a, b, np.atleast_1d(r), derivative), 1).reshape(np.shape(r))


def _bc_matrices(plate: AnnularPlate, n: int, lams: np.ndarray) -> np.ndarray:
    """Boundary-condition matrices (clamped at the bore, free at the rim), shape (G, 4, 4),
    at the G values ``lams`` of lambda = k a at once (the frequency scan evaluates them
    together; elementwise the same operations as one at a time)."""
    a, b, nu = plate.outer_radius, plate.inner_radius, plate.poisson_ratio
    k = np.asarray(lams, float) / a
    rb = np.full(k.shape, b)
    ra = np.full(k.shape, a)
    w_b = _basis(n, k, a, b, rb, 0)
    d_b = _basis(n, k, a, b, rb, 1)
    w_a = _basis(n, k, a, b, ra, 0)
    d_a = _basis(n, k, a, b, ra, 1)
    dd_a = _basis(n, k, a, b, ra, 2)
    # del^2 of each basis function: -k^2 for J, Y and +k^2 for I, K; so
    # (del^2 W)' = k^2 * (-J', -Y', +I', +K') (with the same scaling).
    sign = np.array([-1.0, -1.0, 1.0, 1.0])[:, None]
    lap_d_a = k**2 * sign * d_a
    moment = dd_a + nu * (d_a / a - n**2 * w_a / a**2)
    shear = lap_d_a - (1.0 - nu) * n**2 * (d_a - w_a / a) / a**2
    # scale rows to comparable magnitude (k^-1 per derivative)
    return np.moveaxis(np.array([w_b, d_b / k, moment / k**2, shear / k**3]), -1, 0)


def _bc_matrix(plate: AnnularPlate, n: int, lam: float) -> np.ndarray:
    return np.ascontiguousarray(_bc_matrices(plate, n, np.array([lam]))[0])


def _det(plate: AnnularPlate, n: int, lam: float) -> float:
    return float(np.linalg.det(_bc_matrix(plate, n, lam)))


def _dets(plate: AnnularPlate, n: int, lams: np.ndarray) -> np.ndarray:
    """The frequency determinant at each of ``lams`` (the scan of :func:`plate_modes`)."""
    return np.linalg.det(_bc_matrices(plate, n, lams))


def _coefficients(plate: AnnularPlate, n: int, lam: float) -> np.ndarray:
    mat = _bc_matrix(plate, n, lam)
    scale = np.linalg.norm(mat, axis=0)  # Y_n, K_n grow like (kb)^-n near the bore
    _, s, vt = np.linalg.svd(mat / scale)
    c = vt[-1] / scale
    if s[-1] > 1e-6 * s[0]:
        raise RuntimeError(f"plate mode n={n}, lambda={lam}: no null vector (s_min/s_max={s[-1] / s[0]:.2e})")
    return c


def _normalise(plate: AnnularPlate, n: int, lam: float, c: np.ndarray) -> np.ndarray:
    a, b = plate.outer_radius, plate.inner_radius
    x, w = np.polynomial.legendre.leggauss(160)
    r = 0.5 * (a - b) * x + 0.5 * (a + b)
    wr = 0.5 * (a - b) * w
    R = _radial(n, lam / a, a, b, c, r, 0)
    cn = 2.0 * np.pi if n == 0 else np.pi
    mass = plate.mass_per_area * cn * np.sum(wr * R**2 * r)
    c = c / np.sqrt(mass)
    # sign convention: R(a) > 0 (rim moves with the generalised coordinate)
    if _radial(n, lam / a, a, b, c, np.array([a]), 0)[0] < 0:
        c = -c
    return c


@functools.lru_cache(maxsize=16)  # the same plate is built by the FMUs, the master and the linearization
def plate_modes(plate: AnnularPlate, max_frequency: float, *, dlam: float = 0.02) -> tuple[PlateMode, ...]:
    """All (n, m) modes of ``plate`` with natural frequency <= ``max_frequency`` [Hz].

    For each n the frequency equation is scanned in lambda = k a with step ``dlam``
    (sign changes of the determinant) and each root refined with Brent's method.
    m counts the roots of each n in ascending order (m = number of nodal circles for
    this clamped-free plate). Returned sorted by frequency.

    Parameters
    ----------
    plate : AnnularPlate
        The clamped-free annular Kirchhoff plate (eqs. 3.1-3.4).
    max_frequency : float
        Highest natural frequency kept [Hz].
    dlam : float
        Scan step in lambda = k a [-].

    Returns
    -------
    tuple of PlateMode
        The modes (n, m, lambda, omega [rad/s], coefficients), sorted by frequency.

    Raises
    ------
    ParameterError
        ``max_frequency`` out of range or below the lowest mode, too many modes, or a bore that
        gives spurious roots.
    """
    PLATE_MODES_PARAMS.check("max_frequency", max_frequency)
    _check_mode_count(plate, max_frequency)
    lam_max = plate.lambda_from_omega(2.0 * np.pi * max_frequency)
    modes: list[PlateMode] = []
    n = 0
    while True:
        if n > 2 * lam_max + 10:  # lambda_(n,0) > n: a root this high is spurious
            raise ParameterError(
                "disc.inner_radius",
                plate.inner_radius,
                f"the frequency equation has spurious roots at n = {n} for this bore; a wider bore is needed",
            )
        grid = np.arange(0.05, lam_max + dlam, dlam)
        vals = _dets(plate, n, grid)
        roots = []
        for i in np.nonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)[0]:
            root = optimize.brentq(lambda x, n=n: _det(plate, n, x), grid[i], grid[i + 1], xtol=1e-13)
            if root <= lam_max:
                roots.append(root)
        if not roots and n >= 1:
            break  # the fundamental of each n >= 1 rises with n (n = 1 lies below n = 0)
        for m, lam in enumerate(roots):
            c = _normalise(plate, n, lam, _coefficients(plate, n, lam))
            modes.append(
                PlateMode(
                    n=n,
                    m=m,
                    lam=float(lam),
                    omega=float(plate.omega_from_lambda(lam)),
                    coeffs=tuple(float(v) for v in c),
                    a=plate.outer_radius,
                    b=plate.inner_radius,
                )
            )
        n += 1
    if not modes:
        low = _lowest_frequency(plate)
        raise ParameterError(
            "disc.max_frequency",
            max_frequency,
            f"no plate mode lies at or below it; must lie in [{low:.6g}, "
            f"{_frequency_for_count(plate, MAX_MODES):.6g}] Hz (lowest mode {low:.6g} Hz)",
        )
    modes.sort(key=lambda md: (md.omega, md.n))
    return tuple(modes)


def estimated_mode_count(plate: AnnularPlate, max_frequency: float) -> float:
    """Modes (a cos and a sin per n >= 1) below ``max_frequency`` [Hz], estimated before the root
    search: N ~ (1 - (b/a)^2) lambda^2 / 4 + 2 lambda (Weyl's area term of the plate, eq. 3.4,
    plus an edge term; 43 against 31 modes at 20 kHz for the default disc, an upper estimate).

    Parameters
    ----------
    plate : AnnularPlate
        The plate.
    max_frequency : float
        Highest natural frequency [Hz].

    Returns
    -------
    float
        Estimated number of modes (inf if it overflows).
    """
    with np.errstate(all="ignore"):
        lam = float(plate.lambda_from_omega(2.0 * np.pi * max_frequency))
        ratio = plate.inner_radius / plate.outer_radius
        count = (1.0 - ratio**2) * lam**2 / 4.0 + 2.0 * lam
    return count if np.isfinite(count) else np.inf


def _frequency_for_count(plate: AnnularPlate, count: float) -> float:
    """Frequency [Hz] at which :func:`estimated_mode_count` reaches ``count``."""
    c = 1.0 - (plate.inner_radius / plate.outer_radius) ** 2
    lam = (-2.0 + np.sqrt(4.0 + c * count)) / (c / 2.0)
    return float(plate.omega_from_lambda(lam)) / (2.0 * np.pi)


def _check_mode_count(plate: AnnularPlate, max_frequency: float) -> None:
    """Refuse a plate and max_frequency that would need more than MAX_MODES modes."""
    count = estimated_mode_count(plate, max_frequency)
    if count > MAX_MODES:
        need = f"{count:.3g}" if np.isfinite(count) else "more than 1e308"
        raise ParameterError(
            "disc.max_frequency",
            max_frequency,
            f"this plate would need about {need} modes below it, more than the cap of "
            f"{MAX_MODES}; must be <= {_frequency_for_count(plate, MAX_MODES):.6g} Hz "
            f"(or a stiffer, thicker or smaller disc)",
        )


def _lowest_frequency(plate: AnnularPlate, dlam: float = 0.02) -> float:
    """Frequency [Hz] of the plate's lowest mode (the first root over n = 0..3; error messages)."""
    for top in (4.0, 16.0, 64.0):
        grid = np.arange(0.05, top, dlam)
        roots = []
        for n in range(4):
            vals = _dets(plate, n, grid)
            hit = np.nonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)[0]
            if hit.size:
                roots.append(optimize.brentq(lambda x, n=n: _det(plate, n, x), grid[hit[0]], grid[hit[0] + 1]))
        if roots:
            return float(plate.omega_from_lambda(min(roots))) / (2.0 * np.pi)
    return float("nan")
