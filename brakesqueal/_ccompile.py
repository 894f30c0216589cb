"""Compiling the package's small C sources (FMI wrapper, stepping kernel) into shared libraries.

The system C compiler (``$CC``, else ``cc`` or ``gcc``) builds each library once per hash of
source, flags and extra inputs; an existing library is reused without a compiler. The file
is written under a temporary name and renamed, so that a failed or interrupted build leaves
nothing half-written.
"""

from __future__ import annotations

import hashlib
import os
import shlex
import shutil
import subprocess
import tempfile
from pathlib import Path

from .errors import ParameterError

__all__ = ["find_compiler", "compile_shared", "cache_dir"]


def find_compiler(purpose: str) -> list[str]:
    """The C compiler command: ``$CC`` if set, else ``cc`` or ``gcc`` on PATH.

    Parameters
    ----------
    purpose : str
        What the compiler is needed for (e.g. "building the FMI wrapper"), named in the
        error raised when there is none.

    Returns
    -------
    list of str
        The compiler's absolute path followed by the extra words of ``$CC`` (if any).
        Raises :class:`~brakesqueal.errors.ParameterError` (``CC``) when no compiler is found.
    """
    env = os.environ.get("CC", "").strip()
    candidates = [shlex.split(env)] if env else [["cc"], ["gcc"]]
    for cmd in candidates:
        exe = shutil.which(cmd[0])
        if exe:
            return [exe, *cmd[1:]]
    raise ParameterError(
        "CC",
        env or None,
        f"{purpose} needs a C compiler: install gcc "
        "(Debian/Ubuntu: apt-get install gcc) or set CC to a compiler command",
    )


def cache_dir() -> Path:
    """Where compiled libraries are kept: ``$BRAKESQUEAL_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/brakesqueal`` or ``~/.cache/brakesqueal``."""
    env = os.environ.get("BRAKESQUEAL_CACHE_DIR", "").strip()
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME", "").strip() or str(Path.home() / ".cache")
    return Path(base) / "brakesqueal"


def compile_shared(
    src: Path,
    out_dir: Path,
    stem: str,
    flags: list[str],
    libs: list[str],
    purpose: str,
    extra: bytes = b"",
    include: Path | None = None,
) -> Path:
    """Compile ``src`` into ``out_dir/<stem>-<hash>.so`` (once) and return its path.

    The hash (SHA-256, first 16 hex digits) covers the source text, the flags and libraries
    and ``extra``: a library with that name is reused without compiling.

    Parameters
    ----------
    src : Path
        The C source file.
    out_dir : Path
        The folder of the library (created when missing).
    stem : str
        The library's file name before ``-<hash>.so``.
    flags : list of str
        Compiler flags (e.g. ``["-shared", "-fPIC", "-O2"]``), before the source.
    libs : list of str
        Linker arguments (e.g. ``["-lm"]``), after the source.
    purpose : str
        What the library is for, named in the error raised without a compiler.
    extra : bytes
        Further inputs of the build hashed with the source (e.g. the headers' text).
    include : Path or None
        An include folder (``-I``), or None.

    Returns
    -------
    Path
        The shared library. Raises :class:`~brakesqueal.errors.ParameterError` (``CC``)
        without a compiler and ``RuntimeError`` with the compiler's output if compilation
        fails (nothing is left under the target name then).
    """
    h = hashlib.sha256(Path(src).read_bytes())
    h.update(" ".join(flags + libs).encode())
    h.update(extra)
    out_dir = Path(out_dir)
    target = out_dir / f"{stem}-{h.hexdigest()[:16]}.so"
    if target.is_file():
        return target
    cc = find_compiler(purpose)
    out_dir.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{stem}-", suffix=".so", dir=out_dir)
    os.close(fd)
    cmd = [*cc, *flags, *([f"-I{include}"] if include is not None else []), str(src), "-o", tmp, *libs]
    try:
        res = subprocess.run(cmd, capture_output=True, text=True)
        if res.returncode != 0:
            raise RuntimeError(
                f"compiling {Path(src).name} failed ({shlex.join(cmd)}):\n{res.stderr.strip() or res.stdout.strip()}"
            )
        os.chmod(tmp, 0o755)
        os.replace(tmp, target)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return target
