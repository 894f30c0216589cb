"""One set of defaults: each default is declared by the component that owns
the quantity; the scenario specs and the FMU start values are read from there.

Tiers: (a) validation (exact identity with the documented source), the FMU slaves' start
values equal the component defaults, read from the component classes themselves (not through
the scenario specs the slaves use); (b) validation (a second code path for the same model), an
FMU with default parameters is the model of an empty scenario file: the units the slaves build
from their start values give the same modes, nodal radii, shapes and linearised eigenvalues as
``parse_scenario({})``'s system, to round-off; (c) calibration, the defaults are the calibrated
values of the default scenario (docs/model.md "Calibration"), and ``scenarios/fig5_5_tuned.toml`` is
the empty scenario written out.
"""

from __future__ import annotations

import importlib
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from brakesqueal._defaults import defaults_of
from brakesqueal.assembly.export import load_linear_model
from brakesqueal.assembly.linear import StateSpace, connect, linear_model
from brakesqueal.assembly.pin_on_disc import PinOnDisc
from brakesqueal.components.contact import ContactLine
from brakesqueal.components.disc import Disc, MistuningMass
from brakesqueal.components.drive import STATIC_LOAD, ConstantSpeed
from brakesqueal.components.friction import ThesisFriction, make_friction_law
from brakesqueal.components.ldv import CIRCULAR_SCAN_HZ, rig_scan_radii
from brakesqueal.components.pin import Pin, PinClampTargets
from brakesqueal.cosim.build import slaves_dir
from brakesqueal.cosim.system import pin_on_disc_system
from brakesqueal.modal.beam import BeamSection
from brakesqueal.modal.plate import AnnularPlate
from brakesqueal.scenario import load_scenario, parse_scenario

ROOT = Path(__file__).resolve().parents[1]
PLATE, BEAM, CLAMP = defaults_of(AnnularPlate), defaults_of(BeamSection), defaults_of(PinClampTargets)
CONTACT = defaults_of(ContactLine)
# round-off: the FMU side assembles the same matrices through other code paths (DiscUnit,
# PinUnit, FrictionInterfaceUnit, connect); measured: bit-identical (0.0)
ROUND_OFF = 1e-12


def _slave(module: str, cls: str, name: str):
    path = str(slaves_dir())
    if path not in sys.path:
        sys.path.insert(0, path)
    return getattr(importlib.import_module(module), cls)(instance_name=name)


def _start(slave, name: str):
    """Start value of a scalar or of every element of an array variable."""
    return slave._arrays[name].tolist() if name in slave._arrays else getattr(slave, name)


@pytest.mark.validation
def test_disc_slave_start_values_are_the_component_defaults():
    s = _slave("disc_fmu", "BrakeDisc", "disc")
    for key, value in PLATE.items():
        assert _start(s, key) == value, key
    build = defaults_of(Disc.from_plate)
    assert _start(s, "max_frequency") == build["max_frequency"]
    assert _start(s, "damping_ratio") == build["damping_ratio"]
    assert _start(s, "tangential_coupling") == defaults_of(PinOnDisc)["disc_tangential_coupling"]
    assert _start(s, "contact_radius") == CONTACT["radius"]
    assert _start(s, "contact_face_length") == BEAM["depth"]
    angle = math.degrees(defaults_of(MistuningMass)["angle"])
    assert _start(s, "mistuning_angle_deg") == [angle] * len(s._arrays["mistuning_angle_deg"])
    assert not any(_start(s, "mistuning_mass"))  # every slot unused: its radius is a placeholder
    circle = rig_scan_radii(PLATE["inner_radius"], PLATE["outer_radius"])[0]
    assert _start(s, "probe_radius") == [circle] * len(s._arrays["probe_radius"])


