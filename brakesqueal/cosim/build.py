"""Build the FMUs from ``python_slaves/`` with pythonfmu (``brakesqueal build-fmus``).

Each FMU bundles its slave module, the common plumbing ``python_slaves/_fmi2.py``, pythonfmu's
Python part and the ``brakesqueal`` package in its resources, so it runs wherever Python 3 with
numpy and scipy is installed (``needsExecutionTool = true``); our FMI wrapper, its record and
the entry module go in by :func:`~brakesqueal.cosim.wrapper.install_wrapper`.

Where they go (:func:`default_fmu_dir`): the checkout's ``fmus/``; for an installed package
(no checkout) ``<user cache>/fmus/brakesqueal-<version>-py<X.Y>`` (``BRAKESQUEAL_CACHE_DIR``,
``XDG_CACHE_HOME``); ``BRAKESQUEAL_FMU_DIR`` or an explicit folder (``--fmu-dir``) override
both. Never the working directory unless asked. A stamp file records a hash of every input;
FMUs are rebuilt when missing or stale, into a temporary folder first (a failed build leaves
the previous FMUs as they were). The same inputs give the same bytes.
"""
from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path

import brakesqueal

from .._ccompile import cache_dir
from ..errors import ParameterError
from . import fmu_boot

__all__ = ["FMU_SLAVES", "VEHICLE_SLAVES", "ALL_SLAVES", "slaves_dir", "checkout_root", "default_fmu_dir",
           "resolve_fmu_dir", "build_fmus", "fmu_paths", "is_stale", "source_hash", "build_lock"]

# model identifier -> slave script (python_slaves/): the rig's component FMUs, and the
# vehicle-level brake with its braking-stop vehicle; all are built together
FMU_SLAVES = {"BrakeDisc": "disc_fmu.py", "BrakePin": "pin_fmu.py", "FrictionInterface": "contact_fmu.py",
              "RigDrive": "drive_fmu.py", "LaserVibrometer": "ldv_fmu.py"}
VEHICLE_SLAVES = {"PinOnDiscBrake": "brake_fmu.py", "BrakeVehicle": "vehicle_fmu.py", "DiscBrake": "disc_brake_fmu.py"}
ALL_SLAVES = {**FMU_SLAVES, **VEHICLE_SLAVES, "PredictiveFrictionInterface": "predictive_contact_fmu.py"}
_STAMP = ".build-stamp.json"
_OPTIONS = {"canGetAndSetFMUstate": True, "canSerializeFMUstate": True,
            "canHandleVariableCommunicationStepSize": True, "needsExecutionTool": True}


def _package() -> Path:
    return Path(brakesqueal.__file__).resolve().parent


def checkout_root() -> Path | None:
    """The repository root when brakesqueal runs from a checkout (editable install), else None."""
    root = _package().parent
    ok = (root / "pyproject.toml").is_file() and (root / "python_slaves" / "_fmi2.py").is_file()
    return root if ok else None


def slaves_dir() -> Path:
    """The slave folder: ``brakesqueal/python_slaves`` of an installed package (the wheel ships
    it), else the checkout's ``python_slaves/``."""
    for d in (_package() / "python_slaves", _package().parent / "python_slaves"):
        if (d / "_fmi2.py").is_file():
            return d
    raise ParameterError("python_slaves", str(_package() / "python_slaves"),
                         "must hold the FMU slaves (_fmi2.py): reinstall brakesqueal")


def default_fmu_dir() -> Path:
    """``BRAKESQUEAL_FMU_DIR``, else the checkout's ``fmus/``, else the user cache folder."""
    env = os.environ.get("BRAKESQUEAL_FMU_DIR", "").strip()
    if env:
        return Path(env)
    root = checkout_root()
    if root is not None:
        return root / "fmus"
    tag = f"brakesqueal-{brakesqueal.__version__}-py{sys.version_info[0]}.{sys.version_info[1]}"
    return cache_dir() / "fmus" / tag


def resolve_fmu_dir(out_dir: str | os.PathLike | None) -> Path:
    """``out_dir`` as given, or :func:`default_fmu_dir` for None.

    Parameters
    ----------
    out_dir : str, path-like or None
        The FMU folder asked for (``--fmu-dir``), or None.

    Returns
    -------
    Path
        The FMU folder.
    """
    return Path(out_dir) if out_dir is not None else default_fmu_dir()


def _sources() -> list[tuple[str, bytes]]:
    """Every input of a build: the slaves, the wrapper source, the package as bundled."""
    src = slaves_dir()
    files = [(f"python_slaves/{p.name}", p.read_bytes()) for p in sorted(src.glob("*.py")) + sorted(src.glob("*.c"))]
    return files + [(f"brakesqueal/{rel}", data) for rel, data in fmu_boot.tree_entries(str(_package()))]


