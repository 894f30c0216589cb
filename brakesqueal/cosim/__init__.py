"""FMI 2.0 co-simulation: building the FMUs (``build``, ``wrapper``), the FMU system of a
scenario (``system``), the fmpy master and its coupling methods (``master``, ``coupling``,
``fmu``), the linear model from the FMUs (``linearize``) and SSP packages (``ssp``,
``ssp_read``, ``ssp_format``). Never imports the studies layer (a scenario is passed in)."""

__all__ = ["build", "coupling", "fmu", "linearize", "master", "ssp", "ssp_format", "ssp_read", "system", "wrapper"]
