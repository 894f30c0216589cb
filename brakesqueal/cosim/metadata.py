"""Standard FMI 2.0 metadata of the brakesqueal FMUs that pythonfmu 0.7.0 does not write.

pythonfmu 0.7.0 writes ``DefaultExperiment`` and the ``canInterpolateInputs`` flag, but no
``UnitDefinitions``, ``TypeDefinitions``, ``unit`` / ``displayUnit`` / ``min`` / ``max``
attributes and no Enumeration variables. The slaves (``python_slaves/_fmi2.py``) register
them and :func:`decorate` adds them to pythonfmu's model description while the FMU is built;
:func:`finish_fmu` (called by :func:`brakesqueal.cosim.build.build_fmus`) adds the
``documentation/`` folder. One source for every number:

* units: the bracket at the end of each variable's description (``"Disc thickness h [m]"``);
* parameter bounds: the parameter schema (:mod:`brakesqueal.schema`), declared beside each
  component and used by its validation: each FMU parameter's ``Param`` gives min / max
  (:meth:`~brakesqueal.schema.Param.fmi_bounds`: a bound ``> lo`` becomes ``min`` = the next
  double above lo, ``> 0`` the smallest normal double); inputs: the range the component
  states (``INPUT_RANGES`` of its unit, ``Fmi2Slave.input_ranges``; any finite value:
  ``errors.FINITE``);
* choices: the code's tables (``FRICTION_LAWS``, ``CONTACT_LOCATIONS``, ...) as documented
  Integer codes 1..n with min = 1, max = n (:data:`CHOICES`). Not FMI Enumerations: libcosim
  (libcosimpy 0.0.6) ignores Enumeration variables ("FMI 2.0 Enumeration variable type not
  supported, variable ... will be ignored"), so a libcosim master could not set them, and
  fmpy.simulate_ssp sets Integers but no Strings.
"""
from __future__ import annotations

import html
import math
import os
import sys
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from .. import errors
from ..components.contact import CONTACT_LOCATIONS
from ..components.friction import FRICTION_LAWS

__all__ = ["UNITS", "DISPLAY_UNITS", "CHOICES", "choice_code", "choice_text", "unit_of", "unit_attributes",
           "unit_definitions", "decorate", "EXPERIMENTS",
           "experiment_of", "DOCUMENTATION", "DIRECTIONAL", "finish_fmu", "documentation_html"]

_BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
# unit as written in the descriptions -> (FMI unit name: the same text, except "-" -> "1"; SI
# base-unit exponents; factor to SI base). FMI 2.0 base-unit exponents are integers: the modal
# coordinates (m kg^0.5) and dB get no BaseUnit.
UNITS = {
    "-": ("1", {}, 1.0), "m": ("m", {"m": 1}, 1.0), "m/s": ("m/s", {"m": 1, "s": -1}, 1.0),
    "m/s^2": ("m/s^2", {"m": 1, "s": -2}, 1.0), "s": ("s", {"s": 1}, 1.0), "kg": ("kg", {"kg": 1}, 1.0),
    "kg/m^3": ("kg/m^3", {"kg": 1, "m": -3}, 1.0), "N": ("N", {"kg": 1, "m": 1, "s": -2}, 1.0),
    "N/s": ("N/s", {"kg": 1, "m": 1, "s": -3}, 1.0), "N m": ("N m", {"kg": 1, "m": 2, "s": -2}, 1.0),
    "N s/m": ("N s/m", {"kg": 1, "s": -1}, 1.0), "N/m^2": ("N/m^2", {"kg": 1, "m": -1, "s": -2}, 1.0),
    "N s/m^2": ("N s/m^2", {"kg": 1, "m": -1, "s": -1}, 1.0), "Pa": ("Pa", {"kg": 1, "m": -1, "s": -2}, 1.0),
    "Hz": ("Hz", {"s": -1}, 1.0), "rad": ("rad", {"rad": 1}, 1.0), "rad/s": ("rad/s", {"rad": 1, "s": -1}, 1.0),
    "rad/s^2": ("rad/s^2", {"rad": 1, "s": -2}, 1.0), "deg": ("deg", {"rad": 1}, math.pi / 180.0),
    "rev/min": ("rev/min", {"rad": 1, "s": -1}, 2.0 * math.pi / 60.0),
    "N/m": ("N/m", {"kg": 1, "s": -2}, 1.0), "N/m^3": ("N/m^3", {"kg": 1, "m": -2, "s": -2}, 1.0),
    "N s/m^3": ("N s/m^3", {"kg": 1, "m": -2, "s": -1}, 1.0), "1/m": ("1/m", {"m": -1}, 1.0),
    "Pa/s": ("Pa/s", {"kg": 1, "m": -1, "s": -3}, 1.0),
    "m kg^0.5": ("m kg^0.5", None, 1.0), "m/s kg^0.5": ("m/s kg^0.5", None, 1.0), "dB": ("dB", None, 1.0),
}
# FMI unit -> display units (name, factor): display value = factor * value (FMI 2.0 Sec. 2.2.2)
DISPLAY_UNITS = {
    "rad/s": (("rev/min", 60.0 / (2.0 * math.pi)),), "rad": (("deg", 180.0 / math.pi),),
    "Pa": (("GPa", 1e-9),), "N/m^2": (("GN/m^2", 1e-9),), "N s/m^2": (("kN s/m^2", 1e-3),),
    "m": (("mm", 1e3),),
}
# the display unit a variable gets when its unit has one (the thesis' reading of the quantity)
_PREFERRED = {"rad/s": "rev/min", "Pa": "GPa", "N/m^2": "GN/m^2", "N s/m^2": "kN s/m^2"}


# choice type -> labels; Integer code k + 1 is labels[k] (the order of the code's own tables)
CHOICES = {
    "FrictionLaw": tuple(FRICTION_LAWS),
    "ContactLocation": tuple(CONTACT_LOCATIONS),
    "ScanPattern": ("point", "circular", "line"),  # components.ldv: PointMeasurement, CircularScan, LineScan
    "InitialState": ("rest", "sliding"),  # assembly.brake.BrakeOptions.initial_state
    # how the force inputs vary over the step whose compliance fmi2GetDirectionalDerivative gives
    "InputHold": ("first_order", "zero_order"),
}


def choice_code(kind: str, label: str) -> int:
    """Integer code of ``label`` among the choices ``kind`` (:data:`CHOICES`)."""
    labels = CHOICES[kind]
    if label not in labels:
        raise errors.ParameterError(kind, label, "must be one of " + ", ".join(repr(k) for k in labels))
    return labels.index(label) + 1


def choice_text(kind: str) -> str:
    """'1 = constant, 2 = smoothed_coulomb, ...' for a variable's description."""
    return ", ".join(f"{k + 1} = {label}" for k, label in enumerate(CHOICES[kind]))


def unit_of(description: str) -> str:
    """FMI unit name from the ``[unit]`` at the end of a description."""
    text = description.rstrip()
    if not text.endswith("]") or "[" not in text:
        raise ValueError(f"description {description!r} does not end in [unit]")
    raw = text[text.rindex("[") + 1:-1]
    if raw not in UNITS:
        raise ValueError(f"unit {raw!r} of {description!r} is not in brakesqueal.cosim.metadata.UNITS")
    return UNITS[raw][0]


def _number(x) -> str:
    return repr(int(x)) if isinstance(x, int) else repr(float(x))


def unit_attributes(name: str, description: str, units: dict) -> dict:
    """``unit`` (and ``displayUnit`` where the thesis reads the quantity so) of Real variable
    ``name``: its unit in ``units`` (variable -> a key of :data:`UNITS`), else the ``[unit]``
    its description ends in."""
    unit = UNITS[units[name]][0] if name in units else unit_of(description or "")
    return {"unit": unit, "displayUnit": _PREFERRED[unit]} if unit in _PREFERRED else {"unit": unit}


