"""The co-simulation commands end to end: ``brakesqueal cosim`` writes the same result
folder as ``brakesqueal run``; ``brakesqueal export-ssp`` writes a package that reads back
as the scenario's FMU system."""

from __future__ import annotations

import json

import numpy as np
import pytest

from brakesqueal.analysis.cea import cea
from brakesqueal.cli import main
from brakesqueal.cosim.ssp import read_ssp
from brakesqueal.cosim.system import pin_on_disc_system

pytestmark = pytest.mark.validation

SCENARIO = "scenarios/fig5_5_tuned.toml"


@pytest.fixture(scope="module")
def fmu_dir(private_fmus):
    """The folder of the session's private FMUs (conftest)."""
    return private_fmus["BrakeDisc"].parent


def test_cosim_command_writes_run_outputs(tmp_path, fmu_dir, capsys, fig55_system):
    """The result folder of `brakesqueal run` (files, columns, 2001 samples), the coupling
    residual below the Newton tolerances, the static normal force N / cos(alpha) at t = 0
    (statics), and the linear model from the FMUs: the monolithic model's unstable mode
    (second implementation: cea of the scenario's PinOnDisc with rotation) to 1e-6. The
    window is 0.02 s, the shortest the analysis takes (runner._MIN_SAMPLES = 2000); none of
    these checks depends on its length (0.025 s before: the same sources and tolerances).
    The summary says the contact separation is modelled: the scenario's contact is unilateral
    and so is the friction-interface FMU's law (components/contact.py), as the monolithic run's
    summary says it."""
    out = tmp_path / "cosim"
    rc = main(
        ["cosim", SCENARIO, "--out", str(out), "--stop-time", "0.02", "--no-compare", "--quiet", "--fmus", str(fmu_dir)]
    )
    assert rc == 0
    s = json.loads((out / "summary.json").read_text())
    c = s["cosimulation"]
    assert s["separation_modelled"] is fig55_system.contact.unilateral is True
    assert c["method"] == "implicit" and c["communication_step_s"] == 1e-5
    assert set(c["fmu_calls"]) == {"drive", "disc", "pin", "contact", "ldv_circular", "ldv_line"}
    assert c["coupling_residual_max"] <= 1e-6  # Newton tolerance 1e-8, sub-steps below 1e-6
    top = max(cea(fig55_system), key=lambda m: m.real_part_per_s)
    assert c["linear_model_from_fmus"]["frequency_hz"] == pytest.approx(top.frequency_hz, rel=1e-6)
    header = (out / "timeseries.csv").read_text().splitlines()[0]
    assert header.startswith("time [s],disc_normal_displacement [m]")
    data = np.loadtxt(out / "timeseries.csv", delimiter=",", skiprows=1)
    assert data.shape[0] == 2001  # 0.02 s at the scenario's 100 kS/s
    # the load N = 98 N at 8 deg: the static normal force is N / cos(8 deg) = 98.96 N at t = 0
    assert abs(data[0, 8] - 98.0 / np.cos(np.radians(8.0))) < 1e-6
    assert (out / "fig5_5.png").is_file() and (out / "spectrogram.png").is_file()
    res = np.loadtxt(out / "coupling.csv", delimiter=",", skiprows=1)
    assert res.shape == (2000, 3) and np.all(res[:, 1] <= 1e-6) and np.all(res[:, 2] >= 2)
    assert "co-simulated through 5 FMUs" in capsys.readouterr().out


def test_export_ssp_reads_back_as_the_scenario_system(tmp_path, fmu_dir, fig55_scenario):
    """Round trip: the package read back is pin_on_disc_system(scenario) (instances,
    connections, the scenario file's k_n)."""
    pkg = tmp_path / "fig55.ssp"
    assert main(["export-ssp", SCENARIO, "--out", str(pkg), "--fmus", str(fmu_dir)]) == 0
    back = read_ssp(pkg)
    ref = pin_on_disc_system(fig55_scenario)
    assert [i.name for i in back.instances] == [i.name for i in ref.instances]
    assert set(back.connections) == set(ref.connections)
    assert back.instance("contact").parameters["normal_stiffness_per_length"] == 2.9e9


def test_cosim_command_refuses_bad_method(tmp_path, capsys):
    """Documented interface: exit 2, the option named, nothing written."""
    rc = main(["cosim", SCENARIO, "--out", str(tmp_path / "x"), "--method", "newmark"])
    assert rc == 2
    assert "cosim.method" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
