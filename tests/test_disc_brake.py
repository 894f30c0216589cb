"""The disc brake with pads and area contact (brakesqueal.assembly.disc_brake, components.pad,
components.pad_contact, fe.pad3d, analysis.disc_brake, scenario.disc_brake, ``brakesqueal disc-brake``).

(a) reduction to the rig: the pin as a one-row pad reproduces the PinOnDisc model (a second
    implementation of the same equations) to round-off;
(b) kinematics and statics against analytic facts: the two faces' normals and the plate's
    thickness rotation, trapezoidal area shares of an annular sector, the clamp balanced by the
    contact forces (the rigid-body modes of the free-free pad basis), six rigid-body modes;
(c) the generic brake's least stable mode (regression value, tests/reference/regression.json);
(d) scenario validation and the command line.
"""

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from brakesqueal._linalg import first_order
from brakesqueal.analysis.disc_brake import brake_cea, growth_map
from brakesqueal.assembly.disc_brake import DiscBrake
from brakesqueal.assembly.pin_on_disc import PinOnDisc
from brakesqueal.assembly.stepper import PinOnDiscStepper
from brakesqueal.cli import main
from brakesqueal.components.friction import ConstantFriction
from brakesqueal.components.pad import Pad
from brakesqueal.components.pad_contact import AreaContact
from brakesqueal.errors import ParameterError
from brakesqueal.fe.geometry import Material
from brakesqueal.fe.pad3d import PadMesh, PadSupport, pad_modes
from brakesqueal.scenario.disc_brake import load_disc_brake_scenario, parse_disc_brake_scenario
from brakesqueal.scenario.parse import read_toml

import _reference as ref

ROOT = Path(__file__).resolve().parents[1]
GENERIC = ROOT / "scenarios" / "disc_brake_generic.toml"
FRICTION = Material(5e9, 2500.0, 0.25)
STEEL = Material(210e9, 7850.0, 0.3)


def _pin_pad_brake(system: PinOnDisc, static_friction=True) -> DiscBrake:
    c = system.contact
    pad = Pad.from_pin(system.pin, c, system.disc.inner_radius, system.disc.outer_radius)
    area = AreaContact(
        c.normal_stiffness_per_length,
        c.tangential_stiffness_per_length,
        c.normal_damping_per_length,
        c.tangential_damping_per_length,
        0.0,
        c.friction,
        c.min_reference_speed,
        c.unilateral,
        c.damping_onset,
    )
    return DiscBrake(
        system.disc, [pad], area, system.static_load, system.drive, system.disc_tangential_coupling, static_friction
    )


@pytest.fixture(scope="module")
def generic():
    sc = load_disc_brake_scenario(GENERIC)
    return sc, sc.build()


# (a) reduction to the rig ----------------------------------------------------------------
@pytest.mark.validation
@pytest.mark.parametrize("coupling", [False, True])
def test_pin_as_pad_gives_pin_on_disc_eigenvalues(fig55_system, coupling):
    """A pad that is the pin (same modal data, one row of 13 nodes at theta = 0, outboard face) gives
    the PinOnDisc rows, nodal coefficients, load shape and eq. (4.18) eigenvalues (at rest and with
    the rotation terms) to round-off. Expected: PinOnDisc (the rig model, a second implementation)."""
    s = (
        fig55_system
        if not coupling
        else PinOnDisc(
            fig55_system.disc,
            fig55_system.pin,
            fig55_system.contact,
            fig55_system.static_load,
            fig55_system.drive,
            True,
        )
    )
    b = _pin_pad_brake(s)
    assert b.active.all()
    for name in ("Wn", "Vt", "kn", "cn", "kt", "ct", "radii", "phi_load"):
        np.testing.assert_allclose(getattr(b, name), getattr(s, name), rtol=1e-14, atol=0, err_msg=name)
    for mu, speed in ((0.0, 0.0), (0.3, 0.0), (0.6, 0.0), (0.3, s.drive.speed(0.0))):
        l1 = np.sort_complex(np.linalg.eigvals(first_order(*s.linear_matrices(mu, speed))))
        l2 = np.sort_complex(np.linalg.eigvals(first_order(*b.linear_matrices(mu, speed))))
        assert np.max(np.abs(l1 - l2)) <= 1e-12 * np.max(np.abs(l1))


