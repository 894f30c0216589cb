"""brakesqueal: the pin-on-disc brake-squeal models of the thesis as reusable components.

Layers (imports point down only; ``tests/test_layering.py``): ``modal``, ``fe`` (plate,
beam, 3D FE, modal data, UFF) < ``components`` (disc, pin, contact, friction, drive, LDV,
co-simulation units) < ``assembly`` (pin-on-disc ODE, linear graph, export) < ``analysis``
(CEA, maps, tracking, energy, identification, signals, ODS) and ``cosim`` (FMUs, master,
SSP) < ``reports`` (figures) < ``studies`` (scenario files, runners, parameter studies) <
``cli``. The root holds only shared helpers (errors, I/O, the parameter schema).


Scripting API (lazy: a name's module is imported on first use, so ``import brakesqueal``
and the CLI's ``--help`` stay light; examples in ``docs/scripting.md``):

load_scenario(path)
    A scenario file, validated (:class:`~brakesqueal.scenario.Scenario`).
parse_scenario(data, base_dir=".")
    The same from a dict (a parsed TOML document).
with_keys(scenario, changes)
    A copy with some dotted keys changed, validated again.
build_model(scenario)
    The pin-on-disc model (disc, pin, contact, load, drive; thesis eq. 5.3).
run(scenario, out_dir)
    Time integration of the nonlinear model, results written (``brakesqueal run``).
cea(scenario, mu=None)
    Complex eigenvalue analysis of the linearised model (``brakesqueal cea``).
sweep(path, out_dir)
    A sweep file run point by point (``brakesqueal sweep``).
export_modal_data(scenario, out_dir)
    The disc's and pin's modes as UFF files (``brakesqueal export-modes``).
build_fmus(fmu_dir=None)
    The FMI 2.0 co-simulation FMUs (``brakesqueal build-fmus``).
ParameterError
    What every refused input raises: names the key, its value and the valid range.
"""

from typing import Any

__version__ = "0.1.0"

# public name -> module that defines it
_API = {
    "Scenario": "brakesqueal.scenario",
    "load_scenario": "brakesqueal.scenario",
    "parse_scenario": "brakesqueal.scenario",
    "with_keys": "brakesqueal.studies.scripting",
    "build_model": "brakesqueal.studies.scripting",
    "run": "brakesqueal.studies.scripting",
    "cea": "brakesqueal.studies.scripting",
    "sweep": "brakesqueal.studies.scripting",
    "export_modal_data": "brakesqueal.studies.scripting",
    "build_fmus": "brakesqueal.studies.scripting",
    "ParameterError": "brakesqueal.errors",
}
__all__ = ["__version__", *_API]


def __getattr__(name: str) -> Any:
    """Import a public name's module on first use (PEP 562)."""
    if name not in _API:
        raise AttributeError(f"module 'brakesqueal' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(_API[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_API))
