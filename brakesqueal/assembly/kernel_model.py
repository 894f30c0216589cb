"""The compiled kernel's model of a system (``bs_model`` of ``_kernel_structs.h``): its arrays,
the propagators of every step level at a speed and their modal form.

With x' = A x + B (Bu u + f) (module comment of ``_kernel.c``), the propagators of a step h are
those of the first-order hold, x1 = Phi x0 + Gs g0 + Ge g1, from one augmented matrix exponential
at the smallest step (:func:`~brakesqueal.components.fmu_units.foh_discretisation`) and repeated
doubling to the larger ones; the kernel's fields are named by these symbols (``GeBu`` = Ge Bu,
``CyGeBu`` = Cy Ge Bu: the contact outputs y = Cy x per unit end input). The arrays are kept
here under the names of the fields they back (the checkpoint fingerprint is taken over them).
"""

from __future__ import annotations

import ctypes

import numpy as np

from ..components.contact import contact_matrices
from ..components.fmu_units import foh_discretisation
from ..errors import ParameterError
from .kernel import LAW_IDS, MAXR, KernelSizes, Model, load_kernel
from .modal_form import modal_arrays
from .stepper_options import StepperOptions

__all__ = ["KernelModel", "contact_law", "node_count"]

# the keys of modal_form.modal_arrays and the bs_model fields they fill
_MODAL_FIELDS = {
    "Lam": "Phi_blocks",
    "Gsum": "GsBu_modal",
    "Geum": "GeBu_modal",
    "Gsrm": "GsBu_Ur_modal",
    "Germ": "GeBu_Ur_modal",
    "glm": "load_response_modal",
    "Gefm": "Ge_disc_modal",
    "Gsfm": "Gs_disc_modal",
    "A2m": "A_accel_modal",
    "Tq": "T_disc_q",
    "Tv": "T_disc_v",
    "Cm": "C_modal",
    "T": "T",
    "Ti": "T_inv",
    "Un": "Un",
    "Uv": "Uv",
}


def contact_law(system):
    """The contact law's settings of a system.

    Parameters
    ----------
    system : PinOnDisc or NodalBrake or DiscBrake
        The model (``system.force_law.contact``).

    Returns
    -------
    ContactLine or area contact
        Its friction, unilateral, min_reference_speed and damping_onset.
    """
    return system.force_law.contact


def node_count(system) -> int:
    """The contact nodes of a system.

    Parameters
    ----------
    system : PinOnDisc or NodalBrake or DiscBrake
        The model.

    Returns
    -------
    int
        Its number of contact nodes.
    """
    return int(np.size(system.radii))


def _inputs_per_node(system, unilateral: bool, gap) -> int:
    """1 (friction mu P~), 2 (and the normal correction P - P~) or 3 (and T - T~)."""
    tangential = bool(np.any(system.kt) or np.any(system.ct))
    k = 1 + (2 if unilateral else 0) if tangential else (2 if unilateral else 1)
    return max(k, 2) if gap is not None else k  # P - P~ = k_n gap in contact: the normal input is needed


