"""Scenario validation and the command line: bad input is refused with a message naming
the key, the value and what is allowed, exit status 2 and no traceback."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from brakesqueal.cli import main
from brakesqueal.errors import ParameterError
from brakesqueal.scenario import load_scenario, parse_scenario

import _reference as ref

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = (ROOT / "scenarios" / "fig5_5_tuned.toml").read_text()


def _write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


BAD = [
    ("[disc]\nthickness = -0.02\n", "disc.thickness = -0.02", "must be > 0"),
    ("[disc]\ninner_radius = 0.2\n", "disc.inner_radius = 0.2", "smaller than disc.outer_radius"),
    ('[contact]\nfriction_law = "magic"\n', "contact.friction_law = 'magic'", "must be one of"),
    ("[contact]\nradius = 0.148\n", "contact.radius = 0.148", "outside the disc"),
    ("[contact]\nnormal_stiffness_per_length = nan\n", "contact.normal_stiffness_per_length = nan", "finite"),
    ("[disc]\nthicknes = 0.02\n", "disc.thicknes", "unknown key; allowed"),
    ("[brake]\nx = 1\n", "brake", "unknown section"),
    ("[contact.friction]\ngamma = 1.0\n", "contact.friction.gamma", "not a parameter of friction law 'thesis'"),
    ("[pin]\nframes = 3\n", "pin.frames", "unknown key"),
    ('[simulation]\nmethod = "Euler"\n', "simulation.method = 'Euler'", "must be one of"),
    (
        '[simulation]\nsolver = "fast"\n',
        "simulation.solver = 'fast'",
        "must be one of 'exponential', 'scipy' (the compiled kernel formerly called 'fast' is now "
        'solver = "exponential")',
    ),
]


@pytest.mark.validation
@pytest.mark.parametrize("text,key,allowed", BAD, ids=[b[1] for b in BAD])
def test_bad_scenarios_are_refused_by_name(tmp_path, capsys, text, key, allowed):
    """Documented interface: each bad file is refused with exit 2, the key, the value and
    what is allowed (the table BAD)."""
    path = _write(tmp_path, text)
    code = main(["modes", str(path)])
    err = capsys.readouterr().err
    assert code == 2
    assert key in err and allowed in err
    assert "Traceback" not in err


@pytest.mark.validation
def test_cli_subprocess_exit_code_and_no_traceback(tmp_path):
    """The installed entry point, as a user runs it, on a NaN and on a bad path."""
    path = _write(tmp_path, "[disc]\nthickness = nan\n")
    out = subprocess.run(
        [sys.executable, "-m", "brakesqueal.cli", "run", str(path), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 2
    assert "disc.thickness = nan" in out.stderr and "Traceback" not in out.stderr
    assert not (tmp_path / "o").exists()
    out = subprocess.run(
        [sys.executable, "-m", "brakesqueal.cli", "modes", str(tmp_path / "missing.toml")],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 2 and "must be an existing TOML file" in out.stderr


@pytest.mark.validation
def test_modes_json_on_disc_only_and_pin_only_files(tmp_path, capsys):
    """`modes --json` works on a file with only [disc] or only [pin]; the other component
    comes from the documented defaults (thesis Sec. 4.3 pin; Sec. 4.3 disc)."""
    disc_only = _write(tmp_path, "[disc]\nmax_frequency = 3000.0\n", "d.toml")
    assert main(["modes", str(disc_only), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["disc"]["source"] == "file" and out["pin"]["source"] == "defaults"
    rows = out["disc"]["modes"]
    assert [(r["n"], r["m"], r["kind"]) for r in rows][:3] == [(1, 0, "cos"), (1, 0, "sin"), (0, 0, "axisymmetric")]
    assert max(r["frequency_hz"] for r in rows) <= 3000.0
    pin_only = _write(tmp_path, "[pin]\nmax_frequency = 3000.0\n", "p.toml")
    assert main(["modes", str(pin_only), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["pin"]["source"] == "file" and out["disc"]["source"] == "defaults"
    assert max(r["frequency_hz"] for r in out["pin"]["modes"]) <= 3000.0


@pytest.mark.calibration
def test_modes_json_pin_reaches_its_clamp_targets(tmp_path, capsys):
    """`modes --json` on a pin-only file: the clamp springs are calibrated (Sec. 7.2) so that
    the pin's second y bending is at the measured 2645 Hz (to 0.1 %, the y pair cannot be
    matched exactly, tests/test_pin.py) and its first z bending at 256 Hz (matched exactly)."""
    assert main(["modes", str(_write(tmp_path, "[pin]\nmax_frequency = 3000.0\n", "p.toml")), "--json"]) == 0
    freqs = [r["frequency_hz"] for r in json.loads(capsys.readouterr().out)["pin"]["modes"]]
    assert any(abs(f - 2645.0) < 3.0 for f in freqs) and any(abs(f - 256.0) < 1e-3 for f in freqs)


@pytest.mark.validation
def test_default_scenario_file_is_complete_and_strict():
    """Every key of the default file is known; the parsed values are the thesis' Fig. 5.5 case."""
    sc = load_scenario(ROOT / "scenarios" / "fig5_5_tuned.toml")
    assert sc.contact.normal_stiffness_per_length == 2.9e9 and sc.contact.normal_damping_per_length == 19e3
    assert sc.load.static_load == 98.0 and sc.drive.speed_rpm == 4.0 and sc.contact.inclination_deg == 8.0
    with pytest.raises(ParameterError, match="disc.youngs_modulus"):
        parse_scenario({"disc": {"youngs_modulus": "200 GPa"}})