@pytest.mark.validation
def test_pin_as_pad_static_state(fig55_system):
    """The clamp state without friction is PinOnDisc.static_equilibrium (K q0 = N phi_load, eq. 5.3 at
    rest); with friction mu(V = 1) at the drive speed it is the sliding equilibrium of
    PinOnDisc.sliding_initial_state, perturbation included; the centre node is the pin's middle
    node. Expected: PinOnDisc (second implementation)."""
    b = _pin_pad_brake(fig55_system, static_friction=False)
    q0 = fig55_system.static_equilibrium()
    np.testing.assert_allclose(b.q0, q0, rtol=1e-10, atol=1e-12 * np.abs(q0).max())
    assert b.centre == fig55_system.centre
    x0 = fig55_system.sliding_initial_state(1e-6)
    x = _pin_pad_brake(fig55_system).sliding_initial_state(1e-6)
    np.testing.assert_allclose(x, x0, rtol=1e-10, atol=1e-12 * np.abs(x0).max())


# (b) kinematics and statics --------------------------------------------------------------
@pytest.fixture(scope="module")
def coarse_pads():
    mesh = PadMesh(0.095, 0.135, 62.0, 0.011, 0.0055, 2, 4, 1, 1)
    sup_in = PadSupport(((0.115, 0.0, 0.027),), 2e8, 2e7, 2e7)
    sup_out = PadSupport(((0.115, -0.3, 0.012), (0.115, 0.3, 0.012)), 2e8, 2e7, 2e7)
    return (
        Pad.from_fe(mesh, FRICTION, STEEL, sup_out, 1, 20, 15000.0, 0.03, name="outboard"),
        Pad.from_fe(mesh, FRICTION, STEEL, sup_in, -1, 20, 15000.0, 0.03, name="inboard"),
        mesh,
    )


