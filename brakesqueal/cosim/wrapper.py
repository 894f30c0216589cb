"""Our FMI 2.0 wrapper binary for the pythonfmu FMUs (``python_slaves/fmi2_wrapper.c``) and
what it reads in the FMU.

The wrapper becomes the FMU's ``binaries/linux64/<id>.so``; it loads the pythonfmu binary,
moved beside it as ``<id>_pythonfmu.so``, and forwards the FMI 2.0 calls behind a state
machine and checks of value references, types and FMU states (misuse is fmi2Error with a
logged message, see the C source). :func:`install_wrapper` also writes into the FMU

* ``resources/brakesqueal_fmu.txt``, the record the wrapper reads: model identifier, guid,
  build hash, the variables (value reference, type, causality, when settable; the Real inputs'
  min, max and unit, which fmi2SetReal checks) and the Python
  runtime of the build (libpython, its home, the site-packages) for hosts without Python;
* the entry module ``resources/_brakesqueal_fmu_<id>_<hash>.py`` (``cosim/fmu_boot.py`` with
  its configuration), named in ``slavemodule.txt``: it refuses an instance when code of the
  same module names but other content is already imported in the process;

and makes the archive reproducible: the guid is derived from the content, the generation
time dropped (``SOURCE_DATE_EPOCH`` sets the file times, else 1980-01-01), the entries sorted.

:func:`compile_wrapper` compiles the wrapper with the system C compiler (``$CC``, else ``cc``
or ``gcc``), cached by a hash of source, flags and headers in ``<build_dir>/fmi2_wrapper/``.
"""
from __future__ import annotations

import hashlib
import json
import os
import re
import stat
import sys
import sysconfig
import tempfile
import time
import uuid
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from .._ccompile import cache_dir, compile_shared
from ..errors import ParameterError
from . import fmu_boot

__all__ = ["WRAPPER_SOURCE_NAME", "WRAPPER_PARTS", "INNER_SUFFIX", "RECORD_NAME", "ENTRY_PREFIX", "wrapper_source",
           "fmi2_include_dir", "compile_wrapper", "install_wrapper", "runtime_record", "read_record"]

WRAPPER_SOURCE_NAME = "fmi2_wrapper.c"
# the parts fmi2_wrapper.c #includes, by concern (their text enters the library's hash)
WRAPPER_PARTS = ("fmi2_wrapper_python.c", "fmi2_wrapper_instances.c", "fmi2_wrapper_registry.c",
                 "fmi2_wrapper_variables.c", "fmi2_wrapper_states.c", "fmi2_wrapper_stepping.c")
INNER_SUFFIX = "_pythonfmu.so"  # must match INNER_SUFFIX in the C source
RECORD_NAME = "resources/brakesqueal_fmu.txt"  # RECORD_PATH in the C source
ENTRY_PREFIX = "_brakesqueal_fmu_"
PLATFORM = "linux64"
_FLAGS = ("-shared", "-fPIC", "-O2", "-std=c11", "-fvisibility=hidden", "-Wall", "-Wextra")
_LIBS = ("-ldl", "-pthread")
_HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")
_TYPES = {"Real": "R", "Integer": "I", "Enumeration": "I", "Boolean": "B", "String": "S"}
_CAUSALITY = {"parameter": "p", "calculatedParameter": "c", "input": "i", "output": "o", "local": "l",
              "independent": "n"}
_VARIABILITY = {"constant": "c", "fixed": "f", "tunable": "t", "discrete": "d", "continuous": "C"}


def wrapper_source() -> Path:
    """``fmi2_wrapper.c`` of the slave folder (checkout or installed package)."""
    from .build import slaves_dir
    return slaves_dir() / WRAPPER_SOURCE_NAME


def _default_build_dir() -> Path:
    from .build import checkout_root
    root = checkout_root()
    return root / "build" if root is not None else cache_dir()


def fmi2_include_dir() -> Path | None:
    """The folder of the standard FMI 2.0 headers shipped with fmpy, or None (the C source
    then declares the few types it needs itself)."""
    try:
        import fmpy
    except ImportError:  # pragma: no cover - fmpy is a dependency
        return None
    d = Path(fmpy.__file__).resolve().parent / "c-code"
    return d if all((d / h).is_file() for h in _HEADERS) else None


def compile_wrapper(build_dir: str | os.PathLike | None = None) -> Path:
    """Compile the wrapper (once per source/flags/headers hash) and return the shared library.

    The library goes to ``<build_dir>/fmi2_wrapper/fmi2_wrapper-<hash>.so`` (``build_dir``
    defaults to the checkout's ``build/``, else the user cache); an existing one is reused
    without a compiler. Raises :class:`~brakesqueal.errors.ParameterError` (``CC``) if no
    compiler is found and ``RuntimeError`` with the compiler's output if compilation fails.

    Parameters
    ----------
    build_dir : str, path-like or None
        The cache folder (the library goes to its ``fmi2_wrapper/``), or None for the
        checkout's ``build/``, else the user cache.

    Returns
    -------
    Path
        The shared library.
    """
    include = fmi2_include_dir()
    extra = b"".join(name.encode() + (include / name).read_bytes() for name in _HEADERS) \
        if include is not None else b""
    src = wrapper_source()
    extra += b"".join(name.encode() + (src.parent / name).read_bytes() for name in WRAPPER_PARTS)
    out_dir = Path(build_dir if build_dir is not None else _default_build_dir()) / "fmi2_wrapper"
    return compile_shared(src, out_dir, "fmi2_wrapper", list(_FLAGS), list(_LIBS),
                          "building the FMI 2.0 wrapper of the FMUs", extra, include)


