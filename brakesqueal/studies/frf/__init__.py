"""FRFs of the linear model and model updating (``brakesqueal frf``, ``update``, thesis Ch. 7):
the ``[frf]`` table and the measured FRFs it names (``spec``), the FRF runner (``run``) and the
contact law identified from Table 7.1 (``update``, the ``[updating]`` table)."""

__all__ = ["run", "spec", "update"]
