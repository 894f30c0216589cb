"""The min / max of the FMUs' parameters and inputs against a hand-written table of what each
quantity may physically be (or, where physics leaves it open, the scope the documentation
states), each with its reason.

Expected values: elasticity theory (Poisson's ratio of an isotropic solid in (-1, 1/2): the
strain energy is positive definite only there), the meaning of a modal damping ratio (an
oscillating, passive mode has 0 <= zeta < 1), positivity of lengths, masses, moduli,
densities, time steps and tolerances, passivity of springs and dampers (>= 0), friction
coefficients >= 0, measured extremes of materials (soft rubber ~1e5 Pa to diamond ~1.2e12 Pa,
osmium 22 590 kg/m^3, the densest element) and the scopes stated in the documentation. Read
from each FMU's modelDescription.xml only, so the table is independent of how the bounds are
produced. A bound "> 0" is declared as min = the smallest normal double
(sys.float_info.min, README "min / max"); an open end b of (.., b) as the double next to b.
"""

import math
import sys

import fmpy
import pytest

RPM = 2 * math.pi / 60  # rad/s per rev/min


def above(x: float) -> float:
    """The declared min of an open lower end x: the next double, or the smallest normal one for 0."""
    return sys.float_info.min if x == 0.0 else math.nextafter(x, math.inf)


def below(x: float) -> float:
    """The declared max of an open upper end x: the double before it."""
    return math.nextafter(x, -math.inf)


LENGTH = (1e-6, 10.0, "a body dimension: > 0 (stated scope 1 um .. 10 m)")
MODULUS = (1e5, 1.2e12, "Young's modulus > 0: soft rubber ~1e5 Pa to diamond ~1.2e12 Pa, the stiffest solid")
DENSITY = (1.0, 23000.0, "density > 0: ~1 kg/m^3 (aerogel, air) to osmium 22 590 kg/m^3, the densest element")
POISSON = (above(-1.0), below(0.5), "isotropic elasticity: positive-definite strain energy iff -1 < nu < 1/2")
ZETA = (0.0, below(1.0), "modal damping ratio of an oscillating passive mode: 0 <= zeta < 1")
MAX_FREQUENCY = (above(0.0), 1e9, "a frequency cut-off: > 0 Hz (stated scope up to 1 GHz)")
POSITIVE = (above(0.0), None, "> 0 by its definition (a radius, a mass, a time step, a tolerance)")
NONNEGATIVE = (0.0, None, ">= 0 by its definition (a mass that may be absent, a speed magnitude, a std)")
INCLINATION = (-89.0, 89.0, "the pin must meet the disc face: |alpha| < 90 deg (stated limit 89 deg)")
STIFFNESS = (0.0, 1e15, "a passive spring: >= 0 (stated scope up to 1e15 N/m^2)")
DAMPING = (0.0, 1e9, "a passive damper: >= 0 (stated scope up to 1e9 N s/m^2)")
MU = (0.0, 10.0, "a friction coefficient: >= 0, friction dissipates (stated scope 10; clean metals in vacuum ~5)")
LOAD = (0.0, 1e6, "a pressing load: >= 0, the contact cannot pull (stated scope up to 1 MN)")
SPEED = (-1e4 * RPM, 1e4 * RPM, "disc speed in rad/s within the stated +-1e4 rev/min, either direction")

DISC = {
    "outer_radius": LENGTH,
    "inner_radius": LENGTH,
    "thickness": LENGTH,
    "youngs_modulus": MODULUS,
    "density": DENSITY,
    "poisson_ratio": POISSON,
    "damping_ratio": ZETA,
    "max_frequency": MAX_FREQUENCY,
}
PIN = {
    "length": LENGTH,
    "width": LENGTH,
    "depth": LENGTH,
    "youngs_modulus": MODULUS,
    "density": DENSITY,
    "poisson_ratio": POISSON,
    "max_frequency": MAX_FREQUENCY,
    "carriage_mass": (0.0, 1e4, "a mass that may be absent: >= 0 (stated scope up to 1e4 kg)"),
    "other_damping_ratio": ZETA,
    "damping_y[0]": ZETA,
    "damping_z[0]": ZETA,
}
CONTACT = {
    "radius": POSITIVE,
    "normal_stiffness_per_length": STIFFNESS,
    "tangential_stiffness_per_length": STIFFNESS,
    "normal_damping_per_length": DAMPING,
    "tangential_damping_per_length": DAMPING,
    "inclination_deg": INCLINATION,
    "min_reference_speed": (1e-12, 1e3, "V = V_rel / V0 divides by it: > 0 (stated 1e-12 .. 1e3 m/s)"),
    "friction.constant.coefficient": MU,
    "friction.stribeck.static_coefficient": MU,
    "friction.stribeck.dynamic_coefficient": MU,
    "friction.thesis.dynamic_coefficient": MU,
}


def _prefixed(prefix: str, table: dict, leave_out=()) -> dict:
    return {prefix + k: v for k, v in table.items() if k not in leave_out}


