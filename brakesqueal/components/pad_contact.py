"""Area contact between a pad's friction face and the disc: spring-dashpot node pairs with
per-area coefficients (the friction material's compressibility).

The force law at each node pair is the one of :class:`~brakesqueal.components.contact.ContactNodes`
(eqs. 4.7-4.8, 5.4): per-node coefficients are the per-area values times the node's area share,
k_n = k_hat_n A_h, c_n = c_hat_n A_h, k_t = k_hat_t A_h, c_t = c_hat_t A_h. An :class:`AreaContact`
carries the attributes that :class:`ContactNodes` reads from its ``contact`` (friction law,
unilateral switch, damping onset, reference-speed floor), so the same force law, tangent and
friction slope are evaluated for a pin line and for a pad area.

Pressure-dependent stiffness (friction materials stiffen under load): with
``normal_stiffness_pressure_slope`` = dk/dp = beta [1/m] the tangent stiffness per area at the
static pressure p0 is k_hat_n(p0) = k_hat_n (1 + beta p0 / k_hat_n ...) written k_hat_n + beta p0;
beta = 0 (default) is the linear friction material of the pin-on-disc model.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError
from ..schema import Param, ParamTable
from .contact import DAMPING_ONSET_RANGE, REFERENCE_SPEED_RANGE, ContactNodes
from .friction import FrictionLaw, ThesisFriction

__all__ = ["AreaContact", "AREA_CONTACT_PARAMS", "area_nodes"]

# scope guards: an area contact is not stiffer per area than a steel layer 1 um thick
# (E / t = 2e11 / 1e-6); the damping bound keeps c omega below that up to ~1 MHz
MAX_STIFFNESS_PER_AREA = 2e17  # [N/m^3]
MAX_DAMPING_PER_AREA = 3e10  # [N s/m^3]
MAX_PRESSURE_SLOPE = 1e6  # [1/m]: dk/dp of 1/um (scope guard)
_STIFF = "MAX_STIFFNESS_PER_AREA: a 1 um steel layer, E / t (scope guard)"
_DAMP = "MAX_DAMPING_PER_AREA: c omega below the stiffness up to ~1 MHz (scope guard)"
AREA_CONTACT_PARAMS = ParamTable(
    "contact",
    (
        Param(
            "normal_stiffness_per_area",
            5e12,
            "N/m^3",
            0.0,
            MAX_STIFFNESS_PER_AREA,
            sign="nonnegative",
            doc="Normal contact stiffness per area k_hat_n of the friction material layer (E_33 / thickness)",
            source=_STIFF,
        ),
        Param(
            "tangential_stiffness_per_area",
            0.0,
            "N/m^3",
            0.0,
            MAX_STIFFNESS_PER_AREA,
            sign="nonnegative",
            doc="Tangential contact stiffness per area k_hat_t",
            source=_STIFF,
        ),
        Param(
            "normal_damping_per_area",
            0.0,
            "N s/m^3",
            0.0,
            MAX_DAMPING_PER_AREA,
            sign="nonnegative",
            doc="Normal contact damping per area c_hat_n",
            source=_DAMP,
        ),
        Param(
            "tangential_damping_per_area",
            0.0,
            "N s/m^3",
            0.0,
            MAX_DAMPING_PER_AREA,
            sign="nonnegative",
            doc="Tangential contact damping per area c_hat_t",
            source=_DAMP,
        ),
        Param(
            "normal_stiffness_pressure_slope",
            0.0,
            "1/m",
            0.0,
            MAX_PRESSURE_SLOPE,
            sign="nonnegative",
            doc="dk_hat_n/dp: the tangent stiffness per area at static pressure p0 is k_hat_n + slope p0",
            source="MAX_PRESSURE_SLOPE (scope guard)",
        ),
        Param(
            "min_reference_speed",
            1e-4,
            "m/s",
            *REFERENCE_SPEED_RANGE,
            sign="positive",
            doc="Floor of the reference speed V0 = max(|Omega| r, .) (Sec. 5.2.2)",
            source="REFERENCE_SPEED_RANGE (scope guard)",
        ),
        Param(
            "unilateral",
            True,
            kind="bool",
            doc="A node carries no tension (static solve: nodes in tension "
            "leave the active set; stepping: the law of ContactNodes)",
        ),
        Param(
            "damping_onset",
            1e-8,
            "m",
            *DAMPING_ONSET_RANGE,
            sign="positive",
            doc="Unilateral contact: damper engages over the first `damping_onset` of compression",
            source="DAMPING_ONSET_RANGE: a femtometre to a millimetre",
        ),
    ),
)
_A = AREA_CONTACT_PARAMS.defaults()


@dataclass(frozen=True)
class AreaContact:
    """Per-area contact coefficients and the friction law of a pad-disc interface (SI)."""

    normal_stiffness_per_area: float = _A["normal_stiffness_per_area"]  # k_hat_n [N/m^3]
    tangential_stiffness_per_area: float = _A["tangential_stiffness_per_area"]  # k_hat_t [N/m^3]
    normal_damping_per_area: float = _A["normal_damping_per_area"]  # c_hat_n [N s/m^3]
    tangential_damping_per_area: float = _A["tangential_damping_per_area"]  # c_hat_t [N s/m^3]
    normal_stiffness_pressure_slope: float = _A["normal_stiffness_pressure_slope"]  # [1/m]
    friction: FrictionLaw = field(default_factory=ThesisFriction)
    min_reference_speed: float = _A["min_reference_speed"]  # [m/s]
    unilateral: bool = _A["unilateral"]
    damping_onset: float = _A["damping_onset"]  # [m]

    def __post_init__(self):
        AREA_CONTACT_PARAMS.check_fields(self)
        if not isinstance(self.friction, FrictionLaw):
            raise ParameterError("contact.friction", self.friction, "must be a FrictionLaw")


def area_nodes(contact: AreaContact, radii, areas, pressure=None) -> ContactNodes:
    """The :class:`ContactNodes` force law of an area contact: per-node coefficients = per-area
    value times area share ``areas`` [m^2]; with a static ``pressure`` [Pa] per node the normal
    stiffness is the tangent k_hat_n + slope p0 (module docstring).

    Parameters
    ----------
    contact : AreaContact
        Coefficients and friction law.
    radii, areas : array_like
        Disc radius [m] and area share [m^2] of each node.
    pressure : array_like, optional
        Static pressure per node [Pa] (default 0).

    Returns
    -------
    ContactNodes
    """
    a = np.asarray(areas, float)
    p = np.zeros_like(a) if pressure is None else np.asarray(pressure, float)
    kn = (contact.normal_stiffness_per_area + contact.normal_stiffness_pressure_slope * p) * a
    return ContactNodes(
        contact,
        np.asarray(radii, float),
        kn,
        contact.normal_damping_per_area * a,
        contact.tangential_stiffness_per_area * a,
        contact.tangential_damping_per_area * a,
    )
