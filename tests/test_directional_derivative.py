"""fmi2GetDirectionalDerivative of the disc, pin and friction-interface FMUs,
through fmpy, against finite differences of the FMUs' own results:

* BrakeDisc, BrakePin: the step compliance, d outputs(t + H) / d force inputs, checked against
  two fmi2DoStep runs from one FMU state (rollback) whose inputs differ by the seed: first-order
  hold (the end value moves, the start value stays; fmi2SetRealInputDerivatives) and zero-order
  hold; the bodies are linear over a step, so the difference quotient is exact to round-off;
* FrictionInterface: the analytic tangent d forces / d motions against central differences of
  its outputs (direct feedthrough).
"""

from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2ValueReference  # noqa: E402

from brakesqueal.cosim.build import build_fmus  # noqa: E402
from brakesqueal.cosim.metadata import choice_code  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
H = 1e-5  # communication step of the compliance [s]


@pytest.fixture(scope="module")
def fmus():
    """The repository's FMUs (`make test` builds them first; rebuilt here only if stale)."""
    return build_fmus(ROOT / "fmus")


class Slave:
    """One initialized instance with its variable table (fmpy)."""

    def __init__(self, path, tmp, messages):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.dir = extract(str(path), unzipdir=str(tmp))
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="dd",
        )
        self.fmu.instantiate(loggingOn=False)
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def refs(self, *names):
        return [self.vr[n] for n in names]

    def set(self, names, values):
        self.fmu.setReal(self.refs(*names), list(map(float, values)))

    def get(self, names):
        return np.array(self.fmu.getReal(self.refs(*names)))

    def rates(self, names, values):
        n = len(names)
        self.fmu.fmi2SetRealInputDerivatives(
            self.fmu.component,
            (fmi2ValueReference * n)(*self.refs(*names)),
            n,
            (ctypes.c_int * n)(*([1] * n)),
            (fmi2Real * n)(*values),
        )

    def derivative(self, unknown, known, seed):
        return np.array(self.fmu.getDirectionalDerivative(self.refs(*unknown), self.refs(*known), list(seed)))

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def _nodes(*names, n=13):
    return [f"{k}[{h}]" for k in names for h in range(n)]


