"""The speed study of thesis Fig. 5.9 (Sec. 5.4.1): one scenario run at several disc speeds.

A speed-study file is a scenario file plus a ``[speed_study]`` section (``speeds_rpm``, a list
of constant speeds in rev/min). Each speed is a full run of the scenario with
``drive.speed_rpm`` replaced (the exponential solver by default; unilateral contact, so at 24 rev/min
the pin separates and lands), written to ``DIR/<speed>rpm/`` like ``brakesqueal run``; then
``DIR/speed_study.json`` and ``.csv`` (per speed: squeal frequency, limit-cycle amplitude,
contact loss, fraction of the run out of contact, smallest total normal force) and
``DIR/fig5_9_speed_study.png`` (disc velocity and normal force at each speed, as Fig. 5.9;
the amplitude against the speed) and ``DIR/fig7_20_disc_velocity.png`` (the limit cycle's
disc velocity at each speed on one scale, the prediction column of Fig. 7.20). The thesis:
the amplitude rises with the speed and at 24 rev/min the normal force reaches zero, the pin
loses contact and the (bilateral) model becomes invalid.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..._io import atomic_folder, json_default
from ...errors import ParameterError
from ...reports.speed_study_plots import plot_fig7_20, plot_speed_study
from ...scenario import Scenario, check_value, parse_scenario, read_toml
from .runner import run_scenario

__all__ = ["SpeedStudySpec", "parse_speed_study", "load_speed_study", "run_speed_study", "cmd_speed_study"]

_ROWS = (
    "speed_rpm",
    "squeal_frequency_hz",
    "limit_cycle_amplitude",
    "contact_lost",
    "contact_lost_time_s",
    "fraction_out_of_contact",
    "min_normal_force_n",
    "model_valid",
)


@dataclass(frozen=True)
class SpeedStudySpec:
    """[speed_study]: the constant disc speeds [rev/min] (thesis Fig. 5.9: 1, 2, 4, 24)."""

    speeds_rpm: tuple = (1.0, 2.0, 4.0, 24.0)

    def __post_init__(self):
        if not self.speeds_rpm or any(not (isinstance(v, float) and v > 0) for v in self.speeds_rpm):
            raise ParameterError(
                "speed_study.speeds_rpm", list(self.speeds_rpm), "must be a non-empty list of speeds > 0 rev/min"
            )


def parse_speed_study(data: dict, base_dir: str = ".") -> tuple[Scenario, SpeedStudySpec]:
    """(scenario without [speed_study], spec) from a parsed TOML document; strict keys.

    Parameters
    ----------
    data : dict
        The parsed TOML document.
    base_dir : str
        Folder that relative paths are resolved against.

    Returns
    -------
    scenario : Scenario
    spec : SpeedStudySpec

    Raises
    ------
    ParameterError
        No ``[speed_study]`` table, an unknown key or a bad value.
    """
    data = dict(data)
    table = data.pop("speed_study", None)
    if not isinstance(table, dict):
        raise ParameterError("speed_study", table, "a speed-study file needs a [speed_study] table")
    for key in table:
        if key != "speeds_rpm":
            raise ParameterError(f"speed_study.{key}", table[key], "unknown key; allowed: speeds_rpm")
    values = {}
    if "speeds_rpm" in table:
        raw = check_value("speed_study.speeds_rpm", table["speeds_rpm"], SpeedStudySpec.speeds_rpm)
        values["speeds_rpm"] = tuple(float(v) if isinstance(v, int) and not isinstance(v, bool) else v for v in raw)
    return parse_scenario(data, base_dir), SpeedStudySpec(**values)


def load_speed_study(path: str | Path) -> tuple[Scenario, SpeedStudySpec]:
    """A speed-study file as (scenario, spec) (:func:`parse_speed_study`).

    Parameters
    ----------
    path : str or Path
        The scenario file.

    Returns
    -------
    scenario : Scenario
    spec : SpeedStudySpec
    """
    path = Path(path)
    return parse_speed_study(read_toml(path), str(path.parent))


def _series(folder: Path) -> dict:
    """time, disc_normal_velocity and normal_force from a run's timeseries.csv."""
    with open(folder / "timeseries.csv") as f:
        names = [h.split(" [")[0] for h in f.readline().strip().split(",")]
    data = np.loadtxt(folder / "timeseries.csv", delimiter=",", skiprows=1)
    cols = {n: data[:, i] for i, n in enumerate(names)}
    return {k: cols[k] for k in ("time", "disc_normal_velocity", "normal_force")}


