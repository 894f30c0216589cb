"""The scenario checks that need more than one key or section.

Each key's own type and range come from its parameter table (brakesqueal.schema, checked
by :func:`~brakesqueal.scenario.parse.parse_section`). Here: the memory estimate of a run's
output before it is allocated, and the static support of a whole pin-on-disc system. Every
refusal is the one-line :class:`~brakesqueal.errors.ParameterError` naming key, value and range.
"""

from __future__ import annotations

from ..errors import ParameterError, check_memory

__all__ = ["BYTES_PER_SAMPLE", "check_scenario_ranges", "check_static_support"]

# output of a run per sample: time, q and q' of every mode and the contact channels; 200 doubles
# is below the default model's (44 modes, 13 nodes), so the estimate errs low
BYTES_PER_SAMPLE = 8 * 200


def check_scenario_ranges(sc) -> None:
    """Refuse a :class:`~brakesqueal.scenario.spec.Scenario` whose run output would not fit in
    memory (simulation.stop_time x simulation.sample_rate samples).

    Parameters
    ----------
    sc : Scenario
        The scenario.
    """
    s = sc.simulation
    samples = s.stop_time * s.sample_rate + 1.0
    check_memory(
        "simulation.sample_rate",
        s.sample_rate,
        samples * BYTES_PER_SAMPLE,
        f"simulation.stop_time x simulation.sample_rate = {samples:.3g} output samples is too many",
    )


def check_static_support(sc) -> None:
    """Refuse a whole pin-on-disc system without static equilibrium: the pin slides freely on its
    carriage, so under a static load the contact needs normal stiffness (checked when the
    system is built; a contact alone, e.g. the FrictionInterface FMU, may have k_n = 0).

    Parameters
    ----------
    sc : Scenario
        The scenario.

    Raises
    ------
    ParameterError
        k_n = 0 under a static load > 0.
    """
    if sc.contact.normal_stiffness_per_length == 0.0 and sc.load.static_load > 0.0:
        raise ParameterError(
            "contact.normal_stiffness_per_length",
            sc.contact.normal_stiffness_per_length,
            f"must be > 0 N/m^2 under load.static_load = {sc.load.static_load:g} N (the pin "
            f"slides freely on its carriage: without contact stiffness there is no static "
            f"equilibrium)",
        )
