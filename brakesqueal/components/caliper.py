"""The caliper (or anchor) as a modal body: the piston and the fingers push the pads' backplates
through link springs instead of springs to ground.

The caliper's modes are mass-normalised (M = I, K = diag(omega^2), C = diag(2 zeta omega)), those
of the caliper on its guide pins (the user's FE or a supplier's UFF, with the guide-pin springs).
A :class:`CaliperLink` ties one pad's actuation points (``Pad.link_shapes``: displacement toward
the disc per unit pad coordinate, force shares ``Pad.link_weights``) to the caliper's points there
(``shapes``: the caliper's displacement toward the same disc face per unit caliper coordinate):
a normal spring of total stiffness ``stiffness`` [N/m] shared by the pad's weights,

    energy = 1/2 sum_h k w_h (t_pad,h - t_cal,h)^2,

and the clamp as an internal force pair: F w_h pushes the pad toward the disc, its reaction
pushes the caliper away (a floating caliper: the two reactions cancel on a rigid caliper). The
link springs carry no static load (the clamp goes through the contact, as the pads' support
springs to ground): :class:`~brakesqueal.assembly.disc_brake.DiscBrake`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_nonnegative
from ..modal.data import ModalData

__all__ = ["Caliper", "CaliperLink"]


class Caliper:
    """Modal caliper: ``omega`` [rad/s], ``zeta``, ``labels``, ``name``."""

    def __init__(self, omega, zeta, labels=None, name: str = "caliper", source: str = ""):
        self.omega = np.asarray(omega, float)
        self.zeta = np.broadcast_to(np.asarray(zeta, float), self.omega.shape).copy()
        if self.omega.ndim != 1 or self.omega.size == 0 or np.any(self.omega < 0):
            raise ParameterError(f"{name}.omega", self.omega, "must be a non-empty array of frequencies >= 0")
        self.labels = list(labels) if labels is not None else [f"{k + 1}" for k in range(self.omega.size)]
        self.name, self.source = name, source

    @property
    def n_modes(self) -> int:
        return int(self.omega.size)

    def structural_matrices(self):
        """(M, C, K) = (I, diag(2 zeta omega), diag(omega^2))."""
        return np.eye(self.n_modes), np.diag(2 * self.zeta * self.omega), np.diag(self.omega**2)

    @classmethod
    def from_modal_data(cls, data: ModalData, name: str = "caliper") -> "Caliper":
        """The caliper of tool-neutral modal data (UFF 2411/55, disc frame; guide-pin springs in the
        modes); its link shapes with :meth:`link_shapes`."""
        return cls(
            2 * np.pi * data.frequencies_hz,
            data.damping_ratios,
            data.mode_labels(),
            name,
            f"modal data: {data.description}",
        )

    @staticmethod
    def link_shapes(data: ModalData, points, face: int) -> np.ndarray:
        """(k, modes) displacement toward disc face ``face`` (+1: -z, -1: +z) at ``points`` (k, 3)."""
        idx = data.point_index(np.atleast_2d(np.asarray(points, float)))
        return -face * data.shapes[:, idx, 2].T


@dataclass(frozen=True, eq=False)
class CaliperLink:
    """Link springs between pad ``pad`` (index in the brake's pads) and the caliper (module docstring)."""

    pad: int
    shapes: np.ndarray  # (k, caliper modes): caliper displacement toward the pad's disc face at its k points
    stiffness: float  # total normal stiffness [N/m], shared by the pad's link weights

    def __post_init__(self):
        check_nonnegative("caliper.link.stiffness", self.stiffness, "N/m")
        object.__setattr__(self, "shapes", np.atleast_2d(np.asarray(self.shapes, float)))
