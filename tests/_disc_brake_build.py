"""The package's DiscBrake built on the modal data of the second implementation
(tests/_disc_brake_reference.py): the same disc modes, the pads' complete modal bases (so the two
models are one coordinate change apart), the same contact, clamp and drive."""

import _disc_brake_reference as R
import numpy as np
from numpy.polynomial import polynomial as npoly
from scipy import linalg

from brakesqueal.assembly.disc_brake import DiscBrake
from brakesqueal.components.caliper import Caliper, CaliperLink
from brakesqueal.components.disc import Disc
from brakesqueal.components.drive import RPM, ConstantSpeed, SpeedProfile
from brakesqueal.components.friction import ConstantFriction
from brakesqueal.components.pad import Pad
from brakesqueal.components.pad_contact import AreaContact
from brakesqueal.modal.data import ModalData

H, RI, RO = 0.02, 0.07, 0.14
COEF = dict(kn_hat=5e11, cn_hat=1e6, kt_hat=1e11, ct_hat=2e5, slope=1e5)
LOAD, MU, RPM_DRIVE = 2000.0, 0.4, 600.0


def ref_disc(mirror=False, zeta=0.01):
    """(0,0), (2,0)c/s, (3,0)c/s, (2,1)c/s: W(r) = a (r - ri)^2 (1 + b (r - ri)) [1/sqrt(kg)]."""
    n = np.array([0, 2, 2, 3, 3, 2, 2])
    kind = np.array([0, 1, -1, 1, -1, 1, -1])
    f = np.array([2600.0, 1400, 1400, 3100, 3100, 4200, 4200])
    ab = [(150.0, 2.0), (220.0, -3.0), (220.0, -3.0), (260.0, 1.0), (260.0, 1.0), (180.0, -25.0), (180.0, -25.0)]
    coef = []
    for a, b in ab:
        c = npoly.polymul(npoly.polypow([-RI, 1.0], 2), [1.0 - b * RI, b]) * a * (-1.0 if mirror else 1.0)
        coef.append(np.r_[c, np.zeros(4 - len(c))])
    return R.RefDisc(n, kind, 2 * np.pi * f, np.full(7, zeta), np.array(coef), H, RI, RO)


def package_disc(rd: R.RefDisc, masses=()):
    """The package Disc with the reference's modes (profile W, T = (h/2) n W / r, Disc's convention)."""
    m = np.array([0, 0, 0, 0, 0, 1, 1])

    def profile(r):
        r = np.atleast_1d(np.asarray(r, float))
        W = np.array([np.polyval(c[::-1], r) for c in rd.coef])
        return W, 0.5 * rd.thickness * rd.n[:, None] * W / r[None, :]

    return Disc(rd.n, m, rd.kind, rd.omega, rd.zeta, profile, rd.inner, rd.outer, rd.thickness, masses)


def ref_pads(
    mirror=False, rotate=0.0, supports=True, zeta=0.02, inboard_load=([1, 4], [0.4, 0.6]), reflect=False, **kw
):
    """Outboard pad (theta = 0.3 rad centre) and inboard pad (0.36 rad), different grids and actuation
    (backplate node masses 0.3 kg: a pad mode near the disc's (2,0) pair, which couples at mu ~ 0.3);
    ``mirror``: the same pads on the opposite faces; ``rotate``: both turned by that angle;
    ``reflect``: the pads reflected theta -> -theta (their actuation is symmetric in theta)."""
    f_out, f_in = (-1, 1) if mirror else (1, -1)
    s = -1.0 if reflect else 1.0  # theta -> -theta (both grids symmetric about their centre)
    kw = {"m_back": 0.3, "supports": supports, "zeta": zeta, **kw}
    out = R.lattice_pad(
        f_out,
        [0.09, 0.125],
        s * (rotate + 0.3) + np.array([-0.35, 0.0, 0.35]),
        f_out * H / 2,
        0.015,
        [3, 5],
        [0.5, 0.5],
        **kw,
    )
    inn = R.lattice_pad(
        f_in, [0.092, 0.122], s * (rotate + 0.36) + np.array([-0.3, 0.0, 0.3]), f_in * H / 2, 0.015, *inboard_load, **kw
    )
    return [out, inn]


def pad_from_ref(p: R.RefPad, name):
    """A Pad with the physical pad's complete mass-normalised basis (supports and abutments in it):
    face shapes in (u_r, u_theta, u_z) at each face node, load and support matrices projected."""
    om, Phi = p.modes()
    _, _, S = p.matrices()
    sh = []
    for h in p.face_nodes:
        th = np.arctan2(p.pos[h, 1], p.pos[h, 0])
        U = Phi[3 * h : 3 * h + 3]
        sh.append(np.stack([R._er(th) @ U, R._etheta(th) @ U, U[2]], axis=1))
    r = np.hypot(p.pos[p.face_nodes, 0], p.pos[p.face_nodes, 1])
    th = np.arctan2(p.pos[p.face_nodes, 1], p.pos[p.face_nodes, 0])
    return Pad(
        om,
        p.zeta,
        p.face,
        r,
        th,
        p.areas,
        np.array(sh),
        Phi.T @ p.load(),
        Phi.T @ S @ Phi,
        grid=p.grid,
        name=name,
        link_shapes=-p.face * Phi[3 * p.load_nodes + 2],
        link_weights=p.load_weights,
    ), Phi


