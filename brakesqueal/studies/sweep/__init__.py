"""Sweeps (``brakesqueal sweep``): the sweep file (``spec``), its ``[[axis]]`` tables (``axes``)
and the dotted scenario keys they vary (``keys``), the runner on Dask (``run``), one point's
scenario and analysis (``points``), the resumable Parquet store (``store``) and what the points
tell (``results``)."""

__all__ = ["axes", "keys", "points", "results", "run", "spec", "store"]
