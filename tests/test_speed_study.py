"""The speed study (studies/run/speed_study.py, thesis Fig. 5.9, Sec. 5.4.1) against the thesis'
statements: at 24 rev/min the normal force reaches zero and the pin loses contact (thesis
Fig. 5.9), at 4 rev/min it does not; the file section is strict like the rest of a scenario
file. When contact is lost (0.060 s from rest here) the thesis does not state: that time is a
regression value of this model (tests/reference/regression.json)."""

import json
from dataclasses import replace

import pytest

from brakesqueal.errors import ParameterError
from brakesqueal.studies.run.speed_study import SpeedStudySpec, parse_speed_study, run_speed_study

import _reference as ref


@pytest.mark.validation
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


@pytest.fixture(scope="module")
def study(fig55_scenario, tmp_path_factory):
    """0.08 s from rest at 4 and 24 rev/min at 50 kHz (exponential solver, unilateral contact), with
    the study's reports: (rows, output folder). Two whole runs (~2 min)."""
    sc = replace(fig55_scenario, simulation=replace(fig55_scenario.simulation, stop_time=0.08, sample_rate=50e3))
    out = tmp_path_factory.mktemp("speed") / "s"
    return run_speed_study(sc, SpeedStudySpec((4.0, 24.0)), out, progress=False), out


@pytest.mark.validation
@pytest.mark.slow
def test_contact_is_lost_at_24_rpm_not_at_4(study):
    """Thesis Fig. 5.9: at 24 rev/min the contact is lost and the total normal force reaches
    zero (all nodes off the disc); at 4 rev/min the contact holds (normal force > 20 N, a
    fifth of the 98 N load). The report lists both rows and draws the figures (Figs. 5.9, 7.20)."""
    rows, out = study
    slow, fast = rows
    assert not slow["contact_lost"] and slow["min_normal_force_n"] > 20.0
    assert fast["contact_lost"] and fast["contact_lost_time_s"] < 0.08
    assert fast["min_normal_force_n"] == pytest.approx(0.0, abs=1e-9)
    doc = json.loads((out / "speed_study.json").read_text())
    assert [r["speed_rpm"] for r in doc["rows"]] == [4.0, 24.0]
    assert (out / "fig5_9_speed_study.png").stat().st_size > 10_000
    assert (out / "fig7_20_disc_velocity.png").stat().st_size > 10_000
    assert (out / "24rpm" / "summary.json").exists()


@pytest.mark.regression
@pytest.mark.slow
def test_contact_loss_time_at_24_rpm(study):
    """When the contact is lost at 24 rev/min: the first sample with a negative nodal force,
    0.060 s from rest (regression value speed_study.fig5_9_24rpm.contact_lost_time_s; the
    thesis gives no time)."""
    fast = study[0][1]
    assert fast["contact_lost_time_s"] == ref.approx("speed_study.fig5_9_24rpm.contact_lost_time_s")
