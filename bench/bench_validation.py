"""Benchmark of the validation report (run: python bench/bench_validation.py [--fast]).

Prints the wall-clock time of every case (fast ones, then the slow ones: the paper's 80 s
square path and the four circles against MuJoCo, the sympy derivation of the CQR leg
torque), the totals of the two subsets and the rows' verdicts.  Nothing here asserts on
times.  Without MuJoCo (a test extra) its rows are ``not run`` and take no time.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.core.validation.cases import selected  # noqa: E402
from app.core.validation.report import run_cases  # noqa: E402


def main() -> None:
    subset = "fast" if "--fast" in sys.argv[1:] else "full"
    print(f"validation report, subset {subset}: seconds per case")
    t0 = time.perf_counter()
    verdicts: dict[str, int] = {}
    totals = {"fast": 0.0, "slow": 0.0}
    for case in selected(subset):
        rows, seconds = run_cases([case])
        dt = seconds["slow" if case.slow else "fast"]
        totals["slow" if case.slow else "fast"] += dt
        for r in rows:
            verdicts[r.verdict] = verdicts.get(r.verdict, 0) + 1
        kinds = ", ".join(sorted({r.verdict for r in rows}))
        print(
            f"  {case.name:38s} {'slow' if case.slow else 'fast'}  {dt:8.2f} s  {len(rows):3d} rows ({kinds})"
        )
    print(
        f"  fast subset {totals['fast']:.1f} s, slow subset {totals['slow']:.1f} s, "
        f"total {time.perf_counter() - t0:.1f} s"
    )
    print("  verdicts: " + ", ".join(f"{n} {v}" for v, n in verdicts.items()))


if __name__ == "__main__":
    main()
