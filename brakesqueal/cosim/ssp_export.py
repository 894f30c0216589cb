"""The SSP package as delivered (``brakesqueal export-ssp``): the scenario's FMU system with

* every FMU parameter bound (the scenario's values; the FMU's own start value for the
  rest, so that the package states the whole configuration);
* the initial modal state of disc and pin (``q0[k]``, ``dq0[k]``): the static equilibrium
  under the load with the disc at rest (``initial_state = "rest"``, Sec. 5.4.1) or the
  steady sliding equilibrium (``"sliding"``), computed from the FMUs' own linearizations
  exactly as our master starts (:mod:`.linearize`, :func:`.master.cosimulate`);
* a DefaultExperiment (0 to the scenario's stop time) with libcosim's fixed-step annotation;
* SSP version 1.0 by default (:data:`.ssp_format.DEFAULT_VERSION`: the version Ecos, fmpy.ssp
  and libcosim all read).

``DEFAULT_STEP``: the libcosim fixed step written, per interface: 1 us with the
FrictionInterface (a plain master's Jacobi exchange delays its forces by two steps; 10 us
is far off), 10 us with the PredictiveFrictionInterface (docs/ssp_and_masters.md).
"""
from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

from ..errors import check_choice
from ..scenario import Scenario
from .build import build_fmus
from .linearize import linear_model_from_fmus, static_state
from .master import _sliding_state
from .predictive_system import INTERFACES, predictive_system
from .ssp import DEFAULT_VERSION, _interface, write_ssp
from .system import FmuSystem, pin_on_disc_system

__all__ = ["DEFAULT_STEP", "start_values", "complete_parameters", "with_initial_state", "delivered_system",
           "export_ssp"]

# [s] libcosim fixed step of the delivered package per interface (docs/ssp_and_masters.md: measured)
DEFAULT_STEP = {"direct": 1e-6, "predictive": 1e-5}


def _typed_start(var):
    s = var.start
    if var.type == "Real":
        return float(s) if s is not None else 0.0
    if var.type == "Integer":
        return int(s) if s is not None else 0
    if var.type == "Boolean":
        return str(s).lower() in ("true", "1")
    return "" if s is None else str(s)


def start_values(fmu: Path) -> dict:
    """Parameter name -> start value (typed) of an FMU's parameters.

    Parameters
    ----------
    fmu : Path
        An FMU file.

    Returns
    -------
    dict
        Name -> start value of every variable of causality ``parameter``, as float, int,
        bool or str by its FMI type (0, False or '' where the FMU states no start).
    """
    return {name: _typed_start(v) for name, v in _interface(Path(fmu)).items() if v.causality == "parameter"}


def complete_parameters(system: FmuSystem, fmu_paths: dict) -> FmuSystem:
    """``system`` with every FMU parameter of every instance set: its own values first, the
    FMU's start values for the parameters it leaves out (FMU variable order).

    Parameters
    ----------
    system : FmuSystem
        The instances and connections.
    fmu_paths : dict
        Model identifier -> FMU path (:func:`~brakesqueal.cosim.build.fmu_paths`).

    Returns
    -------
    FmuSystem
        A copy with complete parameter dictionaries.
    """
    starts = {model: start_values(path) for model, path in fmu_paths.items()}
    instances = tuple(replace(i, parameters={**starts[i.model], **i.parameters}) for i in system.instances)
    return replace(system, instances=instances)


