"""Pure-numerics components, no FMI (thesis Ch. 2-5): the rotating, optionally mistuned
modal disc (``disc``), the modal pin (``pin``), the line contact (``contact``) and friction
laws (``friction``), the rig drive (``drive``), the laser vibrometer (``ldv``), a stationary
subsystem (``subsystem``), and the co-simulation units the FMUs delegate to (``fmu_units``)."""

__all__ = ["contact", "disc", "drive", "fmu_units", "friction", "ldv", "pin", "subsystem"]