@pytest.mark.validation
def test_mistuning_table(tmp_path):
    """The [disc] mistuning table builds the masses it lists; a mass without radius is
    refused by name (scenario schema)."""
    sc = parse_scenario({"disc": {"max_frequency": 3000.0, "mistuning": [{"mass": 0.04, "radius": 0.15}]}})
    disc = sc.build_disc()
    assert len(disc.masses) == 1 and disc.masses[0].mass == 0.04
    with pytest.raises(ParameterError, match=r"disc.mistuning\[0\]"):
        parse_scenario({"disc": {"mistuning": [{"mass": 0.04}]}})


@pytest.mark.validation
def test_uff_export_and_reuse(tmp_path):
    """export-modes writes UFF files that a scenario can load back as modal data; the
    coupled unstable eigenvalue of the default model is reproduced (second implementation:
    the analytic disc and beam pin). UFF keeps 6 significant digits (pyuff writes %13.5e:
    rounding below 5e-6 relative), so lambda is allowed to move by 5e-6 |lambda| (0.083 1/s)
    in both parts; measured: 4.8e-7 relative in Im, 4.5e-5 relative (0.0031 1/s) in Re."""
    assert main(["export-modes", str(ROOT / "scenarios" / "fig5_5_tuned.toml"), "--out", str(tmp_path)]) == 0
    base = load_scenario(ROOT / "scenarios" / "fig5_5_tuned.toml")
    text = DEFAULT.replace(
        "max_frequency = 20000.0\n\n[pin]", f'max_frequency = 20000.0\nmodal_file = "{tmp_path / "disc.uff"}"\n\n[pin]'
    )
    text = text.replace(
        "max_frequency = 20000.0\n\n[contact]",
        f'max_frequency = 20000.0\nmodal_file = "{tmp_path / "pin.uff"}"\n\n[contact]',
    )
    sc = load_scenario(_write(tmp_path, text))
    assert sc.disc.modal_file and sc.pin.modal_file
    a, b = base.build_system(), sc.build_system()
    mu = 0.15
    la = a.eigenvalues(mu)[0]
    lb = b.eigenvalues(mu)[0]
    ka, kb = np.argmax(la.real), np.argmax(lb.real)
    assert abs(lb[kb].imag - la[ka].imag) <= 5e-6 * abs(la[ka])
    assert abs(lb[kb].real - la[ka].real) <= 5e-6 * abs(la[ka])


@pytest.mark.validation
def test_run_command_short_lsoda(tmp_path, capsys):
    """`brakesqueal run` end to end on a 20 ms run with LSODA (regression: LSODA's int32
    counters once broke summary.json). 20 ms (2001 samples) is the shortest run the analysis
    writes (runner._MIN_SAMPLES = 2000; 30 ms before, the same checks). Expected contents:
    2001 samples (0.02 s at 100 kHz, + 1) and at t = 0, the static equilibrium at rest, the
    normal force N / cos(alpha) = 98 N / cos(8 deg) (axial balance of the pin, no friction
    yet), to 1e-6."""
    text = DEFAULT.replace(
        "[simulation]\nstop_time = 0.3", '[simulation]\nsolver = "scipy"\nmethod = "LSODA"\nstop_time = 0.02'
    )
    path = _write(tmp_path, text)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["solver"]["method"] == "LSODA" and summary["solver"]["nfev"] > 0
    assert summary["simulated_time_s"] == pytest.approx(0.02)
    data = np.loadtxt(tmp_path / "out" / "timeseries.csv", delimiter=",", skiprows=1)
    assert data.shape[0] == 2001
    assert data[0, 8] == pytest.approx(98.0 / np.cos(np.radians(8.0)), rel=1e-6)
    assert "squeal_frequency_hz" in capsys.readouterr().out


