"""A braking stop: the ``PinOnDiscBrake`` FMU in a quarter-vehicle (``BrakeVehicle`` FMU)
under a plain fixed-step fmpy master (``brakesqueal stop FILE --out DIR``).

A stop scenario is a scenario file (disc, pin, contact as usual) plus a ``[vehicle]``
section (mass, wheel_radius, initial_speed, gear_ratio, load_profile [[t, N], ...],
communication_step, stop_time), validated as strictly as the other sections. Each step:
the vehicle's disc speed, angular acceleration, load and load rate go to the brake, the
brake's mean friction torque over the previous step to the vehicle (Jacobi, both stepped
from t to t + H). Writes ``stop.csv`` (time series, units in the header), ``summary.json``
(where squeal starts, its frequency and level against speed, contact loss, real-time
factor of the brake FMU) and ``stop.ssp`` (the two FMUs as an SSP package: SSP 1.0, the
version fmpy.ssp validates, which libcosim reads as well; the brake's recorded outputs are
connectors, so that a master which records connectors, fmpy.simulate_ssp, returns them).

The parts: the ``[vehicle]`` section (:mod:`.spec`), the fixed-step master of a brake FMU and
the vehicle (:mod:`.pair`), the SSP package and the SSP masters (:mod:`.ssp`), stop.csv and
the summary (:mod:`.summary`); their public names are importable from here as well.
"""

from __future__ import annotations

import json
from pathlib import Path

from ...cosim.metadata import choice_code
from ...cosim.system import DISC_KEYS, PIN_CALIBRATION_KEYS, PIN_KEYS, FmuSystem, Instance, friction_parameters
from ...scenario import Scenario
from .pair import BRAKE_OUT, COLUMNS, VEHICLE_OUT, run_pair
from .spec import VehicleSpec, load_stop, parse_stop, vehicle_parameters
from .ssp import RECORDED, run_stop_fmpy_ssp, run_stop_libcosim, write_pair_ssp
from .summary import summarise_stop, write_csv

__all__ = [
    "VehicleSpec",
    "load_stop",
    "parse_stop",
    "stop_system",
    "run_stop",
    "run_pair",
    "run_stop_libcosim",
    "run_stop_fmpy_ssp",
    "write_stop_ssp",
    "write_pair_ssp",
    "COLUMNS",
    "summarise_stop",
    "brake_parameters",
    "vehicle_parameters",
    "CONNECTIONS",
    "RECORDED",
    "BRAKE_OUT",
    "VEHICLE_OUT",
    "write_csv",
    "run_stop_to",
]


def brake_parameters(sc: Scenario, communication_step: float = 0.0) -> dict:
    """The PinOnDiscBrake FMU's parameter values of a scenario (``section.key``: disc, pin,
    contact with its friction law; choices as the FMU's documented Integer codes).

    Parameters
    ----------
    sc : Scenario
        The scenario (its modal files resolved against its folder).
    communication_step : float
        The declared communication step [s], checked by the FMU at initialization (0: not
        declared).

    Returns
    -------
    dict
        FMU variable name -> value.
    """
    c = sc.contact
    out = {"communication_step": float(communication_step), **_disc_pin_parameters(sc)}
    out.update(
        {
            f"contact.{k}": getattr(c, k)
            for k in (
                "radius",
                "normal_stiffness_per_length",
                "tangential_stiffness_per_length",
                "normal_damping_per_length",
                "tangential_damping_per_length",
                "inclination_deg",
                "location",
                "friction_law",
                "min_reference_speed",
            )
        }
    )
    out["contact.location"] = choice_code("ContactLocation", c.location)  # documented Integer codes
    out["contact.friction_law"] = choice_code("FrictionLaw", c.friction_law)
    out.update(friction_parameters(sc, "contact."))
    return out


