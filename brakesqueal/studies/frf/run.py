"""``brakesqueal frf FILE --out DIR``: FRFs of the linear model from the file's ``[frf]``
table, measured FRFs overlaid, natural-frequency comparison, modal parameter extraction
(thesis Ch. 7, Figs. 7.2, 7.4, 7.6, 7.7). Schema: ``scenarios/README.md``, "[frf]"."""
from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..._io import atomic_folder, json_default
from ...analysis.frf import QUANTITIES, FrfPoint, compute_frf, frequency_table, peak_frequencies
from ...analysis.modal_extraction import extract_modes
from ...errors import ParameterError, check_choice, check_nonnegative, check_positive
from ...modal.uff58 import FrfRecord, read_frf_csv, read_uff58, write_frf_csv, write_uff58
from ...reports.frf_plots import Curve, plot_frf, plot_stabilisation
from ...scenario import Scenario, parse_section

__all__ = ["FrfSpec", "PointSpec", "parse_frf", "run_frf", "read_measured", "system_at_load", "cmd_frf", "UpdatingSpec",
           "cmd_update"]


@dataclass(frozen=True)
class PointSpec:
    """One point of ``[frf] excitation`` / ``responses`` (see :class:`FrfPoint`)."""

    kind: str = "disc"
    radius: float = 0.0
    angle_deg: float = 0.0
    position: float = -1.0
    direction: str = "z"
    name: str = ""


@dataclass(frozen=True)
class FrfSpec:
    """A validated ``[frf]`` table (defaults: a disc point FRF at the contact radius)."""

    quantity: str = "mobility"
    f_min: float = 10.0
    f_max: float = 7000.0
    step: float = 1.0
    points_per_peak: int = 40
    disc: str = "rest"  # rest | rotating
    pin: str = "contact"  # contact | free
    friction_slope: bool = False
    excitation: tuple = ()
    responses: tuple = ()
    measured_file: str = ""
    extract: str = "none"  # none | model | measured
    extraction_bands: tuple = ()
    max_order: int = 40
    noise: float = 0.0
    loads: tuple = ()
    load_exponents: tuple = (0.0, 0.0, 0.0, 0.0)
    band: tuple = ()


def _points(key, value) -> tuple:
    items = [value] if isinstance(value, dict) else value
    if not isinstance(items, list) or not items:
        raise ParameterError(key, value, "must be a table or an array of tables {kind, radius, angle_deg, ...}")
    out = []
    for i, it in enumerate(items):
        spec = parse_section(f"{key}[{i}]", PointSpec, it)
        out.append(FrfPoint(**dataclasses.asdict(spec)))
    return tuple(out)


def _pair(key, v, lo=0.0):
    if len(v) != 2 or not all(isinstance(x, (int, float)) for x in v) or not lo <= v[0] < v[1]:
        raise ParameterError(key, list(v), f"must be [low, high] with {lo:g} <= low < high [Hz]")
    return tuple(float(x) for x in v)


def parse_frf(sc: Scenario) -> FrfSpec:
    """The scenario's ``[frf]`` table, validated; excitation defaults to the disc at the
    contact radius, theta = 0, responses to the same point (a point FRF).

    Parameters
    ----------
    sc : Scenario
        The scenario with its ``[frf]`` table.

    Returns
    -------
    FrfSpec

    Raises
    ------
    ParameterError
        An unknown key or a value out of range (frequencies in Hz, loads > 0 N).
    """
    table = dict(sc.frf)
    nested = {"excitation": _points, "responses": _points}
    spec = parse_section("frf", FrfSpec, table, nested)
    check_choice("frf.quantity", spec.quantity, tuple(QUANTITIES))
    check_choice("frf.disc", spec.disc, ("rest", "rotating"))
    check_choice("frf.pin", spec.pin, ("contact", "free"))
    check_choice("frf.extract", spec.extract, ("none", "model", "measured"))
    check_nonnegative("frf.f_min", spec.f_min, "Hz")
    check_positive("frf.step", spec.step, "Hz")
    check_positive("frf.max_order", spec.max_order)
    check_nonnegative("frf.noise", spec.noise)
    check_nonnegative("frf.points_per_peak", spec.points_per_peak)
    if spec.f_max <= spec.f_min:
        raise ParameterError("frf.f_max", spec.f_max, f"must exceed f_min = {spec.f_min:g} Hz")
    if spec.extract == "measured" and not spec.measured_file:
        raise ParameterError("frf.extract", spec.extract, "'measured' needs frf.measured_file")
    if len(spec.load_exponents) != 4:
        raise ParameterError("frf.load_exponents", list(spec.load_exponents),
                             "must be [p_kn, p_kt, p_cn, p_ct] (k(N) = k (N / N_load)^p)")
    for k, x in enumerate(spec.loads):
        if isinstance(x, bool) or not isinstance(x, (int, float)) or x <= 0:
            raise ParameterError(f"frf.loads[{k}]", x, "must be a static load > 0 [N]")
    kw = {}
    if spec.extraction_bands:
        kw["extraction_bands"] = tuple(_pair(f"frf.extraction_bands[{k}]", b if isinstance(b, list) else [b])
                                       for k, b in enumerate(spec.extraction_bands))
    if spec.band:
        kw["band"] = _pair("frf.band", spec.band)
    c = sc.contact
    if not spec.excitation:
        kw["excitation"] = (FrfPoint("disc", c.radius, 0.0, name="disc at contact radius"),)
    if not spec.responses:
        kw["responses"] = kw.get("excitation", spec.excitation)[:1]
    return dataclasses.replace(spec, **kw)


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
        c, normal_stiffness_per_length=c.normal_stiffness_per_length * s ** exponents[0],
        tangential_stiffness_per_length=c.tangential_stiffness_per_length * s ** exponents[1],
        normal_damping_per_length=c.normal_damping_per_length * s ** exponents[2],
        tangential_damping_per_length=c.tangential_damping_per_length * s ** exponents[3])
    return dataclasses.replace(sc, contact=contact, load=dataclasses.replace(sc.load, static_load=float(load))
                               ).build_system()


