"""Extreme and malformed scenario input: every key has a stated range, a
value outside it is refused with the one-line ParameterError, nothing hangs.

The mutation experiment lives here: :func:`mutations` sets each key of every
section of the default scenario (scenarios/fig5_5_tuned.toml) to a negative, zero, small,
tiny, large, huge, NaN, inf or wrong-type value, adds unknown keys and duplicates sections;
:func:`run_case` gives one mutated file to ``brakesqueal cea FILE --json`` in a forked child
with a CPU and memory limit and a wall-clock timeout. Every case must either run (exit 0,
valid JSON) or be refused cleanly (exit 2, one line ``brakesqueal: error: KEY = VALUE is
invalid: RANGE``). ``python tests/test_robustness_inputs.py [--all]`` prints the counts.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import random
import re
import resource
import signal
import sys
import tempfile
import time
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest

from brakesqueal.errors import ParameterError
from brakesqueal.scenario import parse_scenario, read_toml
from brakesqueal.scenario import spec as scenario_module

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "scenarios" / "fig5_5_tuned.toml"
SEED = 14  # fixed seed of the seeded subset of the mutation experiment
CLEAN = re.compile(r"^brakesqueal: error: \S+ = .+ is invalid: .+$")


def schema() -> dict:
    """section -> {key: default} of every scenario key (the spec dataclasses; the friction
    table of the default law under ``contact.friction``)."""
    out = {}
    for sec, cls in scenario_module._SPECS.items():
        keys = {}
        for f in dataclasses.fields(cls):
            if f.name in ("friction", "mistuning"):
                continue
            default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
            keys[f.name] = default
        out[sec] = keys
    from brakesqueal.components.friction import ThesisFriction

    out["contact.friction"] = {f.name: getattr(ThesisFriction(), f.name) for f in dataclasses.fields(ThesisFriction)}
    return out


def toml_value(v) -> str:
    """TOML text of a Python value (floats keep nan / inf literals)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(type(v))


def with_key(text: str, section: str, key: str, value_text: str) -> str:
    """``text`` (a scenario file) with ``[section] key = value_text`` set (added if absent)."""
    lines = text.splitlines()
    head = f"[{section}]"
    start = next((i for i, ln in enumerate(lines) if ln.strip() == head), None)
    if start is None:
        return text.rstrip("\n") + f"\n\n{head}\n{key} = {value_text}\n"
    end = next((i for i in range(start + 1, len(lines)) if lines[i].lstrip().startswith("[")), len(lines))
    for i in range(start + 1, end):
        if re.match(rf"\s*{re.escape(key)}\s*=", lines[i]):
            lines[i] = f"{key} = {value_text}"
            return "\n".join(lines) + "\n"
    lines.insert(end, f"{key} = {value_text}")
    return "\n".join(lines) + "\n"


def _values(default):
    """(label, value) mutations of one key by the type of its default."""
    if isinstance(default, bool):
        return [("wrong_type", 1), ("wrong_type_str", "yes")]
    if isinstance(default, int):
        return [
            ("negative", -default or -1),
            ("zero", 0),
            ("huge", 10**9),
            ("wrong_type", 1.5),
            ("wrong_type_str", "abc"),
        ]
    if isinstance(default, float):
        d = default if default != 0.0 else 1.0
        return [
            ("negative", -d),
            ("zero", 0.0),
            ("three", 3.0),
            ("small", d * 1e-6),
            ("tiny", 1e-300),
            ("large", d * 1e6),
            ("huge", 1e300),
            ("nan", math.nan),
            ("inf", math.inf),
            ("-inf", -math.inf),
            ("wrong_type", "abc"),
            ("bool", True),
        ]
    if isinstance(default, str):
        return [("unknown_choice", "no_such_value"), ("wrong_type", 3.0), ("empty", "")]
    if isinstance(default, tuple):
        first = default[0] if default else 1.0
        return [
            ("wrong_type", 3.0),
            ("empty", []),
            ("one", [first]),
            ("negative_entry", [-x for x in default] or [-1.0]),
            ("nan_entry", [math.nan] * max(len(default), 1)),
            ("huge_entry", [1e300] * max(len(default), 1)),
            ("strings", ["a", "b"]),
        ]
    return []


