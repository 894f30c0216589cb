"""The stability map of a QEP speed sweep: real part and frequency of every tracked mode
against the disc speed (the CEA stability diagram of brake-squeal practice), unstable points
marked."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_stability_map"]


def plot_stability_map(rows: list[dict], path: Path, title: str) -> Path:
    """``rows``: one dict per mode and speed (speed_rad_per_s, track, frequency_hz,
    real_part_per_s, unstable), as modes.csv holds them.

    Parameters
    ----------
    rows : list of dict
        speed_rad_per_s [rad/s], track, frequency_hz [Hz], real_part_per_s [1/s] and unstable of
        each mode and speed.
    path : Path
        The PNG file.
    title : str
        Axes title.

    Returns
    -------
    Path
        The PNG written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_re, ax_f) = plt.subplots(2, 1, figsize=(8, 7.5), sharex=True)
    tracks = sorted({r["track"] for r in rows})
    for t in tracks:
        pts = [r for r in rows if r["track"] == t]
        w = np.array([r["speed_rad_per_s"] for r in pts])
        re = np.array([r["real_part_per_s"] for r in pts])
        f = np.array([r["frequency_hz"] for r in pts])
        line = "-" if len(pts) > 1 else "none"
        ax_re.plot(w, re, marker=".", linestyle=line, color="0.55", lw=0.8, ms=3)
        ax_f.plot(w, f, marker=".", linestyle=line, color="0.55", lw=0.8, ms=3)
    bad = [r for r in rows if r["unstable"]]
    if bad:
        w = [r["speed_rad_per_s"] for r in bad]
        ax_re.plot(w, [r["real_part_per_s"] for r in bad], "o", color="C3", ms=4, label="unstable")
        ax_f.plot(w, [r["frequency_hz"] for r in bad], "o", color="C3", ms=4, label="unstable")
        ax_re.legend(fontsize=8)
    ax_re.axhline(0.0, color="k", lw=0.7)
    ax_re.set_ylabel("real part of the eigenvalue [1/s]")
    ax_f.set_ylabel("frequency [Hz]")
    ax_f.set_xlabel("disc speed W [rad/s]")
    ax_re.set_title(title, fontsize=10)
    for ax in (ax_re, ax_f):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
