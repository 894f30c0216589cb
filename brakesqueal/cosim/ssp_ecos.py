"""Run an SSP package under Ecos (``ecospy``, NTNU's co-simulation engine), a master this
package did not write.

* In process (``proxy=False``): ``EcosSimulation(ssp_path=...)``, Ecos' own SSP loader
  (components, connections, the parameter sets collected by name; the package's one set,
  :data:`.ssp_format.PARAMETER_SET`, applied at ``init``). Ecos refuses any SSP version but
  1.0 and does not read libcosim's step annotation: the step is an argument (default: the
  package's ``osp:FixedStepAlgorithm`` ``baseStepSize``).
* Process isolation (``proxy=True``): every FMU in its own ``proxyfmu`` process (Ecos'
  ``proxyfmu://localhost?file=...`` models), the system built from the package through
  :func:`~brakesqueal.cosim.ssp_read.read_ssp` (same instances, parameter values and
  connections). FMUs of different brakesqueal builds, which refuse each other in one
  process (:mod:`.fmu_boot`), run side by side this way.

Ecos' fixed-step algorithm is a Jacobi exchange like libcosim's (every instance steps from
the values of the last exchange, then the connections transfer); at ``init`` it applies
the parameter set after ``fmi2EnterInitializationMode`` and exchanges the connections
during initialization, so the bodies start with the interface's forces of the initial
state. Recorded: the named outputs (``"instance.variable"``) after every step, as
:class:`~brakesqueal.cosim.ssp_run.LibcosimRun` (the same record as :func:`.run_libcosim`).
"""
from __future__ import annotations

import math
import os
import shutil
import tempfile
import time
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np

from ..errors import NumericalError, ParameterError, check_positive
from .ssp_format import NAMESPACES, OSP_NAMESPACE, PARAMETER_SET, SSD_FILE
from .ssp_read import read_ssp
from .ssp_run import LibcosimRun, _sources

__all__ = ["PROXY_MAX_REALS", "package_step", "run_ecos", "ecos_available"]

# Real values an instance behind proxyfmu may have read per call: ecospy 0.7.2's proxy client
# reads the reply of a read_real into a 512-byte buffer in one read (src/proxyfmu/proxy_slave.cpp);
# measured with BrakeDisc: 58 values come back right, 62 wrong, 80 corrupt the heap
PROXY_MAX_REALS = 58

_TYPES = {"Real": float, "Integer": int, "Boolean": bool, "String": str}


def ecos_available() -> str:
    """'' when ``ecospy`` imports (its library needs libtbb.so.12), else why not."""
    try:
        import ecospy  # noqa: F401
    except (ImportError, OSError) as exc:  # OSError: the shared library or libtbb is missing
        return f"ecospy unavailable: {exc}"
    return ""


def package_step(path: str | os.PathLike) -> float | None:
    """The fixed step [s] of a package's DefaultExperiment annotation (libcosim's
    ``osp:FixedStepAlgorithm baseStepSize``), or None when it states none.

    Parameters
    ----------
    path : str or path-like
        The SSP package (``.ssp``).

    Returns
    -------
    float or None
        The communication step [s], or None.
    """
    with zipfile.ZipFile(path) as zf:
        root = ET.fromstring(zf.read(SSD_FILE))
    alg = root.find(f"ssd:DefaultExperiment//{{{OSP_NAMESPACE}}}FixedStepAlgorithm", NAMESPACES)
    return None if alg is None else float(alg.get("baseStepSize"))


def _proxyfmu_on_path(tmp: str) -> None:
    """Put an executable ``proxyfmu`` first on PATH: the ecospy 0.7.2 wheel installs
    ``ecospy/binaries/proxyfmu`` without the execute bit (Ecos then logs "Unable to invoke
    proxyfmu!"); a copy with mode 0755 in ``tmp`` is found first (Ecos searches PATH)."""
    import ecospy

    shipped = Path(ecospy.__file__).parent / "binaries" / "proxyfmu"
    if not shipped.is_file():
        raise ParameterError("proxy", True, f"needs Ecos' proxyfmu executable, missing at {shipped}")
    if not os.access(shipped, os.X_OK):
        copy = Path(tmp, "bin", "proxyfmu")
        copy.parent.mkdir(exist_ok=True)
        shutil.copyfile(shipped, copy)
        copy.chmod(0o755)
        shipped = copy
    os.environ["PATH"] = os.pathsep.join([str(shipped.parent), os.environ.get("PATH", "")])


