"""Default parameter values, read from the class or function that declares them.

Each default is declared once, by the component that owns the quantity (e.g.
``ContactLine.radius``, ``AnnularPlate.youngs_modulus``); the scenario specs and the FMU
start values read it from there with :func:`defaults_of`.
"""

from __future__ import annotations

import dataclasses
import inspect
from typing import Any

__all__ = ["defaults_of"]


def defaults_of(obj) -> dict[str, Any]:
    """Defaults of a dataclass's fields (``default_factory`` called) or of a callable's
    parameters; names without a default are left out.

    Parameters
    ----------
    obj : dataclass type or instance, or callable
        The class or function that declares the defaults (e.g. ``ContactLine``).

    Returns
    -------
    dict
        Field or parameter name -> its default value (in the unit the declaring component
        states for it).
    """
    if dataclasses.is_dataclass(obj):
        out = {}
        for f in dataclasses.fields(obj):
            if f.default is not dataclasses.MISSING:
                out[f.name] = f.default
            elif f.default_factory is not dataclasses.MISSING:
                out[f.name] = f.default_factory()
        return out
    return {
        k: p.default for k, p in inspect.signature(obj).parameters.items() if p.default is not inspect.Parameter.empty
    }
