"""Build the FMUs from ``python_slaves/`` with pythonfmu (``brakesqueal build-fmus``).

Each FMU bundles its slave module, the common plumbing ``python_slaves/_fmi2.py`` and the
``brakesqueal`` package in its resources, so it runs wherever Python 3 with numpy and scipy
is installed (``needsExecutionTool = true``). A stamp file records a hash of every source
that goes in; FMUs are rebuilt when missing or stale. Builds go to a temporary folder
first, so a failed build leaves the previous FMUs as they were.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
from pathlib import Path

import brakesqueal

from ..errors import ParameterError

__all__ = ["FMU_SLAVES", "VEHICLE_SLAVES", "ALL_SLAVES", "slaves_dir", "build_fmus", "fmu_paths", "is_stale"]

# model identifier -> slave script (python_slaves/): the rig's component FMUs, and the
# vehicle-level brake with its braking-stop vehicle (issue 13); all are built together
FMU_SLAVES = {"BrakeDisc": "disc_fmu.py", "BrakePin": "pin_fmu.py", "FrictionInterface": "contact_fmu.py",
              "RigDrive": "drive_fmu.py", "LaserVibrometer": "ldv_fmu.py"}
VEHICLE_SLAVES = {"PinOnDiscBrake": "brake_fmu.py", "BrakeVehicle": "vehicle_fmu.py"}
ALL_SLAVES = {**FMU_SLAVES, **VEHICLE_SLAVES}
_STAMP = ".build-stamp.json"
_OPTIONS = {"canGetAndSetFMUstate": True, "canSerializeFMUstate": True,
            "canHandleVariableCommunicationStepSize": True, "needsExecutionTool": True}


def slaves_dir() -> Path:
    """The repository's ``python_slaves/`` folder."""
    d = Path(brakesqueal.__file__).resolve().parents[1] / "python_slaves"
    if not (d / "_fmi2.py").is_file():
        raise ParameterError("python_slaves", str(d), "must be the slave folder of a brakesqueal checkout")
    return d


def _sources() -> list[Path]:
    pkg = Path(brakesqueal.__file__).resolve().parent
    files = sorted(p for p in pkg.rglob("*.py") if "__pycache__" not in p.parts)
    files += sorted(pkg.glob("data/*.csv"))
    return [*sorted(slaves_dir().glob("*.py")), *sorted(slaves_dir().glob("*.c")), *files]


def _source_hash() -> str:
    import pythonfmu
    h = hashlib.sha256(pythonfmu.__version__.encode())
    for p in _sources():
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def fmu_paths(out_dir: str | os.PathLike = "fmus") -> dict[str, Path]:
    """model identifier -> path of its FMU in ``out_dir``."""
    return {k: Path(out_dir) / f"{k}.fmu" for k in ALL_SLAVES}


def is_stale(out_dir: str | os.PathLike = "fmus") -> bool:
    """True if an FMU is missing or any source changed since the last build."""
    out = Path(out_dir)
    stamp = out / _STAMP
    if not stamp.is_file() or not all(p.is_file() for p in fmu_paths(out).values()):
        return True
    try:
        return json.loads(stamp.read_text()).get("sources_sha256") != _source_hash()
    except (OSError, ValueError):
        return True


def build_fmus(out_dir: str | os.PathLike = "fmus", force: bool = False) -> dict[str, Path]:
    """Build all FMUs into ``out_dir`` (only when stale unless ``force``); returns their paths."""
    from pythonfmu.builder import FmuBuilder

    from .wrapper import install_wrapper

    out = Path(out_dir)
    if not force and not is_stale(out):
        return fmu_paths(out)
    out.mkdir(parents=True, exist_ok=True)
    src = slaves_dir()
    pkg = Path(brakesqueal.__file__).resolve().parent
    digest = _source_hash()
    with tempfile.TemporaryDirectory(prefix="brakesqueal_fmus_") as tmp:
        tmp = Path(tmp)
        staged = tmp / "pkg" / "brakesqueal"
        shutil.copytree(pkg, staged, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info"))
        built = {}
        for ident, script in ALL_SLAVES.items():
            built[ident] = FmuBuilder.build_FMU(src / script, dest=tmp / f"{ident}.fmu",
                                                project_files=[src / "_fmi2.py", staged], **_OPTIONS)
            install_wrapper(built[ident], ident)  # fmi2Error (not fatal) on invalid parameters
        for ident, path in built.items():
            os.replace(path, out / f"{ident}.fmu")
        (out / _STAMP).write_text(json.dumps({"sources_sha256": digest, "fmus": sorted(ALL_SLAVES)}, indent=2))
    return fmu_paths(out)
