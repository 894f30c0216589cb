"""Scenario files and what is run from them, above analysis and cosim: the scenario file
format and its validation (``scenario``), the monolithic run (``runner``), the run through
the FMUs (``cosim_runner``), parameter studies of the linear model (``study``,
``study_spec``, ``study_summary``) and the FE modal report (``fe_report``)."""

__all__ = ["cosim_runner", "fe_report", "frf_study", "runner", "scenario", "study", "study_spec", "study_summary"]
