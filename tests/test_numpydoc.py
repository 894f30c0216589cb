"""Conformance (the project's style guide, docs/architecture.md "Docstrings": numpydoc
Parameters / Returns on public functions): every public function that takes arguments has a
numpydoc ``Parameters`` section naming each of its arguments, and one that returns a value
(a ``return <expr>`` in its own body, nested functions and lambdas not counted) has a
``Returns`` section.

Public: a module-level function named in the module's ``__all__`` (in a module without
``__all__``: every module-level function whose name does not start with an underscore).
Arguments: all of them except ``self`` / ``cls`` of a method; ``*args`` and ``**kwargs``
count as ``args`` / ``kwargs``; several arguments may share an entry ("lo, hi : float").

How it is checked: the modules listed in :data:`MODULES` are parsed with :mod:`ast` (nothing
is imported) and each docstring is read as text. The list names the modules checked so far,
explicitly: a module is added when all of its public functions conform.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "brakesqueal"

#: modules (paths below brakesqueal/) whose public functions conform
MODULES = (
    "_io.py",
    "schema.py",
    "_linalg.py",
    "_ordering.py",
    "errors.py",
    *(
        f"assembly/{m}.py"
        for m in ("__init__", "disc_brake", "disc_brake_unit", "fe_brake", "nodal_brake", "pin_on_disc", "stepper")
    ),
    *(
        f"components/{m}.py"
        for m in ("__init__", "caliper", "disc", "drive", "pad_contact", "predictive_contact", "subsystem", "vehicle")
    ),
    *(f"cosim/{m}.py" for m in ("__init__", "build_fmi3", "coupling", "fmu", "implicit", "metadata_fmi3", "stepping")),
    "cli/__init__.py",
    "cli/__main__.py",
    "fe/layered.py",
    "fe/pad3d.py",
    "reports/disc_brake_plots.py",
    "scenario/disc_brake.py",
    "studies/disc_brake/convergence.py",
    "studies/disc_brake/run.py",
    *(
        f"analysis/{m}.py"
        for m in (
            "__init__",
            "affine",
            "cea",
            "disc_brake",
            "hb_contact",
            "energy",
            "energy_tracking",
            "frf",
            "frf_poles",
            "identify",
            "identify_closest",
            "identify_damping",
            "identify_model",
            "identify_stiffness",
            "identify_table",
            "linear_contact",
            "map_eigen",
            "map_reference",
            "map_result",
            "map_tracking",
            "maps",
            "modal_extraction",
            "mode_events",
            "ods",
            "ods_sidebands",
            "qep",
            "qep_matrices",
            "qep_sparse",
            "qep_tracking",
            "signals",
            "tracking",
            "updating",
            "updating_law",
        )
    ),
    *(
        f"fe/{m}.py"
        for m in (
            "__init__",
            "ch4",
            "disc3d",
            "eigen",
            "export",
            "families",
            "fourier",
            "geometry",
            "identify",
            "solid",
            "tables",
        )
    ),
    *(f"modal/{m}.py" for m in ("__init__", "beam", "data", "plate", "uff", "uff58", "uff_check")),
    *(
        f"reports/{m}.py"
        for m in (
            "__init__",
            "energy_plots",
            "fe_plots",
            "frf_plots",
            "identify_plots",
            "labels",
            "limit_cycle_plots",
            "mistuning_search_plots",
            "plots",
            "qep_plots",
            "revolution_plots",
            "revolution_stats",
            "rotor_stator",
            "speed_study_plots",
            "stop_plots",
            "study_plots",
            "sweep_plots",
        )
    ),
    *(f"scenario/{m}.py" for m in ("__init__", "parse", "ranges", "spec")),
    *(
        f"studies/{m}.py"
        for m in (
            "__init__",
            "scripting",
            "disc_brake/__init__",
            "frf/__init__",
            "frf/run",
            "frf/spec",
            "frf/update",
            "mistuning/__init__",
            "mistuning/patterns",
            "mistuning/screen",
            "mistuning/search",
            "mistuning/spec",
            "model/__init__",
            "model/fe_report",
            "model/modelica_export",
            "qep/__init__",
            "qep/files",
            "qep/run",
            "run/__init__",
            "run/cosim_runner",
            "run/runner",
            "run/speed_study",
            "run/status",
            "run/summary",
            "study/__init__",
            "study/run",
            "study/spec",
            "study/summary",
            "sweep/__init__",
            "sweep/axes",
            "sweep/keys",
            "sweep/points",
            "sweep/results",
            "sweep/run",
            "sweep/spec",
            "sweep/store",
        )
    ),
    *(f"studies/stop/{m}.py" for m in ("__init__", "disc_brake", "pair", "run", "spec", "ssp", "summary")),
    *(
        f"assembly/{m}.py"
        for m in (
            "brake",
            "disc_brake_static",
            "export",
            "linear",
            "modal_form",
            "rotor_stator",
            "rotor_stator_waves",
            "speed_matrices",
            "squeal",
        )
    ),
    *(f"components/{m}.py" for m in ("contact", "friction", "ldv", "pad", "pad_areas", "pad_params", "pin")),
    "fe/pad_mesh.py",
    *(
        f"cosim/{m}.py"
        for m in (
            "build",
            "fmu_boot",
            "fmu_documentation",
            "fmu_log",
            "metadata",
            "slave_checks",
            "slave_derivatives",
            "slave_description",
            "slave_fmi3",
            "slave_state",
            "slave_variables",
            "ssp",
            "ssp_ecos",
            "ssp_export",
            "ssp_format",
            "ssp_read",
            "ssp_run",
            "wrapper",
        )
    ),
    *(f"cli/{m}.py" for m in ("analysis", "commands", "disc_brake", "energy")),
    "_ccompile.py",
    "_defaults.py",
    "_threads.py",
    "assembly/exponential_run.py",
    "assembly/monolithic.py",
    "assembly/results.py",
    "components/fmu_units.py",
    "cosim/predictive_system.py",
    "assembly/kernel.py",
    "assembly/checkpoint.py",
    "assembly/kernel_model.py",
    "analysis/modal_lsfd.py",
    "modal/beam_section.py",
    "schema_param.py",
    *(f"analysis/{m}.py" for m in ("continuation", "harmonic_balance", "hb_receptance", "limit_cycle")),
    "analysis/limit_cycle_branch.py",
    "analysis/limit_cycle_parts.py",
    "studies/run/limit_cycle_study.py",
    "cosim/linearize.py",
    "cosim/master.py",
    "cosim/system.py",
)

_SECTION = re.compile(r"^(\w+)\n-+\n", re.M)


def _public_functions(tree: ast.Module):
    names = None
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets):
            names = set(ast.literal_eval(node.value))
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
def test_listed_modules_exist():
    """The list is kept in step with the package (a module renamed or moved is named here)."""
    missing = [m for m in MODULES if not (ROOT / m).is_file()]
    assert not missing, f"listed but not in brakesqueal/: {missing}"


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
