"""Entry module of every brakesqueal FMU: which bundled code an instance runs.

``build_fmus`` copies this file into each FMU's ``resources/`` as
``_brakesqueal_fmu_<id>_<hash>.py`` with a ``_CONFIG`` line in front (model identifier, slave
module and class, sha256 of each bundled code module) and names it in ``slavemodule.txt``, so
pythonfmu's binary loads it instead of the slave module. Instantiating its entry class:

* refuses the instance (ImportError, logged by the FMI wrapper as fmi2Error) when a module of
  the same name is already imported in the process from different code: a ``brakesqueal``,
  ``_fmi2``, slave or ``pythonfmu`` of another build or release, or the host's own;
* otherwise imports the slave from this FMU's ``resources/`` (a module already imported from
  identical code is shared; one whose files are gone is imported again from here);
* removes the ``resources/`` entry that pythonfmu 0.7.0 prepends to ``sys.path`` at every
  instantiation (so ``sys.path`` does not grow), and balances the extra reference count that
  its class finder takes from this module's globals at every instantiation.

Python does not import two modules of one name side by side, so FMUs of different builds in one
process are refused, not isolated. Only the standard library is used here (the bundled copy
runs before any brakesqueal import); :func:`code_digest` is also what ``build_fmus`` records.
"""
from __future__ import annotations

import hashlib
import os
import sys

__all__ = ["SKIPPED_DIRS", "code_digest", "tree_entries", "module_digest"]

SKIPPED_DIRS = ("__pycache__", "python_slaves")  # never bundled (nor *.egg-info, *.pyc)


def code_digest(entries) -> str:
    """sha256 over (relative posix path, bytes) pairs, sorted by path, length-prefixed.

    Each pair enters the hash as ``<len(path)>:<path><len(data)>:<data>``, so no two
    different sets of files give the same byte stream.

    Parameters
    ----------
    entries : iterable of (str, bytes)
        (path relative to the bundle root, posix separators; the file's bytes) pairs.

    Returns
    -------
    str
        The hex digest (64 characters).
    """
    h = hashlib.sha256()
    for rel, data in sorted(entries):
        h.update(b"%d:%s%d:" % (len(rel.encode()), rel.encode(), len(data)))
        h.update(data)
    return h.hexdigest()


def _skipped(name: str, is_dir: bool) -> bool:
    if is_dir:
        return name in SKIPPED_DIRS or name.endswith(".egg-info")
    return name.endswith((".pyc", ".pyo"))


def tree_entries(root: str, top_python_only: bool = False):
    """(path relative to ``root``, bytes) of the files of a package folder as bundled: every
    file (``top_python_only``: the top-level ``*.py`` only, as pythonfmu bundles itself).

    ``__pycache__``, ``python_slaves``, ``*.egg-info`` folders and ``*.pyc`` / ``*.pyo`` files
    are skipped (:data:`SKIPPED_DIRS`).

    Parameters
    ----------
    root : str
        The package folder.
    top_python_only : bool
        Only the ``*.py`` files directly in ``root`` (no subfolders).

    Yields
    ------
    (str, bytes)
        The file's path relative to ``root`` (posix separators) and its bytes.
    """
    for folder, dirs, files in os.walk(root):
        dirs[:] = [] if top_python_only else [d for d in dirs if not _skipped(d, True)]
        for name in files:
            if _skipped(name, False) or (top_python_only and not name.endswith(".py")):
                continue
            path = os.path.join(folder, name)
            with open(path, "rb") as fh:
                yield os.path.relpath(path, root).replace(os.sep, "/"), fh.read()


def module_digest(module) -> str | None:
    """sha256 of the code of an imported module as :func:`code_digest` of its files, or None
    when its files are gone or unknown.

    Parameters
    ----------
    module : module
        An imported module: a single file (``<name>.py``) or a package (its folder as
        :func:`tree_entries` reads it; pythonfmu's top-level ``*.py`` only).

    Returns
    -------
    str or None
        The hex digest, or None when the module has no ``__file__`` or it no longer exists.
    """
    path = getattr(module, "__file__", None)
    if not path or not os.path.isfile(path):
        return None
    name = module.__name__
    if os.path.basename(path) != "__init__.py":
        with open(path, "rb") as fh:
            return code_digest([(name + ".py", fh.read())])
    root = os.path.dirname(path)
    return code_digest((f"{name}/{rel}", data) for rel, data in tree_entries(root, name == "pythonfmu"))


