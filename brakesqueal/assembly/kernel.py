"""The compiled stepping kernel (``_kernel.c``): build, load and the ctypes structures.

The C source is compiled once per hash with the system C compiler (the same compiler the
FMUs' FMI wrapper needs) into :func:`brakesqueal._ccompile.cache_dir`; ``BRAKESQUEAL_KERNEL``
names a prebuilt library instead (an FMU carries its own). The structures mirror
``bs_model``, ``newton_mat`` and ``bs_state`` of ``_kernel_structs.h`` field by field, under the
same names (each field's meaning is the comment next to it there); :func:`load_kernel` compares
every field's offset and size with the library's own ``offsetof`` / ``sizeof``
(``bs_layout``, :func:`layout_faults`).

The array sizes of ``bs_state`` (contact nodes, nodal unknowns, masses, modes) are compile-time
constants: :data:`DEFAULT_SIZES` (the pin-on-disc's 13 nodes fit) or, for a larger model, the
:class:`KernelSizes` of :meth:`KernelSizes.fitting` (contact nodes rounded up to a power of two,
up to :data:`MAXNC_LIMIT`), built with ``-D`` flags into a library of their own;
:func:`state_types` gives the matching ctypes mirror.
"""

from __future__ import annotations

import ctypes
import enum
import os
from dataclasses import astuple, dataclass
from functools import lru_cache
from pathlib import Path

from .._ccompile import cache_dir, compile_shared
from ..errors import ParameterError

__all__ = [
    "KERNEL_SOURCE",
    "LAW_IDS",
    "Model",
    "State",
    "NewtonMat",
    "AdvanceStatus",
    "load_kernel",
    "kernel_library_path",
    "KernelSizes",
    "DEFAULT_SIZES",
    "MAXNC_LIMIT",
    "state_types",
    "kernel_layout",
    "layout_faults",
    "MIRRORED",
    "MAXM",
    "MAXNC",
    "MAXMASS",
    "MAXN",
    "MAXND",
    "MAXR",
    "MAXLEV",
]

KERNEL_SOURCE = Path(__file__).with_name("_kernel.c")
# sources that _kernel.c #includes, one compilation unit (their text enters the library's hash)
KERNEL_INCLUDES = (Path(__file__).with_name("_kernel_structs.h"),) + tuple(
    Path(__file__).with_name(f"_kernel_{part}.c") for part in ("contact", "mass", "newton", "step", "layout")
)
# -march=native: the library is built on the machine that runs it (BRAKESQUEAL_KERNEL_FLAGS
# replaces the flags, e.g. for a portable build to ship in an FMU)
_FLAGS = ["-shared", "-fPIC", "-O3", "-march=native", "-std=c11", "-D_DEFAULT_SOURCE", "-Wall", "-Wextra"]
_LIBS = ["-lm"]
# sizes compiled into the kernel by default (the #defines of _kernel_structs.h)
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
    "stribeck": (
        2,
        (
            "static_coefficient",
            "dynamic_coefficient",
            "stribeck_velocity",
            "exponent",
            "viscous_coefficient",
            "smoothing",
        ),
    ),
    "pilipchuk_ibrahim": (3, ("static_coefficient", "dynamic_coefficient", "alpha", "beta")),
    "thesis": (4, ("a1", "alpha", "beta", "eta", "dynamic_coefficient")),
}

_D = ctypes.POINTER(ctypes.c_double)
_I = ctypes.POINTER(ctypes.c_int)
_INT, _DBL = ctypes.c_int, ctypes.c_double


def _typed(ctype, names: str) -> list[tuple[str, type]]:
    """(name, ctype) for each of the blank-separated ``names``."""
    return [(name, ctype) for name in names.split()]


class AdvanceStatus(enum.IntEnum):
    """What ``bs_advance`` returns and ``bs_run`` sets its status to (``enum advance_status`` of
    ``_kernel.c``, the same values)."""

    DONE = 0  # the interval is done
    NO_SOLUTION = 1  # the contact equations have no solution even at the smallest step
    DIVERGED = 2  # non-finite state (the state is that before the step)


