"""The Modelica library (modelica/BrakeSqueal) under rumoca against the Python components on the
same data: free modal frequencies, the linear model's impulse response, the nonlinear build-up,
and the library's own parameter asserts. Expected numbers come from the Python implementation
(a second implementation of eqs. 2.5-2.8, 4.7-4.18, 5.3-5.5) and from the analytic splitting
omega +- n Omega of a rotating disc (eqs. 2.5-2.8)."""

from pathlib import Path

import numpy as np
import pytest

from brakesqueal.cli import main
from brakesqueal.components.contact import ContactLine
from brakesqueal.components.ldv import CIRCULAR_SCAN_HZ, rig_scan_radii
from brakesqueal.errors import ParameterError
from brakesqueal.scenario import load_scenario
from brakesqueal.studies.model.modelica_export import IMPULSE

import _modelica as mo

rumoca = pytest.importorskip("rumoca")
pytestmark = pytest.mark.validation
ROOT = Path(__file__).resolve().parents[1]
CHANNELS = (
    "disc_normal_displacement",
    "disc_normal_velocity",
    "pin_tangential_displacement",
    "pin_tangential_velocity",
    "relative_velocity",
    "friction_coefficient",
    "normal_force",
    "friction_force",
)


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """The small scenario exported through the CLI: (scenario, system, package directory)."""
    d = tmp_path_factory.mktemp("modelica")
    f = d / "small_tuned.toml"
    f.write_text(mo.SMALL_SCENARIO.format(disc_extra=""))
    assert main(["export-modelica", str(f), "--out", str(d / "out")]) == 0
    sc = load_scenario(f)
    return sc, sc.build_system(), d / "out"


def _compare(r, ref, t_index, rel_tol):
    """Max deviation / peak of each channel joined by name (a missing or renamed column fails)."""
    errs = {}
    for name in CHANNELS:
        mod = np.asarray(r[name])[t_index]
        py = ref[name]
        errs[name] = float(np.max(np.abs(mod - py)) / max(np.max(np.abs(py)), 1e-300))
    print("max |Modelica - Python| / peak:", {k: f"{v:.2e}" for k, v in errs.items()})
    bad = {k: v for k, v in errs.items() if v > rel_tol}
    assert not bad, bad
    return errs


def test_nonlinear_build_up_matches_python(small):
    """First 1 ms of eq. (5.3) from the static equilibrium (friction switched on at t = 0, the
    pin tip whipped past the disc at ~0.4 ms), thesis friction law, unilateral contact:
    Modelica (rumoca, rtol 1e-11) against PinOnDisc.rhs (Radau, rtol 1e-10). Tolerance 1e-5
    of each channel's peak: both integrate the same ODE at rtol <= 1e-10; the friction
    reversal near 0.4 ms (a damper of ~1e6 N s/m) is where they part most."""
    sc, s, out = small
    r, cpu = mo.simulate(out / "SmallTuned" / "Nonlinear.mo", "SmallTuned.Nonlinear", 1e-3, 1e-5, roots=[out])
    t = np.asarray(r.time)
    x0 = np.concatenate([s.static_equilibrium(), np.zeros(s.n)])
    ref = mo.python_nonlinear(s, x0, t)
    print(f"rumoca: {cpu:.1f} s CPU for 1 ms ({s.nd} disc + {s.np_} pin modes, {s.contact.nodes} nodes)")
    _compare(r, ref, slice(None), 1e-5)
    # circular-scanning vibrometer (0.9 a, 10 Hz, Sec. 5.4.1) against Disc.normal_shapes . q'
    r_b = rig_scan_radii(s.disc.inner_radius, s.disc.outer_radius)[0]
    theta = 2 * np.pi * CIRCULAR_SCAN_HZ * t
    ldv = np.sum(s.disc.normal_shapes(np.full(t.size, r_b), theta) * ref["disc_modal_velocity"], axis=1)
    err = np.max(np.abs(np.asarray(r["ldv_velocity"]) - ldv)) / np.max(np.abs(ldv))
    print(f"ldv_velocity: max deviation / peak {err:.2e}")
    assert err < 1e-5


