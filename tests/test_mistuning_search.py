"""Mistuning design search: the frozen-angle screen against independent
CEA paths, the thesis' Fig. 5.16 observation, the exhaustive search against brute force,
the refinement, the [mistuning_search] schema and the command end to end."""

import json
import math

import numpy as np
import pytest

from brakesqueal._linalg import first_order
from brakesqueal.analysis.cea import cea_report
from brakesqueal.assembly.pin_on_disc import PinOnDisc
from brakesqueal.cli import main
from brakesqueal.components.disc import MistuningMass
from brakesqueal.components.drive import ConstantSpeed
from brakesqueal.errors import ParameterError
from brakesqueal.scenario import Scenario
from brakesqueal.studies.mistuning.patterns import enumerate_patterns, exhaustive_search, refine_pattern
from brakesqueal.studies.mistuning.screen import FrozenAngleScreen, rpm_to_rad_per_s
from brakesqueal.studies.mistuning.search import THESIS_FIG5_16, parse_mistuning_search

RPM = 4.0
OMEGA = float(rpm_to_rad_per_s(RPM))


def _turned(system, positions, masses, angle, radius):
    mm = tuple(MistuningMass(m, radius, (p + angle) % (2 * np.pi)) for p, m in zip(positions, masses) if m > 0)
    return PinOnDisc(system.disc.with_masses(mm), system.pin, system.contact, system.static_load, ConstantSpeed(RPM))


@pytest.mark.validation
def test_screen_equals_the_cea_of_the_mistuned_linear_model(fig55_system):
    """Two independent paths to the frozen-angle eigenvalues: the screen adds unit-mass
    L, P, S (eqs. C.5-C.7, summed per mass) to the tuned model's second-order blocks; the
    project's CEA (`cea_report`, connected FMU-block graph of `linear_model`) builds the disc
    with both masses turned by the angle. The least stable Re(lambda) agrees to 1e-9 relative
    at every angle; with no mass the screen gives the tuned CEA growth rate at every angle, and
    that equals the CEA of the untouched default system with the friction slope (+71.43 1/s;
    a third path: no turned disc, no zero masses)."""
    pos = np.deg2rad([0.0, 75.0])
    masses = np.array([0.040, 0.015])
    screen = FrozenAngleScreen(fig55_system, pos, 0.15, [OMEGA])
    for ang in np.deg2rad([17.0, 160.0, 305.0]):
        ref = cea_report(_turned(fig55_system, pos, masses, ang, 0.15), with_friction_slope=True)["least_stable"]
        g, f = screen.least_stable(masses, ang)
        assert g == pytest.approx(ref["real_part_per_s"], rel=1e-9, abs=1e-9)
        assert f == pytest.approx(ref["frequency_hz"], rel=1e-9)
    tuned = cea_report(_turned(fig55_system, pos, [0, 0], 0.0, 0.15), with_friction_slope=True)["least_stable"]
    g0, _ = screen.curve(np.zeros(2), np.deg2rad(np.arange(0.0, 360.0, 45.0)))
    assert np.allclose(g0, tuned["real_part_per_s"], rtol=1e-9)
    plain = cea_report(fig55_system, with_friction_slope=True)["least_stable"]["real_part_per_s"]
    assert tuned["real_part_per_s"] == pytest.approx(plain, rel=1e-9)


@pytest.mark.validation
def test_floquet_exponent_of_the_tuned_disc_is_its_cea_growth_rate(fig55_system):
    """For a time-invariant system (no mass) the Floquet exponents are the eigenvalues' real
    parts: the monodromy expm(A T) of one revolution (6 frozen steps, 24 rev/min, second pass)
    gives the tuned CEA growth rate of the screen for the leading conjugate pair to 1e-6
    relative (the QR rates of a pair split its sum 2 Re(lambda) between the two columns)."""
    screen = FrozenAngleScreen(fig55_system, np.deg2rad([0.0]), 0.15, rpm_to_rad_per_s([24.0]))
    g, _ = screen.least_stable(np.zeros(1), 0.0)
    fl = screen.floquet_exponents(np.zeros(1), steps=6, periods=2, count=2)
    assert fl.sum() == pytest.approx(2 * g, rel=1e-6)


