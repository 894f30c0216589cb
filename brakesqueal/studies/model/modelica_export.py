"""Scenario -> Modelica: a parameter record and example models extending the BrakeSqueal library.

``brakesqueal export-modelica FILE --out DIR`` writes the package ``DIR/<Name>/`` with
``Friction``, ``LinearFriction``, ``RigDrive`` (classes carrying the scenario's friction law, the
linear model's constant friction and the drive), ``Data`` (a :class:`BrakeSqueal.Records.PinOnDiscData` record: the
modal data of disc and pin at the contact nodes, contact, load, drive, vibrometer), ``Nonlinear`` (eq. 5.3 with the
scenario's friction law, contact and drive; started as the scenario says) and ``Linear``
(eq. 4.18 plus the disc's rotation terms at the drive speed: friction frozen at mu(V = 1),
bilateral springs, no static load, started by a unit force impulse on the pin tip in the
sliding direction). The mode shapes enter as values at the contact nodes; everything else
(rotation terms, mistuning masses, contact and friction laws, initialisation) is the
library's own implementation, which is what the tests check against the Python components.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from ..._io import atomic_folder
from ...assembly.pin_on_disc import PinOnDisc
from ...components.friction import ConstantFriction, FrictionLaw
from ...components.ldv import CIRCULAR_SCAN_HZ, rig_scan_radii
from ...errors import ParameterError
from ...scenario import Scenario, load_scenario

__all__ = [
    "ModelicaExport",
    "export_modelica",
    "modelica_name",
    "record_fields",
    "cmd_export_modelica",
    "FRICTION_MODELS",
    "IMPULSE",
]

# Python friction law name -> Modelica model in BrakeSqueal.Components.FrictionLaws
FRICTION_MODELS = {
    "constant": "Constant",
    "smoothed_coulomb": "SmoothCoulomb",
    "stribeck": "Stribeck",
    "pilipchuk_ibrahim": "PilipchukIbrahim",
    "thesis": "Thesis",
}
IMPULSE = 1e-3  # [N s] force impulse on the pin tip that starts the Linear example


@dataclass(frozen=True)
class ModelicaExport:
    """What :func:`export_modelica` wrote: the package name, its directory and files."""

    name: str
    directory: Path
    files: tuple


def modelica_name(text: str) -> str:
    """A Modelica identifier from a scenario name: fig5_5_tuned -> Fig5_5Tuned.

    Parameters
    ----------
    text : str
        The scenario name.

    Returns
    -------
    str
    """
    name = ""
    for part in (p for p in re.split(r"[^0-9A-Za-z]+", text) if p):
        sep = "_" if name and name[-1].isdigit() and part[0].isdigit() else ""
        name += sep + part[0].upper() + part[1:]
    return name if name and name[0].isalpha() else "Scenario" + name


def _profiles(disc, radii):
    """(W, T) radial profiles at ``radii`` (points x modes), from the public shapes: each
    mode at the angle where its angular function is 1 (cos: 0, sin: pi / 2n)."""
    r = np.atleast_1d(np.asarray(radii, float))
    W = disc.normal_shapes(r, 0.0).copy()
    T = disc.tangential_shapes(r, 0.0).copy()
    T[:, disc.kind == -1] *= -1.0  # sine modes: -T cos(n theta) at theta = 0
    for nn in np.unique(disc.n[disc.n > 0]):
        th = np.pi / (2.0 * nn)
        W_s = disc.normal_shapes(r, np.full(r.shape, th))
        T_c = disc.tangential_shapes(r, np.full(r.shape, th))
        sel_s = (disc.n == nn) & (disc.kind == -1)
        sel_c = (disc.n == nn) & (disc.kind == 1)
        W[:, sel_s] = W_s[:, sel_s]
        T[:, sel_c] = T_c[:, sel_c]
    return W, T


def record_fields(sc: Scenario, s: PinOnDisc | None = None) -> dict:
    """Values of the :class:`BrakeSqueal.Records.PinOnDiscData` fields for a scenario
    (``s``: its system, if already built).

    Parameters
    ----------
    sc : Scenario
        The scenario.
    s : PinOnDisc or None
        Its system (None: built).

    Returns
    -------
    dict
        Field name to value (SI units: rad/s, m, N/m^2, N s/m^2, N; speed in rev/min).
    """
    s = sc.build_system() if s is None else s
    disc, pin, c = s.disc, s.pin, s.contact
    W, T = _profiles(disc, s.radii)
    if not s.disc_tangential_coupling:
        T = np.zeros_like(T)
    masses = disc.masses
    # a tuned disc gets one empty (0 kg) slot: rumoca 0.10.2 has no empty arrays
    Wm = _profiles(disc, [m.radius for m in masses])[0] if masses else np.zeros((1, disc.n_modes))
    r_ldv = rig_scan_radii(disc.inner_radius, disc.outer_radius)[0]
    return {
        "scenario": sc.name,
        "disc_omega": disc.omega,
        "disc_zeta": disc.zeta,
        "disc_nodal_diameters": disc.n,
        "disc_nodal_circles": disc.m,
        "disc_kind": disc.kind,
        "disc_normal_profile": W,
        "disc_tangential_profile": T,
        "inner_radius": disc.inner_radius,
        "outer_radius": disc.outer_radius,
        "mistuning_mass": np.array([m.mass for m in masses] or [0.0]),
        "mistuning_angle": np.array([m.angle for m in masses] or [0.0]),
        "disc_mistuning_profile": Wm,
        "pin_omega": pin.omega,
        "pin_zeta": pin.zeta,
        "pin_shape_x": s.phi_px,
        "pin_shape_y": s.phi_py,
        "pin_load_shape": s.phi_load,
        "pin_depth": pin.depth,
        "nodes": c.nodes,
        "radius": c.radius,
        "normal_stiffness_per_length": c.normal_stiffness_per_length,
        "tangential_stiffness_per_length": c.tangential_stiffness_per_length,
        "normal_damping_per_length": c.normal_damping_per_length,
        "tangential_damping_per_length": c.tangential_damping_per_length,
        "inclination_deg": c.inclination_deg,
        "min_reference_speed": c.min_reference_speed,
        "unilateral": c.unilateral,
        "damping_onset": c.damping_onset,
        "static_load": s.static_load,
        "speed_rpm": float(sc.drive.speed_rpm),
        "ldv_radius": r_ldv,
        "ldv_profile": _profiles(disc, [r_ldv])[0][0],
        "ldv_scan_speed": 2.0 * np.pi * CIRCULAR_SCAN_HZ,
    }


# Modelica literals --------------------------------------------------------------------------
def _num(x) -> str:
    if isinstance(x, (bool, np.bool_)):
        return "true" if x else "false"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    v = float(x)
    if not np.isfinite(v):
        raise ParameterError("modelica_export.value", v, "must be finite")
    return repr(v)


def _vector(v, integer: bool = False, indent: str = "      ") -> str:
    v = np.asarray(v)
    if v.size == 0:
        return "fill(0, 0)" if integer else "fill(0.0, 0)"
    items = [_num(int(x)) if integer else _num(float(x)) for x in v]
    lines = [", ".join(items[i : i + 6]) for i in range(0, len(items), 6)]
    return "{" + (",\n" + indent).join(lines) + "}"


def _matrix(m, columns: int) -> str:
    m = np.asarray(m, float)
    if m.shape[0] == 0:
        return f"fill(0.0, 0, {columns})"
    return "{" + ",\n    ".join(_vector(row) for row in m) + "}"


def _literal(key: str, value) -> str:
    if isinstance(value, str):
        return '"' + value.replace('"', "'") + '"'
    if isinstance(value, (bool, int, float, np.integer, np.floating, np.bool_)):
        return _num(value)
    arr = np.asarray(value)
    if arr.ndim == 2:
        return _matrix(arr, arr.shape[1])
    return _vector(arr, integer=np.issubdtype(arr.dtype, np.integer))


def _friction_source(law: FrictionLaw, name: str, within: str, what: str) -> str:
    """A friction-law class carrying its parameters (the examples redeclare with its name:
    rumoca 0.10.2 drops modifiers on a redeclared class and nested redeclarations)."""
    model = FRICTION_MODELS[law.name]
    mods = ", ".join(f"{f.name} = {_num(getattr(law, f.name))}" for f in fields(law))
    return (
        f'{_within(within)}model {name} "{what}"\n'
        f"  extends BrakeSqueal.Components.FrictionLaws.{model}({mods});\nend {name};\n"
    )


def _drive_source(sc: Scenario, within: str) -> str:
    if sc.drive.profile:
        t = [p[0] for p in sc.drive.profile]
        w = [p[1] for p in sc.drive.profile]
        base = f"SpeedProfile(times = {_vector(t)}, speeds_rpm = {_vector(w)})"
    else:
        base = f"ConstantSpeed(speed_rpm = {_num(float(sc.drive.speed_rpm))})"
    return (
        f'{_within(within)}model RigDrive "Rig drive of scenario {sc.name}"\n'
        f"  extends BrakeSqueal.Sources.{base};\nend RigDrive;\n"
    )


def _within(within: str) -> str:
    return f"within {within};\n" if within else "within ;\n"


def _record_source(within: str, values: dict, source: str) -> str:
    body = ",\n    ".join(f"{k} = {_literal(k, v)}" for k, v in values.items())
    return (
        f'{_within(within)}record Data "Scenario {values["scenario"]}: data of {source}"\n'
        f"  extends BrakeSqueal.Records.PinOnDiscData(\n    {body});\n"
        f'  annotation (Documentation(info = "<html><p>Written by brakesqueal export-modelica from the '
        f'scenario file; regenerate instead of editing.</p></html>"));\nend Data;\n'
    )


def _start_values(sc: Scenario, s: PinOnDisc) -> str:
    """Start values of the scenario's initial state from the Python model (the static
    equilibrium, a linear solve, or the steady sliding state): rumoca 0.10.2 cannot solve
    the library's own initial equations (initial_state = rest) of this index-reduced model."""
    if sc.simulation.initial_state == "rest":
        x = np.concatenate([s.static_equilibrium(), np.zeros(s.n)])
    else:
        x = s.sliding_initial_state()
    nd, n = s.nd, s.n
    return (
        "initial_state = BrakeSqueal.Types.InitialState.given,\n"
        f"    disc_q_start = {_vector(x[:nd])},\n    disc_dq_start = {_vector(x[n : n + nd])},\n"
        f"    pin_q_start = {_vector(x[nd:n])},\n    pin_dq_start = {_vector(x[n + nd :])}"
    )


