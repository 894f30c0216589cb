"""Plots of the contact identification after thesis Figs. 7.10-7.12."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..analysis.identify_model import THESIS_RANGES

if TYPE_CHECKING:  # pragma: no cover
    from ..analysis.identify import IdentificationRow, StiffnessIdentification

__all__ = ["plot_iso_frequency", "plot_identified"]


# --------------------------------------------------------------------------------------
# plots
# --------------------------------------------------------------------------------------
def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _next_to_switch(idx: np.ndarray) -> np.ndarray:
    """Nodes of the grid next to a change of the mode index ``idx`` (a mode-identity switch)."""
    jump = np.zeros(idx.shape, dtype=bool)
    dk, dt = idx[1:, :] != idx[:-1, :], idx[:, 1:] != idx[:, :-1]
    jump[1:, :] |= dk
    jump[:-1, :] |= dk
    jump[:, 1:] |= dt
    jump[:, :-1] |= dt
    return jump


def plot_iso_frequency(result: StiffnessIdentification, path, *, title: str = "", thesis_box: bool = True) -> Path:
    """Fig. 7.10: the (k_n, k_t) combinations giving the measured frequency of each mode
    (red: first mode, blue: second) from the result's grid, their intersection (or the
    closest point, marked as such), the mode-identity switch lines (dotted: the selected
    frequency jumps there; the iso-frequency contours are not drawn in the grid cells
    next to them, so a level inside a jump draws no false curve along it), the region
    where a named coordinate has less than half of its mode (grey) and the thesis'
    ranges (green box). Log axes over the grid. PNG.

    Parameters
    ----------
    result : StiffnessIdentification
        The identification with its grid.
    path : str or os.PathLike
        The PNG file.
    title : str
        Figure title.
    thesis_box : bool
        Draw the thesis' ranges.

    Returns
    -------
    Path
        The PNG written.
    """
    from matplotlib.patches import Patch

    plt = _plt()
    g = result.grid
    X, Y = np.meshgrid(g.kn / 1e9, g.kt / 1e9, indexing="ij")
    fig, ax = plt.subplots(figsize=(8, 6.5))
    amb = (np.min(g.share, axis=0) < 0.5).astype(float)
    if amb.any():
        ax.contourf(X, Y, amb, levels=[0.5, 1.5], colors=["0.85"])
    handles = _draw_iso_curves(ax, result, X, Y)
    if thesis_box:
        handles.append(_draw_thesis_box(ax))
    if amb.any():
        handles.append(Patch(color="0.85", label="a named coordinate has < 50 % of its mode"))
    handles.append(_draw_point(ax, result))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set(
        xlabel="normal contact stiffness $k_n$ [GN/m$^2$]",
        ylabel="tangential contact stiffness $k_t$ [GN/m$^2$]",
        title=title or "Iso-frequency curves (thesis Fig. 7.10)",
    )
    ax.legend(handles=handles, fontsize=8, loc="best", framealpha=0.9)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _draw_iso_curves(ax, result: StiffnessIdentification, X, Y) -> list:
    """Draw each mode's iso-frequency contour at its target (not through the grid cells next to a
    mode-identity switch) and its switch lines (dotted) on the grid (X, Y) [GN/m^2] of
    :func:`plot_iso_frequency`; returns their legend handles."""
    from matplotlib.lines import Line2D

    g = result.grid
    handles = []
    for m, (name, ft, col) in enumerate(zip(result.modes, result.targets_hz, ("tab:red", "tab:blue"))):
        idx = g.mode_index[m]
        lev = np.unique(idx)
        if lev.size > 1:
            ax.contour(X, Y, idx, levels=lev[:-1] + 0.5, colors=[col], linestyles=":", linewidths=0.8, alpha=0.6)
        # no contour through a jump: mask the nodes next to a mode-identity switch
        F = np.ma.masked_array(g.frequency_hz[m], mask=_next_to_switch(idx))
        if F.count() and F.min() <= ft <= F.max():
            ax.contour(X, Y, F, levels=[ft], colors=[col], linewidths=1.8)
        handles.append(Line2D([], [], color=col, lw=1.8, label=f"{name} mode at {ft:.1f} Hz"))
        handles.append(Line2D([], [], color=col, lw=0.8, ls=":", label=f"{name}: mode-identity switch"))
    return handles


def _draw_thesis_box(ax):
    """Draw the thesis' ranges of k_n, k_t (Sec. 7.3, all loads) as a green box [GN/m^2];
    returns its legend handle."""
    from matplotlib.patches import Patch, Rectangle

    kn_lo, kn_hi = THESIS_RANGES["normal_stiffness_per_length"]
    kt_lo, kt_hi = THESIS_RANGES["tangential_stiffness_per_length"]
    ax.add_patch(
        Rectangle(
            (kn_lo / 1e9, kt_lo / 1e9), (kn_hi - kn_lo) / 1e9, (kt_hi - kt_lo) / 1e9, fill=False, ec="green", lw=1.5
        )
    )
    return Patch(fill=False, ec="green", label="thesis ranges (Sec. 7.3, all loads)")


def _draw_point(ax, result: StiffnessIdentification):
    """Mark the identified point (o: intersection, x: closest point, with its residuals);
    returns its legend handle."""
    from matplotlib.lines import Line2D

    if result.intersects:
        ax.plot(result.kn / 1e9, result.kt / 1e9, "ko", ms=8)
        return Line2D(
            [],
            [],
            color="k",
            marker="o",
            ls="",
            label=f"intersection ({result.kn / 1e9:.3f}, {result.kt / 1e9:.3f}) GN/m$^2$",
        )
    ax.plot(result.kn / 1e9, result.kt / 1e9, "kx", ms=10, mew=2)
    res = ", ".join(f"{r:+.1f}" for r in result.residuals_hz)
    return Line2D(
        [], [], color="k", marker="x", mew=2, ls="", label=f"NO intersection: closest point, residuals {res} Hz"
    )


def plot_identified(rows: list[IdentificationRow], path, *, title: str = "") -> Path:
    """Figs. 7.11-7.12: identified k_n, k_t, c_n, c_t against the static load. Filled
    markers: identified (curves intersect, damping matched); open red markers: flagged
    rows (closest point of a failed stiffness identification, or damping not matched);
    green band: the thesis' range over all loads (Sec. 7.3 text). PNG.

    Parameters
    ----------
    rows : list of IdentificationRow
        Results of :func:`~brakesqueal.analysis.identify.identify_table`.
    path : str or os.PathLike
        The PNG file.
    title : str
        Figure title.

    Returns
    -------
    Path
        The PNG written.
    """
    plt = _plt()
    loads = np.array([r.static_load for r in rows])
    vals = {
        "normal_stiffness_per_length": (
            np.array([r.stiffness.kn for r in rows]),
            1e9,
            "$k_n$ [GN/m$^2$]",
            np.array([r.stiffness.intersects for r in rows]),
        ),
        "tangential_stiffness_per_length": (
            np.array([r.stiffness.kt for r in rows]),
            1e9,
            "$k_t$ [GN/m$^2$]",
            np.array([r.stiffness.intersects for r in rows]),
        ),
        "normal_damping_per_length": (
            np.array([r.damping.cn for r in rows]),
            1e3,
            "$c_n$ [kNs/m$^2$]",
            np.array([r.ok for r in rows]),
        ),
        "tangential_damping_per_length": (
            np.array([r.damping.ct for r in rows]),
            1e3,
            "$c_t$ [kNs/m$^2$]",
            np.array([r.ok for r in rows]),
        ),
    }
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    tags = ("(a) Fig. 7.11a", "(b) Fig. 7.11b", "(c) Fig. 7.12a", "(d) Fig. 7.12b")
    for ax, tag, (key, (v, unit, label, good)) in zip(axes.ravel(), tags, vals.items()):
        lo, hi = THESIS_RANGES[key]
        ax.axhspan(lo / unit, hi / unit, color="green", alpha=0.15, label="thesis range (Sec. 7.3)")
        if good.any():
            ax.plot(loads[good], v[good] / unit, "ko", ms=6, label="identified")
        if (~good).any():
            ax.plot(
                loads[~good],
                v[~good] / unit,
                "o",
                mfc="none",
                mec="tab:red",
                ms=7,
                label="flagged: closest point / no match",
            )
        ax.set(xlabel="static load [N]", ylabel=label, title=tag)
        ax.legend(fontsize=8)
    fig.suptitle(title or "Identified contact parameters against static load (thesis Figs. 7.11-7.12)")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