@pytest.mark.validation
def test_fig5_16_pattern_beats_one_40g_mass(fig55_system):
    """Thesis Sec. 5.4.2: one 40 g mass at the rim squeals at every angle (Fig. 5.10-5.11),
    twelve masses alternating 25 / 26 g suppress squeal (Fig. 5.16). The screen's worst case
    over the revolution (15 deg grid, 4 rev/min): one 40 g mass above the tuned disc's growth
    rate (CEA with the friction slope, +71.43 1/s; the mass pulls the 3ND cosine mode towards
    the pin's mode), the
    Fig. 5.16 pattern no unstable mode (max Re(lambda) <= 1e-3 1/s: the undamped disc modes'
    round-off and rotation terms)."""
    pos = np.deg2rad(THESIS_FIG5_16[0])
    screen = FrozenAngleScreen(fig55_system, pos, 0.15, [OMEGA])
    grid = np.deg2rad(np.arange(0.0, 360.0, 15.0))
    one = screen.worst_case(np.r_[0.040, np.zeros(11)], grid).growth_rate_per_s
    twelve = screen.worst_case(np.asarray(THESIS_FIG5_16[1]), grid).growth_rate_per_s
    assert one > cea_report(fig55_system, with_friction_slope=True)["least_stable"]["real_part_per_s"]
    assert twelve <= 1e-3
    assert twelve < one


@pytest.mark.validation
def test_exhaustive_search_recovers_the_brute_force_optimum(fig55_system):
    """A small problem solved twice: 3 positions (0, 40, 100 deg at r = 0.15 m), masses
    {0, 30, 60} g, total <= 90 g, 4 angles, 4 rev/min, no friction slope. Brute force: every
    pattern through PinOnDisc.linear_matrices (the disc built with the masses turned, eq. 4.18
    plus rotation terms) and a plain eigenvalue solve, the minimum of (worst growth, mass).
    The pruned search (keep = 1) must return that pattern and its worst case to 1e-9."""
    pos = np.deg2rad([0.0, 40.0, 100.0])
    grid = np.deg2rad(np.arange(0.0, 360.0, 90.0))
    patterns = enumerate_patterns([0.0, 0.03, 0.06], 3, 0.09, equally_spaced=False)
    mu = float(fig55_system.contact.friction.mu(np.array(1.0)))
    brute = {}
    for p in patterns:
        worst = max(
            np.linalg.eigvals(
                first_order(*_turned(fig55_system, pos, p, a, 0.15).linear_matrices(mu, OMEGA))
            ).real.max()
            for a in grid
        )
        brute[p] = worst
    best = min(brute, key=lambda p: (max(brute[p], 0.1), sum(p), brute[p]))
    screen = FrozenAngleScreen(fig55_system, pos, 0.15, [OMEGA], with_friction_slope=False)
    ranked = exhaustive_search(screen, patterns, grid, 0.1, keep=1)
    assert len(patterns) == 16  # 3^3 - 1 (all empty) - 10 above 90 g
    assert ranked[0].masses == best and ranked[0].complete
    assert ranked[0].worst.growth_rate_per_s == pytest.approx(brute[best], rel=1e-9)
    assert screen.evaluations < len(patterns) * grid.size  # the early stop saved work


@pytest.mark.validation
def test_rotation_classes_are_the_binary_necklaces():
    """Twelve equally spaced positions, each empty or 25 g, no bound: one pattern per rotation
    class, i.e. the binary necklaces of length 12, 352 (OEIS A000031) less the empty one."""
    assert len(enumerate_patterns([0.0, 0.025], 12, 1.0, equally_spaced=True)) == 351
    assert len(enumerate_patterns([0.0, 0.025], 12, 0.05, equally_spaced=True)) == 1 + 6  # one mass; two: 6 gaps