def with_initial_state(system: FmuSystem, sc: Scenario, fmu_paths: dict) -> FmuSystem:
    """``system`` with the disc's and the pin's ``q0[k]``, ``dq0[k]`` set to the scenario's
    initial state (static equilibrium at rest, or the sliding equilibrium plus the 1e-6 m/s
    pin-tip perturbation), as :func:`brakesqueal.cosim.master.cosimulate` starts.

    The equilibrium solves the FMUs' linearization (:mod:`.linearize`) for the dead-weight
    load at the disc speed of t = 0 (zero at rest, Sec. 5.4.1).

    Parameters
    ----------
    system : FmuSystem
        The scenario's FMU system (instances named ``disc`` and ``pin``).
    sc : Scenario
        The scenario (its ``simulation.initial_state``, load and drive).
    fmu_paths : dict
        Model identifier -> FMU path.

    Returns
    -------
    FmuSystem
        A copy whose disc and pin bind ``q0[k]`` [m kg^0.5] and ``dq0[k]`` [m/s kg^0.5].
    """
    built = sc.build_system()
    nd, npin = built.nd, built.np_
    if sc.simulation.initial_state == "rest":
        x0 = static_state(linear_model_from_fmus(system, fmu_paths, 0.0), sc.load.static_load)
    else:
        x0 = _sliding_state(linear_model_from_fmus(system, fmu_paths, built.drive.speed(0.0)), sc, nd, npin)
    parts = {"disc": (x0[:nd], x0[nd:2 * nd]), "pin": (x0[2 * nd:2 * nd + npin], x0[2 * nd + npin:])}
    instances = []
    for inst in system.instances:
        if inst.name in parts:
            q, qd = parts[inst.name]
            extra = {**{f"q0[{k}]": float(v) for k, v in enumerate(q)},
                     **{f"dq0[{k}]": float(v) for k, v in enumerate(qd)}}
            inst = replace(inst, parameters={**inst.parameters, **extra})
        instances.append(inst)
    return replace(system, instances=tuple(instances))


def delivered_system(sc: Scenario, fmu_paths: dict, with_ldv: bool = True, interface: str = "direct") -> FmuSystem:
    """The scenario's FMU system with its initial state and every parameter bound;
    ``interface`` 'direct' (FrictionInterface) or 'predictive' (PredictiveFrictionInterface,
    :mod:`.explicit`: what a plain fixed-step master carries at 10 us).

    Parameters
    ----------
    sc : Scenario
        The scenario.
    fmu_paths : dict
        Model identifier -> FMU path.
    with_ldv : bool
        Include the LaserVibrometer instance.
    interface : str
        ``"direct"`` or ``"predictive"``.

    Returns
    -------
    FmuSystem
        The system as the package states it.
    """
    check_choice("interface", interface, INTERFACES)
    system = with_initial_state(pin_on_disc_system(sc, with_ldv=with_ldv), sc, fmu_paths)
    if interface == "predictive":
        bodies = {i.name: i for i in system.instances if i.name in ("disc", "pin")}
        pred = predictive_system(sc, with_ldv=with_ldv)
        system = replace(pred, instances=tuple(bodies.get(i.name, i) for i in pred.instances))
    return complete_parameters(system, fmu_paths)


def export_ssp(sc: Scenario, path: str | os.PathLike, fmu_dir: str | os.PathLike | None = None,
               version: str = DEFAULT_VERSION, step_size: float | None = None, stop_time: float | None = None,
               with_ldv: bool = True, interface: str = "direct") -> Path:
    """Write the delivered package of ``sc`` (FMUs built into ``fmu_dir`` when stale);
    ``step_size`` defaults to the interface's ``DEFAULT_STEP``.

    Parameters
    ----------
    sc : Scenario
        The scenario.
    path : str or path-like
        The package to write (``.ssp``).
    fmu_dir : str, path-like or None
        The FMU folder, or None for the default (:func:`~brakesqueal.cosim.build.default_fmu_dir`).
    version : str
        SSP version, ``"1.0"`` or ``"2.0"``.
    step_size : float or None
        libcosim's fixed step [s]; None: :data:`DEFAULT_STEP` of the interface.
    stop_time : float or None
        The DefaultExperiment's stop [s]; None: the scenario's ``simulation.stop_time``.
    with_ldv : bool
        Include the LaserVibrometer instance.
    interface : str
        ``"direct"`` (FrictionInterface) or ``"predictive"`` (PredictiveFrictionInterface).

    Returns
    -------
    Path
        ``path``.
    """
    paths = build_fmus(fmu_dir)
    system = delivered_system(sc, paths, with_ldv, interface)
    step_size = DEFAULT_STEP[interface] if step_size is None else step_size
    stop = sc.simulation.stop_time if stop_time is None else stop_time
    return write_ssp(system, path, fmu_dir, version=version, start_time=0.0, stop_time=stop, step_size=step_size)
