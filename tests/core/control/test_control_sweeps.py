"""Tuning through the sweeps and the optimisation: the ``control`` analysis' costs (an energy
balance), controller fields and explicit gains addressed by dotted path, and a COBYLA search
over a loop's pole with the cost the user picks."""

from __future__ import annotations

import numpy as np
import pytest

from app.core.control.tracked import TrackedController
from app.core.control.tracked_run import simulate_controlled
from app.core.control.tuning import run_costs
from app.core.designs import new_design
from app.core.sweeps.analyses import evaluate_point
from app.core.sweeps.optimize import OptimizeSpec, optimize
from app.core.sweeps.spec import SweepSpec, plan
from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.params import TrackedParams

P = TrackedParams()
UNEQUAL = {"s2": 0.021}
SHORT = {"simulation.t_end": 3.0, "simulation.dt": 0.01}


def test_energy_is_the_kinetic_energy_plus_the_pulls_work():
    # no resistances but the pull: the motors deliver ½ m_t V² + I_X Σ α̇²/2 + P_u s_C
    # (the torques stay positive: nothing is braked)
    ctl = TrackedController(speed_control=True, speed=0.1, period=0.01)
    run = simulate_controlled(TrackedModel(P), ctl, t_end=4.0, dt=0.001)
    r = run.result
    assert np.all(r.M_n1 > 0) and np.all(r.M_n2 > 0)
    m_t = P.m_R + 2 * P.m
    kinetic = 0.5 * m_t * r.V_C[-1] ** 2 + 0.5 * P.I_X * (
        r.alpha_dot1[-1] ** 2 + r.alpha_dot2[-1] ** 2
    )
    costs = run_costs(r, run.trace)
    assert costs.energy == pytest.approx(kinetic + P.P_u * r.s_C[-1], rel=2e-3)
    assert costs.peak_torque == pytest.approx(max(r.M_n1.max(), r.M_n2.max()))
    assert costs.heading_error == 0.0 and costs.saturated_time == 0.0
    assert costs.speed_error > 0 and costs.path_error == 0.0


def test_control_analysis_sweeps_an_explicit_gain_by_dotted_path():
    heading_pid = {"kp": 2.0, "ki": 6.7, "kd": 0.2, "period": 0.01, "u_min": -0.5, "u_max": 0.5}
    fixed = {
        **SHORT,
        "simulation.controller": {
            "heading_hold": True,
            "speed_control": True,
            "period": 0.01,
            "heading_pid": heading_pid,
        },
        "simulation.disturbance": UNEQUAL,
    }
    spec = SweepSpec(
        parameters={"simulation.controller.heading_pid.kp": {"values": [0.5, 2.0]}},
        fixed=fixed,
        analyses=["control"],
    )
    p = plan(spec, max_points=10)
    rows = [evaluate_point(p.design(i), ["control"])[0] for i in range(2)]
    assert p.design(0).tracked.simulation.controller.heading_pid.kp == 0.5
    # the stiffer heading loop keeps C nearer the axis
    assert rows[1]["control.path_error"] < rows[0]["control.path_error"]
    assert rows[1]["control.contact"] is False


def test_no_controller_is_a_row_error():
    out, err = evaluate_point(new_design("tracked"), ["control"])
    assert out == {} and "simulation.controller" in err


def test_optimise_the_heading_pole_for_path_error_under_a_torque_bound():
    spec = OptimizeSpec(
        variables={
            "simulation.controller.heading_bandwidth": {"lo": 1.0, "hi": 20.0, "start": 2.0}
        },
        fixed={
            **SHORT,
            "simulation.controller": {"heading_hold": True, "speed_control": True, "period": 0.01},
            "simulation.disturbance": UNEQUAL,
        },
        objective="control.path_error",
        constraints=[{"output": "control.peak_torque", "op": "<=", "value": 0.3}],
        max_evaluations=8,
    )
    res = optimize(spec)
    first = res.evaluations[0]
    assert first.point["simulation.controller.heading_bandwidth"] == pytest.approx(2.0)
    best = res.model_dump()
    assert best["optimum"] is not None
    assert best["objective"] < first.objective
    assert all(e.constraints[0] is not None for e in res.evaluations)
