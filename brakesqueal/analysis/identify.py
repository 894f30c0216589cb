"""Contact stiffness and damping from modal tests of the pin-on-disc system at rest
(thesis Sec. 7.3, Table 7.1, Figs. 7.10-7.12).

The thesis' procedure (Sec. 7.3, bullet list) and how it is done here:

1. *Measured data*: :data:`TABLE_7_1`, per static load 9.8 ... 98 N the natural frequency
   and damping of the (2,0) cosine and (3,0) cosine dominated modes of the combined
   system, pin inclined at 8 deg, disc not rotating. Stored in the package data file
   ``brakesqueal/data/table7_1.csv`` (values as printed in the thesis).
2. *Model frequencies over (k_n, k_t)*: :func:`iso_frequency_grid`. The linear model is
   eq. (4.18) with mu = 0 (no sliding: the disc is at rest) and no contact damping,
       M q'' + C0 q' + (K0 + k_n Gw + k_t H) q = 0,  Gw = Wn^T S Wn,  H = Vt^T S Vt
   (:mod:`brakesqueal.analysis.affine`). The frequency is the *undamped* natural
   frequency sqrt(eig(M^-1 K)) / 2 pi. The measured peaks are damped frequencies; with
   zeta < 1 % the difference, 1 - sqrt(1 - zeta^2) < 5e-5 (< 0.1 Hz), is below the
   table's 0.5 Hz resolution.
3. *Intersection of the iso-frequency curves* f_(2,0)c(k_n, k_t) = f20 and
   f_(3,0)c(k_n, k_t) = f30 (Fig. 7.10): :func:`identify_stiffness`, root finding in
   (ln k_n, ln k_t) from grid-based starts (:mod:`brakesqueal.analysis.identify_stiffness`).
4. *Damping*: :func:`identify_damping`, (c_n, c_t) such that the damping ratios of the two
   modes (complex eigenvalues of the damped model at the identified k_n, k_t; the pin's
   and disc's modal damping C0 included) equal the measured ones. Table 7.1's
   "structural damping (% critical damping)" is taken as the viscous damping ratio
   zeta = -Re(lambda) / |lambda| (0.353 % -> zeta = 0.00353); were it a loss factor
   eta, zeta would be eta / 2.
5. :func:`identify_table` runs 3 and 4 for every load;
   :func:`brakesqueal.reports.identify_plots.plot_iso_frequency` (Fig. 7.10) and
   :func:`~brakesqueal.reports.identify_plots.plot_identified` (Figs. 7.11-7.12) draw the results.

Which mode is "the (2,0)c mode"
-------------------------------
At each (k_n, k_t) the mode selected for a disc coordinate, e.g. "(2,0)c", is the one in
whose displacement eigenvector x (model coordinates, unit modal masses) that coordinate
has the largest share |x_j|^2 / sum_k |x_k|^2. When a pin mode crosses the disc mode
(e.g. the pin's first y-bending mode, which k_t stiffens from ~420 Hz past the (2,0)
pair), the two veer and exchange their shapes; the selection then switches from one
branch to the other where the two shares are equal. The selected frequency is
continuous except on those switch lines, where it jumps (by up to the veering gap). An
iso-frequency level inside a jump has no exact solution near the switch; the root finder
then stops on the switch line with a non-zero residual and the result says so
(``at_mode_switch``). ``FrequencyGrid.mode_index`` (position of the selected mode in the
frequency-sorted list) shows the switch lines; the selected share (< 0.5 means the mode
is not really "dominated" by that coordinate) is reported everywhere.

Failures are results, not exceptions: when the two curves do not intersect in the
searched range, :func:`identify_stiffness` returns the closest point by the stated rule of
:mod:`.identify_closest` (the second mode met exactly, the smallest first-mode misfit along
its iso-curve), the residuals in Hz and a message; likewise
:func:`identify_damping` when no non-negative (c_n, c_t) matches.

Thesis results for comparison (Sec. 7.3, last paragraph; the per-load values of Figs.
7.11-7.12 are not in the text): :data:`THESIS_RANGES`.

Caveat for the default scenario (``scenarios/fig5_5_tuned.toml``): its Kirchhoff disc has
the (2,0) pair at 1156 Hz, while the thesis' updated FE disc matched the measured (2,0)
mode to 1 %; at the thesis' k_n, k_t the model's (2,0)c mode is at 1214-1237 Hz, not
1343-1439 Hz, so the identification on that model cannot reproduce the thesis' values
(:func:`required_disc_frequencies` quantifies the disc frequencies that would be needed).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import ParameterError
from .identify_damping import DampingIdentification, identify_damping, required_disc_frequencies
from .identify_model import (  # noqa: F401
    DEFAULT_MODES,
    THESIS_RANGES,
    ContactEigenproblem,
    FrequencyGrid,
    _axis,
    _problem,
    iso_frequency_grid,
)
from .identify_stiffness import StiffnessIdentification, _grid_for, identify_stiffness
from .identify_table import TABLE_7_1, Table71Row, load_table7_1

__all__ = [
    "Table71Row",
    "load_table7_1",
    "TABLE_7_1",
    "THESIS_RANGES",
    "DEFAULT_MODES",
    "ContactEigenproblem",
    "FrequencyGrid",
    "iso_frequency_grid",
    "StiffnessIdentification",
    "identify_stiffness",
    "DampingIdentification",
    "identify_damping",
    "IdentificationRow",
    "required_disc_frequencies",
    "identify_table",
    "format_table",
]


# --------------------------------------------------------------------------------------
# a whole table
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class IdentificationRow:
    """One load of :func:`identify_table`. ``ok``: the stiffness curves intersect and the
    damping matches. If they do not intersect, the damping is identified at the closest
    stiffness point (``damping_at_closest_point``), for information only."""

    static_load: float
    measured: Table71Row
    stiffness: StiffnessIdentification
    damping: DampingIdentification

    @property
    def ok(self) -> bool:
        return self.stiffness.intersects and self.damping.matched

    @property
    def damping_at_closest_point(self) -> bool:
        return not self.stiffness.intersects

    def as_dict(self) -> dict:
        return {
            "static_load_N": self.static_load,
            "ok": self.ok,
            "measured": {
                "f20_hz": self.measured.f20_hz,
                "zeta20": self.measured.zeta20,
                "f30_hz": self.measured.f30_hz,
                "zeta30": self.measured.zeta30,
            },
            "stiffness": self.stiffness.as_dict(),
            "damping": self.damping.as_dict(),
            "damping_at_closest_point": self.damping_at_closest_point,
        }


def identify_table(
    system,
    table=TABLE_7_1,
    *,
    modes=DEFAULT_MODES,
    grid: FrequencyGrid | None = None,
    kn_range=(1e8, 1e11),
    kt_range=(1e6, 1e10),
    points: int = 49,
    continuation: bool = True,
    rtol: float = 1e-9,
    inclination_deg=None,
    location=None,
) -> list[IdentificationRow]:
    """:func:`identify_stiffness` then :func:`identify_damping` for every row of
    ``table`` (:class:`Table71Row` s, default :data:`TABLE_7_1`), on one grid built once.
    ``continuation``: when a load has several intersections, prefer the one nearest the
    previous load's (loads in table order).

    Parameters
    ----------
    system : PinOnDisc, AffineContactModel or ContactEigenproblem
        The model.
    table : sequence of Table71Row
        Loads [N], frequencies [Hz] and damping [% critical] (default: Table 7.1).
    modes, grid, kn_range, kt_range, points, rtol, inclination_deg, location
        As :func:`identify_stiffness`.
    continuation : bool
        Prefer the intersection nearest the previous load's.

    Returns
    -------
    list of IdentificationRow
        Per load: the measured row, the stiffness and the damping identification.

    Raises
    ------
    ParameterError
        An empty table or a row that is not a Table71Row.
    """
    rows = list(table)
    if not rows or not all(isinstance(r, Table71Row) for r in rows):
        raise ParameterError("table", type(table).__name__, "must be a non-empty sequence of Table71Row")
    prob = _problem(system, modes, inclination_deg, location)
    g = _grid_for(prob, prob.modes, grid, kn_range, kt_range, points, None, None)
    out, prev = [], None
    for r in rows:
        st = identify_stiffness(
            prob, r.f20_hz, r.f30_hz, modes=prob.modes, grid=g, rtol=rtol, prefer=prev if continuation else None
        )
        if st.intersects:
            prev = (st.kn, st.kt)
        dm = identify_damping(prob, st.kn, st.kt, r.zeta20, r.zeta30, modes=prob.modes, rtol=rtol)
        out.append(IdentificationRow(r.static_load, r, st, dm))
    return out


def format_table(rows: list[IdentificationRow]) -> str:
    """Text table of :func:`identify_table` results with the thesis' ranges.

    Parameters
    ----------
    rows : list of IdentificationRow
        Results of :func:`identify_table`.

    Returns
    -------
    str
        One line per load (k [GN/m^2], c [kN s/m^2], status, residuals [Hz], shares) and the
        thesis ranges of Sec. 7.3.
    """
    lo = THESIS_RANGES
    head = (
        f"{'load':>6} {'k_n':>8} {'k_t':>8} {'c_n':>8} {'c_t':>8}  {'stiffness':<16}{'res20':>8}{'res30':>8}"
        f"  {'shares':<11} {'damping':<9}\n"
        f"{'[N]':>6} {'[GN/m2]':>8} {'[GN/m2]':>8} {'[kNs/m2]':>8} {'[kNs/m2]':>8}  {'':<16}{'[Hz]':>8}"
        f"{'[Hz]':>8}"
    )
    lines = [head]
    for r in rows:
        s, d = r.stiffness, r.damping
        lines.append(
            f"{r.static_load:6.1f} {s.kn / 1e9:8.4f} {s.kt / 1e9:8.4f} {d.cn / 1e3:8.3f} {d.ct / 1e3:8.3f}  "
            f"{s.status + ('*' if s.at_mode_switch else '') + ('^' if s.at_search_bound else ''):<16}"
            f"{s.residuals_hz[0]:8.2f}{s.residuals_hz[1]:8.2f}  "
            f"{s.shares[0]:.2f}/{s.shares[1]:.2f}   {d.status:<9}"
        )
    kn_, kt_ = lo["normal_stiffness_per_length"], lo["tangential_stiffness_per_length"]
    cn_, ct_ = lo["normal_damping_per_length"], lo["tangential_damping_per_length"]
    lines.append(
        f"thesis (Sec. 7.3): k_n {kn_[0] / 1e9:g}-{kn_[1] / 1e9:g} GN/m^2, k_t {kt_[0] / 1e9:g}-"
        f"{kt_[1] / 1e9:g} GN/m^2, c_n {cn_[0] / 1e3:g}-{cn_[1] / 1e3:g} kNs/m^2, c_t "
        f"{ct_[0] / 1e3:g}-{ct_[1] / 1e3:g} kNs/m^2"
    )
    lines.append(
        "* closest point on a mode-identity switch; ^ closest point on the search-box boundary; "
        "damping of a no_intersection row is at the closest (non-matching) stiffness"
    )
    return "\n".join(lines)
