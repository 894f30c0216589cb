"""SLEPc side of bench_qep.py: the band solve of brakesqueal.analysis.qep_sparse.band_modes
(same covering rule: shifts on the imaginary axis from F0 upwards, the nev eigenvalues nearest
each, the disc they fill covering the band's damping wedge, copies matched one to one) with
SLEPc's PEP (TOAR, shift-and-invert, MUMPS LU) in place of ARPACK + SuperLU. It runs under an
interpreter that has petsc4py / slepc4py with complex scalars (e.g. Debian's
python3-slepc4py-complex), which need not have brakesqueal or scipy.

    python3 _slepc_band.py IN.npz OUT.npz

IN.npz: M, D, K as CSR parts (``X_data``, ``X_indices``, ``X_indptr``, ``X_shape``), ``band``
(f0, f1 [Hz]), ``zeta_max``, ``nev``. OUT.npz: ``lam`` (the band's eigenvalues), ``centres_hz``,
``seconds`` (wall time per shift), ``peak_bytes`` (peak resident memory, VmHWM). Under ``mpiexec -n P`` PETSc
distributes the matrices.
"""

import sys
import time

import numpy as np
from petsc4py import PETSc
from slepc4py import SLEPc


def _mat(raw, name):
    shape = tuple(int(v) for v in raw[f"{name}_shape"])
    A = PETSc.Mat().createAIJ(
        size=shape,
        csr=(
            raw[f"{name}_indptr"].astype(PETSc.IntType),
            raw[f"{name}_indices"].astype(PETSc.IntType),
            raw[f"{name}_data"].astype(PETSc.ScalarType),
        ),
        comm=PETSc.COMM_WORLD,
    )
    A.assemble()
    return A


def _solve(mats, sigma, nev):
    pep = SLEPc.PEP().create()
    pep.setOperators(mats)
    pep.setType(SLEPc.PEP.Type.TOAR)
    pep.setDimensions(nev=nev)
    pep.setTarget(complex(sigma))
    pep.setWhichEigenpairs(SLEPc.PEP.Which.TARGET_MAGNITUDE)
    pep.setTolerances(tol=1e-12, max_it=500)
    st = pep.getST()
    st.setType(SLEPc.ST.Type.SINVERT)
    ksp = st.getKSP()
    ksp.setType("preonly")
    pc = ksp.getPC()
    pc.setType("lu")
    pc.setFactorSolverType("mumps")
    pep.setFromOptions()
    pep.solve()
    lam = np.array([pep.getEigenpair(i) for i in range(pep.getConverged())], complex)
    pep.destroy()
    d = np.abs(lam - sigma)
    return lam[np.argsort(d)][:nev]  # the nev nearest (TOAR may converge a few more)


def main(src, dst):
    raw = np.load(src)
    mats = [_mat(raw, k) for k in ("K", "D", "M")]
    f0, f1 = (float(v) for v in raw["band"])
    zeta, nev = float(raw["zeta_max"]), int(raw["nev"])
    kappa = zeta / np.sqrt(1 - zeta * zeta)
    w0, w1 = 2 * np.pi * f0, 2 * np.pi * f1
    kept, centres, secs = [], [], []
    lo, c = w0, w0
    while lo < w1:
        t0 = time.perf_counter()
        lam = _solve(mats, 1j * c, nev)
        secs.append(time.perf_counter() - t0)
        centres.append(c / (2 * np.pi))
        r = float(np.max(np.abs(lam - 1j * c))) * (1 - 1e-9)
        disc = r * r * (1 + kappa**2) - kappa**2 * c * c
        h = max((-(kappa**2) * c + np.sqrt(disc)) / (1 + kappa**2), 0.0) if disc > 0 else 0.0
        old = np.array(kept, complex)
        pool = set(np.flatnonzero(np.abs(old - 1j * c) < r).tolist()) if old.size else set()
        for z in lam[np.abs(lam - 1j * c) < r]:
            cand = sorted(pool, key=lambda j: abs(old[j] - z))
            if cand and abs(old[cand[0]] - z) <= 1e-6 * abs(z):
                pool.discard(cand[0])
            else:
                kept.append(z)
        if h <= 0:
            raise SystemExit(f"nev = {nev} does not reach across the band at {c / 2 / np.pi:.0f} Hz")
        if c - h <= lo:
            lo, c = c + h, c + 1.8 * h
        else:
            c = lo + 0.5 * h
    lam = np.array(kept, complex)
    inb = (lam.imag >= w0) & (lam.imag <= w1) & (np.abs(lam.real) <= zeta * np.abs(lam))
    with open("/proc/self/status") as fh:  # this process's own peak (ru_maxrss would count the forked parent)
        hwm = [float(line.split()[1]) * 1024 for line in fh if line.startswith("VmHWM:")]
    np.savez(dst, lam=lam[inb], centres_hz=np.array(centres), seconds=np.array(secs), peak_bytes=np.array(hwm[0]))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