def _nonlinear_source(sc: Scenario, s: PinOnDisc, pkg: str, within: str) -> str:
    sim = sc.simulation
    return (
        f'{_within(within)}model Nonlinear "Nonlinear pin-on-disc model (eq. 5.3) of scenario {sc.name}"\n'
        f"  extends BrakeSqueal.Examples.BaseClasses.PinOnDiscRig(\n    data = {pkg}.Data(),\n"
        f"    nodes = {sc.contact.nodes},\n    {_start_values(sc, s)},\n"
        f"    redeclare model FrictionLaw = {pkg}.Friction,\n    redeclare model Drive = {pkg}.RigDrive);\n"
        f"  annotation (experiment(StartTime = 0, StopTime = {_num(sim.stop_time)}, "
        f"Interval = {_num(1.0 / sim.sample_rate)}, Tolerance = 1e-08));\nend Nonlinear;\n"
    )


def _linear_source(sc: Scenario, pkg: str, within: str) -> str:
    mu1 = float(sc.build_friction().mu(np.array(1.0)))
    return (
        f'{_within(within)}model Linear "Linear model of scenario {sc.name}: eq. (4.18) with mu = mu(V = 1) = '
        f"{mu1:.6g} and the disc's rotation terms, impulse response\"\n"
        f"  extends BrakeSqueal.Examples.BaseClasses.PinOnDiscRig(\n    data = {pkg}.Data(),\n"
        f"    nodes = {sc.contact.nodes},\n    initial_state = BrakeSqueal.Types.InitialState.given,\n"
        f"    pin_dq_start = impulse*pin_tangential_row,\n    load(static_load = 0),\n"
        f"    contact(unilateral = false),\n    redeclare model FrictionLaw = {pkg}.LinearFriction,\n"
        f"    redeclare model Drive = {pkg}.RigDrive);\n"
        f"  parameter BrakeSqueal.Units.SI.Impulse impulse = {_num(IMPULSE)} "
        f'"Force impulse on the pin tip in the sliding direction (contact centre) at t = 0";\n'
        f"  annotation (experiment(StartTime = 0, StopTime = 0.01, Interval = 1e-05, Tolerance = 1e-08));\n"
        f"end Linear;\n"
    )


