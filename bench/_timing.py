"""Timing and printing helpers shared by the benchmarks (``bench/bench_*.py``).

Every figure is wall-clock time from ``time.perf_counter``. On a shared machine a median or
a best-of-n says more than a mean, so each helper gives one of those (and ``median_time``
keeps the minimum too: the median carries other processes' load, the minimum hardly any).
Lines are printed in milliseconds, indented under the section heading of the bench.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def median_time(fn: Callable[[], object], n: int) -> tuple[float, float]:
    """(median, minimum) wall time in seconds of ``n`` calls, after one warm-up call."""
    fn()  # warm-up: imports, caches and first-call allocations are not what is measured
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times)


def timed(fn: Callable[[], object], repeat: int = 3) -> tuple[float, object]:
    """Best wall time (s) of ``repeat`` calls and the last result."""
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def latencies(fn: Callable[[int], object], n: int) -> list[float]:
    """Wall time (s) of each of ``n`` calls ``fn(0)`` … ``fn(n - 1)``."""
    out = []
    for i in range(n):
        t0 = time.perf_counter()
        fn(i)
        out.append(time.perf_counter() - t0)
    return out


def line(
    label: str,
    seconds: float | tuple[float, float],
    extra: str = "",
    *,
    width: int = 52,
    places: int = 3,
) -> None:
    """One figure in ms; ``seconds`` may be ``median_time``'s (median, min): both are shown."""
    if isinstance(seconds, tuple):
        seconds, lo = seconds
        extra = f"(min {lo * 1e3:.{places}f}) {extra}"
    print(f"  {label:<{width}s} {seconds * 1e3:10.{places}f} ms  {extra}".rstrip())


def spread(label: str, values: list[float], *, width: int = 46) -> None:
    """Median, 95th percentile and maximum of latencies (s), in ms."""
    v = sorted(values)
    p95 = v[int(0.95 * (len(v) - 1))]
    print(
        f"  {label:<{width}} median {statistics.median(v) * 1e3:7.2f} ms   "
        f"p95 {p95 * 1e3:7.2f} ms   max {v[-1] * 1e3:7.2f} ms"
    )
