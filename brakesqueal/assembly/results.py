"""Options, result and output channels of a nonlinear run (both solvers).

``solver = "fast"`` (default): the compiled stepping kernel of :mod:`.stepper` (exact FOH
stepping of the linear modal part, implicit nodal contact and friction forces, unilateral
contact). ``solver = "scipy"``: the reference, scipy's ``solve_ivp`` on the ODE of
:meth:`PinOnDisc.rhs` with the analytic Jacobian.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import check_choice, check_positive
from .pin_on_disc import PinOnDisc
from .stepper import StepperOptions

__all__ = ["SimulationOptions", "SimulationResult", "CHANNELS", "derive_channels"]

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
    "min_node_normal_force": ("N", "Smallest nodal normal force of the spring-damper law (negative: "
                                   "tension, or a node out of contact)"),
    "nodes_in_contact": ("-", "Number of contact nodes carrying force"),
}


@dataclass(frozen=True)
class SimulationOptions:
    """Integrator settings. ``solver``: 'fast' or 'scipy' (reference; ``method``, ``rtol``,
    ``atol_*``, ``max_step`` apply to it; thesis Sec. 5.3 used ode45, rtol 1e-5, atol 1e-8).
    ``checkpoint_dir``: the fast solver saves a checkpoint there after every chunk, ``resume``
    continues from it (:mod:`.checkpoint`).
    ``fast``: settings of the fast solver. Whether a node out of contact carries force is the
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
    solver: str = "fast"
    fast: StepperOptions = field(default_factory=StepperOptions)
    checkpoint_dir: str | None = None
    resume: bool = False

    def __post_init__(self):
        check_positive("simulation.stop_time", self.stop_time, "s")
        check_positive("simulation.sample_rate", self.sample_rate, "Hz")
        check_choice("simulation.solver", self.solver, ("fast", "scipy"))
        check_choice("simulation.method", self.method, ("BDF", "Radau", "LSODA", "RK45", "DOP853"))
        check_positive("simulation.rtol", self.rtol)
        check_positive("simulation.atol_displacement", self.atol_displacement)
        check_positive("simulation.atol_velocity", self.atol_velocity)
        check_choice("simulation.on_contact_loss", self.on_contact_loss, ("warn", "stop"))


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
    """The :data:`CHANNELS` of a run from its sampled states (forces by the contact's law)."""
    c = system.centre
    dn = q[:, :system.nd] @ system.phi_dn[c]
    vn = qd[:, :system.nd] @ system.phi_dn[c]
    a = system.contact.alpha
    vp_row = system.phi_px[c] * np.sin(a) + system.phi_py[c] * np.cos(a)
    qp, qpd = q[:, system.nd:], qd[:, system.nd:]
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
