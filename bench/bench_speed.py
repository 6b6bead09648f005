"""The speed figures of the studio's hot paths (run: python bench/bench_speed.py [--repeat N]).

Prints figures only; nothing here asserts on them.  Each case is run ``--repeat`` times,
interleaved with the cases it is compared with, and the best CPU time of the process
(``time.process_time``: what the case itself costs, less disturbed than wall time on a shared
machine) is printed beside the best wall time; ratios are of CPU times taken in the same run.

1. a 10 s forward run at 1 kHz output: constant torques beside a motion function on both
   tracks and on one track (the spiral), and the ratio to the constant run;
2. the envelope of the default mechanism, uncached;
3. the fit check of one configuration, computed and remembered (the fit route's two paths).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.core.tracked.dynamics import TrackedModel  # noqa: E402
from app.core.tracked.envelope import _envelope  # noqa: E402
from app.core.tracked.fit import check_fit  # noqa: E402
from app.core.tracked.fit_cache import fit_report  # noqa: E402
from app.core.tracked.mechanism import Joints, Mechanism  # noqa: E402
from app.core.tracked.params import TrackedParams  # noqa: E402
from app.core.tracked.pipes import Pipe  # noqa: E402
from app.core.tracked.simulate import simulate  # noqa: E402

SINE = "0.15 + 0.01*sin(2*pi*time)"


def best(cases: dict, repeat: int) -> dict[str, tuple[float, float]]:
    """(best CPU s, best wall s) per case, the cases interleaved round by round."""
    out = {k: (float("inf"), float("inf")) for k in cases}
    for fn in cases.values():
        fn()  # warm-up
    for _ in range(repeat):
        for name, fn in cases.items():
            c0, w0 = time.process_time(), time.perf_counter()
            fn()
            cpu, wall = time.process_time() - c0, time.perf_counter() - w0
            out[name] = (min(out[name][0], cpu), min(out[name][1], wall))
    return out


def show(label: str, cpu_wall: tuple[float, float], extra: str = "") -> None:
    cpu, wall = cpu_wall
    print(f"  {label:<46s} {cpu * 1e3:8.2f} ms CPU  {wall * 1e3:8.2f} ms wall  {extra}".rstrip())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    n = parser.parse_args().repeat
    print(f"== speed (best of {n}; load average {os.getloadavg()[0]:.2f} at the start)")
    model = TrackedModel(TrackedParams())

    def run(torques):
        return lambda: simulate(model, torques=torques, t_end=10.0, dt=1e-3)

    print("1. Forward run, 10 s at 1 kHz output")
    runs = best(
        {
            "constant torques (0.15, 0.15) N·m": run((0.15, 0.15)),
            f"{SINE}, both tracks": run((SINE, SINE)),
            f"{SINE} on track 1 (spiral)": run((SINE, 0.15)),
        },
        n,
    )
    base = next(iter(runs.values()))[0]
    for label, t in runs.items():
        show(label, t, f"{t[0] / base:.2f} × constant")

    print("2. Envelope of the default mechanism, uncached")
    mech = Mechanism()
    show("envelope", best({"envelope": lambda: _envelope.__wrapped__(mech, 1.0)}, n)["envelope"])

    print("3. Fit check of one configuration (the fit route's core)")
    pipe, joints = Pipe(diameter=0.2), Joints()
    fits = best(
        {
            "computed (check_fit)": lambda: check_fit(mech, joints, pipe),
            "remembered (fit_report, same inputs)": lambda: fit_report(mech, joints, pipe, None),
        },
        n * 20,
    )
    for label, t in fits.items():
        show(label, t)
    print(f"  load average at the end: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
