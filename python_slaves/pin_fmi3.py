"""FMU ``BrakePin``, FMI 3.0: the modal pin, the FMI 2.0 slave ``pin_fmu.BrakePin``
with its node and mode arrays as Float64 arrays (``_fmi3.py``); variables, numbers and checks
are the FMI 2.0 slave's."""

from __future__ import annotations

import _fmi3

_fmi3.drop_stale_modules("pin_fmu")
import pin_fmu  # noqa: E402 (after dropping stale cached modules)
from _fmi3 import Fmi3Slave  # noqa: E402


class BrakePin(Fmi3Slave):
    """BrakePin (FMI 3.0)."""

    inner_class = pin_fmu.BrakePin
