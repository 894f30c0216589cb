"""Options, result and output channels of a nonlinear run (both solvers).

``solver = "exponential"`` (default): the compiled stepping kernel of :mod:`.stepper`, an
exponential integrator: the linear modal part stepped exactly by its matrix exponential with
first-order-hold inputs, the nodal contact and friction forces implicit at the end of each step
(Newton), unilateral contact. ``solver = "scipy"``: the reference, scipy's ``solve_ivp`` on the
ODE of :meth:`PinOnDisc.rhs` with the analytic Jacobian (``method`` picks scipy's integrator).
The former name of the kernel, ``"fast"``, is refused with the new one in the message.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._defaults import defaults_of
from ..errors import ParameterError, check_positive
from ..schema import Param, ParamTable
from .pin_on_disc import PinOnDisc
from .stepper import StepperOptions

__all__ = ["SimulationOptions", "SimulationResult", "CHANNELS", "derive_channels", "SIMULATION_PARAMS", "MAX_CHUNKS"]

MAX_CHUNKS = 10**6

# name -> (unit, description); one name per quantity in results, plots and FMUs
CHANNELS = {
    "time": ("s", "Time"),
    "disc_normal_displacement": ("m", "Disc out-of-plane displacement at the contact centre, towards the pin"),
    "disc_normal_velocity": ("m/s", "Disc out-of-plane velocity at the contact centre"),
    "pin_tangential_displacement": ("m", "Pin tip displacement in the sliding direction (contact centre)"),
    "pin_tangential_velocity": ("m/s", "Pin tip velocity in the sliding direction (contact centre)"),
    "disc_surface_speed": ("m/s", "Disc surface speed Omega r at the contact centre"),
    "relative_velocity": ("m/s", "Sliding velocity of the disc relative to the pin at the contact centre"),
    "friction_coefficient": ("-", "Friction coefficient at the contact centre"),
    "normal_force": ("N", "Total normal contact force (sum over nodes)"),
    "friction_force": ("N", "Total friction force on the pin (sum over nodes)"),
    "min_node_normal_force": (
        "N",
        "Smallest nodal normal force of the spring-damper law (negative: tension, or a node out of contact)",
    ),
    "nodes_in_contact": ("-", "Number of contact nodes carrying force"),
}


@dataclass(frozen=True)
class SimulationOptions:
    """Integrator settings. ``solver``: 'exponential' or 'scipy' (reference; ``method``, ``rtol``,
    ``atol_*``, ``max_step`` apply to it; thesis Sec. 5.3 used ode45, rtol 1e-5, atol 1e-8).
    ``checkpoint_dir``: the exponential solver saves a checkpoint there after every chunk, ``resume``
    continues from it (:mod:`.checkpoint`).
    ``exponential``: settings of the exponential solver. Whether a node out of contact carries force is the
    contact's own property (``ContactLine.unilateral``). ``on_contact_loss``: 'warn' (record
    and go on) or 'stop'."""

    stop_time: float = 0.3  # [s]
    sample_rate: float = 100e3  # output samples per second [Hz]
    method: str = "LSODA"
    rtol: float = 1e-7
    atol_displacement: float = 1e-13  # on modal displacements [m sqrt(kg)]
    atol_velocity: float = 1e-10  # on modal velocities [m/s sqrt(kg)]
    chunks: int = 200
    max_step: float = np.inf
    on_contact_loss: str = "warn"
    progress: bool = True
    solver: str = "exponential"
    exponential: StepperOptions = field(default_factory=StepperOptions)
    checkpoint_dir: str | None = None
    resume: bool = False

    def __post_init__(self):
        check_positive("simulation.stop_time", self.stop_time, "s")
        check_positive("simulation.sample_rate", self.sample_rate, "Hz")
        SIMULATION_PARAMS.check_fields(self, ("solver", "method"))
        check_positive("simulation.rtol", self.rtol)
        check_positive("simulation.atol_displacement", self.atol_displacement)
        check_positive("simulation.atol_velocity", self.atol_velocity)
        SIMULATION_PARAMS.check("on_contact_loss", self.on_contact_loss)


@dataclass(frozen=True)
class _SolverParam(Param):
    """The ``solver`` choice; the kernel's former name "fast" is refused naming its new one."""

    def check(self, value, key=None):
        """``value`` validated (:meth:`Param.check`); "fast" refused with the new name.

        Parameters
        ----------
        value : any
            The value to check.
        key : str, optional
            The name in the error (default: :attr:`name`).

        Returns
        -------
        str
            The value.
        """
        if value == "fast":
            raise ParameterError(
                key or self.name,
                value,
                "must be one of 'exponential', 'scipy' (the compiled "
                "kernel formerly called 'fast' is now solver = \"exponential\")",
            )
        return super().check(value, key)


