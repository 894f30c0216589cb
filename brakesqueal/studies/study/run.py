"""Parameter studies of the linear pin-on-disc model from a scenario's ``[study]`` table
(thesis Ch. 4: Figs. 4.7, 4.9-4.14, 4.23).

A study is either

* ``kind = "map"``: the eigenvalues of eq. (4.18) on a grid over two contact parameters
  (:func:`brakesqueal.analysis.maps.stability_map`), e.g. Fig. 4.7 (alpha x k_n), 4.9
  (k_n x mu), 4.13 (k_n x k_t); optionally with 1-D *slices* through the plane at given
  parameter values (Figs. 4.10, 4.11 are slices of Fig. 4.9), each a dedicated tracked
  sweep at exactly that value; or
* ``kind = "sweep"``: a tracked 1-D sweep of one parameter (Figs. 4.10, 4.11, 4.14), for
  one or several contact locations (Fig. 4.23: corner and neutral axis).

All other contact parameters come from the scenario's ``[contact]`` table (friction
coefficient: mu(V = 1) of its friction law), overridden by ``[study].fixed``. The model is
eq. (4.18) exactly: non-rotating disc, constant mu, no friction slope (as Ch. 4).

:func:`parse_study` validates the table (every bad key is a ParameterError naming
``study.key``, its value and what is allowed) into a frozen :class:`StudySpec`;
:func:`run_study` computes it and writes, atomically (a temporary folder moved into place
when complete), into the output folder:

  summary.json   counts, maximum growth rate and where, squeal frequency range, the
                 critical (threshold) values, lock-in / lock-out / onset-without-lock-in
                 events along the sweeps and slices with the dominant components (CEA,
                 :mod:`brakesqueal.analysis.cea`) of the modes involved
  study.npz      grid, all eigenvalues, unstable / in-band masks, tracked modes, and
                 ``parameters`` (a JSON string: study, parameter values, scenario)
  *.png          plots after the thesis figures (:mod:`brakesqueal.reports.study_plots`)

The summaries and headline lines are built in :mod:`brakesqueal.studies.study.summary`.

Schema of the table: ``scenarios/README.md``, section "[study]".
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..._io import json_default
from ...analysis.affine import AffineContactModel
from ...analysis.maps import stability_map
from ...errors import ParameterError
from .spec import DISPLAY, STUDY_KEYS, AxisSpec, StudySpec, display, parse_study
from .summary import headline, line_summary, map_summary

__all__ = ["StudySpec", "AxisSpec", "parse_study", "run_study", "headline", "DISPLAY", "STUDY_KEYS"]


def base_values(scenario, spec: StudySpec) -> dict:
    """All six parameters from the scenario's [contact] (mu: mu(V = 1) of its friction
    law), overridden by ``study.fixed``; plus the contact location."""
    c = scenario.contact
    vals = {
        "friction_coefficient": float(scenario.build_friction().mu(np.array(1.0))),
        "normal_stiffness_per_length": c.normal_stiffness_per_length,
        "tangential_stiffness_per_length": c.tangential_stiffness_per_length,
        "normal_damping_per_length": c.normal_damping_per_length,
        "tangential_damping_per_length": c.tangential_damping_per_length,
        "inclination_deg": c.inclination_deg,
    }
    vals.update(spec.fixed_dict)
    vals["location"] = c.location
    return vals


def _write_atomic(out_dir: Path, write: Callable[[Path], None]) -> None:
    """Call ``write(tmp)`` on a temporary sibling folder and move it to ``out_dir``; an
    existing ``out_dir`` is replaced only once the new one is complete. On any failure
    nothing is left behind (and an existing ``out_dir`` is kept)."""
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        write(tmp)
        if out_dir.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.old.", dir=out_dir.parent))
            os.replace(out_dir, old / "d")
            try:
                os.replace(tmp, out_dir)
            except BaseException:
                os.replace(old / "d", out_dir)
                shutil.rmtree(old, ignore_errors=True)
                raise
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, out_dir)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


_OUTPUT_SUFFIXES = (".png", ".json", ".npz")


def _check_out_dir(out_dir: Path) -> None:
    if out_dir.exists():
        if not out_dir.is_dir():
            raise ParameterError("out_dir", str(out_dir), "must be a folder (it exists as a file)")
        foreign = [p.name for p in out_dir.iterdir() if p.suffix not in _OUTPUT_SUFFIXES or p.is_dir()]
        if foreign:
            raise ParameterError(
                "out_dir",
                str(out_dir),
                "exists and holds files that are not study results "
                f"({', '.join(sorted(foreign)[:3])}); choose a new or empty folder",
            )


def _slice_file(along: str, at_name: str, at_value: float) -> str:
    s_al, s_at = DISPLAY[along][0], DISPLAY[at_name][0]
    v = f"{at_value * DISPLAY[at_name][1]:.4g}".replace("-", "m")
    return f"slice_{s_al}_at_{s_at}_{v}.png"


# --------------------------------------------------------------------------------------
# the runner
# --------------------------------------------------------------------------------------
def run_study(
    scenario, out_dir: str | Path, *, system=None, progress: Callable[[str], None] | None = None, plots: bool = True
) -> dict:
    """Run the scenario's ``[study]`` and write its results to ``out_dir`` (atomically);
    returns the summary (the content of summary.json).

    ``system``: optionally a prebuilt :class:`~brakesqueal.assembly.pin_on_disc.PinOnDisc`
    (or its :class:`~brakesqueal.analysis.affine.AffineContactModel`) of the same [disc],
    [pin] and contact geometry (nodes, radius), to save the build when several studies
    share a structure; every contact parameter and the location are taken from the
    scenario and the study, never from the system. ``progress``: called with one line per
    stage. ``plots=False`` skips the PNGs.

    Parameters
    ----------
    scenario : Scenario
        The scenario with its ``[study]`` table.
    out_dir : str or Path
        The results folder (replaced atomically).
    system : PinOnDisc, AffineContactModel or None
        A prebuilt model of the same structure (None: built).
    progress : callable or None
        Called with one line per stage.
    plots : bool
        Write the PNGs.

    Returns
    -------
    dict
        The summary (the content of ``summary.json``).

    Raises
    ------
    ParameterError
        A bad ``[study]`` table or output folder.
    """
    t0 = time.perf_counter()
    say = progress or (lambda msg: None)
    spec = parse_study(scenario.study)
    out_dir = Path(out_dir)
    _check_out_dir(out_dir)
    values = base_values(scenario, spec)
    model = _model(scenario, system, say)
    run = _Run(model, spec, values, say, plots, timings={"build": time.perf_counter() - t0})
    summary: dict[str, Any] = {
        "scenario": scenario.name,
        "description": scenario.description,
        "kind": spec.kind,
        "model": "eq. (4.18): linear pin-on-disc model, constant friction coefficient, "
        "non-rotating disc (thesis Ch. 4)",
        "study": spec.as_dict(),
        "band_hz": None if spec.band_hz is None else list(spec.band_hz),
    }
    if spec.kind == "map":
        _run_map(run, summary)
    else:
        _run_sweeps(run, summary)
    summary["plots"] = []
    _add_parameters(run, summary, scenario)
    title = f"{scenario.name}: {scenario.description}"
    _write_atomic(out_dir, lambda tmp: _write(tmp, run, summary, title, t0))
    return summary


@dataclass(eq=False)
class _Run:
    """What a study accumulates: the arrays of study.npz, the figures to draw, timings [s]."""

    model: AffineContactModel
    spec: StudySpec
    values: dict
    say: Callable[[str], None]
    plots: bool
    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    figures: list[tuple] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)

    def fixed_for(self, *swept, location=None) -> dict:
        """The base values without the ``swept`` parameters, at ``location`` (default: the scenario's)."""
        f = {k: v for k, v in self.values.items() if k != "location" and k not in swept}
        f["location"] = location or self.values["location"]
        return f


def _model(scenario, system, say) -> AffineContactModel:
    """The affine model of ``system`` (built from the scenario when None), checked
    against the scenario's contact geometry."""
    if system is None:
        say("building the system (disc, pin, contact) ...")
        system = scenario.build_system()
    if isinstance(system, AffineContactModel):
        return system
    c = scenario.contact
    if system.contact.nodes != c.nodes or not math.isclose(system.contact.radius, c.radius):
        raise ParameterError(
            "system",
            f"{system.contact.nodes} nodes at r = {system.contact.radius:g} m",
            f"must have the scenario's contact geometry ({c.nodes} nodes at r = {c.radius:g} m)",
        )
    return AffineContactModel.from_system(system)


def _run_map(run: _Run, summary: dict) -> None:
    """The map over (x, y) and its slices (each a tracked sweep at exactly that value)."""
    spec, model, values, say = run.spec, run.model, run.values, run.say
    xv, yv = spec.x.values, spec.y.values
    say(
        f"map {display(spec.y.name, None)} x {display(spec.x.name, None)}: {yv.size} x {xv.size} = "
        f"{xv.size * yv.size} points ..."
    )
    ta = time.perf_counter()
    res = stability_map(
        model,
        x=(spec.x.name, xv),
        y=(spec.y.name, yv),
        fixed=run.fixed_for(spec.x.name, spec.y.name),
        band_hz=spec.band_hz,
        track=True,
    )
    run.timings["map"] = time.perf_counter() - ta
    summary["parameters"] = {k: (None if k in (spec.x.name, spec.y.name) else v) for k, v in values.items()}
    summary["grid"] = {"x": spec.x.as_dict(), "y": spec.y.as_dict()}
    summary.update(map_summary(res))
    run.arrays.update(
        x_values=xv,
        y_values=yv,
        eigenvalues=res.eigenvalues,
        unstable_mask=res.unstable_mask,
        in_band_mask=res.in_band_mask,
        n_unstable_in_band=res.n_unstable_in_band,
        max_growth_rate=res.max_growth_rate,
        squeal_frequency_hz=res.squeal_frequency_hz,
        tracked=res.tracked,
        track_labels=np.array(res.track_labels),
    )
    run.figures.append(("map", res))
    slices = [(spec.y.name, spec.x.name, v, spec.y) for v in spec.x_slices] + [
        (spec.x.name, spec.y.name, v, spec.x) for v in spec.y_slices
    ]
    summary["slices"] = []
    ta = time.perf_counter()
    for k, (along, at_name, at_value, axis) in enumerate(slices):
        say(f"slice {k + 1}/{len(slices)}: {display(along, None)} at {display(at_name, at_value)} ...")
        sv = np.linspace(axis.start, axis.stop, spec.slice_count)
        fx = run.fixed_for(along)
        fx[at_name] = at_value
        r1 = stability_map(model, x=(along, sv), y=None, fixed=fx, band_hz=spec.band_hz, track=True)
        sl, tr = line_summary(r1, model, along, {at_name: at_value}, fx["location"])
        sl["plot"] = _slice_file(along, at_name, at_value) if run.plots else None
        summary["slices"].append(sl)
        pre = f"slice{k}."
        run.arrays.update(
            {
                pre + "values": sv,
                pre + "eigenvalues": r1.eigenvalues[0],
                pre + "tracked": r1.tracked[0],
                pre + "track_labels": np.array(r1.track_labels),
            }
        )
        run.figures.append(("slice", sl, tr, r1))
    run.timings["slices"] = time.perf_counter() - ta


def _run_sweeps(run: _Run, summary: dict) -> None:
    """The tracked sweep along x at each contact location."""
    spec, model, values, say = run.spec, run.model, run.values, run.say
    xv = spec.x.values
    locs = spec.locations or (values["location"],)
    summary["parameters"] = {k: (None if k == spec.x.name else v) for k, v in values.items() if k != "location"}
    summary["grid"] = {"x": spec.x.as_dict()}
    summary["locations"] = list(locs)
    summary["results"] = []
    run.arrays["values"] = xv
    run.arrays["locations"] = np.array(locs)
    ta = time.perf_counter()
    for loc in locs:
        say(f"sweep {display(spec.x.name, None)}: {xv.size} points, contact at {loc} ...")
        r1 = stability_map(
            model,
            x=(spec.x.name, xv),
            y=None,
            fixed=run.fixed_for(spec.x.name, location=loc),
            band_hz=spec.band_hz,
            track=True,
        )
        sl, tr = line_summary(r1, model, spec.x.name, {}, loc)
        sl["plot"] = f"sweep_{loc}.png" if run.plots else None
        summary["results"].append(sl)
        pre = f"{loc}."
        run.arrays.update(
            {
                pre + "eigenvalues": r1.eigenvalues[0],
                pre + "unstable_mask": r1.unstable_mask[0],
                pre + "in_band_mask": r1.in_band_mask[0],
                pre + "max_growth_rate": r1.max_growth_rate[0],
                pre + "squeal_frequency_hz": r1.squeal_frequency_hz[0],
                pre + "tracked": r1.tracked[0],
                pre + "track_labels": np.array(r1.track_labels),
            }
        )
        run.figures.append(("sweep", sl, tr, r1))
    run.timings["sweeps"] = time.perf_counter() - ta
    if len(locs) > 1 and run.plots:
        run.figures.append(("locations", summary["results"], [f[3] for f in run.figures if f[0] == "sweep"]))
        summary["locations_plot"] = "locations.png"


def _add_parameters(run: _Run, summary: dict, scenario) -> None:
    """study.npz's ``parameters`` (JSON: study, values used, locations, band, model,
    scenario) and the axis names."""
    spec, values = run.spec, run.values
    used = dict(summary["parameters"])
    used["location"] = values["location"] if spec.kind == "map" else None
    params_json = json.dumps(
        {
            "study": spec.as_dict(),
            "values": used,
            "locations": summary.get("locations", [values["location"]]),
            "band_hz": summary["band_hz"],
            "model": summary["model"],
            "scenario": scenario.as_dict(),
        },
        default=json_default,
    )
    run.arrays["parameters"] = np.array(params_json)
    run.arrays["x_name"] = np.array(spec.x.name)
    if spec.y is not None:
        run.arrays["y_name"] = np.array(spec.y.name)


def _write(tmp: Path, run: _Run, summary: dict, title: str, t0: float) -> None:
    """study.npz, the plots (:mod:`brakesqueal.reports.study_plots`) and summary.json into ``tmp``."""
    ta = time.perf_counter()
    np.savez_compressed(tmp / "study.npz", **run.arrays)
    if run.plots:
        run.say("plots ...")
        from ...reports import study_plots as sp

        for fig in run.figures:
            if fig[0] == "map":
                summary["plots"] += sp.plot_map(fig[1], summary, tmp, title)
            elif fig[0] in ("slice", "sweep"):
                summary["plots"].append(sp.plot_sweep(fig[2], fig[3], fig[1], tmp / fig[1]["plot"], title))
            else:
                summary["plots"].append(sp.plot_locations(fig[1], fig[2], tmp / "locations.png", title))
    run.timings["write"] = time.perf_counter() - ta
    summary["timings_s"] = run.timings
    summary["wall_time_s"] = time.perf_counter() - t0
    (tmp / "summary.json").write_text(json.dumps(summary, indent=2, default=json_default, allow_nan=False))
