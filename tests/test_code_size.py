"""Conformance (the project's size rule, docs/architecture.md "Size"): no Python module or C
source of ``brakesqueal/``, ``python_slaves/``, ``tools/`` or ``benchmarks/`` is over 450 lines,
and no Python function or method or C function in them is over 80 lines.

How it is counted: a module's lines are the lines of its file (as ``wc -l``); a function's are
those from its ``def`` to its last line (:mod:`ast` ``lineno`` .. ``end_lineno``: docstring and
nested functions included, decorators not); a C function's from the line of its name (at the start of
a line, with the opening parenthesis) to the closing brace at the start of a line. Expected
values: the limits of the rule itself.

:data:`EXCEPTIONS` names the files that are still over, each with its reason; a listed file is
not checked, and a listed file that is no longer over fails the second test (remove it here).
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = ("brakesqueal", "python_slaves", "tools", "benchmarks")
MODULE_LINES = 450
FUNCTION_LINES = 80

#: files (relative to the repository) still over a limit, each with its reason
EXCEPTIONS = {}


def _files() -> list[Path]:
    return sorted(
        p
        for folder in FOLDERS
        for ext in ("*.py", "*.c")
        for p in (ROOT / folder).rglob(ext)
        if "__pycache__" not in p.parts
    )


def _rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


_C_FUNCTION = re.compile(r"^[A-Za-z_][\w \t\*]*\b(\w+)\s*\(")


def _c_functions(text: str):
    """(name, first line, length) of each function definition of a C source."""
    name = start = None
    for i, line in enumerate(text.splitlines(), 1):
        m = _C_FUNCTION.match(line)
        if m and not line.rstrip().endswith(";") and not line.startswith(("typedef", "#")):
            name, start = m.group(1), i
        elif line.startswith("}") and start is not None:
            yield name, start, i - start + 1
            name = start = None


def _faults(text: str, rel: str) -> list[str]:
    """What of the module ``text`` (named ``rel``) is over a limit (empty: none)."""
    out = []
    lines = len(text.splitlines())
    if lines > MODULE_LINES:
        out.append(f"{rel}: {lines} lines > {MODULE_LINES}")
    if rel.endswith(".c"):
        return out + [
            f"{rel}:{start} {name}: {length} lines > {FUNCTION_LINES}"
            for name, start, length in _c_functions(text)
            if length > FUNCTION_LINES
        ]
    for node in ast.walk(ast.parse(text, filename=rel)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            length = node.end_lineno - node.lineno + 1
            if length > FUNCTION_LINES:
                out.append(f"{rel}:{node.lineno} {node.name}: {length} lines > {FUNCTION_LINES}")
    return out


@pytest.mark.conformance
def test_no_module_over_450_lines_and_no_function_over_80():
    """Expected: no fault outside :data:`EXCEPTIONS` (the rule's limits)."""
    faults = [f for p in _files() if _rel(p) not in EXCEPTIONS for f in _faults(p.read_text(encoding="utf-8"), _rel(p))]
    assert not faults, "\n".join(faults)


@pytest.mark.conformance
def test_every_exception_is_still_needed():
    """Expected: each file of :data:`EXCEPTIONS` exists and is still over a limit (else the
    entry is stale and is removed)."""
    stale = [
        rel
        for rel in EXCEPTIONS
        if not (ROOT / rel).is_file() or not _faults((ROOT / rel).read_text(encoding="utf-8"), rel)
    ]
    assert not stale, f"no longer over a limit (remove from EXCEPTIONS): {stale}"


@pytest.mark.conformance
def test_the_counter_finds_long_modules_and_functions():
    """The counter itself, on written modules (faults by construction): a module of 451 lines and
    a function of 81 lines (docstring included; in C from its name to its closing brace) are found;
    450 and 80 lines are not."""
    long_fn = "def f():\n" + '    """Doc."""\n' + "    x = 1\n" * 78 + "    return x\n"  # 81 lines
    ok_fn = "def g():\n" + "    x = 1\n" * 78 + "    return x\n"  # 80 lines
    long_c = "static int f(int a,\n                 int b)\n{\n" + "    a++;\n" * 77 + "}\n"  # 81 lines
    ok_c = "int g(void)\n{\n" + "    x++;\n" * 77 + "}\n"  # 80 lines
    for name, text, expected in (
        ("a.py", "x = 1\n" * 451, 1),
        ("b.py", "x = 1\n" * 450, 0),
        ("c.py", long_fn, 1),
        ("d.py", ok_fn, 0),
        ("e.c", long_c, 1),
        ("f.c", ok_c, 0),
        ("g.c", "int x;\n" * 451, 1),
    ):
        assert len(_faults(text, name)) == expected, name
