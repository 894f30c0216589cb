"""FMI 2.0 co-simulation: building the FMUs (``build``), the fmpy master and its coupling
methods (``master``, ``coupling``), the linear model from the FMUs (``linearize``) and SSP
packages (``ssp``)."""
