"""The SQR's closed-loop square in MuJoCo, driven by the same controller.

MuJoCo builds the four-motor rig independently (``app/core/validation/mujoco_rolling.py``:
a sphere on a stiff no-slip contact carrying four point masses pushed by internal forces
along θ̇_k = u_k − a_k·Ω); the controller object (:class:`SqrLoop`) is stepped inside
MuJoCo's loop every 0.02 s and reads its encoders from MuJoCo's state (each leg's tilt
about its axis plus the shell's rotation about it), not from the studio's.  The studio's
run uses the same point-mass rig (no leg inertia about its own centre) so that both engines
carry the same robot; the controller is the default one (LQR gains, 1 s preview).

Agreement reached (one run, asserted with margin): 0.63 mm over the 80 s square, 0.02 % of the
3.22 m side (the test asks for 1 %); the rest is MuJoCo's soft contact, the PD that makes its
masses follow the motor law at the 1 ms step, and the encoders' count flipping at a few
samples where the two runs differ by micrometres.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from app.core.control.sqr import SqrLoop
from app.core.control.sqr_paths import path_metrics, reference
from app.core.control.sqr_setup import SqrController
from app.core.rolling.design import get_preset
from app.core.rolling.sampled import simulate_cross_sampled
from app.core.rolling.spatial import cross_rig, sphere_params
from app.core.validation.mujoco_rolling import HAVE_MUJOCO, run_cross_mujoco

pytestmark = pytest.mark.skipif(not HAVE_MUJOCO, reason="mujoco not installed")

DEFAULT = get_preset("sqr-default")
SIDE = 19 * math.sqrt(2) * DEFAULT.shell.R1
GAMMA_V, T_END = 0.01, 80.0


def test_closed_loop_square_in_mujoco_agrees_with_the_studio():
    sp = sphere_params(DEFAULT)
    rig = replace(cross_rig(DEFAULT), inertia=np.zeros(4))  # point-mass legs, as in MuJoCo
    ctrl = SqrController()
    ref = reference(ctrl, DEFAULT.shell.R1, T_END + ctrl.period)
    studio_loop = SqrLoop(DEFAULT, ctrl, ref, gamma_v=GAMMA_V)
    run = simulate_cross_sampled(
        sp, rig, studio_loop.step, period=ctrl.period, t_end=T_END, dt=0.05, gamma_v=GAMMA_V
    )
    mj_loop = SqrLoop(DEFAULT, ctrl, ref, gamma_v=GAMMA_V)
    out = run_cross_mujoco(
        sp,
        rig,
        None,
        T_END,
        gamma_v=GAMMA_V,
        ts=1e-3,
        kp=1e4,
        every=50,
        control=mj_loop.step,
        period=ctrl.period,
    )
    assert out[-1, 0] == pytest.approx(T_END)
    assert len(mj_loop.series.t) == len(studio_loop.series.t) == round(T_END / ctrl.period)
    xi = np.interp(run.t, out[:, 0], out[:, 1])
    yi = np.interp(run.t, out[:, 0], out[:, 2])
    assert np.max(np.hypot(xi - run.x, yi - run.y)) < 0.01 * SIDE
    # both engines see the same corners: the closed loop's measures agree too
    m_studio = path_metrics(ref, run.t, run.x, run.y)
    m_mj = path_metrics(ref, out[:, 0], out[:, 1], out[:, 2])
    assert m_mj.corner_overshoot == pytest.approx(m_studio.corner_overshoot, abs=0.01 * SIDE)
    assert m_mj.time_to_complete == pytest.approx(m_studio.time_to_complete, abs=0.5)
