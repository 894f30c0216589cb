"""The linear friction-contact model of the energy analysis (thesis eq. 4.18): structural
matrices M, C, K of the disc and pin modes, the contact's compression and slip per unit q
(Wn, Vt) and its nodal coefficients, the coupled matrices at a friction coefficient mu

    M q'' + (C + Wn^T c_n Wn + mu Vt^T c_n Wn + Vt^T c_t Vt) q'
          + (K + Wn^T k_n Wn + mu Vt^T k_n Wn + Vt^T k_t Vt) q = 0,

its complex modes, and a :class:`~brakesqueal.assembly.pin_on_disc.PinOnDisc` with another
contact or damping that shares the modal models. The energy flow of the modes is in
:mod:`brakesqueal.analysis.energy`.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np
from scipy import linalg

from .._linalg import first_order
from ..components.contact import contact_matrices
from ..errors import ParameterError

__all__ = ["LinearContactModel", "with_changes", "as_linear_model"]


@dataclass(frozen=True, eq=False)
class LinearContactModel:
    """Linear friction-contact model in the form used by :class:`PinOnDisc` (eq. 4.18).

    ``M, C, K``: structural matrices (n x n); ``Wn, Vt``: compression and slip per unit q
    (nodes x n); ``kn, cn, kt, ct``: nodal contact coefficients; the first ``nd``
    coordinates are the disc's (v_d = Vt[:, :nd] q_d, v_p = -Vt[:, nd:] q_p).
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    Wn: np.ndarray
    Vt: np.ndarray
    kn: np.ndarray
    cn: np.ndarray
    kt: np.ndarray
    ct: np.ndarray
    nd: int
    labels: tuple = ()
    radii: np.ndarray | None = None

    def __post_init__(self):
        n = self.M.shape[0]
        for key in ("M", "C", "K"):
            if np.shape(getattr(self, key)) != (n, n):
                raise ParameterError(f"model.{key}", np.shape(getattr(self, key)), f"must be ({n}, {n})")
        nc = np.shape(self.Wn)[0]
        for key in ("Wn", "Vt"):
            if np.shape(getattr(self, key)) != (nc, n):
                raise ParameterError(f"model.{key}", np.shape(getattr(self, key)), f"must be ({nc}, {n})")
        for key in ("kn", "cn", "kt", "ct"):
            if np.shape(getattr(self, key)) != (nc,):
                raise ParameterError(f"model.{key}", np.shape(getattr(self, key)), f"must be ({nc},)")
        if not 0 <= self.nd <= n:
            raise ParameterError("model.nd", self.nd, f"must be in [0, {n}]")
        if not np.allclose(self.M, self.M.T, rtol=0, atol=1e-14 * np.abs(self.M).max()):
            raise ParameterError("model.M", "non-symmetric", "the mass matrix must be symmetric")

    @classmethod
    def from_system(cls, system, speed: float = 0.0) -> "LinearContactModel":
        """From a :class:`~brakesqueal.assembly.pin_on_disc.PinOnDisc` (disc at ``speed``
        [rad/s], 0: eq. 4.18)."""
        M, C, K = system.structural_matrices(speed=speed)
        labels = tuple(f"disc {lab}" for lab in system.disc.labels) + tuple(f"pin {lab}" for lab in system.pin.labels)
        return cls(
            M,
            C,
            K,
            system.Wn,
            system.Vt,
            system.kn,
            system.cn,
            system.kt,
            system.ct,
            system.nd,
            labels,
            np.asarray(system.radii),
        )

    @property
    def n(self) -> int:
        return self.M.shape[0]

    @property
    def nodes(self) -> int:
        return self.Wn.shape[0]

    @property
    def disc_tangential(self) -> bool:
        """Whether the disc moves in the sliding direction at the contact."""
        return bool(np.any(self.Vt[:, : self.nd] != 0.0))

    def matrices(self, mu: float):
        """(M, C, K) of the coupled model at friction coefficient mu (eq. 4.18)."""
        Cc, Kc = contact_matrices(self.Wn, self.Vt, self.kn, self.cn, self.kt, self.ct, mu)
        return self.M, self.C + Cc, self.K + Kc

    def conservative_stiffness(self) -> np.ndarray:
        """K_c = sym(K_s) + Wn^T k_n Wn + Vt^T k_t Vt (the energy's stiffness)."""
        _, Kc = contact_matrices(self.Wn, self.Vt, self.kn, self.cn, self.kt, self.ct, 0.0)
        return 0.5 * (self.K + self.K.T) + Kc

    def modes(self, mu: float):
        """Eigenvalues with Im > 0 (ascending frequency) and their q-eigenvectors (columns).
        Real eigenvalues (overdamped or static modes) are left out."""
        n = self.n
        lam, vec = linalg.eig(first_order(*self.matrices(mu)))
        keep = lam.imag > 1e-9 * np.abs(lam).max()
        lam, vec = lam[keep], vec[:n, keep]
        order = np.argsort(lam.imag)
        return lam[order], vec[:, order]


def with_changes(
    system,
    *,
    contact=None,
    pin_damping: float | None = None,
    disc_damping: float | None = None,
    disc_tangential_coupling: bool | None = None,
):
    """A :class:`PinOnDisc` sharing ``system``'s disc and pin modes, with another contact
    (a :class:`ContactLine`), pin / disc modal damping ratios set to a constant, or the
    disc's tangential coupling switched. Saves the pin's clamp calibration (tens of
    seconds); equal to rebuilding the scenario with the same changes, because neither
    the contact nor the damping ratios enter the modal models.

    Parameters
    ----------
    system : PinOnDisc
        The model whose disc and pin modes are shared.
    contact : ContactLine or None
        Another contact line (None: the system's).
    pin_damping, disc_damping : float or None
        Modal damping ratio of every pin / disc mode [-] (None: unchanged).
    disc_tangential_coupling : bool or None
        Switch the disc's tangential coupling (None: unchanged).

    Returns
    -------
    PinOnDisc
    """
    from ..assembly.pin_on_disc import PinOnDisc

    pin, disc = system.pin, system.disc
    if pin_damping is not None:
        pin = copy.copy(pin)
        pin.zeta = np.full_like(system.pin.zeta, float(pin_damping))
    if disc_damping is not None:
        disc = copy.copy(disc)
        disc.zeta = np.full_like(system.disc.zeta, float(disc_damping))
    return PinOnDisc(
        disc,
        pin,
        contact if contact is not None else system.contact,
        system.static_load,
        system.drive,
        system.disc_tangential_coupling if disc_tangential_coupling is None else disc_tangential_coupling,
    )


def as_linear_model(obj, speed=0.0) -> LinearContactModel:
    """``obj`` itself if a :class:`LinearContactModel`, else the model of the system ``obj``.

    Parameters
    ----------
    obj : LinearContactModel or PinOnDisc
        The model.
    speed : float
        Disc speed of the linearisation [rad/s] (0: eq. 4.18); for a PinOnDisc only.

    Returns
    -------
    LinearContactModel
    """
    return obj if isinstance(obj, LinearContactModel) else LinearContactModel.from_system(obj, speed)