_CONFIG = globals().get("_CONFIG")
if _CONFIG and "_ENTRY" not in globals():  # the FMU's copy, first execution (the import)
    _SLAVE = []
    _ATTRIBUTE = "__brakesqueal_code_sha256__"

    def _forget(name: str) -> None:
        for key in [k for k in sys.modules if k == name or k.startswith(name + ".")]:
            del sys.modules[key]

    def _check(resources: str) -> None:
        """Refuse differing code already imported; forget copies whose files are gone."""
        for name, expected in _CONFIG["code"].items():
            module = sys.modules.get(name)
            if module is None:
                continue
            path = getattr(module, "__file__", None)
            have = getattr(module, _ATTRIBUTE, None) or module_digest(module)
            if have is None or not path or not os.path.isfile(path):
                _forget(name)  # e.g. the extraction folder of an FMU freed earlier
                continue
            if have != expected:
                raise ImportError(
                    f"{_CONFIG['model']}: this FMU's bundled {name} (sha256 {expected[:12]}, in {resources}) "
                    f"differs from the {name} already imported in this process from "
                    f"{getattr(module, '__file__', '?')} (sha256 {have[:12]}): FMUs of different brakesqueal "
                    "builds, or an FMU and a different brakesqueal of the host, cannot share one process "
                    "(run them in separate processes, or build all FMUs from the same sources)")
            setattr(module, _ATTRIBUTE, have)

    _VERIFIED = set()

    def _verify(resources: str) -> None:
        """This FMU's own resources hold the code its build recorded (once per folder)."""
        if resources in _VERIFIED:
            return
        for name, expected in _CONFIG["code"].items():
            root = os.path.join(resources, name)
            if os.path.isdir(root):
                have = code_digest((f"{name}/{rel}", data) for rel, data in tree_entries(root, name == "pythonfmu"))
            else:
                with open(root + ".py", "rb") as fh:
                    have = code_digest([(name + ".py", fh.read())])
            if have != expected:
                raise ImportError(f"{_CONFIG['model']}: the bundled {name} in {resources} is not the code this "
                                  f"FMU was built with (sha256 {have[:12]}, recorded {expected[:12]}): the FMU "
                                  "was modified after its build; rebuild it")
        _VERIFIED.add(resources)

    def _load(resources: str):
        if sys.version_info < (3, 11):  # tomllib; pyproject.toml requires-python
            raise ImportError(f"{_CONFIG['model']}: needs a host Python >= 3.11, "
                              f"this host runs {sys.version.split()[0]}")
        _verify(resources)
        _check(resources)
        if resources not in sys.path:  # e.g. after fmi2Reset: pythonfmu inserts it at instantiation only
            sys.path.insert(0, resources)
        module = __import__(_CONFIG["module"])
        for name, expected in _CONFIG["code"].items():  # imported now: from here or identical
            module_now = sys.modules.get(name)
            if module_now is not None and getattr(module_now, _ATTRIBUTE, None) is None:
                have = module_digest(module_now)
                if have != expected:
                    _forget(name)
                    raise ImportError(f"{_CONFIG['model']}: {name} was imported from "
                                      f"{getattr(module_now, '__file__', '?')}, whose code differs from "
                                      f"this FMU's (sha256 {expected[:12]}): a host package shadows it")
                setattr(module_now, _ATTRIBUTE, have)
        return getattr(module, _CONFIG["class"])

    class Fmi2Slave:
        """Marker: pythonfmu 0.7.0 finds the slave class by a base class of this name."""

    class _Entry(Fmi2Slave):
        """Instantiating it returns an instance of the FMU's slave class (see module doc)."""

        def __new__(cls, **kwargs):
            resources = str(kwargs.get("resources", ""))
            try:
                slave = _load(resources)
            finally:
                while resources in sys.path:  # pythonfmu 0.7.0 prepends it at every instantiation
                    sys.path.remove(resources)
            _SLAVE[:] = [slave]
            return slave(**kwargs)

        @staticmethod
        def _fmu_state_to_bytes(state):
            return _SLAVE[0]._fmu_state_to_bytes(state)

        @staticmethod
        def _fmu_state_from_bytes(data):
            return _SLAVE[0]._fmu_state_from_bytes(data)

    _ENTRY = _Entry
elif _CONFIG and globals() is not locals():  # pythonfmu's class finder executes this file again
    import ctypes as _ctypes
    # it takes the module's globals dict as a borrowed reference and releases it (pythonfmu
    # 0.7.0, findClass): without this one reference per instantiation the dict is freed
    _ctypes.pythonapi.Py_IncRef(_ctypes.py_object(globals()))
    _Entry = _ENTRY  # the class it finds (in these locals) and then takes from the module