def mutations() -> list[tuple[str, str]]:
    """All mutated files: (case id, TOML text), in a fixed order."""
    base = DEFAULT.read_text()
    cases = []
    for sec, keys in schema().items():
        for key, default in keys.items():
            if sec == "disc" and key == "modal_file" or sec == "pin" and key == "modal_file":
                continue  # supplier files: tests/test_robustness_files.py
            for label, v in _values(default):
                cases.append((f"{sec}.{key}={label}", with_key(base, sec, key, toml_value(v))))
    for sec in ("disc", "pin", "contact", "load", "drive", "simulation", "contact.friction"):
        cases.append((f"{sec}+extra_key", with_key(base, sec, "no_such_key", "1.0")))
        cases.append((f"{sec}+duplicated_section", base + f"\n[{sec}]\nthickness = 0.02\n"))
    cases.append(("top+extra_key", "no_such_key = 1\n" + base))
    cases.append(("top+extra_section", base + "\n[no_such_section]\nx = 1\n"))
    cases.append(("disc.thickness+duplicated_key", with_key(base, "disc", "thickness", "0.02\nthickness = 0.03")))
    return cases


def seeded_subset(n: int = 120, seed: int = SEED) -> list[tuple[str, str]]:
    """The seeded experiment: ``n`` of :func:`mutations` drawn with ``seed``."""
    cases = mutations()
    return random.Random(seed).sample(cases, min(n, len(cases)))


def _child(path: str, out: str, err: str, cpu_s: float, mem_bytes: int) -> None:
    resource.setrlimit(resource.RLIMIT_CPU, (int(cpu_s), int(cpu_s) + 5))
    resource.setrlimit(resource.RLIMIT_AS, (mem_bytes, mem_bytes))
    from brakesqueal.cli import main

    with open(out, "w") as fo, open(err, "w") as fe, redirect_stdout(fo), redirect_stderr(fe):
        try:
            rc = main(["cea", path, "--json"])
        except SystemExit as exc:
            rc = exc.code if isinstance(exc.code, int) else 1
        except BaseException as exc:  # the outcome under test: an uncaught exception
            print(f"UNCAUGHT {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}", file=fe)
            rc = 99
    os._exit(rc or 0)


def run_case(text: str, timeout_s: float = 60.0, mem_bytes: int = 4 << 30) -> tuple[str, str]:
    """(outcome, detail) of ``brakesqueal cea FILE --json`` on ``text`` in a forked child:
    'ran', 'refused' (clean one-line error) or 'failed' (anything else, timeout included)."""
    with tempfile.TemporaryDirectory() as tmp:
        path, out, err = (os.path.join(tmp, n) for n in ("case.toml", "out", "err"))
        Path(path).write_text(text)
        pid = os.fork()
        if pid == 0:  # pragma: no cover - child
            try:
                _child(path, out, err, timeout_s, mem_bytes)
            finally:
                os._exit(98)
        t0 = time.monotonic()
        while True:
            done, status = os.waitpid(pid, os.WNOHANG)
            if done:
                break
            if time.monotonic() - t0 > timeout_s:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                return "failed", f"timeout after {timeout_s:g} s"
            time.sleep(0.02)
        rc = os.waitstatus_to_exitcode(status)
        stderr = Path(err).read_text() if os.path.exists(err) else ""
        stdout = Path(out).read_text() if os.path.exists(out) else ""
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    if rc == 0:
        try:
            json.loads(stdout)
        except ValueError:
            return "failed", "exit 0 without valid JSON"
        return "ran", ""
    if rc == 2 and len(lines) == 1 and CLEAN.match(lines[0]):
        return "refused", lines[0]
    tail = lines[-1] if lines else ""
    return "failed", f"exit {rc}: {tail[:200]}"


def warm() -> None:
    """Import the CLI and build the default system once in this process, so that forked cases
    pay neither the imports nor the modal models of unchanged bodies (lru caches)."""
    import brakesqueal.analysis.cea  # noqa: F401
    import brakesqueal.cli.analysis  # noqa: F401
    import brakesqueal.cli.commands  # noqa: F401

    parse_scenario(read_toml(DEFAULT), str(DEFAULT.parent)).build_system()


def experiment(cases, timeout_s: float = 60.0, log=None) -> dict:
    """Run every case; counts per outcome and the failed cases."""
    warm()
    counts = {"ran": 0, "refused": 0, "failed": 0}
    failed = []
    for cid, text in cases:
        t0 = time.monotonic()
        outcome, detail = run_case(text, timeout_s)
        counts[outcome] += 1
        if outcome == "failed":
            failed.append((cid, detail))
        if log is not None:
            print(f"{outcome:8s} {time.monotonic() - t0:6.1f}s {cid}: {detail}", file=log, flush=True)
    return {"cases": len(cases), **counts, "failed_cases": failed}


# tests ------------------------------------------------------------------------------------
class Deadline:
    """Raise TimeoutError in the main thread after ``seconds`` of wall time (ITIMER_REAL): a
    case that would hang fails instead."""

    def __init__(self, seconds: float):
        self.seconds = seconds

    def _fire(self, signum, frame):
        raise TimeoutError(f"no answer within {self.seconds:g} s")

    def __enter__(self):
        self._old = signal.signal(signal.SIGALRM, self._fire)
        signal.setitimer(signal.ITIMER_REAL, self.seconds)
        return self

    def __exit__(self, *exc):
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, self._old)
        return False


