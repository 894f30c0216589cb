"""The compiled stepping kernel (``_kernel.c``): build, load and the ctypes structures.

The C source is compiled once per hash with the system C compiler (the same compiler the
FMUs' FMI wrapper needs) into :func:`brakesqueal._ccompile.cache_dir`; ``BRAKESQUEAL_KERNEL``
names a prebuilt library instead (an FMU carries its own). The structures mirror
``bs_model`` and ``bs_state`` of the C source field by field; :func:`load_kernel` checks
the state's size against the library's.
"""
from __future__ import annotations

import ctypes
import os
from functools import lru_cache
from pathlib import Path

from .._ccompile import cache_dir, compile_shared

__all__ = ["KERNEL_SOURCE", "LAW_IDS", "Model", "State", "load_kernel", "kernel_library_path",
           "MAXM", "MAXNC", "MAXMASS", "MAXN", "MAXND", "MAXR", "MAXLEV"]

KERNEL_SOURCE = Path(__file__).with_name("_kernel.c")
# sources that _kernel.c #includes (their text enters the library's hash)
KERNEL_INCLUDES = (Path(__file__).with_name("_kernel_contact.c"), Path(__file__).with_name("_kernel_mass.c"))
# -march=native: the library is built on the machine that runs it (BRAKESQUEAL_KERNEL_FLAGS
# replaces the flags, e.g. for a portable build to ship in an FMU)
_FLAGS = ["-shared", "-fPIC", "-O3", "-march=native", "-std=c11", "-D_DEFAULT_SOURCE", "-Wall", "-Wextra"]
_LIBS = ["-lm"]
# sizes compiled into the kernel (the #defines of _kernel.c)
MAXM, MAXNC, MAXMASS, MAXN, MAXND = 96, 32, 32, 256, 128
MAXR = 8  # largest rank of the low-rank contact solve
MAXLEV = 12  # step levels (StepperOptions.levels <= 12)
# friction-law ids of the kernel and their parameters in order (components.friction)
LAW_IDS = {
    "constant": (0, ("coefficient",)),
    "smoothed_coulomb": (1, ("dynamic_coefficient", "smoothing")),
    "stribeck": (2, ("static_coefficient", "dynamic_coefficient", "stribeck_velocity", "exponent",
                     "viscous_coefficient", "smoothing")),
    "pilipchuk_ibrahim": (3, ("static_coefficient", "dynamic_coefficient", "alpha", "beta")),
    "thesis": (4, ("a1", "alpha", "beta", "eta", "dynamic_coefficient")),
}

_D = ctypes.POINTER(ctypes.c_double)
_I = ctypes.POINTER(ctypes.c_int)


class Model(ctypes.Structure):
    """``bs_model``: sizes, propagators per step level, contact data (pointers into numpy
    arrays that the owner keeps alive)."""

    _fields_ = [(name, ctypes.c_int) for name in
                ("n", "nd", "nc", "nb", "nmass", "levels", "law", "unilateral")] + \
        [(name, _D) for name in ("Phi", "Gsu", "Geu", "Gsf", "Gef", "Ye", "Yef", "gl", "Gzu", "Yz", "YeT", "YzT",
                                 "WnT", "VtT",
                                 "A2", "Bu",
                                 "kn", "cn", "kt", "ct", "radii", "law_p", "phi_load",
                                 "mass", "mass_W", "mass_angle0")] + \
        [("mode_n", _I), ("mode_kind", _I), ("G", _D), ("dvec", _D)] + \
        [(name, ctypes.c_double) for name in ("omega_ref", "h_min", "min_ref_speed", "friction_scale", "damping_onset",
                                              "rtol", "atol", "newton_tol")] + \
        [("max_newton", ctypes.c_int), ("chord_factor", ctypes.c_double), ("accept_level", ctypes.c_int),
         ("nr", ctypes.c_int), ("Ur", _D), ("Lr", _D), ("Gsr", _D), ("Ger", _D), ("modal", ctypes.c_int)] + \
        [(name, _D) for name in ("Lam", "Gsum", "Geum", "Gsrm", "Germ", "glm", "Cm", "T", "Ti")] + \
        [("lin_start", ctypes.c_int), ("rn", ctypes.c_int), ("rv", ctypes.c_int), ("Un", _D), ("Uv", _D)] + \
        [("mass_dtheta", ctypes.c_double), ("mcache", _D)] + \
        [(name, _D) for name in ("Gefm", "Gsfm", "A2m", "Tq", "Tv", "Gzf")]


