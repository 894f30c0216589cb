"""Build the FMI 3.0 co-simulation FMUs with pythonfmu3 (``brakesqueal build-fmus --fmi 3``).

Each FMI 3.0 FMU is the FMI 2.0 slave of the same model identifier (``python_slaves/*_fmu.py``)
behind ``python_slaves/_fmi3.py`` (node and mode arrays as Float64 arrays); its resources hold
the FMI 3.0 slave module (``*_fmi3.py``), ``_fmi3.py``, the FMI 2.0 slave and ``_fmi2.py``,
pythonfmu3's and pythonfmu's Python parts and the ``brakesqueal`` package. Binaries:
x86_64-linux is our shim (``python_slaves/fmi3_shim.c``: fmi3Error where the slave logged a
refusal, compiled with the system C compiler) in front of pythonfmu3's binary, kept beside it as
``libbrakesqueal_pythonfmu3.so``; x86_64-windows is pythonfmu3's own (a refusal is logged and
fails the next fmi3DoStep there). pythonfmu3's ``sources/`` are left out (they do not build the
shim). They go to ``<FMU folder>/fmi3`` (the FMU folder:
:func:`~brakesqueal.cosim.build.default_fmu_dir`), rebuilt when missing or stale (a stamp holds
the hash of every input, as for the FMI 2.0 build); the same inputs give the same bytes (the
instantiation token is derived from the content, file times fixed).
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import stat
import sys
import tempfile
import time
import uuid
import zipfile
from pathlib import Path

from .._ccompile import cache_dir, compile_shared
from ..errors import ParameterError
from . import build, fmu_boot

__all__ = [
    "FMI3_SLAVES",
    "FMI3_DIR",
    "SHIM_SOURCE_NAME",
    "INNER_NAME",
    "fmi3_dir",
    "fmu_paths_fmi3",
    "is_stale_fmi3",
    "build_fmus_fmi3",
    "compile_shim",
]

# model identifier -> FMI 3.0 slave script (python_slaves/); the FMI 2.0 slave it exposes is
# build.ALL_SLAVES[identifier]
FMI3_SLAVES = {
    "BrakeDisc": "disc_fmi3.py",
    "BrakePin": "pin_fmi3.py",
    "FrictionInterface": "contact_fmi3.py",
    "RigDrive": "drive_fmi3.py",
    "LaserVibrometer": "ldv_fmi3.py",
    "PinOnDiscBrake": "brake_fmi3.py",
    "BrakeVehicle": "vehicle_fmi3.py",
    "PredictiveFrictionInterface": "predictive_contact_fmi3.py",
    "DiscBrake": "disc_brake_fmi3.py",
}
FMI3_DIR = "fmi3"  # beside the FMI 2.0 FMUs
_STAMP = ".build-stamp.json"
SHIM_SOURCE_NAME = "fmi3_shim.c"
INNER_NAME = "libbrakesqueal_pythonfmu3.so"  # INNER_NAME in the C source
PLATFORM = "x86_64-linux"
_HEADERS = ("fmi3FunctionTypes.h", "fmi3PlatformTypes.h")
_FLAGS = ("-shared", "-fPIC", "-O2", "-std=c11")
_OPTIONS = {
    "canGetAndSetFMUState": True,
    "canSerializeFMUState": True,
    "needsExecutionTool": True,
    "canHandleVariableCommunicationStepSize": True,
}


def _pythonfmu3():
    try:
        import pythonfmu3
    except ImportError:
        raise ParameterError("fmi", 3, "needs pythonfmu3 (pip install 'brakesqueal[fmi3]')") from None
    return pythonfmu3


def fmi3_dir(out_dir: str | os.PathLike | None = None) -> Path:
    """The folder of the FMI 3.0 FMUs.

    Parameters
    ----------
    out_dir : path or None
        A folder, or None for ``<default FMU folder>/fmi3``.

    Returns
    -------
    Path
    """
    return Path(out_dir) if out_dir is not None else build.default_fmu_dir() / FMI3_DIR


def fmu_paths_fmi3(out_dir: str | os.PathLike | None = None) -> dict[str, Path]:
    """The FMI 3.0 FMUs' paths.

    Parameters
    ----------
    out_dir : path or None
        Their folder (default :func:`fmi3_dir`).

    Returns
    -------
    dict
        model identifier -> path of its FMU.
    """
    out = fmi3_dir(out_dir)
    return {k: out / f"{k}.fmu" for k in FMI3_SLAVES}


def compile_shim(build_dir: str | os.PathLike | None = None) -> Path:
    """Compile the FMI 3.0 shim (once per source, flags and headers), linked against a stand-in
    with soname :data:`INNER_NAME` (so that name is its DT_NEEDED entry, found in ``$ORIGIN``);
    the FMI 3.0 headers are fmpy's.

    Parameters
    ----------
    build_dir : path or None
        Cache folder (``<build_dir>/fmi3_shim/``); default the checkout's ``build/``, else the
        user cache.

    Returns
    -------
    Path
        The shared library. Raises ParameterError (``CC``) without a compiler, RuntimeError
        with the compiler's output when compilation fails.
    """
    import fmpy

    include = Path(fmpy.__file__).resolve().parent / "c-code"
    extra = b"".join(name.encode() + (include / name).read_bytes() for name in _HEADERS)
    root = build.checkout_root()
    out = Path(build_dir) if build_dir is not None else (root / "build" if root is not None else cache_dir())
    out = out / "fmi3_shim"
    source = build.slaves_dir() / SHIM_SOURCE_NAME
    what = "building the FMI 3.0 shim of the FMUs"
    stub = compile_shared(
        source, out, "stub", [*_FLAGS, "-DBRAKESQUEAL_STUB", f"-Wl,-soname,{INNER_NAME}"], [], what, extra, include
    )
    return compile_shared(
        source,
        out,
        "fmi3_shim",
        [*_FLAGS, "-fvisibility=hidden", "-Wall", "-Wextra"],
        ["-Wl,--no-as-needed", str(stub), "-Wl,-rpath,$ORIGIN", "-ldl", "-pthread"],
        what,
        extra,
        include,
    )


def _source_hash() -> str:
    h = hashlib.sha256(_pythonfmu3().__version__.encode())
    h.update(build.source_hash().encode())  # pythonfmu, the runtime, the slaves, the package
    return h.hexdigest()


def is_stale_fmi3(out_dir: str | os.PathLike | None = None) -> bool:
    """Whether the FMI 3.0 FMUs need a build.

    Parameters
    ----------
    out_dir : path or None
        Their folder (default :func:`fmi3_dir`).

    Returns
    -------
    bool
        True if an FMU is missing or any input changed since the last build.
    """
    out = fmi3_dir(out_dir)
    stamp = out / _STAMP
    if not stamp.is_file() or not all(p.is_file() for p in fmu_paths_fmi3(out).values()):
        return True
    try:
        return json.loads(stamp.read_text()).get("sources_sha256") != _source_hash()
    except (OSError, ValueError):
        return True


def build_fmus_fmi3(out_dir: str | os.PathLike | None = None, force: bool = False) -> dict[str, Path]:
    """Build the FMI 3.0 FMUs into ``out_dir`` (default :func:`fmi3_dir`; only when stale
    unless ``force``; a failed build leaves the previous FMUs); returns their paths.

    Parameters
    ----------
    out_dir : path or None
        Folder of the FMUs.
    force : bool
        Rebuild even if up to date.

    Returns
    -------
    dict
        model identifier -> FMU path.
    """
    _pythonfmu3()
    out = fmi3_dir(out_dir)
    if not force and not is_stale_fmi3(out):
        return fmu_paths_fmi3(out)
    out.mkdir(parents=True, exist_ok=True)
    with build.build_lock(out):
        if not force and not is_stale_fmi3(out):
            return fmu_paths_fmi3(out)
        return _build(out)


def _build(out: Path) -> dict[str, Path]:
    import pythonfmu
    from pythonfmu3.builder import FmuBuilder

    src, package = build.slaves_dir(), Path(build.__file__).resolve().parents[1]
    digest = _source_hash()
    shim = compile_shim().read_bytes()
    ignore = shutil.ignore_patterns(*fmu_boot.SKIPPED_DIRS, "*.pyc", "*.pyo", "*.egg-info")
    path_before = list(sys.path)
    with tempfile.TemporaryDirectory(prefix="brakesqueal_fmi3_") as tmp:
        tmp = Path(tmp)
        staged = tmp / "pkg" / "brakesqueal"
        shutil.copytree(package, staged, ignore=ignore)
        fmi2_part = tmp / "pkg" / "pythonfmu"  # pythonfmu's Python part, as the FMI 2.0 FMUs bundle it
        fmi2_part.mkdir()
        for path in Path(pythonfmu.__file__).resolve().parent.glob("*.py"):
            shutil.copy2(path, fmi2_part)
        built = {}
        try:
            for ident, script in FMI3_SLAVES.items():
                files = [src / "_fmi2.py", src / "_fmi3.py", src / build.ALL_SLAVES[ident], staged, fmi2_part]
                built[ident] = FmuBuilder.build_FMU(src / script, dest=tmp, project_files=files, **_OPTIONS)
                _finish(Path(built[ident]), ident, digest, shim)
        finally:
            sys.path[:] = path_before  # pythonfmu3's builder inserts the slave folder
        for ident, path in built.items():
            os.replace(path, out / f"{ident}.fmu")
        (out / _STAMP).write_text(json.dumps({"sources_sha256": digest, "fmus": sorted(FMI3_SLAVES)}, indent=2))
    return fmu_paths_fmi3(out)


def _date_time() -> tuple:
    epoch = os.environ.get("SOURCE_DATE_EPOCH", "").strip()
    if epoch.isdigit():
        return tuple(time.gmtime(max(int(epoch), 315532800))[:6])
    return (1980, 1, 1, 0, 0, 0)


def _finish(path: Path, ident: str, digest: str, shim: bytes) -> None:
    """The shim in front of pythonfmu3's binary, instantiation token from the content,
    documentation/index.html, no sources/, sorted entries with fixed times (reproducible); the
    archive is rewritten in place."""
    from xml.etree import ElementTree as ET

    from .metadata_fmi3 import documentation_html

    with zipfile.ZipFile(path) as zf:
        files = {
            i.filename: zf.read(i)
            for i in zf.infolist()
            if not i.is_dir() and "__pycache__" not in i.filename and not i.filename.startswith("sources/")
        }
    outer = f"binaries/{PLATFORM}/{ident}.so"
    files[f"binaries/{PLATFORM}/{INNER_NAME}"], files[outer] = files[outer], shim
    root = ET.fromstring(files["modelDescription.xml"])
    root.set("instantiationToken", "")
    blank = ET.tostring(root, encoding="utf-8")
    token = uuid.uuid5(uuid.NAMESPACE_URL, f"brakesqueal:fmi3:{ident}:{digest}:{hashlib.sha256(blank).hexdigest()}")
    root.set("instantiationToken", "{" + str(token) + "}")
    ET.indent(root)
    files["modelDescription.xml"] = ET.tostring(root, encoding="utf-8", xml_declaration=True) + b"\n"
    files["documentation/index.html"] = documentation_html(root, ident).encode("utf-8")
    when = _date_time()
    tmp = path.with_suffix(".tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zout:
        for name in sorted(files):
            info = zipfile.ZipInfo(name, date_time=when)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = (stat.S_IFREG | (0o755 if name.startswith("binaries/") else 0o644)) << 16
            zout.writestr(info, files[name])
    os.replace(tmp, path)
