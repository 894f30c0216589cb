"""``brakesqueal frf FILE --out DIR``: FRFs of the linear model from the file's ``[frf]``
table, measured FRFs overlaid, natural-frequency comparison, modal parameter extraction
(thesis Ch. 7, Figs. 7.2, 7.4, 7.6, 7.7). Schema: ``scenarios/README.md``, "[frf]", read by
:mod:`.spec` (whose names are importable from here as well); ``brakesqueal update``:
:mod:`.update`."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

from ..._io import atomic_folder, json_default
from ...analysis.frf import QUANTITIES, compute_frf, frequency_table, peak_frequencies
from ...analysis.modal_extraction import extract_modes
from ...errors import ParameterError
from ...modal.uff58 import FrfRecord, write_frf_csv, write_uff58
from ...reports.frf_plots import Curve, plot_frf, plot_stabilisation
from ...scenario import Scenario
from .spec import FrfSpec, PointSpec, parse_frf, read_measured

__all__ = ["FrfSpec", "PointSpec", "parse_frf", "run_frf", "read_measured", "system_at_load", "cmd_frf"]


def system_at_load(sc: Scenario, load: float, exponents=(0.0, 0.0, 0.0, 0.0)):
    """The scenario's system at static load ``load`` [N] with the contact law
    x(N) = x_file (N / N_file)^p for (k_n, k_t, c_n, c_t) and exponents p.

    Parameters
    ----------
    sc : Scenario
        The scenario (its static load [N] is the law's reference, > 0).
    load : float
        Static load [N].
    exponents : sequence of 4 float
        Law exponents p of (k_n, k_t, c_n, c_t).

    Returns
    -------
    PinOnDisc

    Raises
    ------
    ParameterError
        The scenario's static load is not > 0.
    """
    c, ref = sc.contact, sc.load.static_load
    if ref <= 0:
        raise ParameterError("load.static_load", ref, "must be > 0 N as the reference of frf.loads")
    s = load / ref
    contact = dataclasses.replace(
        c,
        normal_stiffness_per_length=c.normal_stiffness_per_length * s ** exponents[0],
        tangential_stiffness_per_length=c.tangential_stiffness_per_length * s ** exponents[1],
        normal_damping_per_length=c.normal_damping_per_length * s ** exponents[2],
        tangential_damping_per_length=c.tangential_damping_per_length * s ** exponents[3],
    )
    return dataclasses.replace(
        sc, contact=contact, load=dataclasses.replace(sc.load, static_load=float(load))
    ).build_system()


def _records(result, quantity):
    H = result.quantity(quantity)
    labels = [p.label for p in result.responses] + [p.label for p in result.excitations]
    nodes = {lab: k + 1 for k, lab in enumerate(dict.fromkeys(labels))}
    dirs = {"x": 1, "y": 2, "z": 3}
    out = []
    for j, e in enumerate(result.excitations):
        for i, r in enumerate(result.responses):
            out.append(
                FrfRecord(
                    result.frequency_hz,
                    H[i, j],
                    quantity,
                    r.label,
                    e.label,
                    nodes[r.label],
                    dirs[r.direction],
                    nodes[e.label],
                    dirs[e.direction],
                )
            )
    return out


def _extraction(spec, f, H, kind, bands, tmp, title):
    """LSCF + LSFD in each band (optionally on FRFs with relative noise ``frf.noise``)."""
    rng = np.random.default_rng(0)
    if spec.noise > 0:
        H = H * (1 + spec.noise * (rng.standard_normal(H.shape) + 1j * rng.standard_normal(H.shape)) / np.sqrt(2))
    modes, errors = [], []
    for k, band in enumerate(bands):
        ex = extract_modes(f, H, kind, band=band, max_order=spec.max_order)
        sel = (f >= band[0]) & (f <= band[1])
        plot_stabilisation(
            tmp / f"stabilisation_{k + 1}.png",
            ex.diagram,
            f[sel],
            H[:, sel],
            ex.frequency_hz,
            title=f"{title}, {band[0]:g}-{band[1]:g} Hz",
        )
        modes += ex.table()
        errors.append(ex.reconstruction_error)
    for k, m in enumerate(modes):
        m["mode"] = k + 1
    return {
        "modes": modes,
        "reconstruction_error": errors,
        "bands_hz": [list(b) for b in bands],
        "method": "LSCF (z-domain, complex coefficients, 1/|H| weighting) + stabilisation + LSFD",
        "max_order": spec.max_order,
    }


def run_frf(sc: Scenario, out: str | Path) -> dict:
    """Compute, write and plot; returns the summary (also ``summary.json``).

    Parameters
    ----------
    sc : Scenario
        The scenario with its ``[frf]`` table.
    out : str or Path
        The results folder (replaced atomically).

    Returns
    -------
    dict
        The summary: configuration, model modes (frequencies [Hz], damping [% critical]) and,
        as configured, measured vs predicted, extraction and loads.
    """
    spec = parse_frf(sc)
    system = sc.build_system()
    kw = dict(
        step=spec.step,
        points_per_peak=spec.points_per_peak,
        contact=spec.pin == "contact",
        rotating=spec.disc == "rotating",
        friction_slope=spec.friction_slope,
    )
    res = compute_frf(system, spec.excitation, spec.responses, spec.f_min, spec.f_max, **kw)
    unit = QUANTITIES[spec.quantity][1]
    fn, fd, zeta = res.modes_in_band()
    summary = {
        "scenario": sc.name,
        "configuration": res.configuration,
        "quantity": spec.quantity,
        "unit": unit,
        "points": len(res.frequency_hz),
        "unstable": res.unstable,
        "model_modes": [
            {"frequency_hz": float(a), "damped_frequency_hz": float(b), "damping_pct_critical": float(100 * c)}
            for a, b, c in zip(fn, fd, zeta)
        ],
    }
    measured = read_measured(sc, spec.measured_file) if spec.measured_file else []
    cfg = (
        f"disc {spec.disc}, pin {'in contact' if spec.pin == 'contact' else 'free'}, "
        f"N = {system.static_load:g} N, k_n = {sc.contact.normal_stiffness_per_length / 1e9:g} GN/m^2"
    )
    band = spec.band or (spec.f_min, spec.f_max)
    with atomic_folder(out) as tmp:
        _write_model_frfs(tmp, sc, spec, res, measured, cfg, band, fn)
        if measured:
            summary["measured_vs_predicted"] = _measured_vs_predicted(measured, fn, band)
        if spec.extract != "none":
            summary["extraction"] = _extraction_summary(spec, res, measured, band, fn, tmp, sc.name)
        if spec.loads:
            _load_family(sc, spec, kw, tmp, band, unit)
            summary["loads"] = list(spec.loads)
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2, default=json_default))
    return summary


def _write_model_frfs(
    tmp: Path, sc: Scenario, spec: FrfSpec, res, measured: list, cfg: str, band: tuple, fn: np.ndarray
) -> None:
    """frf.uff and frf.csv (the model's FRFs), and one figure per excitation: the model's FRFs,
    the measured ones of the same quantity overlaid, the model's natural frequencies marked."""
    unit = QUANTITIES[spec.quantity][1]
    H = res.quantity(spec.quantity)
    recs = _records(res, spec.quantity)
    write_uff58(tmp / "frf.uff", recs, note=f"{sc.name}: {cfg}")
    write_frf_csv(tmp / "frf.csv", res.frequency_hz, {f"{r.response} / {r.reference}": r.values for r in recs}, unit)
    markers = [(float(f), "") for f in fn if band[0] <= f <= band[1]]
    for j, e in enumerate(res.excitations):
        curves = [Curve(res.frequency_hz, H[i, j], f"model: {r.label}") for i, r in enumerate(res.responses)]
        curves += [
            Curve(m.frequency_hz, m.values, f"measured: {m.response}", {"color": "tab:red", "lw": 0.8})
            for m in measured
            if m.quantity == spec.quantity
        ]
        plot_frf(
            tmp / f"frf_{j + 1}.png",
            curves,
            unit=unit,
            quantity=spec.quantity,
            band=band,
            markers=markers,
            title=f"{sc.name}: {spec.quantity}, force at {e.label}\n{cfg}",
        )


def _measured_vs_predicted(measured: list, fn: np.ndarray, band: tuple) -> list[dict]:
    """Per measured FRF: its peaks in the band against the model's natural frequencies."""
    table = []
    for m in measured:
        peaks = peak_frequencies(m.frequency_hz, m.values)
        peaks = peaks[(peaks >= band[0]) & (peaks <= band[1])]
        table.append({"response": m.response, "reference": m.reference, "rows": frequency_table(fn, peaks)})
    return table


def _extraction_summary(spec: FrfSpec, res, measured: list, band: tuple, fn: np.ndarray, tmp: Path, name: str) -> dict:
    """Modal parameters extracted from the model's or the measured FRFs (``frf.extract``), with
    the stabilisation diagrams; for the model's, the comparison with its natural frequencies."""
    bands = spec.extraction_bands or (band,)
    if spec.extract == "model":
        H = res.quantity(spec.quantity)
        f_ex, H_ex, kind = res.frequency_hz, H.reshape(-1, H.shape[-1]), spec.quantity
    else:
        f_ex, kind = measured[0].frequency_hz, measured[0].quantity
        H_ex = np.vstack([m.values for m in measured if m.frequency_hz.shape == f_ex.shape])
    ex = _extraction(spec, f_ex, H_ex, kind, bands, tmp, f"{name}: LSCF ({spec.extract} FRFs)")
    out = dict(ex, source=spec.extract, noise=spec.noise)
    if spec.extract == "model":
        out["vs_model"] = frequency_table(fn, [m["frequency_hz"] for m in ex["modes"]], 0.01)
    return out


def _load_family(sc, spec, kw, tmp, band, unit):
    """Figs. 7.6 / 7.7: the first FRF at each static load of ``frf.loads``."""
    curves = []
    cmap = __import__("matplotlib").colormaps["viridis"]
    for k, load in enumerate(spec.loads):
        s = system_at_load(sc, float(load), spec.load_exponents)
        r = compute_frf(s, spec.excitation[:1], spec.responses[:1], band[0], band[1], **kw)
        curves.append(
            Curve(
                r.frequency_hz,
                r.quantity(spec.quantity)[0, 0],
                f"{load:g} N",
                {"color": cmap(k / max(len(spec.loads) - 1, 1))},
            )
        )
    p = spec.load_exponents
    plot_frf(
        tmp / "frf_loads.png",
        curves,
        unit=unit,
        quantity=spec.quantity,
        band=band,
        title=f"{sc.name}: {spec.quantity} at static loads; k_n, k_t, c_n, c_t ~ N^({p[0]:g}, {p[1]:g}, "
        f"{p[2]:g}, {p[3]:g})",
    )


def cmd_frf(args) -> int:
    """CLI handler of ``brakesqueal frf FILE --out DIR``.

    Parameters
    ----------
    args : argparse.Namespace
        ``file`` and ``out``.

    Returns
    -------
    int
        Exit status 0.
    """
    from ...scenario import load_scenario

    summary = run_frf(load_scenario(args.file), args.out)
    modes = summary["model_modes"]
    print(
        f"{summary['points']} frequencies, {len(modes)} model modes in the band"
        + (" (UNSTABLE model: the FRF is not a measurable steady state)" if summary["unstable"] else "")
    )
    for t in summary.get("measured_vs_predicted", []):
        for r in t["rows"]:
            pred = "-" if r["predicted_hz"] is None else f"{r['predicted_hz']:.1f} Hz ({r['difference_pct']:+.2f} %)"
            print(f"measured {t['response']}: {r['measured_hz']:.1f} Hz  predicted {pred}")
    for m in summary.get("extraction", {}).get("modes", []):
        print(
            f"extracted mode {m['mode']}: {m['frequency_hz']:.2f} Hz, zeta {m['damping_pct_critical']:.3f} %, "
            f"eta {m['loss_factor']:.4f}"
        )
    print(f"results in {args.out}")
    return 0
