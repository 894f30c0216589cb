"""The coupled linear model from the FMUs (FMU-side export).

Mechanism: the disc, pin and friction-interface FMUs write their own linearization when
their String parameter ``linearization_file`` is set: at the end of initialization, at the
inputs the master holds then (disc: speed; contact: speed and nodal motions), each writes
(A, B, C, D) with variable names and units (``brakesqueal-linear-model/1`` .npz/.mat, the
format of ``brakesqueal linearize``). The master prefixes the names with the instance
names and closes the loops of the system's connection graph with
:func:`brakesqueal.assembly.linear.connect`: the same graph as the monolithic linear model,
so the eigenvalues agree to round-off (tested to 1e-6 relative).

Operating points: ``"sliding"`` (disc at the drive speed, zero relative motion: V = 1, mu =
mu(1), no friction-slope term, as :func:`brakesqueal.assembly.linear.linear_model`) and
``"rest"`` (speed 0, mu(0) = 0: the static problem of the rest start, Sec. 5.4.1).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from ..assembly.export import load_linear_model
from ..assembly.linear import StateSpace, connect
from ..errors import NumericalError
from .fmu import FmuInstance
from .system import FmuSystem

__all__ = ["linear_model_from_fmus", "static_state"]

_LINEAR = ("disc", "pin", "contact")


def _prefixed(ss: StateSpace, prefix: str) -> StateSpace:
    p = f"{prefix}."
    return StateSpace(
        ss.A,
        ss.B,
        ss.C,
        ss.D,
        tuple(p + s for s in ss.states),
        tuple(p + s for s in ss.inputs),
        tuple(p + s for s in ss.outputs),
        ss.state_units,
        ss.input_units,
        ss.output_units,
        name=prefix,
        parameters=ss.parameters,
    )


def linear_model_from_fmus(system: FmuSystem, fmu_paths: dict, speed: float) -> StateSpace:
    """Connected linear model of disc + pin + contact at disc speed ``speed`` [rad/s]
    (states [disc q, disc q', pin q, pin q'], free input ``pin.static_load``): the FMUs'
    own linearizations closed by the system's connection graph (eq. 4.18 at the operating point).

    Parameters
    ----------
    system : FmuSystem
        The instances and connections (:func:`.system.pin_on_disc_system`).
    fmu_paths : dict
        FMU file per model identifier (:func:`.build.build_fmus`).
    speed : float
        Disc speed at the operating point [rad/s] (0: the rest start).

    Returns
    -------
    StateSpace
        The connected model, names prefixed by their instance.
    """
    models = []
    with tempfile.TemporaryDirectory(prefix="bsq_lin_") as tmp:
        for name in _LINEAR:
            inst = system.instance(name)
            fmu = FmuInstance(fmu_paths[inst.model], name)
            try:
                fmu.setup(0.0)
                target = Path(tmp) / f"{name}.npz"
                fmu.set_parameters({**inst.parameters, "linearization_file": str(target)})
                fmu.enter_initialization()
                if name in ("disc", "contact"):
                    fmu.set_parameters({"speed": speed})
                fmu.exit_initialization()
                models.append(_prefixed(load_linear_model(target), name))
            finally:
                fmu.close()
    conns = [(a, b) for a, b in system.connections if a.split(".", 1)[0] in _LINEAR and b.split(".", 1)[0] in _LINEAR]
    return connect(models, conns, name=f"{system.name}_from_fmus")


def static_state(ss: StateSpace, static_load: float) -> np.ndarray:
    """State x with A x + B u = 0 for the load input ``pin.static_load`` (velocities 0).

    Parameters
    ----------
    ss : StateSpace
        A connected model with the input ``pin.static_load`` (:func:`linear_model_from_fmus`).
    static_load : float
        The static load N [N].

    Returns
    -------
    ndarray
        The static equilibrium state [q, q'] (velocities 0).
    """
    u = np.zeros(len(ss.inputs))
    u[ss.inputs.index("pin.static_load")] = static_load
    try:
        x = -np.linalg.solve(ss.A, ss.B @ u)
    except np.linalg.LinAlgError:
        raise NumericalError("static equilibrium of the FMU system: singular linear model") from None
    return x
