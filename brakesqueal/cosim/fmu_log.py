"""FMI 2.0 logger callbacks for fmpy hosts that outlive the instances they serve.

fmpy formats the variadic log message in a native proxy (``fmpy.logging.addLoggerProxy``)
that keeps **one** Python logger per process: each call replaces it, and every FMU instance
whose callbacks went through the proxy calls the latest one. A logger made per instance is
therefore wrong twice: messages of all instances reach the newest instance's logger, and once
that instance is garbage-collected the proxy calls freed memory (the segfault in
fmi2SetRealInputDerivatives seen in test runs, a log message of a later FMU reaching a
callback of an earlier test's instance).

Here the proxy always holds :data:`_LOGGER`, made once for the life of the process, and each
instance gets its own ``componentEnvironment`` key (FMI 2.0 Sec. 2.1.5: handed back to the
logger unchanged), by which :func:`_dispatch` finds the instance's message handler. Messages
of instances not made here (key unknown, e.g. fmpy's default callbacks) go to fmpy's
``printLogMessage``, what fmpy does without us.
"""
from __future__ import annotations

import ctypes
import itertools
import threading
import types
import weakref
from typing import Callable

from fmpy.fmi1 import printLogMessage
from fmpy.fmi2 import defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

__all__ = ["MessageHandler", "host_callbacks", "release_callbacks"]

MessageHandler = Callable[[int, str, str], None]
"""on_message(status, category, message): status is the fmi2Status code."""

_HANDLERS: dict[int, Callable[[], MessageHandler | None]] = {}  # key -> handler (or a weak one)
_KEYS = itertools.count(1)
_LOCK = threading.Lock()


def _text(value) -> str:
    if value is None:
        return ""
    return value.decode(errors="replace") if isinstance(value, bytes) else str(value)


def _dispatch(env, instance_name, status, category, message) -> None:
    ref = _HANDLERS.get(env or 0)
    handler = ref() if ref is not None else None
    if handler is None:
        printLogMessage(env, instance_name, status, category, message)
        return
    handler(int(status), _text(category), _text(message))


_LOGGER = fmi2CallbackLoggerTYPE(_dispatch)  # process lifetime: the native proxy points at it


def host_callbacks(on_message: MessageHandler) -> fmi2CallbackFunctions:
    """Callbacks for ``FMU2Slave.instantiate(callbacks=...)`` whose log messages (formatted)
    reach ``on_message`` only. Keep the returned structure as long as the instance; its
    handler is forgotten when the structure is collected or :func:`release_callbacks` is
    called. A bound method is held weakly (its object may own the structure).

    Parameters
    ----------
    on_message : MessageHandler
        ``on_message(status, category, message)``: the fmi2Status code (int) and the decoded
        category and formatted message (str) of each log call of the instance.

    Returns
    -------
    fmi2CallbackFunctions
        fmpy's callback structure: the process-wide logger, fmpy's memory functions and a
        ``componentEnvironment`` key of its own (FMI 2.0 Sec. 2.1.5).
    """
    from fmpy.logging import addLoggerProxy
    if isinstance(on_message, types.MethodType):
        ref = weakref.WeakMethod(on_message)
    else:
        ref = lambda: on_message  # noqa: E731 - same call shape as the weak reference
    with _LOCK:
        key = next(_KEYS)
        _HANDLERS[key] = ref
    cb = fmi2CallbackFunctions()
    cb.logger = _LOGGER
    cb.allocateMemory = defaultCallbacks.allocateMemory  # fmpy's, of process lifetime
    cb.freeMemory = defaultCallbacks.freeMemory
    cb.componentEnvironment = key
    addLoggerProxy(ctypes.byref(cb))  # sets the proxy's one logger to _LOGGER (again)
    weakref.finalize(cb, _forget, key)
    return cb


def _forget(key: int) -> None:
    with _LOCK:
        _HANDLERS.pop(key, None)


def release_callbacks(cb: fmi2CallbackFunctions) -> None:
    """Forget the handler of ``cb`` (later messages with its key go to fmpy's printer).

    Parameters
    ----------
    cb : fmi2CallbackFunctions
        A structure made by :func:`host_callbacks`.
    """
    _forget(cb.componentEnvironment or 0)
