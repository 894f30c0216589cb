"""The fmpy co-simulation master: the five FMUs of a scenario under one coupling method.

Start (as the monolithic reference, Sec. 5.4.1): the static equilibrium under the load N
with the disc at rest, computed from the FMUs' own linearizations (:mod:`.linearize`) and
handed to the disc and pin FMUs as their initial modal state (parameters q0, dq0). From
t = 0 the drive turns the disc. Each communication step: the drive's speed, acceleration
and angle at t go to the disc (the disc FMU ramps the speed with the acceleration over the
step), the loop disc-pin-contact advances by the chosen method (:mod:`.coupling`), the
vibrometers' beams at t + H go to the disc's probe points and the measured velocities are
read back. Results are sampled on the scenario's sample grid (a multiple of H).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..assembly.fast import progress_bar
from ..assembly.monolithic import CHANNELS
from ..components.blocks import FrictionInterfaceUnit
from ..errors import NumericalError, ParameterError, check_choice, check_positive
from ..scenario import Scenario
from .build import build_fmus
from .coupling import METHODS, Loop
from .fmu import FmuInstance
from .linearize import linear_model_from_fmus, static_state
from .system import FmuSystem, pin_on_disc_system

__all__ = ["CosimOptions", "CosimResult", "cosimulate"]

_NODE_KINDS = {"disc_y": ("w", "dw", "v", "dv"), "pin_y": ("u_x", "du_x", "u_y", "du_y")}


@dataclass(frozen=True)
class CosimOptions:
    """Master settings: coupling ``method`` (jacobi, gauss_seidel, implicit), communication
    step [s], ``hold`` of the implicit method ('foh' linear inputs, 'zoh' end value held),
    Newton ``tolerance`` on max |f1 - g(y1)| / max |f| and iteration limit."""

    method: str = "implicit"
    step: float = 5e-6  # [s]
    stop_time: float | None = None  # [s]; None: the scenario's
    hold: str = "foh"
    tolerance: float = 1e-8
    max_iterations: int = 6
    with_ldv: bool = True
    progress: bool = True
    fmu_dir: str | None = None  # None: build.default_fmu_dir()
    max_force: float = 1e6  # [N] total normal force above which the run is declared diverged

    def __post_init__(self):
        check_choice("cosim.method", self.method, METHODS)
        check_positive("cosim.step", self.step, "s")
        check_choice("cosim.hold", self.hold, ("foh", "zoh"))
        check_positive("cosim.tolerance", self.tolerance)
        if self.stop_time is not None:
            check_positive("cosim.stop_time", self.stop_time, "s")


@dataclass
class CosimResult:
    """Sampled channels (CHANNELS names), modal coordinates, LDV signals and statistics."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    channels: dict
    ldv: dict = field(default_factory=dict)
    residual: np.ndarray = field(default_factory=lambda: np.zeros(0))  # per step
    iterations: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    fmu_calls: dict = field(default_factory=dict)
    fmu_steps: dict = field(default_factory=dict)
    wall_time_s: float = 0.0
    interrupted: bool = False
    diverged: str = ""  # why the run stopped on numerical trouble ("" if it did not)
    failure_time: float | None = None  # [s] end of the communication step that went wrong
    state_norm: float | None = None  # norm of the modal state [q, q'] at the last good sample
    contact_lost: bool = False
    contact_lost_time: float | None = None
    linear_model_frequency_hz: float = float("nan")
    linear_model_growth_rate: float = float("nan")
    n_disc: int = 0
    n_pin: int = 0
    substeps: int = 0  # extra sub-steps of the implicit method near stick
    nfev: int = 0
    njev: int = 0


def _names(prefix: str, kinds, nc: int) -> list[str]:
    return [f"{prefix}{k}[{h}]" for k in kinds for h in range(nc)]


