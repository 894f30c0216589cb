"""Recompute the regression values of tests/reference/regression.json and compare them with
the stored ones; ``--write`` stores the new values with the current commit and versions.

    .venv/bin/python tests/reference/regenerate.py [--write] [--slow] [--kernels] [KEY ...]

Each value is computed by the function registered under its key below (the same
computation the test does); ``--slow`` adds the values of the long runs (the 0.3 s default
run, the 24 rev/min run of the speed study); ``--kernels`` computes each value under
several OpenBLAS kernels (``OPENBLAS_CORETYPE``) in fresh processes and stores the relative
spread as ``kernel_spread``; with ``--write`` also the tolerance derived from it
(:func:`tolerance_from_spread`; each entry's ``conditioning`` says why its round-off is small).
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
    from brakesqueal.scenario import load_scenario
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
    from brakesqueal.analysis.energy_tracking import work_sign_change

    from test_energy import damped_case_track
    return work_sign_change(damped_case_track(_system())[1])[0].mu


def study_onset(key):
    import tempfile

    from brakesqueal.scenario import load_scenario
    from brakesqueal.studies.study.run import run_study
    with tempfile.TemporaryDirectory() as tmp:
        s = run_study(load_scenario(ROOT / "scenarios" / "fig4_14_damping.toml"), Path(tmp) / "o",
                      system=_system("fig4_10_mu_sweep"), plots=False)
    return s["results"][0]["onsets_without_lock_in"][0]["value"]


def study_lock_in(key):
    import tempfile

    from brakesqueal.scenario import load_scenario
    from brakesqueal.studies.study.run import run_study
    with tempfile.TemporaryDirectory() as tmp:
        s = run_study(load_scenario(ROOT / "scenarios" / "fig4_10_mu_sweep.toml"), Path(tmp) / "o",
                      system=_system("fig4_10_mu_sweep"), plots=False)
    return s["results"][0]["lock_ins"][0]["value"]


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

    from brakesqueal.scenario import load_scenario
    from brakesqueal.studies.run.runner import run_scenario
    with tempfile.TemporaryDirectory() as tmp:
        summary = run_scenario(load_scenario(ROOT / "scenarios" / "fig5_5_tuned.toml"), Path(tmp) / "o",
                               progress=False)
    return summary[key.rsplit(".", 1)[1]]


def speed_study_contact_loss(key):
    """The 24 rev/min row of tests/test_speed_study.py's study (each speed is a run of its own)."""
    import tempfile

    from brakesqueal.scenario import load_scenario
    from brakesqueal.studies.run.speed_study import SpeedStudySpec, run_speed_study
    sc = load_scenario(ROOT / "scenarios" / "fig5_5_tuned.toml")
    sc = replace(sc, simulation=replace(sc.simulation, stop_time=0.08, sample_rate=50e3))
    with tempfile.TemporaryDirectory() as tmp:
        (row,) = run_speed_study(sc, SpeedStudySpec((24.0,)), Path(tmp) / "s", progress=False)
    return row["contact_lost_time_s"]


def disc_brake_generic(key):
    """The least stable mode of the generic disc brake (tests/test_disc_brake.py)."""
    from brakesqueal.analysis.disc_brake import brake_cea
    from brakesqueal.scenario.disc_brake import load_disc_brake_scenario
    top = brake_cea(load_disc_brake_scenario(ROOT / "scenarios" / "disc_brake_generic.toml").build())
    top = top["unstable_modes"][0]
    return {"frequency_hz": top["frequency_hz"], "growth_rate_per_s": top["real_part_per_s"]}[key.rsplit(".", 1)[1]]


COMPUTE = {
    "fig5_5.cea.frequency_hz": fig55_cea,
    "fig5_5.cea.growth_rate_per_s": fig55_cea,
    "fig5_5.cea_rotating.sine_partner.frequency_hz": fig55_sine_partner,
    "fig5_5.cea_rotating.sine_partner.real_part_per_s": fig55_sine_partner,
    "fig5_5.friction_coefficient_at_v1": fig55_mu,
    "identify.model_disc_20c_hz": identify_disc_20c,
    "energy.sec4_3_4.work_sign_change_mu": energy_sign_change,
    "study.fig4_14.onset_mu": study_onset,
    "study.fig4_10.lock_in_mu": study_lock_in,
    "cli.energy.fig4_14.work_sign_change_mu": energy_command,
    "mistuning.one_40g.frequency_range_hz": mistuning_range,
    "disc_brake_generic.cea.frequency_hz": disc_brake_generic,
    "disc_brake_generic.cea.growth_rate_per_s": disc_brake_generic,
}
SLOW = {
    "fig5_5_run.squeal_frequency_hz": default_run,
    "fig5_5_run.limit_cycle_amplitude": default_run,
    "speed_study.fig5_9_24rpm.contact_lost_time_s": speed_study_contact_loss,
}