def unit_definitions(used: set[str]) -> ET.Element:
    """The UnitDefinitions element of the units ``used`` (FMI 2.0 and 3.0 write it alike)."""
    node = ET.Element("UnitDefinitions")
    for name, base, factor in UNITS.values():
        if name not in used:
            continue
        unit = ET.SubElement(node, "Unit", {"name": name})
        if base is not None:
            attrib = {k: str(base[k]) for k in _BASE if base.get(k)}
            if factor != 1.0:
                attrib["factor"] = repr(factor)
            ET.SubElement(unit, "BaseUnit", attrib)
        for display, f in DISPLAY_UNITS.get(name, ()):
            ET.SubElement(unit, "DisplayUnit", {"name": display, "factor": repr(f)})
    return node


def decorate(root: ET.Element, bounds: dict, can_interpolate_inputs: bool = False,
             directional_derivative: bool = False, units: dict | None = None) -> ET.Element:
    """Add UnitDefinitions (every unit a Real uses), ``unit`` (and ``displayUnit`` where the
    thesis reads the quantity so) on every Real, ``min`` / ``max`` from ``bounds`` (variable
    -> (min, max), None: unbounded), canInterpolateInputs and providesDirectionalDerivative;
    returns ``root``. ``units``: variable -> unit as the schema states it (a key of
    :data:`UNITS`); a Real not in it takes the ``[unit]`` its description ends in."""
    used = set()
    units = units or {}
    for sv in root.find("ModelVariables"):
        name, child = sv.get("name"), sv[0]
        if child.tag == "Real":
            for key, value in unit_attributes(name, sv.get("description"), units).items():
                child.set(key, value)
            used.add(child.get("unit"))
        lo, hi = bounds.get(name, (None, None))
        if lo is not None:
            child.set("min", _number(lo))
        if hi is not None:
            child.set("max", _number(hi))
    cs = root.find("CoSimulation")
    cs.set("canInterpolateInputs", "true" if can_interpolate_inputs else "false")
    if can_interpolate_inputs:
        cs.set("maxOutputDerivativeOrder", "0")
    cs.set("providesDirectionalDerivative", "true" if directional_derivative else "false")
    root.insert(list(root).index(cs) + 1, unit_definitions(used))
    return root


# DefaultExperiment per FMU: (start, stop, step) [s]. How the steps were determined:
# * rig components: the communication step at which a plain fixed-step master (explicit
#   Jacobi, forces held over the step) meets the accuracy goal of the convergence study
#   (frequency 0.2 %, growth 5 %, limit-cycle amplitude 3 %): 0.5 us (docs/cosim_convergence.md, co-simulation
#   convergence table: +0.003 / +1.20 / +2.72 %); at 1 us the amplitude is +6 %, and
#   libcosim's fixed-step master diverges at 10 us. Stop: Fig. 5.5's 0.3 s.
# * PinOnDiscBrake / BrakeVehicle: the 1 ms vehicle step that tests/test_brake_fmu.py checks
#   against the monolithic model (the brake's internal solver carries the stiff loop); it is
#   a multiple of the brake's sample_interval (10 us). Stop: scenarios/braking_stop.toml, 6 s.
_RIG, _VEHICLE = (0.0, 0.3, 5e-7), (0.0, 6.0, 1e-3)
# * PredictiveFrictionInterface: 10 us, the step at which libcosim's plain fixed-step master
#   meets the goal with it (docs/ssp_and_masters.md: -0.004 / +0.39 / -0.67 % over 0.5 s).
EXPERIMENTS = {"BrakeDisc": _RIG, "BrakePin": _RIG, "FrictionInterface": _RIG, "RigDrive": _RIG,
               "LaserVibrometer": _RIG, "PinOnDiscBrake": _VEHICLE, "BrakeVehicle": _VEHICLE, "DiscBrake": _VEHICLE,
               "PredictiveFrictionInterface": (0.0, 0.3, 1e-5)}


