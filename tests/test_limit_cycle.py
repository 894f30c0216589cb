"""The pin-on-disc limit cycle by harmonic balance: its linearisation against the CEA, the Hopf
point in mu_d against the CEA's stability boundary, and the limit cycle against the exponential solver."""
import numpy as np
import pytest
from scipy import optimize

from brakesqueal.analysis.cea import cea
from brakesqueal.analysis.hb_contact import CondensedContact
from brakesqueal.analysis.limit_cycle import find_hopf, least_stable_mode, limit_cycle, static_state
from brakesqueal.analysis.limit_cycle_branch import _builder, continue_limit_cycle, with_parameter
from brakesqueal.errors import ParameterError


def _cea_mode(system, mu=None, **kw):
    ref = max(cea(system), key=lambda m: m.real_part_per_s)
    return min(cea(system, mu, **kw), key=lambda m: abs(m.frequency_hz - ref.frequency_hz)), ref


@pytest.mark.validation
def test_condensed_linearisation_is_the_cea_with_friction_slope(fig55_system):
    """The linearisation of the condensed model at its static sliding state (contact coordinates,
    nonlinear force tangents) reproduces the CEA of the assembled linear model with the friction
    slope (second implementation: analysis.cea on linear_model): same least stable eigenvalue."""
    cc = CondensedContact(fig55_system)
    lam, _, unstable = least_stable_mode(cc, static_state(cc))
    mode, _ = _cea_mode(fig55_system, with_friction_slope=True)
    assert lam.real == pytest.approx(mode.real_part_per_s, rel=1e-8)
    assert lam.imag / 2 / np.pi == pytest.approx(mode.frequency_hz, rel=1e-10)
    assert unstable >= 1


@pytest.mark.validation
def test_hopf_in_mu_d_is_the_cea_stability_boundary(fig55_system):
    """The Hopf point of the mu_d family (where the static sliding state of eq. 5.3 loses
    stability) against the CEA's stability boundary in mu (analysis.cea, brentq on the mode's
    real part): mu(V = 1) at the Hopf point within 0.5 % of the boundary with the friction slope
    (the same linearisation), and within 1 % of the boundary without it (eq. 4.18: the thesis
    law's slope dmu/dV(1) = -1.4e-4 lowers it by 0.6 %)."""
    s = fig55_system
    _, ref = _cea_mode(s)

    def boundary(**kw):
        return optimize.brentq(lambda mu: _cea_mode(s, mu, **kw)[0].real_part_per_s, 0.01, 0.15, xtol=1e-12)

    hopf = find_hopf(_builder(s, "mu_d"), 0.01, 0.15, 2 * np.pi * ref.frequency_hz)
    mu_h = float(with_parameter(s, "mu_d", hopf.parameter).contact.friction.mu(np.array(1.0)))
    assert mu_h == pytest.approx(boundary(with_friction_slope=True), rel=5e-3)
    assert mu_h == pytest.approx(boundary(), rel=1e-2)


@pytest.mark.validation
def test_mistuned_disc_refused():
    """A disc with mistuning masses has time-periodic coefficients: refused naming the parameter
    (the documented interface)."""
    from pathlib import Path

    from brakesqueal.scenario import load_scenario
    sc = load_scenario(Path(__file__).resolve().parents[1] / "scenarios" / "fig5_10_mistuned_40g.toml")
    with pytest.raises(ParameterError, match="disc.masses"):
        CondensedContact(sc.build_system())


@pytest.mark.validation
@pytest.mark.slow
def test_default_limit_cycle_against_exponential_solver(fig55_scenario, fig55_system):
    """The default scenario's limit cycle by HB (started from the CEA's unstable mode, harmonics
    by the convergence check) against the exponential solver run 0.5 s (second implementation: the
    compiled time integration; its last 0.1 s fitted by a Fourier series): frequency within
    0.05 %, fundamental amplitude of the disc's out-of-plane velocity within 1 %, stable."""
    from brakesqueal.studies.run.limit_cycle_study import time_integration_cycle
    lc = limit_cycle(fig55_system)
    ti = time_integration_cycle(fig55_system, fig55_scenario)
    assert lc.frequency_hz == pytest.approx(ti["frequency_hz"], rel=5e-4)
    assert lc.amplitude == pytest.approx(ti["fundamental_amplitude"], rel=1e-2)
    assert lc.stable


@pytest.mark.validation
@pytest.mark.slow
def test_mu_d_branch_ends_at_the_hopf_point(fig55_system):
    """Continued down in mu_d from the default limit cycle (H = 8) the branch shrinks onto the
    static state (it stops below 5 % of the start's amplitude). Near a Hopf point the amplitude
    squared is linear in the parameter and vanishes at the Hopf point (normal form, analytic): the
    line through the branch's small-amplitude points meets zero where mu(V = 1) is the CEA's
    stability boundary in mu with the friction slope within 0.5 % (second implementation:
    analysis.cea, brentq on the mode's real part), and so does the Hopf point located on the
    linearisation at the branch's end."""
    from brakesqueal.analysis.limit_cycle import LimitCycleOptions
    opts = LimitCycleOptions(max_harmonics=8)
    lc = limit_cycle(fig55_system, opts)
    br = continue_limit_cycle(fig55_system, lc.solution, "mu_d", (0.03, 0.16), opts, floquet_samples=64)
    assert br.hopf is not None
    p = np.array([q.parameter for q in br.points])
    a = np.array([q.amplitude for q in br.points])
    small = a < 0.3 * lc.amplitude
    assert a.min() < 0.1 * lc.amplitude and small.sum() >= 3
    _, mu_d_zero = np.polyfit(a[small] ** 2, p[small], 1)
    boundary = optimize.brentq(lambda mu: _cea_mode(fig55_system, mu, with_friction_slope=True)[0].real_part_per_s,
                               0.01, 0.15, xtol=1e-12)

    def mu_at(mu_d):
        return float(with_parameter(fig55_system, "mu_d", mu_d).contact.friction.mu(np.array(1.0)))

    assert mu_at(mu_d_zero) == pytest.approx(boundary, rel=5e-3)
    assert mu_at(br.hopf) == pytest.approx(boundary, rel=5e-3)


