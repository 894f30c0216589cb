"""Complex eigenvalue analysis (CEA) of a linear model: frequencies, real parts, damping
ratios, stability and the dominant modal coordinates of every mode.

Input is one of

* a :class:`~brakesqueal.assembly.pin_on_disc.PinOnDisc`: its connected linear model
  :func:`~brakesqueal.assembly.linear.linear_model` (eq. 4.18 at friction coefficient mu,
  default mu(V = 1) of the contact's friction law, plus the disc's rotation terms at the
  drive speed; ``with_friction_slope`` adds the P0 dmu/dV term). ``rotation=False`` drops
  the rotation terms: :meth:`PinOnDisc.linear_matrices` at speed 0, eq. (4.18) exactly;
* a :class:`~brakesqueal.assembly.linear.StateSpace` (e.g. from
  :func:`~brakesqueal.assembly.export.load_linear_model`);
* a tuple (M, C, K) of a second-order model M q'' + C q' + K q = 0.

Conventions
-----------
* One :class:`Mode` per complex-conjugate pair (the member with Im(lambda) > 0); real
  eigenvalues (overdamped or rigid-body motion, e.g. the pin's axial mode when nothing
  holds it) appear once each, with frequency 0. LAPACK returns exact conjugates and an
  exactly zero imaginary part for real eigenvalues of a real matrix, so Im >= 0 selects
  each mode once.
* ``frequency_hz`` = |Im lambda| / 2 pi, ``real_part_per_s`` = Re lambda,
  ``damping_ratio`` = -Re lambda / |lambda| (0 for lambda = 0).
* ``stable`` is False iff Re lambda > ``neutral_tol`` |lambda| (default 1e-9): an undamped
  mode whose real part is round-off (|Re| ~ 1e-16 |lambda|) counts as stable. A defective
  double eigenvalue (exactly at a lock-in point) is perturbed by ~sqrt(eps) |lambda| ~ 1e-8
  |lambda| and can then show up as unstable; CEA cannot resolve the neutral case there.
* Dominant components: shares |x_j|^2 / sum_k |x_k|^2 of the displacement part x of the
  right eigenvector in the model's coordinates (modal, unit modal masses for the
  pin-on-disc model), sorted, those >= ``min_share`` (default 5 %) and at least the largest.
  Disc coordinates are labelled "(n,m)c", "(n,m)s" or "(n,m)" (n nodal diameters, m nodal
  circles, cos / sin / axisymmetric), pin coordinates by the pin's mode labels
  ("bending_y 2").
"""

from __future__ import annotations

import re
from dataclasses import asdict, dataclass

import numpy as np
from scipy import linalg

from .._linalg import first_order, order_by_share
from ..assembly.linear import StateSpace, linear_model, state_space_structure
from ..assembly.pin_on_disc import PinOnDisc
from ..errors import NumericalError, ParameterError, check_nonnegative

__all__ = ["Component", "Mode", "cea", "cea_report", "state_space_structure", "coordinate_labels"]

_DISC_LABEL = re.compile(r"^\((\d+),(\d+)\)([cs]?)$")


@dataclass(frozen=True)
class Component:
    """One modal coordinate's share of a mode. ``body`` is 'disc', 'pin' or '' (unknown);
    for disc coordinates ``n``, ``m`` and ``kind`` ('c', 's' or '0' for axisymmetric)."""

    name: str
    share: float
    body: str = ""
    n: int | None = None
    m: int | None = None
    kind: str | None = None


@dataclass(frozen=True)
class Mode:
    """One eigenvalue (the Im >= 0 member of its conjugate pair) of the linear model."""

    eigenvalue: complex
    frequency_hz: float
    real_part_per_s: float
    damping_ratio: float
    stable: bool
    components: tuple[Component, ...]

    def as_dict(self) -> dict:
        d = asdict(self)
        d.pop("eigenvalue")
        d["angular_frequency_rad_per_s"] = float(abs(self.eigenvalue.imag))
        d["components"] = [{k: v for k, v in asdict(c).items() if v is not None} for c in self.components]
        return d


# ---------------------------------------------------------------------------------------
def _component(label: str) -> Component:
    """Parse a coordinate label 'disc (3,0)c' / 'pin bending_y 2' / anything."""
    body, _, rest = label.partition(" ")
    if body in ("disc", "pin") and rest:
        if body == "disc":
            m = _DISC_LABEL.match(rest)
            if m:
                return Component(rest, 0.0, "disc", int(m.group(1)), int(m.group(2)), m.group(3) or "0")
        return Component(rest, 0.0, body)
    return Component(label, 0.0)


