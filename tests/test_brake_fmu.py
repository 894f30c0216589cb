"""The vehicle-level brake FMU ``PinOnDiscBrake`` and the braking stop (issue 13).

Sources of the expected values: the FMI 2.0 standard's checkers (fmpy validate,
fmu-manipulation-toolbox) and its error semantics; the monolithic model run by
``assembly.monolithic.simulate(solver="fast")`` (the same equations stepped in one piece,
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
from brakesqueal.cosim.build import VEHICLE_SLAVES, build_fmus
from brakesqueal.cosim.fmu import FmuInstance

sys.path.insert(0, str(Path(__file__).parent))
from test_fmu_conformance import toolbox_check  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
STOP = ROOT / "scenarios" / "braking_stop.toml"


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    return build_fmus(tmp_path_factory.mktemp("fmus_brake"))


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


OUT = ["friction_torque", "normal_force", "friction_force", "friction_coefficient", "relative_velocity",
       "vibration_level", "squeal_frequency", "contact_loss_fraction", "disc_normal_velocity"]


# conformance -------------------------------------------------------------------------
@pytest.mark.conformance
@pytest.mark.parametrize("ident", sorted(VEHICLE_SLAVES))
def test_standard_checkers_are_clean(built, ident):
    """fmpy validate and fmutool -check (FMI 2.0 XSD and semantic rules) find nothing."""
    assert validate_fmu(str(built[ident])) == []
    version, semantic, messages = toolbox_check(built[ident])
    assert (version, semantic, messages) == ("2.0", [], [])


@pytest.mark.conformance
@pytest.mark.parametrize("ident, values, text", [
    ("PinOnDiscBrake", {"disc.thickness": -1.0}, "disc.thickness = -1.0 is invalid"),
    ("PinOnDiscBrake", {"contact.friction_law": 9}, "contact.friction_law = 9 is invalid: must be one of 1 = "),
    ("PinOnDiscBrake", {"disc.mistuning_mass[3]": -0.1}, "disc.mistuning_mass[3] = -0.1 is invalid"),
    ("PinOnDiscBrake", {"sample_interval": 0.0}, "sample_interval = 0.0 is invalid"),
    ("BrakeVehicle", {"mass": -1.0}, "x: mass = -1.0 is invalid"),
])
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
    (10 us, rtol 0.1) against simulate(solver='fast') at its defaults (5 us, rtol 1e-3):
    squeal frequency within 0.2 % of the monolithic FFT frequency of the last 20 %; the
    vibration level (RMS of the disc velocity at the contact) over the last 20 % within 3 %
    of the monolithic signal's RMS over the same time."""
    from brakesqueal.analysis.signals import squeal_metrics
    from brakesqueal.assembly.monolithic import SimulationOptions, simulate

    ref = simulate(fig55_system, SimulationOptions(stop_time=0.3, solver="fast", progress=False))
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
    print(f"frequency {rows[-1, 1]:.3f} Hz vs {m.squeal_frequency_hz:.3f} Hz "
          f"({100 * (rows[-1, 1] / m.squeal_frequency_hz - 1):+.4f} %); level {level:.6g} vs {ref_level:.6g} m/s "
          f"({100 * (level / ref_level - 1):+.3f} %); sqrt(2) level / envelope amplitude "
          f"{math.sqrt(2) * level / m.limit_cycle_amplitude:.4f}")
    assert rows[-1, 1] == pytest.approx(m.squeal_frequency_hz, rel=2e-3)
    assert level == pytest.approx(ref_level, rel=0.03)


@pytest.mark.validation
@pytest.mark.slow
def test_stop_under_fmpy_and_libcosim(built, tmp_path):
    """The first 0.1 s of the braking stop (60 rev/min, load applied over 20 ms) under our
    fmpy master and under libcosim from the SSP package of the same two FMUs: both are
    fixed-step Jacobi masters with the same exchange order: disc speed and torque agree to
    1e-9 relative (measured 7e-14 and 9e-11 of their largest values); the vibration level
    from the 7th digit on (measured up to 4e-7 relative at a step, 9e-8 of its largest value:
    the same arithmetic rounded differently in libcosim's worker thread), allowed 1e-5."""
    from brakesqueal.cosim.ssp import write_ssp
    from brakesqueal.studies.stop import load_stop, run_stop, run_stop_libcosim, stop_system

    sc, veh = load_stop(STOP)
    a = run_stop(sc, veh, built["PinOnDiscBrake"].parent, stop_time=0.1)["columns"]
    ssp = write_ssp(stop_system(sc, veh), tmp_path / "stop.ssp", built["PinOnDiscBrake"].parent, start_time=0.0,
                    stop_time=0.1, step_size=veh.communication_step)
    b = run_stop_libcosim(ssp, 0.1, veh.communication_step)
    assert b["time"][-1] == pytest.approx(0.1)
    for key, rtol in (("disc_speed", 1e-9), ("friction_torque", 1e-9), ("vibration_level", 1e-5)):
        diff = np.max(np.abs(b[key] - a[key][1:])) / np.max(np.abs(a[key]))
        print(f"{key}: largest difference {diff:.2e} of its largest value")
        np.testing.assert_allclose(b[key], a[key][1:], rtol=rtol, atol=1e-12 * np.max(np.abs(a[key])))
    assert a["disc_speed"][-1] < a["disc_speed"][0]  # the vehicle decelerates under the brake's torque