def experiment_of(ident: str) -> tuple:
    """(start, stop, step) of an FMU's DefaultExperiment; an FMU not listed in EXPERIMENTS
    gets the rig components' (a plain fixed-step master's safe step)."""
    return EXPERIMENTS.get(ident, _RIG)


# documentation/index.html of each FMU: what it models (thesis equations) and its coupling
DOCUMENTATION = {
    "BrakeDisc": "The rotating, optionally mass-mistuned modal disc: Kirchhoff annular plate modes from the "
                 "Bessel frequency equation (thesis Ch. 2-3, Appendix C) or supplier modal data (UFF 2411/55), "
                 "in the stationary frame with the rotation terms E, F, J (eqs. 2.5-2.8) and the periodic "
                 "L(t), P(t), S(t) of point masses (Appendix C). Forces act at the N_c = 13 contact nodes "
                 "(eq. 5.3); the step is exact for inputs linear over the step (first-order hold through "
                 "fmi2SetRealInputDerivatives on f_n, f_t). Two probe points give what a vibrometer sees.",
    "BrakePin": "The modal pin clamped in a four-jaw chuck: Timoshenko beam with clamp springs calibrated on "
                "the measured modes (thesis Sec. 4.2.2, 7.2) and an axially sliding carriage mass, or supplier "
                "modal data. Forces at the contact nodes on the tip corner or the neutral axis (Fig. 4.22), "
                "inclination alpha (eqs. 4.7-4.11); exact step for inputs linear over the step (first-order "
                "hold through fmi2SetRealInputDerivatives on f_x, f_y).",
    "FrictionInterface": "The 13-node line contact between pin and disc: normal and tangential springs and "
                         "dampers per unit length, pin inclination, friction mu(V) P (eqs. 4.12-4.17, 5.3-5.5; "
                         "laws: constant, smoothed Coulomb, Stribeck (1.5), Pilipchuk-Ibrahim (1.6), thesis "
                         "(5.5)). No state, direct feedthrough; outputs the friction coefficient and the "
                         "friction damping P dmu/dV / V0 per node for interface-Jacobian coupling.",
    "PredictiveFrictionInterface": "The 13-node line contact of FrictionInterface (eqs. 4.12-4.17, 5.3-5.5) for a "
                                   "plain fixed-step master: it carries linear copies of the disc and the pin "
                                   "(parameters disc.*, pin.*), takes their modal states q[k], dq[k], integrates "
                                   "the stiff disc-pin-contact loop over the next step in sub-steps (bodies exact "
                                   "with first-order-hold forces, end forces by Newton with the interface "
                                   "tangent) and outputs the mean nodal forces over that step, which the bodies "
                                   "hold. A mistuned disc is refused (its copy is time-invariant).",
    "RigDrive": "The rig drive and loading: prescribed disc speed Omega(t), constant or piecewise linear in "
                "rev/min (ramps, stops, reversals, thesis Sec. 6.2.4), and the static dead-weight load N.",
    "LaserVibrometer": "A scanning laser Doppler vibrometer (thesis Sec. 6.3, 7.4): point, circular or "
                       "straight-line scan; beam position out, measured out-of-plane velocity (plus optional "
                       "white noise) from the disc's probe velocity (eqs. 7.1-7.7).",
    "PinOnDiscBrake": "The whole pin-on-disc brake (eq. 5.3 with unilateral contact, Ch. 4-5) as one unit "
                      "with a slow interface for a vehicle model (1-10 ms steps): the stiff disc-pin-contact "
                      "loop runs inside on the compiled exponential stepping kernel at its own adaptive step; disc "
                      "speed and normal load in (linear over the step), friction torque, squeal flag, "
                      "frequency and level, contact loss out. Squeal flag: the RMS disc velocity at the contact "
                      "in each quarter of the last window (40 ms) >= squeal_threshold (1e-3 m/s = 120 dB re "
                      "1e-9 m/s), the last quarter at most 6 dB below the first. Hold: near rest the kernel "
                      "loses its solution (the friction law steepens as Omega r -> 0); below hold_speed "
                      "(0.2 rad/s) such a step holds the brake (held = true): the last torque while the disc "
                      "turns, at rest the static equilibrium's outputs (torque 0 N m, normal force N / "
                      "cos(alpha)), vibration 0; above hold_speed it restarts from the static equilibrium. "
                      "Communication step: a multiple of sample_interval (10 us). FMI 2.0 does not tell an FMU "
                      "the master's step in advance: a step declared in communication_step is checked at "
                      "initialization (fmi2Error), and doStep discards a step that is not one (fmi2Discard, logged).",
    "DiscBrake": "A disc brake as one unit with a slow interface for a vehicle model (1-10 ms steps): modal "
                 "disc (Kirchhoff plate, rotation terms, eqs. 2.5-2.8), two hex20 FE pads (friction material on a "
                 "steel backplate) on a floating caliper's stated support springs, unilateral area contact at "
                 "every friction-face node (eqs. 4.7-4.8, 5.3-5.5 per node, stiffness per area times the node's "
                 "area); the nonlinear model runs inside on the compiled exponential stepping kernel at its own "
                 "adaptive step. Wheel speed and brake pressure (clamp force = pressure x piston area + "
                 "piston_force) in, linear over the step; friction torque (both pads), squeal flag, frequency "
                 "and level (disc velocity at the first pad's centre node), contact loss (nodes in contact at "
                 "the static clamp) out. Squeal flag and hold near rest as PinOnDiscBrake. Parameters: the "
                 "disc-brake scenario keys (section.key; scenarios/disc_brake_generic.toml is the generic "
                 "passenger-car brake). Communication step: a multiple of sample_interval (10 us).",
    "BrakeVehicle": "A longitudinal quarter-vehicle braked by the disc torque, m dv/dt = -g T / R, disc "
                    "speed g v / R, the brake's normal load from a piecewise-linear profile "
                    "(load_profile_points, load_profile_time[k], load_profile_load[k]; a braking stop "
                    "for PinOnDiscBrake). Not a thesis model: the thesis motivates squeal towards the end "
                    "of a stop (Ch. 1, Sec. 2.1).",
}
# what fmi2GetDirectionalDerivative returns (providesDirectionalDerivative = true)
_COMPLIANCE = ("fmi2GetDirectionalDerivative gives the step compliance: the derivative of the outputs at the end "
               "of a communication step of size H (parameter compliance_step; 0: the last fmi2DoStep's size, "
               "before the first step the DefaultExperiment stepSize) with respect to the force inputs, the "
               "state at the start of the step fixed. compliance_hold = first_order: with respect to the "
               "inputs' values at the end of the step, their values at the start fixed, linear in between (as "
               "fmi2SetRealInputDerivatives sets them); zero_order: with respect to inputs held over the "
               "step. The step is linear in its inputs, so the derivative is exact (the response of the "
               "step from a zero state). Only the force inputs{extra} are known variables; every Real output "
               "may be an unknown.")
