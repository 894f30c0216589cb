"""The FMUs as an integrator meets them: a C host without Python,
instantiate / free cycles, two builds in one process, a fresh virtual environment with only
fmpy, numpy and scipy, reproducible builds.

Each scenario runs in its own process (the FMUs' Python modules stay imported in a process).
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import pytest

from brakesqueal.cosim.build import ALL_SLAVES, build_fmus
from brakesqueal.cosim.wrapper import install_wrapper, read_record

# FMUs whose Python needs more than numpy and scipy on the host (docs/fmus.md "Host")
HOST_EXTRA = {"DiscBrake": {"skfem", "pyuff"}}  # the pads' hex20 FE is built at initialization; pyuff:
# imported where installed (modal/uff.py guards the import), used only for supplier pad files

HERE = Path(__file__).resolve().parent
RPM = 4.0  # RigDrive's default speed_rpm (scenario default, thesis Sec. 5.4.1)


@pytest.fixture(scope="module")
def fmus():
    """The repository's FMUs (built when stale, as `make test` does first)."""
    return build_fmus()


def _unzip(fmu: Path, folder: Path) -> Path:
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder)
    return folder


def _python(code: str, timeout: float = 600, python: str = sys.executable) -> str:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    res = subprocess.run(
        [python, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**env, "OPENBLAS_NUM_THREADS": "1"},
    )
    assert res.returncode == 0, res.stderr[-3000:]
    return res.stdout


@pytest.mark.validation
def test_c_host_runs_an_fmu(fmus, tmp_path):
    """Documented recipe (docs/fmus.md "FMUs in other hosts"): a C program that dlopens the binary,
    with an empty environment (nothing about Python set by hand), instantiates, initializes,
    steps three times, reads the outputs, frees and exits with status 0 (no crash at exit).
    Expected: the drive's speed output equals 2 pi RPM / 60 rad/s (its default 4 rev/min)."""
    cc = shutil.which("cc") or shutil.which("gcc") or pytest.skip("no C compiler")
    host = tmp_path / "fmu_host"
    subprocess.run([cc, "-std=c11", "-O2", "-o", str(host), str(HERE / "c_host" / "fmu_host.c"), "-ldl"], check=True)
    folder = _unzip(fmus["RigDrive"], tmp_path / "RigDrive")
    rec = read_record(fmus["RigDrive"])
    speed = next(v.split()[0] for v in rec["var"] if v.split()[-1] == "speed")
    res = subprocess.run(
        [str(host), str(folder), "RigDrive", rec["guid"], "3", "1e-5", speed],
        capture_output=True,
        text=True,
        timeout=300,
        env={"PATH": "/usr/bin:/bin"},
    )
    assert res.returncode == 0, res.stderr[-3000:]
    rows = [list(map(float, line.split())) for line in res.stdout.splitlines()]
    assert len(rows) == 3 and math.isclose(rows[-1][0], 3e-5)
    assert all(math.isclose(r[1], 2 * math.pi * RPM / 60, rel_tol=1e-12) for r in rows)


_CYCLES = """
    import gc, os, sys
    from fmpy import read_model_description, extract
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description({fmu!r}); d = extract({fmu!r})
    def rss():
        return int(open("/proc/self/statm").read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    def cycle():
        s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="RigDrive", instanceName="x")
        s.instantiate(); s.setupExperiment(startTime=0); s.enterInitializationMode(); s.exitInitializationMode()
        s.doStep(0, 1e-5); st = s.getFMUstate(); s.setFMUstate(st); s.freeFMUstate(st); s.terminate()
        s.freeInstance()
    for _ in range(20):
        cycle()
    gc.collect(); p0, r0 = len(sys.path), rss()
    for _ in range({n}):
        cycle()
    gc.collect()
    print(len(sys.path) - p0, (rss() - r0) / {n})
"""


def _cycles(fmu: Path, n: int) -> tuple[int, float]:
    growth, per_cycle = _python(_CYCLES.format(fmu=str(fmu), n=n)).split()
    return int(growth), float(per_cycle)


@pytest.mark.validation
def test_instantiate_free_cycles_do_not_grow_sys_path(fmus):
    """Documented interface: 100 instantiate / initialize / step / state / free cycles leave
    sys.path as it was (pythonfmu 0.7.0 alone adds one entry per instance) and RSS grows by
    less than 8 kB per cycle over so few cycles (about 14 kB before this wrapper; the
    1000-cycle test below bounds it at 3 kB)."""
    growth, per_cycle = _cycles(fmus["RigDrive"], 100)
    assert growth == 0
    assert per_cycle < 8e3


