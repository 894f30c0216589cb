"""Old location of :mod:`brakesqueal.reports.energy_plots` (moved, issue 17): an alias of that module, kept
until the last importers use the new path."""
import sys

from ..reports import energy_plots as _moved

sys.modules[__name__] = _moved
