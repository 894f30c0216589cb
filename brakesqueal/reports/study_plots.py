"""Plots of a parameter study (:mod:`brakesqueal.studies.study.run`), laid out like the thesis figures.

* maps (Figs. 4.7, 4.9, 4.13): ``map.png`` (a) the predicted squeal frequency (most
  unstable in-band mode) over the plane and (b) the largest positive real part, white
  where stable; the slices are drawn as dashed lines (red: at a fixed x, black: at a
  fixed y, as the planes of Fig. 4.9). ``map_surfaces.png``: the same as surfaces of the
  tracked in-band modes, (a) natural frequencies, (b) positive real parts (Fig. 4.9).
* sweeps and slices (Figs. 4.10, 4.11, 4.14): (a) natural frequencies of the tracked
  in-band modes against the parameter, unstable parts drawn thick, lock-in / lock-out /
  onset-without-lock-in marked; (b) the same eigenvalues on the complex plane.
* several contact locations (Fig. 4.23): ``locations.png``, (a) squeal frequency and
  (b) largest positive real part against the parameter, one series per location.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .labels import DISPLAY, axis_label, display  # noqa: E402

__all__ = ["plot_map", "plot_sweep", "plot_locations"]

_EVENT_STYLE = {
    "lock_in": ("tab:red", ":", "lock-in"),
    "lock_out": ("tab:blue", ":", "lock-out"),
    "onset": ("tab:purple", "--", "onset without lock-in"),
    "restabilisation": ("tab:green", "--", "restabilisation without lock-out"),
}


def _colours(shown) -> dict:
    """One colour per track (two tracks may share a label)."""
    cmap = plt.get_cmap("tab10")
    return {t: cmap(k % 10) for k, t in enumerate(shown)}


def _wrap(text: str, width: int = 130) -> str:
    return "\n".join(textwrap.wrap(text, width)) if text else ""


def _track_names(labels, shown) -> dict:
    """Legend names: the dominant DOF at the start; '#t' added where two tracks share it."""
    counts: dict = {}
    for t in shown:
        counts[labels[t]] = counts.get(labels[t], 0) + 1
    return {t: labels[t] + (f" (#{t})" if counts[labels[t]] > 1 else "") for t in shown}


def _slice_lines(ax, summary, sx, sy):
    for sl in summary.get("slices", []):
        ((name, value),) = sl["at"].items()
        if name == summary["grid"]["x"]["name"]:
            ax.axvline(value * sx, color="tab:red", ls="--", lw=1.2)
        else:
            ax.axhline(value * sy, color="k", ls="--", lw=1.2)


def plot_map(res, summary: dict, folder: Path, title: str = "") -> list[str]:
    """``map.png`` and ``map_surfaces.png`` in ``folder``; returns the file names.

    Parameters
    ----------
    res : StabilityMap
        The map.
    summary : dict
        The study summary (band_hz [Hz], max_growth_rate, slices, parameters).
    folder : Path
        The output folder.
    title : str
        Title line.

    Returns
    -------
    list of str
    """
    xn, yn = res.x_name, res.y_name
    sx, sy = DISPLAY[xn][1], DISPLAY[yn][1]
    X, Y = res.x_values * sx, res.y_values * sy
    unst = res.n_unstable_in_band > 0
    band = summary["band_hz"]
    bt = f" ({band[0]:g}-{band[1]:g} Hz)" if band else ""
    fig, axs = plt.subplots(1, 2, figsize=(13, 5.2), constrained_layout=True)
    panels = (
        (
            "(a) predicted squeal frequencies" + bt,
            res.squeal_frequency_hz,
            "viridis",
            "frequency of the most unstable mode [Hz]",
        ),
        (
            "(b) real parts of the eigenvalues (positive values only)",
            np.where(unst, res.max_growth_rate, np.nan),
            "magma_r",
            "largest Re(lambda) > 0 [1/s]",
        ),
    )
    for ax, (name, Z, cmap, clabel) in zip(axs, panels):
        ax.set_facecolor("white")
        if np.isfinite(Z).any():
            m = ax.pcolormesh(X, Y, Z, shading="nearest", cmap=cmap)
            fig.colorbar(m, ax=ax, label=clabel)
            if unst.any() and not unst.all():
                ax.contour(X, Y, unst.astype(float), levels=[0.5], colors="0.3", linewidths=0.8)
        else:
            ax.text(0.5, 0.5, "stable everywhere" + bt, transform=ax.transAxes, ha="center", va="center")
        _slice_lines(ax, summary, sx, sy)
        g = summary.get("max_growth_rate")
        if g:
            ax.plot(
                g[xn] * sx,
                g[yn] * sy,
                "c*",
                ms=12,
                mec="k",
                clip_on=False,
                zorder=5,
                label=f"max Re = {g['value_per_s']:.3g} 1/s at {g['frequency_hz']:.0f} Hz",
            )
            ax.legend(loc="upper left", fontsize=8, framealpha=0.9)
        ax.set_xlim(X[0], X[-1])
        ax.set_ylim(Y[0], Y[-1])
        ax.set_xlabel(axis_label(xn))
        ax.set_ylabel(axis_label(yn))
        ax.set_title(name, fontsize=10)
    fixed = ", ".join(display(k, v) for k, v in summary["parameters"].items() if v is not None and k in DISPLAY)
    white = "no unstable mode in the band" if band else "stable"
    fig.suptitle(f"{_wrap(title)}\nwhite: {white}; fixed: {fixed}, contact at {res.values['location']}", fontsize=10)
    fig.savefig(folder / "map.png", dpi=110)
    plt.close(fig)
    files = ["map.png"]
    if res.tracked is not None:
        files.append(_plot_surfaces(res, summary, folder / "map_surfaces.png", title))
    return files


def _plot_surfaces(res, summary, path: Path, title: str) -> str:
    xn, yn = res.x_name, res.y_name
    sx, sy = DISPLAY[xn][1], DISPLAY[yn][1]
    Xg, Yg = np.meshgrid(res.x_values * sx, res.y_values * sy)
    f, re = res.tracked.imag / (2 * np.pi), res.tracked.real
    band = res.band_hz
    inb = np.ones(f.shape, bool) if band is None else (f >= band[0]) & (f <= band[1])
    keep = [t for t in range(f.shape[2]) if inb[..., t].mean() > 0.5]
    unst = re > res.growth_rtol * np.abs(res.tracked)
    names = _track_names(res.track_labels, keep)
    col = _colours(keep)
    fig = plt.figure(figsize=(14, 6.2))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    for t in keep:
        ax.plot_surface(Xg, Yg, np.where(inb[..., t], f[..., t], np.nan), color=col[t], alpha=0.75, linewidth=0)
        ax.plot([], [], color=col[t], lw=6, label=names[t])
    ax.view_init(elev=20, azim=-120)
    ax.set_xlabel(axis_label(xn))
    ax.set_ylabel(axis_label(yn))
    ax.set_zlabel("frequency [Hz]")
    ax.set_title(
        "(a) natural frequencies of the tracked modes\n(labelled by their dominant DOF at the first grid point)",
        fontsize=10,
    )
    ax.legend(fontsize=8, loc="upper left")
    ax = fig.add_subplot(1, 2, 2, projection="3d")
    for t in keep:
        Z = np.where(unst[..., t] & inb[..., t], re[..., t], np.nan)
        if np.isfinite(Z).any():
            ax.plot_surface(Xg, Yg, Z, color=col[t], alpha=0.85, linewidth=0)
    ax.set_xlim(Xg[0, 0], Xg[0, -1])
    ax.set_ylim(Yg[0, 0], Yg[-1, 0])
    ax.view_init(elev=25, azim=-125)
    ax.set_xlabel(axis_label(xn))
    ax.set_ylabel(axis_label(yn))
    ax.set_zlabel("Re(lambda) [1/s]")
    ax.set_title("(b) real parts of the eigenvalues (positive values only)", fontsize=10)
    fig.suptitle(_wrap(title), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path.name


def _label_levels(positions, width: float = 0.075) -> list[int]:
    """Row of each event label (positions: ascending axis fractions): the lowest row whose last
    label ends more than ``width`` (of the axis) before it, so that labels never overlap."""
    last: list[float] = []
    out = []
    for p in positions:
        lev = next((i for i, q in enumerate(last) if p - q > width), len(last))
        if lev == len(last):
            last.append(p)
        last[lev] = p
        out.append(lev)
    return out


def _draw_events(a, b, sl: dict, xs: np.ndarray, sc: float, limits: tuple) -> None:
    """The events of the sweep summary ``sl`` on both panels of :func:`plot_sweep`: a line and
    its value in (a), a star at Re = 0 in (b); (a) is raised for the value labels (``limits``:
    its lower and upper frequency and their pad)."""
    lo, hi, pad = limits
    seen = set()
    events = sorted(
        sl["lock_ins"] + sl["lock_outs"] + sl["onsets_without_lock_in"] + sl["restabilisations_without_lock_out"],
        key=lambda e: e["value"],
    )
    levels = _label_levels([(e["value"] * sc - xs[0]) / max(xs[-1] - xs[0], 1e-300) for e in events])
    if events:
        a.set_ylim(lo - pad, hi + pad * (1.0 + 0.9 * max(levels)))
    for e, lev in zip(events, levels):
        colr, ls, lab = _EVENT_STYLE[e["kind"]]
        a.axvline(e["value"] * sc, color=colr, ls=ls, lw=1.3, label=None if lab in seen else lab)
        seen.add(lab)
        a.annotate(
            f"{e['value'] * sc:.4g}",
            (e["value"] * sc, 1.0 - 0.045 * (lev + 0.6)),
            xycoords=a.get_xaxis_transform(),
            color=colr,
            fontsize=8,
            ha="left",
            va="center",
            xytext=(2, 0),
            textcoords="offset points",
            bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.8},
        )
        b.plot([0.0], [e["frequency_hz"]], "*", ms=11, color=colr, mec="k", zorder=5)


def plot_sweep(tracks, res, sl: dict, path: Path, title: str = "") -> str:
    """(a) natural frequencies against the parameter, (b) eigenvalues on the complex plane,
    of the tracked in-band modes of one sweep (``tracks``: ModeTracks, ``sl``: its summary).

    Parameters
    ----------
    tracks : ModeTracks
        The sweep's tracked modes.
    res : StabilityMap
        The one-row map of the sweep.
    sl : dict
        The sweep's summary (events).
    path : Path
        The PNG file.
    title : str
        Title line.

    Returns
    -------
    str
        The file name.
    """
    name = tracks.parameter
    sc = DISPLAY[name][1]
    xs = tracks.values * sc
    fs, rs = tracks.frequencies_hz, tracks.growth_rates
    unst = tracks.unstable
    shown = [t for t in range(fs.shape[1]) if tracks.in_band(t)] or list(range(fs.shape[1]))
    col, names = _sweep_styles(tracks, shown)
    fig, axs = plt.subplots(1, 2, figsize=(13, 5.4), constrained_layout=True)
    a, b = axs
    for t in shown:
        c = col[t]
        a.plot(xs, fs[:, t], color=c, lw=1.2, label=names[t], zorder=2)
        b.plot(rs[:, t], fs[:, t], color=c, lw=1.0, zorder=2)
        b.plot(rs[0, t], fs[0, t], "o", ms=5, color=c, mfc="white", zorder=4)
        b.plot(rs[-1, t], fs[-1, t], "s", ms=5, color=c, zorder=4)
    for t in shown:  # unstable parts on top of every stable line
        a.plot(xs, np.where(unst[:, t], fs[:, t], np.nan), color=col[t], lw=4, alpha=0.85, zorder=3)
        b.plot(np.where(unst[:, t], rs[:, t], np.nan), fs[:, t], color=col[t], lw=3.5, alpha=0.85, zorder=3)
    lo, hi = np.nanmin(fs[:, shown]), np.nanmax(fs[:, shown])
    pad = 0.08 * max(hi - lo, 1.0)
    for ax in axs:
        ax.set_ylim(lo - pad, hi + pad)
        ax.grid(alpha=0.3)
    _draw_events(a, b, sl, xs, sc, (lo, hi, pad))
    a.set_xlim(xs[0], xs[-1])
    a.set_xlabel(axis_label(name))
    a.set_ylabel("natural frequency [Hz]")
    a.set_title("(a) natural frequencies (thick: unstable)", fontsize=10)
    a.legend(
        fontsize=8,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.12),
        ncol=4,
        framealpha=0.9,
        title="tracks, named at the sweep's start",
        title_fontsize=8,
    )
    _complex_plane_labels(b, tracks, rs[:, shown])
    at = ", ".join(display(k, v) for k, v in sl["at"].items())
    fixed = ", ".join(
        display(k, v) for k, v in res.values.items() if v is not None and k in DISPLAY and k not in sl["at"]
    )
    fig.suptitle(
        f"{_wrap(title)}\n{'slice at ' + at + '; ' if at else ''}{fixed}, contact at {sl['location']}", fontsize=10
    )
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path.name


def _sweep_styles(tracks, shown) -> tuple[dict, dict]:
    """(colour, legend name) of each shown track of :func:`plot_sweep`; with more than ten
    (no band) only the unstable ones are coloured and named, the others grey as "stable modes"."""
    names = _track_names(tracks.labels, shown)
    col = _colours(shown)
    if len(shown) > 10:  # many modes (no band): colour the unstable ones only
        hot = [t for t in shown if tracks.unstable[:, t].any()]
        col = {t: "0.6" for t in shown}
        col.update(_colours(hot))
        names = {t: (names[t] if t in hot else None) for t in shown}
        a_grey = next((t for t in shown if t not in hot), None)
        if a_grey is not None:
            names[a_grey] = "stable modes"
    return col, names


def _complex_plane_labels(b, tracks, rs) -> None:
    """Axes of panel (b) of :func:`plot_sweep`: Re = 0, limits symmetric about it from the growth
    rates ``rs`` [1/s] of the shown tracks, labels and title."""
    name = tracks.parameter
    b.axvline(0.0, color="k", lw=0.8)
    rmax = np.nanmax(np.abs(rs))
    if rmax > 0:
        b.set_xlim(-1.1 * rmax, 1.1 * rmax)
    b.set_xlabel("Re(lambda) [1/s]")
    b.set_ylabel("Im(lambda) / 2 pi [Hz]")
    b.set_title(
        f"(b) eigenvalues on the complex plane (thick: unstable)\no: {display(name, tracks.values[0])}, "
        f"square: {display(name, tracks.values[-1])}, *: events",
        fontsize=10,
    )


def plot_locations(results: list, maps: list, path: Path, title: str = "") -> str:
    """Fig. 4.23: squeal frequency and largest positive real part against the swept
    parameter, one series per contact location.

    Parameters
    ----------
    results : list of dict
        The sweep summary of each contact location.
    maps : list of StabilityMap
        The one-row map of each location.
    path : Path
        The PNG file.
    title : str
        Title line.

    Returns
    -------
    str
        The file name.
    """
    fig, axs = plt.subplots(1, 2, figsize=(13, 5.0), constrained_layout=True)
    markers = ("o", "s", "^", "D")
    for k, (sl, res) in enumerate(zip(results, maps)):
        name = res.x_name
        sc = DISPLAY[name][1]
        xs = res.x_values * sc
        f = res.squeal_frequency_hz[0]
        g = np.where(res.n_unstable_in_band[0] > 0, res.max_growth_rate[0], np.nan)
        lab = f"({'i' * (k + 1) if k < 3 else k + 1}) contact at the {sl['location'].replace('_', ' ')}"
        axs[0].plot(xs, f, markers[k % 4], ms=4, label=lab, color=f"C{k}")
        axs[1].plot(xs, g, markers[k % 4] + "-", ms=3, lw=0.8, label=lab, color=f"C{k}")
    for ax in axs:
        ax.axvline(0.0, color="k", lw=0.6)
        ax.set_xlabel(
            axis_label(maps[0].x_name) + "  (> 0 leaning, < 0 digging)"
            if maps[0].x_name == "inclination_deg"
            else axis_label(maps[0].x_name)
        )
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_xlim(maps[0].x_values[0] * DISPLAY[maps[0].x_name][1], maps[0].x_values[-1] * DISPLAY[maps[0].x_name][1])
    axs[0].set_ylabel("squeal frequency [Hz] (most unstable mode)")
    axs[0].set_title("(a) predicted squeal frequency (no marker: stable)", fontsize=10)
    axs[1].set_ylabel("largest Re(lambda) > 0 [1/s]")
    axs[1].set_ylim(bottom=0.0)
    axs[1].set_title("(b) real part of the most unstable eigenvalue", fontsize=10)
    fixed = ", ".join(display(k, v) for k, v in maps[0].values.items() if v is not None and k in DISPLAY)
    fig.suptitle(f"{_wrap(title)}\n{fixed}", fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path.name
