"""Implicit coupling of the disc-pin-contact loop: one body step and one repeat per
communication step, the bodies' step compliance from fmi2GetDirectionalDerivative.

Over a communication step H the force inputs are linear (first-order hold: the FMI 2.0 input
derivatives, fmi2SetRealInputDerivatives) from f0 (at t) to f1 (at t + H). The modal bodies
are linear in their inputs, so every output z a body gives at t + H (the contact motions y,
the sampled channels, the modal state) is affine in the end forces:

    z1 = z_p + S (f1 - f_p),   S = d z1 / d f1                                  (1)

where z_p is the response to any force f_p. S is the step compliance that the disc and pin
FMUs give by fmi2GetDirectionalDerivative (parameters compliance_step = H, compliance_hold);
the master takes it column by column (one call per force input) and keeps it while H and
the disc speed are unchanged (a speed change beyond the disc's own frozen-model tolerance,
or a new H, takes it again). One communication step:

1. predictor: each body sets its inputs at t (one fmi2SetReal), saves its state
   (fmi2GetFMUstate), steps with the input derivatives of the last step still set, i.e. with
   the linearly extrapolated end forces f_p = f0 + H (f0 - f_-1) / H, and reads all its outputs
   z_p (one fmi2GetReal);
2. interface: Newton on R(f1) = f1 - g(y_p + S_y (f1 - f_p)) = 0 with the friction-interface
   FMU only (per evaluation one fmi2SetReal of motions and speed, one fmi2GetReal of forces and
   tangent), J = dg/dy from the tangent it reports (:meth:`FrictionInterfaceUnit.jacobian`),
   backtracking on |R|;
3. corrector: each body is rolled back (fmi2SetFMUstate: state and inputs at t), the input
   derivatives (f1 - f0) / H set and the step repeated; its outputs are (1), exactly (the
   FMUs' state is then the one of a step with f1), so they are not read again.

With the first-order hold this is the trapezoidal rule on the coupling (A-stable, second
order); the bodies themselves step exactly. ``hold = "zoh"`` holds f1 over the step
(backward-Euler-like; compliance_hold = zero_order; one more fmi2SetReal for the held value).
Where the bodies are not time-invariant over the step (mistuned disc: the compliance turns
with the disc; speed ramps), ``verify`` reads the corrected outputs back and iterates while
they differ from (1). Near stick the friction slope changes sign within dV ~ 1e-3 and the pin
tip's local time constant falls to ~0.1-1 us: a step whose interface equation has no solution
within ``accept`` is rolled back and redone as ``split`` sub-steps (recursively, down to
H / split**max_depth).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import NumericalError
from .metadata import choice_code

__all__ = ["Body", "StepReport", "ImplicitCoupling"]

# the disc's frozen model is rebuilt when the speed moves by more than this [rad/s]
# (brakesqueal.components.blocks.DiscUnit._SPEED_TOL): its compliance is taken again then
SPEED_TOLERANCE = 0.005


@dataclass
class StepReport:
    iterations: int  # body steps taken (predictor + correctors) or 1 for the explicit methods
    residual: float  # max |f1 - g(y1)| / max(|f0|, 1 N) after the step (nan: explicit)


@dataclass
class Body:
    """Ports of one modal body FMU: ``u`` its inputs (the forces first, then ``extra``:
    disc speed, acceleration, angle and probe points; pin static load), ``df`` the force
    input derivatives, ``y`` the contact motions, ``z`` the contact motions then the sampled
    outputs; ``forces`` its part of the interface force vector."""

    fmu: object
    u: object
    df: object
    y: object
    z: object
    forces: slice
    state: object = None
    rate: np.ndarray = field(default=None)  # the input derivatives the FMU holds [N/s]

    def set_inputs(self, f: np.ndarray, extra) -> None:
        self.u.set(np.concatenate([f[self.forces], extra]))

    def set_rate(self, rate: np.ndarray) -> None:
        self.df.set(rate)
        self.rate = rate.copy()


class ImplicitCoupling:
    """The implicit method on the bodies ``disc``, ``pin`` and the contact ports
    (``contact_in``: motions then speed; ``contact_out``, ``contact_out_z``: forces, tangent
    (mu, friction damping) and, in the latter, the sampled channels)."""

    def __init__(self, disc: Body, pin: Body, contact, contact_in, contact_out, contact_out_z, unit,
                 hold: str = "foh", tolerance: float = 1e-8, max_iterations: int = 6, verify: bool = False):
        self.bodies = (disc, pin)
        self.contact, self.c_in, self.c_out, self.c_out_z = contact, contact_in, contact_out, contact_out_z
        self.unit = unit
        self.hold, self.tolerance, self.max_iterations, self.verify = hold, tolerance, max_iterations, verify
        self.nf = sum(b.forces.stop - b.forces.start for b in self.bodies)
        self.ny = disc.y.n
        self.accept = 1e-6  # relative interface residual accepted without splitting the step
        self.split = 4
        self.max_depth = 3
        self.substeps = 0
        self.newton_iterations = 5  # then the step is split
        self.refreshes = 0  # compliances taken (one fmi2GetDirectionalDerivative per force input each)
        self._S: dict = {}
        self._speed_S: dict = {}
        for b in self.bodies:
            b.rate = np.zeros(b.df.n)

    # compliance ------------------------------------------------------------------------
    def compliance(self, h: float, speed: float) -> list:
        """[S_disc, S_pin]: d z(t + h) / d f1 of each body by fmi2GetDirectionalDerivative,
        kept while h and the disc speed (within SPEED_TOLERANCE) are unchanged."""
        S = self._S.get(h)
        if S is not None and abs(self._speed_S[h] - speed) <= SPEED_TOLERANCE:
            return S
        hold = choice_code("InputHold", "first_order" if self.hold == "foh" else "zero_order")
        S = []
        for b in self.bodies:
            b.fmu.set_parameters({"compliance_step": h, "compliance_hold": hold})
            known = b.df.vrs
            S.append(np.column_stack([b.fmu.directional_derivative(b.z.vrs, [vr], [1.0]) for vr in known]))
        self._S[h], self._speed_S[h] = S, speed
        self.refreshes += 1
        return S

    # interface -------------------------------------------------------------------------
    def evaluate(self, y: np.ndarray, speed: float, sample: bool):
        """(g, J, channels) of the friction interface at motions y and disc speed."""
        self.c_in.set(np.append(y, speed))
        out = (self.c_out_z if sample else self.c_out).get()
        nf, nc = self.nf, self.nf // 4
        g = out[:nf]
        if not np.all(np.isfinite(g)):
            raise NumericalError("contact forces are not finite (the coupling diverged)")
        J = self.unit.jacobian(out[nf:nf + nc], out[nf + nc:nf + 2 * nc], y)
        return g, J, out[nf + 2 * nc:]

    def _solve(self, f_p, y_p, S_y, speed, scale, sample):
        """Newton with backtracking on |R|_2 for R(f1) = f1 - g(y_p + S_y (f1 - f_p)) from
        f_p (at most ``newton_iterations``); returns (f1, g(f1), channels, relative residual)."""
        identity = np.eye(f_p.size)

        def fun(f1):
            g, J, ch = self.evaluate(y_p + S_y @ (f1 - f_p), speed, sample)
            return f1 - g, identity - J @ S_y, g, ch

        f1 = f_p
        R, M, g, ch = fun(f1)
        norm = float(np.linalg.norm(R))
        last_at_f1 = True
        for _ in range(self.newton_iterations):
            if float(np.max(np.abs(R))) / scale <= self.tolerance:
                break
            d = np.linalg.solve(M, R)
            lam = 1.0
            while True:
                trial = fun(f1 - lam * d)
                n_t = float(np.linalg.norm(trial[0]))
                if n_t < (1.0 - 1e-4 * lam) * norm or lam <= 0.25:
                    break
                lam *= 0.5
            if n_t >= norm:
                last_at_f1 = False
                break
            f1, (R, M, g, ch), norm = f1 - lam * d, trial, n_t
            last_at_f1 = True
        if sample and not last_at_f1:  # the channels of the accepted forces
            g, _, ch = self.evaluate(y_p + S_y @ (f1 - f_p), speed, sample)
            R = f1 - g
        return f1, g, ch, float(np.max(np.abs(R))) / scale

    # one step --------------------------------------------------------------------------
    def step(self, t: float, h: float, f0: np.ndarray, extra, speed_end: float, sample: bool, depth: int = 0):
        """Advance the loop over [t, t + h]; ``extra(tau)`` gives (disc extra inputs, pin extra
        inputs) at t + tau. Returns (g(y1), [z_disc, z_pin] at t + h, contact channels,
        report)."""
        disc, pin = self.bodies
        ex = extra(0.0)
        S = self.compliance(h, float(ex[0][0]))
        f_p = np.empty(self.nf)
        z_p = []
        for b, e in zip(self.bodies, ex):
            b.set_inputs(f0, e)  # zoh: held at f0 (the rates stay 0); foh: the last step's rates
            f_p[b.forces] = f0[b.forces] + (0.0 if self.hold == "zoh" else h * b.rate)
            b.state = b.fmu.get_state(b.state)
            b.fmu.step(t, h)
            z_p.append((b.z if sample else b.y).get())
        scale = max(float(np.max(np.abs(f0))), 1.0)
        iterations = 1
        for _ in range(self.max_iterations):
            y_p = np.concatenate([z[:self.ny] for z in z_p])
            S_y = np.zeros((y_p.size, self.nf))
            S_y[:self.ny, disc.forces] = S[0][:self.ny]
            S_y[self.ny:, pin.forces] = S[1][:self.ny]
            f1, g, ch, res = self._solve(f_p, y_p, S_y, speed_end, scale, sample)
            if res > self.accept and depth < self.max_depth:
                return self._split(t, h, f0, extra, speed_end, sample, depth)
            z1 = []
            for b, z, Sb in zip(self.bodies, z_p, S):
                b.fmu.set_state(b.state)
                if self.hold == "zoh":
                    b.u.set(np.concatenate([f1[b.forces], b.u.values()[b.forces.stop - b.forces.start:]]))
                else:
                    b.set_rate((f1[b.forces] - f0[b.forces]) / h)
                b.fmu.step(t, h)
                z1.append(z + (Sb if sample else Sb[:self.ny]) @ (f1[b.forces] - f_p[b.forces]))
            iterations += 1
            if not self.verify:
                break
            read = [(b.z if sample else b.y).get() for b in self.bodies]
            worst = max(float(np.max(np.abs(r - z)) / max(float(np.max(np.abs(r))), 1e-300)) for r, z in zip(read, z1))
            z1 = read
            if worst <= 1e-9:
                break
            f_p, z_p = f1.copy(), read  # not exactly linear over the step (mistuned disc): iterate
        return g, z1, ch, StepReport(iterations, res)

    def _split(self, t, h, f0, extra, speed_end, sample, depth):
        """Roll back and redo the step as ``split`` sub-steps."""
        for b in self.bodies:
            b.fmu.set_state(b.state)
        hs = h / self.split
        f, its, worst = f0, 0, 0.0
        for j in range(self.split):
            last = j == self.split - 1
            end = speed_end if last else float(extra((j + 1) * hs)[0][0])
            f, z, ch, r = self.step(t + j * hs, hs, f, lambda tau, o=j * hs: extra(o + tau), end, sample and last,
                                    depth + 1)
            its += r.iterations
            worst = max(worst, r.residual)
        self.substeps += self.split
        return f, z, ch, StepReport(its, worst)