def test_speed_profile_matches_python(tmp_path):
    """Sources.SpeedProfile (a ramp down and a reversal) against drive.SpeedProfile: speed,
    acceleration and the exact angle, to 1e-9 (the same closed forms)."""
    from brakesqueal.components.drive import SpeedProfile

    times, rpm = (0.0, 0.01, 0.02, 0.03), (60.0, 30.0, -30.0, -30.0)
    p = tmp_path / "Profile.mo"
    p.write_text(
        "model Profile\n  BrakeSqueal.Sources.SpeedProfile drive(times = {0.0, 0.01, 0.02, 0.03}, "
        "speeds_rpm = {60.0, 30.0, -30.0, -30.0});\nend Profile;\n"
    )
    r, _ = mo.simulate(p, "Profile", 0.04, 1e-4, roots=[tmp_path])
    py = SpeedProfile(times, rpm)
    t = np.asarray(r.time)
    inner = (np.abs(t[:, None] - np.array(times)[None, :]) > 1e-9).all(axis=1)  # off the break points
    for name, f in (("drive.speed", py.speed), ("drive.acceleration", py.acceleration), ("drive.angle", py.angle)):
        expect = np.array([f(tt) for tt in t])
        err = np.max(np.abs(np.asarray(r[name]) - expect)[inner])
        print(f"{name}: max deviation {err:.2e}")
        assert err < 1e-9 * max(1.0, np.max(np.abs(expect)))


def test_linear_impulse_response_matches_python(small):
    """First 10 ms of the linear model (eq. 4.18 + the disc's rotation terms at 4 rev/min,
    mu = mu(V = 1), bilateral springs) after a 1e-3 N s impulse on the pin tip: Modelica
    against the exact modal response of PinOnDisc.linear_matrices. Tolerance 1e-5 of the
    peak (measured ~5e-7: rumoca at rtol 1e-11 against an exact solution, 10 ms = 26 periods
    of the 2.6 kHz modes). It also checks that the example's constant friction law replaced
    the default (a dropped redeclaration gave 8.7e-5 here)."""
    sc, s, out = small
    r, cpu = mo.simulate(out / "SmallTuned" / "Linear.mo", "SmallTuned.Linear", 1e-2, 1e-5, roots=[out])
    t = np.asarray(r.time)
    mu = float(s.contact.friction.mu(np.array(1.0)))
    c = s.centre
    row = s.phi_px[c] * np.sin(s.contact.alpha) + s.phi_py[c] * np.cos(s.contact.alpha)
    dq0 = np.concatenate([np.zeros(s.nd), IMPULSE * row])
    q, qd = mo.python_linear_impulse(s, mu, dq0, t)
    print(f"rumoca: {cpu:.1f} s CPU for 10 ms")
    for name, py in (
        ("disc_normal_velocity", qd[:, : s.nd] @ s.phi_dn[c]),
        ("pin_tangential_velocity", qd[:, s.nd :] @ row),
        ("pin_tangential_displacement", q[:, s.nd :] @ row),
    ):
        err = np.max(np.abs(np.asarray(r[name]) - py)) / np.max(np.abs(py))
        print(f"{name}: max deviation / peak {err:.2e}")
        assert err < 1e-5, name
    assert np.ptp(np.asarray(r["friction_coefficient"])) == 0.0


def _free_model(out, nodes):
    """Wrappers of Examples.FreeDisc / FreePin on the exported data (array sizes as numbers)."""
    (out.parent / "wrappers").mkdir(exist_ok=True)
    p = out.parent / "wrappers" / "FreeSmall.mo"
    p.write_text(
        "package FreeSmall\n"
        f"  model Disc extends BrakeSqueal.Examples.FreeDisc(data = SmallTuned.Data(), nodes = {nodes});"
        " end Disc;\n"
        f"  model Pin extends BrakeSqueal.Examples.FreePin(data = SmallTuned.Data(), nodes = {nodes});"
        " end Pin;\nend FreeSmall;\n"
    )
    return p