class _Master:
    def __init__(self, system: FmuSystem, paths: dict, options: CosimOptions, nc: int):
        self.system, self.options, self.nc = system, options, nc
        self.inst = {}
        try:
            for inst in system.instances:
                if inst.model == "LaserVibrometer" and not options.with_ldv:
                    continue
                self.inst[inst.name] = FmuInstance(paths[inst.model], inst.name)
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        for fmu in self.inst.values():
            fmu.close()
        self.inst = {}

    def initialise(self, x0: np.ndarray, nd: int, npin: int) -> None:
        i = self.inst
        for inst in self.system.instances:
            if inst.name in i:
                i[inst.name].setup(0.0)
                i[inst.name].set_parameters(inst.parameters)
        q0 = {"disc": (x0[:nd], x0[nd:2 * nd]), "pin": (x0[2 * nd:2 * nd + npin], x0[2 * nd + npin:])}
        for name, (q, qd) in q0.items():
            i[name].set_parameters({**{f"q0[{k}]": v for k, v in enumerate(q)},
                                    **{f"dq0[{k}]": v for k, v in enumerate(qd)}})
        for fmu in i.values():
            fmu.enter_initialization()
        for fmu in i.values():
            fmu.exit_initialization()

    def ports(self):
        i, nc = self.inst, self.nc
        d = {"fmu": i["disc"], "f": i["disc"].port(_names("", ("f_n", "f_t"), nc)),
             "df": i["disc"].derivative_port(_names("", ("f_n", "f_t"), nc)),
             "y": i["disc"].port(_names("", _NODE_KINDS["disc_y"], nc)),
             "drive": i["disc"].port(["speed", "acceleration", "angle"])}
        p = {"fmu": i["pin"], "f": i["pin"].port(_names("", ("f_x", "f_y"), nc)),
             "df": i["pin"].derivative_port(_names("", ("f_x", "f_y"), nc)),
             "y": i["pin"].port(_names("", _NODE_KINDS["pin_y"], nc)), "load": i["pin"].port(["static_load"])}
        c = {"fmu": i["contact"],
             "in": i["contact"].port(_names("disc.", _NODE_KINDS["disc_y"], nc) + _names("pin.", _NODE_KINDS["pin_y"],
                                                                                         nc)),
             "f": i["contact"].port(_names("", ("f_n", "f_t", "f_x", "f_y"), nc)),
             "tangent": i["contact"].port(_names("", ("mu", "friction_damping"), nc)),
             "speed": i["contact"].port(["speed"]),
             "channels": i["contact"].port(["normal_force", "friction_force", "friction_coefficient",
                                            "relative_velocity", "disc_surface_speed", "min_node_normal_force",
                                            "nodes_in_contact"])}
        return d, p, c


def cosimulate(scenario: Scenario, options: CosimOptions = CosimOptions()) -> CosimResult:
    """Co-simulate ``scenario`` through the FMUs (built into ``options.fmu_dir`` if stale)."""
    sc = scenario
    stop = sc.simulation.stop_time if options.stop_time is None else options.stop_time
    h = options.step
    every = sc.simulation.sample_rate * h
    stride = int(round(1.0 / every)) if every < 1 else 1
    if every < 1 and not math.isclose(stride * every, 1.0, rel_tol=1e-9):
        raise ParameterError("cosim.step", h, f"must divide the sample interval 1/{sc.simulation.sample_rate:g} s")
    n_steps = int(round(stop / h))
    paths = build_fmus(options.fmu_dir)
    system = pin_on_disc_system(sc, with_ldv=options.with_ldv)
    built = sc.build_system()
    drive = built.drive
    lin = linear_model_from_fmus(system, paths, drive.speed(0.0))
    lam = np.linalg.eigvals(lin.A)
    top = lam[np.argmax(lam.real)]
    nd, npin = built.nd, built.np_
    if sc.simulation.initial_state == "rest":
        x0 = static_state(linear_model_from_fmus(system, paths, 0.0), sc.load.static_load)
    else:
        x0 = _sliding_state(lin, sc, nd, npin)
    m = _Master(system, paths, options, sc.contact.nodes)
    try:
        m.initialise(x0, nd, npin)
        result = _run(m, built, options, n_steps, stride, nd, npin)
    finally:
        m.close()
    result.linear_model_frequency_hz = float(abs(top.imag) / (2 * np.pi))
    result.linear_model_growth_rate = float(top.real)
    return result


def _sliding_state(lin, sc: Scenario, nd: int, npin: int, perturbation: float = 1e-6) -> np.ndarray:
    """Steady sliding equilibrium (friction mu(V = 1) acting) plus a pin-tip velocity
    ``perturbation`` [m/s] in the sliding direction at the contact centre, as
    :meth:`PinOnDisc.sliding_initial_state`, from the FMUs' linear model."""
    x = static_state(lin, sc.load.static_load)
    c = sc.contact.nodes // 2
    a = math.radians(sc.contact.inclination_deg)
    rows = [lin.outputs.index(f"pin.du_x[{c}]"), lin.outputs.index(f"pin.du_y[{c}]")]
    row = (math.sin(a) * lin.C[rows[0]] + math.cos(a) * lin.C[rows[1]])[2 * nd + npin:]
    x[2 * nd + npin:] = perturbation * row / (row @ row)
    return x


