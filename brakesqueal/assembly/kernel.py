"""The compiled stepping kernel (``_kernel.c``): build, load and the ctypes structures.

The C source is compiled once per hash with the system C compiler (the same compiler the
FMUs' FMI wrapper needs) into :func:`brakesqueal._ccompile.cache_dir`; ``BRAKESQUEAL_KERNEL``
names a prebuilt library instead (an FMU carries its own). The structures mirror
``bs_model`` and ``bs_state`` of the C source field by field; :func:`load_kernel` checks
the state's size against the library's.

The array sizes of ``bs_state`` (contact nodes, nodal unknowns, masses, modes) are compile-time
constants: :data:`DEFAULT_SIZES` (the pin-on-disc's 13 nodes fit) or, for a larger model, the
:class:`KernelSizes` of :meth:`KernelSizes.fitting` (contact nodes rounded up to a power of two,
up to :data:`MAXNC_LIMIT`), built with ``-D`` flags into a library of their own;
:func:`state_types` gives the matching ctypes mirror.
"""
from __future__ import annotations

import ctypes
import os
from dataclasses import astuple, dataclass
from functools import lru_cache
from pathlib import Path

from .._ccompile import cache_dir, compile_shared
from ..errors import ParameterError

__all__ = ["KERNEL_SOURCE", "LAW_IDS", "Model", "State", "load_kernel", "kernel_library_path", "KernelSizes",
           "DEFAULT_SIZES", "MAXNC_LIMIT", "state_types",
           "MAXM", "MAXNC", "MAXMASS", "MAXN", "MAXND", "MAXR", "MAXLEV"]

KERNEL_SOURCE = Path(__file__).with_name("_kernel.c")
# sources that _kernel.c #includes (their text enters the library's hash)
KERNEL_INCLUDES = tuple(Path(__file__).with_name(f"_kernel_{part}.c") for part in ("contact", "mass", "newton", "step"))
# -march=native: the library is built on the machine that runs it (BRAKESQUEAL_KERNEL_FLAGS
# replaces the flags, e.g. for a portable build to ship in an FMU)
_FLAGS = ["-shared", "-fPIC", "-O3", "-march=native", "-std=c11", "-D_DEFAULT_SOURCE", "-Wall", "-Wextra"]
_LIBS = ["-lm"]
# sizes compiled into the kernel by default (the #defines of _kernel.c)
MAXM, MAXNC, MAXMASS, MAXN, MAXND = 96, 32, 32, 256, 128
# largest contact-node count of a larger build: the step's work arrays on the C stack grow with it
# (~0.7 MB at 256 nodes, inside the 8 MB default thread stack of Linux with room to spare)
MAXNC_LIMIT = 256
MAXN_LIMIT = 1024  # modes of a larger build (the propagators, N2^2 doubles a level, bound the memory first)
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
        [(name, _D) for name in ("Gefm", "Gsfm", "A2m", "Tq", "Tv", "Gzf", "gap")]


@dataclass(frozen=True)
class KernelSizes:
    """The compile-time sizes of a kernel build (``MAXM``, ``MAXNC``, ``MAXMASS``, ``MAXN``,
    ``MAXND`` of ``_kernel.c``)."""

    maxm: int = MAXM  # nodal unknowns (nb x nodes) + masses
    maxnc: int = MAXNC  # contact nodes
    maxmass: int = MAXMASS  # mistuning masses
    maxn: int = MAXN  # modes
    maxnd: int = MAXND  # disc modes

    @classmethod
    def fitting(cls, n: int, nd: int, nc: int, unknowns: int, nmass: int) -> "KernelSizes":
        """The default sizes if the model fits them, else the smallest larger build: nodes and modes
        rounded up to powers of two, 3 unknowns a node plus the masses. ParameterError naming the
        limit when the model exceeds MAXNC_LIMIT nodes, MAXN_LIMIT modes or MAXMASS masses."""
        if nmass > MAXMASS:
            raise ParameterError("disc.mistuning", nmass, f"the exponential solver holds at most MAXMASS = {MAXMASS} "
                                                          "mistuning masses")
        if nc > MAXNC_LIMIT:
            raise ParameterError("contact.nodes", nc, "the exponential solver holds at most "
                                 f"MAXNC_LIMIT = {MAXNC_LIMIT} contact nodes")
        if n > MAXN_LIMIT:
            raise ParameterError("modes", n, f"the exponential solver holds at most MAXN_LIMIT = {MAXN_LIMIT} modes")
        if n <= MAXN and nd <= MAXND and nc <= MAXNC and unknowns + nmass <= MAXM:
            return DEFAULT_SIZES
        maxnc = max(MAXNC, 1 << (max(nc, 1) - 1).bit_length())
        maxn = max(MAXN, 1 << (n - 1).bit_length())
        maxnd = max(MAXND, 1 << (max(nd, 1) - 1).bit_length())
        return cls(maxm=max(3 * maxnc, unknowns) + MAXMASS, maxnc=maxnc, maxmass=MAXMASS, maxn=maxn, maxnd=maxnd)

    def flags(self) -> list[str]:
        """The -D flags of this build (none for the default sizes)."""
        if self == DEFAULT_SIZES:
            return []
        return [f"-D{k.upper()}={v}" for k, v in zip(("maxm", "maxnc", "maxmass", "maxn", "maxnd"), astuple(self))]


