"""Shared fixtures (the default Fig. 5.5 system, its Table 7.1 identification and one private
set of FMUs, each made once per session) and the tier rule:
every test carries exactly one of the markers in TIERS (registered in pyproject.toml;
what each means: README, section Tests). Collection fails otherwise."""

import shutil
from pathlib import Path

import pytest

from brakesqueal.cosim.build import build_fmus, default_fmu_dir, fmu_paths
from brakesqueal.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
TIERS = ("validation", "calibration", "regression", "conformance")


def pytest_collection_modifyitems(config, items):
    """Refuse the run when a test has no tier marker or more than one."""
    bad = []
    for item in items:
        tiers = sorted({m.name for m in item.iter_markers() if m.name in TIERS})
        if len(tiers) != 1:
            bad.append(f"  {item.nodeid}: {', '.join(tiers) or 'no tier marker'}")
    if bad:
        raise pytest.UsageError(
            "every test needs exactly one tier marker (" + ", ".join(TIERS) + "):\n" + "\n".join(bad)
        )


@pytest.fixture(scope="session")
def fig55_scenario():
    return load_scenario(ROOT / "scenarios" / "fig5_5_tuned.toml")


@pytest.fixture(scope="session")
def fig55_system(fig55_scenario):
    return fig55_scenario.build_system()


@pytest.fixture(scope="session")
def fig55_identification(fig55_system):
    """identify_table(default system, Table 7.1) (thesis Sec. 7.3), computed once (~10 s):
    test_identify checks its numbers, test_cli's identify command is served this same result
    for the same system and table."""
    from brakesqueal.analysis.identify import TABLE_7_1, identify_table

    return identify_table(fig55_system, TABLE_7_1)


@pytest.fixture(scope="session")
def private_fmus(tmp_path_factory):
    """model identifier -> path of every FMU (build.ALL_SLAVES) in one private folder of the
    session, never the repository's fmus/ (another process may be rebuilding or loading it).
    Copied from fmus/ when its build stamp matches the current sources (the build is
    reproducible: the same bytes as a build here), else built here; the stamp is copied
    first because a build writes it last. Shared by every module: read only (to edit an FMU,
    copy it)."""
    out = tmp_path_factory.mktemp("fmus")
    src = default_fmu_dir()
    stamp = src / ".build-stamp.json"
    if stamp.is_file():
        shutil.copy2(stamp, out / stamp.name)
        for path in fmu_paths(src).values():
            if path.is_file():
                shutil.copy2(path, out / path.name)
    return build_fmus(out)  # builds only when the copy is missing an FMU or is stale
