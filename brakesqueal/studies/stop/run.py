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
"""
from __future__ import annotations

import csv
import json
import time
import zipfile
from dataclasses import dataclass, fields
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np

from ...assembly.brake import squeal_criterion
from ...components.drive import RPM
from ...components.vehicle import QuarterVehicle
from ...cosim.metadata import choice_code
from ...cosim.system import FmuSystem, Instance, friction_parameters
from ...errors import ParameterError, check_positive
from ...scenario import Scenario, check_value, parse_scenario, read_toml

__all__ = ["VehicleSpec", "load_stop", "parse_stop", "stop_system", "run_stop", "run_pair", "run_stop_libcosim",
           "run_stop_fmpy_ssp", "write_stop_ssp", "write_pair_ssp", "COLUMNS", "summarise_stop"]

_DEFAULT = QuarterVehicle()


@dataclass(frozen=True)
class VehicleSpec:
    """[vehicle] of a stop scenario (defaults: :class:`QuarterVehicle`)."""

    mass: float = _DEFAULT.mass
    wheel_radius: float = _DEFAULT.wheel_radius
    initial_speed: float = _DEFAULT.initial_speed
    gear_ratio: float = _DEFAULT.gear_ratio
    load_profile: tuple = _DEFAULT.load_profile
    communication_step: float = 1e-3  # [s]
    stop_time: float = 6.0  # end of the run [s]

    def __post_init__(self):
        check_positive("vehicle.communication_step", self.communication_step, "s")
        check_positive("vehicle.stop_time", self.stop_time, "s")
        self.vehicle()

    def vehicle(self) -> QuarterVehicle:
        return QuarterVehicle(self.mass, self.wheel_radius, self.initial_speed, self.gear_ratio,
                              tuple(tuple(p) if isinstance(p, list) else p for p in self.load_profile))


# brake outputs recorded each step (name, unit), then the vehicle's
BRAKE_OUT = (("friction_torque", "N m"), ("normal_force", "N"), ("friction_coefficient", "-"),
             ("relative_velocity", "m/s"), ("vibration_level", "m/s"), ("vibration_level_db", "dB"),
             ("squeal_frequency", "Hz"), ("contact_loss_fraction", "-"), ("disc_normal_velocity", "m/s"))
VEHICLE_OUT = (("vehicle_speed", "m/s"), ("disc_speed", "rad/s"), ("disc_acceleration", "rad/s^2"),
               ("normal_load", "N"), ("normal_load_rate", "N/s"), ("distance", "m"))
COLUMNS = (("time", "s"), *VEHICLE_OUT, *BRAKE_OUT, ("squeal", "-"), ("contact_loss", "-"), ("held", "-"),
           ("internal_steps", "-"))


def parse_stop(data: dict, base_dir: str = ".") -> tuple[Scenario, VehicleSpec]:
    """(scenario without [vehicle], vehicle) from a parsed TOML document."""
    data = dict(data)
    if "vehicle" not in data:
        raise ParameterError("vehicle", None, "a stop scenario needs a [vehicle] section")
    table = data.pop("vehicle")
    if not isinstance(table, dict):
        raise ParameterError("vehicle", table, "must be a table")
    known = {f.name: f.default for f in fields(VehicleSpec)}
    for key in table:
        if key not in known:
            raise ParameterError(f"vehicle.{key}", table[key], "unknown key; allowed: " + ", ".join(sorted(known)))
    values = {k: check_value(f"vehicle.{k}", v, known[k]) for k, v in table.items()}
    return parse_scenario(data, base_dir), VehicleSpec(**values)


def load_stop(path: str | Path) -> tuple[Scenario, VehicleSpec]:
    path = Path(path)
    return parse_stop(read_toml(path), str(path.parent))


def brake_parameters(sc: Scenario, communication_step: float = 0.0) -> dict:
    """PinOnDiscBrake parameter values (``section.key``) of a scenario, and the declared
    communication step (checked by the FMU at initialization; 0: not declared)."""
    d, p, c = sc.disc, sc.pin, sc.contact
    out = {"communication_step": float(communication_step)}
    out.update({f"disc.{k}": getattr(d, k) for k in ("outer_radius", "inner_radius", "thickness", "youngs_modulus",
                                                "density", "poisson_ratio", "max_frequency", "damping_ratio",
                                                "tangential_coupling")})
    out["disc.modal_file"] = str(sc._path(d.modal_file).resolve()) if d.modal_file else ""
    for k, m in enumerate(d.mistuning):
        out.update({f"disc.mistuning_mass[{k}]": m.mass, f"disc.mistuning_radius[{k}]": m.radius,
                    f"disc.mistuning_angle_deg[{k}]": m.angle_deg})
    out.update({f"pin.{k}": getattr(p, k) for k in ("length", "width", "depth", "youngs_modulus", "density",
                                                   "poisson_ratio", "elements", "max_frequency",
                                                   "other_damping_ratio", "carriage_mass")})
    out["pin.modal_file"] = str(sc._path(p.modal_file).resolve()) if p.modal_file else ""
    for key in ("frequencies_y", "frequencies_z", "damping_y", "damping_z"):
        out.update({f"pin.{key}[{k}]": float(v) for k, v in enumerate(getattr(p, key))})
    out.update({f"contact.{k}": getattr(c, k) for k in ("radius", "normal_stiffness_per_length",
                                                       "tangential_stiffness_per_length", "normal_damping_per_length",
                                                       "tangential_damping_per_length", "inclination_deg", "location",
                                                       "friction_law", "min_reference_speed")})
    out["contact.location"] = choice_code("ContactLocation", c.location)  # documented Integer codes
    out["contact.friction_law"] = choice_code("FrictionLaw", c.friction_law)
    out.update(friction_parameters(sc, "contact."))
    return out


def vehicle_parameters(v: VehicleSpec) -> dict:
    return {"mass": v.mass, "wheel_radius": v.wheel_radius, "initial_speed": v.initial_speed,
            "gear_ratio": v.gear_ratio, "load_profile_points": len(v.load_profile),
            **{f"load_profile_time[{k}]": float(t) for k, (t, _) in enumerate(v.load_profile)},
            **{f"load_profile_load[{k}]": float(n) for k, (_, n) in enumerate(v.load_profile)}}


# vehicle -> brake and brake -> vehicle
CONNECTIONS = (("vehicle.disc_speed", "brake.disc_speed"), ("vehicle.disc_acceleration", "brake.disc_acceleration"),
               ("vehicle.normal_load", "brake.normal_load"), ("vehicle.normal_load_rate", "brake.normal_load_rate"),
               ("brake.friction_torque", "vehicle.friction_torque"))


def stop_system(sc: Scenario, v: VehicleSpec) -> FmuSystem:
    """The two FMUs and their connections (for the SSP writer)."""
    brake = Instance("brake", "PinOnDiscBrake", brake_parameters(sc, v.communication_step))
    return FmuSystem(f"{sc.name}_stop", (Instance("vehicle", "BrakeVehicle", vehicle_parameters(v)), brake),
                     CONNECTIONS)


def run_stop(sc: Scenario, v: VehicleSpec, fmu_dir: str | Path | None = None, progress: bool = False,
             stop_time: float | None = None) -> dict:
    """Run the stop under fmpy; returns {'columns': {name: array}, 'brake_wall_s', 'brake_cpu_s', 'wall_s',
    'cpu_s'} (the brake FMU's doStep calls: wall and process CPU time)."""
    H = v.communication_step
    return run_pair("PinOnDiscBrake", brake_parameters(sc, H), v, CONNECTIONS, fmu_dir, progress, stop_time)


def run_pair(brake_model: str, brake_params: dict, v: VehicleSpec, connections, fmu_dir: str | Path | None = None,
             progress: bool = False, stop_time: float | None = None) -> dict:
    """A brake FMU (``brake_model`` with ``brake_params``) and the BrakeVehicle of ``v`` under a
    plain fixed-step fmpy master (Jacobi, the module docstring); ``connections`` as
    :data:`CONNECTIONS` (vehicle outputs -> brake inputs, the brake's friction_torque -> the
    vehicle). Returns {'columns': {name: array} (:data:`COLUMNS`), 'brake_wall_s', 'brake_cpu_s',
    'wall_s', 'cpu_s', 'communication_step_s'}."""
    from ...cosim.build import build_fmus
    from ...cosim.fmu import FmuInstance

    paths = build_fmus(fmu_dir)
    H, T_end = v.communication_step, v.stop_time if stop_time is None else stop_time
    n = int(round(T_end / H))
    cpu0, wall0 = time.process_time(), time.perf_counter()
    veh, brk = FmuInstance(paths["BrakeVehicle"], "vehicle"), FmuInstance(paths[brake_model], "brake")
    try:
        for inst, params in ((veh, vehicle_parameters(v)), (brk, brake_params)):
            inst.set_parameters(params)
            inst.setup(0.0)
            inst.enter_initialization()
        veh.exit_initialization()
        links = [(a.split(".")[1], b.split(".")[1]) for a, b in connections if b.startswith("brake.")]
        v_out, b_in = veh.port([a for a, _ in links]), brk.port([b for _, b in links])
        b_in.set(v_out.get())
        brk.exit_initialization()
        torque_out, torque_in = brk.port(["friction_torque"]), veh.port(["friction_torque"])
        rec_v, rec_b = veh.port([k for k, _ in VEHICLE_OUT]), brk.port([k for k, _ in BRAKE_OUT])
        flags = [brk.vr(k) for k in ("squeal", "contact_loss", "held")]
        steps_vr = [brk.vr("internal_steps")]
        data = np.zeros((n + 1, len(COLUMNS)))
        brake_wall = brake_cpu = 0.0

        def record(i, t):
            torque_in.set(torque_out.get())
            data[i, 0] = t
            data[i, 1:1 + len(VEHICLE_OUT)] = rec_v.get()
            j = 1 + len(VEHICLE_OUT)
            data[i, j:j + len(BRAKE_OUT)] = rec_b.get()
            data[i, j + len(BRAKE_OUT):j + len(BRAKE_OUT) + 3] = brk.fmu.getBoolean(flags)
            data[i, -1] = brk.fmu.getInteger(steps_vr)[0]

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
                print(f"  t = {(i + 1) * H:.3f} s  disc {data[i + 1, 2] / RPM:6.2f} rev/min  "
                      f"{data[i + 1, 1 + len(VEHICLE_OUT) + 5]:6.1f} dB  brake wall {brake_wall:.1f} s", flush=True)
    finally:
        veh.close()
        brk.close()
    return {"columns": {name: data[:, k] for k, (name, _) in enumerate(COLUMNS)}, "brake_wall_s": brake_wall,
            "brake_cpu_s": brake_cpu, "wall_s": time.perf_counter() - wall0, "cpu_s": time.process_time() - cpu0,
            "communication_step_s": H}


# outputs recorded by an SSP master: output connectors of the stop's SSP besides the connected ones
RECORDED = {"brake": (*(k for k, _ in BRAKE_OUT if k != "friction_torque"), "squeal", "contact_loss", "held",
                      "internal_steps"),
            "vehicle": ("vehicle_speed", "distance")}


def write_stop_ssp(sc: Scenario, v: VehicleSpec, path: str | Path, fmu_dir: str | Path | None = None,
                   stop_time: float | None = None) -> Path:
    """``stop.ssp``: the two FMUs and their connections (SSP 1.0: fmpy.ssp validates 1.x only,
    libcosim reads it as well), default experiment and step of ``v``, and the
    :data:`RECORDED` outputs as output connectors (no connection needs them; a master that
    records only connectors, fmpy.simulate_ssp, then returns them)."""
    return write_pair_ssp(stop_system(sc, v), v, path, fmu_dir, stop_time)


def write_pair_ssp(system: FmuSystem, v: VehicleSpec, path: str | Path, fmu_dir: str | Path | None = None,
                   stop_time: float | None = None) -> Path:
    """A brake FMU (instance ``brake``) and the ``vehicle`` as an SSP 1.0 package (as
    :func:`write_stop_ssp`: the :data:`RECORDED` outputs as output connectors)."""
    from ..._io import atomic_path
    from ...cosim.ssp import write_ssp
    from ...cosim.ssp_format import SSD_FILE, qname

    path = write_ssp(system, path, fmu_dir, version="1.0", start_time=0.0,
                     stop_time=v.stop_time if stop_time is None else stop_time, step_size=v.communication_step)
    with zipfile.ZipFile(path) as zf:
        members = [(info, zf.read(info)) for info in zf.infolist()]
    root = ET.fromstring(dict((i.filename, d) for i, d in members)[SSD_FILE])
    for comp in root.iter(qname("ssd", "Component")):
        connectors = comp.find(qname("ssd", "Connectors"))
        for name in RECORDED[comp.get("name")]:
            kind = "Boolean" if name in ("squeal", "contact_loss", "held") else \
                "Integer" if name == "internal_steps" else "Real"
            ET.SubElement(ET.SubElement(connectors, qname("ssd", "Connector"), {"name": name, "kind": "output"}),
                          qname("ssc", kind))
    ET.indent(root)
    with atomic_path(path, param="path") as tmp:
        with zipfile.ZipFile(tmp, "w") as zf:
            for info, data in members:
                zf.writestr(info, ET.tostring(root, encoding="UTF-8", xml_declaration=True)
                            if info.filename == SSD_FILE else data, compress_type=info.compress_type)
    return path


def run_stop_fmpy_ssp(ssp: str | Path, v: VehicleSpec, stop_time: float, step: float) -> dict:
    """The stop's SSP package (:func:`write_stop_ssp`) under ``fmpy.ssp.simulation.simulate_ssp``,
    a fixed-step Jacobi master like :func:`run_stop`; {name: array} at every step end (the
    vehicle's outputs, the brake's :data:`RECORDED` and torque). fmpy ignores the package's
    parameter bindings: they go in as its ``parameter_set`` (Booleans as bools: fmpy makes
    any text True; it sets no String, so a non-empty one is refused), with the brake's
    input start values from the vehicle at t = 0 (its initial state). What stays fmpy's:
    every connector is 0 during the first step (the brake sees disc speed 0 and load 0, the
    vehicle torque 0), and a step's results are stamped with its start time (shifted here)."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

    convert = {"Real": float, "Integer": int, "Boolean": lambda text: text.strip().lower() in ("true", "1")}
    pset = ParameterSet(name="stop")
    for comp in read_ssd(str(ssp)).system.elements:
        for p in (p for b in comp.parameterBindings for pv in b.parameterValues for p in pv.parameters):
            if p.type == "String":
                if p.value:
                    raise ParameterError(f"{comp.name}.{p.name}", p.value, "must be empty under fmpy.simulate_ssp "
                                                                         "(it sets no String); use libcosim")
                continue
            pset.parameters.append(Parameter(name=f"{comp.name}.{p.name}", type=p.type, value=convert[p.type](p.value)))
    veh = v.vehicle()
    for name, value in (("disc_speed", veh.disc_speed(veh.initial_speed)), ("normal_load", veh.load(0.0)),
                        ("normal_load_rate", veh.load_rate(0.0))):
        pset.parameters.append(Parameter(name=f"brake.{name}", type="Real", value=float(value)))
    n = int(round(stop_time / step))
    res = simulate_ssp(str(ssp), stop_time=(n - 0.5) * step, step_size=step, parameter_set=pset)  # n steps
    out = {"time": res["time"] + step}
    for name in res.dtype.names[1:]:
        inst, key = name.split(".", 1)
        if (inst == "vehicle" and key in dict(VEHICLE_OUT)) or (inst == "brake" and (key in RECORDED["brake"]
                                                                                   or key == "friction_torque")):
            out[key] = res[name].astype(float)
    return out


def run_stop_libcosim(ssp: str | Path, stop_time: float, step: float, names=("disc_speed", "friction_torque",
                                                                              "vibration_level", "squeal_frequency")):
    """The SSP package under libcosim (fixed step); {name: array} at every step end (the
    vehicle's outputs for disc_speed and normal_load, the brake's otherwise)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(str(ssp))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    idx = {i.name.decode(): i.index for i in ex.slave_infos()}
    refs = {inst: {v.name.decode(): v.reference for v in ex.slave_variables(idx[inst])} for inst in idx}
    owner = {k: ("vehicle" if k in dict(VEHICLE_OUT) else "brake") for k in names}
    out = {k: [] for k in ("time", *names)}
    for i in range(int(round(stop_time / step))):
        if not ex.step(1):
            raise ParameterError("libcosim", str(ssp), f"step {i} failed")
        out["time"].append((i + 1) * step)
        for k in names:
            out[k].append(obs.last_real_values(idx[owner[k]], [refs[owner[k]][k]])[0])
    return {k: np.array(v) for k, v in out.items()}


def write_csv(path: Path, cols: dict) -> None:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([f"{name} [{unit}]" for name, unit in COLUMNS])
        for row in zip(*(cols[name] for name, _ in COLUMNS)):
            w.writerow([f"{x:.9g}" for x in row])


def summarise_stop(result: dict, v: VehicleSpec, bin_rpm: float = 5.0) -> dict:
    """Headline numbers of a stop (``summary.json``)."""
    c = result["columns"]
    t, rpm = c["time"], c["disc_speed"] / RPM
    squeal, lost = c["squeal"] > 0.5, c["contact_loss"] > 0.5
    k_lost = np.flatnonzero(lost)
    clean = squeal & (np.arange(t.size) > (k_lost[-1] if k_lost.size else -1))  # squeal, contact kept from then on
    rest = np.flatnonzero(c["vehicle_speed"] <= 0.0)
    f_sq = c["squeal_frequency"][squeal & (c["squeal_frequency"] > 0)]

    def first(mask):
        k = np.flatnonzero(mask)
        return (float(t[k[0]]), float(rpm[k[0]])) if k.size else (None, None)

    def last(mask):
        k = np.flatnonzero(mask)
        return (float(t[k[-1]]), float(rpm[k[-1]])) if k.size else (None, None)

    bins = []
    edges = np.arange(0.0, max(rpm.max(), bin_rpm) + bin_rpm, bin_rpm)
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (rpm > lo) & (rpm <= hi) & (t > 0)
        if sel.any():
            f = c["squeal_frequency"][sel & squeal]
            bins.append({"disc_speed_rpm": [float(lo), float(hi)], "time_s": [float(t[sel].min()), float(t[sel].max())],
                         "squeal_fraction": float(np.mean(squeal[sel])),
                         "vibration_level_db_mean": float(np.mean(c["vibration_level_db"][sel])),
                         "vibration_level_mean_m_per_s": float(np.mean(c["vibration_level"][sel])),
                         "squeal_frequency_mean_hz": float(np.mean(f)) if f.size else None,
                         "contact_loss_fraction": float(np.mean(c["contact_loss_fraction"][sel])),
                         "friction_torque_mean_Nm": float(np.mean(c["friction_torque"][sel]))})
    simulated = float(t[-1])
    return {
        "communication_step_s": result["communication_step_s"], "simulated_s": simulated,
        "initial_disc_speed_rpm": float(rpm[0]), "stop_time_s": float(t[rest[0]]) if rest.size else None,
        "stopping_distance_m": float(c["distance"][rest[0]]) if rest.size else float(c["distance"][-1]),
        "squeal_start_time_s": first(squeal)[0], "squeal_start_speed_rpm": first(squeal)[1],
        "squeal_in_contact_from_time_s": first(clean)[0], "squeal_in_contact_from_speed_rpm": first(clean)[1],
        "squeal_end_time_s": last(squeal)[0], "squeal_end_speed_rpm": last(squeal)[1],
        "contact_loss_first_time_s": first(lost)[0], "contact_loss_last_time_s": last(lost)[0],
        "contact_loss_last_speed_rpm": last(lost)[1], "contact_loss_time_fraction": float(np.mean(lost)),
        "squeal_present": bool(squeal.any()),
        "squeal_criterion": squeal_criterion(),
        "squeal_frequency_min_hz": float(f_sq.min()) if f_sq.size else None,
        "squeal_frequency_max_hz": float(f_sq.max()) if f_sq.size else None,
        "vibration_level_max_db": float(c["vibration_level_db"].max()),
        "held_from_time_s": first(c["held"] > 0.5)[0], "held_from_speed_rpm": first(c["held"] > 0.5)[1],
        "by_speed": bins, "internal_steps": int(c["internal_steps"][-1]),
        "brake_wall_s": result["brake_wall_s"], "realtime_factor": simulated / result["brake_wall_s"],
        # the same per CPU second of those calls: what a core of its own would give
        "brake_cpu_s": result.get("brake_cpu_s"),
        "realtime_factor_cpu": simulated / result["brake_cpu_s"] if result.get("brake_cpu_s") else None,
        "wall_s": result["wall_s"], "process_cpu_s": result["cpu_s"],
        "vehicle": {"mass_kg": v.mass, "wheel_radius_m": v.wheel_radius, "initial_speed_m_per_s": v.initial_speed,
                    "gear_ratio": v.gear_ratio, "load_profile": [list(map(float, p)) for p in v.load_profile]},
    }


def run_stop_to(sc: Scenario, v: VehicleSpec, out: str | Path, fmu_dir: str | Path | None = None,
                progress: bool = True) -> dict:
    """Run, then write stop.csv, summary.json, the plots and stop.ssp into ``out``."""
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
