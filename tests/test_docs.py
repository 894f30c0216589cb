"""The documentation names only what exists (README.md, CHANGELOG.md, docs/*.md and the READMEs of
scenarios/, benchmarks/, python_slaves/ and modelica/, against the repository).

Expected values: the repository itself. Every ``brakesqueal COMMAND`` a doc shows is a
subcommand of the command-line parser (:func:`brakesqueal.cli.parser`, built, not imported
through a handler) and every ``--flag`` after it one of that subcommand's options; a flag
shown on its own is an option of some subcommand or of a script in benchmarks/ or tests/ (or of
pytest or ruff, when the text names them); a
``python SCRIPT --flag`` names a script that defines the flag; a ``make`` target is in the
Makefile; every repository path (``brakesqueal/...``, ``scenarios/...``, ``docs/...``, a glob
such as ``scenarios/fig4_*.toml``, a package-relative ``cosim/ssp.py``) and every relative
Markdown link resolves; every dotted ``brakesqueal.x.y`` names a module of the package or a
name defined in one. The README starts with the two commands ``make demo`` / ``make test``
and its command table lists every subcommand. Text only, no subcommand is run.
"""

from __future__ import annotations

import argparse
import re
import textwrap
from pathlib import Path

import pytest

from brakesqueal.cli import parser

ROOT = Path(__file__).resolve().parents[1]
DOCS = [
    ROOT / "README.md",
    ROOT / "CHANGELOG.md",
    *sorted((ROOT / "docs").glob("*.md")),
    *(ROOT / d / "README.md" for d in ("scenarios", "benchmarks", "python_slaves", "modelica")),
]
#: top folders whose paths a doc may name; fmus/ and out/ are outputs, not in the repository
_TOP = ("brakesqueal", "python_slaves", "tests", "benchmarks", "scenarios", "docs", "modelica")
_LAYERS = ("modal", "fe", "components", "assembly", "scenario", "analysis", "cosim", "reports", "studies", "cli")
_PATH = re.compile(r"(?<![\w./~$<>-])((?:%s)/[\w.*/-]*[\w*/])" % "|".join(_TOP + _LAYERS))
_TOPFILE = re.compile(r"(?<![\w./~-])((?:README|CHANGELOG)\.md|pyproject\.toml|Makefile|setup\.py)\b")
_COMMAND = re.compile(r"(?<![\w./-])brakesqueal ([a-z][a-z0-9-]*)")
_FLAG = re.compile(r"(?<![\w-])(--[a-z][a-z0-9-]*)")
#: tools not of this repository whose options a doc may show (pytest's, ruff's)
_EXTERNAL_TOOLS = ("pytest", "ruff")
_SCRIPT = re.compile(r"(?:\bpython3? |^)((?:benchmarks|tests)/[\w/]+\.py)", re.M)  # run, or named at a unit's start
_MODULE = re.compile(r"(?<![\w./])(brakesqueal(?:\.[A-Za-z_]\w*)+)")
_MAKE = re.compile(r"(?<![\w-])make ([a-z][a-z-]*)")
_LINK = re.compile(r"\]\(([^)\s#]+)(?:#[^)]*)?\)")


def _subcommands() -> dict[str, set[str]]:
    """Subcommand -> its option strings, from the parser the command line uses."""
    sub = next(a for a in parser()._actions if isinstance(a, argparse._SubParsersAction))
    return {name: {s for act in p._actions for s in act.option_strings} for name, p in sub.choices.items()}


def _code(text: str) -> list[str]:
    """The code of a Markdown text: inline code spans (also across a line break), and each
    code block as one unit (fenced, or indented by four spaces), so that a command's
    continuation lines stay with it."""
    units, block, prose, fenced = [], [], [], False
    for line in text.splitlines():
        if line.strip().startswith("```"):
            if fenced:
                units.append(textwrap.dedent("\n".join(block)))
                block = []
            fenced = not fenced
            continue
        if fenced or (line.startswith("    ") and not line.lstrip().startswith(("-", "|"))):
            block.append(line)
            continue
        if block:
            units.append(textwrap.dedent("\n".join(block)))
            block = []
        prose.append(line)
    if block:
        units.append(textwrap.dedent("\n".join(block)))
    units.extend(s.replace("\n", " ") for s in re.findall(r"`([^`]+)`", "\n".join(prose)))
    return units


def _flags_in_files(folder: str) -> set[str]:
    return {
        f for p in (ROOT / folder).glob("*.py") for f in re.findall(r"['\"](--[a-z][a-z0-9-]*)['\"]", p.read_text())
    }


