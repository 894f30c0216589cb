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

from ..assembly.exponential_run import progress_bar
from ..components.drive import SpeedProfile
from ..components.fmu_units import FrictionInterfaceUnit
from ..errors import NumericalError, ParameterError, check_choice, check_positive
from ..scenario import Scenario
from .build import build_fmus
from .coupling import METHODS, ExplicitLoop
from .fmu import FmuInstance
from .implicit import Body, ImplicitCoupling
from .linearize import linear_model_from_fmus, static_state
from .stepping import CONTACT_SAMPLED, DISC_SAMPLED, PIN_SAMPLED, DriveClock, Recorder, sample_stride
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
    # implicit: read the bodies' outputs back after the corrector and iterate while they differ from
    # the compliance's prediction; None: where the bodies are not time-invariant (mistuned disc, speed
    # not constant)
    verify: bool | None = None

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
    steps: int = 0  # communication steps done
    loop_calls: int = 0  # FMU calls of the stepping loop (all FMUs; set-up and initialization not counted)
    cpu_time_s: float = 0.0  # CPU of the stepping loop, the in-process FMUs included
    compliance_refreshes: int = 0  # step compliances taken by directional derivatives (implicit)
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
        q0 = {"disc": (x0[:nd], x0[nd : 2 * nd]), "pin": (x0[2 * nd : 2 * nd + npin], x0[2 * nd + npin :])}
        for name, (q, qd) in q0.items():
            i[name].set_parameters(
                {**{f"q0[{k}]": v for k, v in enumerate(q)}, **{f"dq0[{k}]": v for k, v in enumerate(qd)}}
            )
        for fmu in i.values():
            fmu.enter_initialization()
        for fmu in i.values():
            fmu.exit_initialization()

    def bodies(self, nd: int, npin: int, n_ldv: int):
        """The disc and pin :class:`.implicit.Body` ports, the disc's probe-velocity port and the
        contact's (inputs: motions then speed; outputs: forces, tangent, sampled channels)."""
        i, nc = self.inst, self.nc
        probes = [f"probe_radius[{k}]" for k in range(n_ldv)] + [f"probe_angle[{k}]" for k in range(n_ldv)]
        ports = []
        for name, forces, kinds, extra, sampled, n in (
            (
                "disc",
                ("f_n", "f_t"),
                _NODE_KINDS["disc_y"],
                ["speed", "acceleration", "angle"] + probes,
                DISC_SAMPLED,
                nd,
            ),
            ("pin", ("f_x", "f_y"), _NODE_KINDS["pin_y"], ["static_load"], PIN_SAMPLED, npin),
        ):
            fmu, fn, yn = i[name], _names("", forces, nc), _names("", kinds, nc)
            modal = [f"q[{k}]" for k in range(n)] + [f"dq[{k}]" for k in range(n)]
            ports.append(
                (fmu, fmu.port(fn + extra), fmu.derivative_port(fn), fmu.port(yn), fmu.port(yn + list(sampled) + modal))
            )
        (d, p), nf = ports, 2 * nc
        disc = Body(*d, forces=slice(0, nf))
        pin = Body(*p, forces=slice(nf, 2 * nf))
        c = i["contact"]
        c_in = c.port(_names("disc.", _NODE_KINDS["disc_y"], nc) + _names("pin.", _NODE_KINDS["pin_y"], nc) + ["speed"])
        out = _names("", ("f_n", "f_t", "f_x", "f_y", "mu", "friction_damping"), nc)
        probe_v = i["disc"].port([f"probe_velocity[{k}]" for k in range(n_ldv)]) if n_ldv else None
        return disc, pin, probe_v, (c, c_in, c.port(out), c.port(out + list(CONTACT_SAMPLED)))


