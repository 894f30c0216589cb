"""Dotted scenario keys on a scenario document (the keys a sweep axis varies): setting one key
(``contact.normal_stiffness_per_length``, an indexed entry such as ``disc.mistuning[0].mass``,
or a virtual key of :data:`VIRTUAL_KEYS`), the document of one sweep point, and the deep
merge of a sweep file's ``[set]`` table into its base scenario. The sweep file itself is read
by :mod:`brakesqueal.studies.sweep.spec`.
"""

from __future__ import annotations

import copy
import re

from ...errors import ParameterError

__all__ = ["set_key", "scenario_data_at", "VIRTUAL_KEYS"]

VIRTUAL_KEYS = ("disc.mistuning.rotation_deg", "modal.disc_frequency_scale", "modal.pin_frequency_scale")
_INDEXED = re.compile(r"^([a-z_]+)\.([a-z_]+)\[(\d+)\]\.([a-z_][a-z0-9_]*)$")


def set_key(data: dict, key: str, value) -> None:
    """Set a dotted scenario key in the document ``data`` (in place); virtual keys
    (:data:`VIRTUAL_KEYS`) other than the mistuning rotation are left to the evaluation.

    Parameters
    ----------
    data : dict
        The scenario document.
    key : str
        Dotted key, e.g. 'contact.normal_stiffness_per_length' or 'disc.mistuning[0].mass'.
    value : Any
        The value.

    Raises
    ------
    ParameterError
        An indexed entry the base lacks, or a key through a value that is not a table.
    """
    if key == "disc.mistuning.rotation_deg":
        for mass in data.get("disc", {}).get("mistuning", []):
            mass["angle_deg"] = float(mass.get("angle_deg", 0.0)) + float(value)
        return
    if key.startswith("modal."):
        return
    m = _INDEXED.match(key)
    if m:
        sec, arr, idx, field = m.group(1), m.group(2), int(m.group(3)), m.group(4)
        items = data.get(sec, {}).get(arr, [])
        if not isinstance(items, list) or idx >= len(items):
            raise ParameterError(
                key,
                value,
                f"{sec}.{arr}[{idx}] is not in the base scenario "
                f"(it has {len(items) if isinstance(items, list) else 0} entries)",
            )
        items[idx][field] = value
        return
    parts = key.split(".")
    node = data
    for p in parts[:-1]:
        nxt = node.setdefault(p, {})
        if not isinstance(nxt, dict):
            raise ParameterError(key, value, f"{p} is not a table in the scenario")
        node = nxt
    node[parts[-1]] = value


def scenario_data_at(base_data: dict, point: dict, integer_keys=()) -> dict:
    """The scenario document of one point: a deep copy of ``base_data`` with the point's keys set.

    Parameters
    ----------
    base_data : dict
        The base scenario document.
    point : dict
        {key: value} of the point.
    integer_keys : iterable of str
        Keys whose integral floats are set as int.

    Returns
    -------
    dict
    """
    data = copy.deepcopy(base_data)
    for key, value in point.items():
        if key in integer_keys and isinstance(value, float) and value.is_integer():
            value = int(value)
        set_key(data, key, value)
    return data


def _merge(base: dict, extra: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in extra.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out
