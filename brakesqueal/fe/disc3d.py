"""The Ch. 4 disc as a full 3D hex20 model: the cross-check of the Fourier reduction (Sec. 4.2.1).

The thesis meshes the disc in 20-node bricks, 16 radial x 120 around x 4 through, bore
clamped, E 212 GPa (Sec. 4.2.1, 4.3): 114 480 DOFs (109 440 free), 56 eigenpairs below 20 kHz
(6 with Fourier order 0, 25 cos / sin pairs). :mod:`.fourier` solves the same cross-section
exactly in theta; the 3D model differs only by the quadratic interpolation of the hex20
along theta, whose frequency error falls as (n dtheta)^4 (eigenvalue error of quadratic
elements O(h^4), h = r dtheta on a wave of n per revolution; n = order, dtheta = 2 pi / 120).

Canonical form of the double modes (the eigen-solver returns any rotation of a cos / sin
pair): the dominant Fourier order n of each mode (:func:`.solid.fourier_orders`); modes of
one order whose frequencies differ by less than 1e-6 relative form a pair, its two members
M-orthonormal combinations (B1, B2). At the grid angles theta_j the DFT coefficient of
order n of each cylindrical component at each r-z station, D = (C_r, i C_theta, C_z), is
(N / 2) U (a - i b) for the member a cos + b sin of eq. 4.3's convention (u_r, u_z ~ cos n
theta, u_theta ~ sin n theta for the cosine member, as :mod:`.fourier`), so the station and
component where |D_1|^2 + |D_2|^2 is largest give (a_k, b_k) of both members; the cosine
member is a_1 B1 + a_2 B2, the sine member b_1 B1 + b_2 B2 (normalised), and the pair takes
its mean frequency. Signs as :func:`.fourier.solve_harmonic`: the cosine member's largest
|D| real part positive, the sine member's largest |D| imaginary part negative (the same
U); order-0 modes: their largest |D| positive (C_r or C_z, or C_theta of a torsional mode).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import NumericalError
from .eigen import EigenSolver
from .fourier import SectionModes
from .geometry import CH4_DISC, DISC_CH4, AnnularDisc, Material, disc_section
from .solid import SolidModel, SolidModes, cylindrical, fourier_orders, revolve, solve_solid

__all__ = ["DiscModes3D", "FAST_SOLVER", "canonical_disc_modes", "compare_with_fourier", "solve_disc_3d"]

#: the solver chosen by measurement for the Ch. 4 disc (benchmarks/bench_fe_modal.py)
FAST_SOLVER = EigenSolver(backend="auto", method="block", block=16)
_PAIR_RTOL = 1e-6  # [-]: members of one double mode


@dataclass(frozen=True, eq=False)
class DiscModes3D:
    """Canonical 3D modes: ``modes`` (ascending), ``order`` (Fourier order n) and ``rank``
    (index within its order, pairs counted once) of each, ``member`` ('c', 's' or '0')."""

    modes: SolidModes
    order: np.ndarray
    rank: np.ndarray
    member: tuple


def _dft(model: SolidModel, shapes: np.ndarray, n: int) -> np.ndarray:
    """(k, stations x 3) D of the module docstring at order n (complex)."""
    pts, u = cylindrical(model, shapes)
    x, y, z = pts
    nt = model.n_circ
    j = np.mod(np.arctan2(y, x), 2 * np.pi) / (2 * np.pi / nt)
    on = np.abs(j - np.round(j)) < 1e-6
    jj = np.round(j[on]).astype(int) % nt
    keys, inv = np.unique(np.round(np.hypot(x, y)[on], 9) * 1e6 + np.round(z[on], 9), return_inverse=True)
    e = np.exp(-1j * n * 2 * np.pi * jj / nt)
    out = np.zeros((shapes.shape[0], keys.size, 3), complex)
    for c, f in enumerate((1.0, 1j, 1.0)):
        np.add.at(out[:, :, c], (slice(None), inv), f * u[:, on, c] * e)
    return out.reshape(shapes.shape[0], -1)


def _pair(model, B, n):
    D = _dft(model, B, n)
    idx = int(np.argmax(np.sum(np.abs(D) ** 2, axis=0)))
    z = D[:, idx]
    a, b = z.real, -z.imag
    cos = a @ B / np.linalg.norm(a)
    sin = b @ B / np.linalg.norm(b)
    Dc, Ds = _dft(model, np.stack([cos, sin]), n)
    kc, ks = int(np.argmax(np.abs(Dc))), int(np.argmax(np.abs(Ds)))
    return cos * np.sign(Dc[kc].real or 1.0), sin * -np.sign(Ds[ks].imag or -1.0)


def canonical_disc_modes(modes: SolidModes) -> DiscModes3D:
    """Pairs rotated and signed by the rule of the module docstring.

    Parameters
    ----------
    modes : SolidModes
        Mass-normalised modes of a revolved model (:func:`.solid.revolve`), ascending.

    Returns
    -------
    DiscModes3D
        Canonical modes, each pair as (cosine, sine) at its mean frequency.

    Raises
    ------
    NumericalError
        A mode without its pair partner, or a pair where one mode is expected.
    """
    orders = fourier_orders(modes)
    f = modes.frequencies_hz
    used = np.zeros(f.size, bool)
    out_f, out_v, out_n, out_m = [], [], [], []
    for k in range(f.size):
        if used[k]:
            continue
        mates = [
            j
            for j in range(k, f.size)
            if not used[j] and orders[j] == orders[k] and abs(f[j] - f[k]) <= _PAIR_RTOL * f[k]
        ]
        n = int(orders[k])
        used[mates] = True
        if n == 0 or 2 * n == modes.model.n_circ:
            if len(mates) != 1:
                raise NumericalError(f"3D disc: {len(mates)} order-{n} modes at {f[k]:.6f} Hz (one expected)")
            D = _dft(modes.model, modes.shapes[k : k + 1], n)[0]
            i = int(np.argmax(np.abs(D)))
            out_v.append(modes.shapes[k] * np.sign((D[i].real + D[i].imag) or 1.0))
            out_f.append(f[k])
            out_n.append(n)
            out_m.append("0")
            continue
        if len(mates) != 2:
            raise NumericalError(
                f"3D disc: {len(mates)} order-{n} modes at {f[k]:.6f} Hz (a pair expected; "
                "more modes may resolve a pair cut at the last one)"
            )
        out_v.extend(_pair(modes.model, modes.shapes[mates], n))
        out_f.extend([float(np.mean(f[mates]))] * 2)
        out_n.extend([n, n])
        out_m.extend(["c", "s"])
    count: dict[int, int] = {}
    rank = []
    for n, m in zip(out_n, out_m):
        rank.append(count.get(n, 0) - (m == "s"))
        count[n] = rank[-1] + 1
    order = np.array(out_n)
    rank = np.array(rank)
    return DiscModes3D(SolidModes(modes.model, np.array(out_f), np.array(out_v)), order, rank, tuple(out_m))


def solve_disc_3d(
    disc: AnnularDisc = CH4_DISC, material: Material = DISC_CH4, n_modes: int = 56, solver: EigenSolver = FAST_SOLVER
) -> DiscModes3D:
    """The disc in full 3D hex20 (module docstring), its lowest ``n_modes`` eigenpairs, canonical.

    Parameters
    ----------
    disc : AnnularDisc
        Geometry and mesh (default: the Ch. 4 disc, 16 x 120 x 4, Sec. 4.2.1).
    material : Material
        Default: Sec. 4.3, E 212 GPa.
    n_modes : int
        Eigenpairs (each pair member counts; 56 below 20 kHz for the defaults). A pair cut by
        the last one is an error: ask for one more.
    solver : EigenSolver
        Default: the measured choice (:data:`FAST_SOLVER`).

    Returns
    -------
    DiscModes3D
    """
    return canonical_disc_modes(solve_solid(revolve(disc_section(disc), material), n_modes, 10.0, solver))


def compare_with_fourier(three: DiscModes3D, fourier: SectionModes):
    """Relative frequency differences f_3D / f_Fourier - 1 of the modes both give, matched by
    (order, rank): ``(order, rank, f_fourier, diff)`` arrays, one entry per 3D mode.

    Parameters
    ----------
    three : DiscModes3D
        Canonical 3D modes.
    fourier : SectionModes
        The Fourier path on the same cross-section.

    Returns
    -------
    tuple of ndarray

    Raises
    ------
    NumericalError
        A 3D mode without a Fourier twin.
    """
    table = {(int(n), int(m)): f for n, m, f in zip(fourier.order, fourier.rank, fourier.frequencies_hz)}
    missing = [(int(n), int(m)) for n, m in zip(three.order, three.rank) if (int(n), int(m)) not in table]
    if missing:
        raise NumericalError(f"3D modes without a Fourier twin (order, rank): {missing[:5]}")
    ref = np.array([table[(int(n), int(m))] for n, m in zip(three.order, three.rank)])
    return three.order, three.rank, ref, three.modes.frequencies_hz / ref - 1
