"""Regression values of tests/reference/regression.json (numbers this code produced before,
with the command, commit and versions that produced them and the tolerance of the
comparison; recomputed by tests/reference/regenerate.py)."""

import json
from pathlib import Path

import pytest

__all__ = ["VALUES", "approx", "value"]

VALUES = json.loads((Path(__file__).parent / "reference" / "regression.json").read_text())["values"]


def value(key: str) -> float:
    """The stored value."""
    return VALUES[key]["value"]


def approx(key: str):
    """pytest.approx of the stored value with its stored tolerance."""
    e = VALUES[key]
    return pytest.approx(e["value"], rel=e.get("rtol", 0.0), abs=e.get("atol", 0.0))