class Model(ctypes.Structure):
    """``bs_model``: sizes, propagators per step level, contact data (pointers into numpy
    arrays that the owner keeps alive); the fields of ``_kernel_structs.h`` in its order."""

    _fields_ = [
        *_typed(_INT, "n_modes n_disc_modes n_nodes inputs_per_node n_masses n_levels law_id unilateral"),
        *_typed(_D, "Phi GsBu GeBu Gs Ge CyGeBu CyGe_disc load_response G0Bu CyG0Bu CyGeBu_cm CyG0Bu_cm"),
        *_typed(_D, "Wn_cm Vt_cm A_accel Bu k_normal c_normal k_tangential c_tangential radii law_params"),
        *_typed(_D, "phi_load mass mass_amplitudes mass_angle0"),
        *_typed(_I, "mode_diameters mode_kind"),
        *_typed(_D, "G_pair two_zeta_omega"),
        *_typed(_DBL, "omega_ref h_min min_ref_speed friction_scale damping_onset rtol atol newton_tol"),
        *_typed(_INT, "max_newton"),
        *_typed(_DBL, "chord_factor"),
        *_typed(_INT, "accept_level friction_rank"),
        *_typed(_D, "Ur Lr GsBu_Ur GeBu_Ur"),
        *_typed(_INT, "modal"),
        *_typed(_D, "Phi_blocks GsBu_modal GeBu_modal GsBu_Ur_modal GeBu_Ur_modal load_response_modal C_modal"),
        *_typed(_D, "T T_inv"),
        *_typed(_INT, "lin_start rank_normal rank_tangential"),
        *_typed(_D, "Un Uv"),
        *_typed(_DBL, "mass_dtheta"),
        *_typed(_D, "mass_cache Ge_disc_modal Gs_disc_modal A_accel_modal T_disc_q T_disc_v G0_disc gap"),
    ]


@dataclass(frozen=True)
class KernelSizes:
    """The compile-time sizes of a kernel build (``MAXM``, ``MAXNC``, ``MAXMASS``, ``MAXN``,
    ``MAXND`` of ``_kernel_structs.h``)."""

    maxm: int = MAXM  # nodal unknowns (inputs_per_node x nodes) + masses
    maxnc: int = MAXNC  # contact nodes
    maxmass: int = MAXMASS  # mistuning masses
    maxn: int = MAXN  # modes
    maxnd: int = MAXND  # disc modes

    @classmethod
    def fitting(cls, n: int, nd: int, nc: int, unknowns: int, nmass: int) -> "KernelSizes":
        """The default sizes if the model fits them, else the smallest larger build: nodes and modes
        rounded up to powers of two, 3 unknowns a node plus the masses.

        Parameters
        ----------
        n, nd, nc : int
            Modes, disc modes and contact nodes of the model.
        unknowns : int
            Nodal unknowns (inputs a node times nodes).
        nmass : int
            Mistuning masses.

        Returns
        -------
        KernelSizes
            :data:`DEFAULT_SIZES` or a larger build; ParameterError naming the limit when the model
            exceeds MAXNC_LIMIT nodes, MAXN_LIMIT modes or MAXMASS masses.
        """
        if nmass > MAXMASS:
            raise ParameterError(
                "disc.mistuning", nmass, f"the exponential solver holds at most MAXMASS = {MAXMASS} mistuning masses"
            )
        if nc > MAXNC_LIMIT:
            raise ParameterError(
                "contact.nodes", nc, f"the exponential solver holds at most MAXNC_LIMIT = {MAXNC_LIMIT} contact nodes"
            )
        if n > MAXN_LIMIT:
            raise ParameterError("modes", n, f"the exponential solver holds at most MAXN_LIMIT = {MAXN_LIMIT} modes")
        if n <= MAXN and nd <= MAXND and nc <= MAXNC and unknowns + nmass <= MAXM:
            return DEFAULT_SIZES
        maxnc = max(MAXNC, 1 << (max(nc, 1) - 1).bit_length())
        maxn = max(MAXN, 1 << (n - 1).bit_length())
        maxnd = max(MAXND, 1 << (max(nd, 1) - 1).bit_length())
        return cls(maxm=max(3 * maxnc, unknowns) + MAXMASS, maxnc=maxnc, maxmass=MAXMASS, maxn=maxn, maxnd=maxnd)

    def flags(self) -> list[str]:
        """The -D flags of this build.

        Returns
        -------
        list of str
            ``-DMAXM=...`` etc.; none for the default sizes.
        """
        if self == DEFAULT_SIZES:
            return []
        return [f"-D{k.upper()}={v}" for k, v in zip(("maxm", "maxnc", "maxmass", "maxn", "maxnd"), astuple(self))]