DEFAULT_SIZES = KernelSizes()


def _state_fields(MAXM, MAXNC, MAXMASS, MAXN, MAXND):  # noqa: N803 (the C names)
    """Fields of ``newton_mat`` and ``bs_state`` for the sizes given."""

    class NewtonMat(ctypes.Structure):
        """``newton_mat``: the last factorised Newton matrix, reused by the next step's chord iterations."""

        _fields_ = [(name, ctypes.c_int) for name in ("mt", "na", "nt", "level", "valid")] + \
            [(name, ctypes.c_int * MAXM) for name in ("act", "triv", "piv", "unit")] + \
            [(name, ctypes.c_double * (MAXM * MAXM)) for name in ("J", "Jr")]

    return NewtonMat, [
        ("t", ctypes.c_double), ("x", ctypes.c_double * (2 * MAXN)),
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


@lru_cache(maxsize=None)
def state_types(sizes: KernelSizes = DEFAULT_SIZES) -> tuple[type, type]:
    """(NewtonMat, State): the ctypes mirrors of ``newton_mat`` and ``bs_state`` of a build."""
    newton_mat, fields = _state_fields(*astuple(sizes))

    class State(ctypes.Structure):
        """``bs_state``: time, state x = [q, q'], inputs at t and one step back, step control."""

        _fields_ = fields

    return newton_mat, State


NewtonMat, State = state_types(DEFAULT_SIZES)


def kernel_library_path(sizes: KernelSizes = DEFAULT_SIZES) -> Path:
    """The compiled kernel: ``$BRAKESQUEAL_KERNEL`` if set (a build of the default sizes), else
    built into the cache (with the -D flags of ``sizes``)."""
    env = os.environ.get("BRAKESQUEAL_KERNEL", "").strip()
    if env and sizes == DEFAULT_SIZES:
        return Path(env)
    flags = (os.environ.get("BRAKESQUEAL_KERNEL_FLAGS", "").split() or _FLAGS) + sizes.flags()
    extra = b"".join(p.read_bytes() for p in KERNEL_INCLUDES)
    return compile_shared(KERNEL_SOURCE, cache_dir() / "kernel", "bs_kernel", flags, _LIBS,
                          "the exponential pin-on-disc solver (solver = 'exponential')", extra=extra)


@lru_cache(maxsize=None)
def load_kernel(path: str | None = None, sizes: KernelSizes = DEFAULT_SIZES) -> ctypes.CDLL:
    """Load the kernel library of ``sizes`` (built on first use) and declare its functions;
    RuntimeError if the library's compiled sizes or state size differ from the mirror's."""
    lib = ctypes.CDLL(str(path or kernel_library_path(sizes)))
    i64 = ctypes.c_int64
    lib.bs_advance.argtypes = [ctypes.POINTER(Model), ctypes.c_void_p, i64] + [ctypes.c_double] * 5
    lib.bs_advance.restype = ctypes.c_int
    lib.bs_run.argtypes = [ctypes.POINTER(Model), ctypes.c_void_p, i64, i64, _D, _D, _D, _D,
                           ctypes.POINTER(ctypes.c_int)]
    lib.bs_run.restype = i64
    lib.bs_friction.argtypes = [ctypes.c_int, _D, ctypes.c_int, _D, _D, _D]
    lib.bs_friction.restype = None
    lib.bs_mass_cache_len.argtypes = [ctypes.POINTER(Model)]
    lib.bs_mass_cache_len.restype = i64
    lib.bs_sizes.argtypes = [_I] * 5
    lib.bs_sizes.restype = ctypes.c_int
    got = [ctypes.c_int() for _ in range(5)]
    size = lib.bs_sizes(*[ctypes.byref(s) for s in got])
    state = state_types(sizes)[1]
    if tuple(s.value for s in got) != astuple(sizes) or size != ctypes.sizeof(state):
        raise RuntimeError(f"stepping kernel {path}: compiled sizes {[s.value for s in got]} / {size} "
                           f"do not match the Python side {list(astuple(sizes))} / {ctypes.sizeof(state)}")
    return lib
