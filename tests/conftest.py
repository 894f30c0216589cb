"""Shared fixtures (the default Fig. 5.5 system, built once per session) and the tier rule:
every test carries exactly one of the markers in TIERS (registered in pyproject.toml;
what each means: README, section Tests). Collection fails otherwise."""
from pathlib import Path

import pytest

from brakesqueal.studies.scenario import load_scenario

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
        raise pytest.UsageError("every test needs exactly one tier marker (" + ", ".join(TIERS) + "):\n"
                                + "\n".join(bad))


@pytest.fixture(scope="session")
def fig55_scenario():
    return load_scenario(ROOT / "scenarios" / "fig5_5_tuned.toml")


@pytest.fixture(scope="session")
def fig55_system(fig55_scenario):
    return fig55_scenario.build_system()
