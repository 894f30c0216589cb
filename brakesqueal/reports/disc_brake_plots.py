"""Figures of the disc-brake CEA: unstable mode shapes on the disc and both pads, the static
pressure on the pads, the growth-rate maps (pressure x mu, contact stiffness x mu) and the
lock-in diagram (frequencies and real parts over mu)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["plot_mode_shapes", "plot_pressure", "plot_growth_map", "plot_lock_in"]


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _xy(r, th):
    return r * np.cos(th), r * np.sin(th)


def _pad_outline(ax, r, th, **kw):
    """Outline of a pad's node grid (its outer rows and columns) in the disc plane."""
    if r.ndim != 2 or min(r.shape) < 2:
        ax.plot(*_xy(r.ravel(), th.ravel()), "k.", ms=2)
        return
    edge_r = np.concatenate([r[0, :], r[:, -1], r[-1, ::-1], r[::-1, 0]])
    edge_t = np.concatenate([th[0, :], th[:, -1], th[-1, ::-1], th[::-1, 0]])
    ax.plot(*_xy(edge_r, edge_t), **kw)


def _field(ax, r, th, v, title, cmap="RdBu_r"):
    x, y = _xy(r, th)
    if r.ndim == 2 and min(r.shape) >= 2:
        m = ax.pcolormesh(
            x,
            y,
            v,
            shading="gouraud",
            cmap=cmap,
            vmin=-1 if cmap == "RdBu_r" else None,
            vmax=1 if cmap == "RdBu_r" else None,
        )
    else:
        m = ax.scatter(x.ravel(), y.ravel(), c=v.ravel(), cmap=cmap, s=12)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    return m