def runtime_record() -> list[str]:
    """Record lines of this interpreter's runtime (for hosts without Python): libpython
    (shared builds only), its home and the site-packages holding numpy, scipy, pythonfmu."""
    lines = []
    libdir, soname = sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("INSTSONAME")
    if sysconfig.get_config_var("Py_ENABLE_SHARED") and libdir and soname and (Path(libdir) / soname).is_file():
        lines.append(f"libpython {Path(libdir) / soname}")
    lines.append(f"python_home {sys.base_prefix}")
    sites = dict.fromkeys(sysconfig.get_paths()[k] for k in ("purelib", "platlib"))
    lines += [f"site_packages {p}" for p in sites if Path(p).is_dir()]
    return lines


def _settable(causality: str, variability: str, initial: str | None) -> int:
    """0 never, 1 before the end of initialization, 2 also during the run (FMI 2.0 Sec. 4.2.4)."""
    if variability == "constant":
        return 0
    if causality == "input" or (causality == "parameter" and variability == "tunable"):
        return 2
    if causality == "parameter" or initial in ("exact", "approx"):
        return 1
    return 0


def _variable_lines(md: bytes) -> list[str]:
    """``var`` lines of every variable, and a ``range <vr> <min> <max> <unit>`` line after each
    Real input (its min / max of the model description; absent: -inf / inf), which the wrapper
    checks at fmi2SetReal."""
    lines = []
    for sv in ET.fromstring(md).iter("ScalarVariable"):
        child = next(c for c in sv if c.tag in _TYPES)
        causality, variability = sv.get("causality", "local"), sv.get("variability", "continuous")
        lines.append(f"var {sv.get('valueReference')} {_TYPES[child.tag]} {_CAUSALITY[causality]} "
                     f"{_VARIABILITY[variability]} {_settable(causality, variability, sv.get('initial'))} "
                     f"{sv.get('name')}")
        if child.tag == "Real" and causality == "input":
            lines.append(f"range {sv.get('valueReference')} {child.get('min', '-inf')} {child.get('max', 'inf')} "
                         f"{child.get('unit', '1')}")
    return lines


def read_record(fmu_path: str | os.PathLike) -> dict:
    """The record of a built FMU: single items as strings, ``site_packages``, ``var`` and ``range`` as lists.

    Parameters
    ----------
    fmu_path : str or path-like
        An FMU made by :func:`install_wrapper` (holding :data:`RECORD_NAME`).

    Returns
    -------
    dict
        Key -> the rest of its line (``model_identifier``, ``guid``, ``build_sha256``,
        ``slave_module``, ``libpython``, ``python_home``), and ``site_packages``, ``var``,
        ``range`` -> the list of their lines' values; comment lines skipped.
    """
    with zipfile.ZipFile(fmu_path) as z:
        text = z.read(RECORD_NAME).decode()
    out: dict = {"site_packages": [], "var": [], "range": []}
    for line in text.splitlines():
        key, _, value = line.partition(" ")
        if key in out:
            out[key].append(value)
        elif key and not key.startswith("#"):
            out[key] = value
    return out


def _code(files: dict[str, bytes], module: str) -> dict[str, str]:
    """sha256 of each bundled code module, as fmu_boot.module_digest computes it."""
    def tree(name, top_only):
        prefix = f"resources/{name}/"
        for path, data in files.items():
            rel = path[len(prefix):]
            if not path.startswith(prefix) or (top_only and ("/" in rel or not rel.endswith(".py"))):
                continue
            parts = rel.split("/")
            if any(fmu_boot._skipped(p, True) for p in parts[:-1]) or fmu_boot._skipped(parts[-1], False):
                continue
            yield f"{name}/{rel}", data
    code = {"pythonfmu": fmu_boot.code_digest(tree("pythonfmu", True)),
            "brakesqueal": fmu_boot.code_digest(tree("brakesqueal", False))}
    for name in ("_fmi2", module):
        code[name] = fmu_boot.code_digest([(f"{name}.py", files[f"resources/{name}.py"])])
    return code


def _entry_source(config: dict) -> bytes:
    src = Path(fmu_boot.__file__).read_text()
    marker = '_CONFIG = globals().get("_CONFIG")'
    if src.count(marker) != 1:  # pragma: no cover - guards the template
        raise RuntimeError(f"{fmu_boot.__file__} must contain {marker!r} once")
    header = "# Entry module of this FMU, generated by brakesqueal build-fmus from brakesqueal/cosim/fmu_boot.py\n"
    return (header + src.replace(marker, f"_CONFIG = {json.dumps(config, sort_keys=True)}")).encode()


