"""Figures of a run over whole disc revolutions, read back from its output folder
(``timeseries.csv``, ``summary.json``, ``scenario.json`` of ``brakesqueal run``).

* ``fig5_11_frequency_vs_angle.png``: squeal frequency and amplitude envelope of the disc
  out-of-plane velocity against the disc rotation angle theta = Omega t, with the positions
  of the mistuning masses relative to the pin (thesis Fig. 5.10, 5.11, 5.13). A point mass
  splits the 3ND pair into a "cosine" mode (antinode at the mass, frequency lowered) and a
  "sine" mode (node at the mass, tuned frequency); the pin excites the cosine mode when the
  mass is 60 k deg from it (frequency minimum) and the sine mode at 30 + 60 k deg (maximum):
  six cycles per revolution (Sec. 5.4.2).
* ``fig5_7_harmonics.png``: spectrogram of the whole band over the run (Fig. 5.6) and a
  slice at t = 14 s (Fig. 5.7) with the harmonics k f0 labelled; harmonics above the
  Nyquist frequency of the output sampling are marked where they fold to.
* ``fig5_16_suppressed.png`` (a run without squeal, instead of the two above): the disc
  velocity against time, its level and peak frequency against the rotation angle, and the
  mass layout on the disc (thesis Fig. 5.16).
* ``revolution_summary.json``: the frequency range, cycles per revolution and envelope range
  over the whole settled part of the run (the run summary tracks only its second half), computed
  by :mod:`brakesqueal.reports.revolution_stats` (whose functions are re-exported here).

Usage: ``python -m brakesqueal.reports.revolution_plots OUT_DIR [OUT_DIR ...]`` or
:func:`write_revolution_plots`.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from ..analysis.signals import envelope
from .revolution_stats import (
    _SMOOTH_S,
    _centre_frequency,
    _edge,
    _settled,
    _speed_rad_s,
    frequency_extrema,
    load_run,
    mass_angles_deg,
    revolution_statistics,
)

__all__ = [
    "load_run",
    "mass_angles_deg",
    "frequency_extrema",
    "revolution_statistics",
    "plot_frequency_vs_angle",
    "plot_harmonics",
    "plot_suppressed",
    "write_revolution_plots",
    "main",
]

_SLICE_TIME_S = 14.0  # thesis Fig. 5.7: slice through Fig. 5.6 at t = 14 s


def _mark_mass_positions(ax, scenario: dict, theta_max: float) -> None:
    """Vertical lines at the rotation angles where a mass is at the pin (solid) and at the
    expected frequency minima (60 k deg, dotted blue) and maxima (30 + 60 k deg, dotted red)."""
    for a0 in (float(m["angle_deg"]) for m in scenario["disc"].get("mistuning", [])):
        for rel in np.arange(0.0, 360.0, 30.0):
            th = np.mod(rel - a0, 360.0) + 360.0 * np.arange(0, int(theta_max // 360) + 1)
            th = th[th <= theta_max]
            style = ("k", "-", 0.9) if rel == 0 else (("C0", ":", 0.8) if rel % 60 == 0 else ("C3", ":", 0.8))
            for x in th:
                ax.axvline(x, color=style[0], ls=style[1], lw=style[2], alpha=0.6)


def plot_frequency_vs_angle(
    run: dict, path: Path, thesis_band_hz: tuple | None = (2634.0, 2648.0), stats: dict | None = None
) -> Path:
    """(a) squeal frequency and (b) amplitude envelope against the disc rotation angle,
    mass positions marked (Fig. 5.10, 5.11); (c) mass positions relative to the pin at the
    frequency minima and maxima (Fig. 5.13). ``stats``: :func:`revolution_statistics` of ``run``.

    Parameters
    ----------
    run : dict
        A run of :func:`load_run`.
    path : Path
        The PNG file.
    thesis_band_hz : (float, float) or None
        The thesis' frequency band drawn for a mistuned disc [Hz].
    stats : dict or None
        :func:`revolution_statistics` of ``run`` (None: computed).

    Returns
    -------
    Path
        ``path``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t, v, s = run["time"], run["disc_normal_velocity"], run["summary"]
    om = _speed_rad_s(run["scenario"])
    sel = _settled(t, s)
    f0 = _centre_frequency(s)
    stats = stats or revolution_statistics(run)
    tt, f, fs, lo, hi = stats["track"]
    masses = run["scenario"]["disc"].get("mistuning", [])
    theta, theta_t = np.degrees(om * tt), np.degrees(om * t)
    fig = plt.figure(figsize=(13, 8.5))
    grid = fig.add_gridspec(2, 2, width_ratios=(3.2, 1.0))
    ax_f, ax_a = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[1, 0])
    _frequency_panel(ax_f, theta, (f, fs, lo, hi), stats, thesis_band_hz if masses else None)
    _envelope_panel(ax_a, theta_t, envelope(t, v, f0), _edge(t), sel)
    for ax in (ax_f, ax_a):
        ax.set_xlim(0, max(theta_t[-1], 1.0))
        _mark_mass_positions(ax, run["scenario"], theta_t[-1])
        ax.set_xticks(np.arange(0, theta_t[-1] + 1, 30.0), minor=True)
    if masses:
        top = ax_f.secondary_xaxis(
            "top", functions=(lambda x: x + float(masses[0]["angle_deg"]), lambda x: x - float(masses[0]["angle_deg"]))
        )
        top.set_xlabel("angle of mass 1 from the pin [deg] (solid: at the pin; dotted blue/red: 60 k / 30 + 60 k deg)")
    _polar_positions(fig.add_subplot(grid[:, 1], projection="polar"), run["scenario"], tt, lo, hi)
    fig.suptitle(f"{s['scenario']}: squeal frequency and amplitude over the revolution (after thesis Fig. 5.10-5.13)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _frequency_panel(ax, theta: np.ndarray, track: tuple, stats: dict, thesis_band_hz: tuple | None) -> None:
    """Panel (a) of :func:`plot_frequency_vs_angle`: the tracked peak frequency, its moving
    average and their minima and maxima (``track``: f, smoothed f, indices of the minima and
    maxima) against the rotation angle ``theta`` [deg]; the thesis band if given."""
    f, fs, lo, hi = track
    ax.plot(theta, f, color="0.6", lw=0.6, label="peak frequency (50 ms Hann windows)")
    ax.plot(theta, fs, "k-", lw=1.2, label=f"moving average {_SMOOTH_S:g} s")
    ax.plot(theta[lo], fs[lo], "o", color="C0", label="minima")
    ax.plot(theta[hi], fs[hi], "o", color="C3", label="maxima")
    if thesis_band_hz:
        for y in thesis_band_hz:
            ax.axhline(y, color="C2", ls="--", lw=1.0)
        ax.text(theta[0], thesis_band_hz[1], " thesis 2634-2648 Hz", color="C2", va="bottom", fontsize=8)
    cyc = stats["frequency_cycles_per_revolution"]
    ax.set(
        ylabel="squeal frequency [Hz]",
        title=(
            f"(a) squeal frequency after {stats['settled_from_s']:.2f} s: {stats['squeal_frequency_min_hz']:.1f}-"
            f"{stats['squeal_frequency_max_hz']:.1f} Hz, "
            + (f"{cyc:.2f} cycles per revolution" if cyc else "constant")
            + f" ({stats['revolutions']:.2f} revolutions tracked)"
        ),
    )
    mid, half = 0.5 * (fs.max() + fs.min()), max(0.6 * (f.max() - f.min()), 10.0)
    band = thesis_band_hz if thesis_band_hz else (mid, mid)
    ax.set_ylim(min(mid - half, band[0] - 2.0), max(mid + half, band[1] + 2.0))
    ax.legend(loc="lower right", fontsize=8, ncol=2)


def _envelope_panel(ax, theta_t: np.ndarray, env: np.ndarray, edge: int, sel) -> None:
    """Panel (b) of :func:`plot_frequency_vs_angle`: the amplitude envelope ``env`` against the
    rotation angle ``theta_t`` [deg] (without the ``edge`` samples at the end), scaled to its
    settled part ``sel``."""
    step = max(1, theta_t.size // 20000)
    ax.plot(theta_t[:-edge:step], env[:-edge:step], "C0-", lw=0.8)
    ax.set(
        xlabel="disc rotation angle Omega t [deg]",
        ylabel="envelope of disc velocity [m/s]",
        title="(b) amplitude envelope (band-pass f0 +- 10 %, Hilbert)",
    )
    ax.set_ylim(0, 1.15 * env[sel].max())


def _polar_positions(ax, scenario: dict, tt: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> None:
    """Mass positions relative to the pin (at 0 deg) at the frequency minima and maxima."""
    ax.plot([0.0], [1.0], "ks", ms=10, label="pin")
    if scenario["disc"].get("mistuning"):
        phi = np.radians(mass_angles_deg(scenario, tt))
        for idx, colour, name in ((lo, "C0", "mass at a frequency minimum"), (hi, "C3", "mass at a maximum")):
            if idx.size:
                ax.plot(phi[:, idx].ravel(), np.full(phi[:, idx].size, 0.85), "o", color=colour, label=name)
    ax.set_rticks([])
    ax.set_ylim(0, 1.1)
    ax.set_thetagrids(np.arange(0, 360, 30))
    ax.set_title("(c) mass positions from the pin\n(anticlockwise, disc turning anticlockwise)", fontsize=9)
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, -0.35), fontsize=8)


def _harmonic_lines(f0: float, nyquist: float, k_max: int = 8):
    """(k, frequency) of the harmonics below Nyquist and (k, folded frequency) of those above."""
    below, folded = [], []
    for k in range(1, k_max + 1):
        fk = k * f0
        fa = abs(fk - 2 * nyquist * np.round(fk / (2 * nyquist)))
        (below if fk < nyquist else folded).append((k, fk if fk < nyquist else fa))
    return below, folded


def plot_harmonics(run: dict, path: Path, slice_time: float = _SLICE_TIME_S, window_s: float = 0.1) -> Path:
    """(a) spectrogram of the disc out-of-plane velocity over the whole band and the whole
    run (Fig. 5.6); (b) the slice at ``slice_time`` (Fig. 5.7: t = 14 s) with the harmonics
    k f0 labelled, and where the harmonics above Nyquist fold to in the sampled output.

    Parameters
    ----------
    run : dict
        A run of :func:`load_run`.
    path : Path
        The PNG file.
    slice_time : float
        Time of the slice in (b) [s].
    window_s : float
        Hann window length [s].

    Returns
    -------
    Path
        ``path``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy import signal

    t, v, s = run["time"], run["disc_normal_velocity"], run["summary"]
    fs_out = 1.0 / (t[1] - t[0])
    nyq = 0.5 * fs_out
    nper = int(window_s * fs_out)
    f, ts, sxx = signal.spectrogram(v, fs=fs_out, window="hann", nperseg=nper, noverlap=nper // 2, scaling="spectrum")
    ts = ts + t[0]
    db = 10 * np.log10(sxx + 1e-30)
    db -= db.max()
    fig, ax = plt.subplots(2, 1, figsize=(12, 9))
    mesh = ax[0].pcolormesh(ts, f, db, shading="auto", vmin=-100, vmax=0, cmap="viridis")
    fig.colorbar(mesh, ax=ax[0], label="power [dB re max]")
    ax[0].set(
        xlabel="time [s]",
        ylabel="frequency [Hz]",
        title=f"(a) spectrogram, {window_s * 1e3:.0f} ms Hann windows (after Fig. 5.6)",
    )
    k = int(np.argmin(np.abs(ts - min(slice_time, ts[-1]))))
    ax[0].axvline(ts[k], color="w", ls="--", lw=0.8)
    f0 = _centre_frequency(s)
    below, folded = _harmonic_lines(f0, nyq)
    ax[1].plot(f, db[:, k], lw=0.8)
    for n, fk in below:
        ax[1].axvline(fk, color="C3", ls=":", lw=0.8)
        ax[1].text(fk, 2, f"{n} f0" if n > 1 else f"f0 = {f0:.1f} Hz", color="C3", ha="center", fontsize=8)
    for n, fk in folded:
        ax[1].axvline(fk, color="0.5", ls=":", lw=0.8)
        ax[1].text(fk, -8, f"{n} f0\n(folded)", color="0.4", ha="center", va="top", fontsize=7)
    ax[1].set(
        xlim=(0, nyq),
        ylim=(-110, 8),
        xlabel="frequency [Hz]",
        ylabel="power [dB re max of (a)]",
        title=f"(b) slice at t = {ts[k]:.2f} s (after Fig. 5.7); output sampled at {fs_out:g} Hz, "
        + (
            f"harmonics above {nyq:g} Hz fold (grey)"
            if folded
            else f"f0 to {len(below)} f0 below Nyquist ({nyq:g} Hz), none folded"
        ),
    )
    fig.suptitle(f"{s['scenario']}: harmonics of the squeal (after thesis Fig. 5.6-5.7)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


_LEVEL_WINDOW_S = 0.1  # RMS / peak-frequency windows of the suppressed-squeal figure


def _window_levels(t: np.ndarray, v: np.ndarray, window_s: float = _LEVEL_WINDOW_S):
    """Centre times, RMS [m/s] and peak frequency [Hz] (Hann, whole band) of consecutive windows."""
    n = max(16, int(round(window_s / (t[1] - t[0]))))
    k = t.size // n
    seg = v[: k * n].reshape(k, n)
    spec = np.abs(np.fft.rfft((seg - seg.mean(axis=1, keepdims=True)) * np.hanning(n), axis=1))
    freq = np.fft.rfftfreq(n, t[1] - t[0])
    return t[: k * n].reshape(k, n).mean(axis=1), np.sqrt(np.mean(seg**2, axis=1)), freq[np.argmax(spec, axis=1)]


def _disc_layout(ax, scenario: dict) -> None:
    """The disc seen from the pin side at t = 0: the masses at their angles (colour by mass,
    as the thesis: blue the lighter, red the heavier), the pin at 0 deg, the rotation."""
    d = scenario["disc"]
    a, b = float(d["outer_radius"]), float(d["inner_radius"])
    th = np.linspace(0, 2 * np.pi, 361)
    ax.fill(a * np.cos(th), a * np.sin(th), color="0.92", ec="k")
    ax.fill(b * np.cos(th), b * np.sin(th), color="w", ec="k")
    masses = d.get("mistuning", [])
    values = sorted({float(m["mass"]) for m in masses})
    colours = {m: ("C0" if i == 0 else "C3" if i == len(values) - 1 else "C2") for i, m in enumerate(values)}
    for m in masses:
        phi, r = np.radians(float(m["angle_deg"])), float(m["radius"])
        ax.plot(r * np.cos(phi), r * np.sin(phi), "o", ms=11, color=colours[float(m["mass"])], mec="k")
    for m in values:
        ax.plot([], [], "o", color=colours[m], mec="k", label=f"{m * 1e3:g} g")
    rc = float(scenario["contact"]["radius"])
    ax.plot([rc], [0.0], "ks", ms=9, label=f"pin (r = {rc * 1e3:g} mm)")
    ax.annotate(
        "",
        xy=(0.55 * a * np.cos(0.9), 0.55 * a * np.sin(0.9)),
        xytext=(0.55 * a * np.cos(0.3), 0.55 * a * np.sin(0.3)),
        arrowprops={"arrowstyle": "->", "connectionstyle": "arc3,rad=0.3"},
    )
    ax.text(0.62 * a * np.cos(0.6), 0.62 * a * np.sin(0.6), "rotation", fontsize=8)
    ax.set(
        aspect="equal",
        xlim=(-1.15 * a, 1.15 * a),
        ylim=(-1.15 * a, 1.15 * a),
        xticks=[],
        yticks=[],
        title=f"(d) mass layout at t = 0 ({len(masses)} masses, {sum(float(m['mass']) for m in masses) * 1e3:g} g)",
    )
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, -0.22), ncol=3, fontsize=8)


def plot_suppressed(run: dict, path: Path) -> Path:
    """A revolution without squeal (thesis Fig. 5.16): (a) the disc out-of-plane velocity
    against time, (b) its RMS level and (c) its peak frequency in 0.1 s windows against the
    rotation angle, (d) the mass layout on the disc. Plain axes (no offsets).

    Parameters
    ----------
    run : dict
        A run of :func:`load_run`.
    path : Path
        The PNG file.

    Returns
    -------
    Path
        ``path``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t, v, s = run["time"], run["disc_normal_velocity"], run["summary"]
    om = _speed_rad_s(run["scenario"])
    tw, rms, fpk = _window_levels(t, v)
    theta = np.degrees(om * tw)
    fig = plt.figure(figsize=(13, 9))
    grid = fig.add_gridspec(3, 2, width_ratios=(2.4, 1.0))
    ax_v, ax_l, ax_f = (fig.add_subplot(grid[i, 0]) for i in range(3))
    step = max(1, t.size // 200000)
    ax_v.plot(t[::step], v[::step], lw=0.3)
    ax_v.set(
        xlim=(t[0], t[-1]),
        xlabel="time [s]",
        ylabel="disc velocity [m/s]",
        title="(a) disc out-of-plane velocity at the contact (after Fig. 5.16)",
    )
    ax_l.semilogy(theta, rms, "C0.-", ms=2, lw=0.8, label=f"RMS in {_LEVEL_WINDOW_S:g} s windows")
    crit = s.get("squeal_criterion") or {}
    if crit.get("threshold_m_per_s"):
        ax_l.axhline(
            crit["threshold_m_per_s"],
            color="C3",
            ls="--",
            lw=1.0,
            label=f"squeal criterion {crit['threshold_m_per_s']:g} m/s",
        )
    ax_l.set(ylabel="RMS velocity [m/s]", title="(b) level against the rotation angle")
    ax_l.legend(fontsize=8, loc="upper right")
    ax_f.plot(theta, fpk, "C2.", ms=3)
    ax_f.set(
        xlabel="disc rotation angle Omega t [deg]",
        ylabel="peak frequency [Hz]",
        title=f"(c) peak frequency of each window (whole band to {0.5 / (t[1] - t[0]):g} Hz)",
    )
    for ax in (ax_v, ax_l, ax_f):
        ax.ticklabel_format(axis="x", useOffset=False, style="plain")
    for ax in (ax_v, ax_f):
        ax.ticklabel_format(axis="y", useOffset=False, style="sci" if ax is ax_v else "plain", scilimits=(-3, 4))
    for ax in (ax_l, ax_f):
        ax.set_xlim(0, max(theta[-1], 1.0))
        ax.set_xticks(np.arange(0, theta[-1] + 1, 30.0), minor=True)
    _disc_layout(fig.add_subplot(grid[:, 1]), run["scenario"])
    verdict = "no squeal" if s.get("squeal_present") is False else "squeal"
    fig.suptitle(f"{s['scenario']}: {verdict} over the revolution (after thesis Fig. 5.16)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_revolution_plots(folder: str | Path) -> list[Path]:
    """Write ``fig5_11_frequency_vs_angle.png``, ``fig5_7_harmonics.png`` (a run without
    squeal: ``fig5_16_suppressed.png`` instead) and ``revolution_summary.json``
    (:func:`revolution_statistics`) into the run folder ``folder``; returns their paths.

    Parameters
    ----------
    folder : str or Path
        A run's results folder.

    Returns
    -------
    list of Path
    """
    folder = Path(folder)
    run = load_run(folder)
    stats = revolution_statistics(run)
    numbers = {k: v for k, v in stats.items() if k != "track"}
    (folder / "revolution_summary.json").write_text(json.dumps(numbers, indent=2))
    if run["summary"].get("squeal_present") is False:  # nothing to track: the Fig. 5.16 layout
        return [plot_suppressed(run, folder / "fig5_16_suppressed.png"), folder / "revolution_summary.json"]
    return [
        plot_frequency_vs_angle(run, folder / "fig5_11_frequency_vs_angle.png", stats=stats),
        plot_harmonics(run, folder / "fig5_7_harmonics.png"),
        folder / "revolution_summary.json",
    ]


def main(argv: list[str] | None = None) -> int:
    """``python -m brakesqueal.reports.revolution_plots OUT_DIR ...``: plots of each run folder.

    Parameters
    ----------
    argv : list of str or None
        Run folders (None: ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0, or 2 without a folder.
    """
    folders = sys.argv[1:] if argv is None else argv
    if not folders:
        print(__doc__)
        return 2
    for folder in folders:
        for p in write_revolution_plots(folder):
            print(p)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