def parsed(text: str):
    """The Scenario of a TOML text (ParameterError for a refused one)."""
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "case.toml"
        p.write_text(text)
        return parse_scenario(read_toml(p), tmp)


@pytest.mark.validation
def test_reported_case_max_frequency_3():
    """A reported case: `[disc] max_frequency = 3` (no plate mode below 3 Hz) gave "operands could not
    be broadcast together with shapes (0,0) (1,13)" in `brakesqueal cea`. Expected (the
    documented interface): the system build that cea makes raises the one-line ParameterError
    naming disc.max_frequency, the value and the valid range, which starts at the plate's lowest
    mode (666 Hz: the (1,0) mode, lambda = 1.78 for b/a = 0.076, eq. 3.4)."""
    sc = parsed(with_key(DEFAULT.read_text(), "disc", "max_frequency", "3.0"))
    with Deadline(30.0), pytest.raises(ParameterError) as info:
        sc.build_system()
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith("disc.max_frequency = 3.0 is invalid: no plate mode")
    low = float(re.search(r"lowest mode ([0-9.]+) Hz", msg).group(1))
    assert 600.0 < low < 700.0
    assert re.search(rf"must lie in \[{low:g}, [0-9.e+]+\] Hz", msg)


@pytest.mark.validation
def test_reported_case_youngs_modulus_3():
    """A reported case: `[disc] youngs_modulus = 3` hung in the plate's root search (~5e6 modes below
    20 kHz). Expected: refused while the file is read (CPU < 1 s), naming the key, the value and
    the stated range [1e5, 1.2e12] Pa (brakesqueal.errors.YOUNGS_MODULUS_RANGE: rubber to
    diamond)."""
    text = with_key(DEFAULT.read_text(), "disc", "youngs_modulus", "3.0")
    t0 = time.process_time()
    with Deadline(30.0), pytest.raises(ParameterError) as info:
        parsed(text)
    assert time.process_time() - t0 < 1.0
    assert str(info.value) == "disc.youngs_modulus = 3.0 is invalid: must lie in [100000, 1.2e+12] Pa"


@pytest.mark.validation
def test_mode_cap_refuses_before_the_root_search():
    """A disc that would need more than MAX_MODES modes below max_frequency is refused before
    any root search (CPU < 1 s), with the estimated number of modes and the highest valid
    max_frequency. Expected number: the estimate N = (1 - (b/a)^2) lambda^2 / 4 + 2 lambda of
    brakesqueal.modal.plate.estimated_mode_count (Weyl's law, eq. 3.4), checked here against
    the root search's 31 modes at 20 kHz for the default disc (estimate 43, an upper one)."""
    from brakesqueal.errors import MAX_MODES
    from brakesqueal.modal.plate import AnnularPlate, estimated_mode_count

    plate = AnnularPlate()
    assert 31 <= estimated_mode_count(plate, 20000.0) <= 1.5 * 31
    sc = parsed(with_key(DEFAULT.read_text(), "disc", "max_frequency", "1e7"))
    t0 = time.process_time()
    with pytest.raises(ParameterError) as info:
        sc.build_disc()
    assert time.process_time() - t0 < 1.0
    msg = str(info.value)
    assert msg.startswith("disc.max_frequency = 10000000.0 is invalid: this plate would need about ")
    need = float(re.search(r"about ([0-9.e+]+) modes", msg).group(1))
    assert need == pytest.approx(estimated_mode_count(plate, 1e7), rel=1e-2) and need > MAX_MODES
    top = float(re.search(r"must be <= ([0-9.e+]+) Hz", msg).group(1))
    assert estimated_mode_count(plate, top) == pytest.approx(MAX_MODES, rel=1e-3)


@pytest.mark.validation
def test_memory_is_estimated_before_the_allocation(monkeypatch):
    """The pin's dense FE matrices (6 (elements + 1) DOFs, ~6 matrices of 8 bytes per entry)
    are estimated before they are allocated: with BRAKESQUEAL_MEMORY_LIMIT at 1 MB, 60
    elements (366 DOFs, 6.4 MB) are refused naming pin.elements and the memory; a billion
    elements are refused by the stated range [4, 1000] (MAX_ELEMENTS) without any allocation;
    a run of 1e12 output samples is refused naming simulation.sample_rate."""
    from brakesqueal.modal.beam import BeamSection

    monkeypatch.setenv("BRAKESQUEAL_MEMORY_LIMIT", "1e6")
    with pytest.raises(
        ParameterError,
        match=r"^pin\.elements = 60 is invalid: must be an integer in \[4, 1000\] "
        r"\(would need 6\.43 MB of memory, more than the 1 MB allowed",
    ):
        BeamSection(elements=60)
    monkeypatch.delenv("BRAKESQUEAL_MEMORY_LIMIT")
    with pytest.raises(ParameterError, match=r"^pin\.elements = 1000000000 is invalid: must lie in \[4, 1000\]$"):
        BeamSection(elements=10**9)
    text = with_key(with_key(DEFAULT.read_text(), "simulation", "stop_time", "1e4"), "simulation", "sample_rate", "1e8")
    with pytest.raises(ParameterError, match=r"^simulation\.sample_rate = 100000000\.0 is invalid: .* output samples"):
        parsed(text)