DEFAULT_SIZES = KernelSizes()


def _state_fields(MAXM, MAXNC, MAXMASS, MAXN, MAXND):  # noqa: N803 (the C names)
    """Fields of ``newton_mat`` and ``bs_state`` for the sizes given."""

    class NewtonMat(ctypes.Structure):
        """``newton_mat``: the last factorised Newton matrix, reused by the next step's chord iterations."""

        _fields_ = [
            *_typed(_INT, "n_unknowns n_active n_trivial level valid"),
            *_typed(_INT * MAXM, "active trivial pivots unit_row"),
            *_typed(_DBL * (MAXM * MAXM), "jacobian lu_active"),
        ]

    n2, ny = 2 * MAXN, 4 * MAXNC
    return NewtonMat, [
        ("t", _DBL),
        ("x", _DBL * n2),
        ("u", _DBL * MAXM),
        ("u_prev", _DBL * MAXM),
        ("h_prev", _DBL),
        ("rotation_force", _DBL * MAXND),
        ("level", _INT),
        ("calm", _INT),
        *_typed(ctypes.c_int64, "steps rejected newton_iters newton_fail held_input_steps"),
        ("has_prev", _INT),
        ("mass_end_columns", _DBL * n2 * MAXMASS),
        ("mass_output_columns", _DBL * ny * MAXMASS),
        ("mass_accel_rows", _DBL * n2 * MAXMASS),
        ("newton_matrix", NewtonMat),
        ("xi", _DBL * n2),
        ("xi_ok", _INT),
        ("x_stale", _INT),
        ("lin_outputs", _DBL * ny),
        ("lin_inputs", _DBL * MAXNC),
        ("lin_tangent", _DBL * (12 * MAXNC)),
        ("lin_unknowns", _DBL * (MAXR + MAXMASS)),
        ("lin_ok", _INT),
        ("mass_ref_angle", _DBL * (MAXLEV * MAXMASS)),
        ("mass_ref_ok", _INT * (MAXLEV * MAXMASS)),
    ]


@lru_cache(maxsize=None)
def state_types(sizes: KernelSizes = DEFAULT_SIZES) -> tuple[type, type]:
    """The ctypes mirrors of ``newton_mat`` and ``bs_state`` of a build.

    Parameters
    ----------
    sizes : KernelSizes
        The build.

    Returns
    -------
    tuple of type
        (NewtonMat, State).
    """
    newton_mat, fields = _state_fields(*astuple(sizes))

    class State(ctypes.Structure):
        """``bs_state``: time, state x = [q, q'], inputs at t and one step back, step control."""

        _fields_ = fields

    return newton_mat, State


NewtonMat, State = state_types(DEFAULT_SIZES)
#: the C structures the Python side mirrors (``_kernel_structs.h``)
MIRRORED = ("bs_model", "newton_mat", "bs_state")


def kernel_library_path(sizes: KernelSizes = DEFAULT_SIZES) -> Path:
    """The compiled kernel library, built into the cache on first use.

    Parameters
    ----------
    sizes : KernelSizes
        The build (its -D flags).

    Returns
    -------
    Path
        ``$BRAKESQUEAL_KERNEL`` if set (a build of the default sizes), else the cached library.
    """
    env = os.environ.get("BRAKESQUEAL_KERNEL", "").strip()
    if env and sizes == DEFAULT_SIZES:
        return Path(env)
    flags = (os.environ.get("BRAKESQUEAL_KERNEL_FLAGS", "").split() or _FLAGS) + sizes.flags()
    extra = b"".join(p.read_bytes() for p in KERNEL_INCLUDES)
    return compile_shared(
        KERNEL_SOURCE,
        cache_dir() / "kernel",
        "bs_kernel",
        flags,
        _LIBS,
        "the exponential pin-on-disc solver (solver = 'exponential')",
        extra=extra,
    )


