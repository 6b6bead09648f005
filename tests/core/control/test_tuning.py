"""Step-response metrics against closed forms, and the step-response run per loop."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.core.control.tracked import TrackedController
from app.core.control.tuning import step_metrics, tracked_step_response
from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.params import TrackedParams


def test_first_order_lag():
    # 1 - e^{-t/τ}: rise τ ln 9 (10 → 90 %), settling (2 %) τ ln 50, no overshoot
    tau = 0.3
    t = np.linspace(0, 5, 50001)
    m = step_metrics(t, 2.0 * (1 - np.exp(-t / tau)), 2.0)
    assert m.rise_time == pytest.approx(tau * math.log(9), rel=1e-6)
    assert m.settling_time == pytest.approx(tau * math.log(50), rel=1e-6)
    assert m.overshoot == 0.0
    assert m.steady_state_error == pytest.approx(2.0 * math.exp(-5 / tau), abs=1e-12)


def test_second_order_overshoot():
    # ζ = 0.3, ω_n = 4: peak overshoot exp(-ζπ/√(1-ζ²)) = 37.2 %
    z, w = 0.3, 4.0
    wd = w * math.sqrt(1 - z * z)
    t = np.linspace(0, 10, 100001)
    y = 1 - np.exp(-z * w * t) * (np.cos(wd * t) + z / math.sqrt(1 - z * z) * np.sin(wd * t))
    m = step_metrics(t, y, 1.0)
    assert m.overshoot == pytest.approx(
        100 * math.exp(-z * math.pi / math.sqrt(1 - z * z)), rel=1e-5
    )
    # the envelope bound of the 2 % settling time, 4/(ζ ω_n), is an estimate: within 25 %
    assert m.settling_time == pytest.approx(4 / (z * w), rel=0.25)


def test_a_response_that_never_settles():
    t = np.linspace(0, 1, 101)
    m = step_metrics(t, 0.5 * t, 1.0)
    assert m.rise_time is None and m.settling_time is None
    assert m.steady_state_error == pytest.approx(0.5)
    with pytest.raises(ValueError):
        step_metrics(t, t, 0.0)


def test_heading_step_response_of_the_derived_loop():
    # the placed triple pole answers 1 - e^{-ωt}(1 + ωt - (ωt)²) (docs/control.md)
    w = 10.0
    t = np.linspace(0, 3, 300001)
    exact = step_metrics(t, 1 - np.exp(-w * t) * (1 + w * t - (w * t) ** 2), 1.0)
    r = tracked_step_response(TrackedModel(TrackedParams()), TrackedController(), "heading", 0.05)
    assert r.metrics.overshoot == pytest.approx(exact.overshoot, abs=1.0)
    assert r.metrics.rise_time == pytest.approx(exact.rise_time, rel=0.05)
    assert r.metrics.settling_time == pytest.approx(exact.settling_time, rel=0.05)
    assert abs(r.metrics.steady_state_error) < 1e-4


def test_lateral_step_response_is_first_order():
    # the lateral P loop closes to a lag of 1/ω_x behind a faster heading loop
    r = tracked_step_response(
        TrackedModel(TrackedParams()), TrackedController(), "lateral", 0.01, t_end=6.0
    )
    assert r.loop == "lateral" and r.setpoint[-1] == 0.01
    assert r.metrics.overshoot < 5.0
    assert r.metrics.rise_time == pytest.approx(math.log(9) / 2.0, rel=0.25)
    assert abs(r.metrics.steady_state_error) < 1e-4
