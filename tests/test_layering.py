"""Conformance (the package's own design rule, docs/architecture.md "Layers"): the import
graph of ``brakesqueal`` has no cycle and no upward arrow.

Layers, lowest first; a module may import its own layer and the layers below it only:

  0 base        the package root: errors, _io, _linalg, _ordering, _ccompile, _defaults, data/
  1 modal       modal/, fe/          modal data: analytic plate, beam pin, 3D FE, UFF
  2 components  components/          pure numerics, no FMI
  3 assembly    assembly/            connected components: monolithic and linear models
  3.5 scenario  scenario/            one study's settings (the Scenario type), read from TOML and
                                     validated against the components' parameter tables; it
                                     builds the models (assembly), cosim and studies take it
  4 analysis    analysis/            works on models (CEA, maps, energy, identification), never
                                     on a Scenario (FORBIDDEN)
  4 cosim       cosim/               FMUs, master, SSP; analysis and cosim are one rank and
                                     do not import each other
  5 reports     reports/             figures and report folders drawn from results
  6 studies     studies/             scenario files and the runners that compute and write
                                     (they draw their figures with reports/); one subpackage
                                     per topic (run, stop, study, sweep, ...), and the topics
                                     do not import each other
  7 cli         cli/                 the command line

The FMU slaves (``python_slaves/``, outside the package) may import every layer up to cosim
(components, the scenario layer, cosim's metadata), never reports, studies or cli.

How it is checked: every ``import`` and ``from ... import`` of every module (parsed with
:mod:`ast`, including imports inside functions, which still make an arrow) is resolved to a
module of the package; imports under ``if TYPE_CHECKING:`` are type hints, not arrows.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "brakesqueal"

RANK = {
    "base": 0,
    "modal": 1,
    "fe": 1,
    "components": 2,
    "assembly": 3,
    "scenario": 3.5,
    "analysis": 4,
    "cosim": 4,
    "reports": 5,
    "studies": 6,
    "cli": 7,
}
#: arrows down the ranks that the design still forbids
FORBIDDEN = {("analysis", "scenario")}
SLAVES = ROOT.parent / "python_slaves"

#: known upward arrows, each with the reason it is still there; the test fails when one
#: disappears (remove it here) or a new one appears
KNOWN_UPWARD: dict = {}

#: known cycles (sorted module lists), each with its reason; the test fails when one
#: disappears or a new one appears
KNOWN_CYCLES = {
    (
        "brakesqueal.cosim.build",
        "brakesqueal.cosim.wrapper",
    ): "wrapper asks build for slaves_dir() inside a function, build installs the wrapper",
}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = {_module_name(p): p for p in ROOT.rglob("*.py") if "__pycache__" not in p.parts}


def _layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 2 or (len(parts) == 2 and parts[1] in RANK and parts[1] != "base") else "base"


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            out.update(id(n) for stmt in node.body for n in ast.walk(stmt))
    return out


def _targets(module: str, is_package: bool, node) -> list[str]:
    """Modules of the package an import statement names."""
    if isinstance(node, ast.Import):
        names = [a.name for a in node.names]
    else:
        if node.level:
            base = module.split(".") if is_package else module.split(".")[:-1]
            base = base[: len(base) - node.level + 1]
            pkg = ".".join(base + ([node.module] if node.module else []))
        else:
            pkg = node.module
        names = [pkg] + [f"{pkg}.{a.name}" for a in node.names if f"{pkg}.{a.name}" in MODULES]
    out = []
    for name in names:
        while name not in MODULES and "." in name:
            name = name.rsplit(".", 1)[0]
        if name in MODULES and name.startswith("brakesqueal"):
            out.append(name)
    return out


def import_graph() -> dict[str, set[str]]:
    """module -> modules of the package it imports (type-checking imports excluded)."""
    graph: dict[str, set[str]] = {}
    for module, path in MODULES.items():
        tree = ast.parse(path.read_text())
        skip = _type_checking_nodes(tree)
        deps = graph.setdefault(module, set())
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)) and id(node) not in skip:
                deps.update(t for t in _targets(module, path.name == "__init__.py", node) if t != module)
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def _upward(graph: dict[str, set[str]]) -> set[tuple[str, str]]:
    bad = set()
    for src, deps in graph.items():
        if src == "brakesqueal":
            continue
        for dst in deps:
            if dst == "brakesqueal":
                continue
            ls, ld = _layer(src), _layer(dst)
            if (
                RANK[ld] > RANK[ls]
                or (RANK[ld] == RANK[ls] and ls != ld and {ls, ld} != {"modal", "fe"})
                or (ls, ld) in FORBIDDEN
            ):
                bad.add((src, dst))
    return bad


@pytest.mark.conformance
def test_import_graph_has_no_cycle():
    """No set of modules imports itself round in a circle, except the cycles listed in
    KNOWN_CYCLES."""
    assert {tuple(c) for c in _cycles(import_graph())} == set(KNOWN_CYCLES)


@pytest.mark.conformance
def test_no_upward_arrow():
    """Every import points to the module's own layer or one below it (module docstring),
    except the arrows listed in KNOWN_UPWARD."""
    assert _upward(import_graph()) == set(KNOWN_UPWARD)


def _study_topic(module: str) -> str | None:
    parts = module.split(".")
    return parts[2] if len(parts) > 3 and parts[1] == "studies" else None


@pytest.mark.conformance
def test_study_topics_do_not_import_each_other():
    """The subpackages of ``studies/`` (one per topic: run, stop, study, sweep, ...) import
    their own modules and the layers below, never another topic: a topic's code is in its
    folder (``brakesqueal/studies/__init__.py``); only ``studies/scripting.py`` calls several."""
    graph = import_graph()
    bad = sorted(
        (src, dst)
        for src, deps in graph.items()
        for dst in deps
        if _study_topic(src) and _study_topic(dst) and _study_topic(src) != _study_topic(dst)
    )
    assert bad == []
    assert len({_study_topic(m) for m in graph} - {None}) >= 5


@pytest.mark.conformance
def test_slaves_import_no_layer_above_cosim():
    """Every import of ``python_slaves/*.py`` that names a brakesqueal module points to a layer
    up to cosim (components, the scenario layer, cosim.metadata), never to reports, studies or
    cli: an FMU bundles the package, not the study runners."""
    bad = []
    for path in sorted(SLAVES.glob("*.py")):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module and not node.level:
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            for name in names:
                if name.startswith("brakesqueal.") and RANK[_layer(name)] > RANK["cosim"]:
                    bad.append((path.name, name))
    assert bad == []
    assert any(SLAVES.glob("*_fmu.py"))


@pytest.mark.conformance
def test_public_subpackages_have_docstring_and_all():
    """Every subpackage has an __init__.py with a docstring and ``__all__``."""
    for d in sorted(p for p in ROOT.iterdir() if p.is_dir() and p.name != "__pycache__"):
        init = d / "__init__.py"
        assert init.is_file(), d.name
        tree = ast.parse(init.read_text())
        assert ast.get_docstring(tree), d.name
        assert any(
            isinstance(n, (ast.Assign, ast.AnnAssign)) and "__all__" in ast.unparse(n).split("=")[0] for n in tree.body
        ), d.name