def read_measured(sc: Scenario, path: str) -> list[FrfRecord]:
    """Measured FRFs from UFF 58 (.uff, .unv) or CSV (.csv, quantity taken from the unit).

    Parameters
    ----------
    sc : Scenario
        The scenario (relative paths are resolved against its file).
    path : str
        A .uff / .unv or .csv file.

    Returns
    -------
    list of FrfRecord

    Raises
    ------
    ParameterError
        A CSV column in a unit other than m/N, m/(s N) or m/(s^2 N), or a bad file.
    """
    p = sc._path(path)
    if p.suffix.lower() == ".csv":
        f, cols, units = read_frf_csv(p)
        inv = {u: q for q, (_, u) in QUANTITIES.items()}
        out = []
        for label, v in cols.items():
            if units[label] not in inv:
                raise ParameterError("frf.measured_file", f"{label} [{units[label]}]",
                                     "unit must be " + ", ".join(u for _, u in QUANTITIES.values()))
            rsp, _, ref = label.partition(" / ")
            out.append(FrfRecord(f, v, inv[units[label]], rsp, ref or "?"))
        return out
    return read_uff58(p)


def _records(result, quantity):
    H = result.quantity(quantity)
    labels = [p.label for p in result.responses] + [p.label for p in result.excitations]
    nodes = {lab: k + 1 for k, lab in enumerate(dict.fromkeys(labels))}
    dirs = {"x": 1, "y": 2, "z": 3}
    out = []
    for j, e in enumerate(result.excitations):
        for i, r in enumerate(result.responses):
            out.append(FrfRecord(result.frequency_hz, H[i, j], quantity, r.label, e.label, nodes[r.label],
                                 dirs[r.direction], nodes[e.label], dirs[e.direction]))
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
        plot_stabilisation(tmp / f"stabilisation_{k + 1}.png", ex.diagram, f[sel], H[:, sel], ex.frequency_hz,
                           title=f"{title}, {band[0]:g}-{band[1]:g} Hz")
        modes += ex.table()
        errors.append(ex.reconstruction_error)
    for k, m in enumerate(modes):
        m["mode"] = k + 1
    return {"modes": modes, "reconstruction_error": errors, "bands_hz": [list(b) for b in bands],
            "method": "LSCF (z-domain, complex coefficients, 1/|H| weighting) + stabilisation + LSFD",
            "max_order": spec.max_order}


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
    kw = dict(step=spec.step, points_per_peak=spec.points_per_peak, contact=spec.pin == "contact",
              rotating=spec.disc == "rotating", friction_slope=spec.friction_slope)
    res = compute_frf(system, spec.excitation, spec.responses, spec.f_min, spec.f_max, **kw)
    unit = QUANTITIES[spec.quantity][1]
    fn, fd, zeta = res.modes_in_band()
    summary = {"scenario": sc.name, "configuration": res.configuration, "quantity": spec.quantity, "unit": unit,
               "points": len(res.frequency_hz), "unstable": res.unstable,
               "model_modes": [{"frequency_hz": float(a), "damped_frequency_hz": float(b),
                                "damping_pct_critical": float(100 * c)} for a, b, c in zip(fn, fd, zeta)]}
    measured = read_measured(sc, spec.measured_file) if spec.measured_file else []
    cfg = (f"disc {spec.disc}, pin {'in contact' if spec.pin == 'contact' else 'free'}, "
           f"N = {system.static_load:g} N, k_n = {sc.contact.normal_stiffness_per_length / 1e9:g} GN/m^2")
    H = res.quantity(spec.quantity)
    band = spec.band or (spec.f_min, spec.f_max)
    with atomic_folder(out) as tmp:
        recs = _records(res, spec.quantity)
        write_uff58(tmp / "frf.uff", recs, note=f"{sc.name}: {cfg}")
        write_frf_csv(tmp / "frf.csv", res.frequency_hz, {f"{r.response} / {r.reference}": r.values for r in recs},
                      unit)
        markers = [(float(f), "") for f in fn if band[0] <= f <= band[1]]
        for j, e in enumerate(res.excitations):
            curves = [Curve(res.frequency_hz, H[i, j], f"model: {r.label}") for i, r in enumerate(res.responses)]
            curves += [Curve(m.frequency_hz, m.values, f"measured: {m.response}", {"color": "tab:red", "lw": 0.8})
                       for m in measured if m.quantity == spec.quantity]
            plot_frf(tmp / f"frf_{j + 1}.png", curves, unit=unit, quantity=spec.quantity, band=band, markers=markers,
                     title=f"{sc.name}: {spec.quantity}, force at {e.label}\n{cfg}")
        if measured:
            table = []
            for m in measured:
                peaks = peak_frequencies(m.frequency_hz, m.values)
                peaks = peaks[(peaks >= band[0]) & (peaks <= band[1])]
                table.append({"response": m.response, "reference": m.reference,
                              "rows": frequency_table(fn, peaks)})
            summary["measured_vs_predicted"] = table
        if spec.extract != "none":
            bands = spec.extraction_bands or (band,)
            if spec.extract == "model":
                f_ex, H_ex, kind = res.frequency_hz, H.reshape(-1, H.shape[-1]), spec.quantity
            else:
                f_ex, kind = measured[0].frequency_hz, measured[0].quantity
                H_ex = np.vstack([m.values for m in measured if m.frequency_hz.shape == f_ex.shape])
            ex = _extraction(spec, f_ex, H_ex, kind, bands, tmp, f"{sc.name}: LSCF ({spec.extract} FRFs)")
            summary["extraction"] = dict(ex, source=spec.extract, noise=spec.noise)
            if spec.extract == "model":
                summary["extraction"]["vs_model"] = frequency_table(fn, [m["frequency_hz"] for m in ex["modes"]],
                                                                    0.01)
        if spec.loads:
            _load_family(sc, spec, kw, tmp, band, unit)
            summary["loads"] = list(spec.loads)
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2, default=json_default))
    return summary


