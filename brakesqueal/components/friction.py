"""Friction laws mu(V) of the normalised relative velocity V = V_rel / V0.

V_rel is the sliding velocity of the disc surface relative to the pin (positive in
the disc's direction of motion) and V0 the disc surface speed at the contact
(thesis Sec. 5.2.2). Every law is odd in V (friction reverses with the sliding
direction, except :class:`ConstantFriction`, which is Amontons' law of the linear
model, valid only while V > 0) and provides its derivative d mu / dV for the
Jacobian of the implicit integrators.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize

from ..errors import ParameterError, check_positive
from ..schema import Param, ParamTable

__all__ = [
    "FrictionLaw",
    "ConstantFriction",
    "SmoothCoulombFriction",
    "StribeckFriction",
    "PilipchukIbrahimFriction",
    "ThesisFriction",
    "FRICTION_LAWS",
    "make_friction_law",
    "check_law",
    "MU_MAX",
    "STATIC_COEFFICIENT",
    "FRICTION_PARAMS",
]

# stated range of every friction coefficient and of the law's mu(V): clean metals in
# vacuum reach mu ~ 5; 10 is the scope guard
MU_MAX = 10.0
# shape parameters (velocities, exponents, smoothing, alpha, beta, eta): finite and within
# 1e-30..1e30 of the normalised velocity's scale, so that mu(V) stays finite in double precision
SHAPE_RANGE = (1e-30, 1e30)


_MU_SOURCE = "MU_MAX: clean metals in vacuum reach mu ~ 5 (scope guard)"
_SHAPE_SOURCE = "SHAPE_RANGE: mu(V) stays finite in double precision"


def _coef(name: str, default: float, doc: str) -> Param:
    """A friction coefficient: in [0, MU_MAX]."""
    return Param(name, default, "-", 0.0, MU_MAX, doc=doc, sign="nonnegative", source=_MU_SOURCE)


def _shape_param(name: str, default: float, doc: str, *, zero: bool = False) -> Param:
    """A shape parameter: in SHAPE_RANGE (``zero``: 0 allowed too)."""
    if zero:
        return Param(name, default, "-", 0.0, SHAPE_RANGE[1], doc=doc, sign="nonnegative", source=_SHAPE_SOURCE)
    return Param(name, default, "-", *SHAPE_RANGE, doc=doc, sign="positive", source=_SHAPE_SOURCE)


def _law(*params: Param) -> ParamTable:
    return ParamTable("contact.friction", params)


# each law's parameters (defaults: Stribeck and Pilipchuk-Ibrahim typical values of thesis Ch. 1;
# thesis: the coefficients of Fig. 5.3-5.4, which give mu_s ~ 0.2); V is the normalised velocity
_MUD = "Dynamic friction coefficient mu_d"
_MUS = "Static friction coefficient mu_s"
FRICTION_PARAMS = {
    "constant": _law(_coef("coefficient", 0.15, "Friction coefficient mu0")),
    "smoothed_coulomb": _law(
        _coef("dynamic_coefficient", 0.15, _MUD),
        _shape_param("smoothing", 1e-3, "V over which sgn(V) is smoothed (tanh)"),
    ),
    "stribeck": _law(
        _coef("static_coefficient", 0.2, _MUS),
        _coef("dynamic_coefficient", 0.15, _MUD),
        _shape_param("stribeck_velocity", 0.05, "Stribeck velocity v_s (normalised)"),
        Param("exponent", 2.0, "-", 0.0, 100.0, lo_open=True, doc="Stribeck exponent delta", source="scope guard"),
        _coef("viscous_coefficient", 0.0, "Viscous coefficient mu_v"),
        _shape_param("smoothing", 1e-3, "V over which sgn(V) is smoothed (tanh)"),
    ),
    "pilipchuk_ibrahim": _law(
        _coef("static_coefficient", 0.2, _MUS),
        _coef("dynamic_coefficient", 0.15, _MUD),
        _shape_param("alpha", 100.0, "Decay rate alpha of the static excess"),
        _shape_param("beta", 1000.0, "Steepness beta of tanh(beta V)"),
    ),
    "thesis": _law(
        _shape_param("a1", 0.023, "Coefficient a1 of eq. (5.5)", zero=True),
        _shape_param("alpha", 100.0, "Coefficient alpha of eq. (5.5)", zero=True),
        _shape_param("beta", 1e-4, "Coefficient beta of eq. (5.5)"),
        _shape_param("eta", 1000.0, "Coefficient eta of the arctan term"),
        _coef("dynamic_coefficient", 0.15, _MUD),
    ),
}
# ThesisFriction.from_static: the peak of mu(V)
_PEAK = _shape_param("peak_velocity", None, "V at the peak of mu (with static_coefficient)")


def _coefficient(name: str, value) -> float:
    return _coef(name, None, "").check(value, name)


def _shape(name: str, value, *, zero: bool = False) -> float:
    return _shape_param(name, None, "", zero=zero).check(value, name)


# mu_s of the thesis' friction law (Fig. 5.4: the peak of eq. (5.5) with the Fig. 5.3
# coefficients, 0.2001); the default target of ThesisFriction.from_static
STATIC_COEFFICIENT = 0.2


class FrictionLaw:
    """Interface: ``mu(V)`` and ``dmu(V)``, vectorised over numpy arrays."""

    name = "abstract"

    def mu(self, v: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError

    def dmu(self, v: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError

    def peak(self) -> tuple[float, float]:
        """(V at the maximum of mu on V > 0, mu there), found numerically."""
        grid = np.logspace(-8, 3, 4000)
        i = int(np.argmax(self.mu(grid)))
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
        res = optimize.minimize_scalar(
            lambda x: -float(self.mu(np.array(x))), bounds=(lo, hi), method="bounded", options={"xatol": 1e-14 * hi}
        )
        return float(res.x), float(self.mu(np.array(res.x)))


@dataclass(frozen=True)
class ConstantFriction(FrictionLaw):
    """mu = mu0 (Amontons, thesis Ch. 4; assumes sliding in one direction, V > 0)."""

    coefficient: float = FRICTION_PARAMS["constant"].default("coefficient")
    name = "constant"

    def __post_init__(self):
        FRICTION_PARAMS["constant"].check_fields(self)

    def mu(self, v):
        return np.full_like(np.asarray(v, float), self.coefficient)

    def dmu(self, v):
        return np.zeros_like(np.asarray(v, float))


@dataclass(frozen=True)
class SmoothCoulombFriction(FrictionLaw):
    """mu = mu_d tanh(V / eps): Coulomb's law with the sign function smoothed over eps."""

    dynamic_coefficient: float = FRICTION_PARAMS["smoothed_coulomb"].default("dynamic_coefficient")
    smoothing: float = FRICTION_PARAMS["smoothed_coulomb"].default("smoothing")
    name = "smoothed_coulomb"

    def __post_init__(self):
        FRICTION_PARAMS["smoothed_coulomb"].check_fields(self)

    def mu(self, v):
        return self.dynamic_coefficient * np.tanh(np.asarray(v, float) / self.smoothing)

    def dmu(self, v):
        return self.dynamic_coefficient / self.smoothing * _sech(np.asarray(v, float) / self.smoothing) ** 2


