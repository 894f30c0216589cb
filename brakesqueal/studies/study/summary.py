"""Summaries of a parameter study (:mod:`brakesqueal.studies.study.run`, thesis Ch. 4) as JSON-ready
dicts, and their headline lines (CLI):

* a map (:func:`map_summary`): counts, maximum growth rate and where, squeal frequency
  range, unstable extent, the critical (threshold) values of each axis;
* a line, a sweep or a slice (:func:`line_summary`): lock-in / lock-out / onset-without-
  lock-in events of the tracked modes with the dominant components (CEA,
  :mod:`brakesqueal.analysis.cea`) of the modes involved, unstable ranges, maximum growth.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ...analysis.affine import AffineContactModel
from .spec import DISPLAY, MIN_SHARE, display

__all__ = ["map_summary", "line_summary", "components_text", "headline"]


def _f(v) -> float | None:
    """float, or None for nan / inf (JSON has no nan)."""
    v = float(v)
    return v if math.isfinite(v) else None


def _components(model: AffineContactModel, values: dict, lam: complex) -> list[dict]:
    """Dominant components (CEA of (M, C, K) at ``values``) of the mode nearest ``lam``."""
    from ...analysis.cea import cea

    M, C, K = model.matrices(values)
    modes = cea((M, C, K), labels=list(model.dof_labels), min_share=MIN_SHARE)
    md = min(modes, key=lambda m: abs(m.eigenvalue - lam))
    return [
        {"name": (c.body + " " if c.body else "") + c.name, "share": round(float(c.share), 4)} for c in md.components
    ]


def components_text(components: list[dict]) -> str:
    """The dominant components of a mode as text: 'name NN%, ...'.

    Parameters
    ----------
    components : list of dict
        'name' and 'share' [-] of each component.

    Returns
    -------
    str
    """
    return ", ".join(f"{c['name']} {100 * c['share']:.0f}%" for c in components)


def _event_dict(e, tracks, model, values_at) -> dict:
    """One ModeEvent as JSON, with the dominant components of its tracks at the grid point
    on the stable side of the event (before a lock-in / onset, after a lock-out)."""
    p = e.interval[0] if e.kind in ("lock_in", "onset") else e.interval[1]
    vals = values_at(p)
    modes = []
    for t in e.tracks:
        comps = _components(model, vals, complex(tracks.eigenvalues[p, t]))
        modes.append(
            {"track": int(t), "label": tracks.labels[t], "components": comps, "components_text": components_text(comps)}
        )
    out = {
        "kind": e.kind,
        "parameter": e.parameter,
        "value": float(e.value),
        "between": [float(tracks.values[e.interval[0]]), float(tracks.values[e.interval[1]])],
        "frequency_hz": float(e.frequency_hz),
        "modes": modes,
        "components_at": float(tracks.values[p]),
    }
    if e.kind == "onset":
        out["with_lock_in"] = bool(e.coalesced)
    if e.kind == "restabilisation":
        out["with_lock_out"] = bool(e.coalesced)
    return out


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) index of each run of True."""
    out, i, n = [], 0, mask.size
    while i < n:
        if mask[i]:
            j = i
            while j + 1 < n and mask[j + 1]:
                j += 1
            out.append((i, j))
            i = j + 1
        else:
            i += 1
    return out


def line_summary(res, model, along: str, at: dict, location: str) -> tuple[dict, Any]:
    """Summary of a one-row StabilityMap (a sweep): events with components, unstable
    ranges, maximum growth rate, squeal frequencies. Returns (dict, ModeTracks).

    Parameters
    ----------
    res : StabilityMap
        A one-row map.
    model : AffineContactModel
        The model (for the components of each event's mode).
    along : str
        The swept parameter.
    at : dict
        The values of the fixed parameters.
    location : str
        The contact location.

    Returns
    -------
    summary : dict
        Events, unstable ranges, the largest growth rate [1/s] and squeal frequencies [Hz].
    tracks : ModeTracks
    """
    tr = res.row(0)
    xs = res.x_values
    unst_band = res.n_unstable_in_band[0] > 0
    base = {k: v for k, v in res.values.items()}

    def values_at(p):
        v = dict(base)
        v[along] = float(xs[p])
        return v

    ranges = _unstable_ranges(tr, xs, unst_band)
    ev = [
        e
        for e in tr.events
        if e.kind in ("lock_in", "lock_out")
        or (e.kind == "onset" and not e.coalesced)
        or (e.kind == "restabilisation" and not e.coalesced)
    ]
    events = [_event_dict(e, tr, model, values_at) for e in ev]
    out = {
        "along": along,
        "at": {k: float(v) for k, v in at.items()},
        "location": location,
        "values": {"start": float(xs[0]), "stop": float(xs[-1]), "count": int(xs.size)},
        "lock_ins": [e for e in events if e["kind"] == "lock_in"],
        "lock_outs": [e for e in events if e["kind"] == "lock_out"],
        "onsets_without_lock_in": [e for e in events if e["kind"] == "onset"],
        "restabilisations_without_lock_out": [e for e in events if e["kind"] == "restabilisation"],
        "unstable_ranges": ranges,
        "unstable_points": int(unst_band.sum()),
        "unstable_points_whole_spectrum": int((res.n_unstable[0] > 0).sum()),
    }
    out.update(_line_growth(res, along, unst_band))
    out["tracks"] = [
        {
            "track": t,
            "label": tr.labels[t],
            "in_band": tr.in_band(t),
            "unstable_somewhere": bool(tr.unstable[:, t].any()),
        }
        for t in range(len(tr.labels))
    ]
    return out, tr


