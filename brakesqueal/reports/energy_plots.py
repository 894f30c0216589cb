"""Plot of a tracked mode's energy flow, laid out like thesis Fig. 4.20-4.21."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..analysis.energy import FORCES  # noqa: E402
from ..analysis.energy_tracking import ModeTrack  # noqa: E402

__all__ = ["plot_energy_track"]

_NAMES = {"friction_pin": "friction on the pin", "friction_disc": "friction on the disc",
          "normal_damper": "normal contact damper", "tangential_damper": "tangential contact damper",
          "structural_damping": "structural damping", "structural_circulatory": "structural circulatory"}


def plot_energy_track(track: ModeTrack, path, node: int | None = None, crossings=(), title: str = "") -> Path:
    """Three panels over mu: (a) Re(lambda) and frequency of the tracked mode (Fig. 4.21 a),
    (b) relative phase shift of each non-conservative force at contact ``node`` (default:
    the middle one; Fig. 4.20), (c) work per cycle of each force summed over the nodes and
    the net work, per joule of mean modal energy (Fig. 4.21 b). ``crossings``: mu values
    (or :class:`WorkCrossing`) marked as vertical lines."""
    path = Path(path)
    nodes = next(iter(track.phases.values())).shape[1]
    node = nodes // 2 if node is None else int(node)
    mus = [getattr(c, "mu", c) for c in crossings]
    fig, ax = plt.subplots(3, 1, figsize=(8, 11), sharex=True)
    a = ax[0]
    a.plot(track.mu, track.growth_rate, "k-")
    a.axhline(0.0, color="0.6", lw=0.8)
    a.set(ylabel="Re($\\lambda$) [1/s]", title="(a) tracked mode")
    b = a.twinx()
    b.plot(track.mu, track.frequency_hz, "C0--", lw=1.0)
    b.set_ylabel("frequency [Hz]", color="C0")
    a = ax[1]
    for k, name in enumerate(FORCES):
        ph = track.phases[name][:, node]
        if np.any(np.isfinite(ph)) and np.any(track.totals[name] != 0.0):
            a.plot(track.mu, ph, f"C{k}.-", ms=3, label=_NAMES[name])
    a.axhline(0.0, color="0.6", lw=0.8)
    a.set(ylabel="relative phase shift [deg]", ylim=(-180, 180), yticks=np.arange(-180, 181, 45),
          title=f"(b) force minus displacement phase at contact node {node} (> 0: leading, feeds energy)")
    a.legend(fontsize=8)
    a = ax[2]
    for k, (name, w) in enumerate(track.totals.items()):
        if np.any(w != 0.0):
            a.plot(track.mu, w, f"C{k}-", lw=1.0, label=_NAMES.get(name, name))
    a.plot(track.mu, track.net_work, "k-", lw=2.0, label="net work")
    a.axhline(0.0, color="0.6", lw=0.8)
    a.set(xlabel="friction coefficient $\\mu$", ylabel="work per cycle [J per J of mean energy]",
          title="(c) work per cycle of the non-conservative forces")
    a.legend(fontsize=8)
    for a in ax:
        for mu in mus:
            a.axvline(mu, color="r", lw=0.8, ls=":")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
