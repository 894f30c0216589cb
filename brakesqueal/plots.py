"""Old location of :mod:`brakesqueal.reports.plots` (moved, issue 17): an alias of that module, kept
until the last importers use the new path."""
import sys

from .reports import plots as _moved

sys.modules[__name__] = _moved
