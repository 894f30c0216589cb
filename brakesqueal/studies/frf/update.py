"""``brakesqueal update FILE --out DIR``: the disc's (2,0)/(3,0) stiffness and a power-law
contact in the static load identified from thesis Table 7.1 alone (Sec. 7.3;
:mod:`brakesqueal.analysis.updating_law`), from the scenario's ``[updating]`` table
(``scenarios/README.md``, "[updating]"). Writes updating.json and fig7_11_12_law.png.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass

from ..._io import atomic_folder, json_default
from ...errors import ParameterError, check_choice, check_positive
from ...scenario import Scenario, parse_section

__all__ = ["UpdatingSpec", "parse_updating", "cmd_update"]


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


def parse_updating(sc: Scenario) -> UpdatingSpec:
    """The scenario's ``[updating]`` table, validated.

    Parameters
    ----------
    sc : Scenario
        The scenario with its ``[updating]`` table.

    Returns
    -------
    UpdatingSpec

    Raises
    ------
    ParameterError
        An unknown key, a bad value, or a start value of a parameter the law does not have.
    """
    from ...analysis.updating_law import DAMPING_START, STIFFNESS_START

    spec = parse_section(
        "updating", UpdatingSpec, dict(sc.updating), {"stiffness_start": _start, "damping_start": _start}
    )
    check_choice("updating.kind", spec.kind, ("table7_1",))
    check_positive("updating.reference_load", spec.reference_load, "N")
    check_positive("updating.passes", spec.passes)
    for key, given, allowed in (
        ("stiffness_start", spec.stiffness_start, STIFFNESS_START),
        ("damping_start", spec.damping_start, DAMPING_START),
    ):
        bad = sorted(set(given) - set(allowed))
        if bad:
            raise ParameterError(f"updating.{key}.{bad[0]}", given[bad[0]], "allowed: " + ", ".join(allowed))
    return spec


def _print_updating(st1, st2, table: list[dict]) -> None:
    """The headline lines of ``brakesqueal update``: both fits, then the law per load."""
    for name, res in (("stiffness", st1), ("damping", st2)):
        print(
            f"{name}: "
            + ", ".join(f"{k} = {v:.4g} +- {res.std[k]:.2g}" for k, v in res.parameters.items())
            + f"; chi2 {res.cost:.3g} (dof {res.extra['degrees_of_freedom']})"
        )
    for r in table:
        print(
            f"{r['static_load_N']:5.1f} N: k_n {r['kn_N_per_m2'] / 1e9:.3f} k_t {r['kt_N_per_m2'] / 1e9:.3f} GN/m^2, "
            f"c_n {r['cn_Ns_per_m2'] / 1e3:.2f} c_t {r['ct_Ns_per_m2'] / 1e3:.2f} kNs/m^2; "
            f"f20 {r['f20_model_hz']:.1f}"
            f"/{r['f20_measured_hz']:.1f} f30 {r['f30_model_hz']:.1f}/{r['f30_measured_hz']:.1f} Hz"
        )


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
    spec = parse_updating(sc)
    model = UpdatingModel(sc.build_system(), e_ref=spec.youngs_modulus_reference)
    st1, st2, table = identify_contact_law(
        model,
        TABLE_7_1,
        reference_load=spec.reference_load,
        stiffness_start={**STIFFNESS_START, **spec.stiffness_start},
        damping_start={**DAMPING_START, **spec.damping_start},
        sigma_frequency=spec.sigma_frequency,
        sigma_damping=spec.sigma_damping,
        passes=spec.passes,
    )
    with atomic_folder(args.out) as tmp:
        report = {
            "scenario": sc.name,
            "source": "thesis Table 7.1 (Sec. 7.3)",
            "thesis_ranges": THESIS_RANGES,
            "reference_load_N": spec.reference_load,
            "passes": spec.passes,
            "stiffness": st1.as_dict(),
            "damping": st2.as_dict(),
            "per_load": table,
        }
        (tmp / "updating.json").write_text(json.dumps(report, indent=2, default=json_default))
        plot_contact_law(
            tmp / "fig7_11_12_law.png",
            table,
            THESIS_RANGES,
            title=f"{sc.name}: disc (2,0)/(3,0) stiffness and power-law contact from Table 7.1 alone",
        )
    _print_updating(st1, st2, table)
    print(f"results in {args.out}")
    return 0
