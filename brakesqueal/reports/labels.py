"""Display names of the contact parameters in plots and headlines: canonical name ->
(short symbol, display scale, display unit), e.g. normal_stiffness_per_length -> k_n in
GN/m^2 (thesis Ch. 4 figures)."""

from __future__ import annotations

__all__ = ["DISPLAY", "display", "axis_label"]

#: canonical parameter -> (short name, display scale, display unit)
DISPLAY = {
    "friction_coefficient": ("mu", 1.0, "-"),
    "normal_stiffness_per_length": ("k_n", 1e-9, "GN/m^2"),
    "tangential_stiffness_per_length": ("k_t", 1e-9, "GN/m^2"),
    "normal_damping_per_length": ("c_n", 1e-3, "kNs/m^2"),
    "tangential_damping_per_length": ("c_t", 1e-3, "kNs/m^2"),
    "inclination_deg": ("alpha", 1.0, "deg"),
}


def display(name: str, value: float | None, digits: int = 4) -> str:
    """'k_n = 2.4 GN/m^2' for a canonical parameter name and an SI value.

    Parameters
    ----------
    name : str
        Canonical parameter name (a key of DISPLAY).
    value : float or None
        SI value (None: the short name only).
    digits : int
        Significant digits.

    Returns
    -------
    str
    """
    short, scale, unit = DISPLAY[name]
    if value is None:
        return short
    u = "" if unit == "-" else f" {unit}"
    return f"{short} = {value * scale:.{digits}g}{u}"


def axis_label(name: str) -> str:
    """Axis label 'short [unit]' of a canonical parameter name, e.g. 'k_n [GN/m^2]'.

    Parameters
    ----------
    name : str
        Canonical parameter name (a key of DISPLAY).

    Returns
    -------
    str
    """
    short, _, unit = DISPLAY[name]
    return f"{short} [{unit}]"