def free_modal_data(p: R.RefPad, name):
    """The free lattice's modes (no supports, no abutments) as UFF-like ModalData (Cartesian, in place)."""
    M = np.diag(np.repeat(p.mass, 3))
    lam, Phi = linalg.eigh(p._stiff(p.springs), M)
    k = len(p.mass)
    return ModalData(
        np.sqrt(np.clip(lam, 0, None)) / (2 * np.pi),
        np.zeros(lam.size),
        np.arange(1, k + 1),
        p.pos,
        Phi.T.reshape(lam.size, k, 3),
        np.full(lam.size, -1),
        np.full(lam.size, -1),
        tuple("-" * lam.size),
        name=name,
    )


def pad_from_modal_data(p: R.RefPad, name):
    """The supplier path: the free lattice's modes, the supports and abutments given to
    Pad.from_modal_data as its springs."""
    data = free_modal_data(p, name)
    ab = [a[0] for a in p.abutments]
    return Pad.from_modal_data(
        data,
        p.face,
        p.pos[p.face_nodes],
        p.pos[p.load_nodes],
        p.load_weights,
        support_stiffness=sum(s[3] for s in p.supports),
        abutment_points=p.pos[ab],
        abutment_stiffness=sum(a[1] for a in p.abutments),
        radial_stiffness=sum(a[2] for a in p.abutments),
        grid=p.grid,
        name=name,
    )


def contact(mu=MU, coef=COEF, law=None):
    return AreaContact(
        coef["kn_hat"],
        coef["kt_hat"],
        coef["cn_hat"],
        coef["ct_hat"],
        coef["slope"],
        ConstantFriction(mu) if law is None else law,
    )


def ref_caliper(pads, k_guide=5e6):
    nodes = [(i, n, w) for i, p in enumerate(pads) for n, w in zip(p.load_nodes, p.load_weights)]
    return R.RefCaliper(nodes, 0.4, 3e8, k_guide, 2e8, 0.02, tuple(p.face for p in pads))


def caliper_from_ref(c: R.RefCaliper, pads):
    _, _, _, om, Phi = c.matrices()
    links = []
    for i, p in enumerate(pads):
        rows = [a for a, (pi, _, _) in enumerate(c.nodes) if pi == i]
        links.append(CaliperLink(i, -p.face * Phi[rows], c.k_link))
    return Caliper(om, c.zeta), links, Phi


def pair(
    mirror=False,
    rotate=0.0,
    caliper=False,
    mu=MU,
    coef=COEF,
    disc_zeta=0.01,
    supplier=False,
    masses=(),
    pad_zeta=0.02,
    law=None,
    drive_rpm=RPM_DRIVE,
    **pad_kw,
):
    """(reference, package brake, T: physical = T modal); ``law``: a friction law instead of
    ConstantFriction(mu) (then ``mu`` must be its mu(V = +-1), the static friction); ``drive_rpm`` < 0: the
    disc turning backwards."""
    rd = ref_disc(mirror, disc_zeta)
    rp = ref_pads(mirror, rotate, supports=not caliper, zeta=0.0 if supplier else pad_zeta, **pad_kw)
    cal = ref_caliper(rp) if caliper else None
    ref = R.RefBrake(
        rd,
        rp,
        **coef,
        load=LOAD,
        mu_static=mu,
        static_speed=drive_rpm * RPM,
        caliper=cal,
        masses=[(m.mass, m.radius, m.angle) for m in masses],
    )
    if supplier:
        pads, phis = [pad_from_modal_data(p, nm) for p, nm in zip(rp, ("out", "in"))], None
    else:
        built = [pad_from_ref(p, nm) for p, nm in zip(rp, ("out", "in"))]
        pads, phis = [b[0] for b in built], [b[1] for b in built]
    kw = {}
    if caliper:
        c, links, phic = caliper_from_ref(cal, rp)
        kw = dict(caliper=c, links=links)
        phis = phis + [phic] if phis is not None else None
    drive = ConstantSpeed(drive_rpm) if drive_rpm > 0 else SpeedProfile((0.0, 1.0), (drive_rpm, drive_rpm))
    brake = DiscBrake(package_disc(rd, masses), pads, contact(mu, coef, law), LOAD, drive, True, True, **kw)
    T = linalg.block_diag(np.eye(rd.size), *phis) if phis is not None else None
    return ref, brake, T
