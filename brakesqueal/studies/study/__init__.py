"""Parameter studies of the linear model from a scenario's ``[study]`` table (``brakesqueal
study``, thesis Ch. 4): the table's schema and validation (``spec``), the runner (``run``) and the
summaries with their headline lines (``summary``)."""

__all__ = ["run", "spec", "summary"]
