"""Seeded fuzz of FMI 2.0 call sequences through fmpy on every brakesqueal FMU.

    python tests/fmu_fuzz.py --seed 1 --sequences 2000 [--fmu-dir fmus] [--only BrakeDisc,RigDrive]
        [--timeout 120] [--batch 50] [--json summary.json]

Sequence ``i`` of a seed runs on FMU ``i mod 8`` (``FMUS``); its calls come from
``_fuzz_calls.generate`` (the seed, ``i`` and the model description only) and are judged by
``_fuzz_runner.Runner``. Sequences run in batches, each in a worker process of its own (this
file with ``--worker``, the FMUs extracted once): a worker that dies (segfault, abort) is a
*crash* of the sequence it was running, one silent for ``--timeout`` seconds in one sequence a
*hang* (the worker is killed); either way the batch goes on with the next sequence in a new
worker, so pytest never dies with it. Findings: crashes, hangs, an fmi2Fatal not preceded by
another of the same instance, a refusal (fmi2Discard / fmi2Error) without a logged message
naming the variable (``_fuzz_runner``), an exception of the harness. Prints the counts and one
line ``RESULT ...``; exit status 1 on any finding.
"""

from __future__ import annotations

import argparse
import json
import os
import select
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

__all__ = ["FMUS", "run_fuzz", "run_items", "replay", "shrink", "summary_text"]

FMUS = (
    "BrakeDisc",
    "BrakePin",
    "FrictionInterface",
    "PredictiveFrictionInterface",
    "RigDrive",
    "LaserVibrometer",
    "PinOnDiscBrake",
    "BrakeVehicle",
    "DiscBrake",
)


# worker (a process of its own) -------------------------------------------------------------
def _worker() -> None:
    """Read a job (JSON on stdin), run its sequences, print one JSON line before ("start") and
    after ("done", with the result) each."""
    from _fuzz_calls import generate
    from _fuzz_runner import Runner
    from fmpy import read_model_description

    job = json.loads(sys.stdin.read())
    os.chdir(job["work"])  # files a sequence asks for (linearization_file = "lin.npz") go there
    mds = {}
    for k, item in enumerate(job["items"]):
        ident, index = item["fmu"], item.get("index")
        folder = job["folders"][ident]
        if ident not in mds:
            mds[ident] = read_model_description(folder)
        calls = item["calls"] if "calls" in item else generate(mds[ident], job["seed"], index)
        print(json.dumps({"start": k}), flush=True)
        result = Runner(ident, folder, mds[ident]).run(calls, seed=index or 0)
        print(json.dumps({"done": k, "result": result}), flush=True)


def _lines(proc: subprocess.Popen, timeout: float):
    """Lines of the worker's stdout; None when none came for ``timeout`` s."""
    buffer = b""
    fd = proc.stdout.fileno()
    while True:
        while b"\n" in buffer:
            line, buffer = buffer.split(b"\n", 1)
            yield line.decode()
        ready, _, _ = select.select([fd], [], [], timeout)
        if not ready:
            yield None
            return
        chunk = os.read(fd, 1 << 16)
        if not chunk:
            return
        buffer += chunk


def _run_items(items: list[dict], job: dict, timeout: float, log) -> list[dict]:
    """Outcome of every item: {"result"} or {"crash": returncode} or {"hang": timeout}; a new
    worker takes over after a crash or a hang."""
    outcomes: list[dict] = []
    env = {**{k: v for k, v in os.environ.items() if k != "PYTHONPATH"}, "OPENBLAS_NUM_THREADS": "1"}
    while len(outcomes) < len(items):
        rest = items[len(outcomes) :]
        with tempfile.TemporaryFile() as err:
            proc = subprocess.Popen(
                [sys.executable, str(Path(__file__).resolve()), "--worker"],
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                stderr=err,
                env=env,
                start_new_session=True,
            )
            proc.stdin.write(json.dumps({**job, "items": rest}).encode())
            proc.stdin.close()
            running, hung = None, False
            for line in _lines(proc, timeout):
                if line is None:
                    hung = True
                    break
                msg = json.loads(line)
                if "start" in msg:
                    running = msg["start"]
                else:
                    outcomes.append({"result": msg["result"]})
                    running = None
            if hung:
                os.killpg(proc.pid, signal.SIGKILL)
            code = proc.wait()
            if running is not None or (code != 0 and len(outcomes) < len(items)):
                err.seek(0)
                tail = err.read()[-2000:].decode(errors="replace")
                kind = "hang" if hung else "crash" if code < 0 else "worker error"
                outcomes.append({"hang": timeout} if hung else {kind: code, "stderr": tail})
                log(f"  {rest[running or 0]['fmu']} sequence {rest[running or 0].get('index')}: {kind} (exit {code})")
    return outcomes


