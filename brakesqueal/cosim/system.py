"""The pin-on-disc system as FMU instances, parameters and connections.

One graph for every assembly: the names are those of :func:`brakesqueal.assembly.linear.
pin_on_disc_graph` (``disc.f_n[h]`` <- ``contact.f_n[h]``, ``contact.disc.w[h]`` <-
``disc.w[h]``, ...), plus the drive (speed, acceleration, angle, load) and two vibrometers
(a 10 Hz circular scan at 0.9 a, Sec. 5.4.1, and a 20 Hz radial line scan, Sec. 7.4.1)
wired to the disc's probe points. FMU parameters carry the scenario's keys.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..assembly.linear import contact_loop_connections
from ..components.ldv import CIRCULAR_SCAN_HZ, LINE_SCAN_HZ, rig_scan_radii
from ..scenario import Scenario
from .metadata import choice_code

__all__ = [
    "Instance",
    "FmuSystem",
    "pin_on_disc_system",
    "friction_parameters",
    "CIRCULAR_SCAN_HZ",
    "LINE_SCAN_HZ",
    "DISC_KEYS",
    "PIN_KEYS",
    "PIN_CALIBRATION_KEYS",
]

#: the disc section keys every FMU with a disc takes as parameters (``disc.<key>`` in the
#: interface and brake FMUs)
DISC_KEYS = (
    "outer_radius",
    "inner_radius",
    "thickness",
    "youngs_modulus",
    "density",
    "poisson_ratio",
    "max_frequency",
    "damping_ratio",
    "tangential_coupling",
)
#: the pin section keys every FMU with a pin takes as parameters (``pin.<key>``)
PIN_KEYS = (
    "length",
    "width",
    "depth",
    "youngs_modulus",
    "density",
    "poisson_ratio",
    "elements",
    "max_frequency",
    "other_damping_ratio",
    "carriage_mass",
)
#: the pin's clamp-calibration arrays, one parameter per element (``pin.<key>[k]``)
PIN_CALIBRATION_KEYS = ("frequencies_y", "frequencies_z", "damping_y", "damping_z")
_CONTACT_KEYS = (
    "radius",
    "normal_stiffness_per_length",
    "tangential_stiffness_per_length",
    "normal_damping_per_length",
    "tangential_damping_per_length",
    "inclination_deg",
    "friction_law",
    "min_reference_speed",
)


@dataclass(frozen=True)
class Instance:
    """One FMU instance: its name, the model identifier of its FMU and parameter values
    (FMU variable name -> value; array elements as ``name[k]``)."""

    name: str
    model: str
    parameters: dict = field(default_factory=dict)


@dataclass(frozen=True)
class FmuSystem:
    """Instances and connections ``("instance.variable", "instance.variable")`` (from -> to)."""

    name: str
    instances: tuple
    connections: tuple

    def instance(self, name: str) -> Instance:
        return next(i for i in self.instances if i.name == name)


def friction_parameters(sc: Scenario, prefix: str = "") -> dict:
    """The scenario's friction law as the FMUs' structured parameters
    ``<prefix>friction.<law>.<parameter>`` (the built law's fields).

    Parameters
    ----------
    sc : Scenario
        The scenario (its contact.friction_law and friction parameters).
    prefix : str
        Prefix of the names (e.g. an instance name and a dot).

    Returns
    -------
    dict
        Parameter name -> value.
    """
    law = sc.build_friction()
    return {f"{prefix}friction.{sc.contact.friction_law}.{k}": float(getattr(law, k)) for k in law.__dataclass_fields__}


def pin_on_disc_system(sc: Scenario, nodes: int = 13, with_ldv: bool = True) -> FmuSystem:
    """The scenario's system as FMU instances (file paths made absolute).

    Parameters
    ----------
    sc : Scenario
        The scenario.
    nodes : int
        Contact nodes the FMUs are built for (the scenario must have as many).
    with_ldv : bool
        Add the two vibrometers and their connections to the disc's probe points.

    Returns
    -------
    FmuSystem
        Drive, disc, pin, friction interface (and vibrometers) with the connections.
    """
    if sc.contact.nodes != nodes:
        from ..errors import ParameterError

        raise ParameterError("contact.nodes", sc.contact.nodes, f"the FMUs are built for {nodes} contact nodes")
    c = sc.contact
    contact = {k: getattr(c, k) for k in _CONTACT_KEYS}
    contact["face_length"] = sc.pin.depth
    contact["friction_law"] = choice_code("FrictionLaw", c.friction_law)
    contact.update(friction_parameters(sc))
    drive = {
        "speed_rpm": sc.drive.speed_rpm,
        "static_load": sc.load.static_load,
        "profile": "; ".join(f"{t!r} {w!r}" for t, w in sc.drive.profile),
    }
    instances = [
        Instance("drive", "RigDrive", drive),
        Instance("disc", "BrakeDisc", _disc_parameters(sc)),
        Instance("pin", "BrakePin", _pin_parameters(sc)),
        Instance("contact", "FrictionInterface", contact),
    ]
    conns = [
        ("drive.speed", "disc.speed"),
        ("drive.acceleration", "disc.acceleration"),
        ("drive.angle", "disc.angle"),
        ("drive.speed", "contact.speed"),
        ("drive.load", "pin.static_load"),
    ]
    conns += contact_loop_connections(nodes)
    if with_ldv:
        ldvs, ldv_conns = _vibrometers(sc)
        instances += ldvs
        conns += ldv_conns
    return FmuSystem(sc.name, tuple(instances), tuple(conns))


def _disc_parameters(sc: Scenario) -> dict:
    """The BrakeDisc instance's parameters: the [disc] keys, mistuning masses, contact radius."""
    d, c = sc.disc, sc.contact
    disc = {k: getattr(d, k) for k in DISC_KEYS}
    disc["modal_file"] = str(sc._path(d.modal_file).resolve()) if d.modal_file else ""
    for k, m in enumerate(d.mistuning):
        disc[f"mistuning_mass[{k}]"] = m.mass
        disc[f"mistuning_radius[{k}]"] = m.radius
        disc[f"mistuning_angle_deg[{k}]"] = m.angle_deg
    disc["contact_radius"] = c.radius
    disc["contact_face_length"] = sc.pin.depth
    return disc


def _pin_parameters(sc: Scenario) -> dict:
    """The BrakePin instance's parameters: the [pin] keys, its modal table, the contact geometry."""
    p, c = sc.pin, sc.contact
    pin = {k: getattr(p, k) for k in PIN_KEYS}
    pin["modal_file"] = str(sc._path(p.modal_file).resolve()) if p.modal_file else ""
    for key in PIN_CALIBRATION_KEYS:
        for k, v in enumerate(getattr(p, key)):
            pin[f"{key}[{k}]"] = float(v)
    pin["inclination_deg"] = c.inclination_deg
    pin["location"] = choice_code("ContactLocation", c.location)  # documented Integer codes
    return pin


def _vibrometers(sc: Scenario) -> tuple[list, list]:
    """The two vibrometer instances (circular and line scan, Sec. 5.4.1 and 7.4.1) and their
    connections to the disc's probe points."""
    d = sc.disc
    a, b = d.outer_radius, d.inner_radius
    if d.modal_file:
        a, b = sc.build_disc().outer_radius, sc.build_disc().inner_radius
    circle, line_start, line_end = rig_scan_radii(b, a)
    instances = [
        Instance(
            "ldv_circular",
            "LaserVibrometer",
            {"scan": choice_code("ScanPattern", "circular"), "radius": circle, "scan_frequency": CIRCULAR_SCAN_HZ},
        ),
        Instance(
            "ldv_line",
            "LaserVibrometer",
            {
                "scan": choice_code("ScanPattern", "line"),
                "line_start_radius": line_start,
                "line_end_radius": line_end,
                "line_angle": 0.0,
                "scan_frequency": LINE_SCAN_HZ,
            },
        ),
    ]
    conns = []
    for k, ldv in enumerate(("ldv_circular", "ldv_line")):
        conns += [
            (f"{ldv}.beam_radius", f"disc.probe_radius[{k}]"),
            (f"{ldv}.beam_angle", f"disc.probe_angle[{k}]"),
            (f"disc.probe_velocity[{k}]", f"{ldv}.surface_velocity"),
        ]
    return instances, conns
