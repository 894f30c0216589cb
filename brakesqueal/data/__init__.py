"""Package data: measured tables from the thesis (read with :mod:`importlib.resources`).

* ``table7_1.csv``: thesis Table 7.1, natural frequencies and damping of the combined
  pin-on-disc system at rest per static load (loaded by
  :data:`brakesqueal.analysis.identify.TABLE_7_1`).
"""

__all__: list[str] = []