@pytest.mark.validation
def test_identify_command(tmp_path, capsys, monkeypatch, fig55_system, fig55_identification):
    """`brakesqueal identify` writes the Table 7.1 identification (one row per load, 10 loads,
    thesis Sec. 7.3) with its plots; the numbers themselves are checked in test_identify.py.
    identify_table(system, TABLE_7_1) is deterministic: called with a system equal to the
    session's default one (same linear model, load and drive), it is served the session's
    result of that same call (conftest fig55_identification) instead of a second ~10 s run."""
    from brakesqueal.analysis import identify as idf
    from brakesqueal.assembly.linear import linear_model

    real, calls = idf.identify_table, []

    def identify_table(system, table=idf.TABLE_7_1, **kw):
        same = (
            table is idf.TABLE_7_1
            and not kw
            and system.static_load == fig55_system.static_load
            and system.drive == fig55_system.drive
            and np.array_equal(linear_model(system).A, linear_model(fig55_system).A)
        )
        calls.append(same)
        return fig55_identification if same else real(system, table, **kw)

    monkeypatch.setattr(idf, "identify_table", identify_table)
    out = tmp_path / "ident"
    assert main(["identify", str(ROOT / "scenarios" / "fig5_5_tuned.toml"), "--out", str(out)]) == 0
    assert calls == [True]
    report = json.loads((out / "identification.json").read_text())
    assert len(report["rows"]) == 10 and report["rows"][0]["static_load_N"] == 9.8
    assert (out / "fig7_10_49N.png").stat().st_size > 0 and (out / "fig7_11_12.png").stat().st_size > 0
    assert "loads identified" in capsys.readouterr().out


@pytest.mark.regression
def test_energy_command(tmp_path, capsys):
    """`brakesqueal energy` on the Fig. 4.14 case: the net work of the mode starting at 2734 Hz
    changes sign once, at mu = 0.110382 (regression value cli.energy.fig4_14.work_sign_change_mu;
    thesis Sec. 4.4.2.2: 0.1106, compared in tests/test_energy.py); a malformed --mu is
    refused by name."""
    f = str(ROOT / "scenarios" / "fig4_14_damping.toml")
    assert main(["energy", f, "--frequency", "2734", "--mu", "0:0.3:31", "--out", str(tmp_path / "e")]) == 0
    report = json.loads((tmp_path / "e" / "energy.json").read_text())
    mus = [c["mu"] for c in report["work_sign_changes"] if c["direction"] > 0]
    assert len(mus) == 1 and mus[0] == ref.approx("cli.energy.fig4_14.work_sign_change_mu")
    assert (tmp_path / "e" / "energy.png").stat().st_size > 0
    capsys.readouterr()
    assert main(["energy", f, "--frequency", "2734", "--mu", "0.3:0.1:5", "--out", str(tmp_path / "f")]) == 2
    assert "--mu = '0.3:0.1:5'" in capsys.readouterr().err


