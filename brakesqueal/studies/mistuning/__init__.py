"""The mistuning design search (``brakesqueal mistuning-search``, thesis Sec. 5.4.2): the
``[mistuning_search]`` section (``spec``), the linear frozen-angle screen of a mass pattern
(``screen``), the patterns enumerated, ranked and refined (``patterns``), and the search with
its confirmation by time integration (``search``)."""

__all__ = ["patterns", "screen", "search", "spec"]
