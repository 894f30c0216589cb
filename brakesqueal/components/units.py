"""Old location of :mod:`brakesqueal.components.blocks` (moved, issue 17): an alias of that module, kept
until the last importers use the new path."""
import sys

from . import blocks as _moved

sys.modules[__name__] = _moved
