"""Figures of a sweep (:mod:`brakesqueal.studies.sweep.run`): distributions, sensitivity, 1-axis
mode curves and 2-axis maps. Every function takes plain arrays and writes one PNG."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_distributions", "plot_sensitivity", "plot_modes_along", "plot_map"]

_UNITS = {
    "growth_rate_per_s": "growth rate Re(lambda) [1/s]",
    "frequency_hz": "frequency [Hz]",
    "limit_cycle_amplitude": "limit-cycle amplitude [m/s]",
    "squeal_frequency_hz": "squeal frequency [Hz]",
    "vibration_level_db": "vibration level, last 20 % [dB re 1e-9 m/s]",
}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _label(name: str) -> str:
    return _UNITS.get(name, name)


def plot_distributions(
    columns: dict[str, np.ndarray], squeal: np.ndarray, propensity: dict, path: Path, title: str
) -> Path:
    """Histograms of each column (finite values), squealing points stacked in red.

    Parameters
    ----------
    columns : dict of str to ndarray
        Result columns (SI units; NaN ignored).
    squeal : ndarray of bool
        Squeal flag of each point.
    propensity : dict
        :func:`~brakesqueal.studies.sweep.results.propensity` of the points.
    path : Path
        The PNG file.
    title : str
        Title line.

    Returns
    -------
    Path
        ``path``.
    """
    plt = _plt()
    names = [k for k, v in columns.items() if np.isfinite(v).any()]
    fig, axes = plt.subplots(1, max(1, len(names)), figsize=(4.6 * max(1, len(names)), 3.6), squeeze=False)
    for ax, name in zip(axes[0], names):
        v = columns[name]
        fin = np.isfinite(v)
        bins = np.histogram_bin_edges(v[fin], bins=min(40, max(5, int(np.sqrt(fin.sum())))))
        ax.hist(
            [v[fin & ~squeal], v[fin & squeal]],
            bins=bins,
            stacked=True,
            color=["C0", "C3"],
            label=["no squeal", "squeal"],
        )
        if name == "growth_rate_per_s":
            ax.axvline(0.0, color="k", lw=0.8)
        ax.set_xlabel(_label(name))
        ax.set_ylabel("points")
        ax.legend(fontsize=8)
    p = propensity
    if p["propensity"] is not None:
        lo, hi = p["wilson_interval"]
        fig.suptitle(
            f"{title}\nsqueal propensity {p['squealing']}/{p['points']} = {p['propensity']:.3f} "
            f"(95 % Wilson interval {lo:.3f}-{hi:.3f})",
            fontsize=9,
        )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_sensitivity(
    samples: dict[str, np.ndarray], y: np.ndarray, target: str, rho: dict, sobol: dict | None, path: Path, title: str
) -> Path:
    """Scatter of ``target`` against each axis (Spearman rho in the title) and a bar chart of
    |rho| (and Sobol S_i, S_Ti when given).

    Parameters
    ----------
    samples : dict of str to ndarray
        Sampled inputs.
    y : ndarray
        The output ``target``.
    target : str
        The output's column name.
    rho : dict
        Spearman rho per input.
    sobol : dict or None
        Sobol first-order and total indices per input.
    path : Path
        The PNG file.
    title : str
        Title line.

    Returns
    -------
    Path
        ``path``.
    """
    plt = _plt()
    keys = list(samples)
    n = len(keys) + 1
    fig, axes = plt.subplots(1, n, figsize=(3.8 * n, 3.5), squeeze=False)
    for ax, k in zip(axes[0], keys):
        ax.plot(samples[k], y, ".", ms=3, alpha=0.6)
        r = rho.get(k, {}).get("rho")
        ax.set_title(f"rho = {r:+.3f}" if r is not None else "rho: n/a", fontsize=9)
        ax.set_xlabel(k, fontsize=8)
        ax.set_ylabel(_label(target), fontsize=8)
    ax = axes[0, -1]
    x = np.arange(len(keys))
    vals = [abs(rho[k]["rho"]) if rho.get(k, {}).get("rho") is not None else 0.0 for k in keys]
    width = 0.28 if sobol else 0.6
    ax.bar(x - (width if sobol else 0), vals, width, label="|Spearman rho|")
    if sobol:
        ax.bar(x, [sobol[k]["first_order"] for k in keys], width, label="Sobol S_i")
        ax.bar(x + width, [sobol[k]["total"] for k in keys], width, label="Sobol S_Ti")
    ax.set_xticks(x, [k.split(".")[-1] for k in keys], rotation=30, fontsize=7)
    ax.set_title(f"sensitivity of the {target}", fontsize=9)
    ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_modes_along(
    key: str,
    x: np.ndarray,
    freqs: list,
    growth: list,
    labels: list,
    worst_f: np.ndarray,
    worst_g: np.ndarray,
    path: Path,
    title: str,
) -> Path:
    """Frequency and growth rate of every mode in the band against one axis, coloured by the
    mode's largest coordinate; the least stable mode in black.

    Parameters
    ----------
    key : str
        The axis key.
    x : ndarray
        Its values.
    freqs, growth : list of sequence of float
        Frequencies [Hz] and growth rates [1/s] of the band's modes at each x.
    labels : list of sequence of str
        Largest coordinate of each of those modes.
    worst_f, worst_g : ndarray
        Frequency [Hz] and growth rate [1/s] of the least stable mode at each x.
    path : Path
        The PNG file.
    title : str
        Title line.

    Returns
    -------
    Path
        ``path``.
    """
    plt = _plt()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6.4), sharex=True)
    names = sorted({lab for row in labels for lab in row})
    colours = {lab: f"C{i % 10}" for i, lab in enumerate(names)}
    for lab in names:
        xs, fs, gs = [], [], []
        for xi, fr, gr, lb in zip(x, freqs, growth, labels):
            for f, g, lab2 in zip(fr, gr, lb):
                if lab2 == lab:
                    xs.append(xi)
                    fs.append(f)
                    gs.append(g)
        a1.plot(xs, fs, ".", ms=4, color=colours[lab], label=lab)
        a2.plot(xs, gs, ".", ms=4, color=colours[lab])
    a1.plot(x, worst_f, "-", color="k", lw=0.8, label="least stable mode")
    a2.plot(x, worst_g, "-", color="k", lw=0.8)
    a2.axhline(0.0, color="0.5", lw=0.6)
    a1.set_ylabel("frequency [Hz]")
    a2.set_ylabel("growth rate Re(lambda) [1/s]")
    a2.set_xlabel(key)
    a1.legend(fontsize=7, ncol=3, title="largest coordinate", title_fontsize=7)
    a1.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_map(
    xkey: str,
    x: np.ndarray,
    ykey: str,
    y: np.ndarray,
    z: np.ndarray,
    zname: str,
    path: Path,
    title: str,
    marks: np.ndarray | None = None,
    mark_label: str = "",
) -> Path:
    """``z`` (shape (len(x), len(y))) over the two axes; the zero contour for a growth rate;
    ``marks``: boolean grid of points drawn with an x (e.g. contact lost).

    Parameters
    ----------
    xkey, ykey : str
        The axis keys.
    x, y : ndarray
        Their values.
    z : ndarray, shape (len(x), len(y))
        The column on the grid (NaN: missing).
    zname : str
        The column's name.
    path : Path
        The PNG file.
    title : str
        Title line.
    marks : ndarray of bool or None
        Points drawn with an x.
    mark_label : str
        Legend of the marks.

    Returns
    -------
    Path
        ``path``.
    """
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.8, 5.0))
    zz = np.ma.masked_invalid(z.T)
    cmap = "RdBu_r" if zname == "growth_rate_per_s" else "viridis"
    kw = {}
    if zname == "growth_rate_per_s" and np.isfinite(z).any():
        m = float(np.nanmax(np.abs(z))) or 1.0
        kw = {"vmin": -m, "vmax": m}
    mesh = ax.pcolormesh(x, y, zz, shading="nearest", cmap=cmap, **kw)
    fig.colorbar(mesh, ax=ax, label=_label(zname))
    if zname == "growth_rate_per_s" and x.size > 1 and y.size > 1 and np.nanmin(z) < 0 < np.nanmax(z):
        ax.contour(x, y, zz, levels=[0.0], colors="k", linewidths=1.0)
    if marks is not None and marks.any():
        xi, yi = np.nonzero(marks)
        ax.plot(x[xi], y[yi], "x", color="r", ms=8, label=mark_label)
        ax.legend(fontsize=8)
    ax.set_xlabel(xkey)
    ax.set_ylabel(ykey)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
