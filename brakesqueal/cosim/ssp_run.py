"""Run an SSP package under libcosim (``libcosimpy``), as an integrator would.

* :func:`run_libcosim` with ``algorithm="fixed"``: the package as delivered
  (``CosimExecution.from_ssp_file``: components, parameter sets, connections, the step of
  the DefaultExperiment annotation or ``step``), libcosim's plain fixed-step master (all
  units step from the values of the last exchange, then the outputs are transferred: a
  Jacobi scheme in which a direct-feedthrough unit such as the friction interface adds one
  more step of delay);
* ``algorithm="ecco"``: libcosim's ECCO algorithm (energy-conservation-based step control,
  Sadjina and Pedersen 2020) on the same system, built from the package by
  :func:`~brakesqueal.cosim.ssp_read.read_ssp` (libcosim's SSP loader has no ECCO option):
  same instances, parameter values and connections, plus power bonds between each contact
  node's force and velocity pairs (disc: f_n / dw, f_t / dv; pin: f_x / du_x, f_y / du_y).

Recorded: the named Real outputs after every macro step (``"instance.variable"``).
"""
from __future__ import annotations

import math
import os
import re
import time
from dataclasses import dataclass, field

import numpy as np

from ..errors import NumericalError, ParameterError, check_choice, check_positive
from .ssp_read import read_ssp

__all__ = ["EccoSettings", "LibcosimRun", "run_libcosim", "POWER_BONDS"]

# (body, force input, velocity output) -> contact (force output, velocity input), per node
POWER_BONDS = (("disc", "f_n", "dw", "f_n", "disc.dw"), ("disc", "f_t", "dv", "f_t", "disc.dv"),
               ("pin", "f_x", "du_x", "f_x", "pin.du_x"), ("pin", "f_y", "du_y", "f_y", "pin.du_y"))


@dataclass(frozen=True)
class EccoSettings:
    """ECCO step control (libcosim's EccoParams; steps in s): initial, smallest and
    largest step, tolerances on the power residual, PI gains."""

    step: float = 1e-6
    min_step: float = 1e-7
    max_step: float = 1e-5
    safety_factor: float = 0.8
    min_change_rate: float = 0.2
    max_change_rate: float = 1.5
    abs_tolerance: float = 1e-4
    rel_tolerance: float = 1e-4
    p_gain: float = 0.2
    i_gain: float = 0.15

    def __post_init__(self):
        for k in ("step", "min_step", "max_step", "abs_tolerance", "rel_tolerance"):
            check_positive(f"ecco.{k}", getattr(self, k))


@dataclass
class LibcosimRun:
    """Sample times [s], recorded outputs, macro steps taken, wall and process time [s]."""

    t: np.ndarray
    values: dict
    steps: int
    wall_time_s: float
    cpu_time_s: float
    diverged: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def mean_step(self) -> float:
        return float(self.t[-1] / self.steps) if self.steps else float("nan")


def _indices(ex) -> dict:
    return {i.name.decode(): i.index for i in ex.slave_infos()}


def _refs(ex, index: int) -> dict:
    return {v.name.decode(): v.reference for v in ex.slave_variables(index)}


def _fixed(path: str, step: float | None):
    from libcosimpy.CosimExecution import CosimExecution
    return CosimExecution.from_ssp_file(path, None if step is None else int(round(step * 1e9)))


def _ecco(path: str, ecco: EccoSettings):
    """The package's system under ECCO (instances, parameter values, connections, bonds)."""
    import tempfile
    import zipfile

    from libcosimpy.CosimAlgorithm import CosimAlgorithm, EccoParams
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimSlave import CosimLocalSlave

    system = read_ssp(path)
    alg = CosimAlgorithm.create_ecco_algorithm(EccoParams(
        safety_factor=ecco.safety_factor, step_size=ecco.step, min_step_size=ecco.min_step,
        max_step_size=ecco.max_step, min_change_rate=ecco.min_change_rate, max_change_rate=ecco.max_change_rate,
        abs_tolerance=ecco.abs_tolerance, rel_tolerance=ecco.rel_tolerance, p_gain=ecco.p_gain, i_gain=ecco.i_gain))
    ex = CosimExecution.from_algorithm(alg)
    tmp = tempfile.mkdtemp(prefix="bsq_ecco_")
    with zipfile.ZipFile(path) as zf:
        zf.extractall(tmp)
    sources = _sources(path)
    keep = [alg]
    for inst in system.instances:
        slave = CosimLocalSlave(os.path.join(tmp, sources[inst.name]), inst.name)
        keep.append(slave)
        ex.add_local_slave(slave)
    idx = _indices(ex)
    refs = {name: _refs(ex, i) for name, i in idx.items()}
    setters = {bool: ex.boolean_initial_value, int: ex.integer_initial_value, float: ex.real_initial_value,
               str: ex.string_initial_value}
    for inst in system.instances:
        for name, value in inst.parameters.items():
            setters[type(value)](idx[inst.name], refs[inst.name][name], value)
    for a, b in system.connections:
        (si, sv), (ei, ev) = a.split(".", 1), b.split(".", 1)
        ex.connect_real_variables(idx[si], refs[si][sv], idx[ei], refs[ei][ev])
    _bond(alg, idx, refs)
    return ex, keep


