"""BLAS thread pools for work made of many small dense problems.

OpenBLAS starts one thread per core for every call. For the matrices here (a few tens to a
few hundred rows: stability maps, sweeps, mode tracking, the FE Fourier path, the monolithic
integrator's solves) a call is too short to share, and on a busy machine every call waits
for a core that another process holds: with one other busy process on a 2-core machine
the FE Fourier path of ``benchmarks/bench_fe_modal.py`` ran about 4x faster with one BLAS
thread than with the default pools (``benchmarks/README.md``).

:func:`blas_threads` limits the BLAS pools (``threadpoolctl``) for the duration of a block
or a decorated call, and restores them after. Its default is 1. The environment variable
``BRAKESQUEAL_BLAS_THREADS`` overrides every call: an integer >= 1, or ``default`` to leave
the pools as BLAS set them (e.g. on an idle many-core machine with large problems).
Without ``threadpoolctl`` (a dependency of the package, but an FMU's host Python needs only
numpy and scipy) the limit is skipped.
"""

from __future__ import annotations

import contextlib
import os

from .errors import ParameterError

try:
    from threadpoolctl import threadpool_limits
except ImportError:  # pragma: no cover - an FMU host without threadpoolctl: pools left as they are
    threadpool_limits = None

__all__ = ["blas_threads", "blas_thread_limit", "ENV_VAR"]

ENV_VAR = "BRAKESQUEAL_BLAS_THREADS"


def blas_thread_limit(n: int = 1) -> int | None:
    """The limit :func:`blas_threads` applies: ``BRAKESQUEAL_BLAS_THREADS`` if set, else ``n``;
    None means no limit (``default``).

    Parameters
    ----------
    n : int
        The number of BLAS threads asked for (>= 1), used when the environment variable is
        not set.

    Returns
    -------
    int or None
        The thread limit (>= 1), or None to leave the pools as BLAS set them. Raises
        :class:`~brakesqueal.errors.ParameterError` for a value that is not an integer >= 1
        or ``default``.
    """
    text = os.environ.get(ENV_VAR, "").strip()
    if not text:
        value = n
    elif text.lower() == "default":
        return None
    else:
        try:
            value = int(text)
        except ValueError:
            raise ParameterError(ENV_VAR, text, "must be an integer >= 1 or 'default'") from None
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ParameterError(ENV_VAR if text else "blas_threads", value, "must be an integer >= 1 or 'default'")
    return value


@contextlib.contextmanager
def blas_threads(n: int = 1):
    """Run the block (or, as ``@blas_threads()``, the decorated function) with at most ``n``
    BLAS threads (environment override: module docstring).

    Parameters
    ----------
    n : int
        The largest number of BLAS threads (>= 1) while the block runs; the pools are
        restored after it.
    """
    limit = blas_thread_limit(n)
    if limit is None or threadpool_limits is None:
        yield
        return
    with threadpool_limits(limits=limit, user_api="blas"):
        yield
