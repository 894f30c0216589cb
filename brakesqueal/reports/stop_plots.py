"""Figures of a braking stop (``brakesqueal stop``): speed, torque, squeal level and
frequency against time and against disc speed."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..components.drive import RPM

__all__ = ["plot_stop"]


def plot_stop(cols: dict, out: Path, name: str) -> list[Path]:
    """Write stop_time.png and stop_speed.png into ``out``; returns their paths.

    Parameters
    ----------
    cols : dict of str to ndarray
        The stop's channels (time [s], disc_speed [rad/s], friction_torque [N m], levels [dB],
        squeal_frequency [Hz], flags).
    out : Path
        The results folder.
    name : str
        Title prefix.

    Returns
    -------
    list of Path
        stop_time.png and stop_speed.png.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t, rpm = cols["time"], cols["disc_speed"] / RPM
    squeal, lost = cols["squeal"] > 0.5, cols["contact_loss"] > 0.5
    freq = np.where(squeal & (cols["squeal_frequency"] > 0), cols["squeal_frequency"], np.nan)
    level = np.where((cols["held"] > 0.5) | (cols["vibration_level"] <= 0), np.nan, cols["vibration_level_db"])
    fig, ax = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    ax[0].plot(t, rpm)
    ax[0].set_ylabel("disc speed [rev/min]")
    ax[1].plot(t, cols["friction_torque"], lw=0.6)
    ax[1].set_ylabel("friction torque [N m]")
    ax[2].plot(t, level, lw=0.6, label="vibration level")
    ax[2].set_ylabel("level [dB re 1e-9 m/s]")
    ax2 = ax[2].twinx()
    ax2.plot(t, cols["contact_loss_fraction"], color="tab:red", lw=0.5, alpha=0.6)
    ax2.set_ylabel("contact-loss fraction [-]", color="tab:red")
    ax[3].plot(t, freq, ".", ms=1.5)
    ax[3].set_ylabel("squeal frequency [Hz]")
    ax[3].set_xlabel("time [s]")
    fig.suptitle(f"{name}: braking stop (brake FMU in a quarter-vehicle)")
    fig.tight_layout()
    paths = [out / "stop_time.png"]
    fig.savefig(paths[0], dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for mask, colour, label in ((lost, "tab:red", "contact lost during the step"), (~lost, "tab:blue", "in contact")):
        ax[0].plot(rpm[mask], level[mask], ".", ms=1.5, color=colour, label=label)
        ax[1].plot(rpm[mask], freq[mask], ".", ms=1.5, color=colour)
    ax[0].set_ylabel("level [dB re 1e-9 m/s]")
    ax[0].set_title("held (disc stuck near rest) and zero levels not drawn", fontsize=8)
    ax[0].legend(markerscale=6, fontsize=8)
    ax[1].set_ylabel("squeal frequency [Hz]")
    ax[1].set_xlabel("disc speed [rev/min]")
    ax[1].invert_xaxis()
    fig.suptitle(f"{name}: squeal level and frequency against speed (stop runs right to left)")
    fig.tight_layout()
    paths.append(out / "stop_speed.png")
    fig.savefig(paths[1], dpi=110)
    plt.close(fig)
    return paths
