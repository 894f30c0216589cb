"""The vehicle-level brake FMU ``PinOnDiscBrake`` and the braking stop.

Sources of the expected values: the FMI 2.0 standard's checkers (fmpy validate,
fmu-manipulation-toolbox) and its error semantics; the monolithic model run by
``assembly.monolithic.simulate(solver="exponential")`` (the same equations stepped in one piece,
sampled at 100 kHz, analysed by ``analysis.signals.squeal_metrics``: FFT frequency,
not the FMU's zero crossings); the definition of the friction torque (sum of mu P~ r over
the nodes; at steady sliding mu = mu(V = 1) of the friction law, eq. 5.5); a second master
(libcosim through the SSP package) for the stop.
"""

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from brakesqueal.assembly.brake import crossing_frequency
from brakesqueal.cosim.build import VEHICLE_SLAVES
from brakesqueal.cosim.fmu import FmuInstance

sys.path.insert(0, str(Path(__file__).parent))
from test_fmu_conformance import toolbox_check  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
STOP = ROOT / "scenarios" / "braking_stop.toml"


@pytest.fixture(scope="module")
def built(private_fmus):
    """The FMUs in the session's private folder (conftest)."""
    return private_fmus


def _instance(path, name, parameters=None):
    inst = FmuInstance(path, name)
    inst.set_parameters(parameters or {})
    inst.setup(0.0)
    inst.enter_initialization()
    return inst


@pytest.fixture(scope="module")
def sliding(built):
    """One PinOnDiscBrake from the steady sliding equilibrium at 4 rev/min, 98 N (defaults)."""
    inst = _instance(built["PinOnDiscBrake"], "brake", {"initial_state": "sliding"})
    inst.exit_initialization()
    yield inst
    inst.close()


OUT = [
    "friction_torque",
    "normal_force",
    "friction_force",
    "friction_coefficient",
    "relative_velocity",
    "vibration_level",
    "squeal_frequency",
    "contact_loss_fraction",
    "disc_normal_velocity",
]


# conformance -------------------------------------------------------------------------
@pytest.mark.conformance
@pytest.mark.parametrize("ident", sorted(VEHICLE_SLAVES))
def test_standard_checkers_are_clean(built, ident):
    """fmpy validate and fmutool -check (FMI 2.0 XSD and semantic rules) find nothing."""
    assert validate_fmu(str(built[ident])) == []
    version, semantic, messages = toolbox_check(built[ident])
    assert (version, semantic, messages) == ("2.0", [], [])


@pytest.mark.conformance
@pytest.mark.parametrize(
    "ident, values, text",
    [
        ("PinOnDiscBrake", {"disc.thickness": -1.0}, "disc.thickness = -1.0 is invalid"),
        ("PinOnDiscBrake", {"contact.friction_law": 9}, "contact.friction_law = 9 is invalid: must be one of 1 = "),
        ("PinOnDiscBrake", {"disc.mistuning_mass[3]": -0.1}, "disc.mistuning_mass[3] = -0.1 is invalid"),
        ("PinOnDiscBrake", {"sample_interval": 0.0}, "sample_interval = 0.0 is invalid"),
        (
            "PinOnDiscBrake",
            {"communication_step": 1.5e-5},
            "communication_step = 1.5e-05 is invalid: must be a positive "
            "multiple of sample_interval = 1e-05 s (e.g. 0.001, 0.01 s)",
        ),
        ("BrakeVehicle", {"mass": -1.0}, "x: mass = -1.0 is invalid"),
        ("BrakeVehicle", {"load_profile_points": 9}, "x: load_profile_points = 9 is invalid: must lie in [1, 8]"),
        (
            "BrakeVehicle",
            {"load_profile_points": 2, "load_profile_time[1]": 0.0},
            "x: load_profile_time/load_profile_load[0..1] = [(0.0, 98.0), (0.0, 0.0)] is invalid: "
            "times must start at 0",
        ),
    ],
)
def test_bad_parameters_give_fmi2error(built, ident, values, text):
    """FMI 2.0 error semantics through our wrapper: fmi2ExitInitializationMode returns
    fmi2Error (3, not fmi2Fatal) and the logged message names the variable and its value."""
    inst = _instance(built[ident], "x", values)
    try:
        with pytest.raises(FMICallException) as exc:
            inst.fmu.exitInitializationMode()
        assert exc.value.status == 3
        assert any(text in m for s, m in inst.messages if s == 3), inst.messages
    finally:
        inst.close()