def _load_family(sc, spec, kw, tmp, band, unit):
    """Figs. 7.6 / 7.7: the first FRF at each static load of ``frf.loads``."""
    curves = []
    cmap = __import__("matplotlib").colormaps["viridis"]
    for k, load in enumerate(spec.loads):
        s = system_at_load(sc, float(load), spec.load_exponents)
        r = compute_frf(s, spec.excitation[:1], spec.responses[:1], band[0], band[1], **kw)
        curves.append(Curve(r.frequency_hz, r.quantity(spec.quantity)[0, 0], f"{load:g} N",
                            {"color": cmap(k / max(len(spec.loads) - 1, 1))}))
    p = spec.load_exponents
    plot_frf(tmp / "frf_loads.png", curves, unit=unit, quantity=spec.quantity, band=band,
             title=f"{sc.name}: {spec.quantity} at static loads; k_n, k_t, c_n, c_t ~ N^({p[0]:g}, {p[1]:g}, "
                   f"{p[2]:g}, {p[3]:g})")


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
    print(f"{summary['points']} frequencies, {len(modes)} model modes in the band"
          + (" (UNSTABLE model: the FRF is not a measurable steady state)" if summary["unstable"] else ""))
    for t in summary.get("measured_vs_predicted", []):
        for r in t["rows"]:
            pred = "-" if r["predicted_hz"] is None else f"{r['predicted_hz']:.1f} Hz ({r['difference_pct']:+.2f} %)"
            print(f"measured {t['response']}: {r['measured_hz']:.1f} Hz  predicted {pred}")
    for m in summary.get("extraction", {}).get("modes", []):
        print(f"extracted mode {m['mode']}: {m['frequency_hz']:.2f} Hz, zeta {m['damping_pct_critical']:.3f} %, "
              f"eta {m['loss_factor']:.4f}")
    print(f"results in {args.out}")
    return 0