def _compliance_check(s: Slave, forces: list[str], outputs: list[str], rng) -> None:
    """The FMU's step compliance against two steps from one state (FOH and ZOH)."""
    f0 = rng.normal(0.0, 5.0, len(forces))
    s.set(forces, f0)
    s.rates(forces, np.zeros(len(forces)))
    for k in range(3):  # a state that is not zero: the compliance must not depend on it
        s.fmu.doStep(k * H, H)
    known = [forces[1], forces[len(forces) // 2 + 3]]
    seed = np.array([0.7, -1.3])
    state = s.fmu.getFMUstate()
    for hold in ("first_order", "zero_order"):
        s.fmu.setInteger(s.refs("compliance_hold"), [choice_code("InputHold", hold)])
        dd = s.derivative(outputs, known, seed)
        fd = []
        for scale in (0.0, 1.0):
            s.fmu.setFMUstate(state)
            df = np.zeros(len(forces))
            df[[forces.index(n) for n in known]] = scale * seed
            if hold == "first_order":  # start value f0 fixed, end value f0 + df
                s.set(forces, f0)
                s.rates(forces, df / H)
            else:  # held at f0 + df
                s.set(forces, f0 + df)
                s.rates(forces, np.zeros(len(forces)))
            s.fmu.doStep(3 * H, H)
            fd.append(s.get(outputs))
        fd = fd[1] - fd[0]
        assert np.abs(fd).max() > 0.0
        assert np.allclose(dd, fd, rtol=1e-7, atol=1e-9 * np.abs(fd).max()), (hold, np.abs(dd - fd).max())
    s.fmu.setFMUstate(state)
    s.fmu.freeFMUstate(state)


@pytest.mark.validation
def test_body_step_compliance_equals_finite_differences_of_steps(fmus, tmp_path):
    """Disc and pin: fmi2GetDirectionalDerivative (compliance_step = H) equals the difference of
    two fmi2DoStep results from one rolled-back state, for first- and zero-order hold, at a
    non-zero state (the step is linear in its inputs: agreement to round-off, rtol 1e-7)."""
    rng = np.random.default_rng(7)
    for ident, forces, outputs in (
        ("BrakeDisc", _nodes("f_n", "f_t"), _nodes("w", "dw") + ["q[0]", "dq[3]", "disc_normal_velocity"]),
        ("BrakePin", _nodes("f_x", "f_y") + ["static_load"], _nodes("u_x", "du_y") + ["pin_tangential_velocity"]),
    ):
        s = Slave(fmus[ident], tmp_path / ident, [])
        try:
            assert s.md.coSimulation.providesDirectionalDerivative
            s.set(["compliance_step"], [H])
            _compliance_check(s, forces, outputs, rng)
            # compliance_step = 0: the last step's size (H here)
            s.set(["compliance_step"], [0.0])
            s.fmu.doStep(4 * H, H)
            s.fmu.setInteger(s.refs("compliance_hold"), [choice_code("InputHold", "first_order")])
            a = s.derivative(outputs, forces[:1], [1.0])
            s.set(["compliance_step"], [H])
            assert np.array_equal(a, s.derivative(outputs, forces[:1], [1.0]))
        finally:
            s.close()


@pytest.mark.validation
def test_interface_tangent_equals_central_differences(fmus, tmp_path):
    """FrictionInterface: the analytic tangent d forces / d motions (at a compressed, sliding
    state) equals central differences of its own force outputs to 1e-6 of the largest entry."""
    s = Slave(fmus["FrictionInterface"], tmp_path / "contact", [])
    try:
        motions = _nodes("disc.w", "disc.dw", "disc.v", "disc.dv", "pin.u_x", "pin.du_x", "pin.u_y", "pin.du_y")
        forces = _nodes("f_n", "f_t", "f_x", "f_y")
        rng = np.random.default_rng(3)
        x0 = np.zeros(len(motions))
        x0[:13] = 2e-6 + rng.normal(0.0, 2e-7, 13)  # disc.w: compressed by ~2 um
        x0[13:26] = rng.normal(0.0, 1e-3, 13)  # disc.dw
        x0[39:52] = rng.normal(0.0, 5e-3, 13)  # disc.dv: slip rates around the sliding point
        s.set(["speed"], [0.42])
        s.set(motions, x0)
        f_at = s.get(forces)
        assert (f_at[:13] < 0).all()  # every node in contact (f_n = -P)
        picks = [0, 6, 13, 20, 30, 45, 60, 70, 85, 100]
        steps = np.where(np.arange(len(motions)) // 13 % 2 == 0, 1e-10, 1e-7)  # displacements, velocities
        J_fd = np.empty((len(forces), len(picks)))
        for j, i in enumerate(picks):
            x = x0.copy()
            x[i] += steps[i]
            s.set(motions, x)
            fp = s.get(forces)
            x[i] -= 2 * steps[i]
            s.set(motions, x)
            J_fd[:, j] = (fp - s.get(forces)) / (2 * steps[i])
        s.set(motions, x0)
        J = np.column_stack([s.derivative(forces, [motions[i]], [1.0]) for i in picks])
        assert np.abs(J - J_fd).max() <= 1e-6 * np.abs(J_fd).max(), np.abs(J - J_fd).max() / np.abs(J_fd).max()
        # a combined direction is the combination of the columns
        seed = np.array([0.5, -2.0, 1.5])
        combo = s.derivative(forces, [motions[i] for i in picks[:3]], seed)
        assert np.allclose(combo, J[:, :3] @ seed, rtol=1e-12, atol=1e-9 * np.abs(J).max())
    finally:
        s.close()


@pytest.mark.conformance
def test_directional_derivative_misuse_is_fmi2error(fmus, tmp_path):
    """Unknowns must be Real outputs, knowns Real inputs with a derivative (FMI 2.0 Sec. 2.1.9):
    otherwise fmi2Error with a logged message, and the instance goes on; an FMU that does not
    provide directional derivatives says so in its model description and refuses the call."""
    s = Slave(fmus["FrictionInterface"], tmp_path / "contact", [])
    try:
        for unknown, known in (
            (["disc.w[0]"], ["disc.w[1]"]),  # an input as unknown
            (["f_n[0]"], ["f_n[1]"]),  # an output as known
            (["f_n[0]"], ["speed"]),  # an input without an analytic tangent
            (["mu[0]"], ["disc.w[0]"]),
        ):  # a diagnostic output
            with pytest.raises(FMICallException):
                s.derivative(unknown, known, [1.0])
        assert s.derivative(["f_n[0]"], [], []).tolist() == [0.0]
        s.fmu.doStep(0.0, H)  # still usable
    finally:
        s.close()
    drive = read_model_description(str(fmus["RigDrive"]))
    assert not drive.coSimulation.providesDirectionalDerivative
