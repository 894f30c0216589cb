"""Output helpers: atomic files and folders (written beside the target, then renamed, so a
failure or an interruption leaves the target as it was and nothing temporary behind), and
JSON for numpy values."""

from __future__ import annotations

import contextlib
import os
import uuid
from pathlib import Path

from .errors import ParameterError

__all__ = ["atomic_path", "atomic_folder", "json_default"]


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, param: str = "path"):
    """Yield a new, empty temporary file's path in the target's folder; on success fsync
    it and move it to ``path``; on any exception (KeyboardInterrupt included) remove it
    and re-raise. A folder that cannot hold a new file raises ParameterError(``param``).

    Parameters
    ----------
    path : str or os.PathLike
        The target file.
    param : str
        Parameter name given in the ParameterError of a folder that cannot hold a new file.

    Yields
    ------
    pathlib.Path
        The temporary file to write (exists, empty).

    Raises
    ------
    ParameterError
        The target's folder cannot hold a new file.
    """
    path = Path(path)
    tmp = path.parent / f".{path.name}.{uuid.uuid4().hex[:8]}.tmp"
    try:
        with open(tmp, "xb"):  # reserve the name; permissions follow the umask
            pass
    except OSError as exc:
        raise ParameterError(
            param, str(path), f"cannot create a file in folder {str(path.parent)!r}: {exc.strerror}"
        ) from exc
    try:
        yield tmp
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def atomic_folder(path: str | os.PathLike):
    """Yield a new temporary folder beside ``path``; on success replace ``path`` (an
    existing folder is removed first) by it; on any exception remove it and re-raise.

    Parameters
    ----------
    path : str or os.PathLike
        The target folder (its parent is created if missing).

    Yields
    ------
    pathlib.Path
        The temporary folder to fill.
    """
    import shutil
    import tempfile

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    try:
        yield tmp
        if path.exists():
            shutil.rmtree(path)
        os.replace(tmp, path)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def json_default(obj):
    """``default=`` for json.dumps: numpy scalars and arrays.

    Parameters
    ----------
    obj : Any
        The object json.dumps cannot serialise itself.

    Returns
    -------
    int, float, complex, bool or list
        ``obj.item()`` of a numpy scalar, ``obj.tolist()`` of an array.

    Raises
    ------
    TypeError
        Anything else (as json.dumps expects of ``default``).
    """
    import numpy as np

    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"{type(obj).__name__} is not JSON serialisable")
