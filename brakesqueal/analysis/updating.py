"""Model updating of the linear pin-on-disc model at rest (thesis Sec. 7.2-7.3) by weighted
least squares with finite-difference sensitivities.

Model (disc at rest, mu = 0, eq. 4.18 with the contact in affine form):
    M q'' + (C0 + c_n Gw + c_t H) q' + (K0(p) + k_n Gw + k_t H) q = 0,
K0(p): the disc's modal stiffness omega_j^2 times E / E_ref (``disc.youngs_modulus``; exact
for the Kirchhoff plate, omega ~ sqrt(E)) and times a factor per nodal-diameter family
(``disc.family_n<N>``), the pin's modal stiffness times a factor per bending family
(``pin.bending_y_scale``, ``pin.bending_z_scale``: a stand-in for the clamp stiffness, whose
springs are calibrated inside the beam model), and k_n, k_t, c_n, c_t per unit length
(``contact.kn`` ...). Parameters are fitted in log form (positive by construction).

Residuals per target mode k (measured f_k, zeta_k with relative standard deviations
sigma_f, sigma_z): r = [(f_model / f_k - 1) / sigma_f, (zeta_model / zeta_k - 1) / sigma_z].
Sensitivities J = dr / d ln p by central differences (relative step 1e-4); the solution by
Levenberg-Marquardt (scipy ``least_squares``); the parameter covariance of ln p is
(J^T J)^-1 (standardised residuals: the stated sigmas are the measurement uncertainty),
reported with and without the a-posteriori factor chi^2 / (m - n). Model modes are paired
with the targets by the share of a named coordinate ("(2,0)c", "pin bending_y 2") in the
eigenvector, else by the nearest natural frequency; MAC against measured shapes at the
FRF points where given.

Convergence (:func:`_solve`). A bounded trust-region fit (TRF) keeps its iterates strictly
inside the bounds, so where the optimum lies on a bound (e.g. the contact-law exponent
p_t = 1 of :mod:`.updating_law`, whose cost gradient still points out of the box) it creeps
towards the bound and stops at its evaluation limit, short of it by a round-off-dependent
amount; everything fitted after it inherits that. The rule: after TRF, a parameter within
1e-3 (in ln p) of a bound whose cost gradient J^T r points out of the box is held exactly
on the bound (the Karush-Kuhn-Tucker point of the bounded problem: the gradient there is
the bound's multiplier), and the remaining parameters are converged by unbounded
Levenberg-Marquardt (MINPACK, tolerances 1e-15; TRF with the bounds if that leaves the
box). ``UpdateResult.extra["held_at_bound"]`` names the held parameters; they are not
estimated: standard deviation and correlations NaN, the covariance of the others from
their own columns of J.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from .._linalg import first_order, mac
from ..assembly.pin_on_disc import PinOnDisc
from ..errors import ParameterError, check_positive
from .affine import AffineContactModel
from .frf import force_distribution

__all__ = ["TargetMode", "UpdatingModel", "UpdateResult", "model_modes", "update"]

_CONTACT = {
    "contact.kn": "normal_stiffness_per_length",
    "contact.kt": "tangential_stiffness_per_length",
    "contact.cn": "normal_damping_per_length",
    "contact.ct": "tangential_damping_per_length",
}
_FAMILY = re.compile(r"^disc\.family_n(\d+)$")


@dataclass(frozen=True)
class TargetMode:
    """A measured mode: natural frequency [Hz], damping ratio (None: not fitted), the model
    coordinate that dominates it (e.g. "(2,0)c"; empty: nearest frequency) and optionally
    its shape at the model's response points (complex, any scaling)."""

    frequency_hz: float
    damping_ratio: float | None = None
    coordinate: str = ""
    shape: tuple = ()
    name: str = ""


