"""FMU ``RigDrive``, FMI 3.0: the rig drive and static load, the FMI 2.0 slave ``drive_fmu.RigDrive``
with its node and mode arrays as Float64 arrays (``_fmi3.py``); variables, numbers and checks
are the FMI 2.0 slave's."""

from __future__ import annotations

import _fmi3

_fmi3.drop_stale_modules("drive_fmu")
import drive_fmu  # noqa: E402 (after dropping stale cached modules)
from _fmi3 import Fmi3Slave  # noqa: E402


class RigDrive(Fmi3Slave):
    """RigDrive (FMI 3.0)."""

    inner_class = drive_fmu.RigDrive
