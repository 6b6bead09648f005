"""Benchmark of the tracked robot's fit checker (run: python bench/bench_fit.py).

Prints wall-clock times only; nothing here asserts on them.  Targets: a single check ≲ 1 ms,
auto-fit ≲ 10 ms (every slider move), vectorized ≥ 10⁶ checks/s, envelope ≤ 100 ms.

1. single ``check_fit`` latency (median of 300) in a round pipe, a duct and a vertical pipe;
2. ``autofit`` latency (median of 30) in the same pipes and near the round-pipe limit;
3. ``check_fit_batch`` throughput on 10⁵ random configurations with each kernel: the
   compiled one (numba, ``fit_kernel_jit``; its compile or cache-load time first) and the
   numpy one (``STUDIO_FIT_KERNEL=numpy``), best of 5 in wall-clock and in CPU time (the CPU
   figure is what one core does; on a loaded machine the wall figure is the load's share),
   interleaved, with the load average beside; then the corner-by-corner kernel the numpy one
   replaced (``tests/core/tracked/fit_reference.py``) - the ratios say more than the figures;
4. ``envelope`` of the default mechanism (uncached, best of 3) and ``elbow_passage`` (with
   the smallest-radius search), for reference.

``--batch`` runs section 3 only.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from app.core.tracked import fit_compiled  # noqa: E402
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
    if "--batch" in sys.argv[1:]:
        batch()
        return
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

    batch()
    reference(fits)


def _load() -> str:
    return "load average " + ", ".join(f"{x:.1f}" for x in os.getloadavg())


def _best(fn, n: int) -> tuple[float, float]:
    """Best wall and best CPU time (s) of n calls."""
    wall = cpu = float("inf")
    for _ in range(n):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall, cpu = min(wall, time.perf_counter() - t0), min(cpu, time.process_time() - c0)
    return wall, cpu


def batch(repeat: int = 5) -> None:
    """Section 3: both kernels on the same 10⁵ rows, interleaved, then the replaced one."""
    q = random_joints(MECH, 100_000)
    print(f"3. check_fit_batch, 10^5 random configurations, best of {repeat} ({_load()})")
    t0 = time.perf_counter()
    ready = fit_compiled.warm(wait=True)
    if ready is None:
        print("  numba kernel: not available (numba missing or STUDIO_FIT_KERNEL=numpy)")
    else:
        print(
            f"  numba kernel ready in {time.perf_counter() - t0:.2f} s (compiled, or loaded "
            "from numba's cache; in the studio this runs in the background)"
        )
    kernels = ("auto", "numpy") if ready is not None else ("numpy",)
    for label, pipe in PIPES.items():
        best = {name: [float("inf")] * 2 for name in kernels}
        for _ in range(repeat):  # interleaved: both kernels see the same load
            for name in kernels:
                fit_compiled.select(name)
                check_fit_batch(MECH, q[:100], pipe)
                wall, cpu = _best(lambda p=pipe: check_fit_batch(MECH, q, p), 1)
                best[name] = [min(best[name][0], wall), min(best[name][1], cpu)]
        fit_compiled.select(None)
        for name in kernels:
            wall, cpu = best[name]
            word = "numba" if name == "auto" else "numpy"
            extra = f"{len(q) / wall:>10,.0f} checks/s wall, {len(q) / cpu:>10,.0f} CPU"
            if name == "auto":
                num_wall, num_cpu = best["numpy"]
                extra += f"  (× {num_wall / wall:.1f} / × {num_cpu / cpu:.1f} the numpy kernel)"
            line(f"{label}, {word}", wall, extra, width=W)
    print(f"  target ≥ 1,000,000 checks/s ({_load()})")
    pipe = PIPES["round Ø250 horizontal"]
    mode = resolve_mode(pipe, None)
    fit_compiled.select("numpy")
    new, _ = _best(lambda: check_fit_batch(MECH, q, pipe), 3)
    fit_compiled.select(None)
    old, _ = _best(lambda: reference_kernel(MECH, q, pipe, mode, GAP_TOL, ANGLE_TOL), 3)
    line(
        "round Ø250 horizontal, replaced kernel",
        old,
        f"{len(q) / old:>10,.0f} checks/s wall: the numpy kernel × {old / new:.1f}",
        width=W,
    )


def reference(fits) -> None:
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
