"""The naive stability map (thesis Ch. 4): every grid point assembled with
:meth:`PinOnDisc.linear_matrices` (eq. 4.18) and solved by ``scipy.linalg.eig`` of the
first-order state matrix. The independent check of the fast path
:func:`brakesqueal.analysis.maps.stability_map`, point by point (tests, benchmark).
"""

from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np
from scipy import linalg

from ..errors import ParameterError
from .affine import _canonical, _check_axis
from .map_result import StabilityMap

__all__ = ["reference_map"]


def reference_map(system, x, y=None, fixed: dict | None = None, *, speed: float = 0.0, points=None) -> StabilityMap:
    """The naive loop: for every grid point set the contact parameters on a copy of the
    :class:`PinOnDisc` (a new one per inclination / location), assemble with
    :meth:`PinOnDisc.linear_matrices` and solve ``scipy.linalg.eig`` of the state matrix.
    ``points``: optional list of flat indices (iy * nx + ix) to compute (the rest stays
    nan), to time a subsample. Returns a :class:`StabilityMap` without tracking.

    Parameters
    ----------
    system : PinOnDisc
        The model.
    x, y : (str, array_like)
        Parameter name (or alias) and strictly increasing values of each axis (y None: one row).
    fixed : dict or None
        Values of other contact parameters (and ``location``).
    speed : float
        Disc speed [rad/s] (0: eq. 4.18).
    points : list of int or None
        Flat indices iy * nx + ix to compute (None: all).

    Returns
    -------
    StabilityMap
        Eigenvalues [1/s] (ny, nx, 2 n), nan where not computed; no tracking.

    Raises
    ------
    ParameterError
        ``system`` is not a PinOnDisc, or a bad axis.
    """
    from ..assembly.pin_on_disc import PinOnDisc

    if not isinstance(system, PinOnDisc):
        raise ParameterError("system", type(system).__name__, "reference_map needs a PinOnDisc")
    xname, xv = _check_axis(x, "x")
    yname, yv = (None, np.array([np.nan])) if y is None else _check_axis(y, "y")
    c = system.contact
    values = _contact_values(c, fixed)
    share = c.length_shares(system.pin.depth)
    n = system.n
    ny, nx = yv.size, xv.size
    eig = np.full((ny, nx, 2 * n), np.nan + 0j)
    systems: dict = {}
    flat = range(ny * nx) if points is None else points
    for p in flat:
        iy, ix = divmod(int(p), nx)
        v = dict(values)
        v[xname] = xv[ix]
        if yname is not None:
            v[yname] = yv[iy]
        key = (v["inclination_deg"], v["location"])
        if key not in systems:
            systems[key] = _system_with_line(system, *key)
        eig[iy, ix] = _point_eigenvalues(systems[key], v, share, speed)
    return StabilityMap(
        xname,
        xv,
        yname,
        yv,
        {k: (None if k in (xname, yname) else w) for k, w in values.items()},
        None,
        eig,
        info={"n_dof": n, "n_solved": n, "method": "naive loop, scipy.linalg.eig"},
    )


def _contact_values(c, fixed) -> dict:
    """The contact parameters of the contact ``c`` by canonical name (and ``location``),
    overridden by ``fixed``."""
    values = {
        "friction_coefficient": float(c.friction.mu(np.array(1.0))),
        "normal_stiffness_per_length": c.normal_stiffness_per_length,
        "tangential_stiffness_per_length": c.tangential_stiffness_per_length,
        "normal_damping_per_length": c.normal_damping_per_length,
        "tangential_damping_per_length": c.tangential_damping_per_length,
        "inclination_deg": c.inclination_deg,
        "location": c.location,
    }
    for k, v in (fixed or {}).items():
        values["location" if k == "location" else _canonical(k, "fixed")] = v
    return values


def _system_with_line(system, inclination_deg, location):
    """``system`` itself if its contact line has this inclination and location, else a new
    :class:`PinOnDisc` with them."""
    from ..assembly.pin_on_disc import PinOnDisc

    c = system.contact
    if (inclination_deg, location) == (c.inclination_deg, c.location):
        return system
    return PinOnDisc(
        system.disc,
        system.pin,
        replace(c, inclination_deg=inclination_deg, location=location),
        system.static_load,
        system.drive,
        system.disc_tangential_coupling,
    )


def _point_eigenvalues(system, v, share, speed):
    """Eigenvalues [1/s] of the state matrix of a copy of ``system`` with the contact values
    ``v`` (per length, times the length ``share``), sorted by imaginary then real part."""
    sp = copy.copy(system)
    sp.kn = v["normal_stiffness_per_length"] * share
    sp.cn = v["normal_damping_per_length"] * share
    sp.kt = v["tangential_stiffness_per_length"] * share
    sp.ct = v["tangential_damping_per_length"] * share
    M, C, K = sp.linear_matrices(v["friction_coefficient"], speed)
    n = M.shape[0]
    Z, I = np.zeros((n, n)), np.eye(n)
    A = np.block([[Z, I], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = linalg.eig(A)[0]
    return lam[np.lexsort((lam.real, lam.imag))]
