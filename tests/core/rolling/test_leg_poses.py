"""Each leg of a run placed by its own motor angles (``leg_poses``), against the runs' own
mass centres and the cross rig's formula."""

import math

import numpy as np
import pytest

from app.core.rolling.design import RollingDesign
from app.core.rolling.leg_poses import CROSS_MOTOR_OF_LEG, rotate
from app.core.rolling.mass import mass_properties
from app.core.rolling.runs import RollingRun, run_rolling


def test_each_leg_has_the_motor_on_its_side():
    # motors at 45° (front-left), 135° (rear-left), 225° (rear-right), 315° (front-right);
    # legs front-left, front-right, rear-left, rear-right
    assert CROSS_MOTOR_OF_LEG == (0, 3, 1, 2)


@pytest.mark.parametrize("kind", ["constant", "circle"])
def test_the_planar_and_pendulum_runs_turn_every_leg_onto_the_run_mass_centre(kind):
    design = RollingDesign()
    traj = run_rolling(design, RollingRun(kind=kind, t_end=3.0))
    assert traj.leg_quat.shape == (len(traj.t), 4, 4)
    mc = mass_properties(design).mc
    moved = rotate(traj.leg_quat, np.broadcast_to(mc, (len(traj.t), 4, 3)))
    # the legs' assembly is one body in these models: every leg turns it onto the core's com
    assert moved == pytest.approx(np.repeat(traj.com[:, None], 4, axis=1), abs=1e-12)


def test_the_cross_rig_turns_each_leg_by_its_own_motor():
    design = RollingDesign()
    # motors 1 and 2 at +1 rad/s, 3 and 4 at −1: the pairs turn their legs differently
    traj = run_rolling(
        design, RollingRun(kind="functions", functions=("1", "1", "-1", "-1"), t_end=3.0)
    )
    mp = mass_properties(design)
    mc, r = mp.mc, mp.r_axis
    moved = rotate(traj.leg_quat, np.broadcast_to(mc, (len(traj.t), 4, 3)))
    # the rig's leg m: ρ_m = r (sin θ_m e_m − cos θ_m ẑ), e_m = a_m × ẑ, a_m at 45° + 90° m
    motor_of_leg = {0: 0, 1: 3, 2: 1, 3: 2}
    for leg, m in motor_of_leg.items():
        az = math.radians(45 + 90 * m)
        e = np.cross([math.cos(az), math.sin(az), 0.0], [0.0, 0.0, 1.0])
        th = traj.motor_angles[m]
        rho = r * (np.sin(th)[:, None] * e - np.cos(th)[:, None] * np.array([0.0, 0.0, 1.0]))
        assert moved[:, leg] == pytest.approx(rho, abs=1e-12)
    assert moved.mean(axis=1) == pytest.approx(traj.com, abs=1e-12)
    # not one pendulum: front-left and front-right sit on different motors and part ways
    assert np.max(np.abs(moved[-1, 0] - moved[-1, 1])) > 1e-3
