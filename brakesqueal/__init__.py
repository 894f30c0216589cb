"""brakesqueal: the pin-on-disc brake-squeal models of the thesis as reusable components.

Layers (imports point down only; ``tests/test_layering.py``): ``modal``, ``fe`` (plate,
beam, 3D FE, modal data, UFF) < ``components`` (disc, pin, contact, friction, drive, LDV,
co-simulation blocks) < ``assembly`` (pin-on-disc ODE, linear graph, export) < ``analysis``
(CEA, maps, tracking, energy, identification, signals, ODS) and ``cosim`` (FMUs, master,
SSP) < ``reports`` (figures) < ``studies`` (scenario files, runners, parameter studies) <
``cli``. The root holds only shared helpers (errors, I/O).
"""

__version__ = "0.1.0"
__all__ = ["__version__"]