@pytest.mark.validation
def test_faces_normals_and_thickness_rotation(generic):
    """Opposite faces at the same (r, theta): the disc's normal rows are opposite (w_d compresses the
    outboard contact, relieves the inboard one) and so are its tangential rows (Kirchhoff thickness
    rotation u_theta = -z (1/r) dw/dtheta at z = +-h/2); the pad columns are -face u_z and -u_theta.
    Expected: the kinematics of the module docstring (eq. 4.10 on each face)."""
    _, b = generic
    out, inn = b.node_pad == 0, b.node_pad == 1
    assert np.allclose(b.radii[out], b.radii[inn]) and np.allclose(b.angles[out], b.angles[inn])
    nd = b.nd
    # the two pads' FE node positions agree to round-off (1e-16 m): the disc rows to ~1e-15
    np.testing.assert_allclose(b.Wn[out, :nd], -b.Wn[inn, :nd], rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(b.Vt[out, :nd], -b.Vt[inn, :nd], rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(b.Vt[out, :nd], b.disc.tangential_shapes(b.radii[out], b.angles[out]), rtol=1e-15)
    for k, p in enumerate(b.pads):
        sl = list(b.body_slices().values())[k + 1]
        rows = b.node_pad == k
        np.testing.assert_array_equal(b.Wn[rows][:, sl], -p.face * p.face_shapes[:, :, 2])
        np.testing.assert_array_equal(b.Vt[rows][:, sl], -p.face_shapes[:, :, 1])


@pytest.mark.validation
def test_area_shares_and_clamp_balance(coarse_pads):
    """Trapezoidal area shares of the face grid sum to the sector area 0.5 (ro^2 - ri^2) span
    (exact: the rule integrates r dr exactly); the contact forces on each pad balance the clamp force
    (sum P0 = F: the pad's free-free basis holds its rigid-body modes exactly, the normal support
    springs carry no static load) and vanish at nodes out of contact."""
    out, inn, mesh = coarse_pads
    for p in (out, inn):
        assert p.area == pytest.approx(mesh.face_area, rel=1e-14)
    b = DiscBrake(_generic_disc(), [out, inn], AreaContact(2e11, friction=ConstantFriction(0.4)), 2000.0)
    for k in range(2):
        assert b.normal_force0[b.node_pad == k].sum() == pytest.approx(2000.0, rel=1e-10)
    assert np.all(b.normal_force0[~b.active] == 0.0) and np.all(b.normal_force0[b.active] > 0.0)


def _generic_disc():
    return load_disc_brake_scenario(GENERIC).build_disc()


@pytest.mark.validation
def test_free_free_pad_has_six_rigid_body_modes():
    """A free body has six zero-frequency (rigid-body) modes; the first elastic mode of the pad is
    ~kHz. Expected: rigid-body kinematics (six degrees of freedom of a free solid)."""
    fe = pad_modes(
        PadMesh(radial_elements=2, angular_elements=4, friction_layers=1, backplate_layers=1),
        FRICTION,
        STEEL,
        PadSupport(),
        n_modes=10,
    )
    assert np.all(fe.frequencies_hz[:6] < 1e-3 * fe.frequencies_hz[6])
    assert fe.frequencies_hz[6] > 500.0
    np.testing.assert_array_equal(fe.support_stiffness, 0.0)


# (c) the generic brake -------------------------------------------------------------------
@pytest.mark.regression
def test_generic_brake_least_stable_mode(generic):
    """The generic brake's least stable mode (disc and both pads participating) at mu = 0.4, 1 MPa:
    regression values (tests/reference/regression.json, regenerate.py)."""
    _, b = generic
    r = brake_cea(b)
    top = r["unstable_modes"][0]
    assert top["frequency_hz"] == ref.approx("disc_brake_generic.cea.frequency_hz")
    assert top["real_part_per_s"] == ref.approx("disc_brake_generic.cea.growth_rate_per_s")
    assert min(top["participation"].values()) > 0.05


@pytest.mark.validation
def test_growth_map_without_friction_is_stable(generic):
    """At mu = 0 the coupled model is a damped conservative system plus the disc's gyroscopic and
    rotating-damping terms at low speed: no eigenvalue grows (all Re < 0) at any clamp force."""
    _, b = generic
    g = growth_map(b, [0.0], "clamp_force", [500.0, 4000.0])
    assert np.all(g["max_real_part_per_s"] < 0) and np.all(g["unstable_count"] == 0)


# (d) scenario and command line -----------------------------------------------------------
@pytest.mark.conformance
@pytest.mark.parametrize(
    "edit, key",
    [
        (lambda d: d.update(extra=1), "extra"),
        (lambda d: d["pad"].update(colour="red"), "pad.colour"),
        (lambda d: d["pad"].update(outer_radius=0.2), "pad.outer_radius"),
        (lambda d: d["load"].update(pressure=-1.0), "load.pressure"),
        (lambda d: d["pad"]["friction_material"].update(poisson_ratio=0.5), "pad.friction_material.poisson_ratio"),
        (lambda d: d["analysis"].update(mu_range=[0.5, 0.1, 3]), "analysis.mu_range"),
        (lambda d: d["contact"].update(normal_stiffness_per_area=-1.0), "contact.normal_stiffness_per_area"),
    ],
)
def test_scenario_refuses_bad_input(edit, key):
    """Unknown keys and out-of-range values are refused with the parameter's name."""
    d = read_toml(GENERIC)
    edit(d)
    with pytest.raises(ParameterError) as e:
        parse_disc_brake_scenario(d)
    assert key in str(e.value)


@pytest.mark.conformance
def test_disc_brake_command(tmp_path, capsys):
    """``brakesqueal disc-brake`` on a coarse copy of the generic file writes the summary, CSVs and
    PNGs; the summary's unstable modes are those of brake_cea."""
    text = GENERIC.read_text()
    for old, new in (
        ("radial_elements = 6", "radial_elements = 2"),
        ("angular_elements = 12", "angular_elements = 4"),
        ("mu_range = [0.0, 0.8, 41]", "mu_range = [0.2, 0.6, 3]"),
        ("pressure_range = [0.2e6, 4e6, 20]", "pressure_range = [0.5e6, 2e6, 2]"),
        ("stiffness_scales = [0.25, 4.0, 17]", "stiffness_scales = [0.5, 2.0, 2]"),
        ("plot_modes = 4", "plot_modes = 1"),
        ("pad_modulus_scales = [0.5, 2.0, 5]", "pad_modulus_scales = [0.5, 2.0, 2]"),
    ):
        assert old in text
        text = text.replace(old, new)
    f = tmp_path / "coarse.toml"
    f.write_text(text)
    assert main(["disc-brake", str(f), "--out", str(tmp_path / "out")]) == 0
    out = tmp_path / "out"
    for name in (
        "summary.json",
        "modes.csv",
        "map_pressure_mu.csv",
        "map_stiffness_mu.csv",
        "lock_in.csv",
        "pressure.png",
        "map_pressure_mu.png",
        "map_stiffness_mu.png",
        "map_pad_modulus_mu.png",
        "lock_in.png",
        "map_pad_modulus_mu.csv",
    ):
        assert (out / name).is_file(), name
    s = json.loads((out / "summary.json").read_text())
    b = load_disc_brake_scenario(f).build()
    r = brake_cea(b)
    assert s["cea"]["unstable_count"] == r["unstable_count"]
    assert "unstable mode" in capsys.readouterr().out


@pytest.mark.validation
def test_generic_static_state_is_the_kernel_equilibrium(generic):
    """The generic brake (pressure slope on): its nonlinear law, the tangent law about the static
    state P = max(0, k_n (delta - delta_off)), has q0 as the equilibrium of DiscBrake.rhs (round-off
    of K q0), its static nodal forces sum to the clamp on each pad, and the exponential kernel started at
    [q0, 0] without perturbation stays there (5 ms: forces constant to 1e-9 of the largest).
    Expected: eq. (5.3) at rest in the pads; the pads' force balance (the clamp goes through the
    contact)."""
    _, b = generic
    assert b.normal_offset is not None
    x0 = np.r_[b.q0, np.zeros(b.n)]
    M, _, K = b.structural_matrices(0.0)
    assert np.abs(b.rhs(0.0, x0)).max() <= 1e-12 * np.abs(np.linalg.solve(M, K @ b.q0)).max()
    zero = np.zeros(b.n_nodes)
    P = b.force_law.forces(b.drive.speed(0.0), b.Wn @ b.q0, zero, b.Vt @ b.q0, zero)[0]
    for k in range(len(b.pads)):
        assert P[b.node_pad == k].sum() == pytest.approx(b.static_load, rel=1e-12)
    st = PinOnDiscStepper(b)
    st.set_state(x0)
    P0 = st.contact_outputs().normal_force
    assert np.abs(P0 - P).max() <= 1e-12 * P.max()
    for _ in range(5):
        st.advance(1e-3)
        assert np.abs(st.contact_outputs().normal_force - P0).max() <= 1e-9 * P0.max()


@pytest.mark.validation
@pytest.mark.parametrize("ratio", [0.3, 1.0, 1.5])
def test_clamped_state_is_an_equilibrium_of_the_rhs(generic, ratio):
    """DiscBrake.clamped_state (the state the brake unit holds at rest) under a clamp other than the
    static one is an equilibrium of DiscBrake.rhs at that clamp (the tangent law's offsets make it
    affine, not a scaling of q0); q0 at the static clamp. Expected: eq. (5.3) at rest in the pads
    (round-off of K q)."""
    _, b = generic
    load = ratio * b.static_load
    q = b.clamped_state(load)
    if ratio == 1.0:
        np.testing.assert_array_equal(q, b.q0)
    M, _, K = b.structural_matrices(0.0)
    r = b.rhs(0.0, np.r_[q, np.zeros(b.n)], load=load)
    assert np.abs(r).max() <= 1e-12 * np.abs(np.linalg.solve(M, K @ q)).max()


@pytest.mark.conformance
def test_with_changes_resolves_the_static_state(generic):
    """A new clamp force gives a new static state; the coefficients follow the pressure law."""
    _, b = generic
    b2 = b.with_changes(static_load=2 * b.static_load)
    assert b2.normal_force0.sum() == pytest.approx(2 * b.normal_force0.sum(), rel=1e-9)
    c = replace(b.contact, normal_stiffness_pressure_slope=0.0)
    b3 = b.with_changes(contact=c)
    np.testing.assert_allclose(b3.kn, c.normal_stiffness_per_area * b.areas, rtol=1e-15)


@pytest.mark.validation
def test_supplier_uff_pad_gives_the_fe_pad(tmp_path):
    """The supplier path: the FE pad written as UFF 2411 + 55 (friction-face grid, actuation and
    abutment nodes, in place on each disc face) and read back with Pad.from_modal_data (the same
    springs given as stiffness totals) gives the FE pad's brake: the coupled eigenvalues agree to
    the file's precision (pyuff writes 6 significant digits: ~5e-6 relative per shape entry).
    Expected: Pad.from_fe on the same FE model (second path to the same modal body)."""
    pytest.importorskip("pyuff")
    from brakesqueal.fe.pad3d import pad_modal_data
    from brakesqueal.modal.uff import read_uff, write_uff

    mesh = PadMesh(0.095, 0.135, 62.0, 0.011, 0.0055, 2, 4, 1, 1)
    disc = _generic_disc()
    pads_fe, pads_uff = [], []
    for face, fp in ((1, ((0.115, -0.3, 0.012), (0.115, 0.3, 0.012))), (-1, ((0.115, 0.0, 0.027),))):
        sup = PadSupport(fp, 2e8, 2e7, 3e7)
        fe = pad_modes(mesh, FRICTION, STEEL, sup, 20, 15000.0)
        pads_fe.append(Pad.from_fe(mesh, FRICTION, STEEL, sup, face, 20, 15000.0, 0.03, name=f"pad{face}"))
        data, where = pad_modal_data(fe, face, 0.03, 0.5 * disc.thickness)
        path = tmp_path / f"pad{face}.uff"
        write_uff(path, data)
        pads_uff.append(
            Pad.from_modal_data(
                read_uff(path),
                face,
                where["face_points"],
                where["load_points"],
                where["load_weights"],
                support_stiffness=2e8,
                abutment_points=where["abutment_points"],
                abutment_stiffness=2e7,
                radial_stiffness=3e7,
                grid=where["grid"],
                name=f"pad{face}",
            )
        )
    contact = AreaContact(2e11, friction=ConstantFriction(0.4))
    l1, _ = DiscBrake(disc, pads_fe, contact, 2000.0).eigenvalues(0.4)
    l2, _ = DiscBrake(disc, pads_uff, contact, 2000.0).eigenvalues(0.4)
    l1, l2 = np.sort_complex(l1), np.sort_complex(l2)
    assert np.max(np.abs(l1 - l2)) <= 2e-5 * np.max(np.abs(l1))


@pytest.mark.validation
def test_polygon_outline_area_converges():
    """A polygon outline cuts the sector's grid (elements whose centre is inside are kept): the
    friction-face area of the kept elements (= the contact nodes' area shares) tends to the
    polygon's area (shoelace formula) as the grid is refined, the error falling with the element
    size; the pad is a modal body with its six rigid-body modes. Expected: the polygon's exact area."""
    ang = np.deg2rad(29.0)
    xy = [(0.104, -0.8 * ang), (0.134, -ang), (0.134, ang), (0.104, 0.8 * ang)]
    poly = np.array([(r * np.cos(t), r * np.sin(t)) for r, t in xy])
    exact = 0.5 * abs(np.dot(poly[:, 0], np.roll(poly[:, 1], -1)) - np.dot(poly[:, 1], np.roll(poly[:, 0], -1)))
    errs = []
    for nr, nt in ((8, 16), (16, 32), (32, 64)):
        m = PadMesh(0.095, 0.135, 62.0, 0.011, 0.0055, nr, nt, 1, 1, tuple(poly.ravel()))
        errs.append(abs(m.face_area - exact) / exact)
    assert errs[2] < errs[0] and errs[2] < 0.02
    m = PadMesh(0.095, 0.135, 62.0, 0.011, 0.0055, 4, 8, 1, 1, tuple(poly.ravel()))
    pad = Pad.from_fe(m, FRICTION, STEEL, PadSupport(((0.115, 0.0, 0.02),)), 1, 12, name="polygon")
    assert pad.area == pytest.approx(m.face_area, rel=1e-14) and pad.grid is None
    assert np.sum(pad.omega < 1e-3 * pad.omega.max()) == 6


@pytest.mark.conformance
def test_polygon_outline_refused_outside_the_sector():
    """An outline vertex outside the grid's sector is refused by name."""
    with pytest.raises(ParameterError, match="pad.outline"):
        PadMesh(outline=(0.09, 0.0, 0.13, 0.01, 0.13, -0.01))


@pytest.mark.validation
@pytest.mark.slow
def test_unstable_frequencies_converge_with_the_pad_mesh():
    """Mesh convergence (docs/disc_brake.md "Convergence"): the unstable modes of the file's 6 x 12
    pad mesh are found on the 12 x 24 mesh (650 contact nodes) within 0.5 % in frequency, the
    9.8 and 10.8 kHz families among them. Expected: a converging discretisation (the finer mesh as
    the reference)."""
    sc = load_disc_brake_scenario(GENERIC)
    coarse = brake_cea(sc.build())["unstable_modes"]
    fine = brake_cea(sc.build(pads=sc.build_pads(12, 24)))["unstable_modes"]
    f_fine = np.array([m["frequency_hz"] for m in fine])
    near = [np.min(np.abs(f_fine - m["frequency_hz"])) / m["frequency_hz"] for m in coarse]
    assert sorted(near)[:4] == pytest.approx([0.0] * 4, abs=5e-3)
    assert any(abs(f - 9820) < 50 for f in f_fine) and any(abs(f - 10790) < 50 for f in f_fine)


@pytest.mark.validation
def test_scenario_with_supplier_pad_files(tmp_path):
    """A scenario whose pads are a supplier's UFF files (here the file's own FE pads written in place,
    pad_modal_data): the points found from the geometry are the FE model's (friction-face grid,
    actuation nodes on the back face's grid, abutment nodes; same area shares), and the brake's
    eigenvalues agree with the FE-built brake to the files' precision (6 digits: 2e-5 of |lambda|).
    Expected: the FE route (second path to the same pads)."""
    pytest.importorskip("pyuff")
    from brakesqueal.components.pad import caliper_supports
    from brakesqueal.fe.pad3d import pad_modal_data
    from brakesqueal.modal.uff import write_uff

    text = GENERIC.read_text()
    for old, new in (("radial_elements = 6", "radial_elements = 2"), ("angular_elements = 12", "angular_elements = 4")):
        text = text.replace(old, new)
    (tmp_path / "fe.toml").write_text(text)
    sc = load_disc_brake_scenario(tmp_path / "fe.toml")
    p, h = sc.get("pad"), sc.get("disc").thickness
    mesh = PadMesh(
        **{
            k: getattr(p, k)
            for k in (
                "inner_radius",
                "outer_radius",
                "angle_span_deg",
                "friction_thickness",
                "backplate_thickness",
                "radial_elements",
                "angular_elements",
                "friction_layers",
                "backplate_layers",
            )
        }
    )
    inboard, outboard = caliper_supports(dict(vars(sc.get("support"))))
    for face, sup, name in ((1, outboard, "out"), (-1, inboard, "in")):
        fe = pad_modes(
            mesh, Material(**p.friction_material), Material(**p.backplate_material), sup, p.n_modes, p.max_frequency
        )
        data, where = pad_modal_data(fe, face, p.damping_ratio, 0.5 * h)
        write_uff(tmp_path / f"{name}.uff", data)
    (tmp_path / "uff.toml").write_text(
        text.replace("[pad]\n", '[pad]\nmodal_file_outboard = "out.uff"\nmodal_file_inboard = "in.uff"\n', 1)
    )
    b_fe = sc.build()
    b_uff = load_disc_brake_scenario(tmp_path / "uff.toml").build()
    assert b_uff.n_nodes == b_fe.n_nodes and b_uff.nd == b_fe.nd and b_uff.np_ == b_fe.np_
    np.testing.assert_allclose(b_uff.areas, b_fe.areas, rtol=1e-9)
    np.testing.assert_allclose(b_uff.radii, b_fe.radii, rtol=1e-9)
    np.testing.assert_array_equal(b_uff.active, b_fe.active)
    l1, l2 = (np.sort_complex(b.eigenvalues(0.4)[0]) for b in (b_fe, b_uff))
    assert np.max(np.abs(l1 - l2)) <= 2e-5 * np.max(np.abs(l1))
    u1, u2 = (brake_cea(b)["unstable_count"] for b in (b_fe, b_uff))
    assert u1 == u2 > 0


@pytest.mark.validation
def test_stiff_caliper_is_the_ground_and_a_floating_one_balances():
    """A caliper as a modal body (one rigid translation along the disc axis, 1 kg) linked to the
    pads' actuation points by the springs that otherwise hold them to ground: with guide springs
    1e6 times the links' the eigenvalues are those of the pads held to ground (undamped pads, whose
    modal damping would otherwise attach to different modes) within 1e-6 (the links' share); a
    floating caliper (no guide spring) still passes the whole clamp through the contact (sum P0 = F
    on each pad: the piston and finger reactions cancel on it). Expected: the grounded brake
    (analytic limit k_guide -> infinity) and the pads' equilibrium."""
    from brakesqueal.components.caliper import Caliper, CaliperLink

    mesh = PadMesh(0.095, 0.135, 62.0, 0.011, 0.0055, 2, 4, 1, 1)
    fo, fi = ((0.115, -0.3, 0.012), (0.115, 0.3, 0.012)), ((0.115, 0.0, 0.027),)
    k = 2e8

    def pads(ks):
        return [
            Pad.from_fe(mesh, FRICTION, STEEL, PadSupport(fo, ks, 2e7, 2e7), 1, 20, 15000.0, 0.0, name="out"),
            Pad.from_fe(mesh, FRICTION, STEEL, PadSupport(fi, ks, 2e7, 2e7), -1, 20, 15000.0, 0.0, name="in"),
        ]

    disc, contact = _generic_disc(), AreaContact(2e11, friction=ConstantFriction(0.4))
    l0 = np.sort_complex(DiscBrake(disc, pads(k), contact, 2000.0).eigenvalues(0.4)[0])
    free = pads(0.0)
    for k_guide in (1e6 * k, 0.0):
        links = [
            CaliperLink(0, np.full((free[0].link_weights.size, 1), -1.0), k),
            CaliperLink(1, np.full((free[1].link_weights.size, 1), 1.0), k),
        ]
        b = DiscBrake(disc, free, contact, 2000.0, caliper=Caliper([np.sqrt(k_guide)], [0.0]), links=links)
        for j in range(2):
            assert b.normal_force0[b.node_pad == j].sum() == pytest.approx(2000.0, rel=1e-10)
        if k_guide > 0:
            lam = b.eigenvalues(0.4)[0]
            lam = np.sort_complex(lam[np.abs(lam) < 0.1 * np.sqrt(k_guide)])
            assert lam.shape == l0.shape and np.max(np.abs(lam - l0)) <= 1e-6 * np.max(np.abs(l0))