@pytest.mark.validation
def test_refinement_never_worsens_the_seed(fig55_system):
    """COBYLA refinement (continuous masses in [0, 40] g, total <= 60 g) of an unstable seed
    minimises the worst growth rate: the result is no worse than the seed on the same grid
    and respects the bounds (the documented contract of refine_pattern)."""
    pos = np.deg2rad([0.0, 30.0])
    grid = np.deg2rad(np.arange(0.0, 360.0, 90.0))
    screen = FrozenAngleScreen(fig55_system, pos, 0.15, [OMEGA])
    seed = exhaustive_search(screen, enumerate_patterns([0.0, 0.02], 2, 0.06, False), grid, 0.1, keep=3)[0]
    out = refine_pattern(screen, seed, grid, 0.1, 0.04, 0.06, iterations=8)
    assert out.worst.growth_rate_per_s <= seed.worst.growth_rate_per_s + 1e-9
    assert all(0.0 <= m <= 0.04 for m in out.masses) and out.total_mass <= 0.06 + 1e-12


@pytest.mark.validation
@pytest.mark.parametrize(
    "table, key",
    [
        ({"massess": [0.0]}, "mistuning_search.massess"),
        ({"masses": [0.0]}, "mistuning_search.masses"),
        ({"positions_deg": [0.0, 400.0]}, "mistuning_search.positions_deg"),
        ({"speed_range_rpm": [5.0, 1.0]}, "mistuning_search.speed_range_rpm"),
        ({"mass_bound": -1.0}, "mistuning_search.mass_bound"),
        ({"keep": math.nan}, "mistuning_search.keep"),
    ],
)
def test_bad_search_keys_are_refused_by_name(table, key):
    """Documented interface (scenarios/README.md): unknown keys and bad values are refused
    with a ParameterError naming mistuning_search.<key>."""
    with pytest.raises(ParameterError) as exc:
        parse_mistuning_search(table)
    assert exc.value.name == key


@pytest.mark.validation
def test_command_writes_ranked_patterns_plot_and_confirm_run(tmp_path, monkeypatch, fig55_system):
    """`brakesqueal mistuning-search FILE --out DIR` end to end on a tiny search (two
    positions, 20 g masses, 90 deg grid, one speed, a 5 ms confirming run): the CSV ranks the
    3 rotation-free patterns, the JSON carries the parameters, the references (tuned disc:
    the CEA growth rate with the friction slope) and the confirming run, the PNGs exist. The file is the Fig. 5.5
    scenario, so its system is the session's (built once: the pin clamp calibration costs seconds)."""
    monkeypatch.setattr(Scenario, "build_system", lambda self: fig55_system)
    toml = tmp_path / "s.toml"
    toml.write_text(
        (__import__("pathlib").Path(__file__).resolve().parents[1] / "scenarios" / "fig5_5_tuned.toml").read_text()
        + """
[mistuning_search]
positions_deg = [0.0, 45.0]
masses = [0.0, 0.02]
mass_bound = 0.04
speed_range_rpm = [4.0, 4.0]
speed_points = 1
angle_step_deg = 90.0
refine = 0
plot_patterns = 2
plot_step_deg = 45.0
confirm = 1
confirm_time = 0.005
"""
    )
    assert main(["mistuning-search", str(toml), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    out = tmp_path / "out"
    rows = (out / "patterns.csv").read_text().splitlines()
    assert len(rows) == 4 and rows[0].startswith("rank,mass_at_0deg [kg],mass_at_45deg [kg]")
    s = json.loads((out / "mistuning_search.json").read_text())
    assert s["mistuning_search"]["positions_deg"] == [0.0, 45.0]
    tuned = cea_report(fig55_system, with_friction_slope=True)["least_stable"]["real_part_per_s"]
    assert s["references"]["tuned disc"]["worst_growth_rate_per_s"] == pytest.approx(tuned, rel=1e-9)
    assert [c["pattern"] for c in s["confirm_runs"]] == ["search", "tuned disc"]
    assert s["confirm_runs"][0]["stop_time_s"] == 0.005
    assert (out / "growth_vs_angle.png").stat().st_size > 0 and (out / "confirm_runs.png").stat().st_size > 0