def plot_mode_shapes(shapes: list[dict], titles: list[str], path: Path, title: str = "") -> Path:
    """One row per mode: the disc's out-of-plane displacement (pads outlined: outboard solid,
    inboard dashed) and each pad's friction-face normal displacement (toward +z, common scale).

    Parameters
    ----------
    shapes : list of dict
        :func:`~brakesqueal.analysis.disc_brake.mode_shapes` of each mode.
    titles : list of str
        One per mode.
    path : Path
        The PNG.
    title : str
        Figure title.

    Returns
    -------
    Path
    """
    rows = max(1, len(shapes))
    names = [k for k in shapes[0] if k != "disc"] if shapes else []
    fig, axes = plt.subplots(
        rows, 1 + len(names), figsize=(4.2 * (1 + len(names)), 3.8 * rows), squeeze=False, layout="constrained"
    )
    for i, (sh, ttl) in enumerate(zip(shapes, titles)):
        R, TH, W = sh["disc"]
        m = _field(axes[i, 0], R, TH, W, f"disc w: {ttl}")
        for k, nm in enumerate(names):
            r, th, v = sh[nm]
            _pad_outline(axes[i, 0], r, th, color="k", lw=0.8, ls="-" if k == 0 else "--")
            _field(axes[i, 1 + k], r, th, v, f"{nm} pad u_z (friction face)")
        fig.colorbar(m, ax=axes[i, :].tolist(), shrink=0.8, label="normalised displacement")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_pressure(brake, path: Path, title: str = "") -> Path:
    """Static contact pressure [MPa] on each pad's friction face (nodes out of contact: 0, marked).

    Parameters
    ----------
    brake : DiscBrake
    path : Path
        The PNG.
    title : str
        Figure title.

    Returns
    -------
    Path
    """
    fig, axes = plt.subplots(1, len(brake.pads), figsize=(4.6 * len(brake.pads), 3.8), squeeze=False)
    for k, p in enumerate(brake.pads):
        rows = brake.node_pad == k
        pr = brake.pressure0[rows] / 1e6
        shape = p.grid if p.grid is not None and int(np.prod(p.grid)) == p.n_nodes else (p.n_nodes, 1)
        r, th, v = (a.reshape(shape) for a in (p.node_radius, p.node_angle, pr))
        m = _field(axes[0, k], r, th, v, f"{p.name} pad: static pressure", cmap="viridis")
        off = ~brake.active[rows]
        if off.any():
            axes[0, k].plot(*_xy(p.node_radius[off], p.node_angle[off]), "rx", ms=4, label="out of contact")
            axes[0, k].legend(fontsize=7, loc="lower left")
        fig.colorbar(m, ax=axes[0, k], label="p [MPa]")
    if title:
        fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def plot_growth_map(
    gmap: dict, path: Path, xlabel: str, scale: float = 1.0, title: str = "", log: bool = False
) -> Path:
    """Largest real part [1/s] of the eigenvalues over mu (horizontal) and the map's parameter
    (vertical, times ``scale``) with the stability boundary Re = 0, and beside it the least stable
    mode's frequency where it is unstable.

    Parameters
    ----------
    gmap : dict
        :func:`~brakesqueal.analysis.disc_brake.growth_map` (or the same layout).
    path : Path
        The PNG.
    xlabel : str
        Label of the parameter axis (vertical).
    scale : float
        Factor on the parameter values (units of the axis).
    title : str
        Figure title.
    log : bool
        Logarithmic parameter axis.

    Returns
    -------
    Path
    """
    mu, vals = gmap["mu"], gmap[gmap["parameter"]] * scale
    re = gmap["max_real_part_per_s"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    lim = max(float(np.max(np.abs(re))), 1e-9)
    m = axes[0].pcolormesh(mu, vals, re, shading="nearest", cmap="RdBu_r", vmin=-lim, vmax=lim)
    if re.min() < 0 < re.max() and min(re.shape) > 1:
        axes[0].contour(mu, vals, re, levels=[0.0], colors="k", linewidths=1.0)
    fig.colorbar(m, ax=axes[0], label="max Re(lambda) [1/s]")
    axes[0].set_title("growth rate of the least stable mode", fontsize=9)
    fq = np.where(re > 0, gmap["frequency_hz"], np.nan)
    m2 = axes[1].pcolormesh(mu, vals, fq / 1e3, shading="nearest", cmap="viridis")
    fig.colorbar(m2, ax=axes[1], label="frequency [kHz] (unstable points)")
    axes[1].set_title("frequency of the least stable mode where unstable", fontsize=9)
    for ax in axes:
        ax.set_xlabel("friction coefficient mu")
        ax.set_ylabel(xlabel)
        if log:
            ax.set_yscale("log")
    if title:
        fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def plot_lock_in(sweep: dict, path: Path, title: str = "") -> Path:
    """Frequencies (top) and real parts (bottom) of all eigenvalues over mu; unstable ones
    (Re lambda > 1e-9 |lambda|) red.

    Parameters
    ----------
    sweep : dict
        :func:`~brakesqueal.analysis.disc_brake.mu_sweep`.
    path : Path
        The PNG.
    title : str
        Figure title.

    Returns
    -------
    Path
    """
    mu, f, r = sweep["mu"], sweep["frequency_hz"], sweep["real_part_per_s"]
    M = np.broadcast_to(mu[:, None], f.shape)
    un = r > 1e-9 * 2 * np.pi * np.nan_to_num(f)  # the CEA's neutral tolerance
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 7), sharex=True)
    axes[0].scatter(M[~un], f[~un] / 1e3, s=3, c="0.4")
    axes[0].scatter(M[un], f[un] / 1e3, s=6, c="r", label="unstable")
    axes[0].set_ylabel("frequency [kHz]")
    axes[1].scatter(M[~un], r[~un], s=3, c="0.4")
    axes[1].scatter(M[un], r[un], s=6, c="r")
    axes[1].axhline(0.0, color="k", lw=0.6)
    axes[1].set_ylabel("Re(lambda) [1/s]")
    axes[1].set_xlabel("friction coefficient mu")
    if un.any():
        axes[0].legend(fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    return _save(fig, path)
