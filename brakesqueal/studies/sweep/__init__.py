"""Sweeps (``brakesqueal sweep``): the sweep file (``spec``) and the dotted scenario keys its
axes vary (``keys``), the runner on Dask (``run``), one point's scenario and analysis
(``points``), the resumable Parquet store (``store``) and what the points tell (``results``)."""

__all__ = ["keys", "points", "results", "run", "spec", "store"]