def cosimulate(scenario: Scenario, options: CosimOptions = CosimOptions()) -> CosimResult:
    """Co-simulate ``scenario`` through the FMUs (built into ``options.fmu_dir`` if stale).

    Parameters
    ----------
    scenario : Scenario
        The scenario (its disc, pin, contact, drive, load and simulation sections).
    options : CosimOptions
        Coupling method, communication step, stop time and the other master settings.

    Returns
    -------
    CosimResult
        Sampled channels, modal coordinates, vibrometer signals and the FMU call counts.
    """
    sc = scenario
    stop = sc.simulation.stop_time if options.stop_time is None else options.stop_time
    h = options.step
    stride = sample_stride(sc.simulation.sample_rate, h)
    if not stride:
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
        verify = options.verify
        if verify is None:
            verify = bool(sc.disc.mistuning) or not _constant_speed(drive, stop)
        result = _run(m, built, options, n_steps, stride, nd, npin, verify)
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
    row = (math.sin(a) * lin.C[rows[0]] + math.cos(a) * lin.C[rows[1]])[2 * nd + npin :]
    x[2 * nd + npin :] = perturbation * row / (row @ row)
    return x


def _constant_speed(drive, stop: float) -> bool:
    """True if the drive's speed is the same at 0, at ``stop`` and in between (sampled)."""
    t = np.linspace(0.0, stop, 65)
    return bool(np.all(np.array([drive.speed(x) for x in t]) == drive.speed(0.0)))


def _first_sample(coupling: ImplicitCoupling, explicit: ExplicitLoop, clock, rec, extra0) -> np.ndarray:
    """The bodies' outputs at t = 0 under zero interface forces, the interface forces they give
    (returned) and the first sample."""
    rec.aim(0.0)
    z0 = []
    for b, e in zip(coupling.bodies, extra0(0.0)):
        b.set_inputs(np.zeros(coupling.nf), e)
        z0.append(b.z.get())
    ny = coupling.ny
    f, _, ch = coupling.evaluate(np.concatenate([z0[0][:ny], z0[1][:ny]]), clock.at(0.0)[0], True)
    explicit.y_pin = z0[1][:ny].copy()
    rec.sample(0, 0.0, z0[0], z0[1], ch)
    return f


def _trouble(f1, z, ch, rec, row: int, sample: bool, t1: float, options: CosimOptions) -> str:
    """'' if the step to ``t1`` is sound (and, on a sample step, the sample recorded at row + 1),
    else why the run diverged: non-finite forces or motions, or a recorded sample out of bounds."""
    where = f"({options.method}, H = {options.step:g} s)"
    if not (np.all(np.isfinite(f1)) and all(np.all(np.isfinite(x)) for x in z)):
        return (
            f"non-finite interface forces or motions after the step to t = {t1:.6g} s: the co-simulation "
            f"diverged {where}"
        )
    if sample:
        rec.sample(row + 1, t1, z[0], z[1], ch)
        bad = rec.trouble(row + 1, options.max_force)
        if bad:
            return f"{bad} at t = {t1:.6g} s: the coupling diverged {where}"
    return ""