@pytest.mark.conformance
def test_wrong_step_is_refused_at_do_step(built):
    """A step that is not a multiple of sample_interval, with no communication_step declared
    (FMI 2.0 gives the FMU no step before the first doStep): fmi2DoStep refuses it with
    fmi2Discard (the step is not taken) and a logged error naming the step size, its value
    and the rule; as FMI 2.0 allows after a discarded step, the master restores the state
    taken before it (fmi2SetFMUstate) and a valid step runs."""
    inst = _instance(built["PinOnDiscBrake"], "brake")
    try:
        inst.exit_initialization()
        before = inst.get_state()
        with pytest.raises(FMICallException) as exc:
            inst.fmu.doStep(0.0, 1.5e-5)
        assert exc.value.status == 2
        assert any(
            "communication step size = 1.5e-05 is invalid: must be a positive multiple of sample_interval "
            "= 1e-05 s" in m
            for s, m in inst.messages
            if s == 3
        ), inst.messages
        inst.set_state(before)
        inst.step(0.0, 1e-3)
        assert inst.get_integer("internal_steps") > 0
    finally:
        inst.close()


@pytest.mark.conformance
def test_stop_ssp_for_fmpy(built, tmp_path):
    """The stop's SSP package as fmpy.ssp reads it (read_ssd validates against its SSP 1.0
    schemas): SSP 1.0, the brake's and the vehicle's recorded outputs as output
    connectors (fmpy.simulate_ssp records only connectors), the declared communication
    step and the load profile as Reals and an Integer (fmpy sets no Strings)."""
    from fmpy.ssp.ssd import read_ssd

    from brakesqueal.studies.stop.run import RECORDED, load_stop, write_stop_ssp

    sc, veh = load_stop(STOP)
    path = write_stop_ssp(sc, veh, tmp_path / "stop.ssp", built["PinOnDiscBrake"].parent)
    ssd = read_ssd(str(path), validate=True)
    comps = {c.name: c for c in ssd.system.elements}
    for name, outputs in RECORDED.items():
        kinds = {c.name: c.kind for c in comps[name].connectors}
        assert all(kinds[k] == "output" for k in outputs), name
    bound = {
        c.name: {
            p.name: (p.type, p.value) for b in c.parameterBindings for pv in b.parameterValues for p in pv.parameters
        }
        for c in comps.values()
    }
    assert bound["brake"]["communication_step"] == ("Real", "0.001")
    assert bound["vehicle"]["load_profile_points"] == ("Integer", "3")
    assert bound["vehicle"]["load_profile_time[1]"] == ("Real", "0.02")
    assert bound["vehicle"]["load_profile_load[1]"] == ("Real", "98.0")
    assert not [k for k, (t, v) in {**bound["brake"], **bound["vehicle"]}.items() if t == "String" and v]


@pytest.mark.conformance
def test_state_round_trip_is_bit_identical(sliding):
    """fmi2GetFMUstate / serialize / deserialize / fmi2SetFMUstate: the steps after the
    restored state repeat the outputs and the internal step count exactly."""
    fmu = sliding.fmu
    t = 0.0
    for _ in range(3):
        sliding.step(t, 1e-3)
        t += 1e-3
    state = sliding.get_state()
    blob = fmu.serializeFMUstate(state)
    first = []
    for k in range(3):
        sliding.step(t + k * 1e-3, 1e-3)
        first.append(list(sliding.get_real(OUT)) + [sliding.get_integer("internal_steps")])
    restored = fmu.deSerializeFMUstate(blob)
    sliding.set_state(restored)
    assert bytes(fmu.serializeFMUstate(fmu.getFMUstate())) == bytes(blob)
    again = []
    for k in range(3):
        sliding.step(t + k * 1e-3, 1e-3)
        again.append(list(sliding.get_real(OUT)) + [sliding.get_integer("internal_steps")])
    assert again == first


