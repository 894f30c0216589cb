"""The vehicle-level disc brake (assembly/disc_brake_unit.py), its FMU ``DiscBrake`` and the stop.

Sources of the expected values: the pin-on-disc brake unit (assembly/brake.py, the same
stepping, tested against the monolithic model in tests/test_brake_fmu.py) on the same model with
the clamp force p A + F_p given as its load (second path); the FMI 2.0 error semantics of the
project's wrapper (as tests/test_brake_fmu.py); a second master (libcosim through the stop's SSP
package) against the fixed-step fmpy master for the stop.
"""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from brakesqueal.assembly.brake import BrakeOptions, BrakeUnit
from brakesqueal.assembly.disc_brake_unit import DiscBrakeUnit
from brakesqueal.assembly.nodal_brake import NodalBrake
from brakesqueal.cosim.fmu import FmuInstance
from brakesqueal.errors import ParameterError
from brakesqueal.studies.stop.disc_brake import disc_brake_parameters, load_disc_brake_stop

ROOT = Path(__file__).resolve().parents[1]
STOP = ROOT / "scenarios" / "disc_brake_stop.toml"


@pytest.fixture(scope="module")
def built(private_fmus):
    return private_fmus


def _instance(path, name, parameters=None):
    inst = FmuInstance(path, name)
    inst.set_parameters(parameters or {})
    inst.setup(0.0)
    inst.enter_initialization()
    return inst


@pytest.mark.validation
def test_unit_clamp_is_pressure_times_area_plus_force(fig55_system):
    """The disc-brake unit on the rig as a nodal brake (the pin one body) under brake pressure
    p = 40 kPa on a piston of 1e-3 m^2 plus a piston force of 58 N (the rig's 98 N) steps
    exactly as the pin-on-disc unit under the load 98 N (the same kernel calls: identical
    outputs), also with the pressure ramping (rate x area); below hold_speed the brake is held
    (the last torque while the disc turns, no vibration); inputs outside their ranges are
    refused by name."""
    system = NodalBrake.from_pin_on_disc(fig55_system)
    o = BrakeOptions(initial_state="sliding")
    speed = fig55_system.drive.speed(0.0)
    a = DiscBrakeUnit(system, 1e-3, o, speed=speed, pressure=4e4, force=58.0)
    b = BrakeUnit(fig55_system, o, speed=speed, load=98.0)
    for k in range(3):
        p = 4e4 + 2e5 * 1e-3 * k
        ra = a.step_inputs(1e-3, speed, 0.0, p, 2e5, 58.0, 0.0)
        rb = b.step(1e-3, speed, 0.0, p * 1e-3 + 58.0, 200.0)
        assert ra == rb
    assert ra.friction_torque > 0.5 and not ra.contact_loss
    held = a.step_inputs(1e-3, 0.1, 0.0, 4e4, 0.0, 58.0, 0.0)  # below hold_speed (0.2 rad/s): pads stuck
    assert held.held and held.vibration_level == 0.0 and held.friction_torque == ra.friction_torque
    with pytest.raises(ParameterError, match="brake_pressure"):
        a.step_inputs(1e-3, speed, 0.0, -1.0)
    with pytest.raises(ParameterError, match="piston_area"):
        DiscBrakeUnit(system, 0.0, o)


@pytest.mark.conformance
def test_stop_parameters_refuse_what_the_fmu_cannot_build():
    """The DiscBrake FMU's parameters of the stop's brake file carry no pad outline or supplier
    modal files (the FMU declares no such variables: python_slaves/disc_brake_fmu.py); a polygon
    outline is refused by name before any FMU is loaded."""
    sc, _ = load_disc_brake_stop(STOP)
    keys = disc_brake_parameters(sc, 1e-3)
    assert not any(k.startswith(("pad.outline", "pad.modal_file")) for k in keys)
    sections = dict(sc.sections, pad=replace(sc.get("pad"), outline=(0.1, 0.0, 0.12, 0.0, 0.11, 0.02)))
    with pytest.raises(ParameterError, match="pad.outline"):
        disc_brake_parameters(replace(sc, sections=sections))


@pytest.mark.conformance
@pytest.mark.parametrize(
    "values, text",
    [
        ({"pad.friction_thickness": -1.0}, "pad.friction_thickness = -1.0 is invalid"),
        ({"contact.friction_law": 9}, "contact.friction_law = 9 is invalid: must be one of 1 = "),
        ({"pad.friction_material.poisson_ratio": 0.7}, "pad.friction_material.poisson_ratio = 0.7 is invalid"),
        (
            {"communication_step": 1.5e-5},
            "communication_step = 1.5e-05 is invalid: must be a positive multiple of sample_interval",
        ),
    ],
)
def test_bad_parameters_give_fmi2error(built, values, text):
    """FMI 2.0 error semantics: fmi2ExitInitializationMode returns fmi2Error (3, not fatal) and
    the logged message names the variable (the scenario key) and its value; the check runs
    before the model is built."""
    inst = _instance(built["DiscBrake"], "x", values)
    try:
        with pytest.raises(FMICallException) as exc:
            inst.fmu.exitInitializationMode()
        assert exc.value.status == 3
        assert any(text in m for s, m in inst.messages if s == 3), inst.messages
    finally:
        inst.close()


