"""``python -m brakesqueal.cli``: the command line (:func:`brakesqueal.cli.main`)."""

import sys

from . import main

sys.exit(main())
