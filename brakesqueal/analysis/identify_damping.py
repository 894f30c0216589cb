"""Contact damping from the measured damping ratios (thesis Sec. 7.3, step 4 of
:mod:`brakesqueal.analysis.identify`), and the disc frequencies a model would need to match
the measured frequencies (a model-updating what-if)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from ..errors import ParameterError, check_positive, check_range
from .identify_model import DEFAULT_MODES, _problem

__all__ = ["DampingIdentification", "identify_damping", "required_disc_frequencies"]


@dataclass(frozen=True)
class DampingIdentification:
    """Result of :func:`identify_damping`. ``status``: 'match' (non-negative (c_n, c_t)
    with both damping ratios equal to the targets to rtol), 'negative' (the exact match
    needs a negative coefficient: the model's own damping already exceeds a target;
    ``unconstrained`` holds it, the returned values are the closest non-negative point)
    or 'no_match'. ``baseline_zeta``: damping ratios without contact damping;
    ``sensitivity``: d zeta / d (c_n, c_t) [m^2 / N s] at zero contact damping."""

    normal_damping_per_length: float
    tangential_damping_per_length: float
    status: str
    modes: tuple
    normal_stiffness_per_length: float
    tangential_stiffness_per_length: float
    targets_zeta: tuple
    zeta: tuple
    residuals_zeta: tuple
    frequencies_hz: tuple
    shares: tuple
    mac: tuple  # of each damped mode with the undamped mode selected by largest share
    baseline_zeta: tuple
    sensitivity: tuple
    unconstrained: tuple | None
    message: str

    @property
    def matched(self) -> bool:
        return self.status == "match"

    @property
    def cn(self) -> float:
        return self.normal_damping_per_length

    @property
    def ct(self) -> float:
        return self.tangential_damping_per_length

    def as_dict(self) -> dict:
        return {
            "status": self.status,
            "normal_damping_per_length": self.cn,
            "tangential_damping_per_length": self.ct,
            "modes": list(self.modes),
            "normal_stiffness_per_length": self.normal_stiffness_per_length,
            "tangential_stiffness_per_length": self.tangential_stiffness_per_length,
            "targets_zeta": list(self.targets_zeta),
            "zeta": list(self.zeta),
            "residuals_zeta": list(self.residuals_zeta),
            "frequencies_hz": list(self.frequencies_hz),
            "shares": list(self.shares),
            "mac": list(self.mac),
            "baseline_zeta": list(self.baseline_zeta),
            "sensitivity": [list(r) for r in self.sensitivity],
            "unconstrained": None if self.unconstrained is None else list(self.unconstrained),
            "message": self.message,
        }


def _solve(fun, J, dz, scale, c_max, rtol):
    """(c, status, unconstrained root or None) of the damping identification: the Powell
    hybrid root from the linear estimate J c = ``dz``, else bounded least squares on
    [0, c_max] (``fun``: relative residuals of c / ``scale``)."""
    unconstrained = None
    try:
        c_lin = np.linalg.solve(J, dz)
    except np.linalg.LinAlgError:
        c_lin = None
    if c_lin is not None and np.all(np.isfinite(c_lin)):
        sol = optimize.root(fun, c_lin / scale, method="hybr", options={"xtol": 1e-14})
        if np.max(np.abs(fun(sol.x))) <= rtol:
            unconstrained = sol.x * scale
    if unconstrained is not None and np.all(unconstrained >= 0) and np.all(unconstrained <= c_max):
        return unconstrained, "match", unconstrained
    x0 = np.clip(c_lin if c_lin is not None and np.all(np.isfinite(c_lin)) else np.zeros(2), 0.0, c_max) / scale
    sol = optimize.least_squares(
        fun,
        x0,
        bounds=(np.zeros(2), np.full(2, c_max) / scale),
        method="trf",
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
        max_nfev=200,
    )
    status = "negative" if unconstrained is not None and np.any(unconstrained < 0) else "no_match"
    if np.max(np.abs(fun(sol.x))) <= rtol:
        status = "match"
    return sol.x * scale, status, unconstrained


def _damping_message(status, names, c, unconstrained, ratios) -> str:
    """The message of a damping identification; ``ratios``: the model's, the target and the
    model's without contact damping (z, z_t, z0)."""
    z, z_t, z0 = ratios
    if status == "match":
        return f"c_n = {c[0]:.4g}, c_t = {c[1]:.4g} N s/m^2 match both damping ratios"
    parts = [
        f"{m}: model {100 * zm:.4f} % vs target {100 * zt:.4f} % (without contact damping {100 * zb:.4f} %)"
        for m, zm, zt, zb in zip(names, z, z_t, z0)
    ]
    if status == "negative":
        return (
            f"NO NON-NEGATIVE MATCH: the exact match needs c_n = {unconstrained[0]:.4g}, "
            f"c_t = {unconstrained[1]:.4g} N s/m^2; closest non-negative point c_n = {c[0]:.4g}, "
            f"c_t = {c[1]:.4g}: " + "; ".join(parts)
        )
    return f"NO MATCH found; closest point c_n = {c[0]:.4g}, c_t = {c[1]:.4g} N s/m^2: " + "; ".join(parts)