class UpdatingModel:
    """The model of the module docstring for a :class:`PinOnDisc` at rest; ``responses``:
    FrfPoints at which shapes are compared; ``e_ref``: the modulus the disc was built with."""

    def __init__(self, system: PinOnDisc, responses=(), e_ref: float = 200e9):
        self.system = system
        aff = AffineContactModel.from_system(system, 0.0)
        self.M, self.C0, self.K0 = aff.mass, aff.damping, aff.stiffness
        Wn, Vt = aff.shapes(aff.parameters["inclination_deg"], aff.location)
        self.Gw, _, self.H = aff.basis(Wn, Vt)
        self.labels = tuple(aff.dof_labels)
        self.nominal = {k: float(aff.parameters[v]) for k, v in _CONTACT.items()}
        self.nominal["disc.youngs_modulus"] = float(check_positive("e_ref", e_ref, "Pa"))
        self.e_ref = float(e_ref)
        nd = system.nd
        self.disc_n = np.asarray(system.disc.n)
        self.disc_index = np.arange(nd)
        self.pin_family = np.array(system.pin.family)
        self.nd = nd
        self.D = np.vstack([force_distribution(system, p) for p in responses]) if responses else np.zeros((0, system.n))

    def check(self, name: str) -> None:
        if name in _CONTACT or name == "disc.youngs_modulus" or name in ("pin.bending_y_scale", "pin.bending_z_scale"):
            return
        m = _FAMILY.match(name)
        if m and int(m.group(1)) in set(self.disc_n.tolist()):
            return
        raise ParameterError(
            "updating.parameters",
            name,
            "must be disc.youngs_modulus, disc.family_n<N> (N a "
            "nodal-diameter count of the disc), pin.bending_y_scale, pin.bending_z_scale, "
            "contact.kn, contact.kt, contact.cn or contact.ct",
        )

    def matrices(self, values: dict):
        """(M, C, K) at parameter ``values`` (missing keys: the nominal model)."""
        scale = np.ones(self.M.shape[0])
        scale[: self.nd] *= values.get("disc.youngs_modulus", self.e_ref) / self.e_ref
        for key, v in values.items():
            m = _FAMILY.match(key)
            if m:
                scale[: self.nd][self.disc_n == int(m.group(1))] *= v
        for fam in ("bending_y", "bending_z"):
            key = f"pin.{fam}_scale"
            if key in values:
                scale[self.nd :][self.pin_family == fam] *= values[key]
        s = np.sqrt(scale)
        K = s[:, None] * self.K0 * s[None, :]
        p = {k: values.get(k, self.nominal[k]) for k in _CONTACT}
        K = K + p["contact.kn"] * self.Gw + p["contact.kt"] * self.H
        C = self.C0 + p["contact.cn"] * self.Gw + p["contact.ct"] * self.H
        return self.M, C, K


def model_modes(model: UpdatingModel, values: dict):
    """(natural frequencies [Hz], damping ratios, displacement eigenvectors (n, modes),
    shapes at the response points) of the underdamped modes, by frequency.

    Parameters
    ----------
    model : UpdatingModel
        The model to update.
    values : dict
        Parameter values by name.

    Returns
    -------
    frequency_hz : ndarray
        Natural frequencies |lambda| / (2 pi) [Hz].
    damping_ratio : ndarray
        -Re(lambda) / |lambda| [-].
    vectors : ndarray, shape (n, modes)
        Displacement eigenvectors.
    shapes : ndarray
        The shapes at the response points.
    """
    M, C, K = model.matrices(values)
    lam, V = np.linalg.eig(first_order(M, C, K))
    keep = lam.imag > 1e-6 * np.abs(lam)
    lam, V = lam[keep], V[: M.shape[0], keep]
    order = np.argsort(np.abs(lam))
    lam, V = lam[order], V[:, order]
    return np.abs(lam) / (2 * np.pi), -lam.real / np.abs(lam), V, model.D @ V


def _pair(model, targets, fn, V):
    """Index of the model mode for each target (module docstring)."""
    out = []
    share = np.abs(V) ** 2 / np.sum(np.abs(V) ** 2, axis=0)
    for t in targets:
        if t.coordinate:
            hits = [i for i, lab in enumerate(model.labels) if lab in (t.coordinate, f"disc {t.coordinate}")]
            if len(hits) != 1:
                raise ParameterError(
                    "updating.targets.coordinate",
                    t.coordinate,
                    "must name one model coordinate, e.g. '(2,0)c' or 'pin bending_y 2'",
                )
            near = np.abs(fn / t.frequency_hz - 1) < 0.3
            cand = np.flatnonzero(near) if near.any() else np.arange(fn.size)
            out.append(int(cand[np.argmax(share[hits[0], cand])]))
        else:
            out.append(int(np.argmin(np.abs(fn - t.frequency_hz))))
    return out


@dataclass(frozen=True, eq=False)
class UpdateResult:
    """Updated parameters, their standard deviations (a priori and scaled by chi^2/dof),
    correlation, normalised sensitivities d ln(f or zeta) / d ln p at the solution,
    residuals (model - measured, relative), paired model modes and MAC values."""

    parameters: dict
    initial: dict
    std: dict
    std_scaled: dict
    correlation: np.ndarray
    sensitivity: np.ndarray
    residual_names: tuple
    residuals: np.ndarray
    model_frequency_hz: np.ndarray
    model_damping: np.ndarray
    mac: np.ndarray
    cost: float
    success: bool
    message: str
    extra: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {
            "parameters": self.parameters,
            "initial": self.initial,
            "std": self.std,
            "std_scaled": self.std_scaled,
            "correlation": self.correlation.tolist(),
            "sensitivity": self.sensitivity.tolist(),
            "residual_names": list(self.residual_names),
            "residuals_relative": self.residuals.tolist(),
            "model_frequency_hz": self.model_frequency_hz.tolist(),
            "model_damping": self.model_damping.tolist(),
            "mac": self.mac.tolist(),
            "cost": self.cost,
            "success": self.success,
            "message": self.message,
            **self.extra,
        }