# validation --------------------------------------------------------------------------
@pytest.mark.validation
def test_torque_balance_in_steady_sliding(sliding):
    """Friction torque = sum mu P~ r (its definition). At the steady sliding equilibrium
    mu = mu(V = 1) = 0.15013 (eq. 5.5 with the Fig. 5.3-5.4 coefficients, every node at
    V = 1) on every node, so T = mu(1) sum P~ r ~ friction_force r_c = mu(1) normal_force
    r_c, r_c = 0.12 m (contact radius), to 0.1 %: the node radii are symmetric about r_c, so
    only the variation of the nodal loads along the line separates sum P~ r from r_c sum P~."""
    sliding.step(0.006, 4e-3)
    T, N, F, mu = sliding.get_real(["friction_torque", "normal_force", "friction_force", "friction_coefficient"])
    assert mu == pytest.approx(0.1501322, rel=1e-5)
    assert F == pytest.approx(mu * N, rel=1e-6)
    assert T == pytest.approx(F * 0.12, rel=1e-3)
    assert T == pytest.approx(0.1501322 * N * 0.12, rel=1e-3)
    assert sliding.get_real(["vibration_level"])[0] < 1e-4  # still steady: no squeal yet


@pytest.mark.validation
def test_crossing_frequency_of_a_tone_with_harmonic_and_offset():
    """The squeal-frequency estimator on a known signal: 2647 Hz + 40 % second harmonic +
    offset, 100 kHz, 40 ms: exact to 0.01 %."""
    t = np.arange(4000) * 1e-5
    x = 0.3 + np.sin(2 * np.pi * 2647.0 * t) + 0.4 * np.sin(2 * np.pi * 5294.0 * t + 0.7)
    assert crossing_frequency(x, 1e-5) == pytest.approx(2647.0, rel=1e-4)
    assert crossing_frequency(np.zeros(100), 1e-5) == 0.0


@pytest.mark.validation
@pytest.mark.slow
def test_brake_fmu_agrees_with_monolithic_run(built, fig55_system):
    """Constant 4 rev/min from rest, 0.3 s (Fig. 5.5 scenario; the FMU's defaults are the
    same parameters), FMU at a 1 ms communication step with its own solver settings
    (10 us, rtol 0.1) against simulate(solver='exponential') at its defaults (5 us, rtol 1e-3):
    squeal frequency within 0.2 % of the monolithic FFT frequency of the last 20 %; the
    vibration level (RMS of the disc velocity at the contact) over the last 20 % within 3 %
    of the monolithic signal's RMS over the same time."""
    from brakesqueal.analysis.signals import squeal_metrics
    from brakesqueal.assembly.monolithic import SimulationOptions, simulate

    ref = simulate(fig55_system, SimulationOptions(stop_time=0.3, solver="exponential", progress=False))
    v = ref.channels["disc_normal_velocity"]
    m = squeal_metrics(ref.t, v)
    inst = _instance(built["PinOnDiscBrake"], "brake")
    inst.exit_initialization()
    try:
        rows = []
        for k in range(300):
            inst.step(k * 1e-3, 1e-3)
            rows.append(inst.get_real(["vibration_level", "squeal_frequency"]))
    finally:
        inst.close()
    rows = np.array(rows)
    tail = slice(240, 300)
    level = math.sqrt(np.mean(rows[tail, 0] ** 2))
    ref_level = math.sqrt(np.mean(v[(ref.t > 0.24) & (ref.t <= 0.3)] ** 2))
    print(
        f"frequency {rows[-1, 1]:.3f} Hz vs {m.squeal_frequency_hz:.3f} Hz "
        f"({100 * (rows[-1, 1] / m.squeal_frequency_hz - 1):+.4f} %); level {level:.6g} vs {ref_level:.6g} m/s "
        f"({100 * (level / ref_level - 1):+.3f} %); sqrt(2) level / envelope amplitude "
        f"{math.sqrt(2) * level / m.limit_cycle_amplitude:.4f}"
    )
    assert rows[-1, 1] == pytest.approx(m.squeal_frequency_hz, rel=2e-3)
    assert level == pytest.approx(ref_level, rel=0.03)


