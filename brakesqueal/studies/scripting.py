"""The functions of the public scripting API (``brakesqueal.load_scenario`` and friends; the
package root imports them lazily). Each is a thin call of the code the CLI uses; examples:
``docs/scripting.md``.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import ParameterError
from ..scenario import Scenario, parse_scenario

if TYPE_CHECKING:  # for the annotations only
    from ..assembly.pin_on_disc import PinOnDisc

__all__ = ["with_keys", "build_model", "run", "cea", "sweep", "export_modal_data", "build_fmus"]


def with_keys(scenario: Scenario, changes: dict) -> Scenario:
    """A copy of ``scenario`` with some keys changed, validated as a scenario file would be.

    Parameters
    ----------
    scenario : Scenario
        The scenario to start from (:func:`brakesqueal.load_scenario`).
    changes : dict
        Dotted key -> value, e.g. ``{"contact.normal_stiffness_per_length": 2.5e9,
        "drive.speed_rpm": 8.0}``; top-level ``name`` / ``description`` without a dot.

    Returns
    -------
    Scenario
        The changed scenario (unknown keys, wrong types and out-of-range values refused with
        :class:`~brakesqueal.errors.ParameterError`).

    Raises
    ------
    ParameterError
        A key that does not start with a section, or a bad value.
    """
    full = scenario.as_dict()
    data = {"name": full["name"], "description": full["description"]}
    data.update({sec: copy.deepcopy(full[sec]) for sec in scenario.present})
    for raw in ("study", "frf", "updating"):
        if getattr(scenario, raw):
            data[raw] = copy.deepcopy(getattr(scenario, raw))
    for key, value in changes.items():
        sec, _, name = key.rpartition(".")
        if not sec:
            data[name] = value
            continue
        parts = key.split(".")
        if parts[0] not in full or parts[0] in ("name", "description"):
            raise ParameterError(
                key,
                value,
                "must start with a section: " + ", ".join(k for k in full if k not in ("name", "description")),
            )
        table = data.setdefault(parts[0], {})
        for part in parts[1:-1]:
            table = table.setdefault(part, {})
        table[parts[-1]] = value
    return parse_scenario(data, scenario.base_dir)


def build_model(scenario: Scenario) -> PinOnDisc:
    """The pin-on-disc model of ``scenario`` (thesis eq. 5.3; :class:`~brakesqueal.assembly.pin_on_disc.PinOnDisc`).

    Parameters
    ----------
    scenario : Scenario
        The scenario.

    Returns
    -------
    PinOnDisc
        Disc, pin, contact, load and drive connected.
    """
    return scenario.build_system()


def run(scenario: Scenario, out_dir: str | Path, progress: bool = False) -> dict:
    """Time integration of the nonlinear model (``brakesqueal run``): results, summary and
    figures written to ``out_dir``.

    Parameters
    ----------
    scenario : Scenario
        The scenario ([simulation] sets the run).
    out_dir : str or Path
        Output folder.
    progress : bool
        Show a progress bar.

    Returns
    -------
    dict
        The run summary (``summary.json``): squeal frequency, growth rate, limit cycle, ...
    """
    from .run.runner import run_scenario

    return run_scenario(scenario, out_dir, progress=progress)


def cea(scenario: Scenario, mu: float | None = None, *, rotation: bool = True) -> dict:
    """Complex eigenvalue analysis of the linearised model (``brakesqueal cea``; thesis
    eqs. 4.18-4.21, Ch. 2 for a rotor/stator file).

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    mu : float, optional
        Friction coefficient of the linear model (default: the law's at the sliding speed).
    rotation : bool
        Keep the rotation terms of the disc.

    Returns
    -------
    dict
        ``modes`` (frequency, real part, damping ratio, dominant components), ``least_stable``,
        ``unstable_count``, ...
    """
    from ..analysis.cea import cea_report

    if scenario.is_rotor_stator:
        from ..assembly.rotor_stator import rotor_stator_matrices

        disc = scenario.build_disc()
        speed = scenario.build_drive().speed(0.0) if rotation else 0.0
        return cea_report(
            rotor_stator_matrices(disc, scenario.build_subsystem(), speed),
            labels=[f"disc {lab}" for lab in disc.labels],
        )
    return cea_report(scenario.build_system(), mu, rotation=rotation)


def sweep(path: str | Path, out_dir: str | Path, *, serial: bool = True, progress: bool = False) -> dict:
    """A parameter sweep file run point by point (``brakesqueal sweep``).

    Parameters
    ----------
    path : str or Path
        The sweep file (TOML; ``scenarios/README.md``, "Sweep files").
    out_dir : str or Path
        Output folder (table of points, summary, figures).
    serial : bool
        Run in this process (False: on a dask cluster).
    progress : bool
        Show a progress bar.

    Returns
    -------
    dict
        The sweep summary: points ok / failed, squeal propensity, distributions, Spearman rho.
    """
    from .sweep.run import run_sweep
    from .sweep.spec import load_sweep

    return run_sweep(load_sweep(path), out_dir, serial=serial, progress=progress)


def export_modal_data(scenario: Scenario, out_dir: str | Path) -> tuple[Path, Path]:
    """The disc's and the pin's modal data as UFF 2411 / 55 files (``brakesqueal export-modes``),
    readable back as ``modal_file`` of a scenario.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    out_dir : str or Path
        Output folder.

    Returns
    -------
    tuple of Path
        ``disc.uff`` and ``pin.uff``.
    """
    from ..modal.uff import write_uff

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    system = scenario.build_system()
    write_uff(out / "disc.uff", system.disc.to_modal_data())
    contact: Any = scenario.contact  # its class is made from the schema table (make_dataclass): fields unknown to mypy
    pts = system.pin.contact_points(system.zeta, contact.location, contact.inclination_deg)
    write_uff(out / "pin.uff", system.pin.to_modal_data(pts))
    return out / "disc.uff", out / "pin.uff"


def build_fmus(fmu_dir: str | Path | None = None, force: bool = False) -> dict:
    """The FMUs (FMI 2.0 co-simulation; ``brakesqueal build-fmus``), built when missing or stale.

    Parameters
    ----------
    fmu_dir : str or Path, optional
        Target folder (default: the checkout's ``fmus/`` or the user cache).
    force : bool
        Rebuild even if fresh.

    Returns
    -------
    dict
        Model identifier -> path of the ``.fmu``.
    """
    from ..cosim.build import build_fmus as _build

    return _build(fmu_dir, force=force)