@pytest.mark.slow
@pytest.mark.validation
def test_thousand_cycles_without_growth(fmus):
    """As above, over 1000 cycles: sys.path unchanged, RSS < 3 kB per cycle
    (measured 1.8 kB: what remains leaks in pythonfmu 0.7.0 and fmpy per load)."""
    growth, per_cycle = _cycles(fmus["RigDrive"], 1000)
    assert growth == 0 and per_cycle < 3e3


_TWO_BUILDS = """
    import ctypes
    from fmpy import read_model_description, extract
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, defaultCallbacks
    from fmpy.logging import addLoggerProxy
    messages = []
    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(lambda env, n, status, cat, msg: messages.append((status, cat, msg.decode())))
    cb.allocateMemory, cb.freeMemory = defaultCallbacks.allocateMemory, defaultCallbacks.freeMemory
    addLoggerProxy(ctypes.byref(cb))
    def run(path):
        md = read_model_description(path)
        s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier="RigDrive", instanceName="x")
        try:
            s.instantiate(callbacks=cb)
        except Exception:
            return "refused"
        s.setupExperiment(startTime=0); s.enterInitializationMode(); s.exitInitializationMode(); s.doStep(0, 1e-5)
        return s
    a = run({a!r})
    for path in {others!r}:
        print(run(path))
    a.doStep(1e-5, 1e-5)
    print(a.getReal([4])[0])
    for status, category, text in messages:
        print(status, category.decode(), text.replace(chr(10), " "))
"""


@pytest.mark.validation
def test_two_builds_in_one_process(fmus, tmp_path):
    """Documented interface: a second build of RigDrive with other brakesqueal code (a changed
    file, re-wrapped so its record says so) is refused in a process that runs the first (fmi2Error
    logged, fmi2Instantiate returns NULL), and so is a copy modified after its build; the first
    instance steps on and gives its 2 pi RPM / 60 rad/s."""
    folder = _unzip(fmus["RigDrive"], tmp_path / "b")
    (folder / "resources" / "brakesqueal" / "__init__.py").open("a").write("MARK = 'other build'\n")
    tampered = tmp_path / "tampered.fmu"
    shutil.make_archive(str(tampered.with_suffix("")), "zip", folder)
    tampered.with_suffix(".zip").rename(tampered)
    other = tmp_path / "other.fmu"
    shutil.copy(tampered, other)
    install_wrapper(other, "RigDrive")
    out = _python(_TWO_BUILDS.format(a=str(fmus["RigDrive"]), others=[str(other), str(tampered)])).splitlines()
    assert out[:2] == ["refused", "refused"]
    assert math.isclose(float(out[2]), 2 * math.pi * RPM / 60, rel_tol=1e-12)
    log = "\n".join(out[3:])
    assert "3 logStatusError" in log and "RigDrive: this FMU's bundled brakesqueal" in log and "differs from" in log
    assert "was modified after its build" in log


@pytest.mark.slow
@pytest.mark.validation
def test_fresh_venv_with_fmpy_numpy_scipy_runs_every_fmu(fmus, tmp_path):
    """Documented host requirements: a virtual environment with only fmpy, numpy and scipy
    (no brakesqueal, no pythonfmu) simulates every FMU with its defaults (those of HOST_EXTRA
    need more: not run here): finite outputs; a modal_file there is refused naming the optional
    package pyuff (fmi2Error, not fatal)."""
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = str(venv / "bin" / "python")
    subprocess.run([py, "-m", "pip", "install", "-q", "fmpy", "numpy", "scipy"], check=True, timeout=900)
    plain = [k for k in ALL_SLAVES if k not in HOST_EXTRA]
    code = f"""
        import math, fmpy
        for path in {[str(fmus[k]) for k in plain]!r}:
            res = fmpy.simulate_fmu(path, stop_time=1e-3, output_interval=1e-3)
            assert all(math.isfinite(float(x)) for name in res.dtype.names for x in res[name]), path
            print("ok", path)
    """
    out = _python(code, timeout=900, python=py)
    assert out.count("ok") == len(plain)
    (tmp_path / "modes.uff").write_text("    -1\n")  # pyuff is not installed: refused by name
    code = f"""
        import fmpy
        messages = []
        try:
            fmpy.simulate_fmu({str(fmus["BrakeDisc"])!r}, stop_time=1e-4,
                              start_values={{"modal_file": {str(tmp_path / "modes.uff")!r}}},
                              logger=lambda *a: messages.append(a[-1]))
        except Exception:
            pass
        print(any(b"modal_file" in m and b"needs the Python package pyuff" in m for m in messages))
    """
    assert _python(code, python=py).split()[-1] == "True"


