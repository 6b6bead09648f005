"""The SQR closed loop as a sweep analysis (``sqr_control``): one point is the core's run,
and a sweep over the motor limit moves the corner as the preview's closed form says."""

from __future__ import annotations

import math

import pytest

from app.core.control.sqr import run_controlled
from app.core.control.sqr_setup import SqrController
from app.core.designs import new_design
from app.core.sweeps.analyses import evaluate_point
from app.core.sweeps.spec import apply_point

T_END = 24.0  # the first corner and 5 s after it


def _base_doc(limit: float = 4.0) -> dict:
    design = new_design("sqr", "sqr-default", name="sweep")
    doc = design.model_dump()
    run = doc["rolling"]["setup"]["run"]
    run.update(t_end=T_END, dt=0.05, controller={"motor_limit": limit})
    return doc


def _reversal_time(u_max: float, w0: float = 1.0, kappa: float = 1.032, wn: float = 2.904):
    """``T_r = ψ/ω_n``, ``cos ψ = (Δ − 2ω0)/(Δκ)``, ``Δ = u_max + ω0`` (test_sqr.py)."""
    d = u_max + w0
    return math.acos((d - 2 * w0) / (d * kappa)) / wn


def test_one_point_is_the_cores_closed_loop():
    doc = _base_doc()
    design = apply_point(doc, {}, {})
    out, err = evaluate_point(design, ["sqr_control"])
    assert err is None
    core = run_controlled(design.rolling, SqrController(), t_end=T_END, dt=0.05, compare=False)
    assert out["sqr_control.corner_overshoot"] == pytest.approx(core.metrics.corner_overshoot)
    assert out["sqr_control.peak_torque"] == pytest.approx(core.metrics.peak_torque)
    assert math.isnan(out["sqr_control.time_to_complete"])  # the square is not done at 24 s
    assert 0 < out["sqr_control.saturated"] < 0.05


def test_a_lower_motor_limit_gives_the_longer_reversal_its_corner():
    doc = _base_doc()
    path = {"setup.run.controller.motor_limit": "rolling.setup.run.controller.motor_limit"}
    corner = {}
    for limit in (2.5, 4.0):
        design = apply_point(doc, path, {"setup.run.controller.motor_limit": limit})
        out, err = evaluate_point(design, ["sqr_control"])
        assert err is None
        corner[limit] = out["sqr_control.corner_overshoot"]
    # E_pv = R1 ω0 T_r/(4√2): the corner grows with the reversal time
    expected = _reversal_time(2.5) / _reversal_time(4.0)
    assert corner[2.5] / corner[4.0] == pytest.approx(expected, rel=0.25)
