"""A braking stop of a disc brake: the ``DiscBrake`` FMU in a quarter-vehicle (``BrakeVehicle`` FMU).

A disc-brake stop file names its brake, a disc-brake scenario file (``brake = "..."``, relative
to the stop file; its values are not repeated), and has a ``[vehicle]`` section as a pin-on-disc
stop (:class:`.spec.VehicleSpec`: mass, wheel_radius, initial_speed, gear_ratio,
communication_step, stop_time) with the brake pressure instead of the load:
``pressure_profile = [[t s, p Pa], ...]``, applied as the vehicle's piecewise-linear load
profile of clamp force p x piston area (the brake file's piston). The exchange is that of
:mod:`.pair` (fixed-step Jacobi; the vehicle's disc speed and acceleration, clamp force and its
rate to the brake's wheel_speed, wheel_acceleration, piston_force, piston_force_rate; the
brake's mean friction torque to the vehicle). Writes ``stop.csv``, ``summary.json``, the plots
of :func:`~brakesqueal.reports.stop_plots.plot_stop` and ``stop.ssp`` (SSP 1.0; libcosim reads
it, :func:`.ssp.run_stop_libcosim` runs it).
"""

from __future__ import annotations

import json
from dataclasses import fields, replace
from pathlib import Path

from ...cosim.metadata import choice_code
from ...cosim.system import FmuSystem, Instance
from ...errors import ParameterError
from ...scenario import check_value, read_toml
from ...scenario.disc_brake import DiscBrakeScenario, load_disc_brake_scenario
from .pair import run_pair
from .spec import VehicleSpec, vehicle_parameters
from .ssp import write_pair_ssp
from .summary import summarise_stop, write_csv

__all__ = [
    "load_disc_brake_stop",
    "parse_disc_brake_stop",
    "disc_brake_parameters",
    "disc_brake_stop_system",
    "run_disc_brake_stop",
    "write_disc_brake_stop_ssp",
    "run_disc_brake_stop_to",
    "DISC_BRAKE_CONNECTIONS",
    "cmd_disc_brake_stop",
]

# vehicle -> brake and brake -> vehicle (the clamp force as the piston force; brake_pressure stays 0)
DISC_BRAKE_CONNECTIONS = (
    ("vehicle.disc_speed", "brake.wheel_speed"),
    ("vehicle.disc_acceleration", "brake.wheel_acceleration"),
    ("vehicle.normal_load", "brake.piston_force"),
    ("vehicle.normal_load_rate", "brake.piston_force_rate"),
    ("brake.friction_torque", "vehicle.friction_torque"),
)
_SECTIONS = ("disc", "pad", "support", "contact", "load")


def parse_disc_brake_stop(data: dict, base_dir: str = ".") -> tuple[DiscBrakeScenario, VehicleSpec]:
    """(brake scenario, vehicle) of a parsed disc-brake stop document (module docstring).

    Parameters
    ----------
    data : dict
        The document: ``name``, ``description``, ``brake`` (path), ``[vehicle]``.
    base_dir : str
        Folder the brake path is relative to.

    Returns
    -------
    tuple
        (DiscBrakeScenario, VehicleSpec) with the load profile in N.
    """
    for key in data:
        if key not in ("name", "description", "brake", "vehicle"):
            raise ParameterError(key, data[key], "unknown key; allowed: brake, description, name, vehicle")
    brake = data.get("brake")
    if not isinstance(brake, str) or not (Path(base_dir) / brake).is_file():
        raise ParameterError("brake", brake, "must name a disc-brake scenario file (relative to the stop file)")
    sc = load_disc_brake_scenario(Path(base_dir) / brake)
    table = data.get("vehicle")
    if not isinstance(table, dict):
        raise ParameterError("vehicle", table, "a disc-brake stop needs a [vehicle] table")
    known = {f.name: f.default for f in fields(VehicleSpec) if f.name != "load_profile"}
    values = {}
    for key, value in table.items():
        if key == "pressure_profile":
            continue
        if key not in known:
            raise ParameterError(
                f"vehicle.{key}", value, "unknown key; allowed: " + ", ".join(sorted([*known, "pressure_profile"]))
            )
        values[key] = check_value(f"vehicle.{key}", value, known[key])
    profile = table.get("pressure_profile", [[0.0, sc.get("load").pressure]])
    if not isinstance(profile, list) or not all(isinstance(p, list) and len(p) == 2 for p in profile):
        raise ParameterError("vehicle.pressure_profile", profile, "must be [[t_s, p_Pa], ...]")
    for _t, p in profile:
        if not (isinstance(p, (int, float)) and 0.0 <= p <= 1e8):
            raise ParameterError("vehicle.pressure_profile", p, "pressures must be in [0, 1e8] Pa")
    values["load_profile"] = tuple((float(t), float(p) * sc.piston_area) for t, p in profile)
    name = data.get("name", "disc_brake_stop")
    return replace(sc, name=str(name), description=str(data.get("description", sc.description))), VehicleSpec(**values)


def load_disc_brake_stop(path: str | Path) -> tuple[DiscBrakeScenario, VehicleSpec]:
    """Read and validate a disc-brake stop file.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    tuple
        (DiscBrakeScenario, VehicleSpec).
    """
    path = Path(path)
    return parse_disc_brake_stop(read_toml(path), str(path.parent))


