"""Connected components: the pin-on-disc system (``pin_on_disc``, eqs. 4.18 and 5.3), its
monolithic time integration (``monolithic``, ``exponential_run``, ``stepper``, ``kernel``, ``results``),
the linear state space of the connected system (``linear``) and its export (``export``),
and the rotor/stator model of Ch. 2 (``rotor_stator``)."""

__all__ = [
    "export",
    "exponential_run",
    "kernel",
    "linear",
    "monolithic",
    "pin_on_disc",
    "results",
    "rotor_stator",
    "stepper",
]