def coordinate_labels(system) -> list[str]:
    """Names of the coordinates [q_d, q_p] of a PinOnDisc.

    Parameters
    ----------
    system : PinOnDisc
        The assembled model.

    Returns
    -------
    list of str
        'disc (n,m)k' for each disc mode, then 'pin <label>' for each pin mode.
    """
    return [f"disc {lab}" for lab in system.disc.labels] + [f"pin {lab}" for lab in system.pin.labels]


def _labels_of_state_space(ss, q_idx) -> list[str]:
    params = ss.parameters or {}
    labels = params.get("coordinate_labels") or (params.get("extra") or {}).get("coordinate_labels")
    if labels is not None and len(labels) == len(q_idx):
        return [str(x) for x in labels]
    out = []
    for i in q_idx:
        nm = ss.states[i]
        body, _, rest = nm.partition(".")
        if body in ("disc", "pin") and rest.startswith("q"):
            out.append(f"{body} {rest[1:]}")  # disc.q(3,0)c -> disc (3,0)c; pin.q5 -> pin 5
        else:
            out.append(nm)
    return out


def _first_order(M, C, K) -> np.ndarray:
    """:func:`~brakesqueal._linalg.first_order` of (M, C, K) given by a user, checked."""
    M, C, K = (np.asarray(x, float) for x in (M, C, K))
    n = M.shape[0]
    if M.shape != (n, n) or C.shape != (n, n) or K.shape != (n, n):
        raise ParameterError("cea.(M, C, K)", (M.shape, C.shape, K.shape), "must be square matrices of one size")
    try:
        return first_order(M, C, K)
    except np.linalg.LinAlgError:
        raise ParameterError("cea.M", "singular", "the mass matrix must be invertible") from None


def _prepare(model, mu, with_friction_slope, rotation, labels):
    """(A, displacement indices, labels, description dict)."""
    info: dict = {}
    if isinstance(model, PinOnDisc):
        law = model.contact.friction
        mu_v = float(law.mu(np.array(1.0))) if mu is None else check_nonnegative("mu", mu)
        info = {
            "friction_coefficient": mu_v,
            "friction_coefficient_source": "mu(V=1) of the friction law" if mu is None else "given",
            "friction_slope_included": bool(with_friction_slope),
        }
        if rotation:
            ss = linear_model(model, mu_v, with_friction_slope)
            A = ss.A
            q_idx = np.r_[0 : model.nd, 2 * model.nd : 2 * model.nd + model.np_]
            info["model"] = "eq. (4.18) at mu plus the disc rotation terms at the drive speed (linear_model)"
            info["speed_rad_per_s"] = float(model.drive.speed(0.0))
        else:
            if with_friction_slope:
                raise ParameterError(
                    "with_friction_slope",
                    True,
                    "needs the rotating model (rotation=True): the slope term refers to the sliding speed",
                )
            A = _first_order(*model.linear_matrices(mu_v, 0.0))
            n = model.n
            q_idx = np.arange(n)
            info["model"] = "eq. (4.18) at mu, non-rotating disc (PinOnDisc.linear_matrices)"
            info["speed_rad_per_s"] = 0.0
        return A, q_idx, labels or coordinate_labels(model), info
    for key, value, default in (
        ("mu", mu, None),
        ("with_friction_slope", with_friction_slope, False),
        ("rotation", rotation, True),
    ):
        if value != default:
            raise ParameterError(
                key, value, "applies only to a PinOnDisc system; a state space or (M, C, K) is analysed as it is"
            )
    if isinstance(model, StateSpace):
        A = np.asarray(model.A, float)
        st = state_space_structure(A)
        if st is None:  # not second order: every state is a coordinate
            q_idx = np.arange(A.shape[0])
        else:
            q_idx = st[0]
        info["model"] = f"state space '{model.name}'"
        return A, q_idx, labels or _labels_of_state_space(model, q_idx), info
    if isinstance(model, (tuple, list)) and len(model) == 3:
        A = _first_order(*model)
        n = A.shape[0] // 2
        info["model"] = "second-order model (M, C, K)"
        return A, np.arange(n), labels or [f"q{k + 1}" for k in range(n)], info
    raise ParameterError("cea.model", type(model).__name__, "must be a PinOnDisc, a StateSpace or a tuple (M, C, K)")


