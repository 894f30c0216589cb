"""Our FMI 2.0 wrapper binary for the pythonfmu FMUs (``python_slaves/fmi2_wrapper.c``).

pythonfmu 0.7.0 turns any exception of the slave's ``exit_initialization_mode`` into
fmi2Fatal. The wrapper becomes the FMU's ``binaries/linux64/<id>.so``; it loads the
pythonfmu binary, moved beside it as ``<id>_pythonfmu.so``, and forwards every FMI 2.0
function unchanged except ``fmi2ExitInitializationMode``: that first reads the String
variable of value reference 0 (``initialization_error``) and, when it is not empty, logs it
(fmi2Error, category logStatusError) and returns fmi2Error without calling pythonfmu, so
the instance stays alive and usable.

:func:`compile_wrapper` compiles it with the system C compiler (``$CC``, else ``cc`` or
``gcc``), cached by a hash of source, flags and headers in ``<build_dir>/fmi2_wrapper/``;
:func:`install_wrapper` puts it into a built FMU.
"""
from __future__ import annotations

import os
import stat
import tempfile
import zipfile
from pathlib import Path

from .._ccompile import compile_shared
from ..errors import ParameterError

__all__ = ["WRAPPER_SOURCE_NAME", "INNER_SUFFIX", "wrapper_source", "fmi2_include_dir",
           "compile_wrapper", "install_wrapper"]

WRAPPER_SOURCE_NAME = "fmi2_wrapper.c"
INNER_SUFFIX = "_pythonfmu.so"  # must match INNER_SUFFIX in the C source
PLATFORM = "linux64"
_FLAGS = ("-shared", "-fPIC", "-O2", "-std=c11", "-fvisibility=hidden", "-Wall", "-Wextra")
_LIBS = ("-ldl", "-pthread")
_HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")


def wrapper_source() -> Path:
    """``python_slaves/fmi2_wrapper.c`` of this checkout."""
    from .build import slaves_dir
    return slaves_dir() / WRAPPER_SOURCE_NAME


def _default_build_dir() -> Path:
    return wrapper_source().parents[1] / "build"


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
    defaults to the checkout's ``build/``); an existing one is reused without a compiler.
    Raises :class:`~brakesqueal.errors.ParameterError` (``CC``) if no compiler is found and
    ``RuntimeError`` with the compiler's output if compilation fails.
    """
    include = fmi2_include_dir()
    extra = b"".join(name.encode() + (include / name).read_bytes() for name in _HEADERS) \
        if include is not None else b""
    out_dir = Path(build_dir if build_dir is not None else _default_build_dir()) / "fmi2_wrapper"
    return compile_shared(wrapper_source(), out_dir, "fmi2_wrapper", list(_FLAGS), list(_LIBS),
                          "building the FMI 2.0 wrapper of the FMUs", extra, include)


def _binary_entry(info: zipfile.ZipInfo, name: str) -> zipfile.ZipInfo:
    new = zipfile.ZipInfo(name, date_time=info.date_time)
    new.compress_type = zipfile.ZIP_DEFLATED
    new.external_attr = (stat.S_IFREG | 0o755) << 16
    return new


def install_wrapper(fmu_path: str | os.PathLike, model_identifier: str,
                    wrapper: str | os.PathLike | None = None) -> Path:
    """Make the wrapper the FMU's ``binaries/linux64/<id>.so`` and keep the pythonfmu binary
    as ``<id>_pythonfmu.so`` (if the FMU already has the wrapper, only the wrapper is
    replaced). ``wrapper`` defaults to :func:`compile_wrapper`. The FMU is rewritten
    atomically (a new zip beside it, then ``os.replace``); returns its path."""
    fmu = Path(fmu_path)
    lib = Path(wrapper) if wrapper is not None else compile_wrapper()
    outer = f"binaries/{PLATFORM}/{model_identifier}.so"
    inner = f"binaries/{PLATFORM}/{model_identifier}{INNER_SUFFIX}"
    with zipfile.ZipFile(fmu) as zin:
        names = zin.namelist()
        if outer not in names:
            raise ParameterError("model_identifier", model_identifier, f"must name the binary {outer} in {fmu}")
        fd, tmp = tempfile.mkstemp(prefix=f".{fmu.name}.", suffix=".tmp", dir=fmu.parent)
        os.close(fd)
        try:
            with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zout:
                wrapped = inner in names
                for info in zin.infolist():
                    if info.filename == outer:
                        if not wrapped:  # the pythonfmu binary
                            zout.writestr(_binary_entry(info, inner), zin.read(info))
                        zout.writestr(_binary_entry(info, outer), lib.read_bytes())
                    else:
                        zout.writestr(info, zin.read(info))
            os.chmod(tmp, stat.S_IMODE(fmu.stat().st_mode))
            os.replace(tmp, fmu)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    return fmu
