"""The Modelica library's friction laws and line contact declare their parameters (name, type
from the unit, default, doc) and range asserts from the parameter schema (brakesqueal.schema;
``python tools/modelica_params.py`` writes them), so Modelica and Python refuse the same values
with the same words.

Expected values: the schema (a second rendering equals the committed .mo text) and the Python
ParameterError texts (each assert's message is the one Param.check gives)."""

from __future__ import annotations

import re

import pytest

from brakesqueal.errors import ParameterError

from _tools import load_tool


def _tool():
    return load_tool("modelica_params")


@pytest.mark.conformance
def test_committed_modelica_parameters_are_the_generated_ones():
    """Every marked block of the six .mo files equals its regeneration, and each file has both
    blocks (declarations and asserts)."""
    tool = _tool()
    for key, rel in tool.FILES.items():
        text = (tool.LIBRARY / rel).read_text()
        assert f"// schema:{key}\n" in text and f"// schema-asserts:{key}\n" in text, rel
        assert tool.generated(text) == text, rel


@pytest.mark.conformance
def test_assert_messages_are_the_python_ones():
    """For each parameter with a range, the assert's rule text is what Param.check says for a
    value just past the upper bound (or below the lower), as ParameterError.allowed."""
    tool = _tool()
    for key, table in tool.TABLES.items():
        text = (tool.LIBRARY / tool.FILES[key]).read_text()
        for p in table:
            if p.kind not in ("real", "int") or p.hi == float("inf"):
                continue
            with pytest.raises(ParameterError) as exc:
                p.check(p.hi * 2 + 1 if p.kind == "real" else int(p.hi) + 1, table.key(p.name))
            assert re.search(re.escape(f'is invalid: {exc.value.allowed}");'), text), (key, p.name)
