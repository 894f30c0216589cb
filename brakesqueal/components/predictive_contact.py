"""A friction interface that a plain fixed-step (Jacobi) master can carry: the contact's
stiff loop integrated inside the interface on linear copies of the two bodies.

Why: under a plain master (libcosim's fixed-step algorithm) every unit steps from the
values of the last exchange, so the forces a direct-feedthrough contact outputs after its
step [t, t + H] reach the bodies only in their step [t + H, t + 2H]. With the contact
springs (k_n = 3.8e7 N/m over the face) and the friction damper near stick (up to ~6e5
N s/m on a pin tip of a few tens of grams) that delay is far outside an explicit scheme's
stability and accuracy at H = 10 us (linear analysis: the 2H delay makes a spurious mode
grow at ~900 1/s at 10 us; measured: libcosim diverges or is 5x off within 10 ms).

Method (one call of :meth:`PredictiveContact.advance` per communication step):
1. re-synchronise the copies with the bodies' modal states x_d, x_p at t (the bodies'
   outputs ``q[k]``, ``dq[k]``);
2. advance the copies over [t, t + H] with the force this unit committed for that step
   (held, as the bodies apply it), so the copies are at t + H;
3. integrate the coupled disc-pin-contact loop over [t + H, t + 2H] in sub-steps h_s:
   bodies exact with first-order-hold forces (x1 = Phi x0 + G0 f0 + G1 (f1 - f0) / h_s),
   the end forces solving f1 = g(C x1(f1)) by Newton with the interface tangent (the
   friction damper implicit); a sub-step without a solution is split (to h_s / 16), then
   taken with the forces held at their end value (L-stable);
4. output the mean force over [t + H, t + 2H], the exact impulse of the FOH history / H:
   that is what the bodies hold over their next step.
The bodies then move with the impulses the coupled model gives; the copies' error (the
mean force held instead of its history) is removed at every re-synchronisation.
Linear analysis of the scheme under the 2H-delay master (sliding point, mu(1)): growth
rate of the unstable mode -0.10 / -0.42 / -1.9 % at H = 5 / 10 / 20 us, frequency within
0.002 %, no other mode unstable.
"""

from __future__ import annotations

import numpy as np

from ..errors import FINITE, NumericalError, ParameterError
from ..schema import Param
from .drive import LOAD_RANGE, SPEED_RANGE
from .fmu_units import DiscUnit, FrictionInterfaceUnit, PinUnit, foh_discretisation

__all__ = ["SUBSTEP", "PredictiveContact"]

# the internal sub-step of the contact loop (at most; H / n of the communication step H)
SUBSTEP = Param("substep", 1.25e-6, "s", sign="positive", doc="Internal sub-step of the contact loop (at most; H / n)")


