"""The brake unit behind the PinOnDiscBrake FMU (``brakesqueal.assembly.brake.BrakeUnit``, the
FMU's numbers) near rest, and its communication-step rule.

Sources of the expected values: the unit's documented hold rule (below ``hold_speed`` a step
the kernel cannot take holds the brake; the kernel's near-rest failure is a known limit,
README "Known limits"); the static equilibrium of the inclined pin at rest (no sliding, so no friction: the
thesis law (5.5) has mu(0) = 0; the axial balance of a pin inclined by alpha carries the
load N as P cos(alpha) = N); the step rule (a multiple of ``sample_interval``) and the error
convention of brakesqueal.errors (name, value, valid values).
"""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from brakesqueal.assembly.brake import BrakeOptions, BrakeUnit
from brakesqueal.components.vehicle import VehicleState
from brakesqueal.errors import ParameterError
from brakesqueal.studies.stop.run import load_stop

STOP = Path(__file__).resolve().parents[1] / "scenarios" / "braking_stop.toml"


@pytest.fixture(scope="module")
def stop_brake(fig55_system):
    """The stop's scenario; its brake is the Fig. 5.5 system (same [disc], [pin], [contact])."""
    sc, v = load_stop(STOP)
    return sc, v, fig55_system


@pytest.mark.validation
def test_stop_to_rest_holds_the_brake(stop_brake):
    """The end of a stop: the braking_stop brake and vehicle (2.5 kg instead of 12.5 kg, so
    that it lasts 40 ms) from 0.3 rad/s under the full 98 N, 1 ms steps, the unit stepped as
    the stop's master steps the FMUs. The kernel fails near rest (measured at 0.031 rad/s), the brake is held below
    hold_speed = 0.2 rad/s and the stop runs to rest without error; every output is finite; once at rest the outputs
    are the static values: torque mu(0) P r = 0 N m (law 5.5, mu(0) = 0), normal force N / cos(8 deg) = 98.963 N
    (the inclined pin's axial balance, rel 1e-4), vibration 0, no squeal."""
    sc, v, system = stop_brake
    veh = replace(v, mass=2.5, initial_speed=0.3 * v.wheel_radius, load_profile=((0.0, 98.0),)).vehicle()
    state = VehicleState.start(veh)
    brake = BrakeUnit(system, BrakeOptions(), speed=veh.disc_speed(state.v), load=98.0)
    rows = []
    for _ in range(60):
        speed = veh.disc_speed(state.v)
        o = brake.step(1e-3, speed, veh.disc_speed(state.acceleration(brake.outputs.friction_torque)), 98.0, 0.0)
        state.step(1e-3, o.friction_torque)
        rows.append(
            (
                speed,
                o.friction_torque,
                o.normal_force,
                o.vibration_level,
                o.vibration_level_db,
                o.squeal_frequency,
                o.relative_velocity,
                o.squeal,
                o.held,
            )
        )
    r = np.array(rows, float)
    assert np.isfinite(r).all()
    held = np.flatnonzero(r[:, 8] > 0)
    assert held.size and 0.0 < r[held[0], 0] < 0.2  # held near rest, below hold_speed
    assert np.all(r[held[0] :, 8] > 0)  # and stays held
    rest = np.flatnonzero(r[:, 0] == 0.0)
    assert rest.size and rest[0] < 55  # the vehicle comes to rest within the run
    at_rest = r[rest[0] + 1 :]
    assert at_rest.size
    assert np.all(at_rest[:, 1] == 0.0)  # static torque
    assert at_rest[:, 2] == pytest.approx(np.full(len(at_rest), 98.0 / math.cos(math.radians(8.0))), rel=1e-4)
    assert np.all(at_rest[:, 3] == 0.0) and np.all(at_rest[:, 7] == 0.0)
    turning = held[r[held, 0] > 0.0]
    assert turning.size and np.all(r[turning, 1] == r[held[0] - 1, 1])  # the last torque, kept while it turns


@pytest.mark.conformance
def test_declared_communication_step_is_checked(stop_brake):
    """The declared step (``communication_step``) must be 0 (not declared) or a positive
    multiple of sample_interval (10 us): refused at construction (the FMU: at
    initialization), naming the parameter, its value and the valid values; an undeclared
    wrong step is refused at the step, naming the step size."""
    assert BrakeOptions(communication_step=0.01).communication_step == 0.01
    assert BrakeOptions(communication_step=0.0).communication_step == 0.0
    with pytest.raises(
        ParameterError,
        match=r"communication_step = 1.5e-05 is invalid: must be a positive "
        r"multiple of sample_interval = 1e-05 s \(e.g. 0.001, 0.01 s\)",
    ):
        BrakeOptions(communication_step=1.5e-5)
    with pytest.raises(ParameterError, match=r"communication_step = -0.001 is invalid"):
        BrakeOptions(communication_step=-1e-3)
    brake = BrakeUnit(stop_brake[2], BrakeOptions(), speed=0.42, load=98.0)
    with pytest.raises(
        ParameterError,
        match=r"communication step size = 1.5e-05 is invalid: must be a positive "
        r"multiple of sample_interval = 1e-05 s",
    ):
        brake.step(1.5e-5, 0.42)