class KernelModel:
    """The ``bs_model`` of ``system`` (a :class:`~.pin_on_disc.PinOnDisc` or any model with its
    interface) for the stepper's options, largest step ``h0`` and kernel build ``sizes`` (None:
    the smallest that holds the model, :meth:`.kernel.KernelSizes.fitting`); :meth:`build` sets
    the propagators of a speed."""

    def __init__(self, system, options: StepperOptions, h0: float, sizes: KernelSizes | None = None):
        self.system, self.options = system, options
        n, nd, nc = system.n, system.nd, node_count(system)
        masses = system.disc.masses
        self.unilateral = bool(contact_law(system).unilateral)  # nodes carry no tension
        gap = getattr(system.force_law, "offset", None)  # the law's unloaded compression
        self.gap = gap if gap is not None and np.any(gap) else None
        self.inputs_per_node = _inputs_per_node(system, self.unilateral, self.gap)
        unknowns = self.inputs_per_node * nc
        fit = KernelSizes.fitting(n, nd, nc, unknowns, len(masses))
        if sizes is not None and not (
            n <= sizes.maxn and nd <= sizes.maxnd and nc <= sizes.maxnc and unknowns + len(masses) <= sizes.maxm
        ):
            raise ParameterError("sizes", sizes, f"must hold the model (e.g. {fit})")
        self.sizes = fit if sizes is None else sizes
        self.h0 = float(h0)
        self.h_min = self.h0 / 2 ** (options.levels - 1)
        self.lib = load_kernel(sizes=self.sizes)
        self.arrays: dict = {}
        self.omega_ref: float | None = None
        self.modal_pending = None
        self._static(system, masses)

    def _keep(self, name, a, dtype=float):
        """Keep ``a`` (contiguous, of ``dtype``) under the field's name; returns its pointer."""
        a = np.ascontiguousarray(a, dtype=dtype)
        self.arrays[name] = a
        return a.ctypes.data_as(ctypes.POINTER(ctypes.c_int if dtype == np.intc else ctypes.c_double))

    def _static(self, system, masses) -> None:
        """The fields that do not depend on the speed: sizes, contact data, options."""
        o, n, nd, nc, k = self.options, system.n, system.nd, node_count(system), self.inputs_per_node
        Z = np.zeros_like(system.Wn)
        self.Bu = np.hstack([-system.Vt.T, system.Wn.T, system.Vt.T][:k])
        self.Cy = np.block([[system.Wn, Z], [Z, system.Wn], [system.Vt, Z], [Z, system.Vt]])
        law = contact_law(system)
        ident, names = LAW_IDS[law.friction.name]
        disc = system.disc
        self.phi_load = np.concatenate([np.zeros(nd), system.phi_load])
        W = np.array(disc._mass_W).reshape(len(masses), nd) if masses else np.zeros((1, nd))
        m = Model(
            n_modes=n,
            n_disc_modes=nd,
            n_nodes=nc,
            inputs_per_node=k,
            n_masses=len(masses),
            n_levels=o.levels,
            law_id=ident,
            unilateral=int(self.unilateral),
        )
        for name, a in (
            ("Wn_cm", system.Wn.T),
            ("Vt_cm", system.Vt.T),
            ("Bu", self.Bu),
            ("k_normal", system.kn),
            ("c_normal", system.cn),
            ("k_tangential", system.kt),
            ("c_tangential", system.ct),
            ("radii", system.radii),
            ("law_params", [float(getattr(law.friction, p)) for p in names]),
            ("phi_load", self.phi_load),
            ("mass_amplitudes", W),
            ("G_pair", disc._G),
            ("two_zeta_omega", 2.0 * disc.zeta * disc.omega),
            ("mass", [mm.mass for mm in masses] or [0.0]),
            ("mass_angle0", [mm.angle for mm in masses] or [0.0]),
        ):
            setattr(m, name, self._keep(name, a))
        if self.gap is not None:
            m.gap = self._keep("gap", self.gap)
        m.mode_diameters = self._keep("mode_diameters", disc.n, np.intc)
        m.mode_kind = self._keep("mode_kind", disc.kind, np.intc)
        m.h_min, m.min_ref_speed, m.damping_onset = self.h_min, law.min_reference_speed, law.damping_onset
        m.rtol, m.atol, m.newton_tol, m.max_newton = o.rtol, o.atol, o.newton_tol, o.max_newton
        m.chord_factor = o.chord_factor
        m.accept_level = int(min(o.levels - 1, max(0, np.ceil(np.log2(self.h0 / o.min_step) - 1e-9))))
        m.mass_dtheta = self._mass_dtheta(o.mass_taylor_tol, disc.n)
        self.Ur = self._friction_range(system) if o.low_rank and k <= 2 else np.zeros((nc, 0))
        m.lin_start = int(o.linear_start)
        m.friction_rank = self.Ur.shape[1]
        m.Ur = self._keep("Ur", self.Ur)
        self.model = m

    @staticmethod
    def _mass_dtheta(tol: float, mode_n) -> float:
        """Largest rotation [rad] from the reference angle of the masses' second-order expansions:
        the remainder (n_max |d|)^3 / 6 of a harmonic cos(n theta), n <= n_max, at tol
        (_kernel_mass.c); without nodal diameters the shapes are constant (any range: 1 rad)."""
        n_max = int(np.max(mode_n, initial=0))
        if tol == 0.0:
            return 0.0
        return float(np.cbrt(6.0 * tol) / n_max) if n_max > 0 else 1.0

    @staticmethod
    def _friction_range(system) -> np.ndarray:
        """Orthonormal Ur (N_c x r) with Vt = Ur Ur^T Vt: the friction forces z reach the modes
        only through Ur^T z (r = 2 for a rigid pin tip: translation and rocking); empty when
        r > MAXR."""
        U, sv, _ = np.linalg.svd(system.Vt, full_matrices=False)
        r = int(np.sum(sv > 1e-12 * sv[0])) if sv.size and sv[0] > 0 else 0
        return U[:, :r] if 0 < r <= MAXR else np.zeros((node_count(system), 0))

    def _linear_system(self, speed: float) -> np.ndarray:
        """A of the tuned structure with the linear contact springs and dampers at ``speed``."""
        s = self.system
        M, C, K = s.structural_matrices(speed=speed)
        if s.disc.masses:  # the tuned disc's block (the masses enter as point forces)
            nd = s.nd
            M, C, K = M.copy(), C.copy(), K.copy()
            M[:nd, :nd], C[:nd, :nd], K[:nd, :nd] = s.disc.with_masses(()).structural_matrices(speed)
        if not np.allclose(M, np.eye(s.n), rtol=0, atol=1e-12):
            raise ParameterError(
                "disc.modal_file", "mass matrix", "the exponential solver needs mass-normalised modes (M = I)"
            )
        Cc, Kc = contact_matrices(s.Wn, s.Vt, s.kn, s.cn, s.kt, s.ct, 0.0)  # the springs and dampers
        K, C = K + Kc, C + Cc
        n = s.n
        return np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])

    def build(self, speed: float, modal_now: bool = True) -> None:
        """Propagators of every step level at ``speed``: expm at the smallest step, then doubling
        (Phi(2h) = Phi^2, Gamma0(2h) = Phi Gamma0 + Gamma0, G1(2h) = Phi G1 + h Gamma0 + G1).

        Parameters
        ----------
        speed : float
            Disc speed Omega [rad/s] the propagators hold (``omega_ref``).
        modal_now : bool
            Their modal form now, or (False) before the first step that uses it
            (:meth:`ensure_modal`).
        """
        s, o = self.system, self.options
        n, nd, nc = s.n, s.nd, node_count(s)
        A = self._linear_system(speed)
        h = self.h_min
        Phi, G0, G1 = foh_discretisation(A, np.vstack([np.zeros((n, n)), np.eye(n)]), h)
        levels = []
        for _ in range(o.levels):
            Ge = G1 / h
            levels.append((Phi, G0 - Ge, Ge))
            Phi, G0, G1 = Phi @ Phi, Phi @ G0 + G0, Phi @ G1 + h * G0 + G1
            h *= 2.0
        levels.reverse()  # level 0 = largest step
        stack: dict[str, list] = {}
        Bu, Cy, Ur = self.Bu, self.Cy, self.Ur
        for Phi, Gs, Ge in levels:
            GeBu, G0Bu = Ge @ Bu, (Gs + Ge) @ Bu
            # column-major ("transposed") where the kernel multiplies in axpy form
            for k, a in (
                ("Phi", Phi.T),
                ("GsBu", (Gs @ Bu).T),
                ("GeBu", GeBu.T),
                ("Gs", Gs.T),
                ("Ge", Ge.T),
                ("CyGeBu", Cy @ GeBu),
                ("CyGe_disc", Cy @ Ge[:, :nd]),
                ("load_response", np.stack([Gs @ self.phi_load, Ge @ self.phi_load])),
                ("G0Bu", G0Bu.T),
                ("CyG0Bu", Cy @ G0Bu),
                ("CyGeBu_cm", (Cy @ GeBu).T),
                ("CyG0Bu_cm", (Cy @ G0Bu).T),
                ("Lr", (Cy @ GeBu[:, :nc]) @ Ur if Ur.size else np.zeros(1)),
                ("GsBu_Ur", ((Gs @ Bu[:, :nc]) @ Ur).T if Ur.size else np.zeros(1)),
                ("GeBu_Ur", (GeBu[:, :nc] @ Ur).T if Ur.size else np.zeros(1)),
                ("G0_disc", (Gs + Ge)[:, :nd].T),
            ):
                stack.setdefault(k, []).append(a)
        for k, a in stack.items():
            setattr(self.model, k, self._keep(k, np.stack(a)))
        self.model.A_accel = self._keep("A_accel", A[n:, :])
        # the masses' expansion coefficients (_kernel_mass.c) of these propagators, none yet: a work
        # array, not part of the model's arrays (checkpoint fingerprint)
        self._mass_cache = np.zeros(max(1, self.lib.bs_mass_cache_len(ctypes.byref(self.model))))
        self.model.mass_cache = self._mass_cache.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        self.model.omega_ref = self.omega_ref = float(speed)
        self.model.modal = 0
        self.modal_pending = (A, levels) if o.modal else None
        if modal_now:
            self.ensure_modal()

    def ensure_modal(self) -> bool:
        """The modal form of the current propagators (:meth:`build` defers it on rebuilds: a step
        uses it only at their speed with zero acceleration, which a stop never has).

        Returns
        -------
        bool
            True if it was set now (the stepper's modal state is then stale).
        """
        if self.modal_pending is None:
            return False
        (A, levels), s = self.modal_pending, self.system
        self.modal_pending = None
        modal = modal_arrays(
            A, levels, self.Bu, self.Ur, self.phi_load, self.Cy, self.inputs_per_node > 2, s.nd if s.disc.masses else 0
        )
        self.model.modal = int(modal is not None)
        for k, a in (modal or {}).items():
            setattr(self.model, _MODAL_FIELDS[k], self._keep(_MODAL_FIELDS[k], a))
        if modal is not None:
            self.model.rank_normal, self.model.rank_tangential = modal["Un"].shape[1], modal["Uv"].shape[1]
        return True
