"""FMU ``LaserVibrometer``, FMI 3.0: the scanning laser vibrometer, the FMI 2.0 slave ``ldv_fmu.LaserVibrometer``
with its node and mode arrays as Float64 arrays (``_fmi3.py``); variables, numbers and checks
are the FMI 2.0 slave's."""

from __future__ import annotations

import _fmi3

_fmi3.drop_stale_modules("ldv_fmu")
import ldv_fmu  # noqa: E402 (after dropping stale cached modules)
from _fmi3 import Fmi3Slave  # noqa: E402


class LaserVibrometer(Fmi3Slave):
    """LaserVibrometer (FMI 3.0)."""

    inner_class = ldv_fmu.LaserVibrometer
