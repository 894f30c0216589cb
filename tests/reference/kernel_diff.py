"""Run quick commands under two OpenBLAS kernels and compare every number they write.

    .venv/bin/python tests/reference/kernel_diff.py [--kernels Haswell SkylakeX] [--out DIR] [--threshold 1e-9]

Each command of COMMANDS runs in a fresh process per kernel (``OPENBLAS_CORETYPE``) into its
own folder, with its own cache (FE modal data is computed afresh); every JSON file written is flattened to (path,
number) pairs and the two runs' numbers are compared. Prints, per command, the largest relative difference and every
number whose relative difference exceeds ``--threshold`` (relative to the larger magnitude of the
two, or to the largest magnitude in its array for entries near zero). A well-posed computation
differs by round-off times its conditioning; anything above the threshold is a place to look.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
S = "scenarios/"
# (name, argv after `brakesqueal`, with {out} for the output folder)
COMMANDS = (
    ("cea", ["cea", S + "fig5_5_tuned.toml", "--json"]),
    ("cea_slope", ["cea", S + "fig5_5_tuned.toml", "--json", "--friction-slope"]),
    ("modes", ["modes", S + "fig5_5_tuned.toml", "--json"]),
    ("study_fig4_11", ["study", S + "fig4_11_kn_sweep.toml", "--out", "{out}"]),
    ("study_fig4_13", ["study", S + "fig4_13_kn_kt.toml", "--out", "{out}"]),
    ("study_fig4_14", ["study", S + "fig4_14_damping.toml", "--out", "{out}"]),
    ("study_fig4_11_fe", ["study", S + "fig4_11_kn_sweep_fe.toml", "--out", "{out}"]),
    ("energy", ["energy", S + "fig4_14_damping.toml", "--frequency", "2734", "--mu", "0:0.3:31", "--out", "{out}"]),
    ("frf_fig7_4", ["frf", S + "frf_fig7_4_pin.toml", "--out", "{out}"]),
    ("identify", ["identify", S + "fig5_5_tuned.toml", "--out", "{out}"]),
    ("update", ["update", S + "table7_1_power_law.toml", "--out", "{out}"]),
    ("rotor_stator", ["rotor-stator", S + "fig2_8_rotor_stator.toml", "--out", "{out}"]),
)


_TIMING_KEYS = ("timings_s", "wall_time_s", "cpu_time_s", "time_per_", "realtime_factor")  # measured, not computed


def _flatten(obj, prefix=""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _flatten(v, f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(obj, list):
        nums = [abs(v) for v in obj if isinstance(v, (int, float)) and not isinstance(v, bool)]
        scale = max(nums) if nums else 0.0
        for i, v in enumerate(obj):
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                yield f"{prefix}[{i}]", float(v), scale
            else:
                yield from _flatten(v, f"{prefix}[{i}]")
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        yield prefix, float(obj), 0.0


def _numbers(folder: Path, stdout: str) -> dict:
    out = {}
    files = sorted(folder.rglob("*.json")) if folder.is_dir() else []
    docs = [(f.relative_to(folder).as_posix(), json.loads(f.read_text())) for f in files]
    try:
        docs.append(("stdout", json.loads(stdout)))
    except json.JSONDecodeError:
        pass
    for name, doc in docs:
        for key, value, scale in _flatten(doc):
            out[f"{name}:{key}"] = (value, scale)
    return out


def _run(kernel: str, name: str, argv: list[str], base: Path) -> dict:
    out = base / kernel / name
    env = {
        **os.environ,
        "OPENBLAS_CORETYPE": kernel,
        "OPENBLAS_NUM_THREADS": "1",
        "MPLBACKEND": "Agg",
        "BRAKESQUEAL_CACHE_DIR": str(base / kernel / "cache"),
    }  # FE modes computed afresh per kernel
    cmd = [sys.executable, "-m", "brakesqueal.cli", *[a.format(out=out) for a in argv]]
    res = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"{name} under {kernel} failed: {res.stderr[-2000:]}")
    return _numbers(out, res.stdout)


def _compare(a: dict, b: dict, threshold: float):
    worst, flagged = 0.0, []
    for key in sorted(set(a) & set(b)):
        if any(word in key for word in _TIMING_KEYS):
            continue
        (va, sa), (vb, _) = a[key], b[key]
        if va != va and vb != vb:  # both nan
            continue
        ref = max(abs(va), abs(vb), 1e-12 * sa, 1e-300)
        rel = abs(va - vb) / ref
        worst = max(worst, rel)
        if rel > threshold:
            flagged.append((key, va, vb, rel))
    missing = sorted(set(a) ^ set(b))
    return worst, flagged, missing


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--kernels", nargs=2, default=["Haswell", "SkylakeX"])
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--threshold", type=float, default=1e-9)
    ap.add_argument("--only", nargs="*", default=None, help="names of COMMANDS to run")
    args = ap.parse_args(argv)
    base = args.out or Path(tempfile.mkdtemp(prefix="kernel_diff_"))
    bad = 0
    for name, cmd in COMMANDS:
        if args.only and name not in args.only:
            continue
        a, b = (_run(k, name, cmd, base) for k in args.kernels)
        worst, flagged, missing = _compare(a, b, args.threshold)
        print(
            f"{name:16s} numbers {len(a):6d}  largest relative difference {worst:.1e}"
            f"{'  structure differs: ' + str(len(missing)) + ' keys' if missing else ''}",
            flush=True,
        )
        for key, va, vb, rel in flagged[:20]:
            print(f"    {key}: {va!r} vs {vb!r} ({rel:.1e})")
        bad += bool(flagged or missing)
    print(f"RESULT commands_with_differences={bad} threshold={args.threshold:g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
