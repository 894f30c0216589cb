"""The communication steps of the fmpy master: the drive's clock, the vibrometers and the
sampled record.

Rates: the disc-pin-contact loop advances every communication step H (:mod:`.coupling`,
:mod:`.implicit`). The drive (a source: speed, acceleration, angle, load) is stepped on a
period of ~1 ms (:data:`DRIVE_PERIOD`), one period ahead, the periods ending also at the
steps around each breakpoint of the speed profile; in between the master interpolates it:
the speed linear between the drive's values at the two ends (its acceleration: the chord's
slope), the angle its integral. This is exact for the rig's piecewise-linear speed profiles
except within a communication step that holds a breakpoint (where the disc FMU's own ramp
over the step is not exact either). The friction interface has no state: it is stepped on the same period
(its outputs are evaluated at every step from the motions set). The vibrometers are stepped to
each sample time and read there only: their beams go to the disc's probe inputs for the
step ending at the sample, the disc's probe velocities to their inputs after it.
"""

from __future__ import annotations

import math

import numpy as np

from ..assembly.monolithic import CHANNELS

__all__ = [
    "DRIVE_PERIOD",
    "DriveClock",
    "Recorder",
    "SAMPLED",
    "DISC_SAMPLED",
    "PIN_SAMPLED",
    "CONTACT_SAMPLED",
    "sample_stride",
]

DRIVE_PERIOD = 1e-3  # [s] period of the drive and of the (stateless) friction interface (~1 ms)


class DriveClock:
    """The drive stepped a period ahead and interpolated in between (see the module)."""

    def __init__(self, fmu, port, h: float, n_steps: int, breaks=()):
        self.fmu, self.port, self.h, self.n_steps = fmu, port, h, n_steps
        self.period = max(1, int(round(DRIVE_PERIOD / h)))
        # steps at which a period ends besides its length: both ends of a step holding a breakpoint [s]
        self.breaks = sorted(
            {k for t in breaks for k in (math.floor(t / h + 1e-9), math.ceil(t / h - 1e-9)) if 0 < k < n_steps}
        )
        self.k0, self.k1 = 0, 0
        self.v0 = self.v1 = port.get()  # (speed, acceleration, angle, load) at the period's ends

    def advance(self, k: int) -> bool:
        """At step k: step the drive over the next period if k starts one; True if it did."""
        if k < self.k1 or k >= self.n_steps:
            return False
        self.k0, self.v0 = self.k1, self.v1
        end = min(self.k0 + self.period, self.n_steps)
        self.k1 = next((j for j in self.breaks if self.k0 < j < end), end)
        self.fmu.step(self.k0 * self.h, (self.k1 - self.k0) * self.h)
        self.v1 = self.port.get()
        return True

    def at(self, t: float) -> tuple[float, float, float, float]:
        """(speed, acceleration, angle, load) at time t within the current period."""
        t0, span = self.k0 * self.h, (self.k1 - self.k0) * self.h
        sp0, sp1 = self.v0[0], self.v1[0]
        acc = (sp1 - sp0) / span if span > 0 else self.v0[1]
        tau = t - t0
        return sp0 + acc * tau, acc, self.v0[2] + sp0 * tau + 0.5 * acc * tau * tau, self.v0[3]


#: the columns of :class:`Recorder` ``rec``: time, then the disc, pin and contact channels
SAMPLED = (
    "time",
    "disc_normal_displacement",
    "disc_normal_velocity",
    "pin_tangential_displacement",
    "pin_tangential_velocity",
    "normal_force",
    "friction_force",
    "friction_coefficient",
    "relative_velocity",
    "disc_surface_speed",
    "min_node_normal_force",
    "nodes_in_contact",
)
#: the sampled outputs of the bodies after the contact motions (read with them, one fmi2GetReal)
DISC_SAMPLED = ("disc_normal_displacement", "disc_normal_velocity")
PIN_SAMPLED = ("pin_tangential_displacement", "pin_tangential_velocity")
CONTACT_SAMPLED = (
    "normal_force",
    "friction_force",
    "friction_coefficient",
    "relative_velocity",
    "disc_surface_speed",
    "min_node_normal_force",
    "nodes_in_contact",
)


