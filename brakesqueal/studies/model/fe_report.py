"""``brakesqueal fe-modes MODEL --out DIR``: a thesis FE model end to end.

MODEL: 'table3.1' (plain disc), 'table3.2' / 'table3.3' / 'table3.4' (tophat Steps 1-3) or
'ch4' (the Ch. 4 disc and pin: UFF files and the FE-based linear pin-on-disc model, eq. 4.18,
against the Kirchhoff / beam model of the default scenario). Writes, atomically into DIR:
table.txt / table.csv (thesis layout), comparison.json (against the thesis table), families.png,
automac.png, sections.png; for 'ch4' also disc.uff, pin.uff and pin_on_disc.json.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..._io import atomic_folder, json_default
from ...errors import ParameterError
from ...fe.families import families
from ...fe.fourier import solve_fourier
from ...fe.geometry import CH4_DISC, DISC_CH4, STEEL_CH3, TABLE_3_1_DISC, THESIS_TOPHATS, disc_section, tophat_section
from ...fe.identify import identify
from ...fe.tables import compare, format_table, thesis_table, write_table_csv
from ...reports.fe_plots import plot_automac, plot_families, plot_sections

__all__ = ["MODELS", "run_fe_modes"]

MODELS = ("table3.1", "table3.2", "table3.3", "table3.4", "ch4")
_ROOT = Path(__file__).resolve().parents[2]


def _write_json(path: Path, obj) -> None:
    path.write_text(json.dumps(obj, indent=1, default=json_default))


def _ch4(folder: Path) -> dict:
    from ...analysis.cea import cea_report
    from ...fe.ch4 import canonical_pin_modes
    from ...fe.export import disc_modal_data, fe_system, pin_modal_data
    from ...fe.solid import PinModel, SolidModes, pin_model, solve_solid
    from ...modal.uff import write_uff
    from ...scenario import load_scenario

    modes = solve_fourier(disc_section(CH4_DISC), DISC_CH4, max_frequency=20000.0)
    write_uff(folder / "disc.uff", disc_modal_data(modes))
    pm = PinModel()
    pmodes = solve_solid(pin_model(pm), 16)
    keep = pmodes.frequencies_hz < 20000.0
    pmodes, families = canonical_pin_modes(
        SolidModes(pmodes.model, pmodes.frequencies_hz[keep], pmodes.shapes[keep]), pm
    )
    write_uff(folder / "pin.uff", pin_modal_data(pmodes, pm))
    sc = load_scenario(_ROOT / "scenarios" / "fig5_5_tuned.toml")
    out = {
        "pin_frequencies_hz": pmodes.frequencies_hz,
        "pin_families": families,
        "disc_modes": int(np.sum(modes.multiplicity())),
        "mu": 0.15,
        "cases": {},
    }
    cases = {
        "kirchhoff_disc+beam_pin": {},
        "fe_disc+beam_pin": {"disc_file": folder / "disc.uff"},
        "fe_disc+fe_pin": {"disc_file": folder / "disc.uff", "pin_file": folder / "pin.uff"},
        "fe_disc_with_tangential+fe_pin": {
            "disc_file": folder / "disc.uff",
            "pin_file": folder / "pin.uff",
            "tangential_coupling": True,
        },
    }
    for name, kw in cases.items():
        kw = {k: (str(v) if isinstance(v, Path) else v) for k, v in kw.items()}
        rep = cea_report(fe_system(sc, **kw), 0.15)
        out["cases"][name] = {
            "unstable": [(u["frequency_hz"], u["real_part_per_s"]) for u in rep["unstable_modes"]],
            "least_stable": rep["least_stable"],
        }
    _write_json(folder / "pin_on_disc.json", out)
    return out


def run_fe_modes(model: str, out: str | Path) -> dict:
    """Run one thesis FE model (module docstring); returns a summary dict.

    Parameters
    ----------
    model : str
        'table3.1' ... 'table3.4' or 'ch4'.
    out : str or Path
        The results folder (replaced atomically).

    Returns
    -------
    dict
        model, modes, families and, against the thesis table, the worst frequency error [%].

    Raises
    ------
    ParameterError
        An unknown model.
    """
    if model not in MODELS:
        raise ParameterError("fe-modes.model", model, "must be one of " + ", ".join(MODELS))
    if model == "table3.1":
        modes = solve_fourier(disc_section(TABLE_3_1_DISC), STEEL_CH3, n_modes=40)
    elif model == "ch4":
        modes = solve_fourier(disc_section(CH4_DISC), DISC_CH4, max_frequency=20000.0)
    else:
        modes = solve_fourier(tophat_section(THESIS_TOPHATS[model[5:]]), STEEL_CH3, max_frequency=20000.0)
    rows = identify(modes)
    fams = families(modes)
    summary: dict = {"model": model, "modes": len(rows)}
    with atomic_folder(out) as folder:
        folder = Path(folder)
        (folder / "table.txt").write_text(format_table(rows, f"brakesqueal fe-modes {model}"))
        write_table_csv(folder / "table.csv", rows)
        if model != "ch4":
            cmp = compare(rows, thesis_table(model[5:]))
            err = [abs(c["error_pct"]) for c in cmp]
            summary.update(
                {
                    "worst_frequency_error_pct": float(np.nanmax(err)),
                    "rows_with_differing_variables": sum(1 for c in cmp if c["differs"]),
                }
            )
            _write_json(folder / "comparison.json", cmp)
        summary["families"] = [[k + 1 for k in f] for f in fams]
        plot_families(modes, fams, folder / "families.png", f"{model}: frequency vs Fourier order")
        plot_automac(modes, folder / "automac.png", f"{model}: AutoMAC of the cross-section")
        plot_sections(modes, folder / "sections.png", 20, f"{model}: cross-sections (antinode)")
        if model == "ch4":
            summary["pin_on_disc"] = _ch4(folder)
        _write_json(folder / "summary.json", summary)
    return summary
