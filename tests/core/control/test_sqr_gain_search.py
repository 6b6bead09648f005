"""Tuning the SQR's path follower through the sweeps and the optimisation: the ``sqr_control``
analysis' energy against the rolling resistance's dissipation, the controller's gains
addressed by dotted path, and a COBYLA search from a poor swing gain that lowers the path
error the user picked."""

from __future__ import annotations

import pytest

from app.core.control.sqr_tuning import motor_energy
from app.core.designs import new_design
from app.core.rolling.design import get_preset
from app.core.rolling.sampled import simulate_cross_sampled
from app.core.rolling.spatial import cross_rig, sphere_params
from app.core.sweeps.analyses import evaluate_point
from app.core.sweeps.optimize import OptimizeSpec, optimize
from app.core.sweeps.spec import SweepSpec, plan

# A corner at 3 s, the reference stops at 6 s: a short path that still has a corner.
SHORT_PATH = {"heading": "IF(time-3: 0, 0, PI/2)", "rate": "IF(time-6: SQRT(2), 0, 0)"}
SHORT = {"setup.run.t_end": 8.0, "setup.run.dt": 0.05}


def test_energy_in_steady_rolling_is_the_rolling_resistances_dissipation():
    # motors 1/3 at ±1 rad/s: once the legs' swing has died out (ζ = 0.35 at γ_v = 0.05,
    # time constant 1/(ζ ω_n) ≈ 1 s) the shell rolls at φ̇ = u = 1 rad/s and the motors
    # deliver exactly what the viscous resistance takes, γ_v |Ω|² = γ_v (W)
    gamma_v = 0.05
    d = get_preset("sqr-default")
    run = simulate_cross_sampled(
        sphere_params(d),
        cross_rig(d),
        lambda _t, _a: [1.0, 0.0, -1.0, 0.0],
        period=0.02,
        t_end=20.0,
        dt=0.01,
        gamma_v=gamma_v,
    )
    tail = run.t >= 15.0
    e = motor_energy(run.t[tail], run.motor_speeds[:, tail], run.motor_torques[:, tail])
    assert e == pytest.approx(gamma_v * 1.0**2 * 5.0, rel=1e-3)


def test_sqr_control_sweeps_the_position_gain_by_dotted_path():
    controller = {**SHORT_PATH, "position": {"kp": 100.0, "ki": 40.0}}
    spec = SweepSpec(
        family="sqr",
        parameters={"setup.run.controller.position.kp": {"values": [100.0, 400.0]}},
        fixed={**SHORT, "setup.run.controller": controller},
        analyses=["sqr_control"],
    )
    p = plan(spec, max_points=10)
    designs = [p.design(i) for i in range(2)]
    assert [d.rolling.setup.run.controller.position.kp for d in designs] == [100.0, 400.0]
    rows = [evaluate_point(d, ["sqr_control"]) for d in designs]
    assert all(err is None for _, err in rows), rows
    # the stiffer position loop holds the corner tighter (and needs more torque to)
    out = [r for r, _ in rows]
    assert out[1]["sqr_control.path_error_rms"] < out[0]["sqr_control.path_error_rms"]
    assert all(r["sqr_control.energy"] > 0 for r in out)


def test_optimise_the_swing_gain_for_path_error_from_a_poor_start():
    # swing gain 2 rad/s per rad barely damps the legs (RMS path error ≈ 0.2 m); the derived
    # (LQR) value is 15: the search must find a far better one within its 8 evaluations
    spec = OptimizeSpec(
        family="sqr",
        variables={"setup.run.controller.swing_gain": {"lo": 0.0, "hi": 40.0, "start": 2.0}},
        fixed={**SHORT, "setup.run.controller": SHORT_PATH},
        objective="sqr_control.path_error_rms",
        constraints=[{"output": "sqr_control.peak_torque", "op": "<=", "value": 0.2}],
        max_evaluations=8,
    )
    res = optimize(spec)
    first = res.evaluations[0]
    assert first.point["setup.run.controller.swing_gain"] == pytest.approx(2.0)
    assert first.objective > 0.1
    assert res.optimum is not None
    assert res.objective < 0.2 * first.objective
    assert all(e.constraints[0] is not None for e in res.evaluations)


def test_the_energy_is_an_output_the_user_can_pick():
    design = new_design("sqr")
    doc = design.model_dump()
    doc["rolling"]["setup"]["run"].update(t_end=2.0, dt=0.05, controller=SHORT_PATH)
    out, err = evaluate_point(type(design).model_validate(doc), ["sqr_control"])
    assert err is None and out["sqr_control.energy"] > 0
