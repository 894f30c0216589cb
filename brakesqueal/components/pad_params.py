"""The pad's parameter tables and the floating caliper's hold on the two backplates.

PAD_PARAMS: the FE pad's outline and mesh (:data:`brakesqueal.fe.pad3d.PAD_FE_PARAMS`) and its
modal truncation and damping; MATERIAL_PARAMS: an isotropic layer material
(:class:`brakesqueal.fe.geometry.Material`); SUPPORT_PARAMS: the piston, the caliper fingers,
the abutments and the radial guides, from which :func:`caliper_supports` builds the
:class:`~brakesqueal.fe.pad3d.PadSupport` of each pad (the springs of
:class:`~brakesqueal.components.pad.Pad`'s ``support_stiffness``).
"""

from __future__ import annotations

import numpy as np

from ..fe.pad3d import PAD_FE_PARAMS, PadSupport
from ..schema import Param, ParamTable

__all__ = ["PAD_PARAMS", "MATERIAL_PARAMS", "SUPPORT_PARAMS", "caliper_supports"]

_SEAT = "scope guard: 1e12 N/m is a rigid seat"
# the FE pad's outline and mesh (fe/pad3d.py) and its modal truncation and damping
PAD_PARAMS = PAD_FE_PARAMS + ParamTable(
    "pad",
    (
        Param(
            "n_modes",
            30,
            kind="int",
            lo=1,
            hi=500,
            doc="Pad modes computed by the FE eigen-solution",
            source="scope guard",
        ),
        Param("max_frequency", 12000.0, "Hz", doc="Pad modes up to this frequency are kept", sign="positive"),
        Param(
            "damping_ratio",
            0.03,
            "-",
            0.0,
            1.0,
            hi_open=True,
            doc="Modal damping ratio of every pad mode",
            source="an underdamped mode: zeta < 1",
        ),
    ),
)
# an isotropic layer material (fe.geometry.Material)
MATERIAL_PARAMS = ParamTable(
    "material",
    (
        Param("youngs_modulus", 210e9, "Pa", doc="Young's modulus E", sign="positive"),
        Param("density", 7850.0, "kg/m^3", doc="Density rho", sign="positive"),
        Param(
            "poisson_ratio",
            0.3,
            "-",
            -1.0,
            0.5,
            lo_open=True,
            hi_open=True,
            doc="Poisson's ratio nu",
            source="isotropic elasticity: -1 < nu < 1/2",
        ),
    ),
)
# the floating caliper's hold on the two backplates (caliper_supports)
SUPPORT_PARAMS = ParamTable(
    "support",
    (
        Param(
            "piston_diameter", 0.054, "m", doc="Piston diameter (clamp force = pressure x piston area)", sign="positive"
        ),
        Param("piston_radius", 0.115, "m", doc="Disc radius of the piston axis", sign="positive"),
        Param("finger_radius", 0.115, "m", doc="Disc radius of the two caliper fingers", sign="positive"),
        Param(
            "finger_angle_deg",
            18.0,
            "deg",
            0.0,
            90.0,
            doc="Angle of each finger from the pad centre (+-)",
            source="within the pad",
        ),
        Param("finger_footprint_radius", 0.012, "m", doc="Radius of each finger's contact patch", sign="positive"),
        Param(
            "piston_stiffness",
            2e8,
            "N/m",
            0.0,
            1e12,
            doc="Normal stiffness of the piston seat on the inboard backplate",
            sign="nonnegative",
            source=_SEAT,
        ),
        Param(
            "finger_stiffness",
            2e8,
            "N/m",
            0.0,
            1e12,
            doc="Normal stiffness of the fingers on the outboard backplate (both)",
            sign="nonnegative",
            source=_SEAT,
        ),
        Param(
            "abutment_stiffness",
            2e7,
            "N/m",
            0.0,
            1e12,
            doc="Tangential stiffness of the abutments on each backplate (both ends)",
            sign="nonnegative",
            source=_SEAT,
        ),
        Param(
            "radial_stiffness",
            2e7,
            "N/m",
            0.0,
            1e12,
            doc="Radial stiffness of the pad guides on each backplate",
            sign="nonnegative",
            source=_SEAT,
        ),
    ),
)


def caliper_supports(values: dict) -> tuple[PadSupport, PadSupport]:
    """(inboard, outboard) :class:`PadSupport` of a floating caliper from SUPPORT_PARAMS values:
    the piston footprint (its diameter, on the piston axis) and two finger patches at
    +-finger_angle.

    Parameters
    ----------
    values : dict
        SUPPORT_PARAMS values by name (SI; ``finger_angle_deg`` in degrees); missing keys take
        the table's defaults, each value is checked against its range.

    Returns
    -------
    (PadSupport, PadSupport)
        The inboard pad's support (one footprint of radius piston_diameter / 2 on the piston axis
        at theta = 0, normal stiffness ``piston_stiffness``) and the outboard pad's (two finger
        footprints at theta = -+finger_angle, normal stiffness ``finger_stiffness`` in total), both
        with the abutment (tangential) and radial guide stiffnesses [N/m].

    Raises
    ------
    ParameterError
        A value outside its range.
    """
    v = {**SUPPORT_PARAMS.defaults(), **values}
    for k in SUPPORT_PARAMS.names:
        SUPPORT_PARAMS.check(k, v[k])
    fa = np.deg2rad(v["finger_angle_deg"])
    inboard = PadSupport(
        ((v["piston_radius"], 0.0, 0.5 * v["piston_diameter"]),),
        v["piston_stiffness"],
        v["abutment_stiffness"],
        v["radial_stiffness"],
    )
    outboard = PadSupport(
        (
            (v["finger_radius"], -fa, v["finger_footprint_radius"]),
            (v["finger_radius"], fa, v["finger_footprint_radius"]),
        ),
        v["finger_stiffness"],
        v["abutment_stiffness"],
        v["radial_stiffness"],
    )
    return inboard, outboard
