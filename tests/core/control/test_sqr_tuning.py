"""Step responses of the SQR's loops (app/core/control/sqr_tuning.py) against the closed
form of the linearised pair under the same discrete gains.

Linearised about the legs hanging (``docs/control_sqr.md``), one motor pair with the shell's
position ``s`` along its direction, the legs' tilt θ and the pair's momentum q obeys

    φ̇ = (q − (b − C) u)/I_P,   ṡ = R1 φ̇,   θ̇ = u − φ̇,   q̇ = m g r θ − γ_v φ̇

(``A = I_s + (M_s + M) R1² − m r R1``, ``b = m r R1``, ``C`` half the legs' inertia about
the rolling axis, ``I_P = A − 2b + C``, m = M/2).  The motor speed u is held over each
period T; the controller sets ``u_k = kp (a − s_k) + I_k − k_s θ_k − k_r q_k/(A − b)`` with
``I_{k+1} = I_k + T ki (a − s_k)`` (the gains the run reports).  Sampled exactly (matrix
exponential of the continuous model, written out here from the equations above, not the
controller's own; the run starts with the shell at rest and the legs at the first speed,
``q_0 = (b − C) u_0``), the closed loop is a linear recursion whose eigenvalues are the LQR's
closed-loop poles; its step response is the reference the 3-D rig's run is held to.  The
rig differs by the pairs' coupling and sin θ ≠ θ: with a 5 mm step (the legs tilt < 0.1 rad)
the test allows 4 % of the step on the whole response and 10 % on the rise and settling
times.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from app.core.control.pid import Sensor
from app.core.control.sqr_setup import SqrController
from app.core.control.sqr_tuning import sqr_step_response
from app.core.control.tuning import step_metrics
from app.core.rolling.design import get_preset
from app.core.rolling.dynamics import G_STD
from app.core.rolling.mass import mass_properties

DEFAULT = get_preset("sqr-default")
GAMMA_V = 0.01
EXACT = SqrController(encoder=Sensor())  # no encoder rounding: the linear model has none


def _linear_step(gains, period: float, a: float, t_end: float, speed: float = 0.0):
    """The linear closed loop's response: t, s(t) on a fine grid, and the poles."""
    mp = mass_properties(DEFAULT)
    m = mp.M_mc / 2
    R1, r = mp.R1, mp.r_axis
    b = m * r * R1
    A = mp.I_ball + (mp.M_ball + mp.M_mc) * R1**2 - b
    C = mp.I_legs_axis / 2
    ip, k = A - 2 * b + C, m * G_STD * r
    # continuous state (s, θ, q), input u
    F = np.array([[0, 0, R1 / ip], [0, 0, -1 / ip], [0, k, -GAMMA_V / ip]])
    G = np.array([-R1 * (b - C) / ip, 1 + (b - C) / ip, GAMMA_V * (b - C) / ip])
    n_sub = 20
    h = period / n_sub
    M = np.zeros((4, 4))
    M[:3, :3], M[:3, 3] = F, G
    E = expm(M * h)
    Ad, Bd = E[:3, :3], E[:3, 3]
    pg = gains.position
    kp, ki, ks, kr = pg.kp, pg.ki, gains.swing, gains.rate
    x, integral = np.zeros(3), 0.0
    steps = int(round(t_end / period))
    ts, ss = [0.0], [0.0]
    for n in range(steps):
        t = n * period
        ref = a + speed * t
        ff = speed / R1 * (1 if speed else 0)
        theta_ss = GAMMA_V * ff / k  # the steady tilt at the feed-forward speed (linear)
        e = ref - x[0]
        u = ff + kp * e + integral - ks * (x[1] - theta_ss) - kr * (x[2] / (A - b) - ff)
        integral += period * ki * e
        if n == 0:  # the run starts with the shell at rest, the legs at the first speed
            x[2] = (b - C) * u
        for j in range(n_sub):
            x = Ad @ x + Bd * u
            ts.append(t + (j + 1) * h)
            ss.append(x[0])
    # the closed loop's poles: the recursion of (s, θ, q, I) over one period
    Ap = np.linalg.matrix_power(Ad, n_sub)
    Bp = sum(np.linalg.matrix_power(Ad, j) for j in range(n_sub)) @ Bd
    K = np.array([kp, ks, kr / (A - b)])
    cl = np.zeros((4, 4))
    cl[:3, :3] = Ap - np.outer(Bp, K)
    cl[:3, 3] = Bp
    cl[3, 0], cl[3, 3] = -period * ki, 1.0
    return np.array(ts), np.array(ss), np.linalg.eigvals(cl)


