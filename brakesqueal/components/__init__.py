"""Pure-numerics components, no FMI (thesis Ch. 2-5): the rotating, optionally mistuned
modal disc (``disc``), the modal pin (``pin``), the line contact (``contact``) and friction
laws (``friction``), the rig drive (``drive``), the laser vibrometer (``ldv``), a stationary
subsystem (``subsystem``), and the co-simulation blocks the FMUs delegate to (``blocks``)."""

__all__ = ["blocks", "contact", "disc", "drive", "friction", "ldv", "pin", "subsystem"]
