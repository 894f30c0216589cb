"""Table 7.1 alone: the disc's (2,0) / (3,0) stiffness and a contact law across static loads
(beyond the thesis, Sec. 7.3).

The thesis identified k_n, k_t, c_n, c_t load by load on a disc updated to measured modes
that are given only in its Fig. 7.2. Here the disc's own (2,0) and (3,0) modal stiffnesses
(factors s_2, s_3 on omega^2 of the n = 2 and n = 3 families, ``disc.family_n2/3``) are
identified together with a power law in the static load N, as rough-surface contact
theory gives (Greenwood-Williamson: contact stiffness ~ N^p, p -> 1 for an exponential
asperity height distribution, 1/3 for a single Hertzian contact):
    k_n(N) = k_n0 (N / N0)^p_n,  k_t(N) = k_t0 (N / N0)^p_t,
    c_n(N) = c_n0 (N / N0)^q_n,  c_t(N) = c_t0 (N / N0)^q_t,   N0 = ``reference_load``.
Stage 1 fits (s_2, s_3, k_n0, p_n, k_t0, p_t) to the 20 natural frequencies; stage 2,
with the stiffness fixed, (c_n0, q_n, c_t0, q_t) to the 20 damping ratios; both repeated
(``passes``) with the damping of the previous pass (Table 7.1's
"% critical" read as zeta, as :mod:`.identify`). Both by :func:`.updating.update`.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from .updating import TargetMode, UpdatingModel, _evaluate, update

__all__ = ["STIFFNESS_START", "DAMPING_START", "law_values", "identify_contact_law"]

STIFFNESS_START = {"disc.family_n2": 1.3, "disc.family_n3": 1.05, "kn0": 2.9e9, "pn": 0.1, "kt0": 0.5e9, "pt": 0.1}
DAMPING_START = {"cn0": 19e3, "qn": 0.1, "ct0": 2e3, "qt": 0.3}
#: exponents in (0, 1]: stiffness grows with the load, at most in proportion (exponential
#: asperity heights, Greenwood-Williamson); the damping likewise
_BOUNDS = {
    "disc.family_n2": (0.5, 3.0),
    "disc.family_n3": (0.5, 3.0),
    "kn0": (1e7, 1e12),
    "pn": (1e-4, 1.0),
    "kt0": (1e6, 1e12),
    "pt": (1e-4, 1.0),
    "cn0": (1.0, 1e7),
    "qn": (1e-4, 1.0),
    "ct0": (1.0, 1e7),
    "qt": (1e-4, 1.0),
}


def law_values(values: dict, load: float, reference_load: float) -> dict:
    """Model parameters at static load ``load`` [N] from the law parameters ``values``.

    Parameters
    ----------
    values : dict
        Law parameters (kn0, kt0, cn0, ct0 at the reference load; exponents pn, pt, qn, qt;
        'disc.*' values passed on).
    load : float
        Static load [N].
    reference_load : float
        Load of the law's reference values [N].

    Returns
    -------
    dict
        'contact.kn', 'contact.kt' [N/m^2], 'contact.cn', 'contact.ct' [N s/m^2] and the 'disc.*'
        values.
    """
    x = load / reference_load
    out = {k: v for k, v in values.items() if k.startswith("disc.")}
    for key, ref, exp in (
        ("contact.kn", "kn0", "pn"),
        ("contact.kt", "kt0", "pt"),
        ("contact.cn", "cn0", "qn"),
        ("contact.ct", "ct0", "qt"),
    ):
        if ref in values:
            out[key] = values[ref] * x ** values.get(exp, 0.0)
    return out


def _targets(rows):
    per_load = []
    for r in rows:
        per_load.append(
            (
                r.static_load,
                (
                    TargetMode(r.f20_hz, r.zeta20, "(2,0)c", name=f"(2,0)c {r.static_load:g} N"),
                    TargetMode(r.f30_hz, r.zeta30, "(3,0)c", name=f"(3,0)c {r.static_load:g} N"),
                ),
            )
        )
    return per_load


def _stage(model, per_load, start, fixed, reference_load, fit_damping, sigma_f, sigma_z):
    targets = [t for _, ts in per_load for t in ts]
    if not fit_damping:
        targets = [TargetMode(t.frequency_hz, None, t.coordinate, name=t.name) for t in targets]

    def evaluate(values):
        allv = {**fixed, **values}
        f, z, sh = [], [], []
        for load, ts in per_load:
            a, b, c = _evaluate(model, ts, law_values(allv, load, reference_load))
            f.append(a)
            z.append(b)
            sh.append(c)
        return np.concatenate(f), np.concatenate(z), np.hstack(sh)

    return update(
        model,
        targets,
        start,
        sigma_frequency=sigma_f,
        sigma_damping=sigma_z,
        bounds={k: _BOUNDS[k] for k in start},
        evaluate=evaluate,
    )


def identify_contact_law(
    model: UpdatingModel,
    rows,
    *,
    reference_load: float = 98.0,
    stiffness_start=None,
    damping_start=None,
    sigma_frequency: float = 1e-3,
    sigma_damping: float = 0.05,
    passes: int = 2,
):
    """(stage-1 result, stage-2 result, per-load table) for Table 7.1 ``rows``
    (:data:`brakesqueal.analysis.identify.TABLE_7_1`). The model's own contact damping is
    replaced by the law. Pass 1 runs stage 1 with c_n = c_t = 0; later ``passes`` repeat
    both stages with the damping of the previous pass (damping moves the natural
    frequencies of non-proportionally damped modes: one pass biases s_2 by ~1 %).

    Parameters
    ----------
    model : UpdatingModel
        The model to update.
    rows : sequence of Table71Row
        Loads [N], frequencies [Hz] and damping [% critical].
    reference_load : float
        Load of the law's reference values [N], > 0.
    stiffness_start, damping_start : dict or None
        Start values of stage 1 and stage 2 (None: the module's).
    sigma_frequency, sigma_damping : float
        Relative standard deviations [-] (as :func:`update`).
    passes : int
        Number of stage-1 / stage-2 passes (at least 1).

    Returns
    -------
    stage1, stage2 : UpdateResult
        The stiffness and damping fits.
    table : list of dict
        Per load: the law's k [N/m^2], c [N s/m^2], measured and model frequencies [Hz] and
        damping ratios.

    Raises
    ------
    ParameterError
        ``reference_load`` <= 0.
    """
    if reference_load <= 0:
        raise ParameterError("updating.reference_load", reference_load, "must be > 0 N")
    per_load = _targets(rows)
    s1 = dict(stiffness_start or STIFFNESS_START)
    s2 = dict(damping_start or DAMPING_START)
    damping = {"cn0": 1e-9, "ct0": 1e-9}
    for _ in range(max(int(passes), 1)):
        st1 = _stage(model, per_load, s1, damping, reference_load, False, sigma_frequency, sigma_damping)
        st2 = _stage(model, per_load, s2, st1.parameters, reference_load, True, sigma_frequency, sigma_damping)
        s1, s2, damping = dict(st1.parameters), dict(st2.parameters), dict(st2.parameters)
    allv = {**st1.parameters, **st2.parameters}
    table = []
    for load, ts in per_load:
        v = law_values(allv, load, reference_load)
        f, z, _ = _evaluate(model, ts, v)
        table.append(
            {
                "static_load_N": load,
                "kn_N_per_m2": v["contact.kn"],
                "kt_N_per_m2": v["contact.kt"],
                "cn_Ns_per_m2": v["contact.cn"],
                "ct_Ns_per_m2": v["contact.ct"],
                "f20_measured_hz": ts[0].frequency_hz,
                "f20_model_hz": float(f[0]),
                "f30_measured_hz": ts[1].frequency_hz,
                "f30_model_hz": float(f[1]),
                "zeta20_measured": ts[0].damping_ratio,
                "zeta20_model": float(z[0]),
                "zeta30_measured": ts[1].damping_ratio,
                "zeta30_model": float(z[1]),
            }
        )
    return st1, st2, table
