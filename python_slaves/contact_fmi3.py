"""FMU ``FrictionInterface``, FMI 3.0: the line contact and friction law,
the FMI 2.0 slave ``contact_fmu.FrictionInterface``
with its node and mode arrays as Float64 arrays (``_fmi3.py``); variables, numbers and checks
are the FMI 2.0 slave's."""

from __future__ import annotations

import _fmi3

_fmi3.drop_stale_modules("contact_fmu")
import contact_fmu  # noqa: E402 (after dropping stale cached modules)
from _fmi3 import Fmi3Slave  # noqa: E402


class FrictionInterface(Fmi3Slave):
    """FrictionInterface (FMI 3.0)."""

    inner_class = contact_fmu.FrictionInterface