@pytest.mark.validation
def test_every_mutation_parses_or_is_refused_by_name():
    """All mutations of the experiment (every key x negative, zero, 3, small, tiny, large,
    huge, NaN, +-inf, wrong types; unknown keys; duplicated sections and keys) through the
    scenario validation in this process: each parses or raises ParameterError whose message
    is 'KEY = VALUE is invalid: RANGE' (the documented interface, brakesqueal.errors), within
    a deadline of 5 s per case; building the bodies is left to the slow tier (CLI experiment)."""
    refused = 0
    for cid, text in mutations():
        with Deadline(5.0):
            try:
                parsed(text)
            except ParameterError as exc:
                refused += 1
                assert re.match(r"^\S+ = .+ is invalid: .+$", str(exc)), (cid, str(exc))
    assert refused > len(mutations()) // 2


@pytest.mark.validation
@pytest.mark.slow
def test_mutation_experiment_through_the_cli():
    """The mutation experiment in full: every mutation (:func:`mutations`) given to `brakesqueal
    cea FILE --json` in a forked child (timeout 120 s, 4 GB): each runs (exit 0, JSON) or is
    refused with one clean line (exit 2). Before the stated ranges 41 of 643 failed: 29
    uncaught exceptions, 11 past a 25 s timeout (3 of them valid discs), 1 refusal under
    RuntimeWarnings; after: 0 (122 ran, 521 refused; docs/robustness.md)."""
    result = experiment(mutations(), 120.0)
    assert result["failed"] == 0, result["failed_cases"]


if __name__ == "__main__":
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    everything = "--all" in sys.argv
    chosen = mutations() if everything else seeded_subset()
    result = experiment(chosen, float(os.environ.get("BRAKESQUEAL_CASE_TIMEOUT", "60")), log=sys.stdout)
    print(json.dumps({k: v for k, v in result.items()}, indent=1))


@pytest.mark.validation
def test_positive_check_agrees_with_the_fmu_min():
    """Documented interface (docs/fmus.md "min / max"): a parameter checked "> 0" gets min = the
    smallest normal double (2.2250738585072014e-308, sys.float_info.min) in the FMUs'
    modelDescription.xml (schema.Param.fmi_bounds); the check refuses exactly what lies below that
    min: the subnormal 5e-324 and 1e-310 are refused naming the key, the min itself is accepted."""
    from brakesqueal.errors import check_positive
    from brakesqueal.schema import Param

    lowest = Param("h", 1.0, sign="positive").fmi_bounds()[0]  # the min the FMUs declare for "> 0"
    assert lowest == sys.float_info.min
    assert check_positive("disc.thickness", lowest, "m") == lowest
    for tiny in (5e-324, 1e-310):
        with pytest.raises(
            ParameterError,
            match=r"^disc.thickness = .* is invalid: must be > 0 m and a "
            r"normal double \(>= 2.2250738585072014e-308\)$",
        ):
            check_positive("disc.thickness", tiny, "m")


@pytest.mark.validation
def test_run_too_short_to_analyse_is_refused_before_any_work(tmp_path):
    """Documented interface: a run whose stop time gives fewer samples than its analysis needs
    (runner._MIN_SAMPLES = 2000) is refused before the system is built (CPU < 1 s), naming
    simulation.stop_time and the shortest valid value (1999 / 1e5 Hz = 0.01999 s); nothing is
    written. Before, the run was made and then refused as "contact lost"."""
    from brakesqueal.studies.run.runner import run_scenario

    text = with_key(
        with_key(DEFAULT.read_text(), "simulation", "stop_time", "0.01"), "simulation", "sample_rate", "100000.0"
    )
    sc = parsed(text)
    t0 = time.process_time()
    with pytest.raises(ParameterError) as info:
        run_scenario(sc, tmp_path / "out", progress=False)
    assert time.process_time() - t0 < 1.0
    assert str(info.value) == (
        "simulation.stop_time = 0.01 is invalid: gives 1001 samples at sample_rate = "
        "100000 Hz; the run's analysis needs 2000: must be >= 0.01999 s"
    )
    assert not (tmp_path / "out").exists()