@dataclass(frozen=True)
class UpdatingSpec:
    """``[updating]``: ``kind = "table7_1"`` (the disc's (2,0)/(3,0) stiffness and a power
    law in the static load from Table 7.1 alone, :mod:`brakesqueal.analysis.updating_law`)."""

    kind: str = "table7_1"
    reference_load: float = 98.0
    youngs_modulus_reference: float = 200e9
    sigma_frequency: float = 1e-3
    sigma_damping: float = 0.05
    passes: int = 2
    stiffness_start: dict = dataclasses.field(default_factory=dict)
    damping_start: dict = dataclasses.field(default_factory=dict)


def _start(key, value):
    if not isinstance(value, dict):
        raise ParameterError(key, value, "must be a table {name = start value}")
    for k, v in value.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
            raise ParameterError(f"{key}.{k}", v, "must be a number > 0")
    return {k: float(v) for k, v in value.items()}


def cmd_update(args) -> int:
    """CLI handler of ``brakesqueal update FILE --out DIR`` (``[updating]``).

    Parameters
    ----------
    args : argparse.Namespace
        ``file`` and ``out``.

    Returns
    -------
    int
        Exit status 0.

    Raises
    ------
    ParameterError
        A bad ``[updating]`` table.
    """
    from ...analysis.identify import TABLE_7_1, THESIS_RANGES
    from ...analysis.updating import UpdatingModel
    from ...analysis.updating_law import DAMPING_START, STIFFNESS_START, identify_contact_law
    from ...reports.frf_plots import plot_contact_law
    from ...scenario import load_scenario
    sc = load_scenario(args.file)
    spec = parse_section("updating", UpdatingSpec, dict(sc.updating),
                         {"stiffness_start": _start, "damping_start": _start})
    check_choice("updating.kind", spec.kind, ("table7_1",))
    check_positive("updating.reference_load", spec.reference_load, "N")
    check_positive("updating.passes", spec.passes)
    for key, given, allowed in (("stiffness_start", spec.stiffness_start, STIFFNESS_START),
                                ("damping_start", spec.damping_start, DAMPING_START)):
        bad = sorted(set(given) - set(allowed))
        if bad:
            raise ParameterError(f"updating.{key}.{bad[0]}", given[bad[0]], "allowed: " + ", ".join(allowed))
    model = UpdatingModel(sc.build_system(), e_ref=spec.youngs_modulus_reference)
    st1, st2, table = identify_contact_law(
        model, TABLE_7_1, reference_load=spec.reference_load,
        stiffness_start={**STIFFNESS_START, **spec.stiffness_start},
        damping_start={**DAMPING_START, **spec.damping_start},
        sigma_frequency=spec.sigma_frequency, sigma_damping=spec.sigma_damping, passes=spec.passes)
    with atomic_folder(args.out) as tmp:
        report = {"scenario": sc.name, "source": "thesis Table 7.1 (Sec. 7.3)", "thesis_ranges": THESIS_RANGES,
                  "reference_load_N": spec.reference_load, "passes": spec.passes, "stiffness": st1.as_dict(),
                  "damping": st2.as_dict(), "per_load": table}
        (tmp / "updating.json").write_text(json.dumps(report, indent=2, default=json_default))
        plot_contact_law(tmp / "fig7_11_12_law.png", table, THESIS_RANGES,
                         title=f"{sc.name}: disc (2,0)/(3,0) stiffness and power-law contact from Table 7.1 alone")
    for name, res in (("stiffness", st1), ("damping", st2)):
        print(f"{name}: " + ", ".join(f"{k} = {v:.4g} +- {res.std[k]:.2g}" for k, v in res.parameters.items())
              + f"; chi2 {res.cost:.3g} (dof {res.extra['degrees_of_freedom']})")
    for r in table:
        print(f"{r['static_load_N']:5.1f} N: k_n {r['kn_N_per_m2'] / 1e9:.3f} k_t {r['kt_N_per_m2'] / 1e9:.3f} GN/m^2, "
              f"c_n {r['cn_Ns_per_m2'] / 1e3:.2f} c_t {r['ct_Ns_per_m2'] / 1e3:.2f} kNs/m^2; "
              f"f20 {r['f20_model_hz']:.1f}"
              f"/{r['f20_measured_hz']:.1f} f30 {r['f30_model_hz']:.1f}/{r['f30_measured_hz']:.1f} Hz")
    print(f"results in {args.out}")
    return 0
