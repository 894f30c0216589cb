"""Coupling methods of the co-simulation master for the stiff contact loop.

The loop: disc and pin (modal FMUs with states) feed their nodal motions y = [y_d, y_p]
to the friction interface (no state, direct feedthrough), whose nodal forces
f = g(y, Omega) = [f_d, f_p] drive them back. Over a communication step H:

* ``jacobi`` (explicit, zero-order hold): both bodies step with f(t) held; the delay of
  ~H acts like a negative damper of about k H / 2 (k ~ 3.8e7 N/m here) and the
  near-stick friction slope (P dmu/dV / V0 up to ~6e5 N s/m on a pin tip of tens of
  grams, time constant ~0.1 us) is carried explicitly: stable only for tiny H.
* ``gauss_seidel`` (explicit, ZOH): the disc steps with f(t); the pin steps with forces
  re-evaluated from the disc's new motion; then f(t + H).
* ``implicit`` (interface-Jacobian / linear-implicit coupling with rollback): the forces
  at the end of the step f1 solve f1 = g(y1(f1)), with the inputs linear over the step
  (first-order hold: f(t + s) = f0 + s (f1 - f0) / H, set as the FMI 2.0 input derivatives
  of the force inputs, fmi2SetRealInputDerivatives, canInterpolateInputs) or
  held at f1 (``hold = "zoh"``, backward-Euler-like). Newton: f1 <- f1 - (I - J S)^-1 R,
  R = f1 - g(y1), with S = dy1/df1 the bodies' step compliance (finite differences with
  rollback, once per H: exact for these linear modal FMUs) and J = dg/dy the interface
  tangent the contact FMU reports (friction coefficient and friction damping per node,
  :meth:`FrictionInterfaceUnit.jacobian`). Each iteration rolls both bodies back
  (fmi2SetFMUstate) and repeats the step; the per-step residual max |R| / max |f| is
  recorded. With FOH the scheme is the trapezoidal rule on the coupling (A-stable,
  second order); the bodies themselves are stepped exactly. Near stick (V ~ 1e-3) the
  friction slope changes sign within a tiny velocity range and the pin tip's local time
  constant drops to ~0.1-1 us: the step's interface equation then may have no solution;
  such a step is rolled back and redone in sub-steps (H/4, recursively to H/64).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize

from ..errors import NumericalError

__all__ = ["METHODS", "StepReport", "Loop"]

METHODS = ("jacobi", "gauss_seidel", "implicit")


@dataclass
class StepReport:
    iterations: int  # body steps taken (predictor + correctors) or 1 for the explicit methods
    residual: float  # max |f1 - g(y1)| / max(|f0|, 1 N) after the step (nan: explicit)


class Loop:
    """The disc-pin-contact loop of one master: ports of the three FMUs and the methods."""

    def __init__(self, disc, pin, contact, interface_unit, hold: str = "foh", tolerance: float = 1e-9,
                 max_iterations: int = 6):
        self.disc, self.pin, self.contact = disc, pin, contact
        self.unit = interface_unit
        self.hold = hold
        self.tolerance = tolerance
        self.max_iterations = max_iterations
        self.nd_f = disc["f"].n
        self._S: dict = {}
        self.accept = 1e-6  # relative interface residual accepted without splitting the step
        self.split = 4
        self.max_depth = 3
        self.substeps = 0
        # MINPACK's hybrid method when Newton stalls: off by default (measured: the sub-steps
        # resolve the same steps at about half the cost)
        self.fallback = False
        self.newton_iterations = 5  # then the step is split (measured on the default case: cheapest of 3-8)
        self._state_d = None
        self._state_p = None

    # interface evaluation -----------------------------------------------------------
    def evaluate(self, y: np.ndarray, with_tangent: bool = False):
        self.contact["in"].set(y)
        f = self.contact["f"].get()
        if not np.all(np.isfinite(f)):
            raise NumericalError("contact forces are not finite (the coupling diverged)")
        if with_tangent:
            tan = self.contact["tangent"].get()
            nc = tan.size // 2
            return f, self.unit.jacobian(tan[:nc], tan[nc:])
        return f

    def outputs(self) -> np.ndarray:
        return np.concatenate([self.disc["y"].get(), self.pin["y"].get()])

    def _step_bodies(self, t, h, f0, f1, rate: bool, which=("disc", "pin")):
        nd = self.nd_f
        if self.hold == "zoh" and rate:  # implicit, end value held over the step
            f0, rate = f1, False
        df = (f1 - f0) / h if rate else np.zeros_like(f0)
        for name, sl in (("disc", slice(0, nd)), ("pin", slice(nd, None))):
            if name in which:
                body = getattr(self, name)
                body["f"].set(f0[sl])
                body["df"].set(df[sl])
                body["fmu"].step(t, h)

    def _save(self):
        self._state_d = self.disc["fmu"].get_state(self._state_d)
        self._state_p = self.pin["fmu"].get_state(self._state_p)

    def _restore(self):
        self.disc["fmu"].set_state(self._state_d)
        self.pin["fmu"].set_state(self._state_p)

    # methods -------------------------------------------------------------------------
    def jacobi(self, t, h, f0, y0, speed_end) -> tuple[np.ndarray, np.ndarray, StepReport]:
        self._step_bodies(t, h, f0, f0, rate=False)
        y1 = self.outputs()
        self.contact["speed"].set([speed_end])
        return self.evaluate(y1), y1, StepReport(1, float("nan"))

    def gauss_seidel(self, t, h, f0, y0, speed_end):
        nd = self.nd_f
        ny = self.disc["y"].n
        self._step_bodies(t, h, f0, f0, rate=False, which=("disc",))
        y_mid = np.concatenate([self.disc["y"].get(), y0[ny:]])
        f_mid = self.evaluate(y_mid)
        f_pin = np.concatenate([f0[:nd], f_mid[nd:]])
        self._step_bodies(t, h, f_pin, f_pin, rate=False, which=("pin",))
        y1 = self.outputs()
        self.contact["speed"].set([speed_end])
        return self.evaluate(y1), y1, StepReport(1, float("nan"))

    def compliance(self, t, h, f0) -> np.ndarray:
        """S = d y(t + h) / d f1 of both bodies (block diagonal), by finite differences with
        rollback; exact for linear bodies (the perturbation size does not matter)."""
        nd, nf = self.nd_f, f0.size
        self._save()
        self._step_bodies(t, h, f0, f0, rate=True)
        base = self.outputs()
        ny = self.disc["y"].n
        S = np.zeros((base.size, nf))
        delta = 1.0  # [N]
        for j in range(nf):
            self._restore()
            f1 = f0.copy()
            f1[j] += delta
            self._step_bodies(t, h, f0, f1, rate=True, which=("disc",) if j < nd else ("pin",))
            if j < nd:
                S[:ny, j] = (self.disc["y"].get() - base[:ny]) / delta
            else:
                S[ny:, j] = (self.pin["y"].get() - base[ny:]) / delta
        self._restore()
        return S

    def _solve_interface(self, f1p, y1p, S, scale):
        """Solve R(f1) = f1 - g(y1p + S (f1 - f1p)) = 0 with contact-FMU evaluations only
        (the bodies are linear in their inputs): Newton with backtracking on |R|_2 (at most
        ``newton_iterations``; where the friction law bends sharply, near stick, the step is then
        split by :meth:`implicit_adaptive`), optionally followed by MINPACK's trust-region
        hybrid method (``fallback``; scipy ``root``, method 'hybr') with the same Jacobian."""
        evals = [0]
        I = np.eye(f1p.size)

        def fun(f1):
            evals[0] += 1
            g, J = self.evaluate(y1p + S @ (f1 - f1p), with_tangent=True)
            return f1 - g, I - J @ S

        f1 = f1p.copy()
        R, M = fun(f1)
        norm = float(np.linalg.norm(R))
        for _ in range(self.newton_iterations):
            if float(np.max(np.abs(R))) / scale <= self.tolerance:
                return f1, True
            d = np.linalg.solve(M, R)
            lam = 1.0
            while True:
                R_t, M_t = fun(f1 - lam * d)
                n_t = float(np.linalg.norm(R_t))
                if n_t < (1.0 - 1e-4 * lam) * norm or lam <= 0.25:
                    break
                lam *= 0.5
            if n_t >= norm:
                break
            f1, R, M, norm = f1 - lam * d, R_t, M_t, n_t
        if self.fallback and float(np.max(np.abs(R))) / scale > self.tolerance:
            f1 = self._hybrid(fun, f1)
            R = fun(f1)[0]
        return f1, float(np.max(np.abs(R))) / scale <= self.tolerance

    @staticmethod
    def _hybrid(fun, f1):
        cache = {}

        def res(x):
            cache["x"], (cache["R"], cache["M"]) = x.copy(), fun(x)
            return cache["R"]

        def jac(x):
            return cache["M"] if "x" in cache and np.array_equal(cache["x"], x) else fun(x)[1]

        return optimize.root(res, f1, jac=jac, method="hybr", options={"xtol": 1e-13, "maxfev": 400}).x

    def implicit(self, t, h, f0, y0, speed_end, f_prev=None):
        """Predictor step with extrapolated forces, interface Newton on the bodies' linear
        response, corrector step from the rolled-back state; repeated (outer iterations)
        only when the bodies' actual response differs from the linear prediction."""
        if h not in self._S:
            self._S[h] = self.compliance(t, h, f0)
        S = self._S[h]
        f1p = f0 if f_prev is None else 2.0 * f0 - f_prev  # linear extrapolation
        self._save()
        self.contact["speed"].set([speed_end])
        scale = max(float(np.max(np.abs(f0))), 1.0)
        self._step_bodies(t, h, f0, f1p, rate=True)
        y1p = self.outputs()
        for outer in range(1, self.max_iterations + 1):  # noqa: B007 (read after the loop)
            f1, converged = self._solve_interface(f1p, y1p, S, scale)
            self._restore()
            self._step_bodies(t, h, f0, f1, rate=True)
            y1 = self.outputs()
            g = self.evaluate(y1)
            res = float(np.max(np.abs(f1 - g))) / scale
            if not converged or res <= max(self.tolerance, 1e3 * np.finfo(float).eps):
                break  # converged, or no solution near: the caller splits the step
            f1p, y1p = f1, y1  # the bodies are not exactly linear (mistuned disc): iterate
        return g, y1, StepReport(outer + 1, res)

    def implicit_adaptive(self, t, h, f0, y0, speed, f_prev=None, depth: int = 0):
        """:meth:`implicit`; a step whose interface equation has no solution within
        ``accept`` (near stick the friction law's slope changes sign within dV ~ 1e-3 and
        the pin tip's local time constant falls to ~0.1-1 us, below H) is rolled back and
        redone as ``split`` sub-steps, recursively down to H / split**max_depth.
        ``speed(tau)`` gives (Omega, dOmega/dt, angle) at t + tau for the disc inputs."""
        g, y1, rep = self.implicit(t, h, f0, y0, speed(h)[0], f_prev)
        if rep.residual <= self.accept or depth >= self.max_depth:
            return g, y1, rep
        self._restore()
        hs = h / self.split
        f_a, y_a, fp = f0, y0, None
        its, worst = 0, 0.0
        for j in range(self.split):
            self.disc["drive"].set(speed(j * hs))
            g_a, y_a, r = self.implicit_adaptive(t + j * hs, hs, f_a, y_a, lambda tau, o=j * hs: speed(o + tau),
                                                 fp, depth + 1)
            fp, f_a = f_a, g_a
            its += r.iterations
            worst = max(worst, r.residual)
        self.substeps += self.split
        return f_a, y_a, StepReport(its, worst)

    def refresh_compliance(self) -> None:
        self._S = {}
