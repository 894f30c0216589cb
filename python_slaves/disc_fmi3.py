"""FMU ``BrakeDisc``, FMI 3.0: the rotating modal disc, the FMI 2.0 slave ``disc_fmu.BrakeDisc``
with its node and mode arrays as Float64 arrays (``_fmi3.py``); variables, numbers and checks
are the FMI 2.0 slave's."""

from __future__ import annotations

import _fmi3

_fmi3.drop_stale_modules("disc_fmu")
import disc_fmu  # noqa: E402 (after dropping stale cached modules)
from _fmi3 import Fmi3Slave  # noqa: E402


class BrakeDisc(Fmi3Slave):
    """BrakeDisc (FMI 3.0)."""

    inner_class = disc_fmu.BrakeDisc
