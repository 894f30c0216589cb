"""Benchmark of the stability map (thesis Fig. 4.9 axes) against the naive per-point loop.

Default model (scenarios/fig5_5_tuned.toml), 61 x 61 grid: k_n in [0, 10] GN/m^2 (x),
mu in [0, 0.5] (y), everything else as in the scenario (alpha 8 deg, c_n 19 kNs/m^2,
k_t = c_t = 0, pin modal damping). All runs in this one process:

  project  brakesqueal.analysis.maps.stability_map(..., band_hz=(2500, 3500)): all
           eigenvalues, the unstable sets and the modes tracked over the map (MAC);
           also timed with track=False (eigenvalues + unstable sets only)
  naive    brakesqueal.analysis.maps.reference_map: per point PinOnDisc.linear_matrices,
           state matrix, scipy.linalg.eig (what PinOnDisc.eigenvalues does)

The naive loop runs on every point by default (about 10-15 s); ``--naive-points N``
times it on N random points instead and extrapolates to 3721 (printed as such), and the
unstable sets are then compared on those N points. Wall times are medians of
``--repeat`` runs (the machine may be shared: CPU times are printed too).

Plots (``--out``, default out/bench_stability_map/): Fig. 4.9 (a) frequencies and (b)
positive real parts of the tracked in-band modes over (k_n, mu) (``fig4_9_*_3d.png``), a
2-D view of the same (``_2d.png``), and the slices of Figs. 4.10 (mu at k_n = 2.4 GN/m^2)
and 4.11 (k_n at mu = 0.15) with the lock-in / lock-out events found by the tracking;
each for the default model and for the thesis' Case B parameters (alpha 4 deg, k_t
40 MN/m^2, all damping zero, on the same disc and pin), where lock-in and lock-out are
the exact coalescences of the undamped model.

    .venv/bin/python benchmarks/bench_stability_map.py [--out DIR] [--naive-points N]

The last line is ``RESULT map_wall_s=... naive_wall_s=... speedup=...
eigenvalues_only_wall_s=... speedup_eigenvalues_only=... points=3721
identical_unstable_sets=True|False``. ``speedup_eigenvalues_only`` (track=False against the
naive loop) is the ratio the test suite no longer times (a wall-clock race in a shared test
run proves nothing): ``--n 15 --workers 1`` gives the 15 x 15, one-worker case.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from brakesqueal.analysis.maps import (
    AffineContactModel,
    reference_map,
    same_unstable_sets,
    stability_map,
    sweep,
    unstable_set,
)
from brakesqueal.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "fig5_5_tuned.toml"
BAND = (2500.0, 3500.0)


def cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def timed(fn, repeat=1):
    walls, cpus, out = [], [], None
    for _ in range(repeat):
        c0, t0 = cpu(), time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(cpu() - c0)
    return out, statistics.median(walls), statistics.median(cpus), walls


def _colours(labels):
    import matplotlib.pyplot as plt

    names = sorted(set(labels))
    cmap = plt.cm.tab10(np.linspace(0, 1, 10))
    return {lab: cmap[k % 10] for k, lab in enumerate(names)}


def plot_map(res, path: Path, title: str):
    """Fig. 4.9 style: (a) frequencies and (b) positive real parts of the tracked in-band
    modes as surfaces over (k_n, mu), and a 2-D view (instability region, squeal frequency)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kn, mu = res.x_values / 1e9, res.y_values
    X, Y = np.meshgrid(kn, mu)
    f, re = res.tracked.imag / (2 * np.pi), res.tracked.real
    inb = (f >= BAND[0]) & (f <= BAND[1])
    keep = [t for t in range(f.shape[2]) if inb[..., t].mean() > 0.5]
    col = _colours([res.track_labels[t] for t in keep])
    fig = plt.figure(figsize=(14, 6))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    for t in keep:
        Z = np.where(inb[..., t], f[..., t], np.nan)
        ax.plot_surface(X, Y, Z, color=col[res.track_labels[t]], alpha=0.7, linewidth=0, shade=True)
        ax.plot([], [], color=col[res.track_labels[t]], lw=6, label=res.track_labels[t])
    ax.view_init(elev=18, azim=-115)
    ax.set_xlabel("k_n [GN/m^2]")
    ax.set_ylabel("mu [-]")
    ax.set_zlabel("frequency [Hz]")
    ax.set_title("(a) natural frequencies (tracked modes, labelled at k_n = mu = 0)")
    ax.legend(fontsize=8, loc="upper left")
    ax = fig.add_subplot(1, 2, 2, projection="3d")
    unst = re > res.growth_rtol * np.abs(res.tracked)
    for t in keep:
        Z = np.where(unst[..., t] & inb[..., t], re[..., t], np.nan)
        if np.isfinite(Z).any():
            ax.plot_surface(X, Y, Z, color=col[res.track_labels[t]], alpha=0.85, linewidth=0)
    ax.set_xlim(kn[0], kn[-1])
    ax.set_ylim(mu[0], mu[-1])
    ax.view_init(elev=25, azim=-125)
    ax.set_xlabel("k_n [GN/m^2]")
    ax.set_ylabel("mu [-]")
    ax.set_zlabel("Re(lambda) [1/s]")
    ax.set_title(
        "(b) real parts of the eigenvalues (positive only)\n(a colour change along a seam: branch cut"
        " of the mode identity around an exceptional point)",
        fontsize=9,
    )
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path.with_name(path.name + "_3d.png"), dpi=110)
    plt.close(fig)

    fig, axs = plt.subplots(1, 2, figsize=(12, 4.6), constrained_layout=True)
    unstable = res.n_unstable_in_band > 0
    g = np.where(unstable, res.max_growth_rate, np.nan)
    m = axs[0].pcolormesh(kn, mu, g, shading="nearest", cmap="magma_r")
    fig.colorbar(m, ax=axs[0], label="largest Re(lambda) > 0 in band [1/s]")
    if unstable.any() and not unstable.all():
        axs[0].contour(kn, mu, unstable.astype(float), levels=[0.5], colors="k", linewidths=1)
    m = axs[1].pcolormesh(kn, mu, res.squeal_frequency_hz, shading="nearest", cmap="viridis")
    fig.colorbar(m, ax=axs[1], label="frequency of the most unstable in-band mode [Hz]")
    for ax in axs:
        ax.set_xlabel("k_n [GN/m^2]")
        ax.set_ylabel("mu [-]")
        ax.axvline(2.4, color="r", ls="--", lw=0.8)
        ax.axhline(0.15, color="k", ls="--", lw=0.8)
    axs[0].set_title("instability region (white: stable); dashed: slices of Figs. 4.10/4.11")
    axs[1].set_title("squeal frequency")
    fig.suptitle(title)
    fig.savefig(path.with_name(path.name + "_2d.png"), dpi=110)
    plt.close(fig)