def _sources(path: str) -> dict:
    """instance name -> FMU file inside the package."""
    import zipfile
    from xml.etree import ElementTree as ET

    from .ssp_format import NAMESPACES, SSD_FILE
    with zipfile.ZipFile(path) as zf:
        root = ET.fromstring(zf.read(SSD_FILE))
    return {c.get("name"): c.get("source") for c in root.iterfind("ssd:System/ssd:Elements/ssd:Component", NAMESPACES)}


def _bond(alg, idx: dict, refs: dict) -> None:
    contact = refs["contact"]
    nodes = sorted(int(m.group(1)) for n in contact if (m := re.fullmatch(r"f_n\[(\d+)\]", n)))
    for body, f_in, v_out, f_out, v_in in POWER_BONDS:
        for h in nodes:
            r = refs[body]
            if alg.add_power_bond(idx[body], r[f"{v_out}[{h}]"], r[f"{f_in}[{h}]"], idx["contact"],
                                  contact[f"{f_out}[{h}]"], contact[f"{v_in}[{h}]"]) != 0:
                raise NumericalError(f"libcosim refused the power bond {body}.{f_in}[{h}] / {v_out}[{h}]")


def _macro_steps(ex, obs, targets: list, record: tuple, max_abs: dict | None, stop_time: float):
    """Step ``ex`` one macro step at a time to ``stop_time`` [s] (to 1 ns), reading the recorded
    outputs after each: (step-end times [s], rows of values, divergence message, steps)."""
    t, rows, diverged, steps = [], [], "", 0
    bounds = [(record.index(k), b) for k, b in (max_abs or {}).items()]
    stop_ns = int(round(stop_time * 1e9))
    while True:
        if not ex.step(1):
            diverged = "libcosim step failed"
            break
        steps += 1
        now = ex.status().current_time
        t.append(now * 1e-9)
        row = [obs.last_real_values(i, [r])[0] for i, r in targets]
        rows.append(row)
        bad = [k for k, b in bounds if not (math.isfinite(row[k]) and abs(row[k]) <= b)]
        if bad:
            diverged = f"{record[bad[0]]} = {row[bad[0]]:.4g} at t = {now * 1e-9:.6g} s"
            break
        if now >= stop_ns - 1:
            break
    return t, rows, diverged, steps


def run_libcosim(path: str | os.PathLike, stop_time: float, record: tuple = ("disc.disc_normal_velocity",),
                 algorithm: str = "fixed", step: float | None = None, ecco: EccoSettings = EccoSettings(),
                 max_abs: dict | None = None, log_level: str = "ERROR") -> LibcosimRun:
    """Run the package at ``path`` to ``stop_time`` [s] under libcosim and record the
    outputs ``record`` after every macro step. ``max_abs`` ({"instance.variable": bound})
    stops the run as diverged when a recorded value leaves its bound or is not finite.

    Parameters
    ----------
    path : str or path-like
        The SSP package (``.ssp``).
    stop_time : float
        End of the run [s] (> 0); the run stops at the first macro step ending at or after it
        (to 1 ns, libcosim's time unit).
    record : tuple of str
        ``"instance.variable"`` names of Real outputs to record.
    algorithm : str
        ``"fixed"`` (libcosim's fixed-step master, the package as delivered) or ``"ecco"``
        (ECCO step control with power bonds, :data:`POWER_BONDS`).
    step : float or None
        The fixed step [s] (``"fixed"`` only); None: the package's annotation.
    ecco : EccoSettings
        ECCO's step limits [s], tolerances and PI gains (``"ecco"`` only).
    max_abs : dict or None
        ``{"instance.variable": bound}`` (in the variable's unit) of recorded outputs.
    log_level : str
        libcosim's log level, a name of ``CosimLogLevel`` (e.g. ``"ERROR"``).

    Returns
    -------
    LibcosimRun
        Step-end times [s], the recorded values, the macro steps taken, wall and process
        time [s] and the divergence message ('' if none; "libcosim step failed" when a step
        fails).
    """
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    check_choice("algorithm", algorithm, ("fixed", "ecco"))
    check_positive("stop_time", stop_time, "s")
    log_output_level(getattr(CosimLogLevel, log_level))
    w0, c0 = time.perf_counter(), time.process_time()
    ex, keep = (_fixed(str(path), step), ()) if algorithm == "fixed" else _ecco(str(path), ecco)
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    idx = _indices(ex)
    targets = []
    for name in record:
        inst, var = name.split(".", 1)
        if inst not in idx or var not in (refs := _refs(ex, idx[inst])):
            raise ParameterError("record", name, "must name an output 'instance.variable' of the package")
        targets.append((idx[inst], refs[var]))
    t, rows, diverged, steps = _macro_steps(ex, obs, targets, record, max_abs, stop_time)
    arr = np.array(rows, float).reshape(len(rows), len(record))
    del keep
    return LibcosimRun(np.array(t), {k: arr[:, j] for j, k in enumerate(record)}, steps,
                       time.perf_counter() - w0, time.process_time() - c0, diverged)