class NewtonMat(ctypes.Structure):
    """``newton_mat``: the last factorised Newton matrix, reused by the next step's chord iterations."""

    _fields_ = [(name, ctypes.c_int) for name in ("mt", "na", "nt", "level", "valid")] + \
        [(name, ctypes.c_int * MAXM) for name in ("act", "triv", "piv", "unit")] + \
        [(name, ctypes.c_double * (MAXM * MAXM)) for name in ("J", "Jr")]


class State(ctypes.Structure):
    """``bs_state``: time, state x = [q, q'], inputs at t and one step back, step control."""

    _fields_ = [("t", ctypes.c_double), ("x", ctypes.c_double * (2 * MAXN)),
                ("u", ctypes.c_double * MAXM), ("u_prev", ctypes.c_double * MAXM),
                ("h_prev", ctypes.c_double), ("fs_rot", ctypes.c_double * MAXND),
                ("level", ctypes.c_int), ("calm", ctypes.c_int),
                ("steps", ctypes.c_int64), ("rejected", ctypes.c_int64),
                ("newton_iters", ctypes.c_int64), ("newton_fail", ctypes.c_int64), ("euler_steps", ctypes.c_int64),
                ("has_prev", ctypes.c_int),
                ("E", ctypes.c_double * (2 * MAXN) * MAXMASS), ("Ym", ctypes.c_double * (4 * MAXNC) * MAXMASS),
                ("a", ctypes.c_double * (2 * MAXN) * MAXMASS), ("jac", NewtonMat),
                ("xi", ctypes.c_double * (2 * MAXN)), ("xi_ok", ctypes.c_int), ("x_stale", ctypes.c_int),
                ("lin_y", ctypes.c_double * (4 * MAXNC)), ("lin_g", ctypes.c_double * MAXNC),
                ("lin_dg", ctypes.c_double * (12 * MAXNC)), ("lin_v", ctypes.c_double * (MAXR + MAXMASS)),
                ("lin_ok", ctypes.c_int),
                ("mref", ctypes.c_double * (MAXLEV * MAXMASS)), ("mref_ok", ctypes.c_int * (MAXLEV * MAXMASS))]


def kernel_library_path() -> Path:
    """The compiled kernel: ``$BRAKESQUEAL_KERNEL`` if set, else built into the cache."""
    env = os.environ.get("BRAKESQUEAL_KERNEL", "").strip()
    if env:
        return Path(env)
    flags = os.environ.get("BRAKESQUEAL_KERNEL_FLAGS", "").split() or _FLAGS
    extra = b"".join(p.read_bytes() for p in KERNEL_INCLUDES)
    return compile_shared(KERNEL_SOURCE, cache_dir() / "kernel", "bs_kernel", flags, _LIBS,
                          "the fast pin-on-disc solver (solver = 'fast')", extra=extra)


@lru_cache(maxsize=None)
def load_kernel(path: str | None = None) -> ctypes.CDLL:
    """Load the kernel library (built on first use) and declare its functions."""
    lib = ctypes.CDLL(str(path or kernel_library_path()))
    i64 = ctypes.c_int64
    lib.bs_advance.argtypes = [ctypes.POINTER(Model), ctypes.POINTER(State), i64] + [ctypes.c_double] * 5
    lib.bs_advance.restype = ctypes.c_int
    lib.bs_run.argtypes = [ctypes.POINTER(Model), ctypes.POINTER(State), i64, i64, _D, _D, _D, _D,
                           ctypes.POINTER(ctypes.c_int)]
    lib.bs_run.restype = i64
    lib.bs_friction.argtypes = [ctypes.c_int, _D, ctypes.c_int, _D, _D, _D]
    lib.bs_friction.restype = None
    lib.bs_mass_cache_len.argtypes = [ctypes.POINTER(Model)]
    lib.bs_mass_cache_len.restype = i64
    lib.bs_sizes.argtypes = [_I] * 5
    lib.bs_sizes.restype = ctypes.c_int
    sizes = [ctypes.c_int() for _ in range(5)]
    size = lib.bs_sizes(*[ctypes.byref(s) for s in sizes])
    if tuple(s.value for s in sizes) != (MAXM, MAXNC, MAXMASS, MAXN, MAXND) or size != ctypes.sizeof(State):
        raise RuntimeError(f"stepping kernel {path}: compiled sizes {[s.value for s in sizes]} / {size} "
                           f"do not match the Python side ({ctypes.sizeof(State)})")
    return lib