def plot_slice(sl, path: Path, scale: float, xlabel: str, title: str):
    """Figs. 4.10 / 4.11 style: tracked frequencies along the sweep and the eigenvalue
    paths on the complex plane, with the lock-in / lock-out / onset events."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 2, figsize=(12, 4.8), constrained_layout=True)
    fig.suptitle(title, fontsize=10)
    fs, rs, xs = sl.frequencies_hz, sl.growth_rates, sl.values * scale
    shown = [t for t in range(fs.shape[1]) if sl.in_band(t)]
    col = _colours([sl.labels[t] for t in shown])
    for t in shown:
        c = col[sl.labels[t]]
        axs[0].plot(xs, fs[:, t], color=c, label=sl.labels[t])
        u = sl.unstable[:, t]
        axs[0].plot(xs[u], fs[u, t], ".", ms=3, color=c)
        axs[1].plot(rs[:, t], fs[:, t], "-", lw=1, color=c)
        axs[1].plot(rs[0, t], fs[0, t], "o", ms=4, color=c)
    lo, hi = np.nanmin(fs[:, shown]), np.nanmax(fs[:, shown])
    for ax in axs:
        ax.set_ylim(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo))
    for e in sl.events:
        if e.kind in ("lock_in", "lock_out") or (e.kind == "onset" and not e.coalesced):
            name = {"lock_in": "lock-in", "lock_out": "lock-out"}.get(e.kind, "onset without lock-in")
            axs[0].axvline(e.value * scale, color="r" if e.kind != "lock_out" else "b", ls=":", lw=1)
            axs[0].annotate(
                f"{name} {e.value * scale:.4g}", (e.value * scale, lo), fontsize=8, rotation=90, va="bottom", ha="right"
            )
    axs[0].set_xlabel(xlabel)
    axs[0].set_ylabel("frequency [Hz] (dots: unstable)")
    axs[0].legend(fontsize=7)
    axs[0].set_title("tracked in-band modes (labelled at the start)", fontsize=10)
    axs[1].axvline(0, color="k", lw=0.8)
    axs[1].set_xlabel("Re(lambda) [1/s]")
    axs[1].set_ylabel("Im(lambda) / 2 pi [Hz]")
    axs[1].set_title("eigenvalue paths on the complex plane (o: start of the sweep)", fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _compare(res, ref, pts, nx: int):
    """Unstable-set mismatches between the project's map and the naive loop at the points
    ``pts`` (flat indices, ``nx`` per row) and the largest relative eigenvalue difference."""
    P = res.eigenvalues.shape[0] * res.eigenvalues.shape[1]
    mismatch = []
    for p in pts:
        iy, ix = divmod(int(p), nx)
        a, b = res.unstable_modes(iy, ix), unstable_set(ref.eigenvalues[iy, ix])
        if not same_unstable_sets(a, b):
            mismatch.append((iy, ix, a, b))
    lam = res.eigenvalues.reshape(P, -1)[pts]
    lam_ref = ref.eigenvalues.reshape(P, -1)[pts]
    return mismatch, np.nanmax(np.abs(lam - lam_ref) / np.maximum(np.abs(lam_ref), 1.0))


def _slices_and_plots(system, res, x, y, out: Path) -> list:
    """The Fig. 4.10 / 4.11 slices of the default model and of the thesis' undamped Case B, and
    the map and slice plots; returns [(title, sweep result)]."""
    mu_slice = sweep(system, "mu", np.linspace(0, 0.5, 201), fixed={"k_n": 2.4e9}, band_hz=BAND)
    kn_slice = sweep(system, "k_n", np.linspace(0, 10e9, 201), fixed={"mu": 0.15}, band_hz=BAND)
    # the thesis' Case B parameters (alpha 4 deg, k_t 40 MN/m^2, no damping at all) on the
    # same structure: the undamped lock-in / lock-out picture of Figs. 4.9-4.11
    und = AffineContactModel.from_system(system)
    und = replace(und, damping=np.zeros_like(und.damping))
    case_b = {"alpha": 4.0, "k_t": 40e6, "c_n": 0.0, "c_t": 0.0}
    res_b = stability_map(und, x=x, y=y, fixed=case_b, band_hz=BAND)
    mu_b = sweep(und, "mu", np.linspace(0, 0.5, 201), fixed={**case_b, "k_n": 2.4e9}, band_hz=BAND)
    kn_b = sweep(und, "k_n", np.linspace(0, 10e9, 201), fixed={**case_b, "mu": 0.15}, band_hz=BAND)
    kn_b5 = sweep(und, "k_n", np.linspace(0, 10e9, 201), fixed={**case_b, "mu": 0.5}, band_hz=BAND)
    v = res.values
    dflt = (
        f"default model: alpha {v['inclination_deg']:g} deg, c_n {v['normal_damping_per_length'] / 1e3:g} "
        f"kNs/m^2, k_t {v['tangential_stiffness_per_length']:g}, pin modal damping"
    )
    thes = "thesis Case B parameters: alpha 4 deg, k_t 40 MN/m^2, all damping zero"
    plot_map(res, out / "fig4_9_default", dflt)
    plot_map(res_b, out / "fig4_9_caseB_undamped", thes)
    plot_slice(mu_slice, out / "fig4_10_default.png", 1.0, "mu [-]", "k_n = 2.4 GN/m^2, " + dflt)
    plot_slice(kn_slice, out / "fig4_11_default.png", 1e-9, "k_n [GN/m^2]", "mu = 0.15, " + dflt)
    plot_slice(mu_b, out / "fig4_10_caseB_undamped.png", 1.0, "mu [-]", "k_n = 2.4 GN/m^2, " + thes)
    plot_slice(kn_b, out / "fig4_11_caseB_undamped.png", 1e-9, "k_n [GN/m^2]", "mu = 0.15, " + thes)
    plot_slice(kn_b5, out / "fig4_11_caseB_undamped_mu0.5.png", 1e-9, "k_n [GN/m^2]", "mu = 0.5, " + thes)
    return [
        ("default model, mu sweep at k_n = 2.4 GN/m^2 (Fig. 4.10)", mu_slice),
        ("default model, k_n sweep at mu = 0.15 (Fig. 4.11)", kn_slice),
        ("Case B undamped, mu sweep at k_n = 2.4 GN/m^2", mu_b),
        ("Case B undamped, k_n sweep at mu = 0.15", kn_b),
        ("Case B undamped, k_n sweep at mu = 0.5", kn_b5),
    ]


def _arguments(argv):
    """The command-line options of :func:`main`."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(ROOT / "out" / "bench_stability_map"))
    ap.add_argument("--n", type=int, default=61, help="grid points per axis (default 61)")
    ap.add_argument(
        "--naive-points",
        type=int,
        default=0,
        help="time the naive loop on this many random points and extrapolate (0: all points)",
    )
    ap.add_argument("--repeat", type=int, default=3, help="runs of the project path (median)")
    ap.add_argument("--workers", type=int, default=None)
    return ap.parse_args(argv)