def identify_damping(
    system,
    kn: float,
    kt: float,
    zeta20: float,
    zeta30: float,
    *,
    modes=DEFAULT_MODES,
    c_max: float = 1e7,
    rtol: float = 1e-9,
    inclination_deg=None,
    location=None,
) -> DampingIdentification:
    """(c_n, c_t) [N s/m^2] at which the damping ratios of the two named modes of the
    damped model at (``kn``, ``kt``) equal ``zeta20``, ``zeta30`` (viscous damping ratios,
    e.g. Table 7.1's % critical / 100). Mode selection by largest share, as for the
    frequencies. zeta is nearly affine in (c_n, c_t) for light damping: a linear
    estimate from three evaluations starts a Powell hybrid root search (unconstrained);
    if that root is negative or not found, bounded least squares on [0, c_max] gives the
    closest non-negative point, flagged.

    Parameters
    ----------
    system : PinOnDisc, AffineContactModel or ContactEigenproblem
        The model.
    kn, kt : float
        Contact stiffness per length [N/m^2] (k_n > 0, k_t >= 0).
    zeta20, zeta30 : float
        Target viscous damping ratios of the two modes, in (0, 1).
    modes : tuple of str
        The two disc coordinates identified by largest share.
    c_max : float
        Upper bound of c_n, c_t in the bounded search [N s/m^2].
    rtol : float
        Largest |relative residual| of a match.
    inclination_deg, location
        Contact-line inclination [deg] and location (None: the model's).

    Returns
    -------
    DampingIdentification
        c_n, c_t [N s/m^2], status ('match', 'negative', 'no_match'), damping ratios,
        residuals and a message.

    Raises
    ------
    ParameterError
        Not two modes, or a value out of range.
    """
    z_t, kn, kt, c_max, rtol = _checked_targets(modes, kn, kt, zeta20, zeta30, c_max, rtol)
    prob = _problem(system, modes, inclination_deg, location)
    scale = np.array([1e4, 1e3])  # typical c_n, c_t [N s/m^2] (thesis Sec. 7.3)

    def zeta(c):
        return prob.damped(kn, kt, c[0], c[1])[1]

    z0 = zeta(np.zeros(2))
    J = np.column_stack(
        [(zeta(np.array([scale[0], 0.0])) - z0) / scale[0], (zeta(np.array([0.0, scale[1]])) - z0) / scale[1]]
    )

    def fun(y):
        return zeta(y * scale) / z_t - 1.0

    c, status, unconstrained = _solve(fun, J, z_t - z0, scale, c_max, rtol)
    return _damping_result(prob, kn, kt, c, status, unconstrained, z_t, z0, J)


def _damping_result(prob, kn, kt, c, status, unconstrained, z_t, z0, J) -> DampingIdentification:
    """The :class:`DampingIdentification` of the solution ``c`` (status and unconstrained root of
    :func:`_solve`), evaluated on the damped model ``prob`` at (``kn``, ``kt``)."""
    f, z, share, mac = prob.damped(kn, kt, c[0], c[1])
    names = tuple(prob.modes)
    msg = _damping_message(status, names, c, unconstrained, (z, z_t, z0)) + _shape_change_note(names, mac)
    return DampingIdentification(
        float(c[0]),
        float(c[1]),
        status,
        names,
        float(kn),
        float(kt),
        _floats(z_t),
        _floats(z),
        _floats(z - z_t),
        _floats(f),
        _floats(share),
        _floats(mac),
        _floats(z0),
        tuple(_floats(r) for r in J),
        None if unconstrained is None else _floats(unconstrained),
        msg,
    )


