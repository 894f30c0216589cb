"""Old location of :mod:`brakesqueal.studies.runner` (moved, issue 17): an alias of that module, kept
until the last importers use the new path."""
import sys

from .studies import runner as _moved

sys.modules[__name__] = _moved