@pytest.mark.validation
@pytest.mark.slow
def test_stop_under_libcosim_at_1ms_as_under_fmpy(built, tmp_path):
    """The first 0.3 s of the disc-brake stop (scenarios/disc_brake_stop.toml: the generic
    brake, 1 MPa applied over 50 ms at 10 km/h) under the fixed-step fmpy master and under
    libcosim from the stop's SSP package, both at 1 ms: the same Jacobi exchange. The outputs
    start equal to round-off (the end-of-step Newton converged at another iteration moves the
    nodal forces by up to newton_tol = 1e-6 N); the squeal grows at up to 455 1/s (the CEA of the
    brake file, docs/disc_brake.md) and its bouncing contact (statically active nodes lifting)
    amplifies such differences until the two vibrations are different samples of the same limit
    state. Checked (measured 2026-12-24 in brackets): over the first 5 ms (amplification < e^2.3)
    torque within 1e-6 of its largest value [3.2e-8]; disc speed within 1e-3 of its largest
    value over the 0.3 s, the vehicle integrating a torque difference of a few N m [1.2e-4,
    1.6e-4 in two runs; libcosim's worker thread does not round alike from run to run: 1.3e-4
    to 2.3e-4 in three runs of an earlier brake file]; over 0.1-0.3 s mean torque within 0.5 %
    and mean level within 1 dB (a stop summary's resolution) [6.0e-5 / 6.4e-4, 0.35 / 0.13 dB],
    squeal in both (a frequency is output only with the flag set), and the mean squeal frequency
    within three standard errors of a difference of two such means (the zero-crossing frequency
    wanders: its spread over the window, over the 5 independent 40 ms windows of 0.2 s) [+4.0 /
    +3.5 % against bounds of 7.8 / 9.2 %]."""
    from brakesqueal.studies.stop.disc_brake import load_disc_brake_stop, run_disc_brake_stop
    from brakesqueal.studies.stop.disc_brake import write_disc_brake_stop_ssp as write_ssp
    from brakesqueal.studies.stop.run import run_stop_libcosim

    sc, veh = load_disc_brake_stop(STOP)
    a = run_disc_brake_stop(sc, veh, built["DiscBrake"].parent, stop_time=0.3)["columns"]
    a = {k: x[1:] for k, x in a.items()}
    ssp = write_ssp(sc, veh, tmp_path / "stop.ssp", built["DiscBrake"].parent, stop_time=0.3)
    b = run_stop_libcosim(
        ssp,
        0.3,
        veh.communication_step,
        names=("disc_speed", "friction_torque", "vibration_level", "vibration_level_db", "squeal_frequency"),
    )
    assert b["time"][-1] == pytest.approx(0.3)
    early, late = b["time"] <= 0.005 + 1e-9, b["time"] > 0.1
    torque = np.max(np.abs(b["friction_torque"][early] - a["friction_torque"][early])) / np.max(a["friction_torque"])
    speed = np.max(np.abs(b["disc_speed"] - a["disc_speed"])) / np.max(a["disc_speed"])
    mean_t = np.mean(b["friction_torque"][late]) / np.mean(a["friction_torque"][late]) - 1.0
    level = np.mean(b["vibration_level_db"][late]) - np.mean(a["vibration_level_db"][late])
    f_late = a["squeal_frequency"][late]
    freq = np.mean(b["squeal_frequency"][late]) / np.mean(f_late) - 1.0
    standard_error = np.std(f_late) / np.sqrt(0.2 / 0.04) / np.mean(f_late)
    print(
        f"early torque {torque:.2e}, speed {speed:.2e}, late mean torque {mean_t:.2e}, level {level:.3f} dB, "
        f"frequency {freq:.2e}, standard error of a mean {standard_error:.2e}"
    )
    assert torque <= 1e-6 and speed <= 1e-3
    assert abs(mean_t) <= 5e-3 and abs(level) <= 1.0
    assert abs(freq) <= 3.0 * np.sqrt(2.0) * standard_error
    assert np.all(a["squeal"][late] > 0.5) and np.all(b["squeal_frequency"][late] > 0)  # squeal in both
    assert a["disc_speed"][-1] < 0.9 * a["disc_speed"][0]
