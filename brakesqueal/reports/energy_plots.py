"""Plot of a tracked mode's energy flow, laid out like thesis Fig. 4.20-4.21."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..analysis.energy import FORCES  # noqa: E402
from ..analysis.energy_tracking import ModeTrack  # noqa: E402

__all__ = ["plot_energy_track", "plot_phase_tracks"]

_NAMES = {
    "friction_pin": "friction on the pin",
    "friction_disc": "friction on the disc",
    "normal_damper": "normal contact damper",
    "tangential_damper": "tangential contact damper",
    "structural_damping": "structural damping",
    "structural_circulatory": "structural circulatory",
}


def _finish(fig, path: Path, title: str | None) -> Path:
    """Suptitle, layout, write ``path`` (folders made), close."""
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_energy_track(track: ModeTrack, path, node: int | None = None, crossings=(), title: str = "") -> Path:
    """Three panels over mu: (a) Re(lambda) and frequency of the tracked mode (Fig. 4.21 a),
    (b) relative phase shift of each non-conservative force at contact ``node`` (default:
    the middle one; Fig. 4.20), (c) work per cycle of each force summed over the nodes and
    the net work, per joule of mean modal energy (Fig. 4.21 b). ``crossings``: mu values
    (or :class:`WorkCrossing`) marked as vertical lines.

    Parameters
    ----------
    track : ModeTrack
        The mode followed over mu (:func:`~brakesqueal.analysis.energy_tracking.track_mode`).
    path : str or os.PathLike
        The PNG file.
    node : int or None
        Contact node of panel (b) (None: the middle one).
    crossings : sequence of float or WorkCrossing
        mu values marked as vertical lines.
    title : str
        Figure title.

    Returns
    -------
    Path
        The PNG written.
    """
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
    a.set(
        ylabel="relative phase shift [deg]",
        ylim=(-180, 180),
        yticks=np.arange(-180, 181, 45),
        title=f"(b) force minus displacement phase at contact node {node} (> 0: leading, feeds energy)",
    )
    a.legend(fontsize=8)
    a = ax[2]
    for k, (name, w) in enumerate(track.totals.items()):
        if np.any(w != 0.0):
            a.plot(track.mu, w, f"C{k}-", lw=1.0, label=_NAMES.get(name, name))
    a.plot(track.mu, track.net_work, "k-", lw=2.0, label="net work")
    a.axhline(0.0, color="0.6", lw=0.8)
    a.set(
        xlabel="friction coefficient $\\mu$",
        ylabel="work per cycle [J per J of mean energy]",
        title="(c) work per cycle of the non-conservative forces",
    )
    a.legend(fontsize=8)
    for a in ax:
        for mu in mus:
            a.axvline(mu, color="r", lw=0.8, ls=":")
    return _finish(fig, path, title)


_SNAP_DEG = 1e-3  # [deg]: phases this close to +-180 are drawn at +180
_AMP_REL = 1e-8  # |F x| below this fraction of the track's largest: no phase drawn


def plot_phase_tracks(tracks, path, node: int | None = None, crossings=(), title: str = "") -> Path:
    """Modes followed over k_n (or any swept parameter) laid out like thesis Fig. 4.17-4.18:
    (a) Re(lambda), (b) frequency of each tracked mode, relative phase shift of the friction
    force on (c) the pin and (d) the disc at contact ``node`` (default: the middle one).
    ``crossings``: swept values marked as vertical lines (e.g. lock-in / lock-out).

    Parameters
    ----------
    tracks : sequence of ModeTrack
        Modes followed over the same parameter (k_n [N/m^2] shown in GN/m^2).
    path : str or os.PathLike
        The PNG file.
    node : int or None
        Contact node of the phase panels (None: the middle one).
    crossings : sequence of float or WorkCrossing
        Swept values marked as vertical lines.
    title : str
        Figure title.

    Returns
    -------
    Path
        The PNG written.
    """
    path = Path(path)
    scale, unit = (1e-9, "GN/m$^2$") if tracks[0].parameter == "normal_stiffness_per_length" else (1.0, "")
    xs = [getattr(c, "mu", c) * scale for c in crossings]
    fig, ax = plt.subplots(4, 1, figsize=(8, 12), sharex=True)
    for k, tr in enumerate(tracks):
        nodes = tr.phases["friction_pin"].shape[1]
        h = nodes // 2 if node is None else int(node)
        x = tr.x * scale
        lab = f"mode from {tr.frequency_hz[0]:.1f} Hz"
        ax[0].plot(x, tr.growth_rate, f"C{k}-", label=lab)
        ax[1].plot(x, tr.frequency_hz, f"C{k}-", label=lab)
        for a, name in ((ax[2], "friction_pin"), (ax[3], "friction_disc")):
            ph = tr.phases[name][:, h]
            # no phase where the force or its displacement vanishes (a mode the contact does not move)
            amp = np.array([abs(e.forces[name].force[h] * e.forces[name].displacement[h]) for e in tr.energies])
            ph = np.where(amp > _AMP_REL * max(amp.max(), 1e-300), ph, np.nan)
            # an undamped stable mode's force is in or against phase with its displacement:
            # round-off flips 180 deg to -180 deg; drawn at +180
            a.plot(x, np.where(np.abs(ph) > 180.0 - _SNAP_DEG, 180.0, ph), f"C{k}.-", ms=2, lw=0.8, label=lab)
    ax[0].set(ylabel="Re($\\lambda$) [1/s]", title="(a) real part (after Fig. 4.17)")
    ax[1].set(ylabel="frequency [Hz]", title="(b) frequency (after Fig. 4.17)")
    ax[1].ticklabel_format(axis="y", useOffset=False)
    for a, body in ((ax[2], "pin"), (ax[3], "disc")):
        a.set(
            ylabel="relative phase shift [deg]",
            ylim=(-180, 180),
            yticks=np.arange(-180, 181, 45),
            title=f"({'c' if body == 'pin' else 'd'}) friction force on the {body} (after Fig. 4.18; "
            "> 0: leading, feeds energy)",
        )
    if not any(
        np.any(np.isfinite(tr.phases["friction_disc"])) and np.any(tr.totals["friction_disc"] != 0.0) for tr in tracks
    ):
        ax[3].text(
            0.5,
            0.5,
            "no disc tangential motion at the contact (v_d = 0)",
            transform=ax[3].transAxes,
            ha="center",
            va="center",
        )
    ax[3].set_xlabel(f"normal contact stiffness k_n [{unit}]" if unit else tracks[0].parameter)
    for a in ax:
        if a is not ax[1]:
            a.axhline(0.0, color="0.6", lw=0.8)
        for x in xs:
            a.axvline(x, color="r", lw=0.8, ls=":")
        a.legend(fontsize=8)
    return _finish(fig, path, title)
