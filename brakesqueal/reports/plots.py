"""Plots of a run, laid out like the thesis figures they reproduce."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..analysis.signals import envelope  # noqa: E402

__all__ = ["plot_fig5_5", "plot_spectrogram", "frequency_track", "plot_ldv_spectrum", "plot_line_scan_ods", "run_title"]


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def run_title(name: str, system) -> str:
    """Plot title from the parameters the run actually used (not the file's description):
    drive speed (constant or the profile's range), static load, contact stiffness and angle,
    mistuning masses.

    Parameters
    ----------
    name : str
        The scenario name.
    system : PinOnDisc
        The system the run used.

    Returns
    -------
    str
    """
    drive = system.drive
    if hasattr(drive, "speeds_rpm"):
        lo, hi = min(drive.speeds_rpm), max(drive.speeds_rpm)
        speed = f"{lo:g} to {hi:g} rev/min (profile)"
    else:
        speed = f"{drive.speed_rpm:g} rev/min"
    c = system.contact
    parts = [
        speed,
        f"N = {system.static_load:g} N",
        f"k_n = {c.normal_stiffness_per_length / 1e9:.3g} GN/m^2",
        f"alpha = {c.inclination_deg:g} deg",
    ]
    masses = system.disc.masses
    if masses:
        grams = sorted({round(m.mass * 1e3, 3) for m in masses})
        parts.append(
            f"{len(masses)} mistuning mass{'es' if len(masses) > 1 else ''} ({' / '.join(f'{g:g}' for g in grams)} g)"
        )
    else:
        parts.append("tuned disc")
    return f"{name}: " + ", ".join(parts)


def _last_periods(t, f0, periods):
    return t >= t[-1] - periods / f0


def plot_fig5_5(result, summary: dict, path: Path, title: str = "") -> Path:
    """Six panels after thesis Fig. 5.5: (a) pin in-plane velocity with the disc speed,
    (b) disc out-of-plane velocity, (c) build-up envelope with the linear-model
    exponential, (d) pin velocity-displacement limit cycle, (e) relative velocity,
    (f) friction force.

    Parameters
    ----------
    result : SimulationResult
        The run (channels in SI units).
    summary : dict
        The run's summary (squeal_frequency_hz [Hz], growth fit, linear_model).
    path : Path
        The PNG file.
    title : str
        Figure title ('' for the default).

    Returns
    -------
    Path
        The PNG written.
    """
    ch = result.channels
    t = ch["time"]
    f0 = summary["squeal_frequency_hz"]
    v0 = ch["disc_surface_speed"]
    fig, ax = plt.subplots(3, 2, figsize=(12, 11))
    a = ax[0, 0]
    a.plot(t, ch["pin_tangential_velocity"], lw=0.3, color="C0")
    a.plot(t, v0, "r-", lw=1.0, label="disc surface speed")
    a.plot(t, -v0, "r-", lw=1.0)
    a.set(xlabel="time [s]", ylabel="pin in-plane velocity [m/s]", title="(a) pin tip, sliding direction")
    a.legend(loc="lower right", fontsize=8)
    a = ax[0, 1]
    a.plot(t, ch["disc_normal_velocity"], lw=0.3, color="C0")
    a.set(xlabel="time [s]", ylabel="disc out-of-plane velocity [m/s]", title="(b) disc at the contact point")
    a = ax[1, 0]
    env = envelope(t, ch["disc_normal_velocity"], f0)
    edge = max(int(5.0 / f0 / (t[1] - t[0])), t.size // 50)  # drop the filter end effects
    a.semilogy(t, np.abs(ch["disc_normal_velocity"]) + 1e-12, lw=0.2, color="0.7", label="|velocity|")
    a.semilogy(t[:-edge], env[:-edge], color="C0", lw=1.0, label="envelope (band-pass, Hilbert)")
    cea = summary.get("linear_model")
    if summary.get("growth_rate_per_s") is not None and cea:
        t1, t2 = summary["growth_window_s"]
        ts = np.linspace(t[0], t2 + 0.3 * (t2 - t1), 200)
        a.semilogy(
            ts,
            summary["growth_fit_start_amplitude"] * np.exp(cea["growth_rate_per_s"] * (ts - t1)),
            "r--",
            lw=1.2,
            label=f"linear model, Re(lambda) = {cea['growth_rate_per_s']:.1f} 1/s",
        )
        a.axvspan(t1, t2, color="C1", alpha=0.15, label=f"fit {summary['growth_rate_per_s']:.1f} 1/s")
    a.set_ylim(max(env.max() * 1e-4, 1e-9), env.max() * 3)
    a.set(xlabel="time [s]", ylabel="disc out-of-plane velocity [m/s]", title="(c) build-up of squeal")
    a.legend(loc="lower right", fontsize=8)
    sel = _last_periods(t, f0, 20)
    a = ax[1, 1]
    a.plot(ch["pin_tangential_displacement"][sel] * 1e6, ch["pin_tangential_velocity"][sel], lw=0.6)
    a.set(
        xlabel="pin in-plane displacement [um]",
        ylabel="pin in-plane velocity [m/s]",
        title="(d) pin limit cycle (last 20 periods)",
    )
    sel = _last_periods(t, f0, 6)
    a = ax[2, 0]
    a.plot(t[sel], ch["relative_velocity"][sel], lw=0.8)
    a.axhline(0.0, color="r", lw=0.8)
    a.set(xlabel="time [s]", ylabel="relative velocity [m/s]", title="(e) disc relative to pin, contact centre")
    a = ax[2, 1]
    a.plot(t[sel], ch["friction_force"][sel], lw=0.8)
    a.set(xlabel="time [s]", ylabel="friction force [N]", title="(f) friction force (sum over nodes)")
    fig.suptitle(title or "Pin-on-disc squeal (after thesis Fig. 5.5)")
    return _save(fig, path)


def frequency_track(t, v, f0, window_s: float = 0.05, span_hz: float = 200.0):
    """Peak frequency of ``v`` near ``f0`` over time: spectrogram with Hann windows of
    ``window_s``, 75 % overlap, zero-padded x8, parabolic peak interpolation.
    Returns (times, frequencies [Hz], spectrogram tuple (f, tt, Sxx)).

    Parameters
    ----------
    t : ndarray
        Uniform sample times [s].
    v : ndarray
        The signal.
    f0 : float
        Centre of the searched band [Hz].
    window_s : float
        Hann window length [s].
    span_hz : float
        Half-width of the searched band [Hz].

    Returns
    -------
    times : ndarray
        Window centres [s].
    frequencies : ndarray
        Peak frequency of each window [Hz].
    spectrogram : (ndarray, ndarray, ndarray)
        Frequencies [Hz], times [s] and power (scipy.signal.spectrogram, 'spectrum' scaling).
    """
    from scipy import signal

    fs = 1.0 / (t[1] - t[0])
    nper = max(64, int(window_s * fs))
    f, tt, sxx = signal.spectrogram(
        v, fs=fs, window="hann", nperseg=nper, noverlap=3 * nper // 4, nfft=8 * nper, scaling="spectrum"
    )
    band = (f > f0 - span_hz) & (f < f0 + span_hz)
    fb, sb = f[band], sxx[band]
    k = np.argmax(sb, axis=0)
    kk = np.clip(k, 1, fb.size - 2)
    a, b, c = (np.log(sb[kk + d, np.arange(kk.size)] + 1e-300) for d in (-1, 0, 1))
    shift = 0.5 * (a - c) / np.where(a - 2 * b + c == 0, -1e-300, a - 2 * b + c)
    fpk = fb[kk] + shift * (fb[1] - fb[0])
    return tt + t[0], fpk, (f, tt + t[0], sxx)


def plot_spectrogram(result, summary: dict, path: Path, title: str = "") -> Path:
    """Disc out-of-plane velocity and its spectrogram around the squeal frequency, after
    thesis Fig. 5.6 / 5.10-5.11 (tuned: constant frequency; mistuned: it oscillates).

    Parameters
    ----------
    result : SimulationResult
        The run.
    summary : dict
        The run's summary (squeal_frequency_hz [Hz]).
    path : Path
        The PNG file.
    title : str
        Figure title ('' for the default).

    Returns
    -------
    Path
        The PNG written.
    """
    ch = result.channels
    t, v = ch["time"], ch["disc_normal_velocity"]
    f0 = summary["squeal_frequency_hz"]
    window = min(0.05, (t[-1] - t[0]) / 8)
    tt, fpk, (f, ts, sxx) = frequency_track(t, v, f0, window)
    fig, ax = plt.subplots(2, 1, figsize=(11, 8), sharex=True)
    ax[0].plot(t, v, lw=0.2)
    ax[0].set(ylabel="disc out-of-plane velocity [m/s]", title="(a) disc at the contact point")
    band = (f > f0 - 150) & (f < f0 + 150)
    db = 10 * np.log10(sxx[band] + 1e-30)
    mesh = ax[1].pcolormesh(ts, f[band], db - db.max(), shading="auto", vmin=-60, vmax=0, cmap="viridis")
    fig.colorbar(mesh, cax=ax[1].inset_axes([1.01, 0.0, 0.015, 1.0]), label="power [dB re max]")
    ax[1].plot(tt, fpk, "r-", lw=0.8, label="peak frequency")
    ax[1].set(xlabel="time [s]", ylabel="frequency [Hz]", title=f"(b) spectrogram ({window * 1e3:.0f} ms Hann windows)")
    ax[1].legend(loc="upper right", fontsize=8)
    fig.suptitle(title or "Squeal spectrogram (after thesis Fig. 5.6, 5.11)")
    return _save(fig, path)


def plot_ldv_spectrum(t, v, summary: dict, path: Path, title: str = "") -> Path:
    """Amplitude spectrum of the circular-scan LDV signal around the squeal frequency, with the
    stationary-frame squeal frequency and the expected +-n f_scan sidebands (Fig. 5.8, 7.13).

    Parameters
    ----------
    t : ndarray
        Sample times of the LDV signal [s].
    v : ndarray
        LDV velocity [m/s].
    summary : dict
        The run's summary (squeal_frequency_hz [Hz], ldv_circular_scan report).
    path : Path
        The PNG file.
    title : str
        Figure title ('' for the default).

    Returns
    -------
    Path
        The PNG written.
    """
    from ..analysis.ods import amplitude_spectrum

    rep = summary["ldv_circular_scan"]
    f0 = summary["squeal_frequency_hz"]
    f, a = amplitude_spectrum(t, v)
    sel = (f > f0 - 150) & (f < f0 + 150)
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.plot(f[sel], a[sel], lw=1.0)
    ax.axvline(f0, color="0.5", ls=":", lw=1, label=f"squeal (stationary frame) {f0:.1f} Hz")
    for fk in rep["sideband_frequencies_hz"]:
        ax.axvline(fk, color="r", ls="--", lw=0.8)
    n, sp = rep["dominant_nodal_diameters"], rep["sideband_spacing_hz"]
    ax.set(
        xlabel="frequency [Hz]",
        ylabel="LDV velocity amplitude [m/s]",
        title=f"(circular scan, r = {rep['radius_m']:.3f} m, {rep['scan_hz']:g} Hz): {n} ND, sidebands "
        f"{sp:.0f} Hz apart, height ratio {rep['height_ratio']:.3f}",
    )
    ax.legend(fontsize=8)
    fig.suptitle(title or "Circular-scanning LDV spectrum (after thesis Fig. 5.8)", fontsize=10)
    return _save(fig, path)


def plot_line_scan_ods(curves, summary: dict, path: Path, title: str = "") -> Path:
    """Real and imaginary ODS along the radius from the straight-line scan (polynomial, eqs.
    7.1-7.7) against the model's own ODS (Fig. 7.14).

    Parameters
    ----------
    curves : tuple of ndarray
        (r [m], model real, model imaginary, fitted real, fitted imaginary ODS [m/s]) of
        :func:`~brakesqueal.studies.run.runner.ldv_line_scan`.
    summary : dict
        The run's summary (ldv_line_scan report).
    path : Path
        The PNG file.
    title : str
        Figure title ('' for the default).

    Returns
    -------
    Path
        The PNG written.
    """
    r, tr, ti, fr, fi = curves
    rep = summary["ldv_line_scan"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(r * 1e3, tr, "C0-", lw=2, alpha=0.5, label="real part, model")
    ax.plot(r * 1e3, ti, "C1-", lw=2, alpha=0.5, label="imaginary part, model")
    ax.plot(r * 1e3, fr, "C0--", lw=1, label=f"real part, line-scan LDV (order {rep['polynomial_order']})")
    ax.plot(r * 1e3, fi, "C1--", lw=1, label="imaginary part, line-scan LDV")
    ax.axhline(0, color="0.6", lw=0.5)
    ax.set(
        xlabel="radius [mm] (radial line through the pin)",
        ylabel="velocity amplitude [m/s]",
        title=f"{rep['scan_hz']:g} Hz line scan; max difference {100 * rep['max_error_relative']:.2f} % of max",
    )
    ax.legend(fontsize=8)
    fig.suptitle(title or "Radial ODS from a straight-line LDV scan (after thesis Fig. 7.14)", fontsize=10)
    return _save(fig, path)