@pytest.mark.validation
def test_pin_slave_start_values_are_the_component_defaults():
    s = _slave("pin_fmu", "BrakePin", "pin")
    for key, value in BEAM.items():
        assert _start(s, key) == value, key
    for key, value in CLAMP.items():
        assert _start(s, key) == (list(value) if isinstance(value, tuple) else value), key
    build = defaults_of(Pin.from_beam)
    assert _start(s, "carriage_mass") == build["carriage_mass"]
    assert _start(s, "max_frequency") == build["max_frequency"]
    assert _start(s, "inclination_deg") == CONTACT["inclination_deg"]
    assert _start(s, "location") == CONTACT["location"]
    assert _start(s, "static_load") == STATIC_LOAD


@pytest.mark.validation
def test_contact_slave_start_values_are_the_component_defaults():
    s = _slave("contact_fmu", "FrictionInterface", "contact")
    checked = 0
    for key, value in CONTACT.items():
        if key == "friction":
            assert _start(s, "friction_law") == value.name
            continue
        if key == "nodes":
            assert s.nodes == value
            continue
        if key == "location" or not hasattr(s, key):  # location: a BrakePin parameter (tested there);
            continue  # a field the FMU does not expose has no start value here
        assert _start(s, key) == value, key
        checked += 1
    assert checked >= 7  # radius, the four stiffness / damping values, inclination, reference speed
    assert _start(s, "face_length") == BEAM["depth"]
    assert s.unit is None and not s._check_parameters()
    assert s.unit.contact.friction == ThesisFriction()  # the written-out parameters are the law's defaults
    assert make_friction_law("thesis") == ThesisFriction()


@pytest.mark.validation
def test_drive_and_ldv_slave_start_values_are_the_component_defaults():
    d = _slave("drive_fmu", "RigDrive", "drive")
    assert _start(d, "speed_rpm") == ConstantSpeed().speed_rpm
    assert _start(d, "static_load") == STATIC_LOAD and _start(d, "load") == STATIC_LOAD
    v = _slave("ldv_fmu", "LaserVibrometer", "ldv")
    circle, start, end = rig_scan_radii(PLATE["inner_radius"], PLATE["outer_radius"])
    assert (_start(v, "radius"), _start(v, "line_start_radius"), _start(v, "line_end_radius")) == (circle, start, end)
    assert _start(v, "beam_radius") == circle and _start(v, "scan_frequency") == CIRCULAR_SCAN_HZ


@pytest.mark.validation
def test_scenario_defaults_are_the_component_defaults():
    """The spec of an empty file holds the component defaults (no second declaration)."""
    sc = parse_scenario({})
    for key, value in PLATE.items():
        assert getattr(sc.disc, key) == value, key
    for key, value in {**BEAM, **CLAMP}.items():
        assert getattr(sc.pin, key) == value, key
    for key, value in CONTACT.items():
        if key != "friction":
            assert getattr(sc.contact, key) == value, key
    assert sc.build_friction() == CONTACT["friction"]
    assert sc.load.static_load == STATIC_LOAD and sc.drive.speed_rpm == ConstantSpeed().speed_rpm


@pytest.mark.validation
def test_schema_table_lists_the_defaults():
    """scenarios/README.md: every `key` | default row of a section table is the spec's default
    (values read as TOML; rows whose default is prose, e.g. 'law defaults', are skipped)."""
    import dataclasses
    import re
    import tomllib

    from brakesqueal.scenario import spec as S

    specs = {
        "disc": S.DiscSpec,
        "pin": S.PinSpec,
        "contact": S.ContactSpec,
        "subsystem": S.SubsystemSpec,
        "load": S.LoadSpec,
        "drive": S.DriveSpec,
        "simulation": S.SimulationSpec,
    }
    section, checked = None, 0
    for line in (ROOT / "scenarios" / "README.md").read_text().splitlines():
        head = re.match(r"## `\[(\w+)\]`", line)
        if head:
            section = head.group(1)
            continue
        row = re.match(r"\| `(\w+)` \| ([^|]+) \|", line)
        if section in specs and row:
            key, text = row.group(1), row.group(2).strip().strip("`")
            fields = {f.name: f for f in dataclasses.fields(specs[section])}
            try:
                value = tomllib.loads(f"v = {text}")["v"]
            except tomllib.TOMLDecodeError:
                continue
            want = defaults_of(specs[section])[key]
            assert (list(want) if isinstance(want, tuple) else want) == value, f"{section}.{key}"
            assert key in fields
            checked += 1
    assert checked >= 45  # the tables of disc, pin, contact, subsystem, load, drive, simulation