@dataclass(frozen=True)
class StribeckFriction(FrictionLaw):
    """Eq. (1.5): mu = [mu_d + (mu_s - mu_d) exp(-(|V|/v_s)^delta)] sgn(V) + mu_v V.

    sgn(V) is smoothed to tanh(V / smoothing) so that the equations stay ODEs
    (the discontinuous law is a differential inclusion, thesis Sec. 5.1).
    """

    static_coefficient: float = FRICTION_PARAMS["stribeck"].default("static_coefficient")
    dynamic_coefficient: float = FRICTION_PARAMS["stribeck"].default("dynamic_coefficient")
    stribeck_velocity: float = FRICTION_PARAMS["stribeck"].default("stribeck_velocity")
    exponent: float = FRICTION_PARAMS["stribeck"].default("exponent")
    viscous_coefficient: float = FRICTION_PARAMS["stribeck"].default("viscous_coefficient")
    smoothing: float = FRICTION_PARAMS["stribeck"].default("smoothing")
    name = "stribeck"

    def __post_init__(self):
        FRICTION_PARAMS["stribeck"].check_fields(self)

    def _parts(self, v):
        v = np.asarray(v, float)
        a = np.abs(v) / self.stribeck_velocity
        e = np.exp(-(a**self.exponent))
        g = self.dynamic_coefficient + (self.static_coefficient - self.dynamic_coefficient) * e
        s = np.tanh(v / self.smoothing)
        return v, a, e, g, s

    def mu(self, v):
        v, _, _, g, s = self._parts(v)
        return g * s + self.viscous_coefficient * v

    def dmu(self, v):
        v, a, e, g, s = self._parts(v)
        with np.errstate(divide="ignore", invalid="ignore"):
            dg = np.where(
                a > 0,
                -(self.static_coefficient - self.dynamic_coefficient)
                * e
                * self.exponent
                * a ** (self.exponent - 1.0)
                * np.sign(v)
                / self.stribeck_velocity,
                0.0,
            )
        ds = (1.0 - s**2) / self.smoothing
        return dg * s + g * ds + self.viscous_coefficient