@pytest.mark.parametrize("loop", ["position_13", "position_24"])
def test_position_step_matches_the_linear_closed_loop(loop):
    a, t_end = 0.005, 4.0
    r = sqr_step_response(DEFAULT, EXACT, loop, a, t_end=t_end, dt=0.005, gamma_v=GAMMA_V)
    t_lin, s_lin, poles = _linear_step(r.gains, EXACT.period, a, t_end)
    assert np.all(np.abs(poles) < 1)  # the LQR's closed loop is stable
    lin = step_metrics(t_lin, s_lin, a, initial=0.0)
    on_grid = np.interp(r.t, t_lin, s_lin)
    assert np.max(np.abs(r.measured - on_grid)) < 0.04 * a
    assert r.metrics.rise_time == pytest.approx(lin.rise_time, rel=0.10)
    assert r.metrics.overshoot == pytest.approx(lin.overshoot, abs=3.0)
    assert r.metrics.settling_time == pytest.approx(lin.settling_time, rel=0.10)
    # the slowest pole (real: the integral's) sets the tail, e ∝ exp(−t/τ), τ = −T/ln z
    slow = max(poles, key=abs)
    assert abs(slow.imag) < 1e-9
    tau = -EXACT.period / math.log(slow.real)
    err = r.measured - a
    i2, i4 = np.searchsorted(r.t, [2.0, 4.0 - 1e-9])
    assert -(r.t[i4] - r.t[i2]) / math.log(err[i4] / err[i2]) == pytest.approx(tau, rel=0.15)
    assert abs(r.metrics.steady_state_error) < 0.02 * a
    # the encoders' estimate follows the plant (to the observer's coupling error)
    est = np.interp(r.t_est, r.t, r.measured)
    assert np.max(np.abs(r.estimate - est)) < 0.05 * a


def test_the_pairs_move_the_shell_along_their_own_directions():
    r13 = sqr_step_response(DEFAULT, EXACT, "position_13", 0.005, t_end=1.0, gamma_v=GAMMA_V)
    r24 = sqr_step_response(DEFAULT, EXACT, "position_24", 0.005, t_end=1.0, gamma_v=GAMMA_V)
    # pair 1/3 (axis at 45°) rolls towards −45°, pair 2/4 (135°) towards +45°
    assert r13.direction == pytest.approx([math.sqrt(0.5), -math.sqrt(0.5)])
    assert r24.direction == pytest.approx([math.sqrt(0.5), math.sqrt(0.5)])
    for r in (r13, r24):
        tr = r.trajectory
        end = np.array([tr.x[-1], tr.y[-1]])
        # the step is along the pair's direction; the other pair keeps the cross motion small
        assert abs(end @ r.direction) == pytest.approx(r.measured[-1])
        assert abs(end[0] * r.direction[1] - end[1] * r.direction[0]) < 0.05 * 0.005


def test_speed_step_settles_on_the_set_point_like_the_linear_loop():
    # 10 mm/s: the first command ff (1 + k_r) = 1.0 rad/s stays inside the 4 rad/s limit
    # (at 50 mm/s it saturates and the response leaves the linear one)
    v, t_end = 0.01, 4.0
    r = sqr_step_response(DEFAULT, EXACT, "speed", v, t_end=t_end, dt=0.005, gamma_v=GAMMA_V)
    t_lin, s_lin, _ = _linear_step(r.gains, EXACT.period, 0.0, t_end, speed=v)
    # both speeds as the mean over the last period (the held speeds' saw-tooth removed)
    v_lin = (s_lin - np.interp(np.maximum(t_lin - EXACT.period, 0), t_lin, s_lin)) / EXACT.period
    lin = step_metrics(t_lin, v_lin, v, initial=0.0)
    assert r.metrics.rise_time == pytest.approx(lin.rise_time, rel=0.10)
    assert r.metrics.overshoot == pytest.approx(lin.overshoot, abs=3.0)
    # the position loop's integral removes the speed error: at the end v = v_ref
    assert abs(r.metrics.steady_state_error) < 0.02 * v
    on_grid = np.interp(r.t, t_lin, v_lin)
    assert np.max(np.abs(r.measured - on_grid)) < 0.04 * v
    assert r.gains.derived


def test_an_unknown_loop_is_refused():
    with pytest.raises(ValueError, match="unknown SQR loop"):
        sqr_step_response(DEFAULT, EXACT, "heading", 0.1)  # type: ignore[arg-type]