def _evaluate(model, targets, values):
    fn, z, V, sh = model_modes(model, values)
    idx = _pair(model, targets, fn, V)
    return fn[idx], z[idx], sh[:, idx]


_AT_BOUND = 1e-3  # [ln p] distance from a bound at which the bound counts as active (module docstring)


def _solve(fun, jac, x0, lo, hi):
    """(x, success, message, held) of min ||fun(x)||^2 on lo <= x <= hi (module docstring,
    "Convergence"): bounded TRF, then every parameter within ``_AT_BOUND`` of a bound whose
    cost gradient J^T r points out of the box is held exactly on that bound (the KKT point
    of the bounded problem) and the others are converged by Levenberg-Marquardt (MINPACK)
    without bounds; if that leaves the box, by TRF with the bounds."""
    from scipy.optimize import least_squares

    sol = least_squares(
        fun, x0, jac=jac, bounds=(lo, hi), method="trf", x_scale="jac", xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=200
    )
    x = sol.x.copy()
    g = jac(x).T @ fun(x)
    at_lo, at_hi = (x - lo < _AT_BOUND) & (g > 0), (hi - x < _AT_BOUND) & (g < 0)
    x[at_lo], x[at_hi] = lo[at_lo], hi[at_hi]
    held = at_lo | at_hi
    free = ~held
    if not free.any():
        return x, True, "every parameter held at a bound", held

    def full(y):
        z = x.copy()
        z[free] = y
        return z

    def fun_free(y):
        return fun(full(y))

    def jac_free(y):
        return jac(full(y))[:, free]

    opts = dict(x_scale="jac", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=100 * (int(free.sum()) + 1))
    pol = None
    if fun_free(x[free]).size >= int(free.sum()):  # MINPACK's LM needs m >= n
        pol = least_squares(fun_free, x[free], jac=jac_free, method="lm", **opts)
    if pol is None or np.any(pol.x < lo[free]) or np.any(pol.x > hi[free]):
        pol = least_squares(
            fun_free,
            np.clip(x[free], lo[free] + 1e-12, hi[free] - 1e-12),
            jac=jac_free,
            bounds=(lo[free], hi[free]),
            method="trf",
            **opts,
        )
    x = full(pol.x)
    g = jac(x).T @ fun(x)
    wrong = (at_lo & (g < 0)) | (at_hi & (g > 0))
    msg = str(pol.message) + (f"; held at a bound: {int(held.sum())}" if held.any() else "")
    if wrong.any():
        msg += "; a held parameter's gradient now points into the box (not a KKT point)"
    return x, bool(pol.success and not wrong.any()), msg, held


def _statistics(J: np.ndarray, r: np.ndarray, w: np.ndarray, held: np.ndarray):
    """(standard deviations of ln p, correlations, chi^2, degrees of freedom, scale factor
    sqrt(chi^2 / dof)) of the fit at the weighted Jacobian ``J`` and relative residuals ``r``
    (weights ``w``); a parameter ``held`` on its bound is not estimated."""
    free = ~held  # a parameter held on its bound is not estimated: no variance, no correlation
    dof = r.size - int(free.sum())
    cov = np.full((held.size, held.size), np.nan)
    try:
        cov[np.ix_(free, free)] = np.linalg.inv(J[:, free].T @ J[:, free])
    except np.linalg.LinAlgError:
        cov[np.ix_(free, free)] = np.inf
    sd = np.sqrt(np.abs(np.diag(cov)))
    chi2 = float(np.sum((w * r) ** 2))
    factor = np.sqrt(chi2 / dof) if dof > 0 else np.nan
    ok = bool(np.all(sd[free] > 0) and np.all(np.isfinite(sd[free])))
    corr = cov / np.outer(sd, sd) if ok else np.full_like(cov, np.nan)
    return sd, corr, chi2, dof, factor


