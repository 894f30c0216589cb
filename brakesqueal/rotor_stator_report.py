"""Old location of :mod:`brakesqueal.reports.rotor_stator` (moved, issue 17): an alias of that module, kept
until the last importers use the new path."""
import sys

from .reports import rotor_stator as _moved

sys.modules[__name__] = _moved
