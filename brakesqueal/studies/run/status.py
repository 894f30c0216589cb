"""What entered a run and how it ended: the run summary's ``modal_inputs`` and ``status`` entries.

``modal_inputs``: per component the source of its modes (the modal file with its SHA-256, or
the analytic model), how many modes the file holds and how many are used (below
``max_frequency``), and their frequency range. ``write_stopped``: the results folder of a
run stopped by numerical trouble (:class:`~brakesqueal.errors.RunStopped`): the samples up to
the last good one in the usual formats (timeseries.csv, scenario.json), a summary with
``status`` ('diverged' or 'failed'), ``failure_time_s``, ``state_norm``,
``failure_reason``, ``last_good_time_s`` (no plots and no squeal analysis: the signal
ends in the trouble).
"""

from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path

import numpy as np

from ..._io import atomic_folder, json_default
from ...assembly.results import CHANNELS
from ...errors import RunStopped

__all__ = ["modal_inputs", "component_inputs", "write_stopped", "stopped_message", "write_timeseries"]


def write_timeseries(path: Path, result) -> None:
    """CSV with a header 'name [unit]' per column (the :data:`CHANNELS`).

    Parameters
    ----------
    path : Path
        The CSV file.
    result : SimulationResult
        The run (its channels).
    """
    names = list(CHANNELS)
    header = ",".join(f"{n} [{CHANNELS[n][0]}]" for n in names)
    data = np.column_stack([result.channels[n] for n in names])
    np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.9e")


def component_inputs(spec, component, path: Path | None) -> dict:
    """Source, mode count and frequency range of one modal component (disc or pin).

    Parameters
    ----------
    spec : DiscSpec or PinSpec
        The scenario's section (its max_frequency [Hz]).
    component : Disc or Pin
        The built component (omega [rad/s], source).
    path : Path or None
        Its modal file (None: none).

    Returns
    -------
    dict
        source, modal_file, modes_used, frequency ranges [Hz] (and the file's SHA-256 and mode
        count).
    """
    f = np.asarray(component.omega, float) / (2 * np.pi)
    out = {
        "source": component.source,
        "modal_file": None,
        "modes_used": int(f.size),
        "frequency_range_hz": [float(f.min()), float(f.max())] if f.size else None,
        "max_frequency_hz": float(spec.max_frequency),
    }
    if path is not None:
        from ...modal.uff import read_uff

        data = read_uff(path)
        out.update(
            modal_file=str(path),
            modal_file_sha256=hashlib.sha256(path.read_bytes()).hexdigest(),
            modes_in_file=data.n_modes,
            file_frequency_range_hz=[float(data.frequencies_hz.min()), float(data.frequencies_hz.max())],
        )
    return out


def modal_inputs(scenario, system) -> dict:
    """:func:`component_inputs` of the disc and the pin of ``system`` built from ``scenario``.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    system : PinOnDisc
        Its system.

    Returns
    -------
    dict
        'disc' and 'pin' :func:`component_inputs`.
    """
    out = {}
    for name, spec, comp in (("disc", scenario.disc, system.disc), ("pin", scenario.pin, system.pin)):
        path = scenario._path(spec.modal_file) if spec.modal_file else None
        out[name] = component_inputs(spec, comp, path)
    return out


def stopped_message(stop: RunStopped, out_dir) -> str:
    """The one-line error of a stopped run whose results were written.

    Parameters
    ----------
    stop : RunStopped
        The stop.
    out_dir : str or Path
        The results folder.

    Returns
    -------
    str
    """
    return f"{stop}; results up to the last good sample written to {out_dir} (summary.json status {stop.status!r})"


def write_stopped(
    scenario, system, result, out_dir, solver: dict, t_start: float, stop: RunStopped, extra: dict | None = None
) -> dict:
    """Write the folder of a stopped run (module notes); returns its summary.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    system : PinOnDisc
        Its system.
    result : SimulationResult
        The samples up to the last good one.
    out_dir : str or Path
        The results folder (replaced atomically).
    solver : dict
        Solver facts for the summary.
    t_start : float
        ``time.perf_counter()`` at the start of the run [s].
    stop : RunStopped
        Why the run stopped.
    extra : dict or None
        Merged into the summary.

    Returns
    -------
    dict
        The summary written to ``summary.json``.
    """

    ch = result.channels
    summary = {
        "scenario": scenario.name,
        **stop.report(),
        "simulated_time_s": float(ch["time"][-1]),
        "samples": int(ch["time"].size),
        "interrupted": result.interrupted,
        "contact_lost": result.contact_lost,
        "contact_lost_time_s": result.contact_lost_time,
        "modal_inputs": modal_inputs(scenario, system),
        "solver": solver,
        "system": system.describe(),
        **(extra or {}),
    }
    with atomic_folder(Path(out_dir)) as tmp:
        write_timeseries(tmp / "timeseries.csv", result)
        (tmp / "scenario.json").write_text(json.dumps(scenario.as_dict(), indent=2))
        summary["wall_time_s"] = time.perf_counter() - t_start
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2, default=json_default))
    return summary