def _prepare(files: dict[str, bytes], ident: str) -> None:
    """Entry module, normalised modelDescription.xml and the record, in ``files`` (in place)."""
    old = dict(line.partition(" ")[::2] for line in files.get(RECORD_NAME, b"").decode().splitlines())
    module = files["resources/slavemodule.txt"].decode().strip()
    if module.startswith(ENTRY_PREFIX):  # already prepared: the slave is in the record
        module = old.get("slave_module", "")
    source = files.get(f"resources/{module}.py")
    found = re.search(rb"^class (\w+)\(Fmi2Slave\)", source or b"", re.M)
    if not found:
        raise ParameterError("slave module", module, f"must define 'class X(Fmi2Slave)' in {ident}")
    for name in [n for n in files if n.startswith(f"resources/{ENTRY_PREFIX}")]:
        del files[name]
    code = _code(files, module)
    build = hashlib.sha256(json.dumps([ident, code], sort_keys=True).encode()).hexdigest()
    entry = f"{ENTRY_PREFIX}{ident}_{build[:12]}"
    files[f"resources/{entry}.py"] = _entry_source({"model": ident, "module": module,
                                                   "class": found.group(1).decode(), "code": code})
    files["resources/slavemodule.txt"] = entry.encode()
    md = re.sub(rb'\s+generationDateAndTime="[^"]*"', b"", files["modelDescription.xml"], count=1)
    blank = re.sub(rb'\bguid="[^"]*"', b'guid=""', md, count=1)
    guid = str(uuid.uuid5(uuid.NAMESPACE_URL, f"brakesqueal:{ident}:{build}:"
                                              f"{hashlib.sha256(blank).hexdigest()}"))
    files["modelDescription.xml"] = blank.replace(b'guid=""', f'guid="{guid}"'.encode(), 1)
    record = ["# brakesqueal FMU record: read by the FMI wrapper (python_slaves/fmi2_wrapper.c)",
              f"model_identifier {ident}", f"guid {guid}", f"build_sha256 {build}", f"slave_module {module}",
              *runtime_record(), *_variable_lines(files["modelDescription.xml"])]
    files[RECORD_NAME] = ("\n".join(record) + "\n").encode()


def _date_time() -> tuple:
    epoch = os.environ.get("SOURCE_DATE_EPOCH", "").strip()
    if epoch.isdigit():
        return tuple(time.gmtime(max(int(epoch), 315532800))[:6])
    return (1980, 1, 1, 0, 0, 0)


def _write_zip(path: Path, files: dict[str, bytes]) -> None:
    when = _date_time()
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zout:
        for name in sorted(files):
            info = zipfile.ZipInfo(name, date_time=when)
            info.compress_type = zipfile.ZIP_DEFLATED
            mode = 0o755 if name.startswith("binaries/") else 0o644
            info.external_attr = (stat.S_IFREG | mode) << 16
            zout.writestr(info, files[name])


def install_wrapper(fmu_path: str | os.PathLike, model_identifier: str,
                    wrapper: str | os.PathLike | None = None) -> Path:
    """Make the wrapper the FMU's ``binaries/linux64/<id>.so`` (the pythonfmu binary kept as
    ``<id>_pythonfmu.so``; if the FMU already has the wrapper, only the wrapper is replaced),
    add the record and the entry module, and rewrite the archive reproducibly (atomically: a
    new zip beside it, then ``os.replace``); returns its path. ``wrapper`` defaults to
    :func:`compile_wrapper`. Running it twice gives the same bytes.

    Parameters
    ----------
    fmu_path : str or path-like
        An FMU built by pythonfmu (or one already wrapped); rewritten in place.
    model_identifier : str
        Its model identifier (names ``binaries/linux64/<id>.so``).
    wrapper : str, path-like or None
        The compiled wrapper library, or None to compile it (:func:`compile_wrapper`).

    Returns
    -------
    Path
        The FMU's path. Raises ParameterError when the FMU has no binary of that identifier
        or its slave module defines no ``Fmi2Slave`` class.
    """
    fmu = Path(fmu_path)
    lib = Path(wrapper) if wrapper is not None else compile_wrapper()
    outer = f"binaries/{PLATFORM}/{model_identifier}.so"
    inner = f"binaries/{PLATFORM}/{model_identifier}{INNER_SUFFIX}"
    with zipfile.ZipFile(fmu) as zin:
        files = {i.filename: zin.read(i) for i in zin.infolist() if not i.is_dir()}
    if outer not in files:
        raise ParameterError("model_identifier", model_identifier, f"must name the binary {outer} in {fmu}")
    if inner not in files:  # the pythonfmu binary
        files[inner] = files[outer]
    files[outer] = lib.read_bytes()
    _prepare(files, model_identifier)
    fd, tmp = tempfile.mkstemp(prefix=f".{fmu.name}.", suffix=".tmp", dir=fmu.parent)
    os.close(fd)
    try:
        _write_zip(Path(tmp), files)
        os.chmod(tmp, stat.S_IMODE(fmu.stat().st_mode))
        os.replace(tmp, fmu)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return fmu
