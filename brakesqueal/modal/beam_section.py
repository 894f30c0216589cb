"""The pin's beam (:mod:`brakesqueal.modal.beam`): its DOF layout, parameter table and limits,
the cross-section and clamp springs (frozen dataclasses, checked on construction) and the
modes' container."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import schema
from ..errors import ParameterError, check_memory, check_nonnegative
from ..schema import Param, ParamTable

__all__ = [
    "MAX_ELEMENTS",
    "MAX_SLENDERNESS",
    "MAX_FREQUENCY",
    "BeamSection",
    "ClampSprings",
    "BeamModes",
    "DOF_NAMES",
    "N_NODE_DOF",
    "BEAM_PARAMS",
    "BEAM_MODES_PARAMS",
]

DOF_NAMES = ("u", "v", "psi_v", "w", "psi_w", "phi")
N_NODE_DOF = 6
_U, _V, _PV, _W, _PW, _PHI = range(6)

# Torsion constant of a rectangle, J = beta b t^3 (b >= t); beta for b/t = 1 is 0.1406
# (Roark's Formulas for Stress and Strain, 7th ed., Table 10.7, case 4).
_TORSION_BETA_SQUARE = 0.1406
# most elements along the pin: the dense FE matrices have 6 (elements + 1) DOFs; at 1000 the
# generalized eigenproblem (6006 DOFs) takes about a minute and ~1.7 GB (guard against work that
# would not finish; the default 60 elements are converged to 0.1 % below 20 kHz)
MAX_ELEMENTS = 1000
# longest pin per smallest side: beyond, the elements' rotary inertia (rho I le) falls below the
# round-off of their translational mass and the mass matrix is no longer positive definite
MAX_SLENDERNESS = 1000.0
# highest max_frequency of a modal body [Hz]: (2 pi f)^2 stays inside double range (scope guard)
MAX_FREQUENCY = 1e9
# the beam's parameters (defaults: the thesis Sec. 4.3 pin)
BEAM_PARAMS = ParamTable(
    "pin",
    (
        schema.length("length", 0.155, "Pin length from the chuck to the tip face"),
        schema.length("width", 0.013, "Pin cross-section width, sliding direction y"),
        schema.length("depth", 0.013, "Pin cross-section depth, radial direction z (contact line length)"),
        schema.youngs_modulus(241e9),
        schema.density(7843.0),
        schema.poisson_ratio(0.3),
        Param(
            "elements",
            60,
            kind="int",
            lo=4,
            hi=MAX_ELEMENTS,
            doc="Timoshenko beam elements",
            source="MAX_ELEMENTS: the dense eigenproblem of 6006 DOFs takes a minute and ~1.7 GB",
        ),
    ),
)
BEAM_MODES_PARAMS = ParamTable("pin", (schema.max_frequency(20000.0, MAX_FREQUENCY),))
_B = BEAM_PARAMS.defaults()


@dataclass(frozen=True)
class BeamSection:
    """Uniform rectangular beam (SI units). Defaults: thesis Sec. 4.3 pin."""

    length: float = _B["length"]  # free length from the chuck front to the tip [m] (BEAM_PARAMS)
    width: float = _B["width"]  # extent in y (sliding direction) [m]
    depth: float = _B["depth"]  # extent in z (along the contact line) [m]
    youngs_modulus: float = _B["youngs_modulus"]  # [Pa]
    density: float = _B["density"]  # [kg/m^3]
    poisson_ratio: float = _B["poisson_ratio"]  # [-]
    elements: int = _B["elements"]  # number of finite elements along the length

    def __post_init__(self) -> None:
        BEAM_PARAMS.check_fields(self, ("length", "width", "depth"))
        for key in ("width", "depth"):
            if getattr(self, key) > self.length:
                raise ParameterError(
                    f"pin.{key}", getattr(self, key), f"must be <= pin.length = {self.length:g} m (a beam)"
                )
        side = min(self.width, self.depth)
        if self.length > MAX_SLENDERNESS * side:
            raise ParameterError(
                "pin.length",
                self.length,
                f"must be <= {MAX_SLENDERNESS:g} x the smaller side "
                f"{side:g} m = {MAX_SLENDERNESS * side:g} m (slenderness guard)",
            )
        BEAM_PARAMS.check_fields(self, ("youngs_modulus", "density", "poisson_ratio", "elements"))
        ndof = N_NODE_DOF * (self.elements + 1)  # K, M, their free parts and the eigensolver's copies
        check_memory("pin.elements", self.elements, 6 * 8.0 * ndof**2, f"must be an integer in [4, {MAX_ELEMENTS}]")

    @property
    def area(self) -> float:
        return self.width * self.depth

    @property
    def second_moments(self) -> tuple[float, float]:
        """(I for bending in y, I for bending in z) [m^4]."""
        return self.depth * self.width**3 / 12.0, self.width * self.depth**3 / 12.0

    @property
    def shear_coefficient(self) -> float:
        """kappa = 10 (1 + nu) / (12 + 11 nu), rectangle (Cowper, J. Appl. Mech. 33, 1966)."""
        nu = self.poisson_ratio
        return 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu)

    @property
    def torsion_constant(self) -> float:
        b, t = max(self.width, self.depth), min(self.width, self.depth)
        beta = 1.0 / 3.0 * (1.0 - 0.63 * t / b) if b / t > 1.0 + 1e-12 else _TORSION_BETA_SQUARE
        return beta * b * t**3

    @property
    def mass(self) -> float:
        return self.density * self.area * self.length


@dataclass(frozen=True)
class ClampSprings:
    """Springs of the chuck at x = 0 [N/m, N m/rad]; ``inf`` means rigid."""

    translation_y: float = np.inf
    rotation_y: float = np.inf  # acts on psi_v (bending in y)
    translation_z: float = np.inf
    rotation_z: float = np.inf  # acts on psi_w (bending in z)
    torsion: float = np.inf
    axial: float = 0.0  # 0: free to slide on the rails (load carried by the contact)
    carriage_mass: float = 0.0  # lumped mass on the axial DOF at x = 0 [kg]

    def __post_init__(self) -> None:
        for name in ("translation_y", "rotation_y", "translation_z", "rotation_z", "torsion", "axial"):
            v = float(getattr(self, name))
            if np.isnan(v) or v < 0:
                raise ParameterError(f"pin.clamp_{name}", v, "must be >= 0 (inf for rigid)")
        check_nonnegative("pin.carriage_mass", self.carriage_mass, "kg")


@dataclass(frozen=True, eq=False)
class BeamModes:
    """Modes of the beam: frequencies [Hz], mass-normalised shapes on all DOFs."""

    frequencies_hz: np.ndarray
    shapes: np.ndarray  # (n_modes, n_nodes, 6)
    family: tuple[str, ...]  # 'axial', 'bending_y', 'bending_z', 'torsion'
    x: np.ndarray  # node positions [m]

    @property
    def n_modes(self) -> int:
        return int(self.frequencies_hz.shape[0])
