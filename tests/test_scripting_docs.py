"""docs/scripting.md: every Python code block runs, in order, in one namespace (as scikit-fem
runs its examples), so the documented scripting API cannot drift from the package; and the
package root imports no numerical library until a function is used.

Expected values: the documented behaviour itself (the blocks' own prints and the refusal they
show) and the CLI commands they stand for (same functions underneath)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", (ROOT / "docs" / "scripting.md").read_text(), re.S)


@pytest.mark.conformance
def test_scripting_page_runs(tmp_path, capsys):
    """Each block of docs/scripting.md executes without error from a folder holding the
    repository's scenarios/; the refused inclination prints its range."""
    (tmp_path / "scenarios").symlink_to(ROOT / "scenarios")
    blocks = _blocks()
    assert len(blocks) >= 6
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        namespace: dict = {}
        for block in blocks:
            exec(compile(block, "docs/scripting.md", "exec"), namespace)  # noqa: S102 (the docs' own code)
    finally:
        os.chdir(cwd)
    out = capsys.readouterr().out
    assert "contact.inclination_deg = 95.0 is invalid: must lie in [-89, 89] deg" in out
    assert (tmp_path / "out" / "modes" / "disc.uff").is_file()


@pytest.mark.conformance
def test_public_api_is_lazy_and_listed():
    """``import brakesqueal`` imports no numpy; every name of __all__ resolves (each imports its
    module then) and has a numpydoc docstring with Parameters, except the types."""
    code = (
        "import sys, brakesqueal; assert 'numpy' not in sys.modules, 'eager'; "
        "import inspect; "
        "[getattr(brakesqueal, n) for n in brakesqueal.__all__]; "
        "bad = [n for n in brakesqueal.__all__ if n not in ('__version__', 'Scenario', 'ParameterError') "
        "and 'Parameters' not in (inspect.getdoc(getattr(brakesqueal, n)) or '')]; "
        "assert not bad, bad"
    )
    res = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr[-2000:]