@dataclass(frozen=True)
class PilipchukIbrahimFriction(FrictionLaw):
    """Eq. (1.6): mu = [mu_d + (mu_s - mu_d) / cosh(alpha V)] tanh(beta V)."""

    static_coefficient: float = FRICTION_PARAMS["pilipchuk_ibrahim"].default("static_coefficient")
    dynamic_coefficient: float = FRICTION_PARAMS["pilipchuk_ibrahim"].default("dynamic_coefficient")
    alpha: float = FRICTION_PARAMS["pilipchuk_ibrahim"].default("alpha")
    beta: float = FRICTION_PARAMS["pilipchuk_ibrahim"].default("beta")
    name = "pilipchuk_ibrahim"

    def __post_init__(self):
        FRICTION_PARAMS["pilipchuk_ibrahim"].check_fields(self)

    def mu(self, v):
        v = np.asarray(v, float)
        return (
            self.dynamic_coefficient + (self.static_coefficient - self.dynamic_coefficient) * _sech(self.alpha * v)
        ) * np.tanh(self.beta * v)

    def dmu(self, v):
        v = np.asarray(v, float)
        d = self.static_coefficient - self.dynamic_coefficient
        g = self.dynamic_coefficient + d * _sech(self.alpha * v)
        dg = -d * self.alpha * np.tanh(self.alpha * v) * _sech(self.alpha * v)
        t = np.tanh(self.beta * v)
        return dg * t + g * self.beta * (1.0 - t**2)


@dataclass(frozen=True)
class ThesisFriction(FrictionLaw):
    """Eq. (5.5): mu = a1 V / (V^4 + alpha V^2 + beta) + (2 mu_d / pi) arctan(eta V).

    Defaults are the coefficients of thesis Fig. 5.3-5.4 (a1 = 0.023, alpha = 100,
    beta = 1e-4, eta = 1000, mu_d = 0.15), which give mu_s ~ 0.2.
    """

    a1: float = FRICTION_PARAMS["thesis"].default("a1")
    alpha: float = FRICTION_PARAMS["thesis"].default("alpha")
    beta: float = FRICTION_PARAMS["thesis"].default("beta")
    eta: float = FRICTION_PARAMS["thesis"].default("eta")
    dynamic_coefficient: float = FRICTION_PARAMS["thesis"].default("dynamic_coefficient")
    name = "thesis"

    def __post_init__(self):
        FRICTION_PARAMS["thesis"].check_fields(self)

    def mu(self, v):
        v = np.asarray(v, float)
        return self.a1 * v / (
            v**4 + self.alpha * v**2 + self.beta
        ) + 2.0 * self.dynamic_coefficient / np.pi * np.arctan(self.eta * v)

    def dmu(self, v):
        v = np.asarray(v, float)
        den = v**4 + self.alpha * v**2 + self.beta
        d1 = self.a1 * (den - v * (4.0 * v**3 + 2.0 * self.alpha * v)) / den**2
        return d1 + 2.0 * self.dynamic_coefficient / np.pi * self.eta / (1.0 + (self.eta * v) ** 2)

    @classmethod
    def from_static(
        cls,
        static_coefficient: float,
        dynamic_coefficient: float,
        peak_velocity: float,
        alpha: float | None = None,
        eta: float | None = None,
    ) -> "ThesisFriction":
        """Coefficients (a1, beta) such that max mu = mu_s at V = ``peak_velocity``.

        ``alpha`` is kept (default: the law's default) and ``eta`` defaults to 1 / peak_velocity (as in Fig. 5.3:
        peak near V = 1e-3, eta = 1000). Two conditions, mu(Vp) = mu_s and
        mu'(Vp) = 0, fix a1 and beta; solved with Newton's method in log space.
        """
        mus = check_positive("contact.friction.static_coefficient", static_coefficient)
        _coefficient("contact.friction.static_coefficient", static_coefficient)
        mud = _coefficient("contact.friction.dynamic_coefficient", dynamic_coefficient)
        vp = _PEAK.check(peak_velocity, "contact.friction.peak_velocity")
        alpha = _shape("contact.friction.alpha", cls.alpha if alpha is None else alpha, zero=True)
        eta = 1.0 / vp if eta is None else _shape("contact.friction.eta", eta)
        base = 2.0 * mud / np.pi * np.arctan(eta * vp)
        if mus <= base:
            raise ParameterError(
                "contact.friction.static_coefficient",
                static_coefficient,
                f"must exceed the arctan term at the peak, {base:.4g} (mu_d = {mud:g}, eta V_peak = {eta * vp:g})",
            )

        def resid(p):
            law = cls(a1=np.exp(p[0]), alpha=alpha, beta=np.exp(p[1]), eta=eta, dynamic_coefficient=mud)
            return [law.mu(np.array(vp)) / mus - 1.0, law.dmu(np.array(vp)) * vp / mus]

        # first guess from the first term alone: peak at sqrt(beta/alpha), height a1/(2 sqrt(alpha beta))
        beta0 = max(alpha, 1e-6) * vp**2
        a10 = (mus - base) * 2.0 * np.sqrt(max(alpha, 1e-6) * beta0)
        sol = optimize.root(resid, np.log([a10, beta0]), method="hybr", options={"xtol": 1e-13})
        if np.max(np.abs(resid(sol.x))) > 1e-9:
            raise ParameterError(
                "contact.friction.peak_velocity",
                peak_velocity,
                f"no (a1, beta) reach mu_s = {mus:g} at this V (solver: {sol.message})",
            )
        return cls(
            a1=float(np.exp(sol.x[0])), alpha=alpha, beta=float(np.exp(sol.x[1])), eta=eta, dynamic_coefficient=mud
        )