DIRECTIONAL = {
    "BrakeDisc": _COMPLIANCE.format(extra=" f_n, f_t"),
    "BrakePin": _COMPLIANCE.format(extra=" f_x, f_y and static_load"),
    "FrictionInterface": "fmi2GetDirectionalDerivative gives the interface tangent at the current inputs: the "
                         "derivative of the nodal forces f_n, f_t, f_x, f_y with respect to the nodal motions "
                         "(disc.w ... pin.du_y), analytic (contact stiffness and damping, friction coefficient "
                         "and friction damping P dmu/dV / V0 per node; thesis eqs. 4.12-4.17, 5.5). The speed "
                         "is not a known variable; the diagnostics (mu, totals) are not unknowns.",
}
_HOST = ("Runs in the Python runtime of the host process (pythonfmu 0.7.0, needsExecutionTool = true): "
         "Python >= 3.11 (built with {python}) with numpy and scipy; a modal_file (UFF) needs pyuff. The bundled "
         "brakesqueal package is in resources/. Binaries: linux64 (with brakesqueal's FMI wrapper: invalid "
         "parameters give fmi2Error at fmi2ExitInitializationMode, invalid inputs at fmi2SetReal) and pythonfmu's "
         "own win64 binary.")
_LICENCE = "MIT licence (brakesqueal). Models after the PhD thesis 'Development of validated models for brake " \
           "squeal predictions' (Imperial College)."


