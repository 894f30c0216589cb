"""Old location of :mod:`brakesqueal.studies.fe_report` (moved, issue 17): an alias of that module, kept
until the last importers use the new path."""
import sys

from ..studies import fe_report as _moved

sys.modules[__name__] = _moved