# --------------------------------------------------------------- (b) FMU defaults = empty file


def _linearised_from_slaves(tmp_path: Path, speed: float):
    """Disc, pin and contact slaves at their start values, initialised in-process as a master
    does (linearization written at the end of initialization), connected as the FMU system."""
    models, slaves = [], {}
    for module, cls, name in (
        ("disc_fmu", "BrakeDisc", "disc"),
        ("pin_fmu", "BrakePin", "pin"),
        ("contact_fmu", "FrictionInterface", "contact"),
    ):
        s = _slave(module, cls, name)
        s.setup_experiment(0.0)
        s.enter_initialization_mode()
        s.linearization_file = str(tmp_path / f"{name}.npz")
        s._parameters_touched = True
        if name != "pin":
            s.speed = speed
        s.exit_initialization_mode()
        ss = load_linear_model(s.linearization_file)
        p = f"{name}."
        models.append(
            StateSpace(
                ss.A,
                ss.B,
                ss.C,
                ss.D,
                tuple(p + x for x in ss.states),
                tuple(p + x for x in ss.inputs),
                tuple(p + x for x in ss.outputs),
                ss.state_units,
                ss.input_units,
                ss.output_units,
                name=name,
            )
        )
        slaves[name] = s
    conns = [
        (a, b)
        for a, b in pin_on_disc_system(parse_scenario({}), with_ldv=False).connections
        if a.split(".")[0] in slaves and b.split(".")[0] in slaves
    ]
    return connect(models, conns, name="from_slaves"), slaves


@pytest.mark.validation
def test_fmus_with_default_parameters_are_the_empty_scenario(tmp_path):
    """Same modes, nodal radii, contact shapes and linearised eigenvalues (sliding at the
    default speed, mu = mu(1)) as the system of an empty scenario file, to round-off."""
    system = parse_scenario({}).build_system()
    speed = system.drive.speed(0.0)
    ss, s = _linearised_from_slaves(tmp_path, speed)
    disc, pin, contact = s["disc"].unit, s["pin"].unit, s["contact"].unit
    np.testing.assert_array_equal(disc.disc.omega, system.disc.omega)
    np.testing.assert_array_equal(pin.pin.omega, system.pin.omega)
    np.testing.assert_allclose(disc.radii, system.radii, rtol=0, atol=1e-15)
    np.testing.assert_allclose(contact.radii, system.radii, rtol=0, atol=1e-15)
    np.testing.assert_allclose(disc.phi_n, system.phi_dn, rtol=0, atol=ROUND_OFF * np.abs(system.phi_dn).max())
    np.testing.assert_allclose(pin.phi_x, system.phi_px, rtol=0, atol=ROUND_OFF * np.abs(system.phi_px).max())
    lam = np.sort_complex(np.linalg.eigvals(ss.A))
    ref = np.sort_complex(np.linalg.eigvals(linear_model(system).A))
    assert lam.size == ref.size
    assert np.max(np.abs(lam - ref) / np.abs(ref)) <= ROUND_OFF


# ------------------------------------------------------------------------ (c) calibration


@pytest.mark.calibration
def test_defaults_are_the_calibrated_default_scenario():
    """Calibration values (docs/model.md "Calibration"): E = 200 GPa effective plate modulus (thesis:
    212 GPa in its 3D FE model) and contact radius 0.120 m (not in the thesis); the default
    scenario file writes every default out, so its linear model is the empty file's exactly."""
    assert AnnularPlate().youngs_modulus == 200e9 and ContactLine().radius == 0.120
    a = parse_scenario({}).build_system()
    b = load_scenario(ROOT / "scenarios" / "fig5_5_tuned.toml").build_system()
    np.testing.assert_array_equal(linear_model(a).A, linear_model(b).A)