@pytest.mark.validation
@pytest.mark.slow
@pytest.mark.parametrize("step", [1e-3, 1e-2])
def test_stop_under_fmpy_and_libcosim(built, tmp_path, step):
    """The first 0.1 s of the braking stop (60 rev/min, load applied over 20 ms) under our
    fmpy master and under libcosim from the stop's SSP package (stop.ssp as written by
    ``brakesqueal stop``: SSP 1.0, recorded outputs as extra connectors), at the 1 ms and the
    10 ms communication step: both are fixed-step Jacobi masters with the same exchange order,
    so they differ only where the same arithmetic rounds differently in libcosim's worker
    thread (not traced further; other allocations give numpy's vectorised reductions other
    alignments, one likely source); a last bit can move the Newton iteration at which the end-of-step equations count
    as converged, which changes nodal forces by up to newton_tol = 1e-6 N, and the squeal's build-up (70 1/s,
    x1100 over 0.1 s) amplifies what reaches the vibration. Largest difference over the run, as
    a fraction of the quantity's largest value, allowed: disc speed 1e-9 (measured 7e-14 at
    1 ms, 3e-12 at 10 ms); torque 1e-6, the Newton tolerance's bound 13 nodes x 1e-6 N x
    0.135 m = 1.8e-6 N m on a torque of ~1.8 N m (measured 9e-11, 1.3e-9); vibration level
    1e-5 (measured 8e-8, 4.3e-6: at 10 ms a level of 4e-5 m/s differs by 5.6e-10 m/s)."""
    from dataclasses import replace

    from brakesqueal.studies.stop.run import load_stop, run_stop, run_stop_libcosim, write_stop_ssp

    sc, veh = load_stop(STOP)
    veh = replace(veh, communication_step=step)
    a = run_stop(sc, veh, built["PinOnDiscBrake"].parent, stop_time=0.1)["columns"]
    ssp = write_stop_ssp(sc, veh, tmp_path / "stop.ssp", built["PinOnDiscBrake"].parent, stop_time=0.1)
    b = run_stop_libcosim(ssp, 0.1, veh.communication_step)
    assert b["time"][-1] == pytest.approx(0.1)
    for key, rtol in (("disc_speed", 1e-9), ("friction_torque", 1e-6), ("vibration_level", 1e-5)):
        diff = np.max(np.abs(b[key] - a[key][1:])) / np.max(np.abs(a[key]))
        print(f"{key}: largest difference {diff:.2e} of its largest value")
        assert diff <= rtol, key
    assert a["disc_speed"][-1] < a["disc_speed"][0]  # the vehicle decelerates under the brake's torque


