"""Tool-neutral modal data: frequencies, damping and mass-normalised shapes at points.

This is what a supplier's FE or modal-test tool gives (UFF datasets 2411 + 55) and
what the disc and pin components can be built from instead of the analytic models.

Conventions
-----------
* Shapes are mass-normalised (modal mass 1 kg), displacement components
  [m / (kg^0.5 m)] = [1/sqrt(kg)] per unit modal coordinate, in the component's
  own Cartesian frame (disc: x, y in the disc plane, z out of plane towards the pin;
  pin: x along the pin towards the disc, y sliding direction, z along the contact line).
* Points are identified by positive integer ids (UFF node labels) with coordinates [m].
* Disc modes carry their nodal-diameter count ``n``, nodal-circle count ``m`` and
  ``kind`` ('c' cosine, 's' sine, '0' axisymmetric); other components use n = m = -1
  and kind = '-'.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError

__all__ = ["ModalData"]

_KINDS = ("c", "s", "0", "-")


@dataclass(frozen=True, eq=False)
class ModalData:
    """Modal model of one component.

    Attributes
    ----------
    frequencies_hz : (n_modes,) natural frequencies [Hz], ascending not required
    damping_ratios : (n_modes,) viscous modal damping ratios [-]
    point_ids : (n_points,) node labels
    point_coords : (n_points, 3) node coordinates [m]
    shapes : (n_modes, n_points, 3) mass-normalised shapes [1/sqrt(kg)]
    mode_n, mode_m : (n_modes,) nodal diameters / circles (-1 if not applicable)
    mode_kind : (n_modes,) 'c', 's', '0' or '-'
    name : component name ("disc", "pin", ...)
    description : free text (origin of the data)
    """

    frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    point_ids: np.ndarray
    point_coords: np.ndarray
    shapes: np.ndarray
    mode_n: np.ndarray
    mode_m: np.ndarray
    mode_kind: tuple[str, ...]
    name: str = "component"
    description: str = ""
    units: dict = field(default_factory=lambda: {"length": "m", "shape": "1/sqrt(kg)", "frequency": "Hz"})

    def __post_init__(self) -> None:
        f = np.asarray(self.frequencies_hz, float)
        nm = f.shape[0] if f.ndim == 1 else -1
        if f.ndim != 1 or nm == 0:
            raise ParameterError("modal_data.frequencies_hz", f.shape, "must be a non-empty 1-D array")
        if not np.all(np.isfinite(f)) or np.any(f < 0):
            raise ParameterError(
                "modal_data.frequencies_hz", f[~np.isfinite(f) | (f < 0)][:3], "must be finite and >= 0 Hz"
            )
        z = np.asarray(self.damping_ratios, float)
        if z.shape != (nm,) or not np.all(np.isfinite(z)) or np.any(z < 0) or np.any(z >= 1):
            raise ParameterError("modal_data.damping_ratios", z, f"must be {nm} values in [0, 1)")
        ids = np.asarray(self.point_ids, int)
        xyz = np.asarray(self.point_coords, float)
        npnt = ids.shape[0]
        if ids.ndim != 1 or len(set(ids.tolist())) != npnt:
            raise ParameterError("modal_data.point_ids", ids[:5], "must be unique integers")
        if xyz.shape != (npnt, 3) or not np.all(np.isfinite(xyz)):
            raise ParameterError("modal_data.point_coords", xyz.shape, f"must be finite, shape ({npnt}, 3)")
        s = np.asarray(self.shapes, float)
        if s.shape != (nm, npnt, 3) or not np.all(np.isfinite(s)):
            raise ParameterError("modal_data.shapes", s.shape, f"must be finite, shape ({nm}, {npnt}, 3)")
        n = np.asarray(self.mode_n, int)
        m = np.asarray(self.mode_m, int)
        if n.shape != (nm,) or m.shape != (nm,):
            raise ParameterError("modal_data.mode_n", n.shape, f"mode_n and mode_m need {nm} values")
        kinds = tuple(self.mode_kind)
        if len(kinds) != nm or any(k not in _KINDS for k in kinds):
            raise ParameterError("modal_data.mode_kind", kinds[:5], f"{nm} values from {_KINDS}")
        for name, val in (
            ("frequencies_hz", f),
            ("damping_ratios", z),
            ("point_ids", ids),
            ("point_coords", xyz),
            ("shapes", s),
            ("mode_n", n),
            ("mode_m", m),
            ("mode_kind", kinds),
        ):
            object.__setattr__(self, name, val)

    @property
    def n_modes(self) -> int:
        return int(self.frequencies_hz.shape[0])

    @property
    def n_points(self) -> int:
        return int(self.point_ids.shape[0])

    def mode_labels(self) -> list[str]:
        """Human-readable labels: "(n,m)c" for disc modes, "mode k" otherwise."""
        out = []
        for k in range(self.n_modes):
            if self.mode_kind[k] in ("c", "s", "0"):
                suffix = "" if self.mode_kind[k] == "0" else self.mode_kind[k]
                out.append(f"({self.mode_n[k]},{self.mode_m[k]}){suffix}")
            else:
                out.append(f"mode {k + 1}")
        return out

    def subset(self, mask: np.ndarray) -> "ModalData":
        """Modes where ``mask`` is True (e.g. frequency band selection)."""
        mask = np.asarray(mask, bool)
        return ModalData(
            self.frequencies_hz[mask],
            self.damping_ratios[mask],
            self.point_ids,
            self.point_coords,
            self.shapes[mask],
            self.mode_n[mask],
            self.mode_m[mask],
            tuple(k for k, keep in zip(self.mode_kind, mask) if keep),
            self.name,
            self.description,
        )

    def point_index(self, coords: np.ndarray, tol: float = 1e-6) -> np.ndarray:
        """Indices of the stored points at ``coords`` (k, 3) within ``tol`` [m]."""
        coords = np.atleast_2d(np.asarray(coords, float))
        d = np.linalg.norm(self.point_coords[None, :, :] - coords[:, None, :], axis=2)
        idx = np.argmin(d, axis=1)
        far = d[np.arange(len(idx)), idx] > tol
        if np.any(far):
            bad = coords[far][0]
            raise ParameterError(
                f"{self.name}.modal_file",
                tuple(np.round(bad, 6)),
                f"the file has no node within {tol:g} m of this required point",
            )
        return idx