def _proxy_structure(path: str, tmp: str):
    """An EcosSimulationStructure of the package with every FMU behind proxyfmu."""
    from ecospy import EcosSimulationStructure

    from .ssp import _interface

    _proxyfmu_on_path(tmp)
    system = read_ssp(path)
    with zipfile.ZipFile(path) as zf:
        zf.extractall(tmp)
    sources = _sources(path)
    ss = EcosSimulationStructure()
    types = {}
    for inst in system.instances:
        fmu = Path(tmp, sources[inst.name]).resolve()
        ss.add_model(inst.name, f"proxyfmu://localhost?file={fmu}")
        types[inst.name] = {name: v.type for name, v in _interface(fmu).items()}
    params = {f"{i.name}::{k}": _TYPES[types[i.name][k]](v) for i in system.instances for k, v in i.parameters.items()}
    if params and not ss.add_parameter_set(PARAMETER_SET, params):
        raise NumericalError(f"Ecos refused the parameter set of {path}")
    connect = {"Real": ss.make_real_connection, "Integer": ss.make_int_connection,
               "Boolean": ss.make_bool_connection, "String": ss.make_string_connection}
    for a, b in system.connections:
        (si, sv), (ei, ev) = a.split(".", 1), b.split(".", 1)
        connect[types[si][sv]](f"{si}::{sv}", f"{ei}::{ev}")
    return ss


def _check_proxy_reads(system, record: tuple) -> None:
    """Refuse a system whose instance Ecos would read more Reals from than proxyfmu returns:
    the connected outputs and the recorded variables of each instance."""
    read: dict[str, set] = {}
    for name in [a for a, _ in system.connections] + list(record):
        inst, var = name.split(".", 1)
        read.setdefault(inst, set()).add(var)
    for inst, names in read.items():
        if len(names) > PROXY_MAX_REALS:
            raise ParameterError(f"{inst} (proxy)", len(names),
                                 f"must be <= {PROXY_MAX_REALS} variables read per step behind proxyfmu "
                                 "(connected outputs and recorded; Ecos' proxy client truncates longer replies)")


def _record_kinds(record: tuple, kinds: dict) -> list:
    """(FMI type, Ecos identifier) of each recorded 'instance.variable' (checked)."""
    out = []
    for name in record:
        if not isinstance(name, str) or "." not in name:
            raise ParameterError("record", name, "must name an output 'instance.variable' of the package")
        inst, var = name.split(".", 1)
        kind = kinds.get(inst, {}).get(var)
        if kind not in ("Real", "Integer", "Boolean"):
            raise ParameterError("record", name, "must name a Real, Integer or Boolean variable 'instance.variable' "
                                                 "of the package")
        out.append((kind, f"{inst}::{var}"))
    return out


def _kinds(path: str) -> dict:
    """instance -> {variable: FMI type} of the package's FMUs."""
    from .ssp import _interface

    sources = _sources(path)
    with tempfile.TemporaryDirectory(prefix="bsq_ecos_md_") as tmp, zipfile.ZipFile(path) as zf:
        kinds = {}
        for inst, src in sources.items():
            fmu = zf.extract(src, tmp)
            kinds[inst] = {name: v.type for name, v in _interface(Path(fmu)).items()}
    return kinds


def run_ecos(path: str | os.PathLike, stop_time: float, record: tuple = ("disc.disc_normal_velocity",),
             step: float | None = None, proxy: bool = False, max_abs: dict | None = None,
             log_level: str = "warn") -> LibcosimRun:
    """Run an SSP 1.0 package under Ecos' fixed-step master and record outputs after every step.

    Parameters
    ----------
    path : str or path-like
        The package (``.ssp``, SSP 1.0).
    stop_time : float
        End of the run [s] (> 0; ``round(stop_time / step)`` steps).
    record : tuple of str
        ``"instance.variable"`` names of Real, Integer or Boolean variables to record.
    step : float or None
        Communication step [s] (> 0); None: :func:`package_step`.
    proxy : bool
        Run every FMU in its own proxyfmu process (FMUs of different builds side by side;
        at most :data:`PROXY_MAX_REALS` variables read per instance and step).
    max_abs : dict or None
        ``{"instance.variable": bound}`` (in the variable's unit): stop the run as diverged
        when a recorded value leaves its bound or is not finite.
    log_level : str
        Ecos' log level (trace, debug, info, warn, err, off).

    Returns
    -------
    LibcosimRun
        step-end times [s], the recorded values, the steps taken, wall and process time [s]
        and the divergence message ('' if none).

    Raises ParameterError on a bad argument (before Ecos starts), NumericalError when Ecos
    refuses the package or an instance holds none of its bound parameters after ``init``.
    """
    path, step, kinds, targets = _prepare(path, stop_time, record, step, proxy, max_abs, log_level)
    w0, c0 = time.perf_counter(), time.process_time()
    with tempfile.TemporaryDirectory(prefix="bsq_ecos_") as tmp:
        sim, ss = _simulation(path, step, proxy, tmp)
        try:
            getters = {"Real": sim.get_real, "Integer": sim.get_integer, "Boolean": sim.get_bool}
            result = _steps(sim, path, stop_time, step, tuple(record), [(getters[k], i) for k, i in targets],
                            max_abs, _probes(path, kinds))
        finally:
            sim.free()
            if ss is not None:
                ss.free()
    t, rows, steps, diverged = result
    arr = np.array(rows, float).reshape(len(rows), len(record))
    return LibcosimRun(np.array(t), {k: arr[:, j] for j, k in enumerate(record)}, steps,
                       time.perf_counter() - w0, time.process_time() - c0, diverged)


