"""Recompute the regression values of tests/reference/regression.json and compare them with
the stored ones; ``--write`` stores the new values with the current commit and versions.

    .venv/bin/python tests/reference/regenerate.py [--write] [--slow] [KEY ...]

Each value is computed by the function registered under its key below (the same
computation the test does); ``--slow`` adds the values of the 0.3 s default run (~2 min).
A regression value is what the code produced before, not a truth: change one only with a
commit message that says why the number moved.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from dataclasses import replace
from datetime import date
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
PATH = Path(__file__).with_name("regression.json")
sys.path.insert(0, str(ROOT / "tests"))


def _system(name="fig5_5_tuned"):
    from brakesqueal.studies.scenario import load_scenario
    return load_scenario(ROOT / "scenarios" / f"{name}.toml").build_system()


def _mu1(s):
    return float(s.contact.friction.mu(np.array(1.0)))


def _cea_unstable(rotation):
    from brakesqueal.analysis.cea import cea
    s = _system()
    return [m for m in cea(s, rotation=rotation) if not m.stable]


def fig55_cea(key):
    (top,) = _cea_unstable(False)
    return {"frequency_hz": top.frequency_hz, "growth_rate_per_s": top.real_part_per_s}[key.rsplit(".", 1)[1]]


def fig55_sine_partner(key):
    weak = [m for m in _cea_unstable(True) if m.real_part_per_s < 1.0]
    return {"frequency_hz": weak[0].frequency_hz, "real_part_per_s": weak[0].real_part_per_s}[key.rsplit(".", 1)[1]]


def fig55_mu(key):
    return _mu1(_system())


def identify_disc_20c(key):
    from brakesqueal.analysis import identify as idf
    s = _system()
    problem = idf.ContactEigenproblem(s)
    moved = problem.with_modal_frequencies({"(2,0)c": 1300.0, "(3,0)c": 2650.0})
    f20, f30 = moved.frequencies(2.6e9, 0.5e9)
    return idf.required_disc_frequencies(problem, 2.6e9, 0.5e9, f20, f30)["model_disc_hz"][0]


def energy_sign_change(key):
    from test_energy import damped_case_track
    from brakesqueal.analysis.energy_tracking import work_sign_change
    return work_sign_change(damped_case_track(_system())[1])[0].mu


def study_onset(key):
    import tempfile
    from brakesqueal.studies.scenario import load_scenario
    from brakesqueal.studies.study import run_study
    with tempfile.TemporaryDirectory() as tmp:
        s = run_study(load_scenario(ROOT / "scenarios" / "fig4_14_damping.toml"), Path(tmp) / "o",
                      system=_system("fig4_10_mu_sweep"), plots=False)
    return s["results"][0]["onsets_without_lock_in"][0]["value"]


def energy_command(key):
    import tempfile
    from brakesqueal.cli import main
    with tempfile.TemporaryDirectory() as tmp:
        main(["energy", str(ROOT / "scenarios" / "fig4_14_damping.toml"), "--frequency", "2734", "--mu",
              "0:0.3:31", "--out", str(Path(tmp) / "e")])
        rep = json.loads((Path(tmp) / "e" / "energy.json").read_text())
    return [c["mu"] for c in rep["work_sign_changes"] if c["direction"] > 0][0]


def mistuning_range(key):
    from test_mistuning import ANGLES, squeal
    f = squeal(_system(), [0.040], ANGLES)[:, 0]
    return float(f.max() - f.min())


def default_run(key):
    import tempfile
    from brakesqueal.studies.runner import run_scenario
    from brakesqueal.studies.scenario import load_scenario
    with tempfile.TemporaryDirectory() as tmp:
        summary = run_scenario(load_scenario(ROOT / "scenarios" / "fig5_5_tuned.toml"), Path(tmp) / "o",
                               progress=False)
    return summary[key.rsplit(".", 1)[1]]


COMPUTE = {
    "fig5_5.cea.frequency_hz": fig55_cea,
    "fig5_5.cea.growth_rate_per_s": fig55_cea,
    "fig5_5.cea_rotating.sine_partner.frequency_hz": fig55_sine_partner,
    "fig5_5.cea_rotating.sine_partner.real_part_per_s": fig55_sine_partner,
    "fig5_5.friction_coefficient_at_v1": fig55_mu,
    "identify.model_disc_20c_hz": identify_disc_20c,
    "energy.sec4_3_4.work_sign_change_mu": energy_sign_change,
    "study.fig4_14.onset_mu": study_onset,
    "cli.energy.fig4_14.work_sign_change_mu": energy_command,
    "mistuning.one_40g.frequency_range_hz": mistuning_range,
}
SLOW = {
    "fig5_5_run.squeal_frequency_hz": default_run,
    "fig5_5_run.limit_cycle_amplitude": default_run,
}


def _provenance() -> dict:
    import numpy
    import scipy

    from brakesqueal import __version__
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    return {"commit": commit, "versions": f"brakesqueal {__version__}, numpy {numpy.__version__}, "
            f"scipy {scipy.__version__}", "date": date.today().isoformat()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("keys", nargs="*")
    ap.add_argument("--write", action="store_true")
    ap.add_argument("--slow", action="store_true")
    args = ap.parse_args(argv)
    data = json.loads(PATH.read_text())
    funcs = {**COMPUTE, **(SLOW if args.slow else {})}
    keys = args.keys or list(funcs)
    prov = _provenance()
    for key in keys:
        entry = data["values"][key]
        new = float(funcs[key](key))
        rel = abs(new - entry["value"]) / max(abs(entry["value"]), 1e-300)
        print(f"{key:50s} stored {entry['value']!r:24} now {new!r:24} rel {rel:.1e}")
        if args.write:
            entry.update(value=new, **prov)
    if args.write:
        PATH.write_text(json.dumps(data, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
