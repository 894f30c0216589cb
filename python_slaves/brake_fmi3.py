"""FMU ``PinOnDiscBrake``, FMI 3.0: the vehicle-level pin-on-disc brake, the FMI 2.0 slave ``brake_fmu.PinOnDiscBrake``
with its node and mode arrays as Float64 arrays (``_fmi3.py``); variables, numbers and checks
are the FMI 2.0 slave's."""

from __future__ import annotations

import _fmi3

_fmi3.drop_stale_modules("brake_fmu")
import brake_fmu  # noqa: E402 (after dropping stale cached modules)
from _fmi3 import Fmi3Slave  # noqa: E402


class PinOnDiscBrake(Fmi3Slave):
    """PinOnDiscBrake (FMI 3.0)."""

    inner_class = brake_fmu.PinOnDiscBrake
