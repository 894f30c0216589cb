"""The parameter tables of ``scenarios/README.md`` are generated from the parameter schema
(brakesqueal.schema; ``python tools/scenario_tables.py`` writes them), so the documented keys,
defaults, units and ranges are the ones the code validates with.

Expected values: the schema itself (a second rendering of the same tables must equal the
committed text) and the scenario dataclasses (every documented key is a field, every field is
documented)."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

from brakesqueal.scenario import SECTIONS
from brakesqueal.scenario.spec import _SPECS

from _tools import load_tool

ROOT = Path(__file__).resolve().parents[1]


def _tool():
    return load_tool("scenario_tables")


@pytest.mark.conformance
def test_committed_tables_are_the_generated_ones():
    """scenarios/README.md equals its regeneration from the schema (run tools/scenario_tables.py
    after changing a Param)."""
    text = (ROOT / "scenarios" / "README.md").read_text()
    assert _tool().generated(text) == text


@pytest.mark.conformance
def test_every_section_key_is_documented_and_a_field():
    """Each of the seven sections has its generated table, listing exactly the fields of its
    scenario dataclass."""
    text = (ROOT / "scenarios" / "README.md").read_text()
    for sec, cls in _SPECS.items():
        block = re.search(rf"<!-- schema:{sec} -->\n(.*?)<!-- /schema -->", text, re.S)
        assert block, sec
        keys = re.findall(r"^\| `(\w+)` \|", block.group(1), re.M)
        assert keys == [f.name for f in dataclasses.fields(cls)] == list(SECTIONS[sec].names), sec