@pytest.mark.validation
def test_run_from_the_sliding_equilibrium(tmp_path):
    """initial_state = "sliding" starts at the steady sliding equilibrium: the mean normal
    force is then N / (cos(alpha) - mu sin(alpha)) from the start (axial balance of the pin
    with friction mu(V=1) = 0.1501 leaning at 8 deg), not N / cos(alpha)."""
    text = DEFAULT.replace('initial_state = "rest"', 'initial_state = "sliding"').replace(
        "stop_time = 0.3", "stop_time = 0.03"
    )
    assert main(["run", str(_write(tmp_path, text)), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    data = np.loadtxt(tmp_path / "o" / "timeseries.csv", delimiter=",", skiprows=1, max_rows=5)
    a = np.deg2rad(8.0)
    mu = float(load_scenario(_write(tmp_path, text, "m.toml")).build_contact().friction.mu(np.array(1.0)))
    assert data[0, 8] == pytest.approx(98.0 / (np.cos(a) - mu * np.sin(a)), rel=1e-6)


@pytest.mark.validation
def test_cea_on_a_rotor_stator_file(capsys):
    """`cea` on a Ch. 2 file ([disc], [subsystem], [drive], no pin): at k = 2.77 GN/m and
    1800 rev/min the 6ND combined mode is a pure forward travelling wave (Sec. 2.3.3, Fig. 2.8):
    equal cos and sin shares (a travelling wave is (6,0)c +- i (6,0)s); the pure-wave stiffness
    itself (2.764 GN/m here) is checked in tests/test_rotor_stator.py."""
    assert main(["cea", str(ROOT / "scenarios" / "fig2_8_rotor_stator.toml"), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["unstable_count"] == 0
    six = [m for m in rep["modes"] if 8300 < m["frequency_hz"] < 8450]
    assert len(six) == 1
    shares = {c["name"]: c["share"] for c in six[0]["components"]}
    assert shares["(6,0)c"] == pytest.approx(0.5, abs=0.03) and shares["(6,0)s"] == pytest.approx(0.5, abs=0.03)
    with pytest.raises(ParameterError, match="subsystem.mass"):
        parse_scenario({"subsystem": {"mass": -1.0}}).build_subsystem()


@pytest.mark.validation
def test_rotor_stator_command(tmp_path, capsys):
    """`brakesqueal rotor-stator` reports the pure 6ND wave stiffnesses at 1800 rev/min
    (thesis Sec. 2.3.3: forward 2.77, backward 2.53 GN/m; 1 % tolerance, model 2.764 / 2.532)."""
    out = tmp_path / "rs"
    assert main(["rotor-stator", str(ROOT / "scenarios" / "fig2_8_rotor_stator.toml"), "--out", str(out)]) == 0
    rep = json.loads((out / "rotor_stator.json").read_text())
    assert rep["pure_wave_stiffness"]["forward"]["stiffness_N_per_m"] == pytest.approx(2.77e9, rel=1e-2)
    assert rep["pure_wave_stiffness"]["backward"]["stiffness_N_per_m"] == pytest.approx(2.53e9, rel=1e-2)
    assert (out / "fig2_7_frequencies.png").stat().st_size > 0 and (out / "fig2_11_observer.png").stat().st_size > 0
    assert main(["rotor-stator", str(ROOT / "scenarios" / "fig5_5_tuned.toml"), "--out", str(tmp_path / "x")]) == 2


HEAVY = ("numpy", "scipy", "matplotlib", "fmpy", "pythonfmu", "tqdm", "dask", "pyarrow", "skfem", "pyuff")


@pytest.mark.validation
def test_help_imports_no_numerical_library():
    """Documented interface (brakesqueal.cli: handlers imported only when their subcommand
    runs): ``python -m brakesqueal.cli --help``, as a user runs it, lists every subcommand of
    the table and imports none of the heavy libraries (the interpreter's own import log,
    ``-X importtime``, names every module it imported; no timing is asserted)."""
    from brakesqueal.cli import COMMANDS

    out = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "brakesqueal.cli", "--help"], capture_output=True, text=True
    )
    assert out.returncode == 0
    assert all(cmd.name in out.stdout for cmd in COMMANDS)
    imported = {line.rsplit("|", 1)[1].strip() for line in out.stderr.splitlines() if line.startswith("import time:")}
    assert "brakesqueal.cli" in imported
    heavy = sorted(m for m in imported if m.split(".")[0] in HEAVY)
    assert not heavy, f"--help imported {heavy[:10]}"
    studies = sorted(m for m in imported if m.startswith(("brakesqueal.studies", "brakesqueal.cosim")))
    assert not studies, f"--help imported {studies[:10]}"


@pytest.mark.validation
def test_every_command_handler_resolves():
    """Documented interface: every named handler of the command table is a function of its
    module (a typo would otherwise show only when that subcommand runs)."""
    import importlib

    from brakesqueal.cli import COMMANDS

    for cmd in COMMANDS:
        module, function = cmd.handler.split(":")
        assert callable(getattr(importlib.import_module(f"brakesqueal.{module}"), function)), cmd.name


@pytest.mark.validation
def test_energy_command_over_kn(tmp_path, capsys):
    """`brakesqueal energy --kn` on the Fig. 4.11 case (K structures, mu 0.15): the pin's 2nd
    y bending (2691.7 Hz at k_n = 0) turns unstable between 2.4 and 2.6 GN/m^2, where the
    k_n sweep study of the same file finds the lock-in (2.41 GN/m^2, docs/thesis_comparison.md,
    a second computation: eigenvalues on the study grid); --mu must be one value with --kn."""
    f = str(ROOT / "scenarios" / "fig4_11_kn_sweep.toml")
    out = tmp_path / "kn"
    assert (
        main(["energy", f, "--kn", "0:5e9:26", "--mu", "0.15", "--frequency", "2610.172,2691.7", "--out", str(out)])
        == 0
    )
    report = json.loads((out / "energy_kn.json").read_text())
    edges = [e for t in report["tracks"] for e in t["instability_edges"] if e["direction"] > 0]
    assert len(edges) == 1 and 2.4e9 < edges[0]["normal_stiffness_per_length"] < 2.6e9
    assert (out / "fig4_17_18_kn.png").stat().st_size > 0
    capsys.readouterr()
    assert (
        main(
            ["energy", f, "--kn", "0:5e9:26", "--mu", "0:1:3", "--frequency", "2691.7", "--out", str(tmp_path / "bad")]
        )
        == 2
    )
    assert "--mu" in capsys.readouterr().err