def test_free_modal_frequencies(small):
    """Free disc at 600 rev/min and free pin: frequencies from the rumoca response (matrix
    pencil) against the Python eigenvalues of Disc.structural_matrices (analytically
    omega +- n Omega for each (n, m) pair, eqs. 2.5-2.8) and of the pin's (omega, zeta).
    Tolerance 1e-6 relative: the pencil on 2 ms sampled at 10 us of a solution at rtol 1e-11.
    Rigid-body pin modes (omega = 0) are left out."""
    sc, s, out = small
    p = _free_model(out, sc.contact.nodes)
    dt = 1e-5
    rd, _ = mo.simulate(p, "FreeSmall.Disc", 2e-3, dt, roots=[out])
    rp, _ = mo.simulate(p, "FreeSmall.Pin", 2e-3, dt, roots=[out])
    speed = 600 * 2 * np.pi / 60
    disc = s.disc
    for j in np.flatnonzero(disc.kind >= 0):
        pair = (disc.n == disc.n[j]) & (disc.m == disc.m[j])
        M, C, K = disc.with_masses(()).structural_matrices(speed)
        idx = np.flatnonzero(pair)
        from brakesqueal._linalg import first_order

        lam = np.linalg.eigvals(first_order(M[np.ix_(idx, idx)], C[np.ix_(idx, idx)], K[np.ix_(idx, idx)]))
        expect = np.sort(np.abs(lam.imag))[::2] if idx.size == 2 else np.abs(lam.imag[:1])
        analytic = (
            np.sort(disc.omega[j] + np.array([-1, 1]) * disc.n[j] * speed) if idx.size == 2 else disc.omega[j : j + 1]
        )
        got = mo.matrix_pencil(np.asarray(rd[f"disc.q[{j + 1}]"]), dt, 2 * idx.size)
        got = np.unique(np.round(np.sort(np.abs(got.imag)), 3))
        print(f"disc {disc.labels[j]}: Modelica {got} rad/s, Python {expect}, omega +- n Omega {analytic}")
        assert np.allclose(got, expect, rtol=1e-6) and np.allclose(expect, analytic, rtol=1e-9)
    for j in np.flatnonzero(s.pin.omega > 1.0):
        lam = mo.matrix_pencil(np.asarray(rp[f"pin.q[{j + 1}]"]), dt, 2)
        w, z = s.pin.omega[j], s.pin.zeta[j]
        print(f"pin {s.pin.labels[j]}: Modelica {abs(lam[0].imag):.4f} rad/s, Python {w * np.sqrt(1 - z * z):.4f}")
        assert abs(abs(lam[0].imag) - w * np.sqrt(1 - z * z)) < 1e-6 * w
        assert abs(-lam[0].real - z * w) < 1e-6 * w


def _bad_example(out, name, old, new):
    """A copy of the exported Nonlinear example with ``old`` replaced by ``new`` in its
    modifiers (an extends of it does not resolve under rumoca 0.10.2); the error message."""
    text = (out / "SmallTuned" / "Nonlinear.mo").read_text().replace("model Nonlinear", f"model {name}")
    assert old in text
    p = out / "SmallTuned" / f"{name}.mo"
    p.write_text(text.replace(old, new).replace("end Nonlinear;", f"end {name};"))
    order = out / "SmallTuned" / "package.order"
    order.write_text(order.read_text() + name + "\n")
    with pytest.raises(rumoca.RumocaError) as info:
        mo.simulate(p, f"SmallTuned.{name}", 1e-5, 1e-6, roots=[out])
    return str(info.value)


def test_negative_stiffness_fails_with_the_python_message(small):
    """A negative contact stiffness stops the run at t = 0 with the library's assert, whose
    text is the Python ParameterError's (the value as Modelica's String() prints it)."""
    _, _, out = small
    with pytest.raises(ParameterError) as py:
        ContactLine(normal_stiffness_per_length=-1.5)
    msg = _bad_example(out, "BadStiffness", "nodes = 3,", "nodes = 3, contact(normal_stiffness_per_length = -1.5),")
    print(msg)
    assert str(py.value) in msg