@pytest.mark.validation
def test_sweep_spec_accepts_limit_cycle_and_refuses_bad_options():
    """``analysis = "limit_cycle"`` in a sweep file: its defaults (harmonics 8, 16) and the strict
    key rule of every sweep file (scenarios/README.md): a bad count or an option of another
    analysis is refused naming the key."""
    from pathlib import Path

    from brakesqueal.studies.sweep.spec import parse_sweep
    scen = Path(__file__).resolve().parents[1] / "scenarios"
    doc = {"base": "fig5_5_tuned.toml", "analysis": "limit_cycle", "band_hz": [2000.0, 3500.0],
           "axis": [{"key": "drive.speed_rpm", "values": [2.0, 4.0]}]}
    spec = parse_sweep(doc, str(scen))
    assert spec.option_dict["harmonics"] == 8 and spec.option_dict["max_harmonics"] == 16
    for change, name in (({"limit_cycle": {"harmonics": 0}}, "limit_cycle.harmonics"),
                         ({"nonlinear": {"squeal_threshold": 1e-3}}, "nonlinear")):
        with pytest.raises(ParameterError) as err:
            parse_sweep({**doc, **change}, str(scen))
        assert err.value.name == name


@pytest.mark.validation
def test_branch_leaves_the_static_state_at_the_hopf_point(fig55_system):
    """The one-harmonic branch in mu_d from the Hopf point: near a Hopf point the amplitude
    squared is linear in the parameter and vanishes at the Hopf point (normal form of the Hopf
    bifurcation, analytic); the line through the first small-amplitude points meets zero
    amplitude at the linearisation's Hopf point within 0.1 %, where the frequency is the mode's."""
    from brakesqueal.analysis.continuation import ContinuationOptions
    from brakesqueal.analysis.limit_cycle import LimitCycleOptions
    from brakesqueal.analysis.limit_cycle_branch import continue_from_hopf
    _, ref = _cea_mode(fig55_system)
    opts = LimitCycleOptions(continuation=ContinuationOptions(step=0.02, max_step=0.05, max_points=6))
    br = continue_from_hopf(fig55_system, "mu_d", (0.03, 0.2), 2 * np.pi * ref.frequency_hz, opts,
                            floquet_samples=32)
    p = np.array([q.parameter for q in br.points])
    a2 = np.array([q.amplitude for q in br.points]) ** 2
    small = a2 < 0.1 * (0.025 ** 2)
    assert small.sum() >= 3
    slope, intercept = np.polyfit(a2[small], p[small], 1)
    assert intercept == pytest.approx(br.hopf, rel=1e-3)
    assert br.points[0].frequency_hz == pytest.approx(br.hopf_frequency_hz, rel=1e-5)


@pytest.mark.validation
@pytest.mark.parametrize("argv, name", [(["--continue", "bogus", "--range", "0.1", "0.2"], "parameter"),
                                        (["--continue", "mu_d"], "range"),
                                        (["--continue", "mu_d", "--range", "0.2", "0.1"], "range")])
def test_limit_cycle_command_refuses_bad_continuation(tmp_path, capsys, argv, name):
    """Bad continuation arguments are refused before any work, one line naming the parameter,
    exit status 2, nothing written (the command-line rule of README, section Commands)."""
    from pathlib import Path

    from brakesqueal.cli import main
    scen = Path(__file__).resolve().parents[1] / "scenarios" / "fig5_5_tuned.toml"
    out = tmp_path / "lc"
    assert main(["limit-cycle", str(scen), "--out", str(out), *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"brakesqueal: error: {name} = ") and "\n" not in err
    assert not out.exists()


@pytest.mark.validation
def test_speed_model_without_rebuild_is_the_rebuilt_model(fig55_system):
    """The speed branch's model (structural matrices from their quadratic form in the speed,
    receptance by direct solves) against the model rebuilt at that speed with the pole-residue
    receptance (second implementation): G(i k omega) and dG/domega of the harmonics to 1e-10."""
    from brakesqueal.components.drive import ConstantSpeed
    base = CondensedContact(fig55_system)
    for rpm in (0.5, 17.0, 40.0):
        fast = base.at_speed(ConstantSpeed(rpm).speed(0.0))
        ref = CondensedContact(with_parameter(fig55_system, "speed_rpm", rpm))
        assert fast.speed == ref.speed
        w = 2 * np.pi * 2647.0
        for a, b in zip(fast.receptance.harmonics(w, 4), ref.receptance.harmonics(w, 4)):
            assert np.max(np.abs(a - b)) <= 1e-10 * np.max(np.abs(b))
        assert np.allclose(fast.receptance.static, ref.receptance.static, rtol=1e-10, atol=0.0)