def _extract(paths: dict, root: Path) -> dict:
    from fmpy import extract

    return {ident: str(extract(str(path), unzipdir=str(root / ident))) for ident, path in paths.items()}


def _judge(items: list[dict], outcomes: list[dict]) -> dict:
    summary = {"sequences": len(items), "calls": 0, "counts": {}, "crashes": [], "hangs": [], "findings": []}
    for item, out in zip(items, outcomes):
        where = {"fmu": item["fmu"], "index": item.get("index")}
        if "crash" in out:
            summary["crashes"].append({**where, "exit": out["crash"], "stderr": out["stderr"]})
        elif "hang" in out:
            summary["hangs"].append(where)
        elif "worker error" in out:
            summary["findings"].append({**where, "kind": "harness", "message": out["stderr"]})
        else:
            res = out["result"]
            summary["calls"] += res["calls"]
            for key, n in res["counts"].items():
                summary["counts"][key] = summary["counts"].get(key, 0) + n
            summary["findings"] += [{**where, **f} for f in res["findings"]]
    return summary


def run_items(
    items: list[dict], paths: dict, seed: int = 0, timeout: float = 120.0, batch: int = 50, log=lambda text: None
) -> dict:
    """Run ``items`` ({"fmu", "index"} or {"fmu", "calls"}) on the FMUs ``paths`` (model
    identifier -> .fmu) in workers of ``batch`` items; returns the summary (``_judge``)."""
    with tempfile.TemporaryDirectory(prefix="fmu_fuzz_") as tmp:
        root = Path(tmp)
        (root / "work").mkdir()
        job = {
            "seed": seed,
            "work": str(root / "work"),
            "folders": _extract({k: paths[k] for k in {i["fmu"] for i in items}}, root),
        }
        outcomes = []
        for start in range(0, len(items), batch):
            outcomes += _run_items(items[start : start + batch], job, timeout, log)
            log(f"  {start + min(batch, len(items) - start)} / {len(items)} sequences")
        return _judge(items, outcomes)


def run_fuzz(paths: dict, seed: int, sequences: int, fmus=FMUS, **kw) -> dict:
    """The fuzz: ``sequences`` sequences of ``seed`` over ``fmus`` in turn (``run_items``)."""
    items = [{"fmu": fmus[i % len(fmus)], "index": i} for i in range(sequences)]
    return run_items(items, paths, seed=seed, **kw)


def replay(paths: dict, fmu: str, calls: list[list], timeout: float = 120.0, index: int = 0) -> dict:
    """One explicit call sequence (a regression case) in a worker; the summary. ``index``
    seeds the runner's choice among several FMU states (as sequence ``index`` of the fuzz)."""
    return run_items([{"fmu": fmu, "calls": calls, "index": index}], paths, timeout=timeout)


def _signature(s: dict) -> set:
    """What went wrong in a summary, to compare replays: crash / hang / (kind, function)."""
    return (
        ({"crash"} if s["crashes"] else set())
        | ({"hang"} if s["hangs"] else set())
        | {(f["kind"], f.get("function")) for f in s["findings"]}
    )