def source_hash() -> str:
    """sha256 of every input of a build (pythonfmu's version, the runtime record, the sources)."""
    import pythonfmu

    from .wrapper import runtime_record
    h = hashlib.sha256(pythonfmu.__version__.encode())
    h.update("\n".join(runtime_record()).encode())
    h.update(fmu_boot.code_digest(_sources()).encode())
    return h.hexdigest()


def fmu_paths(out_dir: str | os.PathLike | None = None) -> dict[str, Path]:
    """model identifier -> path of its FMU in ``out_dir`` (default :func:`default_fmu_dir`).

    Parameters
    ----------
    out_dir : str, path-like or None
        The FMU folder, or None for :func:`default_fmu_dir`.

    Returns
    -------
    dict
        Model identifier (a key of :data:`ALL_SLAVES`) -> ``<out_dir>/<identifier>.fmu``
        (whether or not it exists).
    """
    out = resolve_fmu_dir(out_dir)
    return {k: out / f"{k}.fmu" for k in ALL_SLAVES}


def is_stale(out_dir: str | os.PathLike | None = None) -> bool:
    """True if an FMU is missing or any input changed since the last build.

    Parameters
    ----------
    out_dir : str, path-like or None
        The FMU folder, or None for :func:`default_fmu_dir`.

    Returns
    -------
    bool
        True when an FMU or the stamp file is missing or unreadable, or the stamp's hash
        differs from :func:`source_hash`.
    """
    out = resolve_fmu_dir(out_dir)
    stamp = out / _STAMP
    if not stamp.is_file() or not all(p.is_file() for p in fmu_paths(out).values()):
        return True
    try:
        return json.loads(stamp.read_text()).get("sources_sha256") != source_hash()
    except (OSError, ValueError):
        return True


def build_fmus(out_dir: str | os.PathLike | None = None, force: bool = False) -> dict[str, Path]:
    """Build all FMUs into ``out_dir`` (default :func:`default_fmu_dir`; only when stale
    unless ``force``); returns their paths. Concurrent builds into one folder are serialised
    by a lock file; the second finds the FMUs fresh. The FMI 3.0 versions:
    :func:`brakesqueal.cosim.build_fmi3.build_fmus_fmi3`.

    Parameters
    ----------
    out_dir : str, path-like or None
        The FMU folder (created when missing), or None for :func:`default_fmu_dir`.
    force : bool
        Rebuild even when the FMUs are fresh.

    Returns
    -------
    dict
        Model identifier -> path of its FMU (:func:`fmu_paths`).
    """
    out = resolve_fmu_dir(out_dir)
    if not force and not is_stale(out):
        return fmu_paths(out)
    out.mkdir(parents=True, exist_ok=True)
    with build_lock(out):  # another process (a second pytest worker, a parallel command) may be building
        if not force and not is_stale(out):
            return fmu_paths(out)
        return _build(out)


@contextlib.contextmanager
def build_lock(out: Path):
    """An exclusive lock on ``out/.build.lock`` (POSIX flock; no lock where fcntl is missing).

    Parameters
    ----------
    out : Path
        The (existing) folder to lock; the lock is held while the ``with`` block runs.
    """
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    with open(out / ".build.lock", "a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def _build(out: Path) -> dict[str, Path]:
    from pythonfmu.builder import FmuBuilder

    from .metadata import finish_fmu
    from .wrapper import install_wrapper

    src = slaves_dir()
    digest = source_hash()
    ignore = shutil.ignore_patterns(*fmu_boot.SKIPPED_DIRS, "*.pyc", "*.pyo", "*.egg-info")
    path_before = list(sys.path)
    with tempfile.TemporaryDirectory(prefix="brakesqueal_fmus_") as tmp:
        tmp = Path(tmp)
        staged = tmp / "pkg" / "brakesqueal"
        shutil.copytree(_package(), staged, ignore=ignore)
        built = {}
        try:
            for ident, script in ALL_SLAVES.items():
                built[ident] = FmuBuilder.build_FMU(src / script, dest=tmp / f"{ident}.fmu",
                                                    project_files=[src / "_fmi2.py", staged], **_OPTIONS)
                install_wrapper(built[ident], ident)  # wrapper, record, entry module, reproducible zip
                finish_fmu(built[ident], ident)  # documentation/index.html (metadata: cosim/metadata.py)
        finally:
            sys.path[:] = path_before  # pythonfmu's builder prepends the slave folder
        for ident, path in built.items():
            os.replace(path, out / f"{ident}.fmu")
        (out / _STAMP).write_text(json.dumps({"sources_sha256": digest, "fmus": sorted(ALL_SLAVES)}, indent=2))
    return fmu_paths(out)