def _analyse(A, q_idx, labels, neutral_tol, min_share) -> list[Mode]:
    if A.size == 0:
        return []
    if not np.all(np.isfinite(A)):
        raise NumericalError("CEA: the system matrix holds NaN or inf")
    if len(labels) != len(q_idx):
        raise ParameterError("cea.labels", len(labels), f"needs one label per coordinate ({len(q_idx)})")
    lam, vec = linalg.eig(A)
    parsed = [_component(lab) for lab in labels]
    modes = []
    for k in np.flatnonzero(lam.imag >= 0.0):
        z = complex(lam[k])
        x = vec[q_idx, k]
        w = np.abs(x) ** 2
        share = w / w.sum() if w.sum() > 0 else w
        order = order_by_share(share)
        keep = [j for j in order if share[j] >= min_share] or [order[0]]
        comps = tuple(
            Component(parsed[j].name, float(share[j]), parsed[j].body, parsed[j].n, parsed[j].m, parsed[j].kind)
            for j in keep
        )
        mag = abs(z)
        modes.append(
            Mode(
                z,
                abs(z.imag) / (2 * np.pi),
                z.real,
                -z.real / mag if mag > 0 else 0.0,
                not (z.real > neutral_tol * mag),
                comps,
            )
        )
    modes.sort(key=lambda md: (md.frequency_hz, md.real_part_per_s))
    return modes


def cea(
    model,
    mu: float | None = None,
    *,
    with_friction_slope: bool = False,
    rotation: bool = True,
    labels: list[str] | None = None,
    neutral_tol: float = 1e-9,
    min_share: float = 0.05,
) -> list[Mode]:
    """Modes of ``model`` sorted by frequency (module docstring for inputs and conventions):
    the eigenvalues of the first-order form of eq. (4.18).

    Parameters
    ----------
    model : PinOnDisc, LinearModel or state-space model
        What to analyse (module docstring).
    mu : float or None
        Friction coefficient of the linearisation (PinOnDisc only; None: the model's).
    with_friction_slope : bool
        Include the friction law's slope dmu/dV (damping-like term; PinOnDisc only).
    rotation : bool
        Include the disc's rotation terms (gyroscopic, centrifugal; PinOnDisc only).
    labels : list of str or None
        Coordinate names overriding the model's ('disc (3,0)c', 'pin bending_y 2', free text).
    neutral_tol : float
        A mode is unstable iff Re(lambda) > ``neutral_tol`` |lambda|.
    min_share : float
        Smallest share of a coordinate in a mode's description [-].

    Returns
    -------
    list of Mode
        The modes (frequency, real part, damping ratio, stability, components).
    """
    neutral_tol = check_nonnegative("neutral_tol", neutral_tol)
    min_share = check_nonnegative("min_share", min_share)
    A, q_idx, labs, _ = _prepare(model, mu, with_friction_slope, rotation, labels)
    return _analyse(A, q_idx, labs, neutral_tol, min_share)


def cea_report(
    model,
    mu: float | None = None,
    *,
    with_friction_slope: bool = False,
    rotation: bool = True,
    labels: list[str] | None = None,
    neutral_tol: float = 1e-9,
    min_share: float = 0.05,
) -> dict:
    """:func:`cea` as a JSON-able dict: the model, mu, counts, the least stable mode and all modes.

    Parameters
    ----------
    model, mu, with_friction_slope, rotation, labels, neutral_tol, min_share
        As :func:`cea`.

    Returns
    -------
    dict
        The model facts, ``n_states``, ``n_modes``, the stability rule, ``unstable_count``,
        ``unstable_modes`` (least stable first), ``least_stable`` and ``modes``.
    """
    neutral_tol = check_nonnegative("neutral_tol", neutral_tol)
    min_share = check_nonnegative("min_share", min_share)
    A, q_idx, labs, info = _prepare(model, mu, with_friction_slope, rotation, labels)
    modes = _analyse(A, q_idx, labs, neutral_tol, min_share)
    out = dict(info)
    out.update(
        {
            "n_states": int(A.shape[0]),
            "n_modes": len(modes),
            "neutral_tolerance": neutral_tol,
            "min_share": min_share,
            "stability_rule": "unstable iff Re(lambda) > neutral_tolerance |lambda|",
            "unstable_count": sum(not md.stable for md in modes),
        }
    )
    out["unstable_modes"] = [
        md.as_dict() for md in sorted((m for m in modes if not m.stable), key=lambda m: -m.real_part_per_s)
    ]
    out["least_stable"] = max(modes, key=lambda m: m.real_part_per_s).as_dict() if modes else None
    out["modes"] = [md.as_dict() for md in modes]
    return out
