"""Figures like the thesis: frequency vs Fourier order with family lines (Fig. 3.7, 3.15-3.17 a),
AutoMAC of the cross-section (Fig. 3.15-3.17 b, eq. 3.5), cross-section mode shapes (App. B).
All PNGs are written atomically."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .._io import atomic_path  # noqa: E402
from ..fe.families import antinode_vectors, automac  # noqa: E402
from ..fe.fourier import SectionModes  # noqa: E402

__all__ = ["plot_families", "plot_automac", "plot_sections"]


def _save(fig, path):
    with atomic_path(path, "fe.figure_path") as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)


def plot_families(modes: SectionModes, fams: list[list[int]], path: str | os.PathLike, title: str = "") -> None:
    """Natural frequency against Fourier order, one line per family.

    Parameters
    ----------
    modes : SectionModes
        Fourier-path modes.
    fams : list of list of int
        Mode indices of each family (:func:`~brakesqueal.fe.families.families`).
    path : str or os.PathLike
        The PNG file.
    title : str
        Axes title ('' for the default).
    """
    fig, ax = plt.subplots(figsize=(7, 5))
    for f in fams:
        ax.plot(modes.order[f], modes.frequencies_hz[f] / 1e3, "-o" if len(f) > 1 else "o", ms=4)
    for k in range(modes.n_modes):
        ax.annotate(
            str(k + 1),
            (modes.order[k], modes.frequencies_hz[k] / 1e3),
            fontsize=6,
            xytext=(3, 2),
            textcoords="offset points",
        )
    ax.set_xlabel("Fourier order")
    ax.set_ylabel("natural frequency [kHz]")
    ax.set_title(title or "frequency vs Fourier order (families by AutoMAC)")
    ax.grid(alpha=0.3)
    _save(fig, path)


def plot_automac(modes: SectionModes, path: str | os.PathLike, title: str = "") -> None:
    """AutoMAC (eq. 3.5) of the antinode cross-section DOFs, modes in frequency order.

    Parameters
    ----------
    modes : SectionModes
        Fourier-path modes.
    path : str or os.PathLike
        The PNG file.
    title : str
        Axes title ('' for the default).
    """
    mac = automac(antinode_vectors(modes))
    fig, ax = plt.subplots(figsize=(6.5, 5.5))
    im = ax.imshow(
        100 * mac,
        origin="lower",
        cmap="viridis",
        vmin=0,
        vmax=100,
        extent=(0.5, modes.n_modes + 0.5, 0.5, modes.n_modes + 0.5),
    )
    fig.colorbar(im, ax=ax, label="AutoMAC [%]")
    ax.set_xlabel("mode number")
    ax.set_ylabel("mode number")
    ax.set_title(title or "AutoMAC of the cross-section")
    _save(fig, path)


def plot_sections(modes: SectionModes, path: str | os.PathLike, count: int = 20, title: str = "") -> None:
    """Deformed cross-sections (u_r, u_z at the antinode) of the first ``count`` modes.

    Parameters
    ----------
    modes : SectionModes
        Fourier-path modes.
    path : str or os.PathLike
        The PNG file.
    count : int
        Number of modes drawn.
    title : str
        Figure title ('' for the default).
    """
    sec = modes.section
    k = min(count, modes.n_modes)
    cols = 5
    rows = int(np.ceil(k / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(2.4 * cols, 2.2 * rows), squeeze=False)
    span = float(np.max(np.ptp(sec.nodes, axis=0)))
    edges = [(0, 4), (4, 1), (1, 5), (5, 2), (2, 6), (6, 3), (3, 7), (7, 0)]
    for i, ax in enumerate(axes.ravel()):
        ax.set_axis_off()
        if i >= k:
            continue
        U = modes.shapes[i]
        s = 0.08 * span / max(np.max(np.abs(U[:, [0, 2]])), 1e-300)
        if np.max(np.abs(U[:, [0, 2]])) < 1e-6 * np.max(np.abs(U)):
            s = 0.0  # torsion: no r-z motion
        X = sec.nodes + s * U[:, [0, 2]]
        for el in sec.elements:
            for a, b in edges:
                ax.plot(sec.nodes[[el[a], el[b]], 0], sec.nodes[[el[a], el[b]], 1], color="0.8", lw=0.4)
                ax.plot(X[[el[a], el[b]], 0], X[[el[a], el[b]], 1], color="C0", lw=0.6)
        ax.set_aspect("equal")
        ax.set_title(f"{i + 1}: {modes.frequencies_hz[i]:.0f} Hz, n={modes.order[i]}", fontsize=7)
    fig.suptitle(title or "cross-section mode shapes")
    _save(fig, path)
