"""The braking stop as an SSP package and under the SSP masters: ``stop.ssp`` (SSP 1.0, the
version fmpy.ssp validates, which libcosim reads as well; the brake's recorded outputs are
connectors, so that a master which records connectors, fmpy.simulate_ssp, returns them), run
by ``fmpy.ssp.simulation.simulate_ssp`` and by libcosim (the second and third implementation
of the fixed-step master of :mod:`.pair`).
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np

from ...cosim.system import FmuSystem
from ...errors import ParameterError
from .pair import BRAKE_OUT, VEHICLE_OUT
from .spec import VehicleSpec

__all__ = ["RECORDED", "write_pair_ssp", "run_stop_fmpy_ssp", "run_stop_libcosim"]

# outputs recorded by an SSP master: output connectors of the stop's SSP besides the connected ones
RECORDED = {
    "brake": (*(k for k, _ in BRAKE_OUT if k != "friction_torque"), "squeal", "contact_loss", "held", "internal_steps"),
    "vehicle": ("vehicle_speed", "distance"),
}


def write_pair_ssp(
    system: FmuSystem,
    v: VehicleSpec,
    path: str | Path,
    fmu_dir: str | Path | None = None,
    stop_time: float | None = None,
) -> Path:
    """A brake FMU (instance ``brake``) and the ``vehicle`` as an SSP 1.0 package (fmpy.ssp
    validates 1.x only, libcosim reads it as well), with the :data:`RECORDED` outputs as output
    connectors (no connection needs them; a master that records only connectors,
    fmpy.simulate_ssp, then returns them).

    Parameters
    ----------
    system : FmuSystem
        The two instances and their connections.
    v : VehicleSpec
        The vehicle: communication step (the package's step size) and end of the run.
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
    from ..._io import atomic_path
    from ...cosim.ssp import write_ssp
    from ...cosim.ssp_format import SSD_FILE, qname

    path = write_ssp(
        system,
        path,
        fmu_dir,
        version="1.0",
        start_time=0.0,
        stop_time=v.stop_time if stop_time is None else stop_time,
        step_size=v.communication_step,
    )
    with zipfile.ZipFile(path) as zf:
        members = [(info, zf.read(info)) for info in zf.infolist()]
    root = ET.fromstring(dict((i.filename, d) for i, d in members)[SSD_FILE])
    for comp in root.iter(qname("ssd", "Component")):
        connectors = comp.find(qname("ssd", "Connectors"))
        for name in RECORDED[comp.get("name")]:
            kind = (
                "Boolean"
                if name in ("squeal", "contact_loss", "held")
                else "Integer"
                if name == "internal_steps"
                else "Real"
            )
            ET.SubElement(
                ET.SubElement(connectors, qname("ssd", "Connector"), {"name": name, "kind": "output"}),
                qname("ssc", kind),
            )
    ET.indent(root)
    with atomic_path(path, param="path") as tmp:
        with zipfile.ZipFile(tmp, "w") as zf:
            for info, data in members:
                zf.writestr(
                    info,
                    ET.tostring(root, encoding="UTF-8", xml_declaration=True) if info.filename == SSD_FILE else data,
                    compress_type=info.compress_type,
                )
    return path


def run_stop_fmpy_ssp(ssp: str | Path, v: VehicleSpec, stop_time: float, step: float) -> dict:
    """The stop's SSP package under ``fmpy.ssp.simulation.simulate_ssp``, a fixed-step Jacobi
    master like :func:`~brakesqueal.studies.stop.pair.run_pair`.

    fmpy ignores the package's parameter bindings: they go in as its ``parameter_set``
    (Booleans as bools: fmpy makes any text True; it sets no String, so a non-empty one is
    refused), with the brake's input start values from the vehicle at t = 0 (its initial
    state). What stays fmpy's: every connector is 0 during the first step (the brake sees disc
    speed 0 and load 0, the vehicle torque 0), and a step's results are stamped with its start
    time (shifted here).

    Parameters
    ----------
    ssp : str or Path
        The package (:func:`write_pair_ssp`).
    v : VehicleSpec
        The vehicle (its initial state gives the brake's input start values).
    stop_time : float
        End of the run [s].
    step : float
        Communication step [s].

    Returns
    -------
    dict
        {name: array} at every step end: ``time``, the vehicle's outputs, the brake's
        :data:`RECORDED` outputs and its friction torque.

    Raises
    ------
    ParameterError
        A non-empty String parameter (fmpy sets none).
    """
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

    convert = {"Real": float, "Integer": int, "Boolean": lambda text: text.strip().lower() in ("true", "1")}
    pset = ParameterSet(name="stop")
    for comp in read_ssd(str(ssp)).system.elements:
        for p in (p for b in comp.parameterBindings for pv in b.parameterValues for p in pv.parameters):
            if p.type == "String":
                if p.value:
                    raise ParameterError(
                        f"{comp.name}.{p.name}",
                        p.value,
                        "must be empty under fmpy.simulate_ssp (it sets no String); use libcosim",
                    )
                continue
            pset.parameters.append(Parameter(name=f"{comp.name}.{p.name}", type=p.type, value=convert[p.type](p.value)))
    veh = v.vehicle()
    for name, value in (
        ("disc_speed", veh.disc_speed(veh.initial_speed)),
        ("normal_load", veh.load(0.0)),
        ("normal_load_rate", veh.load_rate(0.0)),
    ):
        pset.parameters.append(Parameter(name=f"brake.{name}", type="Real", value=float(value)))
    n = int(round(stop_time / step))
    res = simulate_ssp(str(ssp), stop_time=(n - 0.5) * step, step_size=step, parameter_set=pset)  # n steps
    out = {"time": res["time"] + step}
    for name in res.dtype.names[1:]:
        inst, key = name.split(".", 1)
        if (inst == "vehicle" and key in dict(VEHICLE_OUT)) or (
            inst == "brake" and (key in RECORDED["brake"] or key == "friction_torque")
        ):
            out[key] = res[name].astype(float)
    return out


def run_stop_libcosim(
    ssp: str | Path,
    stop_time: float,
    step: float,
    names=("disc_speed", "friction_torque", "vibration_level", "squeal_frequency"),
):
    """The stop's SSP package under libcosim (fixed step).

    Parameters
    ----------
    ssp : str or Path
        The package (:func:`write_pair_ssp`).
    stop_time : float
        End of the run [s].
    step : float
        Communication step [s].
    names : sequence of str
        Outputs to record: the vehicle's for its own outputs (disc_speed, normal_load, ...),
        the brake's otherwise.

    Returns
    -------
    dict
        {name: array} at every step end, and ``time``.

    Raises
    ------
    ParameterError
        A step that libcosim reports as failed.
    """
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
