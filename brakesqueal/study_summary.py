"""Old location of :mod:`brakesqueal.studies.study_summary` (moved, issue 17): an alias of that module, kept
until the last importers use the new path."""
import sys

from .studies import study_summary as _moved

sys.modules[__name__] = _moved
