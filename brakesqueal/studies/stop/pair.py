"""A brake FMU and the quarter vehicle (``BrakeVehicle`` FMU) under a plain fixed-step fmpy
master: each communication step the vehicle's disc speed, angular acceleration, load and load
rate go to the brake, the brake's mean friction torque over the previous step to the vehicle
(Jacobi, both stepped from t to t + H); the outputs of :data:`COLUMNS` are recorded at every
communication point.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ...components.drive import RPM
from .spec import VehicleSpec, vehicle_parameters

__all__ = ["BRAKE_OUT", "VEHICLE_OUT", "COLUMNS", "run_pair"]

# brake outputs recorded each step (name, unit), then the vehicle's
BRAKE_OUT = (
    ("friction_torque", "N m"),
    ("normal_force", "N"),
    ("friction_coefficient", "-"),
    ("relative_velocity", "m/s"),
    ("vibration_level", "m/s"),
    ("vibration_level_db", "dB"),
    ("squeal_frequency", "Hz"),
    ("contact_loss_fraction", "-"),
    ("disc_normal_velocity", "m/s"),
)
VEHICLE_OUT = (
    ("vehicle_speed", "m/s"),
    ("disc_speed", "rad/s"),
    ("disc_acceleration", "rad/s^2"),
    ("normal_load", "N"),
    ("normal_load_rate", "N/s"),
    ("distance", "m"),
)
COLUMNS = (
    ("time", "s"),
    *VEHICLE_OUT,
    *BRAKE_OUT,
    ("squeal", "-"),
    ("contact_loss", "-"),
    ("held", "-"),
    ("internal_steps", "-"),
)


def run_pair(
    brake_model: str,
    brake_params: dict,
    v: VehicleSpec,
    connections,
    fmu_dir: str | Path | None = None,
    progress: bool = False,
    stop_time: float | None = None,
) -> dict:
    """A brake FMU and the BrakeVehicle FMU under a plain fixed-step fmpy master (Jacobi: the
    module docstring).

    Parameters
    ----------
    brake_model : str
        The brake FMU's model name (``PinOnDiscBrake``, ``DiscBrake``).
    brake_params : dict
        Its parameter values (FMU variable name -> value).
    v : VehicleSpec
        The vehicle, the communication step and the end of the run.
    connections : sequence of (str, str)
        As :data:`brakesqueal.studies.stop.run.CONNECTIONS`: vehicle outputs -> brake inputs,
        the brake's ``friction_torque`` -> the vehicle.
    fmu_dir : str or Path or None
        FMU folder (built there if stale; None: the default folder).
    progress : bool
        Print a progress line every 5 % of the run.
    stop_time : float or None
        End of the run [s] (None: ``v.stop_time``).

    Returns
    -------
    dict
        ``columns`` ({name: array} of :data:`COLUMNS`, one row per communication point),
        ``brake_wall_s`` and ``brake_cpu_s`` (the brake's doStep calls: wall and process CPU
        time), ``wall_s``, ``cpu_s`` (the whole run) and ``communication_step_s``.
    """
    from ...cosim.build import build_fmus
    from ...cosim.fmu import FmuInstance

    paths = build_fmus(fmu_dir)
    H, T_end = v.communication_step, v.stop_time if stop_time is None else stop_time
    n = int(round(T_end / H))
    cpu0, wall0 = time.process_time(), time.perf_counter()
    veh, brk = FmuInstance(paths["BrakeVehicle"], "vehicle"), FmuInstance(paths[brake_model], "brake")
    try:
        v_out, b_in = _initialise(veh, brk, v, brake_params, connections)
        data = np.zeros((n + 1, len(COLUMNS)))
        record = _recorder(veh, brk, data)
        brake_wall = brake_cpu = 0.0
        record(0, 0.0)
        for i in range(n):
            t = i * H
            b_in.set(v_out.get())
            c, cc = time.perf_counter(), time.process_time()
            brk.step(t, H)
            brake_wall += time.perf_counter() - c
            brake_cpu += time.process_time() - cc
            veh.step(t, H)
            record(i + 1, (i + 1) * H)
            if progress and (i + 1) % max(1, n // 20) == 0:
                print(
                    f"  t = {(i + 1) * H:.3f} s  disc {data[i + 1, 2] / RPM:6.2f} rev/min  "
                    f"{data[i + 1, 1 + len(VEHICLE_OUT) + 5]:6.1f} dB  brake wall {brake_wall:.1f} s",
                    flush=True,
                )
    finally:
        veh.close()
        brk.close()
    return {
        "columns": {name: data[:, k] for k, (name, _) in enumerate(COLUMNS)},
        "brake_wall_s": brake_wall,
        "brake_cpu_s": brake_cpu,
        "wall_s": time.perf_counter() - wall0,
        "cpu_s": time.process_time() - cpu0,
        "communication_step_s": H,
    }


def _initialise(veh, brk, v: VehicleSpec, brake_params: dict, connections):
    """Both instances set up and initialised, the brake's inputs taken from the vehicle at t = 0;
    returns the ports (vehicle outputs, brake inputs) of the connections to the brake."""
    for inst, params in ((veh, vehicle_parameters(v)), (brk, brake_params)):
        inst.set_parameters(params)
        inst.setup(0.0)
        inst.enter_initialization()
    veh.exit_initialization()
    links = [(a.split(".")[1], b.split(".")[1]) for a, b in connections if b.startswith("brake.")]
    v_out, b_in = veh.port([a for a, _ in links]), brk.port([b for _, b in links])
    b_in.set(v_out.get())
    brk.exit_initialization()
    return v_out, b_in


def _recorder(veh, brk, data: np.ndarray):
    """``record(i, t)``: the brake's friction torque to the vehicle, then row i of ``data`` (the
    outputs of :data:`COLUMNS` at time t)."""
    torque_out, torque_in = brk.port(["friction_torque"]), veh.port(["friction_torque"])
    rec_v, rec_b = veh.port([k for k, _ in VEHICLE_OUT]), brk.port([k for k, _ in BRAKE_OUT])
    flags = [brk.vr(k) for k in ("squeal", "contact_loss", "held")]
    steps_vr = [brk.vr("internal_steps")]

    def record(i, t):
        torque_in.set(torque_out.get())
        data[i, 0] = t
        data[i, 1 : 1 + len(VEHICLE_OUT)] = rec_v.get()
        j = 1 + len(VEHICLE_OUT)
        data[i, j : j + len(BRAKE_OUT)] = rec_b.get()
        data[i, j + len(BRAKE_OUT) : j + len(BRAKE_OUT) + 3] = brk.fmu.getBoolean(flags)
        data[i, -1] = brk.fmu.getInteger(steps_vr)[0]

    return record