@pytest.mark.slow
@pytest.mark.validation
def test_builds_are_reproducible(tmp_path):
    """Documented interface: building twice from the same sources gives the same bytes."""
    a, b = build_fmus(tmp_path / "a", force=True), build_fmus(tmp_path / "b", force=True)
    for k in ALL_SLAVES:
        assert a[k].read_bytes() == b[k].read_bytes(), k


@pytest.mark.slow
@pytest.mark.validation
def test_installed_package_builds_its_fmus(tmp_path):
    """Documented interface (docs/fmus.md "FMUs in other hosts"): installed the ordinary way
    (``pip install .``, not editable, into a fresh venv) the package builds its seven FMUs,
    into the user cache folder, nothing into the working directory; a built FMU simulates."""
    from brakesqueal.cosim.build import checkout_root

    root = checkout_root() or pytest.skip("not a checkout")
    src = tmp_path / "src"
    shutil.copytree(
        root,
        src,
        ignore=shutil.ignore_patterns(
            ".venv", ".git", "out", "fmus", "build", "docs", "*.egg-info", "__pycache__", ".pytest_cache"
        ),
    )
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = str(venv / "bin" / "python")
    subprocess.run([py, "-m", "pip", "install", "-q", str(src)], check=True, timeout=1800)
    work, cache = tmp_path / "work", tmp_path / "cache"
    work.mkdir()
    env = {**os.environ, "BRAKESQUEAL_CACHE_DIR": str(cache), "OPENBLAS_NUM_THREADS": "1"}
    for key in ("BRAKESQUEAL_FMU_DIR", "PYTHONPATH"):  # the installed package alone
        env.pop(key, None)
    res = subprocess.run(
        [str(venv / "bin" / "brakesqueal"), "build-fmus"],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        timeout=1800,
    )
    assert res.returncode == 0, res.stderr[-3000:]
    built = sorted(cache.glob("fmus/brakesqueal-*/*.fmu"))
    assert sorted(p.stem for p in built) == sorted(ALL_SLAVES)
    assert list(work.iterdir()) == []
    out = _python(f"import fmpy; print(fmpy.simulate_fmu({str(built[0])!r}, stop_time=1e-4)['time'][-1])", python=py)
    assert math.isclose(float(out), 1e-4)


@pytest.mark.validation
def test_slaves_import_nothing_beyond_the_host_requirements():
    """Documented host requirements (docs/fmus.md): an FMU's Python needs only numpy and scipy
    (pyuff for modal_file); DiscBrake also scikit-fem (its pads' FE, HOST_EXTRA). Importing
    every other slave module must not import scikit-fem, matplotlib, pyuff, tqdm, dask or fmpy
    (the fast guard of the slow fresh-venv test: a scenario module once imported the FE solver,
    and every FMU failed to instantiate without scikit-fem), DiscBrake's nothing beyond its own."""
    slaves = sorted(p.stem for p in (HERE.parent / "python_slaves").glob("*_fmu.py"))
    scripts = {script[:-3]: ident for ident, script in ALL_SLAVES.items()}
    groups = [([m for m in slaves if scripts.get(m) not in HOST_EXTRA], set())]
    groups += [([script[:-3]], HOST_EXTRA[ident]) for ident, script in ALL_SLAVES.items() if ident in HOST_EXTRA]
    for modules, allowed in groups:
        code = f"""
            import sys
            sys.path.insert(0, {str(HERE.parent / "python_slaves")!r})
            import importlib
            for name in {modules!r}:
                importlib.import_module(name)
            extra = sorted({{m.split(".")[0] for m in sys.modules}} &
                           {{"skfem", "matplotlib", "pyuff", "tqdm", "dask", "fmpy", "pyarrow"}} - {allowed!r})
            print("extra", extra)
        """
        out = _python(code)
        assert out.strip().splitlines()[-1] == "extra []", (modules, out)
