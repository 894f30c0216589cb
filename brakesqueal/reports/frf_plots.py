"""FRF plots after thesis Figs. 7.2, 7.4, 7.6 and 7.7 (magnitude in dB and phase against
frequency, predictions and measurements on the same axes) and the stabilisation
diagram of the modal parameter extraction."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["Curve", "plot_frf", "plot_stabilisation", "plot_contact_law", "db"]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def db(values, reference: float = 1.0) -> np.ndarray:
    """20 log10(|values| / reference) [dB].

    Parameters
    ----------
    values : array_like
        Real or complex values.
    reference : float
        Reference magnitude, in the unit of ``values``.

    Returns
    -------
    ndarray
    """
    return 20 * np.log10(np.maximum(np.abs(values), 1e-300) / reference)


class Curve:
    """One line of an FRF plot: frequencies [Hz], complex values, legend label, style."""

    __slots__ = ("frequency_hz", "values", "label", "style")

    def __init__(self, frequency_hz, values, label: str, style: dict | None = None):
        self.frequency_hz = np.asarray(frequency_hz, float)
        self.values = np.asarray(values, complex)
        self.label = label
        self.style = dict(style or {})


def plot_frf(
    path, curves, *, unit: str, quantity: str, title: str = "", band=None, markers=(), log_frequency: bool = False
) -> Path:
    """Magnitude [dB re 1 ``unit``] and phase [deg] of ``curves`` against frequency;
    ``markers``: (frequency [Hz], label) vertical lines (e.g. the model's natural
    frequencies). Curves below 1e-6 of the largest are left out. PNG at ``path``.

    Parameters
    ----------
    path : str or os.PathLike
        The PNG file.
    curves : sequence of Curve
        Frequencies [Hz], complex values [``unit``], label and style.
    unit : str
        Unit of the values, e.g. 'm/N'.
    quantity : str
        'receptance', 'mobility' or 'accelerance' (axis label).
    title : str
        Figure title.
    band : (float, float) or None
        Frequency range shown [Hz].
    markers : sequence of (float, str)
        Vertical lines (frequency [Hz], label).
    log_frequency : bool
        Logarithmic frequency axis.

    Returns
    -------
    Path
        The PNG written.
    """
    plt = _plt()
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(9, 6.5), gridspec_kw={"height_ratios": [2, 1]})
    top = max((np.abs(c.values).max() for c in curves if c.values.size), default=0.0)
    for c in curves:
        if c.values.size and np.abs(c.values).max() < 1e-6 * top:
            continue  # numerically zero (e.g. uncoupled directions): would only stretch the axis
        sel = slice(None)
        if band is not None:
            sel = (c.frequency_hz >= band[0]) & (c.frequency_hz <= band[1])
        st = {"lw": 1.0, **c.style}
        ax1.plot(c.frequency_hz[sel], db(c.values[sel]), label=c.label, **st)
        ax2.plot(c.frequency_hz[sel], np.rad2deg(np.angle(c.values[sel])), **st)
    for f, lab in markers:
        for ax in (ax1, ax2):
            ax.axvline(f, color="0.75", lw=0.6, ls=":", zorder=0)
        if lab:
            ax1.annotate(
                lab,
                (f, 1.0),
                xycoords=("data", "axes fraction"),
                rotation=90,
                fontsize=6,
                va="top",
                ha="right",
                color="0.4",
            )
    ax1.set_ylabel(f"|{quantity}| [dB re 1 {unit}]")
    ax2.set_ylabel("phase [deg]")
    ax2.set_yticks([-180, -90, 0, 90, 180])
    ax2.set_xlabel("frequency [Hz]")
    if log_frequency:
        ax2.set_xscale("log")
    if band is not None:
        ax2.set_xlim(*band)
    ax1.grid(alpha=0.3)
    ax2.grid(alpha=0.3)
    ax1.legend(fontsize=7, loc="best")
    ax1.set_title(title, fontsize=9)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=130)
    plt.close(fig)
    return out


def plot_stabilisation(path, diagram, frequency_hz, frf, selected_hz=(), *, title: str = "") -> Path:
    """Stabilisation diagram: per model order the LSCF poles ('o' new, '+' frequency
    stable, filled: frequency and damping stable) over the summed FRF magnitude, with
    the selected modes as vertical lines. PNG.

    Parameters
    ----------
    path : str or os.PathLike
        The PNG file.
    diagram : StabilisationDiagram
        Poles by model order.
    frequency_hz : ndarray
        Frequencies of the FRFs [Hz].
    frf : ndarray, shape (n_out, n_freq)
        The FRFs shown as their RMS magnitude.
    selected_hz : sequence of float
        Selected mode frequencies [Hz].
    title : str
        Figure title.

    Returns
    -------
    Path
        The PNG written.
    """
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 5.5))
    style = {
        "o": dict(marker="o", mfc="none", color="0.6", ms=3),
        "f": dict(marker="+", color="tab:blue", ms=4),
        "s": dict(marker="o", color="tab:red", ms=3.5),
    }
    for order, f, flags in zip(diagram.orders, diagram.frequencies, diagram.flags):
        for key, st in style.items():
            sel = np.array([fl == key for fl in flags], bool)
            if sel.any():
                ax.plot(f[sel], np.full(sel.sum(), order), ls="none", **st)
    for f in selected_hz:
        ax.axvline(f, color="k", lw=0.6, ls="--")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("model order")
    ax2 = ax.twinx()
    H = np.atleast_2d(frf)
    ax2.plot(frequency_hz, db(np.sqrt(np.sum(np.abs(H) ** 2, axis=0))), color="0.3", lw=0.8)
    ax2.set_ylabel("|FRF| (RMS over responses) [dB]")
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], ls="none", **style["o"], label="new"),
        Line2D([], [], ls="none", **style["f"], label="frequency stable"),
        Line2D([], [], ls="none", **style["s"], label="frequency and damping stable"),
        Line2D([], [], color="k", ls="--", lw=0.6, label="selected"),
    ]
    ax.legend(handles=handles, fontsize=7, loc="upper left")
    ax.set_xlim(frequency_hz[0], frequency_hz[-1])
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=130)
    plt.close(fig)
    return out


def plot_contact_law(path, table, thesis_ranges, *, title: str = "") -> Path:
    """Figs. 7.11-7.12 from a contact law across loads: k_n, k_t [GN/m^2], c_n, c_t
    [kNs/m^2] against the static load with the thesis' ranges (grey bands), and the
    (2,0)c / (3,0)c frequencies and damping ratios, model against Table 7.1. PNG.

    Parameters
    ----------
    path : str or os.PathLike
        The PNG file.
    table : list of dict
        Per-load rows of :func:`~brakesqueal.analysis.updating_law.identify_contact_law`.
    thesis_ranges : dict
        (low, high) of each contact parameter [N/m^2, N s/m^2] (Sec. 7.3).
    title : str
        Figure title.

    Returns
    -------
    Path
        The PNG written.
    """
    plt = _plt()
    load = np.array([r["static_load_N"] for r in table])
    fig, axs = plt.subplots(2, 3, figsize=(13, 7))
    panels = (
        ("kn_N_per_m2", "normal_stiffness_per_length", 1e9, "k_n [GN/m^2]"),
        ("kt_N_per_m2", "tangential_stiffness_per_length", 1e9, "k_t [GN/m^2]"),
        ("cn_Ns_per_m2", "normal_damping_per_length", 1e3, "c_n [kNs/m^2]"),
        ("ct_Ns_per_m2", "tangential_damping_per_length", 1e3, "c_t [kNs/m^2]"),
    )
    for ax, (key, tkey, scale, lab) in zip((axs[0, 0], axs[0, 1], axs[1, 0], axs[1, 1]), panels):
        ax.plot(load, np.array([r[key] for r in table]) / scale, "o-", label="power law (this fit)")
        lo, hi = thesis_ranges[tkey]
        ax.axhspan(lo / scale, hi / scale, color="0.85", label="thesis range (Sec. 7.3)")
        ax.set_xlabel("static load [N]")
        ax.set_ylabel(lab)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    for mode, col in (("20", "tab:red"), ("30", "tab:blue")):
        axs[0, 2].plot(
            load,
            [r[f"f{mode}_measured_hz"] for r in table],
            "s",
            color=col,
            mfc="none",
            label=f"({mode[0]},0)c Table 7.1",
        )
        axs[0, 2].plot(load, [r[f"f{mode}_model_hz"] for r in table], "-", color=col, label=f"({mode[0]},0)c model")
        axs[1, 2].plot(load, [100 * r[f"zeta{mode}_measured"] for r in table], "s", color=col, mfc="none")
        axs[1, 2].plot(load, [100 * r[f"zeta{mode}_model"] for r in table], "-", color=col)
    axs[0, 2].set_ylabel("natural frequency [Hz]")
    axs[0, 2].set_yscale("log")
    axs[0, 2].legend(fontsize=7)
    axs[1, 2].set_ylabel("damping [% critical]")
    for ax in axs[:, 2]:
        ax.set_xlabel("static load [N]")
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out
