"""Band solve of a large sparse brake QEP: scipy (ARPACK + SuperLU, the project path, baseline)
against SLEPc (PEP TOAR + MUMPS, in a child interpreter that has slepc4py), on the FE brake in
physical coordinates (brakesqueal.assembly.fe_brake) at a chosen size.

    .venv/bin/python benchmarks/bench_qep.py [--size small|medium|large] [--band F0 F1]
        [--no-scipy] [--no-slepc] [--slepc-python PYTHON]

small ~5.5e3 DOFs, medium ~2.5e4, large ~1e5 (the Ch. 4 disc with 80 rings and the Ch. 4
pin). Prints DOFs, shifts, modes in the band, wall time and peak resident memory of each
solver (scipy: this process, which holds the model too; SLEPc: the child, likewise), their
agreement, and ends with one line
RESULT dofs=... modes=... scipy_s=... scipy_cpu_s=... scipy_gb=... slepc_s=... slepc_cpu_s=... slepc_gb=...
speedup=... agreement_pct=... (wall and CPU times in s (CPU time is the fairer measure on a
shared machine), memory in GB, speedup = scipy_s / slepc_s (wall), agreement = largest relative
difference of the band's eigenvalues in %; -1 for a solver not run).
"""

from __future__ import annotations

import argparse
import glob
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from brakesqueal.analysis.qep import QepModes, check_matrices
from brakesqueal.analysis.qep_sparse import ORDERINGS, BandSettings, band_modes, compare_modes
from brakesqueal.assembly.fe_brake import FeBrake, fe_brake_matrices

SIZES = {
    "small": FeBrake(
        radial_elements=5,
        circumferential_elements=24,
        thickness_elements=2,
        pin_length_elements=10,
        pin_section_elements=2,
    ),
    "medium": FeBrake(
        radial_elements=10,
        circumferential_elements=60,
        thickness_elements=2,
        pin_length_elements=20,
        pin_section_elements=4,
    ),
    "large": FeBrake(circumferential_elements=80),
}
SPEED = 10.0  # rad/s
_HERE = Path(__file__).resolve().parent


def _slepc_env() -> dict | None:
    """PYTHONPATH of Debian's complex petsc4py / slepc4py builds, if installed."""
    paths = sorted(glob.glob("/usr/lib/slepcdir/slepc*/*-complex/lib/python3/dist-packages")) + sorted(
        glob.glob("/usr/lib/petscdir/petsc*/*-complex/lib/python3/dist-packages")
    )
    if len(paths) < 2:
        return None
    return {"PYTHONPATH": os.pathsep.join(paths), "OMP_NUM_THREADS": "1", "PATH": os.environ.get("PATH", "")}


def _peak_gb(who) -> float:
    return resource.getrusage(who).ru_maxrss / 1e6


def _cpu_s(who) -> float:
    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime


def _run_slepc(python: str, M, D, K, band, nev):
    env = _slepc_env()
    if env is None and python == "/usr/bin/python3":
        print("SLEPc: no complex slepc4py found (apt-get install python3-slepc4py-complex); skipped")
        return None
    with tempfile.TemporaryDirectory() as tmp:
        parts = {}
        for k, A in (("M", M), ("D", D), ("K", K)):
            A = A.tocsr()
            parts.update(
                {
                    f"{k}_data": A.data,
                    f"{k}_indices": A.indices,
                    f"{k}_indptr": A.indptr,
                    f"{k}_shape": np.array(A.shape),
                }
            )
        src, dst = Path(tmp) / "in.npz", Path(tmp) / "out.npz"
        np.savez(src, band=np.array(band), zeta_max=np.array(0.1), nev=np.array(nev), **parts)
        t0 = time.perf_counter()
        subprocess.run(
            [python, str(_HERE / "_slepc_band.py"), str(src), str(dst)], env=env or dict(os.environ), check=True
        )
        wall = time.perf_counter() - t0
        out = dict(np.load(dst))
    return wall, out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", choices=list(SIZES), default="large")
    ap.add_argument("--band", type=float, nargs=2, default=(2000.0, 4000.0))
    ap.add_argument("--nev", type=int, default=24)
    ap.add_argument("--no-scipy", action="store_true")
    ap.add_argument("--no-slepc", action="store_true")
    ap.add_argument("--slepc-python", default="/usr/bin/python3")
    ap.add_argument("--ordering", default="auto", choices=ORDERINGS, help="LU ordering of the scipy path")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    mats = fe_brake_matrices(SIZES[args.size])
    mats.pop("n_disc_dofs"), mats.pop("n_pin_dofs")
    sm = check_matrices(mats, source=f"fe_brake {args.size}", mass_check=False)
    del mats  # check_matrices keeps its own (CSR, float) copies: the assembler's are not needed
    M, D, K = sm.at(SPEED)
    print(
        f"FE brake '{args.size}': {sm.n} DOFs, nnz(K) {sm.K1.nnz}, assembled in {time.perf_counter() - t0:.1f} s; "
        f"band {args.band[0]:g}-{args.band[1]:g} Hz at W = {SPEED} rad/s"
    )
    base_gb = _peak_gb(resource.RUSAGE_SELF)
    res = {
        "scipy_s": -1.0,
        "scipy_cpu_s": -1.0,
        "scipy_gb": -1.0,
        "slepc_s": -1.0,
        "slepc_cpu_s": -1.0,
        "slepc_gb": -1.0,
    }
    ref = None
    if not args.no_scipy:
        t0, c0 = time.perf_counter(), _cpu_s(resource.RUSAGE_SELF)
        settings = BandSettings(*args.band, nev=args.nev, ordering=args.ordering)
        ref, info = band_modes(
            M,
            D,
            K,
            settings,
            SPEED,
            vectors=False,
            progress=lambda m: print(f"  scipy {m} ({time.perf_counter() - t0:.1f} s)", flush=True),
        )
        res["scipy_s"], res["scipy_gb"] = time.perf_counter() - t0, _peak_gb(resource.RUSAGE_SELF)
        res["scipy_cpu_s"] = _cpu_s(resource.RUSAGE_SELF) - c0
        print(
            f"scipy ARPACK + SuperLU ({info['ordering']} order): {ref.eigenvalues.size} modes, "
            f"{info['n_shifts']} shifts, "
            f"{res['scipy_s']:.1f} s wall, {res['scipy_cpu_s']:.1f} s CPU, peak {res['scipy_gb']:.2f} GB "
            f"(model alone {base_gb:.2f} GB), "
            f"LU fill {info['lu_fill_max'] / 1e6:.1f} M, backward error {info['max_backward_error']:.1e}"
        )
    agreement = -1.0
    if not args.no_slepc:
        got = _run_slepc(args.slepc_python, M, D, K, args.band, args.nev)
        if got is not None:
            res["slepc_s"], out = got
            res["slepc_gb"], res["slepc_cpu_s"] = float(out["peak_bytes"]) / 1e9, _cpu_s(resource.RUSAGE_CHILDREN)
            lam = out["lam"]
            print(
                f"SLEPc PEP TOAR + MUMPS: {lam.size} modes, {out['seconds'].size} shifts, {res['slepc_s']:.1f} s "
                f"wall, {res['slepc_cpu_s']:.1f} s CPU "
                f"(per shift {', '.join(f'{s:.1f}' for s in out['seconds'])}), peak {res['slepc_gb']:.2f} GB"
            )
            if ref is not None:
                cmp = compare_modes(ref, QepModes(SPEED, lam, None))
                agreement = 100 * cmp.get("max_relative_eigenvalue_error", np.nan)
                print(f"agreement: {cmp}")
    speedup = res["scipy_s"] / res["slepc_s"] if min(res["scipy_s"], res["slepc_s"]) > 0 else -1.0
    if speedup > 0:
        print(f"ratio scipy / SLEPc wall time: {speedup:.2f}")
    modes = ref.eigenvalues.size if ref is not None else -1
    print(
        f"RESULT dofs={sm.n} modes={modes} scipy_s={res['scipy_s']:.2f} scipy_cpu_s={res['scipy_cpu_s']:.2f} "
        f"scipy_gb={res['scipy_gb']:.2f} slepc_s={res['slepc_s']:.2f} slepc_cpu_s={res['slepc_cpu_s']:.2f} "
        f"slepc_gb={res['slepc_gb']:.2f} speedup={speedup:.2f} "
        f"agreement_pct={agreement:.2g}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