def _problems(doc: Path, text: str, commands: dict[str, set[str]], loose_flags: set[str]) -> list[str]:
    out = []
    for unit in _code(text):
        hits = list(_COMMAND.finditer(unit))
        for k, m in enumerate(hits):
            name = m.group(1)
            if name not in commands:
                out.append(f"unknown command `brakesqueal {name}`")
                continue
            end = hits[k + 1].start() if k + 1 < len(hits) else len(unit)
            seg = re.split(r"\n(?=\S)|#", unit[m.end() : end])[0]  # up to a comment or the next command line
            out += [f"`brakesqueal {name}` has no option {f}" for f in _FLAG.findall(seg) if f not in commands[name]]
        for m in _SCRIPT.finditer(unit):
            script = ROOT / m.group(1)
            if not script.is_file():
                out.append(f"no script {m.group(1)}")
                continue
            seg = unit[m.end() :].split("\n")[0]
            out += [f"{m.group(1)} has no option {f}" for f in _FLAG.findall(seg) if f not in script.read_text()]
        if not hits and not _SCRIPT.search(unit) and not any(tool in unit for tool in _EXTERNAL_TOOLS):
            out += [f"option {f} of no command or script" for f in _FLAG.findall(unit) if f not in loose_flags]
        makefile = (ROOT / "Makefile").read_text()
        out += [f"no make target {t}" for t in _MAKE.findall(unit) if not re.search(rf"^{t}:", makefile, re.M)]
        out += _module_problems(unit)
    out += _path_problems(doc, text)
    return out


def _path_problems(doc: Path, text: str) -> list[str]:
    out = []
    for path in _PATH.findall(text) + _TOPFILE.findall(text):
        if any(c in path for c in "<>{}") or path.startswith("benchmarks/results"):
            continue  # placeholders; the benchmarks' own output folder
        bases = [ROOT, ROOT / "brakesqueal"] if path.split("/")[0] in _LAYERS else [ROOT]
        if not any(list(b.glob(path.rstrip("/"))) for b in bases):
            out.append(f"no path {path}")
    for link in _LINK.findall(text):
        if "://" in link:
            continue
        if not (doc.parent / link).exists():
            out.append(f"broken link {link}")
    return out


def _module_problems(unit: str) -> list[str]:
    out = []
    for dotted in _MODULE.findall(unit):
        parts = dotted.replace("brakesqueal.python_slaves", "python_slaves", 1).split(".")
        k = len(parts)
        while k > 1 and not (
            (ROOT.joinpath(*parts[:k]).with_suffix(".py")).is_file()
            or (ROOT.joinpath(*parts[:k]) / "__init__.py").is_file()
        ):
            k -= 1
        rest = parts[k:]
        if not rest:
            continue
        mod = ROOT.joinpath(*parts[:k])
        src = (mod.with_suffix(".py") if mod.with_suffix(".py").is_file() else mod / "__init__.py").read_text()
        if not re.search(rf"^\s*(def|class)\s+{rest[0]}\b|^{rest[0]}\s*[:=]|[\"']{rest[0]}[\"']", src, re.M):
            out.append(f"no {dotted} ({'.'.join(parts[:k])} has no {rest[0]})")
    return out


@pytest.mark.validation
@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_command_flag_path_and_module_a_doc_names_exists(doc):
    """Expected: each command, option, script, make target, path, link and module the page
    names is in the repository at this commit (the parser, the scripts, the file tree)."""
    commands = _subcommands()
    loose = (
        set().union(*commands.values())
        | _flags_in_files("benchmarks")
        | _flags_in_files("tests")
        | _flags_in_files("tests/reference")
    )
    problems = _problems(doc, doc.read_text(), commands, loose)
    assert not problems, f"{doc.name}: " + "; ".join(sorted(set(problems)))


@pytest.mark.validation
def test_readme_starts_with_the_two_commands_and_lists_every_command():
    """Expected (the project's rule and the command-line parser): README.md opens with the
    block ``make demo`` / ``make test``, and its "Commands" table has one row per subcommand."""
    text = (ROOT / "README.md").read_text()
    assert re.match(r"# [^\n]+\n\n```\nmake demo\nmake test\n```\n", text)
    section = text.split("\n## Commands\n", 1)[1].split("\n## ", 1)[0]
    rows = {m.group(1) for m in re.finditer(r"^\| `([a-z][a-z0-9-]*)[ `]", section, re.M)}
    assert rows == set(_subcommands()), (sorted(set(_subcommands()) - rows), sorted(rows - set(_subcommands())))
    for row in re.finditer(r"^\| `([a-z][a-z0-9-]*)([^`]*)`", section, re.M):
        options = _subcommands()[row.group(1)]
        assert set(_FLAG.findall(row.group(2))) <= options, row.group(0)