def _jacobi_with_fmpy_start(paths, sc, veh, stop_time):
    """The stop's two FMUs under our fixed-step Jacobi exchange with fmpy.simulate_ssp's start:
    the brake's input start values from the vehicle at t = 0 (fmpy sets them from the
    parameter set), every connected input 0 during the first step. Returns the disc speed,
    torque and level at each step end."""
    from brakesqueal.studies.stop.run import CONNECTIONS, brake_parameters, vehicle_parameters

    H, v = veh.communication_step, veh.vehicle()
    start = {
        "disc_speed": v.disc_speed(v.initial_speed),
        "normal_load": v.load(0.0),
        "normal_load_rate": v.load_rate(0.0),
    }
    vehicle, brake = (
        _instance(paths["BrakeVehicle"], "vehicle", vehicle_parameters(veh)),
        _instance(paths["PinOnDiscBrake"], "brake", {**brake_parameters(sc, H), **start}),
    )
    try:
        vehicle.exit_initialization()
        brake.exit_initialization()
        names = [a.split(".")[1] for a, b in CONNECTIONS if b.startswith("brake.")]
        v_out, b_in = vehicle.port(names), brake.port(names)
        t_out, t_in = brake.port(["friction_torque"]), vehicle.port(["friction_torque"])
        b_in.set(np.zeros(len(names)))
        t_in.set([0.0])
        rows = []
        for i in range(int(round(stop_time / H))):
            brake.step(i * H, H)
            vehicle.step(i * H, H)
            b_in.set(v_out.get())
            t_in.set(t_out.get())
            rows.append([vehicle.get_real(["disc_speed"])[0], *brake.get_real(["friction_torque", "vibration_level"])])
    finally:
        vehicle.close()
        brake.close()
    return np.array(rows)


@pytest.mark.validation
@pytest.mark.slow
def test_fmpy_simulate_ssp_is_our_jacobi_master_with_fmpy_start(built, tmp_path):
    """fmpy.ssp.simulation.simulate_ssp runs the stop's SSP package at a 10 ms step. It is a
    fixed-step Jacobi master (all components stepped on the previous step's connector values),
    like ours, except at the start: it sets every connector to 0.0 before instantiating and
    reads outputs only after a doStep, so during the first step the brake sees disc speed 0
    and load 0 (fmpy/ssp/simulation.py, simulate_ssp and do_step). Our master with that
    start gives the same disc speed, torque and level bit for bit over 0.3 s (0.0 measured)."""
    from dataclasses import replace

    from brakesqueal.studies.stop.run import load_stop, run_stop_fmpy_ssp, write_stop_ssp

    sc, veh = load_stop(STOP)
    veh = replace(veh, communication_step=1e-2, stop_time=0.3)
    ssp = write_stop_ssp(sc, veh, tmp_path / "stop.ssp", built["PinOnDiscBrake"].parent)
    b = run_stop_fmpy_ssp(ssp, veh, 0.3, 1e-2)
    a = _jacobi_with_fmpy_start(built, sc, veh, 0.3)
    assert b["time"] == pytest.approx(np.arange(1, 31) * 1e-2)
    for k, name in enumerate(("disc_speed", "friction_torque", "vibration_level")):
        np.testing.assert_array_equal(b[name], a[:, k], err_msg=name)


