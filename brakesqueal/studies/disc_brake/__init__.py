"""The disc-brake CEA study (``brakesqueal disc-brake``): the runner (``run``) and the
convergence table over mesh density and modal truncation (``convergence``, ``--convergence``).
The disc brake's braking stop is :mod:`brakesqueal.studies.stop.disc_brake`."""

__all__ = ["convergence", "run"]