def test_inconsistent_array_size_fails_with_the_library_assert(small):
    """Damping ratios of the wrong size: the library's own assert (not a solver crash) names
    the parameter, the value (its size) and the rule."""
    _, s, out = small
    msg = _bad_example(out, "BadZeta", "nodes = 3,", "nodes = 3, pin(zeta = {0.01, 0.02}),")
    print(msg)
    assert f"modal_data.damping_ratios = 2 is invalid: must be {s.np_} values in [0, 1)" in msg


@pytest.mark.slow
def test_node_count_not_matching_the_data_fails_with_the_library_assert(small):
    """A node count that does not match the data: the disc's own assert names its shapes."""
    _, s, out = small
    msg = _bad_example(out, "BadNodes", "nodes = 3,", "nodes = 2,")
    print(msg)
    assert f"disc.point_shapes = (3, {s.nd}) is invalid: must have shape (2, {s.nd})" in msg


EXAMPLES = sorted(
    str(p.relative_to(mo.LIBRARY / "BrakeSqueal" / "Examples").with_suffix("")).replace("/", ".")
    for p in (mo.LIBRARY / "BrakeSqueal" / "Examples").rglob("*.mo")
    if p.stem in ("Linear", "Nonlinear") or p.parent.name == "Examples" and p.stem != "package"
)


@pytest.mark.slow
@pytest.mark.parametrize("model", EXAMPLES)
def test_every_example_compiles(model):
    """Every example of the library compiles (balanced) under rumoca (4-5 s each at full size:
    slow tier; the default run compiles and simulates the small exported examples)."""
    path = mo.LIBRARY / "BrakeSqueal" / "Examples" / (model.replace(".", "/") + ".mo")
    m = mo.compile_model(path, f"BrakeSqueal.Examples.{model}")
    assert m.structure().is_balanced


@pytest.mark.slow
@pytest.mark.parametrize("model,stop", [("Fig5_5Tuned.Nonlinear", 2e-3), ("Fig5_10Mistuned40g.Nonlinear", 2e-3)])
def test_shipped_nonlinear_examples_match_python(model, stop, fig55_scenario):
    """The shipped default-scenario examples (all modes below 20 kHz, 13 nodes), tuned and
    with the 40 g mass: first 2 ms against PinOnDisc.rhs (Radau rtol 1e-10), 1e-5 of the
    peaks as in the small case."""
    name = {"Fig5_5Tuned": "fig5_5_tuned", "Fig5_10Mistuned40g": "fig5_10_mistuned_40g"}[model.split(".")[0]]
    sc = load_scenario(ROOT / "scenarios" / f"{name}.toml")
    s = sc.build_system()
    path = mo.LIBRARY / "BrakeSqueal" / "Examples" / (model.replace(".", "/") + ".mo")
    r, cpu = mo.simulate(path, f"BrakeSqueal.Examples.{model}", stop, 1e-5)
    print(f"{model}: rumoca {cpu:.1f} s CPU for {stop * 1e3:g} ms")
    x0 = np.concatenate([s.static_equilibrium(), np.zeros(s.n)])
    errs = _compare(r, mo.python_nonlinear(s, x0, np.asarray(r.time)), slice(None), 1e-5)
    assert len(errs) == len(CHANNELS) and max(errs.values()) <= 1e-5