EXPECTED = {
    "BrakeDisc": {**DISC, "contact_radius": POSITIVE, "speed": SPEED},
    "BrakePin": {**PIN, "inclination_deg": INCLINATION, "static_load": LOAD},
    "FrictionInterface": {**CONTACT, "speed": SPEED},
    "RigDrive": {
        "speed_rpm": (
            above(0.0),
            1e4,
            "V0 > 0: the normalised velocity needs a turning disc (thesis Sec. 5.2.2); stated limit 1e4 rev/min",
        ),
        "static_load": LOAD,
    },
    "LaserVibrometer": {
        "radius": POSITIVE,
        "line_start_radius": NONNEGATIVE,
        "line_end_radius": NONNEGATIVE,
        "noise_std": NONNEGATIVE,
    },
    "BrakeVehicle": {
        "mass": POSITIVE,
        "wheel_radius": POSITIVE,
        "initial_speed": NONNEGATIVE,
        "gear_ratio": (above(0.0), None, "> 0: wheel and disc turn the same way"),
    },
    "PinOnDiscBrake": {
        **_prefixed("disc.", DISC),
        **_prefixed("pin.", PIN),
        **_prefixed("contact.", CONTACT, leave_out=("inclination_deg",)),
        "contact.inclination_deg": INCLINATION,
        "max_step": POSITIVE,
        "rtol": POSITIVE,
        "sample_interval": POSITIVE,
        "window": POSITIVE,
        "squeal_threshold": POSITIVE,
        "hold_speed": NONNEGATIVE,
        "disc_speed": SPEED,
        "normal_load": LOAD,
        "friction_scale": MU,
    },
    "PredictiveFrictionInterface": {
        **CONTACT,
        **_prefixed("disc.", DISC),
        **_prefixed("pin.", PIN),
        "substep": POSITIVE,
        "speed": SPEED,
        "static_load": LOAD,
    },
    "DiscBrake": {
        **_prefixed("disc.", DISC),
        "pad.friction_thickness": POSITIVE,
        "pad.backplate_thickness": POSITIVE,
        "pad.inner_radius": POSITIVE,
        "pad.damping_ratio": ZETA,
        "pad.max_frequency": POSITIVE,
        "pad.friction_material.youngs_modulus": (*MODULUS[:2], MODULUS[2], "the pad material table states > 0 only"),
        "pad.friction_material.density": (*DENSITY, "the pad material table states > 0 only"),
        "pad.friction_material.poisson_ratio": POISSON,
        "pad.backplate_material.poisson_ratio": POISSON,
        "support.piston_stiffness": (0.0, 1e12, "a passive spring: >= 0 (stated scope up to 1e12 N/m)"),
        "support.piston_diameter": POSITIVE,
        "contact.normal_stiffness_per_area": (0.0, 2e17, "a passive spring: >= 0 (stated scope up to 2e17 N/m^3)"),
        "contact.normal_damping_per_area": (0.0, 3e10, "a passive damper: >= 0 (stated scope up to 3e10 N s/m^3)"),
        "contact.min_reference_speed": CONTACT["min_reference_speed"],
        "contact.friction.constant.coefficient": MU,
        "load.pressure": (0.0, 1e8, "a pressure on the piston: >= 0 (stated scope 1000 bar)"),
        "max_step": POSITIVE,
        "sample_interval": POSITIVE,
        "window": POSITIVE,
        "hold_speed": NONNEGATIVE,
        "wheel_speed": SPEED,
        "brake_pressure": (0.0, 1e8, "as load.pressure"),
        "piston_force": LOAD,
        "friction_scale": MU,
    },
}

CASES = [
    pytest.param(
        ident,
        name,
        *row[:3],
        marks=[pytest.mark.xfail(strict=True, reason=row[3])] if len(row) > 3 else [],
        id=f"{ident}-{name}",
    )
    for ident, table in EXPECTED.items()
    for name, row in table.items()
]


@pytest.fixture(scope="module")
def descriptions(private_fmus):
    return {
        ident: {v.name: v for v in fmpy.read_model_description(str(path)).modelVariables}
        for ident, path in private_fmus.items()
    }


@pytest.mark.validation
@pytest.mark.parametrize("ident, name, lo, hi, reason", CASES)
def test_declared_range_is_the_physical_range(descriptions, ident, name, lo, hi, reason):
    """The variable's declared min / max equal the table's (reason: its row); its start value
    lies inside."""
    v = descriptions[ident][name]
    assert v.type == "Real" and v.causality in ("parameter", "input"), name
    got = (None if v.min is None else float(v.min), None if v.max is None else float(v.max))
    assert got == (lo, hi), reason
    start = float(v.start)
    assert lo <= start and (hi is None or start <= hi), (name, start)


@pytest.mark.validation
def test_every_fmu_is_in_the_table(private_fmus):
    """The table covers every FMU the build makes."""
    assert set(EXPECTED) == set(private_fmus)
