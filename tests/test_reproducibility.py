"""Same numbers under other BLAS kernels: the pin's clamp calibration, the calibrated pin modes
and the default scenario's CEA computed in fresh processes under two OpenBLAS kernels
(``OPENBLAS_CORETYPE``), which block and vectorise the same products differently and so give
other round-off. The results must agree to the round-off of a well-posed computation (not to
the 5e-5 the former least-squares clamp fit moved the squealing pin mode by), and the stored
regression tolerances must not be tighter than the spread measured across kernels.

Which kernels: Haswell (AVX2) and Prescott (SSE3) run on every x86-64 CPU of the last decade;
the test skips where numpy's BLAS is not OpenBLAS or the machine is not x86-64.
"""

import json
import os
import platform
import subprocess
import sys

import pytest

import _reference as ref

_SCRIPT = r"""
import json
import numpy as np
from threadpoolctl import threadpool_info
from brakesqueal.analysis.cea import cea
from brakesqueal.components.pin import Pin
from brakesqueal.scenario import load_scenario
pin = Pin.from_beam()
(top,) = [m for m in cea(load_scenario("scenarios/fig5_5_tuned.toml").build_system(), rotation=False) if not m.stable]
print(json.dumps({
    "kernel": [i.get("architecture") for i in threadpool_info() if i.get("internal_api") == "openblas"],
    "springs": [[f.translation if np.isfinite(f.translation) else -1.0, f.rotation] for f in pin.clamp_fits],
    "pin_hz": (pin.omega / (2 * np.pi)).tolist(),
    "cea": [top.frequency_hz, top.real_part_per_s],
}))
"""
KERNELS = ("Haswell", "Prescott")


def _openblas_x86() -> bool:
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        return False
    import numpy  # noqa: F401  (loads the BLAS threadpoolctl inspects)

    return platform.machine() in ("x86_64", "AMD64") and any(
        i.get("internal_api") == "openblas" for i in threadpool_info()
    )


def _run(kernel: str) -> dict:
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = {**os.environ, "OPENBLAS_CORETYPE": kernel, "OPENBLAS_NUM_THREADS": "1"}
    out = subprocess.run(
        [sys.executable, "-W", "error::RuntimeWarning", "-c", _SCRIPT],
        cwd=root,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.validation
@pytest.mark.skipif(not _openblas_x86(), reason="needs OpenBLAS on x86-64 (OPENBLAS_CORETYPE)")
def test_calibration_and_cea_agree_across_blas_kernels():
    """Second implementation of the round-off: the same code under two OpenBLAS kernels.
    Expected agreement from conditioning: clamp springs are bracketed roots to 1e-13 in log k
    amplified by d log k / d log f <= ~30 (rotation spring of the z plane): 1e-10; pin
    frequencies from the shifted inverse pencil, ~1e-14 relative: 1e-12; the CEA eigenvalue of
    an 88 x 88 non-normal matrix, ~1e-13 |lambda| measured across five kernels: 1e-11 of the
    frequency and 1e-9 of the growth rate (which is 4e-3 |lambda|). Runs with RuntimeWarnings
    as errors (the former fit's log of zero)."""
    a, b = (_run(k) for k in KERNELS)
    for (ta, ra), (tb, rb) in zip(a["springs"], b["springs"]):
        assert tb == pytest.approx(ta, rel=1e-10) and rb == pytest.approx(ra, rel=1e-10)
    assert b["pin_hz"] == pytest.approx(a["pin_hz"], rel=1e-12, abs=1e-9)
    assert b["cea"][0] == pytest.approx(a["cea"][0], rel=1e-11)
    assert b["cea"][1] == pytest.approx(a["cea"][1], rel=1e-9)


@pytest.mark.validation
def test_regression_tolerances_cover_the_spread_across_kernels():
    """Every regression value carries the relative spread measured across OpenBLAS kernels
    (tests/reference/regenerate.py --kernels) and a tolerance at least 10x that spread, so no
    regression test hinges on round-off; the spread is below 1e-5 for every value (measured:
    <= 1e-8 for the linear-algebra values, 1.8e-6 for the limit-cycle amplitude of a 0.3 s run
    with adaptive steps; the former clamp fit spread the CEA growth rate by 1.7e-3)."""
    for key, entry in ref.VALUES.items():
        spread = entry["kernel_spread"]["relative"]
        tol = max(entry.get("rtol", 0.0), entry.get("atol", 0.0) / max(abs(entry["value"]), 1e-300))
        assert spread < 1e-5, key
        assert tol >= 10.0 * spread, (key, tol, spread)


@pytest.mark.validation
def test_near_ties_are_decided_by_index_not_by_round_off():
    """Documented contract of _linalg.dominant_index / order_by_share: magnitudes within 1e-9
    of each other count as equal and the lower index wins, so a travelling wave's equal cos
    and sin parts (|x_c| = |x_s| up to round-off) give the same phase reference and the same
    order of components on every machine; a real difference (1e-6) still decides."""
    import numpy as np

    from brakesqueal._linalg import dominant_index, order_by_share

    wave = np.array([0.1, 0.7071067811865476, 0.7071067811865475 * (1 + 4e-16) * 1j])
    assert dominant_index(wave) == 1 and dominant_index(wave[::-1]) == 0  # the lower index of the tie
    assert dominant_index([0.5, 1.0, 1.0 + 1e-6]) == 2
    assert list(order_by_share([0.2, 0.4, 0.4 * (1 + 1e-14)])) == [1, 2, 0]
    assert list(order_by_share([0.2, 0.4, 0.4 * (1 + 1e-6)])) == [2, 1, 0]
