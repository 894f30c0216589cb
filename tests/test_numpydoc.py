"""Conformance (the project's style guide, docs/architecture.md "Docstrings": numpydoc
Parameters / Returns on public functions): every public function that takes arguments has a
numpydoc ``Parameters`` section naming each of its arguments, and one that returns a value
(a ``return <expr>`` in its own body, nested functions and lambdas not counted) has a
``Returns`` section.

Public: a module-level function named in the module's ``__all__`` (in a module without
``__all__``: every module-level function whose name does not start with an underscore).
Arguments: all of them except ``self`` / ``cls`` of a method; ``*args`` and ``**kwargs``
count as ``args`` / ``kwargs``; several arguments may share an entry ("lo, hi : float").

How it is checked: every module of the package (:data:`MODULES`) is parsed with :mod:`ast`
(nothing is imported) and each docstring is read as text. An ``__all__`` built with ``*names``
counts its literal strings.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "brakesqueal"

#: every module of the package (paths below brakesqueal/), new ones included
MODULES = tuple(sorted(p.relative_to(ROOT).as_posix() for p in ROOT.rglob("*.py") if "__pycache__" not in p.parts))


_SECTION = re.compile(r"^(\w+)\n-+\n", re.M)


def _public_functions(tree: ast.Module):
    names = None
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets):
            elts = node.value.elts if isinstance(node.value, (ast.List, ast.Tuple)) else []
            names = {e.value for e in elts if isinstance(e, ast.Constant) and isinstance(e.value, str)}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            if (node.name in names) if names is not None else not node.name.startswith("_"):
                yield node


def _arguments(fn: ast.FunctionDef) -> list[str]:
    a = fn.args
    names = [x.arg for x in (*a.posonlyargs, *a.args, *a.kwonlyargs)]
    names += [x.arg for x in (a.vararg, a.kwarg) if x is not None]
    return names


def _returns_value(fn: ast.FunctionDef) -> bool:
    todo = list(fn.body)
    while todo:
        node = todo.pop()
        if isinstance(node, ast.Return) and node.value is not None:
            return True
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            todo.extend(ast.iter_child_nodes(node))
    return False


def _sections(doc: str) -> dict[str, str]:
    """Section name -> its text (up to the next section header)."""
    heads = list(_SECTION.finditer(doc))
    return {
        m.group(1): doc[m.end() : heads[k + 1].start() if k + 1 < len(heads) else len(doc)] for k, m in enumerate(heads)
    }


def _documented(parameters: str) -> set[str]:
    """The argument names of the entries of a Parameters section ('name : type' or 'a, b')."""
    out = set()
    for line in parameters.splitlines():
        if line and not line[0].isspace():
            out.update(n.strip().lstrip("*") for n in line.split(" : ")[0].split(","))
    return out


def _faults(source: str, rel: str) -> list[str]:
    """The faults of the module text ``source`` (named ``rel`` in the messages)."""
    tree = ast.parse(source)
    faults = []
    for fn in _public_functions(tree):
        args = _arguments(fn)
        if not args:
            continue
        where = f"{rel}:{fn.lineno} {fn.name}"
        sec = _sections(ast.get_docstring(fn) or "")
        if "Parameters" not in sec:
            faults.append(f"{where}: no Parameters section")
        else:
            missing = [a for a in args if a not in _documented(sec["Parameters"])]
            if missing:
                faults.append(f"{where}: Parameters does not name {', '.join(missing)}")
        if _returns_value(fn) and "Returns" not in sec:
            faults.append(f"{where}: returns a value but has no Returns section")
    return faults


@pytest.mark.conformance
def test_every_subpackage_is_collected():
    """The collection sees the whole package: each subpackage with an ``__init__.py`` (found
    independently, by its folder) contributes modules, and the root's modules are in."""
    folders = {p.parent.relative_to(ROOT).as_posix() for p in ROOT.rglob("__init__.py") if "__pycache__" not in p.parts}
    seen = {m.rsplit("/", 1)[0] if "/" in m else "." for m in MODULES}
    assert folders <= seen and "." in folders, sorted(folders - seen)
    assert {"errors.py", "schema.py", "studies/scripting.py"} <= set(MODULES)


@pytest.mark.conformance
@pytest.mark.parametrize("rel", MODULES)
def test_public_functions_have_parameters_and_returns(rel):
    """The style guide's rule (module docstring) for one module: no fault."""
    faults = _faults((ROOT / rel).read_text(encoding="utf-8"), rel)
    assert not faults, "\n".join(faults)


@pytest.mark.conformance
def test_the_checker_finds_faults():
    """The checker itself, on a hand-written module (expected faults by construction): a
    function without sections, one whose Parameters misses an argument and one without
    Returns (its nested function's return not counted as its own) are each found; a
    conforming one, a private one and one without arguments are not."""
    src = '''
__all__ = ["bare", "partial", "no_returns", "good", "no_args"]

def bare(x):
    """Nothing."""
    return x

def partial(a, b, *args, **kw):
    """Half.

    Parameters
    ----------
    a, b : float
        Two.
    *args
        More.
    """

def no_returns(x):
    """Value.

    Parameters
    ----------
    x : int
        One.
    """
    def inner():
        return 1
    return x + inner()

def good(x):
    """Fine.

    Parameters
    ----------
    x : int
        One.

    Returns
    -------
    int
    """
    return x

def no_args():
    return 1

def _private(x):
    return x
'''
    faults = [f.split(": ", 1)[1] if ": " in f else f for f in _faults(src, "m.py")]
    names = [f.split(" ")[1].rstrip(":") for f in _faults(src, "m.py")]
    assert names == ["bare", "bare", "partial", "no_returns"], faults
    assert faults == [
        "no Parameters section",
        "returns a value but has no Returns section",
        "Parameters does not name kw",
        "returns a value but has no Returns section",
    ], faults
