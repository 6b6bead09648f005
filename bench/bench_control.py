"""Benchmark of closed-loop control of the tracked robot (run: python bench/bench_control.py).

Prints wall-clock times only; nothing here asserts on them.  A 30 s run of the section-8
robot with 1 % more slip on track 2, output every 10 ms:

1. closed loop at a 1 kHz control rate (speed control and heading hold, 90 000 loop samples)
   beside the open-loop run of the same plant under constant torques (``simulate``, LSODA)
   and the controller's own open loop (the closed-loop command played back: a nominal
   closed-loop run, then the replay);
2. the same closed loop at 100 Hz and 10 kHz (how the cost scales with the rate).

The load average is printed beside the figures (2 shared cores: ratios taken in one run
say more than the absolute times).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from app.core.control.tracked import TrackedController, TrackedDisturbance  # noqa: E402
from app.core.control.tracked_run import simulate_controlled  # noqa: E402
from app.core.tracked.dynamics import TrackedModel  # noqa: E402
from app.core.tracked.params import TrackedParams  # noqa: E402
from app.core.tracked.simulate import simulate  # noqa: E402
from bench._timing import line, timed  # noqa: E402

T_END, DT = 30.0, 0.01
DESIGN = TrackedParams()
DIST = TrackedDisturbance(s2=DESIGN.s2 + 0.01)
PLANT = TrackedModel(DESIGN.model_copy(update={"s2": DIST.s2}))
MODEL = TrackedModel(DESIGN)
HOLD = 0.5 * DESIGN.P_u * DESIGN.r * (1 - DESIGN.s1)  # N·m: the steady torque at 10 N of pull


def _closed(period: float, feedback: bool = True):
    ctl = TrackedController(heading_hold=True, speed_control=True, speed=0.1, period=period)
    return simulate_controlled(MODEL, ctl, t_end=T_END, dt=DT, disturbance=DIST, feedback=feedback)


def main() -> None:
    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} (before)")
    print("30 s run, 1 % unequal slip, output every 10 ms")
    t_open, run_open = timed(
        lambda: simulate(PLANT, torques=(HOLD * 1.02, HOLD * 1.02), t_end=T_END, dt=DT), 3
    )
    t_closed, run = timed(lambda: _closed(1e-3), 3)
    t_replay, replay = timed(lambda: _closed(1e-3, feedback=False), 1)
    tr = run.trace
    line(
        "open loop, constant torques (simulate, LSODA)",
        t_open,
        f"max |x_C| {np.max(np.abs(run_open.x_C)) * 1e3:.1f} mm",
    )
    line(
        "closed loop at 1 kHz (speed + heading + lateral)",
        t_closed,
        f"{tr.samples} loop samples, {t_closed / tr.samples * 1e6:.1f} µs per sample, "
        f"max |x_C| {np.max(np.abs(run.result.x_C)) * 1e6:.1f} µm",
    )
    line(
        "open loop of the controller (nominal run + replay)",
        t_replay,
        f"max |x_C| {np.max(np.abs(replay.result.x_C)) * 1e3:.1f} mm",
    )
    print(f"  closed loop / open loop (simulate)                  {t_closed / t_open:10.2f} x")
    for period in (1e-2, 1e-4):
        t, r = timed(lambda period=period: _closed(period), 1)
        line(f"closed loop at {1 / period:,.0f} Hz", t, f"{r.trace.samples} loop samples")
    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} (after)")


if __name__ == "__main__":
    main()