def _sech(x):
    """1 / cosh(x) without overflow for large |x|."""
    e = np.exp(-np.abs(x))
    return 2.0 * e / (1.0 + e * e)


FRICTION_LAWS = {
    "constant": ConstantFriction,
    "smoothed_coulomb": SmoothCoulombFriction,
    "stribeck": StribeckFriction,
    "pilipchuk_ibrahim": PilipchukIbrahimFriction,
    "thesis": ThesisFriction,
}


def make_friction_law(name: str, **params) -> FrictionLaw:
    """Build a law by name (FRICTION_LAWS: "constant", "smoothed_coulomb", "stribeck",
    "pilipchuk_ibrahim", "thesis" eq. 5.5) with keyword parameters, checked by :func:`check_law`.

    Parameters
    ----------
    name : str
        The law's name, a key of FRICTION_LAWS.
    **params
        The law's parameters (its dataclass fields, e.g. ``mu_d`` [-]).

    Returns
    -------
    FrictionLaw
        The law.

    Raises
    ------
    ParameterError
        An unknown name or parameter, or a law whose mu leaves [-MU_MAX, MU_MAX].
    """
    if name not in FRICTION_LAWS:
        raise ParameterError(
            "contact.friction_law", name, "must be one of " + ", ".join(repr(k) for k in FRICTION_LAWS)
        )
    cls = FRICTION_LAWS[name]
    fields = set(cls.__dataclass_fields__)
    unknown = sorted(set(params) - fields)
    if unknown:
        raise ParameterError(
            f"contact.friction.{unknown[0]}",
            params[unknown[0]],
            f"is not a parameter of friction law {name!r}; allowed: {', '.join(sorted(fields))}",
        )
    return check_law(cls(**params))


def check_law(law: FrictionLaw) -> FrictionLaw:
    """Refuse a law whose mu(V) leaves [-MU_MAX, MU_MAX] (or is not finite) for |V| <= 10,
    the normalised speeds of a run (V ~ 1 sliding, V -> 0 sticking), checked on 1000
    log-spaced |V| from 1e-8 to 10 of both signs.

    Parameters
    ----------
    law : FrictionLaw
        The law to check.

    Returns
    -------
    FrictionLaw
        ``law`` itself.

    Raises
    ------
    ParameterError
        |mu(V)| above MU_MAX or not finite on that grid.
    """
    grid = np.logspace(-8, 1, 1000)
    with np.errstate(all="ignore"):
        mu = np.concatenate([law.mu(grid), law.mu(-grid)])
    worst = float(np.max(np.abs(mu))) if np.all(np.isfinite(mu)) else np.inf
    if not worst <= MU_MAX:
        raise ParameterError(
            "contact.friction_law",
            law.name,
            f"with these parameters |mu(V)| reaches {worst:.3g} for |V| <= 10; "
            f"a friction coefficient must lie in [0, {MU_MAX:g}]",
        )
    return law