class PredictiveContact:
    """Contact forces for a Jacobi master from linear copies of disc and pin (LTI disc: no
    mistuning masses, speed constant over a step)."""

    # valid range of each input: any finite modal state of the bodies' copies; speed and static
    # load as the drive states them
    INPUT_RANGES = {
        "disc.q": FINITE,
        "disc.dq": FINITE,
        "pin.q": FINITE,
        "pin.dq": FINITE,
        "speed": SPEED_RANGE,
        "static_load": LOAD_RANGE,
    }

    def __init__(
        self,
        disc: DiscUnit,
        pin: PinUnit,
        contact: FrictionInterfaceUnit,
        substep: float = SUBSTEP.default,
        tolerance: float = 1e-9,
        max_iterations: int = 8,
        max_split: int = 2,
    ):
        if disc.disc.masses:
            raise ParameterError(
                "disc.mistuning", len(disc.disc.masses), "must be empty for the predictive contact (LTI disc copy)"
            )
        SUBSTEP.check(substep)
        self.disc, self.pin, self.contact = disc, pin, contact
        self.substep, self.tolerance, self.max_iterations, self.max_split = (
            substep,
            tolerance,
            max_iterations,
            max_split,
        )
        self.nc = contact.nc
        self.Cd, self.Cp = disc.output_matrix(), pin.output_matrix()
        self.nd, self.np_ = 2 * disc.n, 2 * pin.n
        self._cache: dict = {}
        self.committed = np.zeros(4 * self.nc)  # force held by the bodies over the current step
        self.stats = {"substeps": 0, "splits": 0, "held": 0, "newton": 0}
        self.last = {}

    # body propagation ------------------------------------------------------------------
    def _system(self, speed: float):
        """Block (A, B) of both bodies: inputs [f_n, f_t, f_x, f_y, load], outputs = motions."""
        key = ("sys", speed)
        if key not in self._cache:
            Ad, Bd = self.disc.state_space(speed)
            Ap, Bp = self.pin.state_space()
            nd, n_p, nc = self.nd, self.np_, self.nc
            A = np.zeros((nd + n_p, nd + n_p))
            A[:nd, :nd], A[nd:, nd:] = Ad, Ap
            B = np.zeros((nd + n_p, 4 * nc + 1))
            B[:nd, : 2 * nc] = Bd
            B[nd:, 2 * nc :] = Bp
            C = np.zeros((8 * nc, nd + n_p))
            C[: 4 * nc, :nd], C[4 * nc :, nd:] = self.Cd, self.Cp
            self._cache[key] = (A, B, C)
        return self._cache[key]

    def _propagator(self, speed: float, h: float):
        key = ("foh", speed, h)
        if key not in self._cache:
            if len(self._cache) > 64:
                self._cache = {k: v for k, v in self._cache.items() if k[0] == "sys"}
            A, B, C = self._system(speed)
            Phi, G0, G1 = foh_discretisation(A, B, h)
            self._cache[key] = (Phi, G0, G1, C @ (G1 / h))
        return self._cache[key]

    # the step -------------------------------------------------------------------------
    def advance(self, xd: np.ndarray, xp: np.ndarray, H: float, speed: float, load: float) -> np.ndarray:
        """Mean nodal forces [f_n, f_t, f_x, f_y] for the step after the current one, from
        the bodies' states at its start; becomes the committed force."""
        x = np.concatenate([np.asarray(xd, float), np.asarray(xp, float)])
        if x.size != self.nd + self.np_:
            raise ParameterError("modal state", x.size, f"must have {self.nd + self.np_} entries")
        u = np.append(self.committed, load)
        Phi, G0, _, _ = self._propagator(speed, H)
        x = Phi @ x + G0 @ u  # the copies at t + H (the bodies hold the committed force)
        A, B, C = self._system(speed)
        f0 = self._forces(C @ x, speed)
        impulse = np.zeros(4 * self.nc)
        n = max(1, int(round(H / self.substep)))
        h = H / n
        for _ in range(n):
            x, f0, imp = self._substep(x, f0, h, speed, load, self.max_split)
            impulse += imp
        if not np.all(np.isfinite(impulse)):
            raise NumericalError("predictive contact: non-finite forces")
        self.committed = impulse / H
        self.last = {"state": x, "forces_end": f0}
        return self.committed

    def _forces(self, y: np.ndarray, speed: float) -> np.ndarray:
        return self.contact.evaluate(y, speed)["forces"]

    def _substep(self, x, f0, h, speed, load, split):
        """(x1, f1, impulse) over one FOH sub-step; split where Newton finds no solution."""
        Phi, G0, G1, S = self._propagator(speed, h)
        nf = 4 * self.nc
        A, B, C = self._system(speed)
        base = Phi @ x + G0 @ np.append(f0, load)
        f1 = f0.copy()
        for _ in range(self.max_iterations):
            x1 = base + G1[:, :nf] @ ((f1 - f0) / h)
            ev = self.contact.evaluate(C @ x1, speed)
            r = ev["forces"] - f1
            self.stats["newton"] += 1
            if np.max(np.abs(r)) <= self.tolerance * max(1.0, np.max(np.abs(f1))):
                self.stats["substeps"] += 1
                return x1, ev["forces"], 0.5 * h * (f0 + ev["forces"])
            J = self.contact.jacobian(ev["mu"], ev["friction_damping"]) @ S[:, :nf]
            f1 = f1 - np.linalg.solve(J - np.eye(nf), r)
        if split > 0:
            self.stats["splits"] += 1
            imp = np.zeros(nf)
            for _ in range(4):
                x, f0, i = self._substep(x, f0, h / 4, speed, load, split - 1)
                imp += i
            return x, f0, imp
        return self._held(x, f0, h, speed, load)

    def _held(self, x, f0, h, speed, load):
        """One sub-step with the force held at its end value (x1 = Phi x0 + G0 f1)."""
        Phi, G0, _, _ = self._propagator(speed, h)
        nf = 4 * self.nc
        A, B, C = self._system(speed)
        base = Phi @ x + G0[:, nf:] @ np.array([load])
        S0 = C @ G0[:, :nf]
        f1 = f0.copy()
        for _ in range(2 * self.max_iterations):
            x1 = base + G0[:, :nf] @ f1
            ev = self.contact.evaluate(C @ x1, speed)
            r = ev["forces"] - f1
            if np.max(np.abs(r)) <= self.tolerance * max(1.0, np.max(np.abs(f1))):
                break
            J = self.contact.jacobian(ev["mu"], ev["friction_damping"]) @ S0
            f1 = f1 - np.linalg.solve(J - np.eye(nf), r)
        self.stats["held"] += 1
        x1 = base + G0[:, :nf] @ f1
        return x1, self._forces(C @ x1, speed), h * f1