def documentation_html(root: ET.Element, ident: str) -> str:
    """``documentation/index.html`` from the model description: what the FMU models, its
    variables with units and bounds, enumerations, default experiment, host requirements."""
    esc = html.escape
    rows = []
    for sv in root.find("ModelVariables"):
        c = sv[0]
        unit = c.get("unit", "")
        rows.append("<tr>" + "".join(f"<td>{esc(str(x))}</td>" for x in (
            sv.get("valueReference"), sv.get("name"), sv.get("causality", "local"), sv.get("variability", ""),
            c.tag, unit, c.get("min", ""), c.get("max", ""), c.get("start", ""), sv.get("description", ""))) + "</tr>")
    de = root.find("DefaultExperiment")
    exp = ", ".join(f"{k} = {v}" for k, v in (de.attrib.items() if de is not None else ()))
    cs = root.find("CoSimulation").attrib
    head = "".join(f"<th>{h}</th>" for h in ("vr", "name", "causality", "variability", "type", "unit",
                                               "min", "max", "start", "description"))
    return (f"<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{esc(ident)}</title></head><body>\n"
            f"<h1>{esc(ident)}</h1>\n<p>{esc(root.get('description', ''))}</p>\n"
            f"<h2>What it models</h2>\n<p>{esc(DOCUMENTATION.get(ident, root.get('description', '')))}</p>\n"
            f"<h2>Co-simulation</h2>\n<p>Default experiment: {esc(exp)} s. canInterpolateInputs = "
            f"{esc(cs.get('canInterpolateInputs', 'false'))}, canGetAndSetFMUstate = "
            f"{esc(cs.get('canGetAndSetFMUstate', 'false'))}, canSerializeFMUstate = "
            f"{esc(cs.get('canSerializeFMUstate', 'false'))}, providesDirectionalDerivative = "
            f"{esc(cs.get('providesDirectionalDerivative', 'false'))}. min / max come from the parameter schema the "
            f"components validate with (parameters) and their stated ranges (inputs); "
            f"a parameter outside them is refused at "
            f"fmi2ExitInitializationMode, an input (or a NaN / inf one) at fmi2SetReal.</p>\n"
            + (f"<p>{esc(DIRECTIONAL.get(ident, ''))}</p>\n" if ident in DIRECTIONAL else "") +
            f"<h2>Host requirements</h2>\n<p>{esc(_HOST.format(python=sys.version.split()[0]))}</p>\n"
            f"<h2>Licence</h2>\n<p>{esc(_LICENCE)}</p>\n"
            f"<h2>Variables</h2>\n<table border=\"1\">\n<tr>{head}</tr>\n" + "\n".join(rows) +
            "\n</table>\n</body></html>\n")


def finish_fmu(fmu_path: str | os.PathLike, ident: str) -> Path:
    """Add ``documentation/index.html`` (from the FMU's own modelDescription.xml) to a built
    FMU; the archive is rewritten in place."""
    path = Path(fmu_path)
    with zipfile.ZipFile(path) as zf:
        root = ET.fromstring(zf.read("modelDescription.xml"))
        members = [(info, zf.read(info)) for info in zf.infolist() if not info.filename.startswith("documentation/")]
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as out:
            for info, data in members:
                out.writestr(info, data)
            out.writestr(zipfile.ZipInfo("documentation/index.html", date_time=members[0][0].date_time),
                         documentation_html(root, ident), compress_type=zipfile.ZIP_DEFLATED)
        os.chmod(tmp, path.stat().st_mode & 0o777)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path
