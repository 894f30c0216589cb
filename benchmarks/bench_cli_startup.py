"""Benchmark: start-up of the command line, ``brakesqueal --help`` (``python -m brakesqueal.cli
--help``), against the interpreter's own start-up and an ``import numpy``, all in this run.

Each command is run ``--runs`` times (default 10) in a fresh interpreter (the one running this
script); the minimum wall time counts (the least disturbed run). The subcommand modules are
imported only when their subcommand runs (``brakesqueal.cli``), so ``--help`` costs about an
interpreter start plus argparse; ``import numpy`` alone is shown for scale.
Ends with one line: RESULT help_s=... import_numpy_s=... python_s=... help_over_python=...
import_numpy_over_python=...
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time


def _min_wall(cmd: list[str], runs: int) -> float:
    """Least wall time of ``runs`` runs of ``cmd`` [s] (output discarded; a failure raises)."""
    best = float("inf")
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(
            cmd,
            check=True,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env={**os.environ, "OPENBLAS_NUM_THREADS": "1"},
        )
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=10, help="runs per command (default 10)")
    args = ap.parse_args()
    py = sys.executable
    base = _min_wall([py, "-c", "pass"], args.runs)
    helps = _min_wall([py, "-m", "brakesqueal.cli", "--help"], args.runs)
    numpy = _min_wall([py, "-c", "import numpy"], args.runs)
    print(f"python -c pass                  {base:.3f} s")
    print(f"python -m brakesqueal.cli --help {helps:.3f} s  ({helps / base:.1f} x the interpreter start)")
    print(f"python -c 'import numpy'        {numpy:.3f} s  ({numpy / base:.1f} x)")
    print(
        f"RESULT help_s={helps:.3f} import_numpy_s={numpy:.3f} python_s={base:.3f} "
        f"help_over_python={helps / base:.2f} import_numpy_over_python={numpy / base:.2f}"
    )


if __name__ == "__main__":
    main()