def shrink(
    paths: dict, fmu: str, calls: list[list], timeout: float = 60.0, index: int = 0, log=lambda text: None
) -> list[list]:
    """A shortest sub-sequence of ``calls`` (greedy: chunks, then single calls removed while
    the replay still shows the first failure of the original) for a regression test."""
    target = sorted(_signature(replay(paths, fmu, calls, timeout, index)), key=str)
    if not target:
        return calls
    want = target[0]
    size = max(1, (len(calls) - 2) // 2)
    while size >= 1:
        i = 1
        while i < len(calls) - 1:
            trial = calls[:i] + calls[i + size :]
            if want in _signature(replay(paths, fmu, trial, timeout, index)):
                calls = trial
                log(f"  {len(calls)} calls")
            else:
                i += size
        size //= 2
    return calls


def summary_text(s: dict, seed: int, wall: float) -> str:
    """The counts by status and by function, the findings and the RESULT line."""
    by_status: dict[str, int] = {}
    refusals: dict[str, int] = {}
    from _fuzz_calls import STATUS

    for key, n in s["counts"].items():
        if key.startswith("("):  # "(warnings logged)": fmi2OK calls that logged a warning
            continue
        _function, _, status = key.rpartition(" ")
        by_status[status] = by_status.get(status, 0) + n
        if status in ("discard", "error", "fatal"):
            refusals[key] = n
    lines = [
        f"seed {seed}: {s['sequences']} sequences, {s['calls']} calls, {wall:.0f} s",
        "status: " + ", ".join(f"{k} {by_status.get(k, 0)}" for k in STATUS[:5]),
        "refusals by function:",
    ]
    lines += [f"  {k}: {n}" for k, n in sorted(refusals.items(), key=lambda kv: -kv[1])]
    unnamed = sum(f["kind"] == "unnamed refusal" for f in s["findings"])
    fatal = sum(f["kind"] == "fatal" for f in s["findings"])
    for f in s["crashes"] + s["hangs"] + s["findings"][:40]:
        lines.append(f"FINDING {json.dumps(f)[:600]}")
    lines.append(
        f"RESULT sequences={s['sequences']} calls={s['calls']} ok={by_status.get('ok', 0)} "
        f"warning={by_status.get('warning', 0)} discard={by_status.get('discard', 0)} "
        f"error={by_status.get('error', 0)} fatal={by_status.get('fatal', 0)} crashes={len(s['crashes'])} "
        f"hangs={len(s['hangs'])} unexpected_fatal={fatal} unnamed_refusals={unnamed} "
        f"ok_with_warning={s['counts'].get('(warnings logged)', 0)} "
        f"findings={len(s['findings'])} wall={wall:.0f}"
    )
    return "\n".join(lines)


def _main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--sequences", type=int, default=2000)
    ap.add_argument("--fmu-dir", default=None, help="folder of the .fmu files (default: built as build-fmus does)")
    ap.add_argument("--only", default=None, help="comma-separated model identifiers (default: all nine)")
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds one sequence may take (hang)")
    ap.add_argument("--batch", type=int, default=50, help="sequences per worker process")
    ap.add_argument("--json", default=None, help="write the summary there")
    ap.add_argument(
        "--shrink",
        default=None,
        metavar="FMU:INDEX",
        help="print the shortest sub-sequence of that sequence of --seed that still fails",
    )
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        _worker()
        return 0
    from brakesqueal.cosim.build import build_fmus, fmu_paths

    paths = fmu_paths(Path(args.fmu_dir)) if args.fmu_dir else build_fmus()
    fmus = tuple(args.only.split(",")) if args.only else FMUS
    paths = {k: Path(v) for k, v in paths.items()}
    if args.shrink:
        from _fuzz_calls import generate
        from fmpy import read_model_description

        fmu, index = args.shrink.split(":")
        calls = generate(read_model_description(str(paths[fmu])), args.seed, int(index))
        print(json.dumps(shrink(paths, fmu, calls, args.timeout, int(index), log=print)))
        return 0
    t0 = time.perf_counter()
    s = run_fuzz(
        paths,
        args.seed,
        args.sequences,
        fmus=fmus,
        timeout=args.timeout,
        batch=args.batch,
        log=lambda text: print(text, flush=True),
    )
    print(summary_text(s, args.seed, time.perf_counter() - t0))
    if args.json:
        Path(args.json).write_text(json.dumps(s, indent=1))
    return 1 if s["crashes"] or s["hangs"] or s["findings"] else 0


if __name__ == "__main__":
    sys.exit(_main())