def _provenance() -> dict:
    import numpy
    import scipy

    from brakesqueal import __version__
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    return {"commit": commit, "versions": f"brakesqueal {__version__}, numpy {numpy.__version__}, "
            f"scipy {scipy.__version__}", "date": date.today().isoformat()}


# OpenBLAS kernels this kind of machine runs (x86-64 with AVX-512): each computes the same
# products with other blocking and instruction sets, so their results differ by round-off
KERNELS = ("Haswell", "SkylakeX", "Prescott", "Zen", "Sandybridge")


def _compute(keys, funcs) -> dict:
    return {key: float(funcs[key](key)) for key in keys}


def _under_kernels(keys, slow: bool, kernels) -> dict:
    """Each value computed in a fresh process per ``OPENBLAS_CORETYPE`` -> {kernel: {key: value}}."""
    import os
    out = {}
    for kernel in kernels:
        env = {**os.environ, "OPENBLAS_CORETYPE": kernel}
        cmd = [sys.executable, __file__, "--values-json", *(["--slow"] if slow else []), *keys]
        res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
        out[kernel] = json.loads(res.stdout.strip().splitlines()[-1])
        print(f"  {kernel}: done", file=sys.stderr)
    return out


# tolerance = this factor x the relative spread across kernels: the kernels sample the value's
# round-off (other LAPACK builds, compilers and summation orders give errors of the same order,
# eps x the value's condition number), they do not bound it
SPREAD_FACTOR = 1000.0
RTOL_FLOOR = 1e-12  # a value computed exactly by one closed-form evaluation: a few ulp of libm


def tolerance_from_spread(spread: float) -> float:
    """SPREAD_FACTOR x spread rounded up to 1, 2 or 5 x a power of ten, at least RTOL_FLOOR."""
    want = max(SPREAD_FACTOR * spread, RTOL_FLOOR)
    exp = np.floor(np.log10(want))
    return float(next(f"{m}e{int(exp)}" for m in (1, 2, 5, 10) if m * 10.0**exp >= want * (1 - 1e-12)))


def _spread_report(data, per_kernel, write: bool) -> None:
    """Print each value's relative spread across kernels and the tolerance it gives; store both."""
    for key in next(iter(per_kernel.values())):
        vals = np.array([v[key] for v in per_kernel.values()])
        ref = max(abs(vals).max(), 1e-300)
        spread = float((vals.max() - vals.min()) / ref)
        entry = data["values"][key]
        rtol = tolerance_from_spread(spread)
        print(f"{key:50s} spread {spread:.1e} -> rtol {rtol:.0e} (stored {entry.get('rtol', 0.0):.0e})")
        entry["kernel_spread"] = {"relative": spread, "kernels": list(per_kernel),
                                  "date": date.today().isoformat()}
        if write:
            entry.pop("atol", None)
            entry["rtol"] = rtol
            entry["tolerance"] = (f"{SPREAD_FACTOR:g} x the relative spread {spread:.1e} measured across OpenBLAS "
                                  f"kernels {', '.join(per_kernel)} (regenerate.py --kernels), at least "
                                  f"{RTOL_FLOOR:g}; conditioning: {entry['conditioning']}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("keys", nargs="*")
    ap.add_argument("--write", action="store_true")
    ap.add_argument("--slow", action="store_true")
    ap.add_argument("--kernels", action="store_true",
                    help=f"compute each value under every OPENBLAS_CORETYPE of {KERNELS} and report the spread")
    ap.add_argument("--values-json", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    data = json.loads(PATH.read_text())
    funcs = {**COMPUTE, **(SLOW if args.slow else {})}
    keys = args.keys or list(funcs)
    if args.values_json:
        print(json.dumps(_compute(keys, funcs)))
        return 0
    if args.kernels:
        _spread_report(data, _under_kernels(keys, args.slow, KERNELS), args.write)
    prov = _provenance()
    for key, new in _compute(keys, funcs).items():
        entry = data["values"][key]
        rel = abs(new - entry["value"]) / max(abs(entry["value"]), 1e-300)
        print(f"{key:50s} stored {entry['value']!r:24} now {new!r:24} rel {rel:.1e}")
        if args.write:
            entry.update(value=new, **prov)
    if args.write or args.kernels:
        PATH.write_text(json.dumps(data, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
