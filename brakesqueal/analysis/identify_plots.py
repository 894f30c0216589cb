"""Old location of :mod:`brakesqueal.reports.identify_plots` (moved, issue 17): an alias of that module, kept
until the last importers use the new path."""
import sys

from ..reports import identify_plots as _moved

sys.modules[__name__] = _moved