def _prepare(path, stop_time: float, record: tuple, step, proxy: bool, max_abs, log_level: str):
    """The checked arguments of :func:`run_ecos`, before Ecos starts: (absolute path, step [s],
    instance -> {variable: FMI type}, (FMI type, Ecos identifier) of each recorded name)."""
    check_positive("stop_time", stop_time, "s")
    why = ecos_available()
    if why:
        raise ParameterError("master", "ecos", f"needs ecospy (pip install ecospy; libtbb12): {why}")
    from ecospy import EcosLib

    path = os.path.abspath(path)
    step = package_step(path) if step is None else step
    if step is None:
        raise ParameterError("step", None, "must be given: the package states no fixed step")
    check_positive("step", step, "s")
    EcosLib.set_log_level(log_level)
    kinds = _kinds(path)
    targets = _record_kinds(tuple(record), kinds)
    for key in max_abs or {}:
        if key not in record:
            raise ParameterError("max_abs", key, f"must name a recorded variable ({', '.join(record)})")
    if proxy:
        _check_proxy_reads(read_ssp(path), tuple(record))
    return path, step, kinds, targets


def _simulation(path: str, step: float, proxy: bool, tmp: str):
    """(EcosSimulation of the package, its EcosSimulationStructure or None): Ecos' own SSP loader,
    or (``proxy``) the structure with every FMU behind proxyfmu, its processes started in ``tmp``;
    PATH is restored after."""
    from ecospy import EcosSimulation

    path_before = os.environ.get("PATH", "")
    ss = _proxy_structure(path, tmp) if proxy else None
    cwd = os.getcwd()
    try:
        if proxy:  # each proxyfmu process writes logs/<instance>.txt in its working directory
            os.chdir(tmp)
        sim = EcosSimulation(step_size=step, structure=ss) if proxy else EcosSimulation(step_size=step,
                                                                                       ssp_path=path)
    except Exception as exc:  # ecospy raises a bare Exception with Ecos' last error
        raise NumericalError(f"Ecos refused {path}: {exc}") from None
    finally:
        os.chdir(cwd)
        os.environ["PATH"] = path_before  # the proxyfmu processes run already
    return sim, ss


def _probes(path: str, kinds: dict) -> dict:
    """instance -> (variable, value) of one non-zero Real parameter the package binds."""
    probes = {}
    for inst in read_ssp(path).instances:
        for name, value in inst.parameters.items():
            if kinds[inst.name].get(name) == "Real" and value != 0.0:
                probes[inst.name] = (name, float(value))
                break
    return probes


def _check_applied(sim, path: str, probes: dict) -> None:
    """Every instance holds its bound parameters after init: Ecos goes on silently with an
    instance whose fmi2Instantiate failed (its variables read 0), e.g. an FMU of another
    brakesqueal build refused in this process (:mod:`.fmu_boot`)."""
    for inst, (name, value) in probes.items():
        got = sim.get_real(f"{inst}::{name}")
        if got != value:
            raise NumericalError(f"Ecos: instance {inst!r} of {path} reads {name} = {got!r}, bound to {value!r}: "
                                 "its FMU did not instantiate in this process (FMUs of another brakesqueal build "
                                 "need proxy=True) or the parameter set was not applied")


def _steps(sim, path: str, stop_time: float, step: float, record: tuple, getters: list, max_abs: dict | None,
           probes: dict):
    from ecospy import EcosLib

    if not sim.init(parameter_set=PARAMETER_SET):
        raise NumericalError(f"Ecos could not initialize {path}: {EcosLib.get_last_error()}")
    _check_applied(sim, path, probes)
    bounds = [(record.index(k), b) for k, b in (max_abs or {}).items()]
    n = int(round(stop_time / step))
    t, rows, diverged = [], [], ""
    for i in range(n):
        now = sim.step(1)
        row = [float(get(ident)) for get, ident in getters]
        t.append(now)
        rows.append(row)
        bad = [k for k, b in bounds if not (math.isfinite(row[k]) and abs(row[k]) <= b)]
        if bad:
            diverged = f"{record[bad[0]]} = {row[bad[0]]:.4g} at t = {now:.6g} s"
            return t, rows, i + 1, diverged
    sim.terminate()
    return t, rows, n, diverged
