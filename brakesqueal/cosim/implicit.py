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
   backtracking on |R|. Its first start needs no FMU call: the interface linearized at the
   last step's end, f = g0 + J0 (y_p + S_y (f - f_p) - y0) (in a step without stick-slip
   transition it is within the tolerance after 1-2 evaluations); where it fails, the forces
   that hold every node at stick, then the predictor's forces f_p, then the forces of a
   reverse slip (:meth:`ImplicitCoupling._start`);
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
# (brakesqueal.components.fmu_units.DiscUnit._SPEED_TOL): its compliance is taken again then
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

    def __init__(
        self,
        disc: Body,
        pin: Body,
        contact,
        contact_in,
        contact_out,
        contact_out_z,
        unit,
        hold: str = "foh",
        tolerance: float = 1e-8,
        max_iterations: int = 6,
        verify: bool = False,
    ):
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
        # per start, then the step is split (measured, default case at 20 us: 3, 5, 8 iterations
        # give 85, 42, 36 FMU calls a step)
        self.newton_iterations = 8
        self.fallback = False  # first-order hold: the zero-order hold for a step it cannot solve
        # Newton's starts in this order, the first within ``accept`` taken (:meth:`_start`)
        self.starts = ("linear", "sticking", "predictor", "reverse")
        self.reverse_slip = 0.1  # relative velocity of the "reverse" start, in units of -Omega r
        self.start_counts = dict.fromkeys(self.starts, 0)  # Newton runs per start
        self._lin = None  # (y, g, J) at the last accepted step's end
        self._last_mu = None
        self.refreshes = 0  # compliances taken (one fmi2GetDirectionalDerivative per force input each)
        self._S: dict = {}
        self._speed_S: dict = {}
        for b in self.bodies:
            b.rate = np.zeros(b.df.n)

    # compliance ------------------------------------------------------------------------
    def compliance(self, h: float, speed: float) -> dict:
        """{"foh": [S_disc, S_pin], "zoh": [...]}: d z(t + h) / d f1 of each body by
        fmi2GetDirectionalDerivative, with the forces linear from a fixed start value to f1
        (first-order hold) and held at f1 (zero-order hold); kept while h and the disc speed
        (within SPEED_TOLERANCE) are unchanged."""
        S = self._S.get(h)
        if S is not None and abs(self._speed_S[h] - speed) <= SPEED_TOLERANCE:
            return S
        S = {}
        for kind, hold in (("foh", "first_order"), ("zoh", "zero_order")):
            S[kind] = []
            for b in self.bodies:
                b.fmu.set_parameters({"compliance_step": h, "compliance_hold": choice_code("InputHold", hold)})
                S[kind].append(np.column_stack([b.fmu.directional_derivative(b.z.vrs, [vr], [1.0]) for vr in b.df.vrs]))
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
        self._last_mu = out[nf : nf + nc]
        J = self.unit.jacobian(out[nf : nf + nc], out[nf + nc : nf + 2 * nc], y)
        return g, J, out[nf + 2 * nc :]

    def _residual(self, c_y, M_y, speed, sample):
        """R(f1) = f1 - g(c_y + M_y f1) with its Jacobian I - J M_y, g, the channels and J."""
        identity = np.eye(M_y.shape[1])

        def fun(f1):
            g, J, ch = self.evaluate(c_y + M_y @ f1, speed, sample)
            return f1 - g, identity - J @ M_y, g, ch, J

        return fun

    def _newton(self, fun, f1, at, scale, sample):
        """Newton with backtracking on |R|_2 from f1 (``at``: fun(f1) if evaluated already; at
        most ``newton_iterations``); returns (f1, g(f1), channels, relative residual, J(f1))."""
        at = fun(f1) if at is None else at
        norm = float(np.linalg.norm(at[0]))
        last_at_f1 = True
        for _ in range(self.newton_iterations):
            if float(np.max(np.abs(at[0]))) / scale <= self.tolerance:
                break
            d = np.linalg.solve(at[1], at[0])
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
            f1, at, norm = f1 - lam * d, trial, n_t
            last_at_f1 = True
        if sample and not last_at_f1:  # the channels of the accepted forces
            at = fun(f1)
        R, _, g, ch, J = at
        return f1, g, ch, float(np.max(np.abs(R))) / scale, J

    def _affine(self, S: dict, kind: str, z_p: list, a: np.ndarray, b: np.ndarray, f0: np.ndarray, n: int):
        """[(c, M)] per body with z(f1) = c + M f1[body] for the corrector ``kind`` (foh: from
        f0 to f1; zoh: held at f1), from the outputs z_p (first n) of a step whose forces went
        from a to b: z = z_p + S0 (start' - a) + S1 (end' - b), S0 = S_zoh - S_foh."""
        out = []
        for body, z, S1, Z in zip(self.bodies, z_p, S["foh"], S["zoh"]):
            sl = body.forces
            S1, Z = S1[:n], Z[:n]
            S0 = Z - S1
            if kind == "foh":
                out.append((z[:n] + S0 @ (f0[sl] - a[sl]) - S1 @ b[sl], S1))
            else:
                out.append((z[:n] - S0 @ a[sl] - S1 @ b[sl], Z))
        return out

    def _interface(self, S, kind, z_p, a, b, f0, speed_end, scale, sample):
        """Solve the interface for corrector ``kind``: (f1, g, channels, residual, J). Newton
        from the starts :attr:`starts` in turn (:meth:`_start`); the first within ``accept``
        is taken, else the best."""
        disc, pin = self.bodies
        (cd, Md), (cp, Mp) = self._affine(S, kind, z_p, a, b, f0, self.ny)
        M_y = np.zeros((2 * self.ny, self.nf))
        M_y[: self.ny, disc.forces], M_y[self.ny :, pin.forces] = Md, Mp
        c_y = np.concatenate([cd, cp])
        fun = self._residual(c_y, M_y, speed_end, sample)
        at_b = [None]

        def predictor():  # fun(b) and the friction coefficients there, evaluated once
            if at_b[0] is None:
                at_b[0] = (fun(b), self._last_mu)
            return at_b[0]

        best = None
        for start in self.starts:
            f, at = self._start(start, b, c_y, M_y, speed_end, predictor)
            if f is None:
                continue
            self.start_counts[start] += 1
            out = self._newton(fun, f, at, scale, sample)
            if best is None or out[3] < best[3]:
                best = out
            if out[3] <= self.accept:
                break
        return best

    def _start(self, start, b, c_y, M_y, speed, predictor):
        """(forces, fun(forces) or None) of one Newton start; (None, None) if it has none:

        * ``linear``: the interface linearized at the last step's end (y0, g0 = g(y0), its
          tangent J0; no FMU call): f = g0 + J0 (c_y + M_y f - y0);
        * ``predictor``: the predictor's forces b (evaluated);
        * ``sticking`` / ``reverse``: the normal forces of g(b) and the friction forces that
          make every node's relative velocity zero / -``reverse_slip`` Omega r
          (:meth:`_sticking`): near stick the law's slope changes sign within dV ~ 1e-3 and
          Newton from a sliding start cycles across it."""
        if start == "linear":
            if self._lin is None:
                return None, None
            y0, g0, J0 = self._lin
            return np.linalg.solve(np.eye(self.nf) - J0 @ M_y, g0 + J0 @ (c_y - y0)), None
        at, mu = predictor()
        if start == "predictor":
            return b, at
        slip = 0.0 if start == "sticking" else -self.reverse_slip
        return self._sticking(at[2], mu, c_y, M_y, speed, slip), None

    def _sticking(self, g, mu, c_y, M_y, speed, slip=0.0):
        """Forces with the normal forces of g and the friction forces F that make every node's
        relative velocity Omega r + s' equal to ``slip`` Omega r (least squares: the pin face
        moves nearly as one), y = c_y + M_y f."""
        u = self.unit
        nc = self.nf // 4
        vel = np.concatenate([np.arange(k * 2 * nc + nc, (k + 1) * 2 * nc) for k in range(4)])
        P = -g[:nc]  # f_n = -P (FrictionInterfaceUnit.evaluate)
        base = g + u.Vb.T @ (mu * P)  # forces without friction (f = -Wb^T P - Vb^T (F + T); T = k_t s = 0 here)
        A = u.Vb @ M_y[vel] @ u.Vb.T
        rhs = (1.0 - slip) * speed * u.radii + u.Vb @ (c_y[vel] + M_y[vel] @ base)
        F = np.linalg.lstsq(A, rhs, rcond=1e-10)[0]
        return base - u.Vb.T @ F

    # one step --------------------------------------------------------------------------
    def step(self, t: float, h: float, f0: np.ndarray, extra, speed_end: float, sample: bool, depth: int = 0):
        """Advance the loop over [t, t + h]; ``extra(tau)`` gives (disc extra inputs, pin extra
        inputs) at t + tau. Returns (g(y1), [z_disc, z_pin] at t + h, contact channels,
        report). The first-order hold falls back to the zero-order hold for a step whose
        interface equation it cannot solve (near stick: the trapezoidal rule rings on the
        pin tip's stiff friction mode, the held force damps it); then the step is split."""
        ex = extra(0.0)
        S = self.compliance(h, float(ex[0][0]))
        b = np.empty(self.nf)
        z_p = []
        for body, e in zip(self.bodies, ex):
            body.set_inputs(f0, e)  # zoh: held at f0 (the rates stay 0); foh: the last step's rates
            b[body.forces] = f0[body.forces] + h * body.rate
            body.state = body.fmu.get_state(body.state)
            body.fmu.step(t, h)
            z_p.append((body.z if sample else body.y).get())
        a = f0.copy()
        scale = max(float(np.max(np.abs(f0))), 1.0)
        kinds = ("zoh",) if self.hold == "zoh" else ("foh", "zoh") if self.fallback else ("foh",)
        iterations = 1
        for _ in range(self.max_iterations):
            for kind in kinds:
                f1, g, ch, res, J = self._interface(S, kind, z_p, a, b, f0, speed_end, scale, sample)
                if res <= self.accept:
                    break
            if res > self.accept and depth < self.max_depth:
                return self._split(t, h, f0, extra, speed_end, sample, depth)
            n = self.bodies[0].z.n if sample else self.ny
            maps = self._affine(S, kind, z_p, a, b, f0, n)
            z1 = []
            for body, (c, M) in zip(self.bodies, maps):
                body.fmu.set_state(body.state)
                if kind == "zoh":
                    body.u.set(np.concatenate([f1[body.forces], body.u.values()[body.df.n :]]))
                    if np.any(body.rate):
                        body.set_rate(np.zeros(body.df.n))
                else:
                    body.set_rate((f1[body.forces] - f0[body.forces]) / h)
                body.fmu.step(t, h)
                z1.append(c + M @ f1[body.forces])
            iterations += 1
            if not self.verify:
                break
            read = [(body.z if sample else body.y).get() for body in self.bodies]
            worst = max(float(np.max(np.abs(r - z)) / max(float(np.max(np.abs(r))), 1e-300)) for r, z in zip(read, z1))
            z1 = read
            if worst <= 1e-9:
                break
            # not exactly linear over the step (mistuned disc): iterate from the step just taken
            z_p, a, b = read, (f0 if kind == "foh" else f1).copy(), f1.copy()
        self._lin = (np.concatenate([z[: self.ny] for z in z1]), g, J)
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
            f, z, ch, r = self.step(
                t + j * hs, hs, f, lambda tau, o=j * hs: extra(o + tau), end, sample and last, depth + 1
            )
            its += r.iterations
            worst = max(worst, r.residual)
        self.substeps += self.split
        return f, z, ch, StepReport(its, worst)
