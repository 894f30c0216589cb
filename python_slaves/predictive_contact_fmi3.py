"""FMU ``PredictiveFrictionInterface``, FMI 3.0: the predictive line contact,
the FMI 2.0 slave ``predictive_contact_fmu.PredictiveFrictionInterface``
with its node and mode arrays as Float64 arrays (``_fmi3.py``); variables, numbers and checks
are the FMI 2.0 slave's."""

from __future__ import annotations

import _fmi3

_fmi3.drop_stale_modules("predictive_contact_fmu")
import predictive_contact_fmu  # noqa: E402 (after dropping stale cached modules)
from _fmi3 import Fmi3Slave  # noqa: E402


class PredictiveFrictionInterface(Fmi3Slave):
    """PredictiveFrictionInterface (FMI 3.0)."""

    inner_class = predictive_contact_fmu.PredictiveFrictionInterface
