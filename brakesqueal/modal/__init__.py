"""Modal data, the lowest layer: the analytic Kirchhoff annular plate (``plate``, Ch. 2,
Appendix C), the Euler-Bernoulli pin in its chuck (``beam``, its section
and clamp springs in ``beam_section``, Sec. 4.2.2, 7.2), modal data
sets (``data``) and supplier files in UFF 2411/55 (``uff``), FRFs in UFF 58 and CSV (``uff58``)."""

__all__ = ["beam", "data", "plate", "uff", "uff58"]
