"""Figures and report folders drawn from computed results (arrays, tracks, summaries),
below the runners that call them: time histories, spectra and LDV scans (``plots``),
parameter studies (``study_plots``, ``labels``), energy flow (``energy_plots``),
identification (``identify_plots``), FE modes (``fe_plots``) and the Ch. 2 rotor/stator
report (``rotor_stator``)."""

__all__ = [
    "energy_plots",
    "fe_plots",
    "frf_plots",
    "identify_plots",
    "labels",
    "plots",
    "revolution_plots",
    "rotor_stator",
    "stop_plots",
    "study_plots",
]