def run_speed_study(sc: Scenario, spec: SpeedStudySpec, out_dir: str | Path, progress: bool = True) -> list[dict]:
    """Run ``sc`` at each speed into ``out_dir``; returns the table rows.

    Parameters
    ----------
    sc : Scenario
        The scenario.
    spec : SpeedStudySpec
        The speeds [rev/min].
    out_dir : str or Path
        The results folder (replaced atomically).
    progress : bool
        Print the solver's progress.

    Returns
    -------
    list of dict
        Per speed: squeal frequency [Hz], limit-cycle amplitude [m/s], contact loss, smallest
        normal force [N] and model validity.
    """
    out_dir = Path(out_dir)
    rows, series = [], []
    with atomic_folder(out_dir) as tmp:
        for rpm in spec.speeds_rpm:
            name = f"{rpm:g}rpm"
            run = replace(sc, name=f"{sc.name}_{name}", drive=replace(sc.drive, speed_rpm=rpm, profile=()))
            summary = run_scenario(run, tmp / name, progress=progress)
            s = _series(tmp / name)
            series.append((rpm, s))
            rows.append(
                {
                    "speed_rpm": rpm,
                    "squeal_frequency_hz": summary["squeal_frequency_hz"],
                    "limit_cycle_amplitude": summary["limit_cycle_amplitude"],
                    "contact_lost": summary["contact_lost"],
                    "contact_lost_time_s": summary.get("contact_lost_time_s"),
                    "fraction_out_of_contact": summary.get("fraction_out_of_contact"),
                    "min_normal_force_n": float(np.min(s["normal_force"])),
                    "model_valid": summary.get("model_valid"),
                }
            )
        doc = {
            "scenario": sc.name,
            "speeds_rpm": list(spec.speeds_rpm),
            "rows": rows,
            "scenario_parameters": sc.as_dict(),
        }
        (tmp / "speed_study.json").write_text(json.dumps(doc, indent=2, default=json_default))
        with open(tmp / "speed_study.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(
                [
                    "speed_rpm [rev/min]",
                    "squeal_frequency_hz [Hz]",
                    "limit_cycle_amplitude [m/s]",
                    "contact_lost [-]",
                    "contact_lost_time_s [s]",
                    "fraction_out_of_contact [-]",
                    "min_normal_force_n [N]",
                    "model_valid [-]",
                ]
            )
            for r in rows:
                w.writerow(["" if r[k] is None else r[k] for k in _ROWS])
        plot_speed_study(series, rows, tmp / "fig5_9_speed_study.png", sc.name)
        plot_fig7_20(series, rows, tmp / "fig7_20_disc_velocity.png", sc.name)
    return rows


def cmd_speed_study(args) -> int:
    """``brakesqueal speed-study FILE --out DIR [--quiet]``.

    Parameters
    ----------
    args : argparse.Namespace
        ``file``, ``out`` and ``quiet``.

    Returns
    -------
    int
        Exit status 0.
    """
    sc, spec = load_speed_study(args.file)
    rows = run_speed_study(sc, spec, args.out, progress=not args.quiet)
    print(f"speed study {sc.name}: results in {args.out}")
    for r in rows:
        amp = r["limit_cycle_amplitude"]
        loss = f"contact lost at {r['contact_lost_time_s']:.4g} s" if r["contact_lost"] else "contact kept"
        f = r["squeal_frequency_hz"]  # None without squeal (squeal_present)
        print(
            f"  {r['speed_rpm']:6g} rev/min: {'no squeal' if f is None else f'{f:.1f} Hz'}, amplitude "
            f"{'n/a' if amp is None else f'{amp:.4g} m/s'}, {loss}, min normal force {r['min_normal_force_n']:.1f} N"
        )
    return 0
