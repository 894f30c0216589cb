"""The thesis' Ch. 4 FE disc and pin as modal data, computed on demand and cached (Sec. 4.2-4.3).

Disc (Sec. 4.2.1): 20-node bricks, 16 radial x 4 through the thickness (the 120 around are
exact in the Fourier reduction, :mod:`.fourier`), bore clamped, rim free; every mode below
``max_frequency`` (56 below 20 kHz with E 212 GPa, as the thesis), on the pin-side surface
(:func:`.export.disc_modal_data`, cosine / sine members exact, shape signs fixed there).

Pin (Sec. 4.2.2, Figs. 4.3-4.4): 38 x 6 x 6 hex20, the normal motion suppressed on the four
jaw lines inside the chuck, free axially (:func:`.solid.pin_model`), every mode below
``max_frequency`` (13 below 20 kHz, as the thesis). The square section makes every bending
pair a double mode (y and z bending at one frequency) and the two rigid-body modes (axial
slide, torsion) a double zero; an eigen-solver returns any rotation of such a pair. Rule that
makes the result independent of round-off (:func:`canonical_pin_modes`): modes whose
frequencies differ by less than 1e-6 relative + 0.5 Hz form a cluster; within a cluster the
modes are rotated so that the first maximises the tip's sliding displacement u_y, the next
(orthogonal to it) the radial u_z, then the axial u_x, then the twist of the tip face;
a cluster's modes take its mean frequency, and modes below 1 Hz are rigid (0 Hz). Each
mode's sign makes its largest probe (tip u_y, u_z, u_x, twist x width / 2) positive, and its
family (``bending_y``, ``bending_z``, ``axial``, ``torsion``) is that probe's.

Cache: the modal data go to ``<cache>/fe_ch4_<body>_<sha256 of the inputs>.npz`` (exact
doubles), ``<cache>`` = ``$BRAKESQUEAL_CACHE_DIR`` or ``$XDG_CACHE_HOME/brakesqueal`` or
``~/.cache/brakesqueal``; a cache that cannot be written is skipped.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np

from ..modal.data import ModalData
from .export import disc_modal_data, pin_modal_data
from .fourier import solve_fourier
from .geometry import AnnularDisc, Material, disc_section
from .solid import PinModel, SolidModes, pin_model, solve_solid

__all__ = ["CACHE_VERSION", "PIN_FAMILIES", "cache_dir", "fe_disc_data", "fe_pin_data", "canonical_pin_modes"]

#: bump when the FE models or the export change, so that old cache files are not reused
CACHE_VERSION = 1
PIN_FAMILIES = ("bending_y", "bending_z", "axial", "torsion")  # probe order of the rule above
_RIGID_HZ = 1.0  # below: rigid-body mode (the rigid pin's axial slide and torsion are 0 Hz)
_CLUSTER_RTOL, _CLUSTER_ATOL = 1e-6, 0.5  # [-], [Hz]: members of one double mode


def cache_dir() -> Path:
    """The user cache folder of the FE modal data (module docstring)."""
    env = os.environ.get("BRAKESQUEAL_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "brakesqueal"


def _key(body: str, inputs: dict) -> Path:
    text = json.dumps({"version": CACHE_VERSION, "body": body, **inputs}, sort_keys=True)
    return cache_dir() / f"fe_ch4_{body}_{hashlib.sha256(text.encode()).hexdigest()[:20]}.npz"


def _save(path: Path, data: ModalData, family: tuple) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(suffix=".npz", dir=path.parent)
        os.close(fd)
        np.savez(
            tmp,
            frequencies_hz=data.frequencies_hz,
            damping_ratios=data.damping_ratios,
            point_ids=data.point_ids,
            point_coords=data.point_coords,
            shapes=data.shapes,
            mode_n=data.mode_n,
            mode_m=data.mode_m,
            mode_kind=np.array(data.mode_kind),
            name=np.array(data.name),
            description=np.array(data.description),
            family=np.array(family),
        )
        os.replace(tmp, path)
    except OSError:
        return


def _load(path: Path):
    if not path.is_file():
        return None
    try:
        with np.load(path) as z:
            data = ModalData(
                z["frequencies_hz"],
                z["damping_ratios"],
                z["point_ids"],
                z["point_coords"],
                z["shapes"],
                z["mode_n"],
                z["mode_m"],
                tuple(str(k) for k in z["mode_kind"]),
                str(z["name"]),
                str(z["description"]),
            )
            return data, tuple(str(f) for f in z["family"])
    except (OSError, ValueError, KeyError):
        return None


def _cached(body: str, inputs: dict, compute):
    path = _key(body, inputs)
    hit = _load(path)
    if hit is not None:
        return hit
    data, family = compute()
    _save(path, data, family)
    return data, family


def fe_disc_data(
    outer_radius: float,
    inner_radius: float,
    thickness: float,
    youngs_modulus: float,
    density: float,
    poisson_ratio: float,
    max_frequency: float = 20000.0,
) -> ModalData:
    """Modal data of the Ch. 4 FE disc (module docstring; Sec. 4.2.1 mesh 16 x 120 x 4).

    Parameters
    ----------
    outer_radius, inner_radius, thickness : float
        Geometry [m] (Sec. 4.3: 0.150, 0.0114, 0.020).
    youngs_modulus, density, poisson_ratio : float
        Material (Sec. 4.3: 212 GPa, 8330 kg/m^3, 0.3).
    max_frequency : float
        Modes kept: all below it [Hz] (Sec. 4.3: 20 kHz, 56 modes).

    Returns
    -------
    ModalData
        Cosine / sine members tagged n, m (rank within the order), kind; shapes on the pin-side face.
    """
    geo = AnnularDisc(
        outer_radius, inner_radius, thickness, radial_elements=16, thickness_elements=4, circumferential_elements=120
    )
    mat = Material(youngs_modulus, density, poisson_ratio)
    inputs = {
        "geometry": [outer_radius, inner_radius, thickness, 16, 4, 120],
        "material": [youngs_modulus, density, poisson_ratio],
        "max_frequency": max_frequency,
    }

    def compute():
        modes = solve_fourier(disc_section(geo), mat, max_frequency=max_frequency)
        data = disc_modal_data(modes)
        return data, tuple(data.mode_labels())

    return _cached("disc", inputs, compute)[0]


def _probes(modes: SolidModes, pin: PinModel) -> np.ndarray:
    """(k, 4) tip probes of each mode: u_y, u_z, u_x on the axis, twist x width / 2."""
    groups = modes.model.groups
    xyz = modes.model.doflocs[:, groups[0]].T

    def at(y, z):
        d = np.linalg.norm(xyz - np.array([pin.length, y, z]), axis=1)
        return int(np.argmin(d))

    c, yp, ym = at(0.0, 0.0), at(pin.width / 2, 0.0), at(-pin.width / 2, 0.0)
    u = lambda comp, node: modes.shapes[:, groups[comp, node]]  # noqa: E731
    return np.column_stack([u(1, c), u(2, c), u(0, c), 0.5 * (u(2, yp) - u(2, ym))])


def canonical_pin_modes(modes: SolidModes, pin: PinModel) -> tuple[SolidModes, tuple]:
    """Modes rotated, signed and labelled by the rule of the module docstring.

    Parameters
    ----------
    modes : SolidModes
        Mass-normalised modes of :func:`.solid.pin_model`, ascending.
    pin : PinModel
        The pin they belong to (tip position and width for the probes).

    Returns
    -------
    (SolidModes, tuple of str)
        The canonical modes and their families.
    """
    f = np.where(modes.frequencies_hz < _RIGID_HZ, 0.0, modes.frequencies_hz)
    V = modes.shapes.copy()
    P = _probes(modes, pin)
    out_v, out_f = [], []
    k = 0
    while k < f.size:
        j = k + 1
        while j < f.size and f[j] - f[j - 1] <= _CLUSTER_RTOL * f[j - 1] + _CLUSTER_ATOL:
            j += 1
        B, Q = V[k:j], P[k:j]  # cluster basis (orthonormal in M) and its probes
        for p in range(Q.shape[1]):
            if B.shape[0] == 0:
                break
            a = Q[:, p]
            if np.linalg.norm(a) <= 1e-9 * np.abs(Q).max():
                continue
            c = a / np.linalg.norm(a)
            out_v.append(c @ B)
            # the rest of the cluster: the orthogonal complement of c
            comp = np.linalg.svd(np.eye(c.size) - np.outer(c, c))[0][:, : c.size - 1]
            B, Q = comp.T @ B, comp.T @ Q
        out_v.extend(B)
        out_f.extend([float(np.mean(f[k:j]))] * (j - k))
        k = j
    shapes = np.array(out_v)
    canon = SolidModes(modes.model, np.array(out_f), shapes)
    P = _probes(canon, pin)
    top = np.argmax(np.abs(P), axis=1)
    sign = np.sign(P[np.arange(P.shape[0]), top])
    canon = SolidModes(modes.model, canon.frequencies_hz, shapes * np.where(sign == 0, 1.0, sign)[:, None])
    return canon, tuple(PIN_FAMILIES[t] for t in top)


def fe_pin_data(
    length: float,
    width: float,
    depth: float,
    youngs_modulus: float,
    density: float,
    poisson_ratio: float,
    max_frequency: float = 20000.0,
    chuck_length: float = PinModel.chuck_length,
) -> tuple[ModalData, tuple]:
    """Modal data and families of the Ch. 4 FE pin (module docstring; Sec. 4.2.2, 38 x 6 x 6).

    Parameters
    ----------
    length, width, depth : float
        Pin [m] from the chuck front to the tip face, sliding and radial section sides (Sec. 4.3).
    youngs_modulus, density, poisson_ratio : float
        Material (Sec. 4.3: 241 GPa, 7843 kg/m^3, 0.3).
    max_frequency : float
        Modes kept: all below it [Hz] (Sec. 4.3: 13 modes below 20 kHz).
    chuck_length : float
        Length of the jaw lines inside the chuck [m] (not in the thesis, :class:`.solid.PinModel`).

    Returns
    -------
    (ModalData, tuple of str)
        Shapes at the tip face, the axis and the load point; one family per mode.
    """
    pm = PinModel(length, width, depth, chuck_length, material=Material(youngs_modulus, density, poisson_ratio))
    inputs = {
        "geometry": [length, width, depth, chuck_length, 38, 6, 6],
        "material": [youngs_modulus, density, poisson_ratio],
        "max_frequency": max_frequency,
    }

    def compute():
        n = 16
        while True:
            modes = solve_solid(pin_model(pm), n)
            if modes.frequencies_hz[-1] >= max_frequency or n > 200:
                break
            n *= 2
        keep = modes.frequencies_hz < max_frequency
        modes, family = canonical_pin_modes(SolidModes(modes.model, modes.frequencies_hz[keep], modes.shapes[keep]), pm)
        return pin_modal_data(modes, pm), family

    return _cached("pin", inputs, compute)
