"""The co-simulation commands end to end: ``brakesqueal cosim`` writes the same result
folder as ``brakesqueal run``; ``brakesqueal export-ssp`` writes a package that reads back
as the scenario's FMU system."""
from __future__ import annotations

import json

import numpy as np
import pytest

from brakesqueal.cli import main
from brakesqueal.cosim.build import build_fmus
from brakesqueal.cosim.ssp import read_ssp
from brakesqueal.cosim.system import pin_on_disc_system

SCENARIO = "scenarios/fig5_5_tuned.toml"


@pytest.fixture(scope="module")
def fmu_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("fmus")
    build_fmus(d)
    return d


def test_cosim_command_writes_run_outputs(tmp_path, fmu_dir, capsys):
    out = tmp_path / "cosim"
    rc = main(["cosim", SCENARIO, "--out", str(out), "--stop-time", "0.025", "--no-compare", "--quiet",
               "--fmus", str(fmu_dir)])
    assert rc == 0
    s = json.loads((out / "summary.json").read_text())
    c = s["cosimulation"]
    assert c["method"] == "implicit" and c["communication_step_s"] == 1e-5
    assert set(c["fmu_calls"]) == {"drive", "disc", "pin", "contact", "ldv_circular", "ldv_line"}
    assert c["coupling_residual_max"] <= 1e-6  # Newton tolerance 1e-8, sub-steps below 1e-6
    # the linear model from the FMUs: the CEA eigenvalue of the README (2645.4 Hz, +70.4 1/s)
    assert abs(c["linear_model_from_fmus"]["frequency_hz"] - 2645.4) < 0.5
    header = (out / "timeseries.csv").read_text().splitlines()[0]
    assert header.startswith("time [s],disc_normal_displacement [m]")
    data = np.loadtxt(out / "timeseries.csv", delimiter=",", skiprows=1)
    assert data.shape[0] == 2501  # 0.025 s at the scenario's 100 kS/s
    # the load N = 98 N at 8 deg: the static normal force is N / cos(8 deg) = 98.96 N at t = 0
    assert abs(data[0, 8] - 98.0 / np.cos(np.radians(8.0))) < 1e-6
    assert (out / "fig5_5.png").is_file() and (out / "spectrogram.png").is_file()
    res = np.loadtxt(out / "coupling.csv", delimiter=",", skiprows=1)
    assert res.shape == (2500, 3) and np.all(res[:, 1] <= 1e-6) and np.all(res[:, 2] >= 2)
    assert "co-simulated through 5 FMUs" in capsys.readouterr().out


def test_export_ssp_reads_back_as_the_scenario_system(tmp_path, fmu_dir, fig55_scenario):
    pkg = tmp_path / "fig55.ssp"
    assert main(["export-ssp", SCENARIO, "--out", str(pkg), "--fmus", str(fmu_dir)]) == 0
    back = read_ssp(pkg)
    ref = pin_on_disc_system(fig55_scenario)
    assert [i.name for i in back.instances] == [i.name for i in ref.instances]
    assert set(back.connections) == set(ref.connections)
    assert back.instance("contact").parameters["normal_stiffness_per_length"] == 2.9e9


def test_cosim_command_refuses_bad_method(tmp_path, capsys):
    rc = main(["cosim", SCENARIO, "--out", str(tmp_path / "x"), "--method", "newmark"])
    assert rc == 2
    assert "cosim.method" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
