"""Braking stops in a quarter vehicle (``brakesqueal stop``, ``disc-brake-stop``): the
``[vehicle]`` section (``spec``), the fixed-step master of a brake FMU and the vehicle FMU
(``pair``), the SSP package and the SSP masters (``ssp``), stop.csv and the summary
(``summary``), the pin-on-disc stop (``run``) and the disc brake's (``disc_brake``)."""

__all__ = ["disc_brake", "pair", "run", "spec", "ssp", "summary"]