def _run(
    m: _Master, built, options: CosimOptions, n_steps: int, stride: int, nd: int, npin: int, verify: bool
) -> CosimResult:
    """The communication steps from t = 0 to n_steps H, sampled every ``stride`` steps."""
    h = options.step
    i = m.inst
    n_ldv = len([nm for nm in ("ldv_circular", "ldv_line") if nm in i])
    disc, pin, probe_v, (contact, c_in, c_out, c_out_z) = m.bodies(nd, npin, n_ldv)
    unit = FrictionInterfaceUnit(built.contact, built.pin.depth)
    coupling = ImplicitCoupling(
        disc, pin, contact, c_in, c_out, c_out_z, unit, options.hold, options.tolerance, options.max_iterations, verify
    )
    explicit = ExplicitLoop(coupling)
    breaks = built.drive.times if isinstance(built.drive, SpeedProfile) else ()
    clock = DriveClock(i["drive"], i["drive"].port(["speed", "acceleration", "angle", "load"]), h, n_steps, breaks)
    rec = Recorder(i, probe_v, disc.y.n, nd, npin, n_steps // stride + 1)
    loop = _Loop(coupling, explicit, clock, rec, contact, options, n_steps, stride, n_ldv)
    calls0 = sum(fmu.calls for fmu in i.values())
    start, cpu = time.perf_counter(), time.process_time()
    loop.run()
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    row, k, diverged = loop.row, loop.k, loop.diverged
    t_, q_, qd_, channels, ldv = rec.arrays(row + 1)  # the samples up to the last good one
    fail_t = (k + 1) * h if diverged else None
    norm = float(np.linalg.norm(rec.Q[row])) if diverged else None
    calls = {nm: fmu.calls for nm, fmu in i.items()}
    return CosimResult(
        t_,
        q_,
        qd_,
        channels,
        ldv,
        loop.residual[: k + 1],
        loop.iters[: k + 1],
        calls,
        {nm: fmu.steps for nm, fmu in i.items()},
        wall,
        loop.interrupted,
        diverged,
        fail_t,
        norm,
        loop.lost_time is not None,
        loop.lost_time,
        n_disc=nd,
        n_pin=npin,
        substeps=coupling.substeps + explicit.substeps,
        cpu_time_s=cpu,
        loop_calls=int(sum(calls.values())) - calls0,
        steps=loop.done,
        compliance_refreshes=coupling.refreshes,
    )


class _Loop:
    """The stepping loop of :func:`_run`: its state (last good sample ``row``, step ``k``, steps
    ``done``, residuals, why it stopped) after :meth:`run`."""

    def __init__(
        self, coupling, explicit, clock, rec, contact, options: CosimOptions, n_steps: int, stride: int, n_ldv: int
    ):
        self.coupling, self.explicit, self.clock, self.rec, self.contact = coupling, explicit, clock, rec, contact
        self.options, self.n_steps, self.stride, self.n_ldv = options, n_steps, stride, n_ldv
        self.residual = np.full(n_steps, np.nan)
        self.iters = np.zeros(n_steps, int)
        self.lost_time = None
        self.diverged = ""
        self.interrupted = False
        self.row = self.done = self.k = 0

    def extra(self, t0):
        """The bodies' other inputs at t0 + tau: (disc speed, acceleration, angle, probes), (load)."""

        def at(tau):
            sp, acc, ang, load = self.clock.at(t0 + tau)
            return np.concatenate([[sp, acc, ang], self.rec.probes]), np.array([load])

        return at

    def run(self) -> None:
        options, h, rec, clock = self.options, self.options.step, self.rec, self.clock
        f = _first_sample(self.coupling, self.explicit, clock, rec, self.extra(0.0))
        bar = progress_bar(options.progress, f"cosim {options.method} H={options.step:g}", self.n_steps, h)
        t_contact = t = 0.0
        try:
            for k in range(self.n_steps):
                self.k = k
                t = k * h
                clock.advance(k)
                sample = (k + 1) % self.stride == 0
                if sample and self.n_ldv:
                    rec.aim((k + 1) * h)
                f1, z, ch, rep = _couple(
                    self.coupling, self.explicit, options.method, t, h, f, self.extra(t), clock.at(t + h)[0], sample
                )
                if k + 1 == clock.k1:  # the interface (no state) on the drive's period
                    self.contact.step(t_contact, (k + 1) * h - t_contact)
                    t_contact = (k + 1) * h
                f = f1
                self.residual[k], self.iters[k] = rep.residual, rep.iterations
                self.diverged = _trouble(f1, z, ch, rec, self.row, sample, (k + 1) * h, options)
                if self.diverged:
                    break
                if sample:
                    self.row += 1
                    if self.lost_time is None and rec.rec[self.row, 10] < 0:
                        self.lost_time = (k + 1) * h
                self.done = k + 1
                if bar is not None and self.done % 200 == 0:
                    bar.update(200)
        except KeyboardInterrupt:
            self.interrupted = True
        except NumericalError as exc:
            self.diverged = f"{exc} (at t = {t:.6g} s, {options.method}, H = {h:g} s)"
        finally:
            if bar is not None:
                bar.update(self.done - bar.n)  # the steps since the last update: a whole run ends at 100 %
                bar.close()


def _couple(
    coupling: ImplicitCoupling,
    explicit: ExplicitLoop,
    method: str,
    t: float,
    h: float,
    f,
    extra,
    speed_end: float,
    sample: bool,
):
    """One step of the disc-pin-contact loop by ``method``; returns (f1, [z_disc, z_pin],
    contact channels, report)."""
    if method == "jacobi":
        return explicit.jacobi(t, h, f, extra, speed_end, sample)
    if method == "gauss_seidel":
        return explicit.gauss_seidel(t, h, f, extra, speed_end, sample)
    return coupling.step(t, h, f, extra, speed_end, sample)
