"""The handler of ``brakesqueal energy`` (table and parser: :mod:`brakesqueal.cli`): the work per
cycle and the phases of the friction forces on one mode over mu (thesis Sec. 4.4.2), or the
modes over the normal contact stiffness at a fixed mu (``--kn``, Figs. 4.17-4.18). It takes the
parsed arguments, prints its report and returns the exit status."""

from __future__ import annotations

import json
from pathlib import Path

__all__ = ["cmd_energy"]


def _range(flag: str, text: str, lo_min: float = 0.0):
    """np.linspace of a START:STOP:COUNT option."""
    import numpy as np

    from ..errors import ParameterError

    parts = text.split(":")
    try:
        lo, hi, count = float(parts[0]), float(parts[1]), int(parts[2])
    except (ValueError, IndexError):
        raise ParameterError(flag, text, "must be START:STOP:COUNT, e.g. 0:0.5:101") from None
    if not (lo_min <= lo < hi) or count < 3 or not np.isfinite(hi) or len(parts) != 3:
        raise ParameterError(flag, text, f"needs {lo_min:g} <= START < STOP and COUNT >= 3")
    return np.linspace(lo, hi, count)


def _unstable_edges(track, rel: float = 1e-6) -> list:
    """(value, +1 / -1) midway between the grid points where the track turns unstable / stable."""
    import numpy as np

    unstable = track.eigenvalue.real > rel * np.abs(track.eigenvalue)
    k = np.flatnonzero(unstable[1:] != unstable[:-1])
    return [(float(0.5 * (track.x[i] + track.x[i + 1])), 1 if unstable[i + 1] else -1) for i in k]


def _energy_kn(args, sc, model, out: Path) -> int:
    """``brakesqueal energy --kn``: modes over k_n at a fixed mu (Fig. 4.17-4.18)."""

    from ..analysis.energy_tracking import track_mode_kn
    from ..errors import ParameterError, check_positive, check_range
    from ..reports.energy_plots import plot_phase_tracks

    kns = _range("--kn", args.kn)
    try:
        mu = float(args.mu)
    except ValueError:
        raise ParameterError("--mu", args.mu, "must be one value with --kn") from None
    check_range("--mu", mu, 0.0, 10.0)
    try:
        freqs = [check_positive("--frequency", float(f), "Hz") for f in args.frequency.split(",")]
    except ValueError:
        raise ParameterError("--frequency", args.frequency, "must be a comma list of frequencies [Hz]") from None
    kn_ref = check_positive("contact.normal_stiffness_per_length", sc.contact.normal_stiffness_per_length, "N/m^2")
    tracks = [track_mode_kn(model, kns, mu, kn_ref, f) for f in freqs]
    # an undamped model's stable modes have Re(lambda) = 0 up to round-off: unstable where it
    # exceeds 1e-6 |lambda|; events between grid points (half a step of resolution)
    events = {f: _unstable_edges(tr) for f, tr in zip(freqs, tracks)}
    out.mkdir(parents=True, exist_ok=True)
    plot_phase_tracks(
        tracks,
        out / "fig4_17_18_kn.png",
        crossings=[x for e in events.values() for x, _ in e],
        title=f"{sc.name}: modes over k_n at mu = {mu:g} (after thesis Fig. 4.17-4.18)",
    )
    h = model.nodes // 2
    report = {
        "scenario": sc.name,
        "mu": mu,
        "node": h,
        "tracks": [
            {
                "frequency_hz_at_start": f,
                "normal_stiffness_per_length": tr.x.tolist(),
                "real_part_per_s": tr.eigenvalue.real.tolist(),
                "frequency_hz": tr.frequency_hz.tolist(),
                "phase_friction_pin_deg": tr.phases["friction_pin"][:, h].tolist(),
                "phase_friction_disc_deg": tr.phases["friction_disc"][:, h].tolist(),
                "work_friction_pin": tr.totals["friction_pin"].tolist(),
                "work_friction_disc": tr.totals["friction_disc"].tolist(),
                "instability_edges": [{"normal_stiffness_per_length": x, "direction": d} for x, d in events[f]],
            }
            for f, tr in zip(freqs, tracks)
        ],
    }
    (out / "energy_kn.json").write_text(json.dumps(report, indent=2))
    step = (kns[1] - kns[0]) / 2e9
    for f in freqs:
        for x, d in events[f]:
            print(
                f"mode from {f:g} Hz: {'unstable' if d > 0 else 'stable'} above k_n = {x / 1e9:.4f} "
                f"+- {step:.4f} GN/m^2"
            )
    print(f"results in {out}")
    return 0


def cmd_energy(args) -> int:
    """``brakesqueal energy FILE --frequency F --out DIR``: the work per cycle of the friction
    forces on one mode tracked over mu, and where the net work changes sign (thesis Sec. 4.4.2,
    Figs. 4.20-4.21); with ``--kn`` the modes over the normal contact stiffness at a fixed mu
    (Figs. 4.17-4.18).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``file`` (scenario TOML), ``frequency`` (the mode's
        frequency at the first point [Hz]; with ``kn`` a comma list), ``mu`` (START:STOP:COUNT,
        with ``kn`` one value), ``kn`` (START:STOP:COUNT [N/m^2] or ''), ``out``.

    Returns
    -------
    int
        Exit status: 0.
    """
    import numpy as np

    from ..analysis.energy import LinearContactModel
    from ..analysis.energy_tracking import track_mode, work_sign_change
    from ..errors import ParameterError, check_positive
    from ..reports.energy_plots import plot_energy_track
    from ..scenario import load_scenario

    sc = load_scenario(args.file)
    out = Path(args.out)
    if args.kn:
        return _energy_kn(args, sc, LinearContactModel.from_system(sc.build_system()), out)
    mus = _range("--mu", args.mu)
    try:
        freq = check_positive("--frequency", float(args.frequency), "Hz")
    except ValueError:
        raise ParameterError("--frequency", args.frequency, "must be a frequency [Hz]") from None
    model = LinearContactModel.from_system(sc.build_system())
    track = track_mode(model, mus, frequency_hz=freq)
    crossings = work_sign_change(track)
    out.mkdir(parents=True, exist_ok=True)
    plot_energy_track(
        track,
        out / "energy.png",
        crossings=crossings,
        title=f"{sc.name}: mode near {freq:g} Hz (after thesis Fig. 4.20-4.21)",
    )
    report = {
        "scenario": sc.name,
        "frequency_hz_at_start": freq,
        "mu": track.mu.tolist(),
        "real_part_per_s": track.eigenvalue.real.tolist(),
        "frequency_hz": (np.abs(track.eigenvalue.imag) / (2 * np.pi)).tolist(),
        "net_work_per_cycle_J_per_J": track.net_work.tolist(),
        "work_sign_changes": [
            {"mu": c.mu, "direction": c.direction, "frequency_hz": abs(c.eigenvalue.imag) / (2 * np.pi)}
            for c in crossings
        ],
    }
    (out / "energy.json").write_text(json.dumps(report, indent=2))
    for c in crossings:
        kind = "feeds energy (unstable)" if c.direction > 0 else "dissipates (stable)"
        print(
            f"net work changes sign at mu = {c.mu:.6f} ({abs(c.eigenvalue.imag) / (2 * np.pi):.1f} Hz); "
            f"above it the mode {kind}"
        )
    if not crossings:
        print("the net work does not change sign over this range")
    print(f"results in {out}")
    return 0
