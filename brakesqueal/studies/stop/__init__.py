"""Braking stops in a quarter vehicle (``brakesqueal stop``, ``disc-brake-stop``): the
pin-on-disc brake FMU and the vehicle FMU under a fixed-step master (``run``), and the same for
the disc brake (``disc_brake``)."""

__all__ = ["disc_brake", "run"]