class Recorder:
    """The sampled channels (``rec``, columns :data:`SAMPLED`), modal coordinates (``Q``:
    disc q, dq, pin q, dq) and vibrometer signals (``L``) of a run, from the bodies' sampled
    outputs z (contact motions, :data:`DISC_SAMPLED` / :data:`PIN_SAMPLED`, q, dq) and the
    contact channels."""

    def __init__(self, inst: dict, disc_probe_v, ny: int, nd: int, npin: int, n_samples: int):
        self.ldvs = [nm for nm in ("ldv_circular", "ldv_line") if nm in inst]
        self.inst = inst
        self.beams = [inst[nm].port(["beam_radius", "beam_angle"]) for nm in self.ldvs]
        self.ldv_in = [inst[nm].port(["surface_velocity"]) for nm in self.ldvs]
        self.ldv_out = [inst[nm].port(["measured_velocity"]) for nm in self.ldvs]
        self.probe_v = disc_probe_v
        self.probes = np.zeros(2 * len(self.ldvs))  # [radius_0, radius_1, ..., angle_0, ...]
        self.ny, self.nd, self.npin = ny, nd, npin
        self.t_ldv = 0.0
        self.rec = np.zeros((n_samples, len(SAMPLED)))
        self.Q = np.zeros((n_samples, 2 * (nd + npin)))
        self.L = np.zeros((n_samples, len(self.ldvs)))

    def aim(self, t_sample: float) -> None:
        """Step the vibrometers to ``t_sample`` and take their beams (the disc's probe inputs)."""
        n = len(self.ldvs)
        for k, (nm, b) in enumerate(zip(self.ldvs, self.beams)):
            if t_sample > self.t_ldv:
                self.inst[nm].step(self.t_ldv, t_sample - self.t_ldv)
            self.probes[k], self.probes[n + k] = b.get()
        self.t_ldv = t_sample

    def sample(self, row: int, t: float, z_disc, z_pin, channels) -> None:
        ny, nd, npin = self.ny, self.nd, self.npin
        if self.ldvs:
            v = self.probe_v.get()
            for k, (li, lo) in enumerate(zip(self.ldv_in, self.ldv_out)):
                li.set([v[k]])
                self.L[row, k] = lo.get()[0]
        self.rec[row] = [t, *z_disc[ny : ny + 2], *z_pin[ny : ny + 2], *channels]
        self.Q[row] = np.concatenate([z_disc[ny + 2 : ny + 2 + 2 * nd], z_pin[ny + 2 : ny + 2 + 2 * npin]])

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
        cols = dict(zip(SAMPLED, rec.T))
        channels = {n: np.asarray(cols[n]) for n in CHANNELS}
        qd_ = np.concatenate([Q[:, nd : 2 * nd], Q[:, 2 * nd + npin :]], axis=1)
        q_ = np.concatenate([Q[:, :nd], Q[:, 2 * nd : 2 * nd + npin]], axis=1)
        return rec[:, 0], q_, qd_, channels, {nm: L[:, j] for j, nm in enumerate(self.ldvs)}


def sample_stride(sample_rate: float, h: float) -> int:
    """Communication steps per sample (1 if H is longer than the sample interval); H must
    divide the sample interval otherwise.

    Parameters
    ----------
    sample_rate : float
        Samples per second [1/s].
    h : float
        Communication step [s].

    Returns
    -------
    int
        The stride, 0 if H is shorter than the sample interval and does not divide it.
    """
    every = sample_rate * h
    stride = int(round(1.0 / every)) if every < 1 else 1
    if every < 1 and not math.isclose(stride * every, 1.0, rel_tol=1e-9):
        return 0
    return stride