@pytest.mark.slow
def test_shipped_linear_example_matches_python(fig55_system):
    """The shipped linear default-scenario example: 10 ms impulse response against the exact
    one of the Python linear model (tolerance as in the small case)."""
    s = fig55_system
    path = mo.LIBRARY / "BrakeSqueal" / "Examples" / "Fig5_5Tuned" / "Linear.mo"
    r, cpu = mo.simulate(path, "BrakeSqueal.Examples.Fig5_5Tuned.Linear", 1e-2, 1e-5)
    c = s.centre
    row = s.phi_px[c] * np.sin(s.contact.alpha) + s.phi_py[c] * np.cos(s.contact.alpha)
    q, qd = mo.python_linear_impulse(
        s,
        float(s.contact.friction.mu(np.array(1.0))),
        np.concatenate([np.zeros(s.nd), IMPULSE * row]),
        np.asarray(r.time),
    )
    err = np.max(np.abs(np.asarray(r["disc_normal_velocity"]) - qd[:, : s.nd] @ s.phi_dn[c])) / np.max(
        np.abs(qd[:, : s.nd] @ s.phi_dn[c])
    )
    print(f"rumoca {cpu:.1f} s CPU; disc_normal_velocity max deviation / peak {err:.2e}")
    assert err < 1e-5


@pytest.mark.slow
def test_export_from_uff_modal_data(tmp_path):
    """A scenario with UFF modal files for disc and pin (written from the small Kirchhoff /
    beam models) exports and simulates like the Kirchhoff one: 1 ms of the build-up against
    the Python model built from the same files (1e-5 of the peaks)."""
    from brakesqueal.modal.uff import write_uff

    f0 = tmp_path / "k.toml"
    f0.write_text(mo.SMALL_SCENARIO.format(disc_extra=""))
    s0 = load_scenario(f0).build_system()
    write_uff(tmp_path / "disc.uff", s0.disc.to_modal_data())
    pts = s0.pin.contact_points(s0.zeta, s0.contact.location, s0.contact.inclination_deg)
    write_uff(tmp_path / "pin.uff", s0.pin.to_modal_data(np.vstack([pts, s0.pin.load_point])))
    text = (
        mo.SMALL_SCENARIO.format(disc_extra='modal_file = "disc.uff"')
        .replace("[pin]\n", '[pin]\nmodal_file = "pin.uff"\n')
        .replace('name = "small_tuned"', 'name = "small_uff"')
    )
    f = tmp_path / "u.toml"
    f.write_text(text)
    assert main(["export-modelica", str(f), "--out", str(tmp_path / "out")]) == 0
    s = load_scenario(f).build_system()
    out = tmp_path / "out"
    r, _ = mo.simulate(out / "SmallUff" / "Nonlinear.mo", "SmallUff.Nonlinear", 1e-3, 1e-5, roots=[out])
    x0 = np.concatenate([s.static_equilibrium(), np.zeros(s.n)])
    _compare(r, mo.python_nonlinear(s, x0, np.asarray(r.time)), slice(None), 1e-5)


def test_mistuned_build_up_matches_python(tmp_path):
    """The small scenario with one 40 g mass at the rim opposite the pin (Sec. 5.4.2) at
    60 rev/min: the inertia forces of the moving mass (L, P, S of eqs. C.5-C.7) against
    PinOnDisc.rhs with the mass matrix M(t); first 0.5 ms, 1e-5 of the peaks. The speed differs
    from the drive's default, so a drive the example failed to pass on shows (it did: a class
    named like the rig's replaceable Drive was not taken)."""
    text = mo.SMALL_SCENARIO.format(disc_extra="[[disc.mistuning]]\nmass = 0.04\nradius = 0.15\nangle_deg = 180.0\n")
    text = text.replace('name = "small_tuned"', 'name = "small_mistuned"') + "[drive]\nspeed_rpm = 60.0\n"
    f = tmp_path / "m.toml"
    f.write_text(text)
    assert main(["export-modelica", str(f), "--out", str(tmp_path / "out")]) == 0
    s = load_scenario(f).build_system()
    out = tmp_path / "out"
    r, cpu = mo.simulate(out / "SmallMistuned" / "Nonlinear.mo", "SmallMistuned.Nonlinear", 5e-4, 1e-5, roots=[out])
    print(f"rumoca {cpu:.1f} s CPU")
    assert np.allclose(np.asarray(r["drive.speed"]), s.drive.speed(0.0), rtol=1e-15)
    x0 = np.concatenate([s.static_equilibrium(), np.zeros(s.n)])
    _compare(r, mo.python_nonlinear(s, x0, np.asarray(r.time)), slice(None), 1e-5)
