"""Figures of the mistuning design search (``brakesqueal mistuning-search``): the frozen-angle
growth rate of the least stable mode against the rotation angle for the best patterns, the
tuned disc and the thesis' Fig. 5.16 pattern; the confirming nonlinear runs' envelopes."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["plot_growth_against_angle", "plot_confirm_runs"]

_REF_STYLE = {
    "tuned disc": dict(color="k", ls="--", lw=1.5),
    "thesis Fig. 5.16: 12 x 25/26 g": dict(color="tab:red", ls=":", lw=2.0),
}


def plot_growth_against_angle(
    path: str | Path, angles_deg: np.ndarray, patterns: dict, references: dict, stable_growth_rate: float, title: str
) -> None:
    """max Re(lambda) [1/s] (worst over the speeds) against the rotation angle [deg]: (a) the
    whole range, (b) around the stability threshold. ``patterns`` / ``references``: name ->
    {"growth": array, "total_mass_kg" (refs)}.

    Parameters
    ----------
    path : str or Path
        The PNG file.
    angles_deg : ndarray
        Rotation angles [deg].
    patterns, references : dict
        Name to {"growth": max Re(lambda) per angle [1/s]} (references also "total_mass_kg").
    stable_growth_rate : float
        Stability threshold [1/s].
    title : str
        Title of panel (a).
    """
    fig, axes = plt.subplots(2, 1, figsize=(9, 7.5), sharex=True, gridspec_kw={"height_ratios": [1.2, 1]})
    fig.subplots_adjust(left=0.09, right=0.98, top=0.95, bottom=0.08, hspace=0.18)
    for ax in axes:
        for name, ref in references.items():
            lab = f"{name} ({1000 * ref['total_mass_kg']:.0f} g)" if ref.get("total_mass_kg") else name
            ax.plot(angles_deg, ref["growth"], label=lab, **_REF_STYLE.get(name, {}))
        for name, pat in patterns.items():
            ax.plot(angles_deg, pat["growth"], lw=1.3, label=f"search {name}")
        ax.axhline(stable_growth_rate, color="0.6", lw=0.8)
        ax.grid(alpha=0.3)
        ax.set_ylabel("max Re($\\lambda$) [1/s]")
    axes[0].text(angles_deg[0], stable_growth_rate, "  stability threshold", va="bottom", fontsize=8, color="0.4")
    axes[0].set_title(f"(a) {title}", fontsize=10)
    axes[0].legend(fontsize=8, loc="center right")
    axes[1].set_ylim(-0.5 * stable_growth_rate, 2.0 * stable_growth_rate)
    axes[1].set_title(f"(b) near the stability threshold ({stable_growth_rate:g} 1/s, grey)", fontsize=10)
    axes[1].set_xlim(angles_deg[0], angles_deg[-1])
    axes[1].set_xticks(np.arange(0, 361, 30))
    axes[1].set_xlabel("rotation angle of the disc (mass pattern at its listed positions at 0) [deg]")
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_confirm_runs(path: str | Path, traces: list, labels: list[str], title: str) -> None:
    """Envelope of the disc out-of-plane velocity at the contact [m/s] against time, log scale.

    Parameters
    ----------
    path : str or Path
        The PNG file.
    traces : list of (ndarray, ndarray)
        Time [s] and envelope [m/s] of each run.
    labels : list of str
        One label per run ('tuned...' drawn dashed black).
    title : str
        Title suffix.
    """
    fig, ax = plt.subplots(figsize=(8, 4.5))
    fig.subplots_adjust(left=0.11, right=0.98, top=0.92, bottom=0.12)
    for (t, env), lab in zip(traces, labels):
        ax.semilogy(
            t,
            np.maximum(env, 1e-12),
            lw=1.2,
            label=lab,
            **({"color": "k", "ls": "--"} if lab.startswith("tuned") else {}),
        )
    ax.set_xlabel("time [s]")
    ax.set_ylabel("envelope of disc velocity at contact [m/s]")
    ax.set_title(f"nonlinear model (eq. 5.3, exponential solver), {title}", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)