_O, _F = defaults_of(SimulationOptions), defaults_of(StepperOptions)
_GUARD = "scope guard where physics gives only a sign"
# the [simulation] keys of a scenario (defaults: SimulationOptions, and StepperOptions for the exponential
# solver's max_step, min_step, force_rtol = rtol, force_atol = atol)
SIMULATION_PARAMS = ParamTable(
    "simulation",
    (
        Param(
            "stop_time",
            _O["stop_time"],
            "s",
            0.0,
            1e5,
            lo_open=True,
            sign="positive",
            doc="Simulated time",
            source="a day and more of simulated time",
        ),
        Param(
            "sample_rate",
            _O["sample_rate"],
            "Hz",
            0.0,
            1e9,
            lo_open=True,
            sign="positive",
            doc="Output samples per second",
            source=_GUARD,
        ),
        Param(
            "method",
            _O["method"],
            kind="choice",
            choices=("BDF", "Radau", "LSODA", "RK45", "DOP853"),
            doc="scipy solver: `LSODA`, `BDF`, `Radau` (analytic Jacobian) or `RK45`, `DOP853`; LSODA is 2-3x faster "
            "than BDF here with the same results to 1e-5",
        ),
        Param(
            "rtol",
            _O["rtol"],
            "-",
            1e-14,
            1.0,
            doc="Relative tolerance (solver = scipy; thesis Sec. 5.3 used 1e-5 with ode45)",
            source="below 1e-14 no integrator resolves a double",
        ),
        Param(
            "atol_displacement",
            _O["atol_displacement"],
            "-",
            0.0,
            1.0,
            lo_open=True,
            doc="Absolute tolerance on the modal displacements [m kg^0.5] (solver = scipy)",
            source=_GUARD,
        ),
        Param(
            "atol_velocity",
            _O["atol_velocity"],
            "-",
            0.0,
            1e3,
            lo_open=True,
            doc="Absolute tolerance on the modal velocities [m/s kg^0.5] (solver = scipy)",
            source=_GUARD,
        ),
        Param(
            "chunks",
            _O["chunks"],
            kind="int",
            lo=1,
            hi=MAX_CHUNKS,
            doc="Integration chunks (progress, checkpoints)",
            source=_GUARD,
        ),
        Param(
            "on_contact_loss",
            _O["on_contact_loss"],
            kind="choice",
            choices=("warn", "stop"),
            doc="On a loss of contact: record it and go on, or stop",
        ),
        Param(
            "initial_state",
            "rest",
            kind="choice",
            choices=("rest", "sliding"),
            doc='`"rest"`: static equilibrium under N with the disc at rest, zero velocities (Sec. 5.4.1); '
            '`"sliding"`: steady sliding equilibrium with a 1 um/s pin perturbation (no start-up transient)',
        ),
        _SolverParam(
            "solver",
            _O["solver"],
            kind="choice",
            choices=("exponential", "scipy"),
            doc='`"exponential"`: the compiled stepping kernel, an exponential integrator '
            '(docs/exponential_solver.md); `"scipy"`: the reference, scipy\'s solve_ivp with `method`, '
            "`rtol`, `atol_*`",
        ),
        Param(
            "max_step",
            _F["max_step"],
            "s",
            0.0,
            1.0,
            lo_open=True,
            doc="Exponential solver: largest internal step h0 (the largest divisor of the sample interval not "
            "above it)",
            source=_GUARD,
        ),
        Param(
            "min_step",
            _F["min_step"],
            "s",
            0.0,
            1.0,
            lo_open=True,
            doc="Exponential solver: the force-error control refines the step down to this (one node's sliding "
            "reversal then takes 1-2 steps); only where Newton fails does it go further, to h0 / 64",
            source=_GUARD,
        ),
        Param(
            "force_rtol",
            _F["rtol"],
            "-",
            0.0,
            1.0,
            lo_open=True,
            doc="Exponential solver: tolerance on the nodal forces per step",
            source=_GUARD,
        ),
        Param(
            "force_atol",
            _F["atol"],
            "N",
            0.0,
            1e6,
            lo_open=True,
            doc="Exponential solver: absolute force tolerance",
            source=_GUARD,
        ),
        Param(
            "checkpoint",
            False,
            kind="bool",
            doc="Exponential solver: keep a checkpoint in `<out>.checkpoint` "
            "beside the output folder after every chunk; an interrupted run continues with `brakesqueal run FILE "
            "--out DIR --resume`",
        ),
    ),
)


