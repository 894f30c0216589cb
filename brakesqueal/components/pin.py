"""The pin: modal, in its own frame (x along the pin towards the disc, y sliding, z radial).

Equation (4.5, 5.2): q_p'' + D_p q_p' + Omega_p^2 q_p = Phi_p^T F_p, with mass-normalised
shapes Phi_p evaluated where forces act: the contact nodes on the tip face (corner or
neutral axis, Fig. 4.22) and the load point at the chuck where the static load N acts.

Built either from the Timoshenko beam model with a calibrated chuck clamp
(:mod:`brakesqueal.modal.beam`; measured pairs 256/390 and 2050/2645 Hz with 4/2/4/1 %
damping, thesis Sec. 7.2) or from tool-neutral modal data (UFF).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_positive
from ..modal.beam import (
    BEAM_MODES_PARAMS,
    BEAM_PARAMS,
    BeamModes,
    BeamSection,
    ClampFit,
    ClampSprings,
    beam_modes,
    calibrate_clamp,
)
from ..modal.data import ModalData
from ..schema import Param, ParamTable

__all__ = ["Pin", "PinClampTargets", "clamp_report", "CLAMP_PARAMS", "PIN_PARAMS"]

_UNDERDAMPED = "an underdamped mode: zeta < 1"
# the measured pin modes the clamp is calibrated on (thesis Sec. 7.2); the damping of every other
# pin mode is not measured: assumed equal to the smallest measured ratio (1 %, Sec. 7.2)
CLAMP_PARAMS = ParamTable(
    "pin",
    (
        Param(
            "frequencies_y",
            (390.0, 2645.0),
            "Hz",
            kind="array",
            length=2,
            sign="positive",
            doc="Measured first and second bending modes in the sliding direction y",
        ),
        Param(
            "frequencies_z",
            (256.0, 2050.0),
            "Hz",
            kind="array",
            length=2,
            sign="positive",
            doc="Measured first and second bending modes in the radial direction z",
        ),
        Param(
            "damping_y",
            (0.02, 0.01),
            "-",
            0.0,
            1.0,
            hi_open=True,
            kind="array",
            length=2,
            doc="Damping ratios of the two y bending modes",
            source=_UNDERDAMPED,
        ),
        Param(
            "damping_z",
            (0.04, 0.04),
            "-",
            0.0,
            1.0,
            hi_open=True,
            kind="array",
            length=2,
            doc="Damping ratios of the two z bending modes",
            source=_UNDERDAMPED,
        ),
        Param(
            "other_damping_ratio",
            0.01,
            "-",
            0.0,
            1.0,
            hi_open=True,
            doc="Damping ratio of the unmeasured pin modes",
            source=_UNDERDAMPED,
        ),
    ),
)
# the pin on its carriage (the rail platform, Sec. 6.2.2-6.2.3)
PIN_PARAMS = (
    BEAM_PARAMS
    + CLAMP_PARAMS
    + BEAM_MODES_PARAMS
    + ParamTable(
        "pin",
        (
            Param(
                "carriage_mass",
                5.0,
                "kg",
                0.0,
                1e4,
                doc="Axially sliding mass behind the pin (chuck, platform)",
                sign="nonnegative",
                source="scope guard: 1e4 kg is 5e4 x the pin's own mass; far beyond it the pin's "
                "mass matrix (elements of ~3e-3 kg) becomes singular to round-off",
            ),
        ),
    )
)


@dataclass(frozen=True)
class PinClampTargets:
    """Measured pin modes the clamp is calibrated on (thesis Sec. 7.2)."""

    frequencies_y: tuple[float, float] = CLAMP_PARAMS.default("frequencies_y")  # [Hz] (CLAMP_PARAMS)
    frequencies_z: tuple[float, float] = CLAMP_PARAMS.default("frequencies_z")  # [Hz]
    damping_y: tuple[float, float] = CLAMP_PARAMS.default("damping_y")  # [-]
    damping_z: tuple[float, float] = CLAMP_PARAMS.default("damping_z")  # [-]
    other_damping_ratio: float = CLAMP_PARAMS.default("other_damping_ratio")  # [-]

    def __post_init__(self):
        for name in ("frequencies_y", "frequencies_z", "damping_y", "damping_z"):
            v = getattr(self, name)
            if len(v) != 2:
                raise ParameterError(f"pin.{name}", v, "needs two values (first and second bending mode)")
        CLAMP_PARAMS.check_fields(self)


class Pin:
    """Modal pin. ``omega`` [rad/s], ``zeta`` [-], ``family``, ``labels``; shapes via
    :meth:`point_shapes`; geometry ``length``, ``width`` (y), ``depth`` (z)."""

    def __init__(
        self, omega, zeta, family, evaluator, length, width, depth, load_point=(0.0, 0.0, 0.0), source="", clamp_fits=()
    ):
        self.omega = np.asarray(omega, float)
        self.zeta = np.asarray(zeta, float)
        self.family = tuple(family)
        self._evaluate = evaluator
        self.length = check_positive("pin.length", length, "m")
        self.width = check_positive("pin.width", width, "m")
        self.depth = check_positive("pin.depth", depth, "m")
        self.load_point = np.asarray(load_point, float)
        self.source = source
        self.clamp_fits = tuple(clamp_fits)
        counts: dict[str, int] = {}
        self.labels = []
        for f in self.family:
            counts[f] = counts.get(f, 0) + 1
            self.labels.append(f"{f} {counts[f]}")

    @property
    def n_modes(self) -> int:
        return int(self.omega.shape[0])

    @classmethod
    def from_beam(
        cls,
        section: BeamSection = BeamSection(),
        targets: PinClampTargets = PinClampTargets(),
        carriage_mass: float = PIN_PARAMS.default("carriage_mass"),
        max_frequency: float = PIN_PARAMS.default("max_frequency"),
    ) -> "Pin":
        """Beam pin with the clamp calibrated per plane on ``targets`` (see module docstring).

        ``carriage_mass`` [kg] is the axially sliding mass behind the pin (chuck, back plate,
        screw jack, rail platform, Sec. 6.2.2-6.2.3) on which the load N acts.
        """
        PIN_PARAMS.check("carriage_mass", carriage_mass)
        fy = calibrate_clamp(section, "y", *targets.frequencies_y)
        fz = calibrate_clamp(section, "z", *targets.frequencies_z)
        clamp = ClampSprings(
            translation_y=fy.translation,
            rotation_y=fy.rotation,
            translation_z=fz.translation,
            rotation_z=fz.rotation,
            axial=0.0,
            carriage_mass=carriage_mass,
        )
        modes = beam_modes(section, clamp, max_frequency)
        zeta = np.full(modes.n_modes, targets.other_damping_ratio)
        seen = {"bending_y": 0, "bending_z": 0}
        for k, fam in enumerate(modes.family):
            if fam in seen and seen[fam] < 2:
                zeta[k] = (targets.damping_y if fam == "bending_y" else targets.damping_z)[seen[fam]]
                seen[fam] += 1
        return cls(
            2 * np.pi * modes.frequencies_hz,
            zeta,
            modes.family,
            _BeamEvaluator(modes),
            section.length,
            section.width,
            section.depth,
            source=f"Timoshenko beam {section}",
            clamp_fits=(fy, fz),
        )

    @classmethod
    def from_modal_data(
        cls,
        data: ModalData,
        length: float,
        width: float,
        depth: float,
        load_point=(0.0, 0.0, 0.0),
        tolerance: float = 1e-6,
        family=None,
    ) -> "Pin":
        """Pin from modal data whose points include the contact nodes and the load point.

        Frame: x = 0 at the chuck, x = ``length`` at the tip face. Required points are
        looked up within ``tolerance`` [m]; a missing one is refused by name. ``family``:
        one name per mode ('bending_y', ...; labels 'bending_y 2'), default 'file'.
        """
        fam = ("file",) * data.n_modes if family is None else tuple(str(f) for f in family)
        if len(fam) != data.n_modes:
            raise ParameterError("pin.family", len(fam), f"needs one family per mode ({data.n_modes})")
        ev = _DataEvaluator(data, tolerance)
        pin = cls(
            2 * np.pi * data.frequencies_hz,
            data.damping_ratios,
            fam,
            ev,
            length,
            width,
            depth,
            load_point,
            source=f"modal data: {data.description}",
        )
        ev(np.atleast_2d(pin.load_point))  # fail early if the load point is missing
        return pin

    def point_shapes(self, coords) -> np.ndarray:
        """Mass-normalised displacement shapes at points (k, 3) -> array (k, n_modes, 3)."""
        return self._evaluate(np.atleast_2d(np.asarray(coords, float)))

    def contact_points(self, zetas, location: str, inclination: float) -> np.ndarray:
        """Tip-face points of the contact line: (length, eta, zeta_h).

        ``location`` 'corner' puts the line on the edge that touches the disc when the
        pin is inclined (eta = -sign(alpha) width/2, Fig. 4.22 a), 'neutral_axis' at eta = 0.
        """
        if location == "corner" and inclination != 0.0:
            eta = -np.sign(inclination) * 0.5 * self.width
        else:
            eta = 0.0
        z = np.asarray(zetas, float)
        if np.any(np.abs(z) > 0.5 * self.depth + 1e-12):
            raise ParameterError(
                "contact.nodes", z.tolist(), f"must lie across the pin face, |zeta| <= {self.depth / 2:g} m"
            )
        return np.stack([np.full_like(z, self.length), np.full_like(z, eta), z], axis=1)

    def structural_matrices(self):
        """(M, C, K) = (I, diag(2 zeta omega), diag(omega^2))."""
        return (np.eye(self.n_modes), np.diag(2 * self.zeta * self.omega), np.diag(self.omega**2))

    def modal_table(self) -> list[dict]:
        return [
            {"mode": k + 1, "kind": f, "frequency_hz": float(w / (2 * np.pi)), "damping_ratio": float(z)}
            for k, (f, w, z) in enumerate(zip(self.family, self.omega, self.zeta))
        ]

    def to_modal_data(self, contact_points, n_axis: int = 16) -> ModalData:
        """Shapes at points along the axis, at the load point and at ``contact_points``."""
        axis = np.stack([np.linspace(0, self.length, n_axis), np.zeros(n_axis), np.zeros(n_axis)], axis=1)
        pts = np.vstack([axis, np.atleast_2d(contact_points)])
        pts = np.unique(np.round(pts, 12), axis=0)
        sh = self.point_shapes(pts).transpose(1, 0, 2)
        nm = self.n_modes
        return ModalData(
            self.omega / (2 * np.pi),
            self.zeta,
            np.arange(1, len(pts) + 1),
            pts,
            sh,
            -np.ones(nm, int),
            -np.ones(nm, int),
            ("-",) * nm,
            name="pin",
            description=self.source[:80],
        )


class _BeamEvaluator:
    """Point shapes from the beam DOFs (cross-section kinematics, beam module docstring)."""

    def __init__(self, modes: BeamModes):
        self.modes = modes

    def __call__(self, coords):
        x = self.modes.x
        out = np.zeros((coords.shape[0], self.modes.n_modes, 3))
        for i, (xp, eta, zeta) in enumerate(coords):
            if xp < -1e-12 or xp > x[-1] + 1e-12:
                raise ParameterError("pin.point.x", float(xp), f"must lie on the pin, in [0, {x[-1]:g}] m")
            j = int(np.clip(np.searchsorted(x, xp) - 1, 0, x.size - 2))
            s = (xp - x[j]) / (x[j + 1] - x[j])
            d = (1 - s) * self.modes.shapes[:, j, :] + s * self.modes.shapes[:, j + 1, :]
            u, v, pv, w, pw, ph = d.T
            out[i, :, 0] = u - eta * pv - zeta * pw
            out[i, :, 1] = v - zeta * ph
            out[i, :, 2] = w + eta * ph
        return out


class _DataEvaluator:
    def __init__(self, data: ModalData, tol: float):
        self.data = data
        self.tol = tol

    def __call__(self, coords):
        idx = self.data.point_index(coords, self.tol)
        return self.data.shapes[:, idx, :].transpose(1, 0, 2)


def clamp_report(fits: tuple[ClampFit, ...]) -> list[dict]:
    """Calibrated clamp springs and residual misfits, for reports (JSON-safe: a rigid spring
    is ``None`` with ``translation_rigid`` true).

    Parameters
    ----------
    fits : tuple of ClampFit
        The fits of :func:`~brakesqueal.modal.beam.calibrate_clamp` for the bending planes y
        and z, in that order.

    Returns
    -------
    list of dict
        Per plane: ``plane`` ('y' / 'z'), ``translation_N_per_m`` (None when rigid),
        ``translation_rigid``, ``rotation_Nm_per_rad``, ``frequencies_hz`` and ``targets_hz``
        (the first two bending frequencies reached and aimed at), ``misfit`` (achieved / target
        - 1) and ``first_target_met``.
    """
    return [
        {
            "plane": p,
            "translation_N_per_m": None if np.isinf(f.translation) else f.translation,
            "translation_rigid": bool(np.isinf(f.translation)),
            "rotation_Nm_per_rad": f.rotation,
            "frequencies_hz": f.frequencies_hz,
            "targets_hz": f.targets_hz,
            "misfit": f.misfit,
            "first_target_met": f.first_met,
        }
        for p, f in zip("yz", fits)
    ]