def update(
    model: UpdatingModel,
    targets,
    parameters: dict,
    *,
    sigma_frequency: float = 1e-3,
    sigma_damping: float = 0.05,
    bounds: dict | None = None,
    evaluate=None,
) -> UpdateResult:
    """Fit ``parameters`` ({name: start value}) to ``targets`` (TargetMode list) by
    least squares (module docstring). ``evaluate(values) -> (f, zeta, shapes)`` replaces
    the single-configuration model (e.g. a contact law over several loads); ``bounds``:
    {name: (low, high)} (default: positive).

    Parameters
    ----------
    model : UpdatingModel
        The model to update.
    targets : sequence of TargetMode
        Measured frequencies [Hz], damping ratios and shapes.
    parameters : dict
        Start value (> 0) of each fitted parameter.
    sigma_frequency, sigma_damping : float
        Relative standard deviations of the measured frequencies and damping ratios [-].
    bounds : dict or None
        {name: (low, high)} (None: positive).
    evaluate : callable or None
        ``evaluate(values) -> (f, zeta, shapes)`` replacing the model.

    Returns
    -------
    UpdateResult
        Fitted values, standard deviations, correlations, sensitivities, residuals and MACs.

    Raises
    ------
    ParameterError
        No parameter, an unknown one or a start value that is not > 0.
    """
    names = _checked_names(model, parameters, evaluate)
    targets = tuple(targets)
    ev = evaluate or (lambda values: _evaluate(model, targets, values))
    fm = np.array([t.frequency_hz for t in targets])
    zsel = np.array([t.damping_ratio is not None for t in targets])
    zm = np.array([t.damping_ratio if t.damping_ratio is not None else np.nan for t in targets])

    def rel(x):
        f, z, _ = ev(dict(zip(names, np.exp(x))))
        return np.concatenate([f / fm - 1, z[zsel] / zm[zsel] - 1])

    w = np.concatenate([np.full(fm.size, 1 / sigma_frequency), np.full(int(zsel.sum()), 1 / sigma_damping)])
    x0 = np.log([parameters[n] for n in names])
    lo, hi = _log_bounds(names, bounds)

    def jac(x):
        h = 1e-4
        cols = [(w * (rel(x + h * e) - rel(x - h * e))) / (2 * h) for e in np.eye(x.size)]
        return np.column_stack(cols)

    x, success, message, held = _solve(lambda x: w * rel(x), jac, np.clip(x0, lo + 1e-9, hi - 1e-9), lo, hi)
    return _update_result(names, parameters, targets, zsel, ev, (x, jac(x), rel(x), w, held), success, message)


def _update_result(names, parameters, targets, zsel, ev, fit, success, message) -> UpdateResult:
    """The :class:`UpdateResult` of :func:`update` at the solution; ``fit``: (ln p, weighted
    Jacobian, relative residuals, weights, held on a bound) there; ``ev`` the model evaluation."""
    x, J, r, w, held = fit
    sd, corr, chi2, dof, factor = _statistics(J, r, w, held)
    p = np.exp(x)
    f, z, sh = ev(dict(zip(names, p)))
    return UpdateResult(
        dict(zip(names, p.tolist())),
        dict(parameters),
        dict(zip(names, (p * sd).tolist())),
        dict(zip(names, (p * sd * factor).tolist())),
        corr,
        J / w[:, None],
        _residual_names(targets, zsel),
        r,
        f,
        z,
        _target_macs(targets, sh),
        chi2,
        success,
        message,
        {"degrees_of_freedom": dof, "chi2": chi2, "held_at_bound": [n for n, h in zip(names, held) if h]},
    )


def _checked_names(model, parameters, evaluate) -> tuple:
    """The names of the fitted ``parameters`` of :func:`update`, each known to ``model`` (unless a
    custom ``evaluate`` defines its own) with a start value > 0."""
    names = tuple(parameters)
    if not names:
        raise ParameterError("updating.parameters", parameters, "must name at least one parameter")
    for n in names:
        if evaluate is None:  # a custom evaluate defines its own parameters
            model.check(n)
        check_positive(f"updating.parameters.{n}", parameters[n])
    return names


def _log_bounds(names, bounds):
    """(low, high) of ln p of each parameter from ``bounds`` {name: (low, high)} (default (0, inf):
    a low bound <= 0 is -inf in ln p)."""
    lo = np.array(
        [
            np.log((bounds or {}).get(n, (0.0, np.inf))[0]) if (bounds or {}).get(n, (0,))[0] > 0 else -np.inf
            for n in names
        ]
    )
    hi = np.array([np.log((bounds or {}).get(n, (0.0, np.inf))[1]) for n in names])
    return lo, hi


def _residual_names(targets, zsel) -> tuple:
    """Names of the residuals: the frequency of every target, then the damping ratio of those
    with one (``zsel``)."""
    return tuple(
        [f"f {t.name or t.coordinate or k + 1}" for k, t in enumerate(targets)]
        + [f"zeta {t.name or t.coordinate or k + 1}" for k, t in enumerate(targets) if zsel[k]]
    )


def _target_macs(targets, sh) -> np.ndarray:
    """MAC of each target's measured shape with the model's shape ``sh[:, k]`` (nan without one)."""
    macs = []
    for k, t in enumerate(targets):
        macs.append(mac(np.asarray(t.shape, complex), sh[:, k]) if len(t.shape) and sh.shape[0] else np.nan)
    return np.array(macs)
