"""The discrete PID block against closed forms on a first-order plant.

The plant ``tau·x' = -x + K·u`` is advanced exactly over each sample with the held output
(zero-order hold): ``x[k+1] = a·x[k] + K·(1 - a)·u[k]``, ``a = exp(-T/tau)``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from app.core.control.pid import (
    PIDConfig,
    Sensor,
    back_calculation_gain,
    measure,
    pid_initial,
    pid_step,
    sensor_rng,
)

TAU, K = 0.5, 2.0


def run(cfg: PIDConfig, setpoint, n: int):
    a = math.exp(-cfg.period / TAU)
    x, state = 0.0, pid_initial()
    xs, us, states = [], [], []
    for k in range(n):
        out, state = pid_step(cfg, state, setpoint(k * cfg.period), x)
        xs.append(x)
        us.append(out)
        states.append(state)
        x = a * x + K * (1 - a) * out.u
    return np.array(xs), us, states


def test_p_control_matches_the_discrete_closed_form():
    # u = kp·(r - x) gives x[k+1] = λ·x[k] + K(1-a)kp·r: x[k] = x∞·(1 - λ^k),
    # λ = a - K·kp·(1 - a), x∞ = K·kp/(1 + K·kp)·r.
    cfg = PIDConfig(kp=3.0, period=0.01)
    a = math.exp(-cfg.period / TAU)
    lam = a - K * cfg.kp * (1 - a)
    xs, _, _ = run(cfg, lambda t: 1.0, 300)
    k = np.arange(300)
    np.testing.assert_allclose(xs, 6.0 / 7.0 * (1 - lam**k), rtol=0, atol=1e-12)


def test_pi_with_the_plant_pole_cancelled_is_first_order():
    # ki/kp = 1/tau cancels the plant pole: the loop K·kp/(tau·s) closes to a first-order lag
    # with time constant tau/(K·kp) and no steady-state error (continuous limit, T -> 0).
    kp = 2.0
    cfg = PIDConfig(kp=kp, ki=kp / TAU, period=1e-4)
    n = 20000
    xs, _, _ = run(cfg, lambda t: 1.0, n)
    t = np.arange(n) * cfg.period
    expected = 1 - np.exp(-t * K * kp / TAU)
    assert np.max(np.abs(xs - expected)) < 2e-3
    assert abs(xs[-1] - 1.0) < 1e-6


def test_output_saturates_at_the_limits_and_says_so():
    cfg = PIDConfig(kp=50.0, ki=5.0, u_min=-0.3, u_max=0.7, period=0.01)
    _, us, _ = run(cfg, lambda t: 1.0 if t < 1 else -1.0, 300)
    assert max(o.u for o in us) == 0.7 and min(o.u for o in us) == -0.3
    assert us[0].saturated and us[0].u_unsat == pytest.approx(50.0)
    assert all(o.saturated == (o.u != o.u_unsat) for o in us)
    assert all(-0.3 <= o.u <= 0.7 for o in us)


def test_limits_of_a_sample_narrow_the_configured_range():
    cfg = PIDConfig(kp=10.0, u_min=-1.0, u_max=1.0)
    out, _ = pid_step(cfg, pid_initial(), 1.0, 0.0, limits=(-0.4, 0.25))
    assert out == (0.25, 10.0, True)
    out, _ = pid_step(cfg, pid_initial(), -1.0, 0.0, limits=(-5.0, 5.0))
    assert out.u == -1.0  # the configured limit still holds
    with pytest.raises(ValueError, match="empty output range"):
        pid_step(cfg, pid_initial(), 0.0, 0.0, limits=(2.0, 3.0))


def test_clamping_holds_the_integral_while_saturated():
    # r = 2 is out of reach with u <= 0.5 (x -> K·0.5 = 1): the error stays 1 or more.
    cfg = PIDConfig(kp=0.1, ki=1.0, u_max=0.5, period=0.01, anti_windup="clamping")
    _, us, states = run(cfg, lambda t: 2.0, 500)
    held = [k for k in range(1, 500) if us[k].saturated]
    assert len(held) > 400
    assert all(states[k].integral == states[k - 1].integral for k in held)
    # it integrates only while below the limit, so u = I + kp·e hovers at u_max, e -> 1
    assert states[-1].integral <= cfg.u_max - cfg.kp * 1.0 + cfg.ki * cfg.period * 2.0
    # before saturation it integrated ki·e·T exactly
    assert states[0].integral == pytest.approx(cfg.ki * 2.0 * cfg.period)


def test_without_anti_windup_the_integral_grows_with_the_error():
    cfg = PIDConfig(kp=0.1, ki=1.0, u_max=0.5, period=0.01, anti_windup="none")
    xs, _, states = run(cfg, lambda t: 2.0, 500)
    integral = cfg.ki * cfg.period * np.sum(2.0 - xs)
    assert states[-1].integral == pytest.approx(integral, rel=1e-12)
    assert states[-1].integral > 5.0


def test_back_calculation_settles_where_the_tracking_balances_the_error():
    # Saturated at steady state: x -> K·u_max = 1, e = 1; the integral stops when
    # ki·e + kt·(u_max - u_unsat) = 0, i.e. u_unsat = u_max + ki·e/kt.
    cfg = PIDConfig(kp=0.1, ki=1.0, u_max=0.5, period=0.01, anti_windup="back_calculation")
    kt = back_calculation_gain(cfg)
    assert kt == pytest.approx(cfg.ki / cfg.kp)  # 1/Ti without derivative action
    xs, us, states = run(cfg, lambda t: 2.0, 3000)
    assert xs[-1] == pytest.approx(1.0, abs=1e-9)
    assert us[-1].u_unsat == pytest.approx(0.5 + cfg.ki * 1.0 / kt, rel=1e-6)


@pytest.mark.parametrize("scheme", ["clamping", "back_calculation"])
def test_anti_windup_recovers_from_saturation_faster_than_none(scheme):
    # 5 s at an unreachable set-point, then a reachable one: the wound-up integral keeps the
    # output at its limit long after the step; the time to settle within 5 % shows it.
    def settling_samples(name):
        cfg = PIDConfig(kp=0.2, ki=2.0, u_max=0.5, u_min=-0.5, period=0.01, anti_windup=name)
        xs, _, _ = run(cfg, lambda t: 2.0 if t < 5 else 0.5, 2500)
        outside = np.flatnonzero(np.abs(xs[500:] - 0.5) > 0.025)
        assert outside[-1] < 1900  # settles within the run
        return outside[-1]

    assert settling_samples(scheme) < 0.5 * settling_samples("none")


def test_derivative_acts_on_the_measurement_not_the_setpoint():
    cfg = PIDConfig(kd=1.0, period=0.01)
    out, state = pid_step(cfg, pid_initial(), 0.0, 0.0)
    out, state = pid_step(cfg, state, 5.0, 0.0)  # set-point step: no derivative kick
    assert out.u == 0.0


@pytest.mark.parametrize("tf", [0.0, 0.05])
def test_filtered_derivative_of_a_ramp(tf):
    # y = c·t: dy/dt = c; backward-Euler lag gives D[k] = -kd·c·(1 - q^k), q = tf/(tf + T).
    c, kd, period = 0.3, 2.0, 0.01
    cfg = PIDConfig(kd=kd, period=period, derivative_filter=tf)
    state = pid_initial()
    q = tf / (tf + period)
    for k in range(60):
        out, state = pid_step(cfg, state, 0.0, c * k * period)
        assert out.u == pytest.approx(-kd * c * (1 - q**k), abs=1e-12)


def test_sensor_quantises_and_its_noise_is_seeded():
    enc = Sensor(quantum=2 * math.pi / 1024)
    assert measure(enc, 0.01) == pytest.approx(2 * math.pi / 1024 * 2)
    assert measure(Sensor(), 0.123) == 0.123
    noisy = Sensor(noise_std=0.1, seed=7)
    a = [measure(noisy, 1.0, r) for r in [sensor_rng(noisy)] for _ in range(2000)]
    b = [measure(noisy, 1.0, r) for r in [sensor_rng(noisy)] for _ in range(2000)]
    assert a == b
    assert np.std(a) == pytest.approx(0.1, rel=0.1)
    assert np.mean(a) == pytest.approx(1.0, abs=0.01)
    with pytest.raises(ValueError, match="random generator"):
        measure(noisy, 1.0)


def test_config_refuses_crossed_limits_and_negative_gains():
    with pytest.raises(ValidationError, match="u_min"):
        PIDConfig(u_min=1.0, u_max=0.0)
    with pytest.raises(ValidationError) as err:
        PIDConfig(kp=-1.0)
    assert err.value.errors()[0]["loc"] == ("kp",)
    with pytest.raises(ValidationError):
        PIDConfig(period=0.0)
    with pytest.raises(ValidationError):
        PIDConfig(kp=float("nan"))
