"""Scenario files and the studies run from them (the layer above analysis and cosim):
the scenario runner through the FMUs (:mod:`.cosim_runner`)."""

__all__ = ["cosim_runner"]