def _run(m: _Master, built, options: CosimOptions, n_steps: int, stride: int, nd: int, npin: int) -> CosimResult:
    """The communication steps from t = 0 to n_steps H, sampled every ``stride`` steps."""
    h = options.step
    d, p, c = m.ports()
    unit = FrictionInterfaceUnit(built.contact, built.pin.depth)
    loop = Loop(d, p, c, unit, options.hold, options.tolerance, options.max_iterations)
    i = m.inst
    drive_out = i["drive"].port(["speed", "acceleration", "angle", "load"])
    rec = _Recorder(i, c["channels"], nd, npin, n_steps // stride + 1)
    residual = np.full(n_steps, np.nan)
    iters = np.zeros(n_steps, int)
    lost_time = None
    diverged = ""
    interrupted = False
    dr = drive_out.get()
    d["drive"].set(dr[:3])
    p["load"].set([dr[3]])
    c["speed"].set([dr[0]])
    y = loop.outputs()
    f = loop.evaluate(y)
    f_prev = None
    row = 0
    rec.sample(0, 0.0)
    bar = progress_bar(options.progress, f"cosim {options.method} H={options.step:g}", n_steps, h)
    done = 0
    start = time.perf_counter()
    t = 0.0
    try:
        for k in range(n_steps):
            t = k * h
            dr = drive_out.get()
            d["drive"].set(dr[:3])
            p["load"].set([dr[3]])
            i["drive"].step(t, h)
            speed_end = drive_out.get()[0]
            for nm in rec.ldvs:
                i[nm].step(t, h)
            f1, y, rep = _couple(loop, options.method, t, h, f, y, dr, speed_end, f_prev)
            i["contact"].step(t, h)
            f_prev, f = f, f1
            residual[k], iters[k] = rep.residual, rep.iterations
            if not (np.all(np.isfinite(f1)) and np.all(np.isfinite(y))):
                diverged = (f"non-finite interface forces or motions after the step to t = {(k + 1) * h:.6g} s: "
                            f"the co-simulation diverged ({options.method}, H = {h:g} s)")
                break
            if (k + 1) % stride == 0:
                rec.sample(row + 1, (k + 1) * h)
                bad = rec.trouble(row + 1, options.max_force)
                if bad:
                    diverged = (f"{bad} at t = {(k + 1) * h:.6g} s: the coupling diverged "
                                f"({options.method}, H = {h:g} s)")
                    break
                row += 1
                if lost_time is None and rec.rec[row, 10] < 0:
                    lost_time = (k + 1) * h
            done = k + 1
            if bar is not None and done % 200 == 0:
                bar.update(200)
    except KeyboardInterrupt:
        interrupted = True
    except NumericalError as exc:
        diverged = f"{exc} (at t = {t:.6g} s, {options.method}, H = {h:g} s)"
    finally:
        if bar is not None:
            bar.update(done - bar.n)  # the steps since the last update: a whole run ends at 100 %
            bar.close()
    wall = time.perf_counter() - start
    t_, q_, qd_, channels, ldv = rec.arrays(row + 1)  # the samples up to the last good one
    fail_t = (k + 1) * h if diverged else None
    norm = float(np.linalg.norm(rec.Q[row])) if diverged else None
    return CosimResult(t_, q_, qd_, channels, ldv, residual[:k + 1], iters[:k + 1],
                       {nm: f.calls for nm, f in i.items()}, {nm: f.steps for nm, f in i.items()}, wall, interrupted,
                       diverged, fail_t, norm, lost_time is not None, lost_time, n_disc=nd, n_pin=npin,
                       substeps=loop.substeps)


def _couple(loop: Loop, method: str, t: float, h: float, f, y, dr, speed_end: float, f_prev):
    """One step of the disc-pin-contact loop by ``method``; returns (f1, y1, report)."""
    if method == "jacobi":
        return loop.jacobi(t, h, f, y, speed_end)
    if method == "gauss_seidel":
        return loop.gauss_seidel(t, h, f, y, speed_end)
    sp, acc, ang = dr[:3]
    return loop.implicit_adaptive(
        t, h, f, y, lambda tau, sp=sp, acc=acc, ang=ang: (sp + acc * tau, acc,
                                                           ang + sp * tau + 0.5 * acc * tau * tau), f_prev)


#: the columns of :class:`_Recorder` ``rec``: time, then the disc, pin and contact channels read
_SAMPLED = ("time", "disc_normal_displacement", "disc_normal_velocity", "pin_tangential_displacement",
            "pin_tangential_velocity", "normal_force", "friction_force", "friction_coefficient",
            "relative_velocity", "disc_surface_speed", "min_node_normal_force", "nodes_in_contact")


class _Recorder:
    """The sampled channels (``rec``, columns :data:`_SAMPLED`), modal coordinates (``Q``:
    disc q, dq, pin q, dq) and vibrometer signals (``L``) of a run; at each sample the
    vibrometers' beams go to the disc's probe points and the measured velocities are read."""

    def __init__(self, inst: dict, contact_channels, nd: int, npin: int, n_samples: int):
        i = inst
        self.contact_channels = contact_channels
        self.disc_ch = i["disc"].port(["disc_normal_displacement", "disc_normal_velocity"])
        self.pin_ch = i["pin"].port(["pin_tangential_displacement", "pin_tangential_velocity"])
        self.modal = (i["disc"].port([f"q[{k}]" for k in range(nd)] + [f"dq[{k}]" for k in range(nd)]),
                      i["pin"].port([f"q[{k}]" for k in range(npin)] + [f"dq[{k}]" for k in range(npin)]))
        self.ldvs = [nm for nm in ("ldv_circular", "ldv_line") if nm in i]
        self.beams = [i[nm].port(["beam_radius", "beam_angle"]) for nm in self.ldvs]
        self.probes_in = [i["disc"].port([f"probe_radius[{k}]", f"probe_angle[{k}]"]) for k in range(len(self.ldvs))]
        self.probe_v = [i["disc"].port([f"probe_velocity[{k}]"]) for k in range(len(self.ldvs))]
        self.ldv_in = [i[nm].port(["surface_velocity"]) for nm in self.ldvs]
        self.ldv_out = [i[nm].port(["measured_velocity"]) for nm in self.ldvs]
        self.nd, self.npin = nd, npin
        self.rec = np.zeros((n_samples, len(_SAMPLED)))
        self.Q = np.zeros((n_samples, 2 * (nd + npin)))
        self.L = np.zeros((n_samples, len(self.ldvs)))

    def sample(self, row: int, t: float) -> None:
        for k, (b, pi, pv, li, lo) in enumerate(zip(self.beams, self.probes_in, self.probe_v, self.ldv_in,
                                                     self.ldv_out)):
            pi.set(b.get())
            li.set(pv.get())
            self.L[row, k] = lo.get()[0]
        self.rec[row] = [t, *self.disc_ch.get(), *self.pin_ch.get(), *self.contact_channels.get()]
        self.Q[row] = np.concatenate([self.modal[0].get(), self.modal[1].get()])

    def trouble(self, row: int, max_force: float) -> str:
        """Why sample ``row`` is not good data ("" if it is): a non-finite channel or modal
        coordinate, or a total normal force above ``max_force`` [N]."""
        if not (np.all(np.isfinite(self.rec[row])) and np.all(np.isfinite(self.Q[row]))):
            return "non-finite sampled channels or modal state"
        pn = self.rec[row, 5]
        return f"total normal force {pn:.4g} N" if abs(pn) > max_force else ""

    def arrays(self, rows: int):
        """(t, q, qd, channels, ldv signals) of the first ``rows`` samples."""
        nd, npin = self.nd, self.npin
        rec, Q, L = self.rec[:rows], self.Q[:rows], self.L[:rows]
        cols = dict(zip(_SAMPLED, rec.T))
        channels = {n: np.asarray(cols[n]) for n in CHANNELS}
        qd_ = np.concatenate([Q[:, nd:2 * nd], Q[:, 2 * nd + npin:]], axis=1)
        q_ = np.concatenate([Q[:, :nd], Q[:, 2 * nd:2 * nd + npin]], axis=1)
        return rec[:, 0], q_, qd_, channels, {nm: L[:, j] for j, nm in enumerate(self.ldvs)}