def _unstable_ranges(tr, xs: np.ndarray, unst_band: np.ndarray) -> list[dict]:
    """The line's unstable ranges: from the onset (or the first unstable point) to the
    restabilisation (or the last), and whether a range is open at either end of the line."""
    ranges = []
    for i0, i1 in _runs(unst_band):
        lo, hi = float(xs[i0]), float(xs[i1])
        ons = [e.value for e in tr.onsets if e.interval == (i0 - 1, i0)]
        res_ = [e.value for e in tr.of_kind("restabilisation") if e.interval == (i1, i1 + 1)]
        ranges.append(
            {
                "from": min(ons) if ons else lo,
                "to": max(res_) if res_ else hi,
                "open_start": i0 == 0,
                "open_end": i1 == xs.size - 1,
            }
        )
    return ranges


def _line_growth(res, along: str, unst_band: np.ndarray) -> dict:
    """The line's largest growth rate in the band (with its frequency and where) and the
    squeal frequencies' range; None for both if no point is unstable in the band."""
    xs, growth, fsq = res.x_values, res.max_growth_rate[0], res.squeal_frequency_hz[0]
    if not unst_band.any():
        return {"max_growth_rate": None, "squeal_frequency_hz": None}
    k = int(np.argmax(np.where(unst_band, growth, -np.inf)))
    return {
        "max_growth_rate": {"value_per_s": float(growth[k]), "frequency_hz": _f(fsq[k]), along: float(xs[k])},
        "squeal_frequency_hz": {"min": float(np.nanmin(fsq)), "max": float(np.nanmax(fsq))},
    }


def _critical(res, axis: str) -> dict | None:
    """Smallest value of the x (y) axis at which an in-band mode is unstable, over all rows
    (columns); between grid points interpolated from the tracked onset events."""
    unst = res.n_unstable_in_band > 0
    if axis == "y":
        unst = unst.T
    vals = res.x_values if axis == "x" else res.y_values
    other = res.y_values if axis == "x" else res.x_values
    oname = res.y_name if axis == "x" else res.x_name
    best = None
    for i in range(unst.shape[0]):
        if not unst[i].any():
            continue
        j = int(np.argmax(unst[i]))
        v, how = float(vals[j]), "grid point (unstable at the start of the axis)" if j == 0 else "grid point"
        if j > 0:
            tr = res.row(i) if axis == "x" else res.column(i)
            ons = [e.value for e in tr.onsets if e.interval == (j - 1, j)]
            if ons:
                v, how = float(min(ons)), "onset event (interpolated between grid points)"
        if best is None or v < best["value"]:
            best = {"value": v, "at": {oname: float(other[i])}, "grid_value": float(vals[j]), "from": how}
    return best


def map_summary(res) -> dict:
    """Counts, largest growth rate, unstable extent and critical values of a 2-D stability map.

    Parameters
    ----------
    res : StabilityMap
        The map.

    Returns
    -------
    dict
        counts, max_growth_rate [1/s] with its frequency [Hz], squeal_frequency_hz,
        unstable_extent, critical, unstable_tracks and whole_spectrum_unstable_frequency_hz (None
        entries without an unstable point).
    """
    nb = res.n_unstable_in_band
    unst = nb > 0
    growth, fsq = res.max_growth_rate, res.squeal_frequency_hz
    out: dict[str, Any] = {
        "counts": {
            "points": int(nb.size),
            "unstable_points": int(unst.sum()),
            "unstable_points_whole_spectrum": int((res.n_unstable > 0).sum()),
            "max_unstable_modes_at_a_point": int(nb.max()),
            "dof": int(res.info["n_dof"]),
            "tracked_modes": int(res.info.get("tracked_modes", 0)),
        }
    }
    if unst.any():
        iy, ix = np.unravel_index(int(np.argmax(np.where(unst, growth, -np.inf))), unst.shape)
        out["max_growth_rate"] = {
            "value_per_s": float(growth[iy, ix]),
            "frequency_hz": float(fsq[iy, ix]),
            res.x_name: float(res.x_values[ix]),
            res.y_name: float(res.y_values[iy]),
        }
        out["squeal_frequency_hz"] = {"min": float(np.nanmin(fsq)), "max": float(np.nanmax(fsq))}
        cols, rows = np.flatnonzero(unst.any(0)), np.flatnonzero(unst.any(1))
        out["unstable_extent"] = {
            res.x_name: [float(res.x_values[cols[0]]), float(res.x_values[cols[-1]])],
            res.y_name: [float(res.y_values[rows[0]]), float(res.y_values[rows[-1]])],
        }
        out["critical"] = {"x": _critical(res, "x"), "y": _critical(res, "y")}
        lab = np.array(res.track_labels)
        tracked_unst = (res.tracked.real > res.growth_rtol * np.abs(res.tracked)).any((0, 1))
        out["unstable_tracks"] = sorted(set(lab[tracked_unst].tolist()))
    else:
        out.update(
            max_growth_rate=None, squeal_frequency_hz=None, unstable_extent=None, critical=None, unstable_tracks=[]
        )
    whole = res.unstable_mask.any(-1)
    if whole.any():
        fr = res.frequencies_hz[res.unstable_mask]
        out["whole_spectrum_unstable_frequency_hz"] = {"min": float(fr.min()), "max": float(fr.max())}
    else:
        out["whole_spectrum_unstable_frequency_hz"] = None
    return out


