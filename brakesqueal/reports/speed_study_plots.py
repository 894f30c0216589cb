"""The speed-study figures: thesis Fig. 5.9 (disc out-of-plane velocity and total normal force
at each speed, the limit-cycle amplitude against the speed) and the prediction column of
Fig. 7.20 (the disc's out-of-plane velocity at the contact point, a window of the limit cycle
at each speed on one scale)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_speed_study", "plot_fig7_20"]


def plot_speed_study(series, rows, path: Path, title: str) -> Path:
    """``series``: [(rpm, {"time", "disc_normal_velocity", "normal_force"})]; ``rows``: the table.

    Parameters
    ----------
    series : list of (float, dict)
        Speed [rev/min] and the run's time [s], disc_normal_velocity [m/s] and normal_force [N].
    rows : list of dict
        The speed-study table (limit_cycle_amplitude [m/s], contact_lost, min_normal_force_n [N]).
    path : Path
        The PNG file.
    title : str
        Title prefix.

    Returns
    -------
    Path
        The PNG written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    k = len(series)
    fig, axes = plt.subplots(k + 1, 2, figsize=(11, 2.2 * (k + 1)), squeeze=False)
    for i, (rpm, s) in enumerate(series):
        t = s["time"]
        axes[i, 0].plot(t, s["disc_normal_velocity"], lw=0.4)
        axes[i, 0].set_ylabel("disc velocity [m/s]")
        axes[i, 0].set_title(f"{rpm:g} rev/min: disc out-of-plane velocity at the contact", fontsize=9)
        axes[i, 1].plot(t, s["normal_force"], lw=0.4, color="C1")
        axes[i, 1].axhline(0.0, color="k", lw=0.6)
        axes[i, 1].set_ylabel("normal force [N]")
        axes[i, 1].set_title(f"{rpm:g} rev/min: total normal contact force", fontsize=9)
    for ax in axes[k - 1]:
        ax.set_xlabel("time [s]")
    rpm = np.array([r["speed_rpm"] for r in rows])
    amp = np.array([np.nan if r["limit_cycle_amplitude"] is None else r["limit_cycle_amplitude"] for r in rows])
    ax = axes[k, 0]
    ax.plot(rpm, amp, "o-")
    lost = np.array([bool(r["contact_lost"]) for r in rows])
    if lost.any():
        ax.plot(rpm[lost], np.nan_to_num(amp[lost]), "rx", ms=10, label="contact lost: the pin separates and lands")
        ax.legend(fontsize=8)
    ax.set_xscale("log")
    ax.set_xlabel("disc speed [rev/min]")
    ax.set_ylabel("limit-cycle amplitude [m/s]")
    ax = axes[k, 1]
    ax.plot(rpm, [r["min_normal_force_n"] for r in rows], "s-", color="C1")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xscale("log")
    ax.set_xlabel("disc speed [rev/min]")
    ax.set_ylabel("smallest normal force [N]")
    fig.suptitle(f"{title}: speed study (thesis Fig. 5.9)")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_fig7_20(series, rows, path: Path, title: str, window: float = 0.02) -> Path:
    """Fig. 7.20's prediction column: per speed, the disc's out-of-plane velocity at the contact
    point over the last ``window`` seconds [s] of the run, all rows on one velocity scale.

    The thesis measured on the other face at the same point; the Kirchhoff disc's out-of-plane
    velocity is the same on both faces. The measured column is not in the thesis' text, so it is
    not drawn.

    Parameters
    ----------
    series : list of (float, dict)
        Speed [rev/min] and the run's time [s] and disc_normal_velocity [m/s].
    rows : list of dict
        The speed-study table.
    path : Path
        The PNG file.
    title : str
        Title prefix.
    window : float
        Time shown at the end of each run [s].

    Returns
    -------
    Path
        The PNG written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    k = len(series)
    fig, axes = plt.subplots(k, 1, figsize=(7, 2.0 * k + 0.6), squeeze=False, sharex=True)
    peak = max(float(np.max(np.abs(s["disc_normal_velocity"]))) for _, s in series)
    for i, ((rpm, s), row) in enumerate(zip(series, rows)):
        t, v = s["time"], s["disc_normal_velocity"]
        keep = t >= t[-1] - window
        ax = axes[i, 0]
        ax.plot((t[keep] - t[keep][0]) * 1e3, v[keep], lw=0.6)
        ax.set_ylim(-1.1 * peak, 1.1 * peak)
        ax.set_ylabel("velocity [m/s]")
        amp = row["limit_cycle_amplitude"]
        note = "no squeal" if amp is None else f"amplitude {amp:.3g} m/s"
        if row["contact_lost"]:
            note += ", contact lost"
        ax.set_title(f"\u03a9 = {rpm:g} rev/min: {note}", fontsize=9)
    axes[-1, 0].set_xlabel(f"time in the last {window * 1e3:g} ms of the run [ms]")
    fig.suptitle(
        f"{title}: disc out-of-plane velocity at the contact point\n(prediction column of thesis Fig. 7.20)",
        fontsize=10,
    )
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
