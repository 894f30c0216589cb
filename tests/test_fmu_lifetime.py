"""Lifetimes in a host process (two crashes of host processes, fixed): log messages reach the instance
that sent them, also after other instances are gone, and the FMU binaries touch no freed
memory when the process exits.

Two defects were behind the segfaults and "corrupted double-linked list" aborts of whole test
runs (docs/fmus.md, "Two crashes of host processes"):
- fmpy's native logging proxy keeps one Python logger per process; a logger per instance,
  once its instance was collected, was called by later FMUs' messages (segfault in
  fmi2SetRealInputDerivatives of a later test). Fixed by ``brakesqueal.cosim.fmu_log``.
- pythonfmu 0.7.0 resets its namespace-scope ``std::shared_ptr`` pyState in a library
  destructor that runs after the C++ exit handlers destroyed it (a use after free at exit).
  Fixed in ``python_slaves/fmi2_wrapper.c`` (release_python_state).

Each case runs in a process of its own (a crash must fail the test, not end pytest).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import textwrap

import pytest

from brakesqueal.cosim.build import build_fmus


@pytest.fixture(scope="module")
def fmus():
    """The repository's FMUs (built when stale, as `make test` does first)."""
    return build_fmus()


def _run(argv: list[str], code: str, timeout: float, **env_extra: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    return subprocess.run(
        argv + ["-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**env, "OPENBLAS_NUM_THREADS": "1", **env_extra},
    )


_ROUTING = """
    import gc, json
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave
    from brakesqueal.cosim.fmu import FmuInstance
    path = {path!r}

    def refuse(fmu, vr):
        fmu.setReal([vr], [-5.0]); fmu.setupExperiment(startTime=0.0); fmu.enterInitializationMode()
        try:
            fmu.exitInitializationMode()
        except FMICallException:
            pass

    a, b = FmuInstance(path, "a"), FmuInstance(path, "b")
    vr = a.vr("speed_rpm")
    refuse(a.fmu, vr)
    counts = [len(a.messages), len(b.messages)]
    refuse(b.fmu, vr)
    counts += [len(a.messages), len(b.messages)]
    a.close(); del a; gc.collect()
    md = read_model_description(path)
    c = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier="RigDrive", instanceName="c")
    c.instantiate()  # fmpy's default callbacks, through the same native proxy
    refuse(c, vr)
    c.freeInstance()
    after_c = len(b.messages)
    try:  # b, still refusing, logs again after a is gone
        b.fmu.exitInitializationMode()
    except FMICallException:
        pass
    print(json.dumps({{"counts": counts, "after_c": after_c, "again": len(b.messages), "text": b.messages[0][1]}}))
"""


@pytest.mark.validation
def test_log_messages_reach_their_own_instance_after_others_are_gone(fmus):
    """Documented interface (FMI 2.0 Sec. 2.1.5, componentEnvironment handed back to the
    logger): two FmuInstances of RigDrive each refuse speed_rpm = -5; each message reaches only
    the instance that sent it (1 for a, then 1 for b, a unchanged); after ``a`` is closed and
    collected, an fmpy instance with fmpy's default callbacks logs its refusal (to stdout)
    without crashing the process and without reaching ``b``, and ``b`` still gets its own next
    message. Before brakesqueal.cosim.fmu_log
    both messages went to the newest instance's logger."""
    res = _run([sys.executable], _ROUTING.format(path=str(fmus["RigDrive"])), timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    out = json.loads(res.stdout.strip().splitlines()[-1])
    assert out["counts"] == [1, 0, 1, 1], out
    assert out["after_c"] == 1 and out["again"] == 2
    assert "speed_rpm = -5.0 is invalid" in out["text"]
    assert "speed_rpm = -5.0 is invalid" in res.stdout  # the fmpy instance's own message, printed by fmpy


def _fmu_errors(log: str) -> list[str]:
    """valgrind error records (separated by its empty "==pid== " lines) of invalid accesses
    whose stacks pass through the FMU's binaries."""
    records = re.split(r"==\d+== \n", log)
    return [
        r
        for r in records
        if ("Invalid" in r or "free'd" in r)
        and ("_pythonfmu.so" in r or "RigDrive.so" in r or "finalizePythonInterpreter" in r)
    ]


_CYCLE = """
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description({path!r}); d = extract({path!r})
    for name in ("a", "b"):
        s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="RigDrive", instanceName=name)
        s.instantiate(); s.setupExperiment(startTime=0); s.enterInitializationMode(); s.exitInitializationMode()
        s.doStep(0, 1e-5); s.terminate(); s.freeInstance()
    s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="RigDrive", instanceName="live")
    s.instantiate()  # left live at exit
    print("done")
"""


@pytest.mark.slow
@pytest.mark.validation
def test_no_invalid_memory_access_of_the_fmu_binaries_at_exit(fmus):
    """Second implementation of the check (valgrind memcheck): instances made, stepped and
    freed, one left live, then a normal interpreter exit; no invalid read, write or free whose
    stack passes through the FMU's binaries (the pythonfmu binary or our wrapper). Before the
    wrapper's release_python_state valgrind showed "Invalid read of size 4 at
    finalizePythonInterpreter ... 8 bytes inside a block of size 128 free'd" every run. Errors
    elsewhere (the loader's strncmp reading past short strings, CPython's GC) are not counted."""
    valgrind = shutil.which("valgrind") or pytest.skip("valgrind is not installed")
    res = _run(
        [valgrind, "--error-limit=no", "--num-callers=40", "--trace-children=no", sys.executable],
        _CYCLE.format(path=str(fmus["RigDrive"])),
        timeout=1800,
        PYTHONMALLOC="malloc",
    )  # CPython's own allocator would hide the heap from valgrind
    assert res.returncode == 0 and "done" in res.stdout, res.stderr[-3000:]
    bad = _fmu_errors(res.stderr)
    assert not bad, bad[0][-3000:]
    assert "ERROR SUMMARY" in res.stderr  # valgrind ran to the end