# --------------------------------------------------------------------------------------
# headline numbers (CLI)
# --------------------------------------------------------------------------------------
def _event_line(e: dict) -> str:
    kind = {
        "lock_in": "lock-in",
        "lock_out": "lock-out",
        "onset": "onset WITHOUT lock-in",
        "restabilisation": "restabilisation without lock-out",
    }[e["kind"]]
    modes = " + ".join(f"#{m['track']} {m['label']}" for m in e["modes"])
    comps = "; ".join(m["components_text"] for m in e["modes"])
    return f"{kind} at {display(e['parameter'], e['value'])}, {e['frequency_hz']:.1f} Hz: {modes} [{comps}]"


def _line_headline(sl: dict, indent: str = "    ") -> list[str]:
    out = []
    evs = sl["lock_ins"] + sl["lock_outs"] + sl["onsets_without_lock_in"] + sl["restabilisations_without_lock_out"]
    evs.sort(key=lambda e: e["value"])
    for e in evs:
        out.append(indent + _event_line(e))
    if sl["unstable_ranges"]:
        rr = ", ".join(
            f"[{r['from'] * DISPLAY[sl['along']][1]:.4g}, {r['to'] * DISPLAY[sl['along']][1]:.4g}]"
            for r in sl["unstable_ranges"]
        )
        g = sl["max_growth_rate"]
        out.append(
            f"{indent}unstable {DISPLAY[sl['along']][0]} ranges {rr}; max Re = {g['value_per_s']:.4g} 1/s "
            f"at {display(sl['along'], g[sl['along']])} ({g['frequency_hz']:.1f} Hz)"
        )
    else:
        out.append(indent + "stable along the whole sweep")
    return out


def headline(summary: dict) -> list[str]:
    """The headline numbers of a study summary, as lines of text.

    Parameters
    ----------
    summary : dict
        A study summary (:func:`~brakesqueal.studies.study.run.run_study`).

    Returns
    -------
    list of str
    """
    band = summary["band_hz"]
    bt = f" in {band[0]:g}-{band[1]:g} Hz" if band else ""
    lines = []
    if summary["kind"] == "map":
        gx, gy = summary["grid"]["x"], summary["grid"]["y"]
        c = summary["counts"]
        lines.append(
            f"map {DISPLAY[gy['name']][0]} x {DISPLAY[gx['name']][0]}: {gy['count']} x {gx['count']} points, "
            f"{c['unstable_points']} unstable{bt} (whole spectrum: {c['unstable_points_whole_spectrum']})"
        )
        g = summary["max_growth_rate"]
        if g:
            lines.append(
                f"  max Re(lambda) = {g['value_per_s']:.4g} 1/s at {display(gx['name'], g[gx['name']])}, "
                f"{display(gy['name'], g[gy['name']])} ({g['frequency_hz']:.1f} Hz)"
            )
            f = summary["squeal_frequency_hz"]
            lines.append(
                f"  squeal frequencies {f['min']:.1f} - {f['max']:.1f} Hz; unstable tracks: "
                + ", ".join(summary["unstable_tracks"])
            )
            for ax, g_ in (("x", gx), ("y", gy)):
                cr = summary["critical"][ax]
                ((oname, oval),) = cr["at"].items()
                ext = summary["unstable_extent"][g_["name"]]
                sc = DISPLAY[g_["name"]][1]
                lines.append(
                    f"  critical (smallest unstable) {display(g_['name'], cr['value'])} at "
                    f"{display(oname, oval)}; unstable {DISPLAY[g_['name']][0]} extent "
                    f"[{ext[0] * sc:.4g}, {ext[1] * sc:.4g}]"
                )
        for sl in summary.get("slices", []):
            ((an, av),) = sl["at"].items()
            lines.append(f"  slice along {DISPLAY[sl['along']][0]} at {display(an, av)}:")
            lines += _line_headline(sl)
    else:
        gx = summary["grid"]["x"]
        for sl in summary["results"]:
            lines.append(f"sweep {DISPLAY[gx['name']][0]} ({gx['count']} points{bt}), contact at {sl['location']}:")
            lines += _line_headline(sl, "  ")
    return lines
