"""The ``documentation/index.html`` of each brakesqueal FMU (FMI 2.0 Sec. 2.2: the
``documentation`` folder of an FMU archive), made from the FMU's own model description by
:func:`finish_fmu`: what the FMU models (the thesis equations), its variables with units and
bounds (:mod:`.metadata`), its default experiment, what fmi2GetDirectionalDerivative returns,
the host requirements and the licence.
"""
from __future__ import annotations

import html
import os
import sys
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

__all__ = ["DOCUMENTATION", "DIRECTIONAL", "documentation_html", "finish_fmu"]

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
    variables with units and bounds, enumerations, default experiment, host requirements.

    Parameters
    ----------
    root : xml.etree.ElementTree.Element
        The FMU's ``fmiModelDescription`` element.
    ident : str
        Its model identifier (selects :data:`DOCUMENTATION` and :data:`DIRECTIONAL`).

    Returns
    -------
    str
        The HTML page.
    """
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
    FMU; the archive is rewritten in place.

    Parameters
    ----------
    fmu_path : str or path-like
        The built FMU (rewritten through a temporary file beside it and renamed).
    ident : str
        Its model identifier.

    Returns
    -------
    Path
        ``fmu_path``.
    """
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