@dataclass
class SimulationResult:
    """Sampled states and derived channels of one run."""

    t: np.ndarray
    q: np.ndarray  # (samples, n)
    qd: np.ndarray
    channels: dict = field(default_factory=dict)
    nfev: int = 0
    njev: int = 0
    wall_time_s: float = 0.0
    interrupted: bool = False
    contact_lost: bool = False
    contact_lost_time: float | None = None
    separation_modelled: bool = False
    solver_stats: dict = field(default_factory=dict)


def derive_channels(system: PinOnDisc, t, q, qd, friction_scale: float = 1.0) -> dict:
    """The :data:`CHANNELS` of a run from its sampled states (forces by the contact's law,
    eqs. 5.3-5.5).

    Parameters
    ----------
    system : PinOnDisc
        The model that was run.
    t : numpy.ndarray
        Sample times [s], shape (samples,).
    q, qd : numpy.ndarray
        Modal displacements and velocities, shape (samples, n).
    friction_scale : float, optional
        Factor on the friction coefficient the run used.

    Returns
    -------
    dict
        Channel name -> array over the samples (units in :data:`CHANNELS`).
    """
    c = system.centre
    dn = q[:, : system.nd] @ system.phi_dn[c]
    vn = qd[:, : system.nd] @ system.phi_dn[c]
    vp_row = -system.Vt[c, system.nd :]  # the stator's tangential displacement at the node (Vt = [phi_dt, -v_p])
    qp, qpd = q[:, system.nd :], qd[:, system.nd :]
    delta, ddelta = q @ system.Wn.T, qd @ system.Wn.T
    om = np.array([system.drive.speed(tt) for tt in t])
    Pt, _, mu, vrel, _ = system.force_law.forces(om[:, None], delta, ddelta, q @ system.Vt.T, qd @ system.Vt.T)
    mu = friction_scale * mu
    P = system.kn * delta + system.cn * ddelta
    v0 = om[:, None] * system.radii[None, :]
    return {
        "time": t,
        "disc_normal_displacement": dn,
        "disc_normal_velocity": vn,
        "pin_tangential_displacement": qp @ vp_row,
        "pin_tangential_velocity": qpd @ vp_row,
        "disc_surface_speed": v0[:, c],
        "relative_velocity": vrel[:, c],
        "friction_coefficient": mu[:, c],
        "normal_force": Pt.sum(axis=1),
        "friction_force": (mu * Pt).sum(axis=1),
        "min_node_normal_force": P.min(axis=1),
        "nodes_in_contact": np.sum(Pt > 0, axis=1).astype(float),
    }