def export_modelica(sc: Scenario, out_dir, name: str | None = None, within: str = "") -> ModelicaExport:
    """Write the package ``<out_dir>/<name>/`` (package.mo, package.order, Data.mo,
    Nonlinear.mo, Linear.mo, Friction.mo, LinearFriction.mo, RigDrive.mo) for scenario ``sc``;
    ``within``: the enclosing package
    ('' = top level; e.g. 'BrakeSqueal.Examples' for the library's own examples).

    Parameters
    ----------
    sc : Scenario
        The scenario.
    out_dir : str or os.PathLike
        Folder that receives the package folder.
    name : str or None
        Package name (None: :func:`modelica_name` of the scenario).
    within : str
        The enclosing package ('' = top level).

    Returns
    -------
    ModelicaExport
        The package's name, folder and files.

    Raises
    ------
    ParameterError
        ``name`` is not a Modelica identifier.
    """
    pkg = name or modelica_name(sc.name)
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", pkg):
        raise ParameterError("modelica.name", pkg, "must be a Modelica identifier (letters, digits, _)")
    full = f"{within}.{pkg}" if within else pkg
    d = Path(out_dir) / pkg
    s = sc.build_system()
    law = s.contact.friction
    source = "the Kirchhoff plate" if not sc.disc.modal_file else f"the modal file {Path(sc.disc.modal_file).name}"
    texts = {
        "package.mo": (
            f'{_within(within)}package {pkg} "Scenario {sc.name}, exported by brakesqueal '
            f'export-modelica"\n  annotation (Documentation(info = "<html><p>'
            f'{sc.description.replace(chr(34), chr(39))}</p></html>"));\nend {pkg};\n'
        ),
        "package.order": "Data\nNonlinear\nLinear\nFriction\nLinearFriction\nRigDrive\n",
        "Data.mo": _record_source(full, record_fields(sc, s), source),
        "Nonlinear.mo": _nonlinear_source(sc, s, full, full),
        "Linear.mo": _linear_source(sc, full, full),
        "Friction.mo": _friction_source(law, "Friction", full, f"Friction law of scenario {sc.name}"),
        "LinearFriction.mo": _friction_source(
            ConstantFriction(float(law.mu(np.array(1.0)))),
            "LinearFriction",
            full,
            "Constant friction mu(V = 1) of the linear model",
        ),
        # not "Drive": under rumoca 0.10.2 a class of the rig's replaceable name is not taken
        "RigDrive.mo": _drive_source(sc, full),
    }
    with atomic_folder(d) as tmp:  # the whole package or nothing (an earlier one replaced)
        for fname, text in texts.items():
            (tmp / fname).write_text(text)
    return ModelicaExport(pkg, d, tuple(d / fname for fname in texts))


def cmd_export_modelica(args) -> int:
    """CLI handler: ``brakesqueal export-modelica FILE --out DIR [--name N] [--within P]``.

    Parameters
    ----------
    args : argparse.Namespace
        ``file``, ``out``, ``name`` and ``within``.

    Returns
    -------
    int
        Exit status 0.
    """
    sc = load_scenario(args.file)
    ex = export_modelica(sc, args.out, args.name, args.within)
    print(f"Modelica package {ex.name} ({', '.join(p.name for p in ex.files)}): {ex.directory}")
    return 0
