"""What is run from scenario files, above analysis and cosim (the scenario type and its
validation are one layer below: ``brakesqueal.scenario``): the monolithic run (``runner``),
the run through the FMUs (``cosim_runner``), parameter studies of the linear model
(``study``, ``study_spec``, ``study_summary``), the FE modal report (``fe_report``) and the
functions of the scripting API (``scripting``)."""

__all__ = ["cosim_runner", "fe_report", "frf_study", "runner", "scripting", "study", "study_spec", "study_summary"]
