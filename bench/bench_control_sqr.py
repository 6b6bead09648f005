"""SQR path following: compute time of the closed loop beside the open loop, and how well
each follows the paper's square and a circle (path error, corner overshoot, time to
complete).

    PYTHONPATH=. python bench/bench_control_sqr.py [--quick]

Times are the best of ``repeat`` wall-clock runs (``bench/_timing.py``); the load average
is printed beside them (compare ratios taken in the same run on a shared machine).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from app.core.control.sqr import run_controlled  # noqa: E402
from app.core.control.sqr_setup import SqrController  # noqa: E402
from app.core.rolling.design import get_preset  # noqa: E402
from app.core.rolling.trajectories import square_path  # noqa: E402
from bench._timing import timed  # noqa: E402


def _load() -> str:
    return "load average " + ", ".join(f"{v:.2f}" for v in os.getloadavg())


def _times(design, t_end: float, repeat: int) -> None:
    print(f"compute time, {t_end:g} s of the paper's square ({_load()}):")
    t_open, _ = timed(lambda: square_path(design, t_end=t_end, dt=0.05), repeat)
    print(f"  open loop (paper's motor functions, DOP853):  {t_open * 1e3:8.0f} ms   1.00x")
    for period in (0.02, 0.001):
        ctrl = SqrController(period=period)
        t_cl, _ = timed(
            lambda ctrl=ctrl: run_controlled(design, ctrl, t_end=t_end, dt=0.05, compare=False),
            repeat,
        )
        print(
            f"  closed loop at {1 / period:5.0f} Hz (RK4 + observer):   {t_cl * 1e3:8.0f} ms "
            f"  {t_cl / t_open:5.2f}x"
        )


def _measures(design, ctrl: SqrController, t_end: float, title: str) -> None:
    r = run_controlled(design, ctrl, t_end=t_end, dt=0.05)
    print(f"{title} ({_load()}):")
    cols = [("closed", r.metrics), ("open", r.open_loop)]
    if r.open_loop_lambda is not None:
        cols.append(("open, λ", r.open_loop_lambda))
    print("  " + " " * 26 + "".join(f"{n:>12}" for n, _ in cols))
    rows = (
        ("path error max [mm]", lambda m: m.path_error_max * 1e3),
        ("path error RMS [mm]", lambda m: m.path_error_rms * 1e3),
        ("corner overshoot [mm]", lambda m: m.corner_overshoot * 1e3),
        ("time to complete [s]", lambda m: m.time_to_complete),
        ("end error [mm]", lambda m: m.end_error * 1e3),
        ("peak motor torque [mN·m]", lambda m: m.peak_torque * 1e3),
    )
    for name, f in rows:
        vals = [f(m) for _, m in cols]
        print(
            f"  {name:<26}" + "".join("         —  " if v is None else f"{v:12.1f}" for v in vals)
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="one repeat, shorter runs")
    args = ap.parse_args()
    design = get_preset("sqr-default")
    repeat = 1 if args.quick else 3
    _times(design, 30.0, repeat)
    _measures(design, SqrController(), 80.0, "the paper's square, 80 s (preview 1 s)")
    _measures(design, SqrController(preview=0.0), 80.0, "the paper's square, 80 s (preview 0)")
    _measures(design, SqrController(path="circle", radius=1.0), 30.0, "circle R = 1 m, 30 s")


if __name__ == "__main__":
    main()
