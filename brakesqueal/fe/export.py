"""FE modal data of the Ch. 4 disc and pin as tool-neutral ModalData / UFF 2411+55 (Sec. 4.2),
and the linear pin-on-disc model (eq. 4.18) built on them.

Disc: the Fourier-path modes of the Ch. 4 disc (16 x 4 cross-section, E 212 GPa,
rho 8330, Sec. 4.3) below 20 kHz, each order n >= 1 as its cosine and sine member
(56 modes, as the thesis), on a polar grid of the pin-side surface z = thickness: every
section node radius x ``n_theta`` angles. Cosine member: u_r = U_r cos n theta,
u_theta = U_theta sin n theta, u_z = U_z cos n theta (Disc.from_modal_data's convention),
so the in-plane modes and the tangential surface motion at the contact are carried.
Tags: n = Fourier order, m = rank of the mode within its order (0 = lowest; for FE data
this is not the nodal-circle count: in-plane modes get ranks too), kind 'c' / 's' / '0'.
Pin: the 3D hex20 pin's modes below 20 kHz (13, rigid-body axial and torsion modes
included, as free axially) at the tip-face nodes, the axis nodes and the load point.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..modal.data import ModalData
from .fourier import SectionModes
from .solid import PinModel, SolidModes

__all__ = ["disc_modal_data", "pin_modal_data", "fe_system"]


def disc_modal_data(modes: SectionModes, n_theta: int | None = None, damping_ratio: float = 0.0) -> ModalData:
    """ModalData of a disc's Fourier-path modes on its pin-side surface (module docstring).

    Parameters
    ----------
    modes : SectionModes
        Fourier-path modes of the disc's cross-section.
    n_theta : int or None
        Node angles on the surface (None: 2 max order + 8).
    damping_ratio : float
        Modal damping ratio given to every mode [-].

    Returns
    -------
    ModalData
        Surface nodes [m] and one mode per cos / sin member (the axisymmetric n = 0 once).
    """
    sec = modes.section
    top = sec.line("z", float(sec.nodes[:, 1].max()))
    r = sec.nodes[top, 0]
    z = float(sec.nodes[top[0], 1])
    nmax = int(modes.order.max())
    nt = n_theta if n_theta is not None else 2 * nmax + 8
    th = 2 * np.pi * np.arange(nt) / nt
    R, T = np.meshgrid(r, th, indexing="ij")
    xyz = np.column_stack([(R * np.cos(T)).ravel(), (R * np.sin(T)).ravel(), np.full(R.size, z)])
    f, n_, m_, kind, shapes = [], [], [], [], []
    for k in range(modes.n_modes):
        n = int(modes.order[k])
        U = modes.shapes[k][top]  # (nr, 3)
        members = ("0",) if n == 0 else ("c", "s")
        for kd in members:
            if kd == "s":
                cw, ct = np.sin(n * T), -np.cos(n * T)
            else:
                cw, ct = np.cos(n * T), np.sin(n * T)
                if n == 0:
                    ct = np.ones_like(T)
            ur = U[:, 0:1] * cw
            ut = U[:, 1:2] * ct
            uz = U[:, 2:3] * cw
            ux = ur * np.cos(T) - ut * np.sin(T)
            uy = ur * np.sin(T) + ut * np.cos(T)
            shapes.append(np.column_stack([ux.ravel(), uy.ravel(), uz.ravel()]))
            f.append(modes.frequencies_hz[k])
            n_.append(n)
            m_.append(int(modes.rank[k]))
            kind.append(kd)
    nm = len(f)
    return ModalData(
        np.array(f),
        np.full(nm, damping_ratio),
        np.arange(1, xyz.shape[0] + 1),
        xyz,
        np.array(shapes),
        np.array(n_),
        np.array(m_),
        tuple(kind),
        name="disc",
        description=f"brakesqueal.fe Fourier-path hex20-section disc, {nm} modes",
    )


def pin_modal_data(modes: SolidModes, pin: PinModel, damping_ratio: float = 0.0) -> ModalData:
    """ModalData of the 3D pin at its tip-face nodes, axis nodes and the load point (0, 0, 0).

    Parameters
    ----------
    modes : SolidModes
        Modes of the 3D pin (:func:`~brakesqueal.fe.solid.pin_model`).
    pin : PinModel
        The pin's geometry (tip at x = ``pin.length`` [m]).
    damping_ratio : float
        Modal damping ratio given to every mode [-].

    Returns
    -------
    ModalData
        Nodes [m] and mass-normalised shapes of the selected nodes.
    """
    m = modes.model
    groups = m.groups
    xyz = m.doflocs[:, groups[0]].T
    tip = np.abs(xyz[:, 0] - pin.length) < 1e-12
    axis = (np.abs(xyz[:, 1]) < 1e-12) & (np.abs(xyz[:, 2]) < 1e-12) & (xyz[:, 0] >= -1e-12)
    sel = np.flatnonzero(tip | axis)
    shapes = np.stack([modes.shapes[:, groups[c, sel]] for c in range(3)], axis=2)
    nm = modes.frequencies_hz.size
    return ModalData(
        modes.frequencies_hz,
        np.full(nm, damping_ratio),
        np.arange(1, sel.size + 1),
        xyz[sel],
        shapes,
        -np.ones(nm, int),
        -np.ones(nm, int),
        ("-",) * nm,
        name="pin",
        description=f"brakesqueal.fe 3D hex20 pin, {nm} modes, chuck lines {pin.chuck_length:g} m",
    )


def fe_system(scenario, disc_file: str = "", pin_file: str = "", tangential_coupling: bool | None = None):
    """The scenario's PinOnDisc with the disc and / or pin read from UFF files (absolute paths).

    Parameters
    ----------
    scenario : Scenario
        The scenario whose other settings are kept.
    disc_file, pin_file : str
        UFF file of the disc / pin ('' keeps the scenario's).
    tangential_coupling : bool or None
        Override of the disc's tangential coupling (None: the scenario's).

    Returns
    -------
    PinOnDisc
        The assembled model.
    """
    d = scenario.disc
    if disc_file:
        d = dataclasses.replace(d, modal_file=str(disc_file))
    if tangential_coupling is not None:
        d = dataclasses.replace(d, tangential_coupling=bool(tangential_coupling))
    p = dataclasses.replace(scenario.pin, modal_file=str(pin_file)) if pin_file else scenario.pin
    return dataclasses.replace(scenario, disc=d, pin=p).build_system()
