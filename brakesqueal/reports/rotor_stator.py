"""Report of a Ch. 2 rotor/stator scenario: frequencies against the subsystem stiffness at
rest and at the drive speed with the travelling-wave character of each mode (Figs. 2.5,
2.7-2.8), the stiffnesses of pure forward / backward waves (Sec. 2.3.3), and the impulse
response at the rim seen by a stationary and by a rotating observer at the scenario's
stiffness (Figs. 2.11-2.12; the thesis' case: k = 0, impulse at r = a, theta_S = 7.5 deg,
observer at 10 Hz, Sec. 2.3.4), with the close-up of the mode with the most n-ND content:
its n-ND sidebands at f -+ n Omega_b (forward / backward wave)."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .._io import atomic_folder, json_default  # noqa: E402
from ..assembly.rotor_stator import (  # noqa: E402
    eigen,
    impulse_response,
    observer_sidebands,
    pure_wave_stiffness,
    spectrum,
    stiffness_sweep,
    wave_content,
)

__all__ = ["run_rotor_stator"]


def run_rotor_stator(
    scenario,
    out_dir,
    n: int = 6,
    k_max: float = 8e9,
    points: int = 161,
    observer_hz: float = 10.0,
    impulse_angle_deg: float = 7.5,
) -> dict:
    """Write ``rotor_stator.json`` and the plots for ``n``-ND waves into ``out_dir``; the
    impulse acts at the rim at ``impulse_angle_deg`` (thesis Sec. 2.3.4: 7.5 deg).

    Parameters
    ----------
    scenario : Scenario
        The scenario (disc, subsystem and drive).
    out_dir : str or Path
        The results folder (replaced atomically).
    n : int
        Nodal diameters of the waves.
    k_max : float
        Largest subsystem stiffness of the sweep [N/m].
    points : int
        Stiffness values of the sweep.
    observer_hz : float
        Rotation frequency of the observer [Hz].
    impulse_angle_deg : float
        Angle of the impulse at the rim [deg].

    Returns
    -------
    dict
        The report written to ``rotor_stator.json`` (pure-wave stiffness [N/m] and frequency
        [Hz] of each direction, the observer case).
    """
    disc = scenario.build_disc()
    sub = scenario.build_subsystem()
    speed = scenario.build_drive().speed(0.0)
    ks = np.linspace(0.0, k_max, points)
    sweeps = {"rest": stiffness_sweep(disc, sub, 0.0, ks, n), "rotating": stiffness_sweep(disc, sub, speed, ks, n)}
    pure = {}
    for direction in ("forward", "backward"):
        k, defect, f = pure_wave_stiffness(disc, sub, speed, n, direction, bracket=(0.0, k_max))
        pure[direction] = {"stiffness_N_per_m": k, "defect": defect, "frequency_hz": f}
    observer = _observer_case(disc, sub, speed, n, observer_hz, impulse_angle_deg)
    report = {
        "scenario": scenario.name,
        "n": n,
        "speed_rad_per_s": speed,
        "subsystem": {"mass": sub.mass, "stiffness": sub.stiffness, "damping": sub.damping},
        "pure_wave_stiffness": pure,
        "observer_hz": observer_hz,
        "observer": {k: v for k, v in observer.items() if k != "signals"},
    }
    case = (
        f"m = {sub.mass:g} kg, k = {sub.stiffness / 1e9:.3g} GN/m, c = {sub.damping:g} Ns/m, "
        f"disc at {speed * 60 / (2 * np.pi):g} rev/min"
    )
    with atomic_folder(out_dir) as tmp:
        _plot_sweeps(
            sweeps,
            pure,
            n,
            speed,
            tmp / "fig2_7_frequencies.png",
            f"{scenario.name}: m = {sub.mass:g} kg, c = {sub.damping:g} Ns/m",
        )
        _plot_observer(observer, tmp / "fig2_11_observer.png", f"{scenario.name}: {case}")
        (tmp / "rotor_stator.json").write_text(json.dumps(report, indent=2, default=json_default))
    return report


def _observer_case(disc, sub, speed, n, observer_hz, impulse_angle_deg) -> dict:
    """Impulse response at the rim (stationary and turning observer) and the mode with the
    largest n-ND share: its frequency, wave amplitudes and the measured sideband peaks."""
    force = (None, np.deg2rad(impulse_angle_deg))
    ob = 2 * np.pi * observer_hz
    t, w_s = impulse_response(disc, sub, speed, force_point=force, observer_speed=0.0, duration=0.5)
    _, w_b = impulse_response(disc, sub, speed, force_point=force, observer_speed=ob, duration=0.5)
    md = eigen(disc, sub, speed)
    share = [
        sum(wave_content(disc, md.vectors[:, j], n)[:2]) / wave_content(disc, md.vectors[:, j], n)[2]
        for j in range(md.vectors.shape[1])
    ]
    j = int(np.argmax(share))
    f_mode = float(md.frequencies_hz[j])
    fwd, bwd = observer_sidebands(f_mode, n, ob)
    fr, y = spectrum(t, w_b)
    peaks = []
    for fk in (fwd, bwd):
        sel = np.nonzero(np.abs(fr - fk) <= 3.0)[0]
        peaks.append(float(fr[sel[np.argmax(y[sel])]]))
    F, B, _ = wave_content(disc, md.vectors[:, j], n, radius=disc.outer_radius)
    return {
        "impulse_angle_deg": impulse_angle_deg,
        "observer_hz": observer_hz,
        "mode_number": j + 1,
        "mode_frequency_hz": f_mode,
        "mode_nd_share": float(share[j]),
        "sidebands_hz": {"forward": fwd, "backward": bwd},
        "sideband_peaks_hz": {"forward": peaks[0], "backward": peaks[1]},
        "forward_over_backward_amplitude": float(np.sqrt(F / B)) if B > 0 else None,
        "n": n,
        "signals": (t, w_s, w_b),
    }


def _plot_sweeps(sweeps, pure, n, speed, path: Path, name: str) -> None:
    fig, ax = plt.subplots(1, 2, figsize=(12, 5), sharey=True)
    f_mid = pure["forward"]["frequency_hz"]
    lo, hi = f_mid - 600.0, f_mid + 400.0
    for a, key, title in ((ax[0], "rest", "at rest"), (ax[1], "rotating", f"{speed * 60 / (2 * np.pi):.0f} rev/min")):
        sw = sweeps[key]
        for j in range(sw.frequencies_hz.shape[1]):
            f = sw.frequencies_hz[:, j]
            if np.all((f < lo) | (f > hi)):
                continue
            idx = sw.wave_index[:, j]
            a.plot(sw.stiffness / 1e9, f, color="0.7", lw=0.8, zorder=1)
            sc = a.scatter(sw.stiffness / 1e9, f, c=idx, cmap="coolwarm_r", vmin=-1, vmax=1, s=6, zorder=2)
        a.set(xlabel="subsystem stiffness k [GN/m]", title=f"{n}ND region, {title}", ylim=(lo, hi))
    for d, mk in (("forward", "x"), ("backward", "o")):  # thesis Fig. 2.8: cross forward, circle backward
        p = pure[d]
        ax[1].plot(
            p["stiffness_N_per_m"] / 1e9,
            p["frequency_hz"],
            mk,
            color="k",
            ms=10,
            mew=1.5,
            mfc="none",
            label=f"pure {d} wave, k = {p['stiffness_N_per_m'] / 1e9:.3f} GN/m",
        )
    ax[0].set_ylabel("natural frequency [Hz]")
    ax[1].legend(fontsize=8, loc="lower right")
    fig.colorbar(sc, ax=ax, label=f"{n}ND wave index (+1 forward, -1 backward)")
    fig.suptitle(f"{name}: combined-system frequencies against subsystem stiffness (after thesis Fig. 2.7-2.8)")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _plot_observer(obs: dict, path: Path, title: str) -> None:
    """(a) Fig. 2.11: spectra of the stationary (red) and turning (blue) observer;
    (b) Fig. 2.12: close-up of the mode with the largest n-ND share and its sidebands."""
    t, w_s, w_b = obs["signals"]
    ob, n, f0 = obs["observer_hz"], obs["n"], obs["mode_frequency_hz"]
    fig, ax = plt.subplots(2, 1, figsize=(11, 8.5))
    for a, (lo, hi) in zip(ax, ((0.0, 15000.0), (f0 - 150.0, f0 + 150.0))):
        for w, colour, label in ((w_s, "r", "stationary frame"), (w_b, "b", f"observer turning at {ob:g} Hz")):
            f, amp = spectrum(t, w)
            sel = (f >= lo) & (f <= min(hi, f[-1]))
            a.semilogy(f[sel], amp[sel] + 1e-30, colour, lw=0.7, label=label)
        a.set(xlabel="frequency [Hz]", ylabel="|w| at the rim [m per N s]", xlim=(lo, min(hi, f[-1])))
    sb = obs["sidebands_hz"]
    ax[1].axvline(f0, color="0.4", ls=":", lw=1, label=f"mode {obs['mode_number']}: {f0:.1f} Hz (stationary)")
    for key, ls in (("forward", "--"), ("backward", "-.")):
        ax[1].axvline(sb[key], color="k", ls=ls, lw=0.8, label=f"{n}ND {key} wave: {sb[key]:.1f} Hz")
    ax[0].set_title(f"(a) impulse at r = a, theta_S = {obs['impulse_angle_deg']:g} deg (after thesis Fig. 2.11)")
    ax[1].set_title(
        f"(b) close-up of mode {obs['mode_number']}, the largest {n}ND share "
        f"({100 * obs['mode_nd_share']:.0f} %): sidebands {2 * n * ob:g} Hz apart (after Fig. 2.12)"
    )
    for a in ax:
        a.legend(fontsize=8, loc="upper right")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