def main(argv=None):
    args = _arguments(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    t0 = time.perf_counter()
    system = load_scenario(SCENARIO).build_system()
    t_build = time.perf_counter() - t0
    kn = np.linspace(0.0, 10e9, args.n)
    mu = np.linspace(0.0, 0.5, args.n)
    x, y = ("normal_stiffness_per_length", kn), ("friction_coefficient", mu)
    P = kn.size * mu.size

    # warm-up (imports, LAPACK workspaces) for both paths
    stability_map(system, x=("k_n", kn[:3]), y=("mu", mu[:3]), band_hz=BAND)
    reference_map(system, x=("k_n", kn[:3]), y=("mu", mu[:1]))

    res, map_wall, map_cpu, map_walls = timed(
        lambda: stability_map(system, x=x, y=y, band_hz=BAND, workers=args.workers), args.repeat
    )
    _, eig_wall, eig_cpu, _ = timed(
        lambda: stability_map(system, x=x, y=y, band_hz=BAND, track=False, workers=args.workers), args.repeat
    )
    if args.naive_points and args.naive_points < P:
        pts = np.sort(np.random.default_rng(0).choice(P, args.naive_points, replace=False))
    else:
        pts = np.arange(P)
    ref, nv_wall, nv_cpu, _ = timed(lambda: reference_map(system, x=x, y=y, points=pts))
    extrap = P / pts.size
    naive_wall, naive_cpu = nv_wall * extrap, nv_cpu * extrap

    mismatch, lam_err = _compare(res, ref, pts, kn.size)
    slices = _slices_and_plots(system, res, x, y, out)
    naive_note = "all points" if pts.size == P else f"{pts.size} random points, extrapolated x{extrap:.2f}"
    print(f"stability map {mu.size} x {kn.size} = {P} points (k_n 0-10 GN/m^2, mu 0-0.5), default model")
    print(f"  system build (scenario -> PinOnDisc, not timed below): {t_build:.1f} s")
    _print_timings(
        res,
        P,
        [
            ("project: stability_map, tracked (band)", map_wall, map_cpu),
            ("project: stability_map, track=False", eig_wall, eig_cpu),
            (f"naive loop ({naive_note})", naive_wall, naive_cpu),
        ],
        map_walls,
    )
    print(
        f"  unstable sets compared on {pts.size} points: {len(mismatch)} mismatches; "
        f"max relative eigenvalue difference {lam_err:.2e}"
    )
    for iy, ix, a, b in mismatch[:5]:
        print(f"    mismatch at mu={mu[iy]:.4g}, k_n={kn[ix]:.4g}: project {a}, naive {b}")
    print(f"  unstable points (in band): {int((res.n_unstable_in_band > 0).sum())} of {P}")
    print()
    for title, sl in slices:
        print(f"  {title}:")
        for line in sl.summary().splitlines():
            print("    " + line)
    print(f"  plots: {out}")
    print(
        f"RESULT map_wall_s={map_wall:.3f} naive_wall_s={naive_wall:.3f} speedup={naive_wall / map_wall:.2f} "
        f"eigenvalues_only_wall_s={eig_wall:.3f} speedup_eigenvalues_only={naive_wall / eig_wall:.2f} "
        f"points={P} identical_unstable_sets={not mismatch}"
    )


def _print_timings(res, P: int, rows: list, map_walls: list) -> None:
    """Print the map's model facts and the table of wall and CPU times of ``rows`` (path, wall,
    cpu: the tracked project path, the untracked one, the naive loop) over ``P`` points."""
    (_, map_wall, map_cpu), (_, eig_wall, eig_cpu), (_, naive_wall, naive_cpu) = rows
    print(
        f"  DOF {res.info['n_dof']}, eigenproblem after dropping decoupled modes: {res.info['n_solved']} DOF "
        f"(state {res.info['state_size']}); dropped: {', '.join(res.info['dropped'])}"
    )
    print(
        f"  workers {res.info['workers']}, tracked modes {res.info['tracked_modes']} (vectors by {res.info['vectors']})"
    )
    print()
    print(f"  {'path':<44}{'wall [s]':>10}{'cpu [s]':>10}{'ms/point':>10}")
    for name, w, c in rows:
        print(f"  {name:<44}{w:>10.3f}{c:>10.3f}{1e3 * w / P:>10.3f}")
    print(
        f"  project runs [s]: {', '.join(f'{w:.3f}' for w in map_walls)}; "
        f"phases of the last: " + ", ".join(f"{k} {v:.3f}" for k, v in res.timings.items())
    )
    print(
        f"  speedup (wall): tracked {naive_wall / map_wall:.1f}x, eigenvalues only {naive_wall / eig_wall:.1f}x;"
        f" (cpu): {naive_cpu / map_cpu:.1f}x, {naive_cpu / eig_cpu:.1f}x"
    )


if __name__ == "__main__":
    main()