def kernel_layout(lib: ctypes.CDLL, structure: str) -> tuple[int, list[tuple[str, int, int]]]:
    """The layout of a C structure as the library was compiled (``bs_layout``).

    Parameters
    ----------
    lib : ctypes.CDLL
        A kernel library (:func:`load_kernel`).
    structure : str
        One of :data:`MIRRORED`.

    Returns
    -------
    tuple
        (sizeof, [(field, offsetof, sizeof), ...] in declaration order).
    """
    fn = lib.bs_layout
    fn.argtypes = [
        ctypes.c_char_p,
        ctypes.c_int,
        ctypes.POINTER(ctypes.c_char_p),
        ctypes.POINTER(ctypes.c_int64),
        ctypes.POINTER(ctypes.c_int64),
    ]
    fn.restype = ctypes.c_int
    name, offset, size = ctypes.c_char_p(), ctypes.c_int64(), ctypes.c_int64()
    count = fn(structure.encode(), -1, ctypes.byref(name), ctypes.byref(offset), ctypes.byref(size))
    if count < 0:
        raise ParameterError("structure", structure, f"one of {MIRRORED}")
    total, fields = size.value, []
    for i in range(count):
        fn(structure.encode(), i, ctypes.byref(name), ctypes.byref(offset), ctypes.byref(size))
        fields.append((name.value.decode(), offset.value, size.value))
    return total, fields


def layout_faults(lib: ctypes.CDLL, sizes: KernelSizes = DEFAULT_SIZES) -> list[str]:
    """Where the ctypes mirrors of a build differ from the library's layout, field by field.

    Parameters
    ----------
    lib : ctypes.CDLL
        The kernel library of ``sizes``.
    sizes : KernelSizes
        The build whose mirrors (:class:`Model`, :func:`state_types`) are compared.

    Returns
    -------
    list of str
        One line per difference (a field's name, order, offset or size; a structure's size); empty
        when every field matches.
    """
    faults = []
    for structure, mirror in zip(MIRRORED, (Model, *state_types(sizes))):
        total, c_fields = kernel_layout(lib, structure)
        ours = [(name, getattr(mirror, name).offset, getattr(mirror, name).size) for name, _ in mirror._fields_]
        faults += [f"{structure}: C {c} != Python {p} (name, offset, size)" for c, p in zip(c_fields, ours) if c != p]
        if len(c_fields) != len(ours):
            faults.append(f"{structure}: {len(c_fields)} fields in C, {len(ours)} in Python")
        if total != ctypes.sizeof(mirror):
            faults.append(f"{structure}: sizeof {total} in C, {ctypes.sizeof(mirror)} in Python")
    return faults


@lru_cache(maxsize=None)
def load_kernel(path: str | None = None, sizes: KernelSizes = DEFAULT_SIZES) -> ctypes.CDLL:
    """Load the kernel library of ``sizes`` (built on first use) and declare its functions.

    Parameters
    ----------
    path : str, optional
        A library to load instead of :func:`kernel_library_path`.
    sizes : KernelSizes
        Its build.

    Returns
    -------
    ctypes.CDLL
        The library; RuntimeError if its compiled sizes or the layout of any field of its structures
        differ from the mirror's (:func:`layout_faults`).
    """
    lib = ctypes.CDLL(str(path or kernel_library_path(sizes)))
    i64 = ctypes.c_int64
    lib.bs_advance.argtypes = [ctypes.POINTER(Model), ctypes.c_void_p, i64] + [ctypes.c_double] * 5
    lib.bs_advance.restype = ctypes.c_int
    lib.bs_run.argtypes = [
        ctypes.POINTER(Model),
        ctypes.c_void_p,
        i64,
        i64,
        _D,
        _D,
        _D,
        _D,
        ctypes.POINTER(ctypes.c_int),
    ]
    lib.bs_run.restype = i64
    lib.bs_friction.argtypes = [ctypes.c_int, _D, ctypes.c_int, _D, _D, _D]
    lib.bs_friction.restype = None
    lib.bs_mass_cache_len.argtypes = [ctypes.POINTER(Model)]
    lib.bs_mass_cache_len.restype = i64
    lib.bs_sizes.argtypes = [_I] * 5
    lib.bs_sizes.restype = ctypes.c_int
    got = [ctypes.c_int() for _ in range(5)]
    lib.bs_sizes(*[ctypes.byref(s) for s in got])
    if tuple(s.value for s in got) != astuple(sizes):
        raise RuntimeError(
            f"stepping kernel {path}: compiled sizes {[s.value for s in got]} "
            f"do not match the Python side {list(astuple(sizes))}"
        )
    if not hasattr(lib, "bs_layout"):
        raise RuntimeError(f"stepping kernel {path}: no bs_layout (a library of an older source)")
    faults = layout_faults(lib, sizes)
    if faults:
        raise RuntimeError(f"stepping kernel {path}: the ctypes mirror differs from the library:\n" + "\n".join(faults))
    return lib
