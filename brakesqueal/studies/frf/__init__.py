"""FRFs of the linear model and model updating (``brakesqueal frf``, ``update``, thesis Ch. 7):
the runner of both commands (``run``)."""

__all__ = ["run"]
