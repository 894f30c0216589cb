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
* ``implicit``: the forces at the end of the step solve f1 = g(y1(f1)) with the bodies'
  step compliance from fmi2GetDirectionalDerivative (:mod:`.implicit`).

:func:`finite_difference_compliance` is the step compliance by finite differences with
rollback (a second implementation of the FMUs' directional derivatives, for the tests).
"""

from __future__ import annotations

import numpy as np

from .implicit import Body, ImplicitCoupling, StepReport

__all__ = ["METHODS", "StepReport", "ExplicitLoop", "finite_difference_compliance"]

METHODS = ("jacobi", "gauss_seidel", "implicit")


class ExplicitLoop:
    """The explicit methods on the bodies (:class:`.implicit.Body`) and the interface
    evaluation of an :class:`.implicit.ImplicitCoupling` (forces held over the step: the
    bodies' input derivatives stay 0)."""

    def __init__(self, coupling: ImplicitCoupling):
        self.c = coupling
        self.disc, self.pin = coupling.bodies
        self.substeps = 0
        self.y_pin = None  # the pin's contact motions at the start of the step (Gauss-Seidel)

    def _step(self, body: Body, t, h, f, extra, sample: bool) -> np.ndarray:
        body.set_inputs(f, extra)
        body.fmu.step(t, h)
        return (body.z if sample else body.y).get()

    def jacobi(self, t, h, f0, extra, speed_end, sample):
        """Both bodies with f(t) held; then f(t + H) = g(y(t + H))."""
        ex = extra(0.0)
        z = [self._step(b, t, h, f0, e, sample) for b, e in zip((self.disc, self.pin), ex)]
        ny = self.c.ny
        g, _, ch = self.c.evaluate(np.concatenate([z[0][:ny], z[1][:ny]]), speed_end, sample)
        return g, z, ch, StepReport(1, float("nan"))

    def gauss_seidel(self, t, h, f0, extra, speed_end, sample):
        """The disc with f(t); the pin with the forces of the disc's new motion; then f(t + H)."""
        ex = extra(0.0)
        ny = self.c.ny
        z_d = self._step(self.disc, t, h, f0, ex[0], sample)
        f_mid, _, _ = self.c.evaluate(np.concatenate([z_d[:ny], self.y_pin]), speed_end, False)
        f_pin = np.concatenate([f0[self.disc.forces], f_mid[self.pin.forces]])
        z_p = self._step(self.pin, t, h, f_pin, ex[1], sample)
        self.y_pin = z_p[:ny].copy()
        g, _, ch = self.c.evaluate(np.concatenate([z_d[:ny], z_p[:ny]]), speed_end, sample)
        return g, [z_d, z_p], ch, StepReport(1, float("nan"))


def finite_difference_compliance(body: Body, t: float, h: float, f0: np.ndarray, extra) -> np.ndarray:
    """d z(t + h) / d f1 of ``body`` (first-order hold from f0 at t) by finite differences
    with rollback: one step with f1 = f0, one per force input with that end value moved by
    1 N, each from the state saved at t; exact for linear bodies (the size does not matter).
    The FMU is left in its state at t.

    Parameters
    ----------
    body : Body
        The body's ports.
    t, h : float
        Start time and step size [s].
    f0 : ndarray
        Interface forces at t [N] (the body takes its part).
    extra : ndarray
        The body's other inputs at t (disc: speed, acceleration, angle, probe points; pin: load).

    Returns
    -------
    ndarray
        d z / d f1, one column per force input [units of z per N].
    """
    body.set_inputs(f0, extra)
    state = body.fmu.get_state()
    n = body.df.n
    cols, base = [], None
    for j in range(-1, n):
        body.fmu.set_state(state)
        rate = np.zeros(n)
        if j >= 0:
            rate[j] = 1.0 / h
        body.df.set(rate)
        body.fmu.step(t, h)
        z = body.z.get()
        if j < 0:
            base = z
        else:
            cols.append(z - base)
    body.fmu.set_state(state)
    body.df.set(body.rate if body.rate is not None else np.zeros(n))
    body.fmu.free_state(state)
    return np.column_stack(cols)
