"""The linear pin-on-disc model in affine form, for fast parameter studies.

With S = diag(node length shares) and the contact shapes Wn, Vt, eq. (4.18) is
    K = K0 + k_n (Gw + mu Gv) + k_t H,   C = C0 + c_n (Gw + mu Gv) + c_t H,
    Gw = Wn^T S Wn,  Gv = Vt^T S Wn,  H = Vt^T S Vt;
Wn, Vt depend only on the inclination (and the contact location). The matrices come from
the one assembly of the contact (:func:`~brakesqueal.components.contact.contact_matrices`),
the basis (Gw, Gv, H) by assembling it with unit parameters. Also the names, units and
ranges of the parameters a study may vary, and their validation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..assembly.pin_on_disc import PinOnDisc
from ..components.contact import contact_matrices
from ..errors import ParameterError

__all__ = ["PARAMETERS", "ALIASES", "AffineContactModel"]

#: canonical parameter names -> (unit, lower bound, upper bound)
PARAMETERS: dict[str, tuple[str, float, float]] = {
    "friction_coefficient": ("-", 0.0, math.inf),
    "normal_stiffness_per_length": ("N/m^2", 0.0, math.inf),
    "tangential_stiffness_per_length": ("N/m^2", 0.0, math.inf),
    "normal_damping_per_length": ("N s/m^2", 0.0, math.inf),
    "tangential_damping_per_length": ("N s/m^2", 0.0, math.inf),
    "inclination_deg": ("deg", -89.0, 89.0),
}
ALIASES = {
    "mu": "friction_coefficient",
    "k_n": "normal_stiffness_per_length",
    "k_t": "tangential_stiffness_per_length",
    "c_n": "normal_damping_per_length",
    "c_t": "tangential_damping_per_length",
    "alpha": "inclination_deg",
}
_LOCATIONS = ("corner", "neutral_axis")


def _allowed() -> str:
    return ", ".join(PARAMETERS) + " (aliases " + ", ".join(f"{a}={c}" for a, c in ALIASES.items()) + ")"


def _canonical(name: Any, what: str) -> str:
    if not isinstance(name, str):
        raise ParameterError(what, name, "must be a parameter name: " + _allowed())
    key = ALIASES.get(name, name)
    if key not in PARAMETERS:
        raise ParameterError(what, name, "unknown parameter; allowed: " + _allowed())
    return key


def _check_value(name: str, value: Any) -> float:
    unit, lo, hi = PARAMETERS[name]
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(name, value, "must be a real number")
    v = float(value)
    if not math.isfinite(v):
        raise ParameterError(name, value, "must be a finite number (not nan or inf)")
    if v < lo or v > hi:
        rng = f">= {lo:g}" if hi == math.inf else f"in [{lo:g}, {hi:g}]"
        raise ParameterError(name, value, f"must be {rng} {unit}".rstrip())
    return v


def _check_axis(axis: Any, what: str) -> tuple[str, np.ndarray]:
    if not (isinstance(axis, (tuple, list)) and len(axis) == 2):
        raise ParameterError(what, axis, "must be a pair (parameter name, values); names: " + _allowed())
    name = _canonical(axis[0], f"{what}[0]")
    raw = axis[1]
    try:
        vals = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, raw, "values must be a 1-D sequence of real numbers") from None
    if vals.ndim == 0:
        vals = vals[None]
    if vals.ndim != 1 or vals.size == 0:
        raise ParameterError(name, raw, "values must be a non-empty 1-D sequence (empty range)")
    if not np.all(np.isfinite(vals)):
        bad = vals[~np.isfinite(vals)][0]
        raise ParameterError(name, float(bad), "values must be finite (not nan or inf)")
    if vals.size > 1 and not np.all(np.diff(vals) > 0):
        k = int(np.flatnonzero(np.diff(vals) <= 0)[0])
        raise ParameterError(
            name,
            [float(vals[k]), float(vals[k + 1])],
            "values must be strictly increasing (inverted or repeated range)",
        )
    for v in (vals[0], vals[-1]):
        _check_value(name, float(v))
    return name, vals


# --------------------------------------------------------------------------------------
# model
# --------------------------------------------------------------------------------------
@dataclass(eq=False)
class AffineContactModel:
    """The linear model of eq. (4.18) in affine form, independent of how it was built.

    M q'' + (C0 + C_c) q' + (K0 + K_c) q = 0, with per node h (length share s_h)
        K_c = sum_h s_h [k_n (w_h + mu v_h) w_h^T + k_t v_h v_h^T],
        C_c = sum_h s_h [c_n (w_h + mu v_h) w_h^T + c_t v_h v_h^T],
    w_h, v_h the rows of ``normal_shapes`` (Wn) and ``tangential_shapes`` (Vt).
    ``parameters`` holds the default values of the six map parameters.
    ``shape_function(alpha_deg, location) -> (Wn, Vt)`` (PinOnDisc models only) lets the
    inclination and contact location vary. Build from a system with :meth:`from_system`.
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    normal_shapes: np.ndarray
    tangential_shapes: np.ndarray
    node_length_shares: np.ndarray
    parameters: dict
    location: str = "corner"
    shape_function: Callable | None = None
    dof_labels: tuple = ()
    source: Any = None  # provenance: the PinOnDisc it was built from
    speed: float = 0.0

    def __post_init__(self):
        self.mass = np.asarray(self.mass, float)
        self.damping = np.asarray(self.damping, float)
        self.stiffness = np.asarray(self.stiffness, float)
        self.normal_shapes = np.atleast_2d(np.asarray(self.normal_shapes, float))
        self.tangential_shapes = np.atleast_2d(np.asarray(self.tangential_shapes, float))
        self.node_length_shares = np.atleast_1d(np.asarray(self.node_length_shares, float))
        n = self.mass.shape[0] if self.mass.ndim == 2 else -1
        for key, arr, shape in (
            ("mass", self.mass, (n, n)),
            ("damping", self.damping, (n, n)),
            ("stiffness", self.stiffness, (n, n)),
        ):
            if arr.ndim != 2 or arr.shape != shape or n < 1:
                raise ParameterError(f"model.{key}", arr.shape, "must be a square (n x n) matrix, same n for M, C, K")
            if not np.all(np.isfinite(arr)):
                raise ParameterError(f"model.{key}", "non-finite entries", "must be finite")
        nc = self.node_length_shares.shape[0]
        for key, arr in (("normal_shapes", self.normal_shapes), ("tangential_shapes", self.tangential_shapes)):
            if arr.shape != (nc, n):
                raise ParameterError(f"model.{key}", arr.shape, f"must be (nodes, n) = ({nc}, {n})")
            if not np.all(np.isfinite(arr)):
                raise ParameterError(f"model.{key}", "non-finite entries", "must be finite")
        if np.any(self.node_length_shares < 0) or not np.all(np.isfinite(self.node_length_shares)):
            raise ParameterError("model.node_length_shares", self.node_length_shares.tolist(), "must be finite, >= 0")
        params = {}
        for k in PARAMETERS:
            if k not in self.parameters:
                raise ParameterError("model.parameters", sorted(self.parameters), f"needs a default for {k}")
            params[k] = _check_value(k, self.parameters[k])
        self.parameters = params
        # singular mass matrix: refuse before any computation
        cond = np.linalg.cond(self.mass)
        if not np.isfinite(cond) or cond > 1e12:
            raise ParameterError(
                "mass_matrix", f"condition number {cond:.3g}", "must be non-singular (condition number <= 1e12)"
            )
        if not self.dof_labels:
            self.dof_labels = tuple(f"dof {k + 1}" for k in range(n))

    @property
    def n(self) -> int:
        return int(self.mass.shape[0])

    @classmethod
    def from_system(cls, system, speed: float = 0.0) -> "AffineContactModel":
        """Affine model of a :class:`~brakesqueal.assembly.pin_on_disc.PinOnDisc` at disc
        speed ``speed`` [rad/s] (0: eq. 4.18). The pin point shapes at the two face edges
        and the neutral axis are evaluated once (lazily) for inclination changes."""
        sp = float(speed)
        if not math.isfinite(sp):
            raise ParameterError("speed", speed, "must be a finite number [rad/s]")
        c = system.contact
        M, C0, K0 = system.structural_matrices(speed=sp)
        shares = c.length_shares(system.pin.depth)
        pin = system.pin
        cache: dict = {}

        def side(location, alpha_deg):  # eta of the contact points: side of the face, or the neutral axis
            return float(pin.contact_points(system.zeta, location, alpha_deg)[0, 1])

        cache[side(c.location, c.inclination_deg)] = (system.phi_px, system.phi_py)  # the system's own

        def shape_function(alpha_deg, location):
            key = side(location, alpha_deg)
            if key not in cache:
                cache[key] = system.pin_contact_shapes(alpha_deg, location)
            return system.contact_shapes(alpha_deg, cache[key])

        mu0 = float(c.friction.mu(np.array(1.0)))
        params = {
            "friction_coefficient": mu0,
            "normal_stiffness_per_length": c.normal_stiffness_per_length,
            "tangential_stiffness_per_length": c.tangential_stiffness_per_length,
            "normal_damping_per_length": c.normal_damping_per_length,
            "tangential_damping_per_length": c.tangential_damping_per_length,
            "inclination_deg": c.inclination_deg,
        }
        labels = tuple(f"disc {lab}" for lab in system.disc.labels) + tuple(f"pin {lab}" for lab in pin.labels)
        return cls(M, C0, K0, system.Wn, system.Vt, shares, params, c.location, shape_function, labels, system, sp)

    def shapes(self, alpha_deg: float, location: str):
        """(Wn, Vt) at inclination ``alpha_deg`` and contact ``location``."""
        if self.shape_function is None:
            for name, value, own in (
                ("inclination_deg", alpha_deg, self.parameters["inclination_deg"]),
                ("location", location, self.location),
            ):
                if value != own:
                    raise ParameterError(
                        name,
                        value,
                        f"this model has fixed contact shapes (at {own!r}); build "
                        "it from a PinOnDisc to vary the inclination or the contact location",
                    )
            return self.normal_shapes, self.tangential_shapes
        return self.shape_function(alpha_deg, location)

    def matrices(self, values: dict, Wn=None, Vt=None):
        """(M, C, K) at parameter ``values`` (all six keys), straight from the definition."""
        if Wn is None:
            Wn, Vt = self.shapes(values["inclination_deg"], values.get("location", self.location))
        s = self.node_length_shares
        Cc, Kc = contact_matrices(
            Wn,
            Vt,
            values["normal_stiffness_per_length"] * s,
            values["normal_damping_per_length"] * s,
            values["tangential_stiffness_per_length"] * s,
            values["tangential_damping_per_length"] * s,
            values["friction_coefficient"],
        )
        return self.mass, self.damping + Cc, self.stiffness + Kc

    def basis(self, Wn, Vt):
        """(Gw, Gv, H) of the module docstring for the shapes (Wn, Vt): the contact assembled
        with unit parameters (k_n = 1, mu = 0), (k_n = 1, mu = 1) minus the first, (k_t = 1)."""
        s = self.node_length_shares
        z = np.zeros_like(s)
        _, Gw = contact_matrices(Wn, Vt, s, z, z, z, 0.0)
        _, G1 = contact_matrices(Wn, Vt, s, z, z, z, 1.0)
        _, H = contact_matrices(Wn, Vt, z, z, s, z, 0.0)
        return Gw, G1 - Gw, H


def _as_model(obj, speed) -> AffineContactModel:
    if isinstance(obj, AffineContactModel):
        if speed not in (None, obj.speed):
            raise ParameterError("speed", speed, f"is fixed at {obj.speed:g} rad/s by the AffineContactModel")
        return obj
    if isinstance(obj, PinOnDisc):
        return AffineContactModel.from_system(obj, 0.0 if speed is None else speed)
    raise ParameterError(
        "system_or_model",
        type(obj).__name__,
        "must be a PinOnDisc or an AffineContactModel (a scenario's: Scenario.build_system())",
    )