def disc_brake_parameters(sc: DiscBrakeScenario, communication_step: float = 0.0) -> dict:
    """DiscBrake FMU parameter values (``section.key``) of a disc-brake scenario, and the declared
    communication step (0: not declared).

    Parameters
    ----------
    sc : DiscBrakeScenario
    communication_step : float
        [s]

    Returns
    -------
    dict
    """
    out = {"communication_step": float(communication_step)}
    for sec in _SECTIONS:
        spec = sc.get(sec)
        for f in fields(spec):
            value = getattr(spec, f.name)
            if f.name in ("friction_material", "backplate_material"):
                out.update({f"pad.{f.name}.{k}": v for k, v in value.items()})
            elif f.name == "friction":
                law = spec.friction_law
                out.update({f"contact.friction.{law}.{k}": float(v) for k, v in value.items()})
            elif f.name == "friction_law":
                out["contact.friction_law"] = choice_code("FrictionLaw", value)
            elif f.name in ("outline", "modal_file_outboard", "modal_file_inboard"):
                if value:  # the FMU builds sector pads of the project's FE only
                    raise ParameterError(f"pad.{f.name}", value, "is not supported by the DiscBrake FMU")
            else:
                out[f"{sec}.{f.name}"] = value
    return out


def disc_brake_stop_system(sc: DiscBrakeScenario, v: VehicleSpec) -> FmuSystem:
    """The two FMUs (``vehicle``, ``brake``) and :data:`DISC_BRAKE_CONNECTIONS`, for the SSP writer.

    Parameters
    ----------
    sc : DiscBrakeScenario
        The brake.
    v : VehicleSpec
        The vehicle.

    Returns
    -------
    FmuSystem
        The system named ``<scenario name>_stop``.
    """
    brake = Instance("brake", "DiscBrake", disc_brake_parameters(sc, v.communication_step))
    return FmuSystem(
        f"{sc.name}_stop", (Instance("vehicle", "BrakeVehicle", vehicle_parameters(v)), brake), DISC_BRAKE_CONNECTIONS
    )


def run_disc_brake_stop(
    sc: DiscBrakeScenario,
    v: VehicleSpec,
    fmu_dir: str | Path | None = None,
    progress: bool = False,
    stop_time: float | None = None,
) -> dict:
    """The stop under the fixed-step fmpy master of :func:`.pair.run_pair`.

    Parameters
    ----------
    sc : DiscBrakeScenario
        The brake.
    v : VehicleSpec
        The vehicle, the communication step and the end of the run.
    fmu_dir : str or Path or None
        FMU folder (built there if stale; None: the default folder).
    progress : bool
        Print a progress line every 5 % of the run.
    stop_time : float or None
        End of the run [s] (None: ``v.stop_time``).

    Returns
    -------
    dict
        The run (:func:`.pair.run_pair`: columns and timings).
    """
    return run_pair(
        "DiscBrake",
        disc_brake_parameters(sc, v.communication_step),
        v,
        DISC_BRAKE_CONNECTIONS,
        fmu_dir,
        progress,
        stop_time,
    )


def write_disc_brake_stop_ssp(
    sc: DiscBrakeScenario,
    v: VehicleSpec,
    path: str | Path,
    fmu_dir: str | Path | None = None,
    stop_time: float | None = None,
) -> Path:
    """``stop.ssp`` of the disc-brake stop (:func:`.ssp.write_pair_ssp`).

    Parameters
    ----------
    sc : DiscBrakeScenario
        The brake.
    v : VehicleSpec
        The vehicle.
    path : str or Path
        The package to write (atomically).
    fmu_dir : str or Path or None
        FMU folder (built there if stale; None: the default folder).
    stop_time : float or None
        The default experiment's stop time [s] (None: ``v.stop_time``).

    Returns
    -------
    Path
        The package written.
    """
    return write_pair_ssp(disc_brake_stop_system(sc, v), v, path, fmu_dir, stop_time)


def run_disc_brake_stop_to(
    sc: DiscBrakeScenario, v: VehicleSpec, out: str | Path, fmu_dir: str | Path | None = None, progress: bool = True
) -> dict:
    """Run, then write stop.csv, summary.json, the plots and stop.ssp into ``out``.

    Parameters
    ----------
    sc : DiscBrakeScenario
        The brake.
    v : VehicleSpec
        The vehicle.
    out : str or Path
        Output folder (created).
    fmu_dir : str or Path or None
        FMU folder (built there if stale; None: the default folder).
    progress : bool
        Print progress lines.

    Returns
    -------
    dict
        The summary written (:func:`.summary.summarise_stop`, the scenario's name, ``brake``).
    """
    from ...reports.stop_plots import plot_stop

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    result = run_disc_brake_stop(sc, v, fmu_dir, progress)
    write_csv(out / "stop.csv", result["columns"])
    summary = {"name": sc.name, "brake": "DiscBrake", **summarise_stop(result, v)}
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    plot_stop(result["columns"], out, sc.name)
    write_disc_brake_stop_ssp(sc, v, out / "stop.ssp", fmu_dir)
    return summary


def cmd_disc_brake_stop(args) -> int:
    """``brakesqueal disc-brake-stop FILE --out DIR [--fmus DIR] [--quiet]``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (file, out, fmus, quiet).

    Returns
    -------
    int
        Exit status 0 (bad input raises).
    """
    sc, vehicle = load_disc_brake_stop(args.file)
    s = run_disc_brake_stop_to(sc, vehicle, args.out, args.fmus, progress=not args.quiet)
    for k in (
        "stop_time_s",
        "squeal_start_time_s",
        "squeal_end_time_s",
        "squeal_frequency_min_hz",
        "squeal_frequency_max_hz",
        "vibration_level_max_db",
        "held_from_time_s",
        "realtime_factor",
        "brake_wall_s",
    ):
        print(f"  {k:36s} {s[k]}")
    print(f"results in {args.out}")
    return 0