def _checked_targets(modes, kn, kt, zeta20, zeta30, c_max, rtol):
    """(target damping ratios, kn, kt, c_max, rtol) of :func:`identify_damping`, each checked
    (:class:`ParameterError` naming the first one out of range)."""
    if len(tuple(modes)) != 2:
        raise ParameterError("modes", modes, "must name exactly two coordinates (two unknowns c_n, c_t)")
    kn = check_positive("kn", kn, "N/m^2")
    kt = check_range("kt", kt, 0.0, math.inf, unit="N/m^2")
    z_t = np.array(
        [
            check_range("zeta20", zeta20, 0.0, 1.0, lo_open=True, hi_open=True),
            check_range("zeta30", zeta30, 0.0, 1.0, lo_open=True, hi_open=True),
        ]
    )
    return z_t, kn, kt, check_positive("c_max", c_max, "N s/m^2"), check_positive("rtol", rtol)


def _shape_change_note(names, mac) -> str:
    """The message's note on the modes whose damped shape has a MAC < 0.9 with the undamped
    mode (empty if none)."""
    low = [f"{m} (MAC {v:.2f})" for m, v in zip(names, mac) if v < 0.9]
    if not low:
        return ""
    return (
        "; the contact damping changes the shape of " + ", ".join(low) + " against the undamped mode "
        "(non-proportional damping of a closely coupled pair): zeta is far from affine in (c_n, c_t)"
    )


def _floats(values) -> tuple:
    """``values`` as a tuple of Python floats."""
    return tuple(map(float, values))


def required_disc_frequencies(
    system, kn: float, kt: float, f20: float, f30: float, *, modes=DEFAULT_MODES, inclination_deg=None, location=None
) -> dict:
    """What-if for model updating: the disc-alone natural frequencies of the two named
    coordinates (shapes unchanged, :meth:`ContactEigenproblem.with_modal_frequencies`)
    for which the combined model at the given (``kn``, ``kt``) has the frequencies
    ``f20``, ``f30`` [Hz]. Returns the model's own disc frequencies and combined
    frequencies, the required disc frequencies, the combined frequencies they give and
    whether the solve converged (``ok``, |residual| < 1e-6 Hz).

    Parameters
    ----------
    system : PinOnDisc, AffineContactModel or ContactEigenproblem
        The model.
    kn, kt : float
        Contact stiffness per length [N/m^2] (k_n > 0, k_t >= 0).
    f20, f30 : float
        Target frequencies of the combined model [Hz], > 0.
    modes : tuple of str
        The two disc coordinates.
    inclination_deg, location
        Contact-line inclination [deg] and location (None: the model's).

    Returns
    -------
    dict
        modes, kn, kt, targets_hz, model_disc_hz, model_combined_hz, required_disc_hz,
        combined_with_required_hz [Hz] and ok.

    Raises
    ------
    ParameterError
        Not two modes, or a value out of range.
    """
    if len(tuple(modes)) != 2:
        raise ParameterError("modes", modes, "must name exactly two coordinates")
    prob = _problem(system, modes, inclination_deg, location)
    kn = check_positive("kn", kn, "N/m^2")
    kt = check_range("kt", kt, 0.0, math.inf, unit="N/m^2")
    targets = np.array([check_positive("f20", f20, "Hz"), check_positive("f30", f30, "Hz")])
    j = prob.named
    own = np.sqrt(np.diag(prob.K0)[j] / np.diag(prob.M)[j]) / (2 * np.pi)

    def combined(fd):
        return prob.with_modal_frequencies(dict(zip(prob.modes, fd))).frequencies(kn, kt)

    sol = optimize.root(
        lambda y: combined(np.exp(y)) / targets - 1.0,
        np.log(own * targets / prob.frequencies(kn, kt)),
        method="hybr",
        options={"xtol": 1e-13},
    )
    fd = np.exp(sol.x)
    got = combined(fd)
    return {
        "modes": list(prob.modes),
        "kn": kn,
        "kt": kt,
        "targets_hz": targets.tolist(),
        "model_disc_hz": own.tolist(),
        "model_combined_hz": prob.frequencies(kn, kt).tolist(),
        "required_disc_hz": fd.tolist(),
        "combined_with_required_hz": got.tolist(),
        "ok": bool(np.max(np.abs(got - targets)) < 1e-6),
    }
