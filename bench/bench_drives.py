"""Benchmark of the positioning-drive torques (run: python bench/bench_drives.py).

Prints wall-clock times only; nothing here asserts on them.

1. holding torques of one configuration (``holding_torques``, median of 300), per load case,
   and the whole ``drive_torques`` result (ratings, paper comparison);
2. holding torques of 10⁴ configurations in one vectorized call (median of 20);
3. a trajectory run: the demo trajectory (301 samples) and a 10⁴-sample one, inverse
   dynamics at every sample; plus the traction verdict in a vertical pipe.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from app.core.tracked.drives import (  # noqa: E402
    DriveMotion,
    Trajectory,
    demo_trajectory,
    drive_torques,
    holding_torques,
    load_case,
    torque_series,
)
from app.core.tracked.mechanism import Joints, Mechanism  # noqa: E402
from app.core.tracked.pipes import Pipe  # noqa: E402
from app.core.tracked.traction import traction  # noqa: E402
from bench._joints import random_joints  # noqa: E402
from bench._timing import line, median_time  # noqa: E402

MECH = Mechanism()


def main() -> None:
    print(f"Locomotion Studio drive-torque benchmark (numpy {np.__version__})")
    q1 = Joints().as_array()
    print("1. One configuration (median of 300)")
    for case in ("lift_track", "vertical_press", "axial_gravity"):
        loads = load_case(case, MECH)
        line(
            f"holding_torques, {case}",
            median_time(lambda lo=loads: holding_torques(MECH, q1, lo), 300),
        )
    line(
        "drive_torques (result with ratings), lift_track",
        median_time(lambda: drive_torques(MECH, Joints(), "lift_track"), 300),
    )

    print("2. Vectorized: 10⁴ configurations in one call (median of 20)")
    q = random_joints(MECH, 10_000)
    for case in ("lift_track", "vertical_press"):
        loads = load_case(case, MECH)
        sec = median_time(lambda lo=loads: holding_torques(MECH, q, lo), 20)
        line(f"holding_torques × 10⁴, {case}", sec, f"{1e4 / sec[0]:.3g} configurations/s")

    print("3. Trajectories (inverse dynamics at every sample; median of 10)")
    demo = demo_trajectory(MECH)
    line(
        f"demo trajectory, {demo.samples} samples (3 drives, STEP)",
        median_time(lambda: drive_torques(MECH, Joints(), "lift_track", trajectory=demo), 10),
    )
    long = Trajectory(
        t_end=100.0,
        dt=0.01,
        drives={
            "left_arm": DriveMotion(expression="0.6723 + 0.5*sin(time)"),
            "right_front_ring": DriveMotion(expression="1.7777 - 0.05*sin(2*time)"),
            "right_rear_ring": DriveMotion(table=[(0.0, 0.5069), (50.0, 0.56), (100.0, 0.5069)]),
        },
    )
    sec = median_time(
        lambda: torque_series(MECH, Joints(), long, load_case("vertical_press", MECH)), 10
    )
    line(
        f"torque_series, {long.samples} samples (expression + table)",
        sec,
        f"{long.samples / sec[0]:.3g} samples/s",
    )
    vertical = Pipe(diameter=0.25, orientation="vertical")
    line(
        "traction verdict, Ø250 vertical (auto-fit pose)",
        median_time(lambda: traction(MECH, vertical, mu=0.6), 30),
    )


if __name__ == "__main__":
    main()
