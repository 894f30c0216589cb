"""The mistuning design search (``brakesqueal mistuning-search``, thesis Sec. 5.4.2): the
linear frozen-angle screen of mass patterns (``screen``), and the search file, the search and its
confirmation by time integration (``search``)."""

__all__ = ["screen", "search"]
