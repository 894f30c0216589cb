"""The speed study (studies/speed_study.py, thesis Fig. 5.9, Sec. 5.4.1) against the thesis'
statements: at 24 rev/min the normal force reaches zero and the pin loses contact (thesis
Fig. 5.9; this model: at 0.060 s from rest, scenarios/README), at 4 rev/min it does not;
the file section is strict like the rest of a scenario file."""
import json
from dataclasses import replace

import pytest

from brakesqueal.errors import ParameterError
from brakesqueal.studies.speed_study import SpeedStudySpec, parse_speed_study, run_speed_study

pytestmark = pytest.mark.validation


def test_speed_study_section_is_strict():
    """Unknown keys and non-positive speeds are refused by name."""
    with pytest.raises(ParameterError, match="speed_study.speed"):
        parse_speed_study({"speed_study": {"speed": [1.0]}})
    with pytest.raises(ParameterError, match="speed_study.speeds_rpm"):
        parse_speed_study({"speed_study": {"speeds_rpm": [4.0, -1.0]}})
    with pytest.raises(ParameterError, match="speed_study"):
        parse_speed_study({"disc": {}})
    sc, spec = parse_speed_study({"speed_study": {"speeds_rpm": [2, 24.0]}})
    assert spec.speeds_rpm == (2.0, 24.0)


@pytest.mark.slow
def test_contact_is_lost_at_24_rpm_not_at_4(fig55_scenario, tmp_path):
    """0.08 s from rest at 4 and 24 rev/min (fast solver, unilateral contact): at 24 rev/min
    the contact is lost near 0.060 s (within 10 %) and the total normal force reaches zero
    (all nodes off the disc); at 4 rev/min the contact holds (normal force > 20 N). Slow: two
    whole runs with their reports."""
    sc = replace(fig55_scenario, simulation=replace(fig55_scenario.simulation, stop_time=0.08, sample_rate=50e3))
    rows = run_speed_study(sc, SpeedStudySpec((4.0, 24.0)), tmp_path / "s", progress=False)
    slow, fast = rows
    assert not slow["contact_lost"] and slow["min_normal_force_n"] > 20.0
    assert fast["contact_lost"] and fast["contact_lost_time_s"] == pytest.approx(0.060, rel=0.1)
    assert fast["min_normal_force_n"] == pytest.approx(0.0, abs=1e-9)
    doc = json.loads((tmp_path / "s" / "speed_study.json").read_text())
    assert [r["speed_rpm"] for r in doc["rows"]] == [4.0, 24.0]
    assert (tmp_path / "s" / "fig5_9_speed_study.png").stat().st_size > 10_000
    assert (tmp_path / "s" / "24rpm" / "summary.json").exists()
