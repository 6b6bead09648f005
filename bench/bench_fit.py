"""Benchmark of the tracked robot's fit checker (run: python bench/bench_fit.py).

Prints wall-clock times only; nothing here asserts on them.  Targets: a single check ≲ 1 ms,
auto-fit ≲ 10 ms (every slider move), vectorized ≥ 10⁶ checks/s, envelope ≤ 100 ms.

1. single ``check_fit`` latency (median of 300) in a round pipe, a duct and a vertical pipe;
2. ``autofit`` latency (median of 30) in the same pipes and near the round-pipe limit;
3. ``check_fit_batch`` throughput on 10⁵ random configurations, beside the corner-by-corner
   kernel it replaced (``tests/core/tracked/fit_reference.py``, the tests' reference) timed
   in the same run - on a shared machine the ratio says more than either figure; the kernel
   is pure numpy (no JIT);
4. ``envelope`` of the default mechanism (uncached, best of 3) and ``elbow_passage`` (with
   the smallest-radius search), for reference.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from app.core.tracked.autofit import autofit  # noqa: E402
from app.core.tracked.elbow import elbow_passage  # noqa: E402
from app.core.tracked.envelope import _envelope  # noqa: E402
from app.core.tracked.fit import (  # noqa: E402
    ANGLE_TOL,
    GAP_TOL,
    check_fit,
    check_fit_batch,
    resolve_mode,
)
from app.core.tracked.mechanism import Mechanism  # noqa: E402
from app.core.tracked.pipes import Pipe  # noqa: E402
from bench._joints import random_joints  # noqa: E402
from bench._timing import line, median_time  # noqa: E402
from tests.core.tracked.fit_reference import reference_kernel  # noqa: E402

MECH = Mechanism()
PIPES = {
    "round Ø250 horizontal": Pipe(diameter=0.25),
    "duct 250 × 220 horizontal": Pipe(shape="rectangular", width=0.25, height=0.22),
    "round Ø250 vertical": Pipe(diameter=0.25, orientation="vertical"),
}
W = 46  # label column


def main() -> None:
    print(f"Locomotion Studio fit-checker benchmark (numpy {np.__version__})")
    print("1. Single check_fit (median of 300)")
    fits = {label: autofit(MECH, pipe) for label, pipe in PIPES.items()}
    for label, pipe in PIPES.items():
        j = fits[label].joints
        sec = median_time(lambda j=j, p=pipe: check_fit(MECH, j, p), 300)
        line(label, sec, "target ≲ 1 ms", width=W)

    print("2. autofit (median of 30)")
    cases = dict(PIPES)
    cases["round Ø211 horizontal (near the limit)"] = Pipe(diameter=0.211)
    cases["round Ø450 horizontal"] = Pipe(diameter=0.45)
    for label, pipe in cases.items():
        sec = median_time(lambda p=pipe: autofit(MECH, p), 30)
        msg = autofit(MECH, pipe).message[:50]
        line(label, sec, f"target ≲ 10 ms; {msg}", width=W)

    print("3. check_fit_batch, 10^5 random configurations (numpy; the replaced kernel beside)")
    q = random_joints(MECH, 100_000)
    for label, pipe in PIPES.items():
        sec, _ = median_time(lambda p=pipe: check_fit_batch(MECH, q, p), 5)
        mode = resolve_mode(pipe, None)
        old, _ = median_time(
            lambda p=pipe, m=mode: reference_kernel(MECH, q, p, m, GAP_TOL, ANGLE_TOL), 3
        )
        line(
            label,
            sec,
            f"{len(q) / sec:,.0f} checks/s (target ≥ 1,000,000); replaced kernel "
            f"{len(q) / old:,.0f}/s: × {old / sec:.1f}",
            width=W,
        )

    print("4. For reference")
    env, best = None, float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        env = _envelope.__wrapped__(MECH, 1.0)
        best = min(best, time.perf_counter() - t0)
    line(
        "envelope (uncached, best of 3)",
        best,
        f"target ≤ 100 ms; round min Ø{env.round_min_diameter * 1e3:.1f} mm",
        width=W,
    )
    for label, pipe, joints in (
        (
            "elbow R 400 mm, fixed joints, horizontal plane",
            PIPES["round Ø250 horizontal"],
            fits["round Ø250 horizontal"].joints,
        ),
        ("elbow R 400 mm, auto-fit along the way", PIPES["round Ø250 horizontal"], None),
        ("elbow R 400 mm, vertical pipe, auto-fit", PIPES["round Ø250 vertical"], None),
    ):
        t0 = time.perf_counter()
        res = elbow_passage(MECH, joints, pipe, 0.4, "horizontal")
        line(label, time.perf_counter() - t0, res.message, width=W)


if __name__ == "__main__":
    main()
