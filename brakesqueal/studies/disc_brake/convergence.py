"""Convergence of a disc brake's unstable eigenvalues with the contact-node density (the pads'
FE mesh, whose friction-face grid carries the contact nodes) and with the number of modes (the
disc's and pads' modal truncation), ``brakesqueal disc-brake FILE --out DIR --convergence``.

Each configuration is the scenario's brake rebuilt with one setting changed (the other keys as
in the file; the pads' through-thickness layers as in the file); its unstable modes come from
:func:`~brakesqueal.analysis.disc_brake.brake_cea`. The modes of the table are the reference
configuration's (the last, finest of each sweep) unstable modes, followed into every other
configuration as the unstable mode of nearest frequency within ``match_rtol``; "-" where none.
Beside them the onset friction coefficient: the smallest mu of a 0.005 grid on [0, 0.8] at which
some mode is unstable, and that mode's frequency (less sensitive than a growth rate near its
onset, which varies like the square root of the distance from it).

Writes ``convergence.json``, ``convergence.csv`` and ``convergence.md`` (the table as in
docs/disc_brake.md).
"""

from __future__ import annotations

import csv
import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..._io import atomic_folder, json_default
from ...analysis.disc_brake import brake_cea, growth_map
from ...scenario.disc_brake import DiscBrakeScenario

__all__ = ["run_convergence", "MESHES", "MAX_FREQUENCIES"]

MESHES = ((2, 4), (4, 8), (6, 12), (8, 16), (12, 24))  # pad elements (radial, angular)
MAX_FREQUENCIES = (12000.0, 16000.0, 20000.0, 25000.0)  # [Hz] of disc and pads together
ONSET_MU_MAX, ONSET_POINTS = 0.8, 161  # the onset mu: first unstable point of this grid (step 0.005)
MODES_PAD_COMPUTED = 80  # free-free pad modes computed for the modes sweep (covers 25 kHz)


def _configuration(sc: DiscBrakeScenario, mesh=None, fmax=None) -> dict:
    t0 = time.perf_counter()
    s = sc
    if fmax is not None:
        secs = dict(sc.sections)
        secs["disc"] = replace(secs["disc"], max_frequency=fmax)
        secs["pad"] = replace(secs["pad"], max_frequency=fmax, n_modes=MODES_PAD_COMPUTED)
        s = replace(sc, sections=secs)
    pads = s.build_pads(*(mesh if mesh is not None else (None, None)))
    brake = s.build(pads=pads)
    an = s.get("analysis")
    r = brake_cea(brake, an.mu if an.mu > 0 else None, rotation=an.rotation, with_friction_slope=an.with_friction_slope)
    mus = np.linspace(0.0, ONSET_MU_MAX, ONSET_POINTS)
    g = growth_map(brake, mus, "clamp_force", [brake.static_load], rotation=an.rotation)
    unstable = np.flatnonzero(g["unstable_count"][0] > 0)
    return {
        "mesh": list(mesh) if mesh is not None else [s.get("pad").radial_elements, s.get("pad").angular_elements],
        "max_frequency_hz": s.get("disc").max_frequency,
        "contact_nodes": brake.n_nodes,
        "active_nodes": int(brake.active.sum()),
        "disc_modes": brake.nd,
        "pad_modes": brake.np_,
        "unstable": [(m["frequency_hz"], m["real_part_per_s"]) for m in r["unstable_modes"]],
        "onset_mu": float(mus[unstable[0]]) if unstable.size else None,
        "onset_frequency_hz": float(g["frequency_hz"][0, unstable[0]]) if unstable.size else None,
        "seconds": time.perf_counter() - t0,
    }


def _follow(rows: list[dict], match_rtol: float) -> list[dict]:
    """Each row's values of the reference (last) row's unstable modes (module docstring)."""
    ref = rows[-1]["unstable"]
    for row in rows:
        found = []
        for f_ref, _ in ref:
            cand = [(abs(f - f_ref), f, g) for f, g in row["unstable"] if abs(f - f_ref) <= match_rtol * f_ref]
            found.append(min(cand)[1:] if cand else None)
        row["followed"] = found
    return rows


def _onset(row: dict) -> str:
    if row["onset_mu"] is None:
        return "-"
    return f"{row['onset_mu']:.3f} ({row['onset_frequency_hz']:.0f})"


def _markdown(sweeps: dict) -> str:
    lines = []
    for name, rows in sweeps.items():
        ref = rows[-1]["unstable"]
        head = (
            "| pad mesh | nodes (active) | f_max [Hz] | modes (disc + pads) | onset mu (f [Hz]) | "
            + " | ".join(f"mode {k + 1}: f [Hz], Re [1/s]" for k in range(len(ref)))
            + " |"
        )
        lines += [f"**{name}**", "", head, "|" + "---|" * (5 + len(ref))]
        for r in rows:
            cells = [f"{v[0]:.1f}, {v[1]:.2f}" if v is not None else "-" for v in r["followed"]]
            lines.append(
                f"| {r['mesh'][0]} x {r['mesh'][1]} | {r['contact_nodes']} ({r['active_nodes']}) | "
                f"{r['max_frequency_hz']:.0f} | {r['disc_modes']} + {r['pad_modes']} | {_onset(r)} | "
                + " | ".join(cells)
                + " |"
            )
        lines.append("")
    return "\n".join(lines)


def run_convergence(
    sc: DiscBrakeScenario, out: str | Path, meshes=MESHES, max_frequencies=MAX_FREQUENCIES, match_rtol: float = 0.03
) -> dict:
    """The two sweeps (module docstring) and their files.

    Parameters
    ----------
    sc : DiscBrakeScenario
        The brake.
    out : str or Path
        Output folder (replaced).
    meshes : sequence of (int, int)
        Pad meshes (radial, angular elements) of the node-density sweep, coarse to fine.
    max_frequencies : sequence of float
        Modal truncations [Hz] (disc and pads) of the modes sweep, at the file's mesh.
    match_rtol : float
        Frequency window for following a mode.

    Returns
    -------
    dict
        {'contact-node density': rows, 'number of modes': rows}.
    """
    sweeps = {
        "contact-node density": _follow([_configuration(sc, mesh=m) for m in meshes], match_rtol),
        "number of modes": _follow([_configuration(sc, fmax=f) for f in max_frequencies], match_rtol),
    }
    with atomic_folder(out) as tmp:
        tmp = Path(tmp)
        (tmp / "convergence.json").write_text(json.dumps(sweeps, indent=1, default=json_default))
        (tmp / "convergence.md").write_text(_markdown(sweeps))
        with (tmp / "convergence.csv").open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(
                [
                    "sweep",
                    "radial_elements",
                    "angular_elements",
                    "contact_nodes",
                    "active_nodes",
                    "max_frequency_hz",
                    "disc_modes",
                    "pad_modes",
                    "mode",
                    "frequency_hz",
                    "real_part_per_s",
                ]
            )
            for name, rows in sweeps.items():
                for r in rows:
                    for k, v in enumerate(r["followed"]):
                        f, g = v if v is not None else (np.nan, np.nan)
                        w.writerow(
                            [
                                name,
                                *r["mesh"],
                                r["contact_nodes"],
                                r["active_nodes"],
                                r["max_frequency_hz"],
                                r["disc_modes"],
                                r["pad_modes"],
                                k + 1,
                                f"{f:.6g}",
                                f"{g:.6g}",
                            ]
                        )
    return sweeps
