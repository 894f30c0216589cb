"""One scenario's nonlinear response, as ``brakesqueal run``, ``cosim``, ``speed-study`` and
``limit-cycle`` compute and write it: the monolithic run (``runner``), what entered it and how it
ended (``status``), its headline numbers (``summary``), the run through the FMUs
(``cosim_runner``), the runs at several speeds (``speed_study``, thesis Fig. 5.9) and the limit
cycle by harmonic balance (``limit_cycle_study``)."""

__all__ = ["cosim_runner", "limit_cycle_study", "runner", "speed_study", "status", "summary"]
