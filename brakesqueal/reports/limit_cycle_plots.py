"""Figures of ``brakesqueal limit-cycle``: one period of the orbit against the time integration,
and the bifurcation diagram of a continuation (stable solid, unstable dashed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_orbit", "plot_bifurcation", "CREDIBLE_FLOQUET_HARMONICS"]

#: harmonics from which the Floquet multipliers of the default scenario's cycle agree with the
#: converged ones (docs/limit_cycle.md, section Stability)
CREDIBLE_FLOQUET_HARMONICS = 32


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_orbit(path: Path, t: np.ndarray, v: np.ndarray, ti, summary: dict, title: str) -> Path:
    """Disc out-of-plane velocity at the contact over one period (HB) and, with ``ti`` =
    (t, v, hb_at_t), the time integration's last period with the HB curve phase-aligned to it.

    Parameters
    ----------
    path : Path
        The PNG file.
    t : ndarray
        Time in the period [s].
    v : ndarray
        HB disc velocity [m/s].
    ti : (ndarray, ndarray, ndarray) or None
        Time integration's last period: t [s], v [m/s] and the HB curve at t [m/s].
    summary : dict
        harmonics_used, squeal_frequency_hz [Hz] and, with ``ti``, time_integration errors [%].
    title : str
        Title prefix.

    Returns
    -------
    Path
        ``path``.
    """
    plt = _plt()
    fig, axes = plt.subplots(1, 2 if ti is not None else 1, figsize=(11 if ti is not None else 6, 3.8), squeeze=False)
    ax = axes[0, 0]
    ax.plot(1e3 * t, v, "C0-", lw=1.4, label=f"harmonic balance, H = {summary['harmonics_used']}")
    if ti is not None:
        tt, vt, hb = ti
        ax.cla()
        ax.plot(1e3 * tt, vt, "k.", ms=3, label="time integration (exponential solver), last period")
        ax.plot(1e3 * tt, hb, "C0-", lw=1.4, label=f"harmonic balance, H = {summary['harmonics_used']}")
        err = axes[0, 1]
        err.plot(1e3 * tt, 1e3 * (hb - vt), "C3-", lw=1.0)
        err.set_xlabel("time in the period [ms]")
        err.set_ylabel("HB - time integration [mm/s]")
        ti_sum = summary["time_integration"]
        err.set_title(
            f"difference: frequency {ti_sum['frequency_error_pct']:+.4f} %, amplitude "
            f"{ti_sum['amplitude_error_pct']:+.3f} %",
            fontsize=9,
        )
        err.grid(alpha=0.3)
    ax.set_xlabel("time in the period [ms]")
    ax.set_ylabel("disc out-of-plane velocity [m/s]")
    ax.set_title(f"{title}: limit cycle at {summary['squeal_frequency_hz']:.2f} Hz", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _segments(p, y, stable):
    """Runs of equal stability as (p, y, stable) pieces that share their end points."""
    out, i = [], 0
    for j in range(1, len(p) + 1):
        if j == len(p) or stable[j] != stable[i]:
            k = min(j + 1, len(p))
            out.append((p[i:k], y[i:k], stable[i]))
            i = j
    return out


def plot_bifurcation(path: Path, branches, unit: str, title: str) -> Path:
    """Amplitude and frequency against the parameter for each branch; stable solid, unstable
    dashed; the Hopf point marked.

    Parameters
    ----------
    path : Path
        The PNG file.
    branches : sequence of Branch
        Limit-cycle branches (points with parameter, amplitude [m/s], frequency [Hz], stability;
        Hopf point).
    unit : str
        Unit of the parameter.
    title : str
        Title prefix.

    Returns
    -------
    Path
        ``path``.
    """
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for i, br in enumerate(branches):
        pts = br.points  # in branch order (folds turn back)
        p = np.array([q.parameter for q in pts])
        st = np.array([q.stable for q in pts])
        for ax, y in (
            (axes[0], np.array([q.amplitude for q in pts])),
            (axes[1], np.array([q.frequency_hz for q in pts])),
        ):
            for pp, yy, s in _segments(p, y, st):
                ax.plot(pp, yy, f"C{i}-" if s else f"C{i}--", lw=1.4)
            ax.plot([], [], f"C{i}-", label=f"H = {br.harmonics}: stable (solid) / unstable (dashed)")
        if br.hopf is not None:
            axes[0].plot([br.hopf], [0.0], "ko", label=f"Hopf point {br.hopf:.5g}")
            axes[1].plot([br.hopf], [br.hopf_frequency_hz], "ko")
    for ax, lab in ((axes[0], "amplitude of the disc velocity [m/s]"), (axes[1], "frequency [Hz]")):
        ax.set_xlabel(f"{branches[0].parameter} [{unit}]")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    coarse = min(br.harmonics for br in branches) < CREDIBLE_FLOQUET_HARMONICS
    fig.suptitle(
        f"{title}: limit-cycle branches in {branches[0].parameter} (harmonic balance)"
        + (
            "\nstability from coarse orbits: indicative only in the sticking phase (docs/limit_cycle.md)"
            if coarse
            else ""
        ),
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