@pytest.mark.validation
@pytest.mark.slow
def test_stop_under_fmpy_simulate_ssp_at_10ms_as_at_1ms(built, tmp_path):
    """The whole braking stop (6 s) under fmpy.simulate_ssp at a 10 ms step against our
    master at 1 ms (= libcosim at 1 ms to 1e-9, test_stop_under_fmpy_and_libcosim). The
    differences and where they come from (measured 2026-12-16 in brackets):
    * disc speed: the Jacobi exchange gives the vehicle the torque one step late, 9 ms more
      at 10 ms, and fmpy's zeroed first step withholds one more step of torque: |dOmega| <=
      2 H max|dOmega/dt| = 0.032 rad/s [0.023]; at rest within 2 steps [10 ms later];
    * the outputs are windowed: a level is the RMS over the step, whose phase against the
      2647 Hz cycle moves it by up to sin(wH) / (2 w H) = 2.4 % at 1 ms and 0.05 % at 10 ms,
      so the 1 ms levels are compared as RMS over the same 10 ms; the squeal flag and
      frequency use the 40 ms window at both steps. In the contact-held end of the stop
      (4.75-5.1 s) the 10 ms level at the same disc speed (the limit cycle grows with the
      speed, so the speed offset above must not enter) is within 1 % in the median [0.09 %],
      the squeal frequency within 1e-4 [1.8e-5], the flags equal;
    * by 5 rev/min band over 5-55 rev/min: mean level within 0.5 dB [0.4], mean squeal
      frequency within 0.05 % [0.01 %], contact-loss fraction within 0.07 [0.054] and torque
      within 5 % [3.9 %]: in the bouncing regime fmpy's different start leaves a different
      bouncing pattern (our master at 10 ms with our start: 0.1 dB, 0.2 % torque);
    * squeal from the first 0.2 s [0.177 s at 1 ms; 0.11 s: fmpy's start kicks the brake],
      in continuous contact from 5.9 rev/min within 0.3 rev/min [0.16], held below
      hold_speed (0.2 rad/s = 1.9 rev/min) in both."""
    from dataclasses import replace

    from brakesqueal.studies.stop.run import load_stop, run_stop, run_stop_fmpy_ssp, summarise_stop, write_stop_ssp

    sc, veh = load_stop(STOP)
    fine = run_stop(sc, veh, built["PinOnDiscBrake"].parent)
    a = {k: x[1:] for k, x in fine["columns"].items()}
    coarse = replace(veh, communication_step=1e-2)
    ssp = write_stop_ssp(sc, coarse, tmp_path / "stop.ssp", built["PinOnDiscBrake"].parent)
    b = run_stop_fmpy_ssp(ssp, coarse, coarse.stop_time, 1e-2)
    n, t = b["time"].size, b["time"]
    assert np.isfinite(np.column_stack(list(b.values()))).all()
    speed = a["disc_speed"][9::10][:n]
    assert np.abs(b["disc_speed"] - speed).max() <= 2 * 1e-2 * np.abs(np.gradient(speed, t)).max()
    rest_a, rest_b = t[np.argmax(speed <= 0)], t[np.argmax(b["disc_speed"] <= 0)]
    assert abs(rest_b - rest_a) <= 0.02 + 1e-9
    level = np.sqrt(np.mean(a["vibration_level"][: 10 * n].reshape(n, 10) ** 2, axis=1))
    held = (t > 4.75) & (t < 5.1)
    order = np.argsort(speed[held])
    at_speed = np.interp(b["disc_speed"][held], speed[held][order], level[held][order])
    assert np.median(np.abs(b["vibration_level"][held] / at_speed - 1)) < 0.01
    f = a["squeal_frequency"][9::10][:n]
    assert np.abs(b["squeal_frequency"][held] / f[held] - 1).max() < 1e-4
    assert np.array_equal(b["squeal"][held] > 0.5, a["squeal"][9::10][:n][held] > 0.5)
    sa = summarise_stop(fine, veh)
    cols = {k: np.concatenate([[x[0]], x]) for k, x in b.items()}  # summarise_stop skips row 0
    cols["time"][0] = 0.0
    sb = summarise_stop(
        {"columns": cols, "brake_wall_s": 1.0, "wall_s": 1.0, "cpu_s": 1.0, "communication_step_s": 1e-2}, coarse
    )
    for x, y in zip(sa["by_speed"], sb["by_speed"]):
        if 5.0 <= x["disc_speed_rpm"][0] < 55.0:
            assert y["vibration_level_db_mean"] == pytest.approx(x["vibration_level_db_mean"], abs=0.5)
            assert y["squeal_frequency_mean_hz"] == pytest.approx(x["squeal_frequency_mean_hz"], rel=5e-4)
            assert y["contact_loss_fraction"] == pytest.approx(x["contact_loss_fraction"], abs=0.07)
            assert y["friction_torque_mean_Nm"] == pytest.approx(x["friction_torque_mean_Nm"], rel=0.05)
    assert sa["squeal_start_time_s"] < 0.2 and sb["squeal_start_time_s"] < 0.2
    assert sb["squeal_in_contact_from_speed_rpm"] == pytest.approx(sa["squeal_in_contact_from_speed_rpm"], abs=0.3)
    assert sa["held_from_speed_rpm"] < 1.91 and sb["held_from_speed_rpm"] < 1.91
