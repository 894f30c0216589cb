"""Scenarios: one study's settings (:class:`Scenario`), read from TOML and validated against
the components' parameter tables (brakesqueal.schema).

Layer: above assembly (it builds the models), below cosim and studies (which take a
Scenario for their settings); analysis works on models, never on a Scenario.
"""

from .parse import check_value, load_scenario, parse_scenario, parse_section, read_toml
from .spec import (
    DISC_MODELS,
    PIN_MODELS,
    SECTIONS,
    ContactSpec,
    DiscSpec,
    DriveSpec,
    LoadSpec,
    MistuningSpec,
    PinSpec,
    Scenario,
    SimulationSpec,
    SubsystemSpec,
)

__all__ = [
    "Scenario",
    "DiscSpec",
    "PinSpec",
    "ContactSpec",
    "LoadSpec",
    "DriveSpec",
    "SimulationSpec",
    "SubsystemSpec",
    "MistuningSpec",
    "SECTIONS",
    "DISC_MODELS",
    "PIN_MODELS",
    "read_toml",
    "load_scenario",
    "parse_scenario",
    "check_value",
    "parse_section",
]