def _disc_pin_parameters(sc: Scenario) -> dict:
    """The disc's and the pin's PinOnDiscBrake parameters (``disc.*``, ``pin.*``; modal files as
    absolute paths, mistuning masses and the pin's clamp calibration as indexed entries)."""
    d, p = sc.disc, sc.pin
    out = {f"disc.{k}": getattr(d, k) for k in DISC_KEYS}
    out["disc.modal_file"] = str(sc._path(d.modal_file).resolve()) if d.modal_file else ""
    for k, m in enumerate(d.mistuning):
        out.update(
            {
                f"disc.mistuning_mass[{k}]": m.mass,
                f"disc.mistuning_radius[{k}]": m.radius,
                f"disc.mistuning_angle_deg[{k}]": m.angle_deg,
            }
        )
    out.update({f"pin.{k}": getattr(p, k) for k in PIN_KEYS})
    out["pin.modal_file"] = str(sc._path(p.modal_file).resolve()) if p.modal_file else ""
    for key in PIN_CALIBRATION_KEYS:
        out.update({f"pin.{key}[{k}]": float(v) for k, v in enumerate(getattr(p, key))})
    return out


# vehicle -> brake and brake -> vehicle
CONNECTIONS = (
    ("vehicle.disc_speed", "brake.disc_speed"),
    ("vehicle.disc_acceleration", "brake.disc_acceleration"),
    ("vehicle.normal_load", "brake.normal_load"),
    ("vehicle.normal_load_rate", "brake.normal_load_rate"),
    ("brake.friction_torque", "vehicle.friction_torque"),
)


def stop_system(sc: Scenario, v: VehicleSpec) -> FmuSystem:
    """The two FMUs (``vehicle``, ``brake``) and their :data:`CONNECTIONS`, for the SSP writer.

    Parameters
    ----------
    sc : Scenario
        The brake's scenario.
    v : VehicleSpec
        The vehicle.

    Returns
    -------
    FmuSystem
        The system named ``<scenario name>_stop``.
    """
    brake = Instance("brake", "PinOnDiscBrake", brake_parameters(sc, v.communication_step))
    return FmuSystem(
        f"{sc.name}_stop", (Instance("vehicle", "BrakeVehicle", vehicle_parameters(v)), brake), CONNECTIONS
    )


def run_stop(
    sc: Scenario,
    v: VehicleSpec,
    fmu_dir: str | Path | None = None,
    progress: bool = False,
    stop_time: float | None = None,
) -> dict:
    """The pin-on-disc stop under the fixed-step fmpy master
    (:func:`~brakesqueal.studies.stop.pair.run_pair`).

    Parameters
    ----------
    sc : Scenario
        The brake's scenario.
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
        ``columns`` ({name: array} of :data:`COLUMNS`), ``brake_wall_s``, ``brake_cpu_s`` (the
        brake FMU's doStep calls: wall and process CPU time), ``wall_s``, ``cpu_s`` and
        ``communication_step_s``.
    """
    H = v.communication_step
    return run_pair("PinOnDiscBrake", brake_parameters(sc, H), v, CONNECTIONS, fmu_dir, progress, stop_time)


def write_stop_ssp(
    sc: Scenario, v: VehicleSpec, path: str | Path, fmu_dir: str | Path | None = None, stop_time: float | None = None
) -> Path:
    """``stop.ssp``: the two FMUs and their connections, default experiment and step of ``v``,
    the :data:`RECORDED` outputs as output connectors
    (:func:`~brakesqueal.studies.stop.ssp.write_pair_ssp`).

    Parameters
    ----------
    sc : Scenario
        The brake's scenario.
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
    return write_pair_ssp(stop_system(sc, v), v, path, fmu_dir, stop_time)


def run_stop_to(
    sc: Scenario, v: VehicleSpec, out: str | Path, fmu_dir: str | Path | None = None, progress: bool = True
) -> dict:
    """Run the stop, then write stop.csv, summary.json, the plots and stop.ssp into ``out``.

    Parameters
    ----------
    sc : Scenario
        The brake's scenario.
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
        The summary written (:func:`~brakesqueal.studies.stop.summary.summarise_stop` with the
        scenario's name).
    """
    from ...reports.stop_plots import plot_stop

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    result = run_stop(sc, v, fmu_dir, progress)
    write_csv(out / "stop.csv", result["columns"])
    summary = {"name": sc.name, **summarise_stop(result, v)}
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    plot_stop(result["columns"], out, sc.name)
    write_stop_ssp(sc, v, out / "stop.ssp", fmu_dir)
    return summary
