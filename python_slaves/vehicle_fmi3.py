"""FMU ``BrakeVehicle``, FMI 3.0: the braking quarter vehicle, the FMI 2.0 slave ``vehicle_fmu.BrakeVehicle``
with its node and mode arrays as Float64 arrays (``_fmi3.py``); variables, numbers and checks
are the FMI 2.0 slave's."""

from __future__ import annotations

import _fmi3

_fmi3.drop_stale_modules("vehicle_fmu")
import vehicle_fmu  # noqa: E402 (after dropping stale cached modules)
from _fmi3 import Fmi3Slave  # noqa: E402


class BrakeVehicle(Fmi3Slave):
    """BrakeVehicle (FMI 3.0)."""

    inner_class = vehicle_fmu.BrakeVehicle
