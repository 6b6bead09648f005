"""The 3-D rolling model (app/core/rolling/spatial.py) against independent references.

* Without tilt (pendulum rig) or with all motor axes along y (cross rig) the 3-D model must
  be the planar rigorous model, itself validated against MuJoCo (test_mujoco_validation).
* Its state ``p`` must be the angular momentum about the ground point, rebuilt here from the
  definition; the pendulum rig's reported motor torques must close the energy balance.
* Kinematics of rolling: a steady circle has the radius ``R1 |Ω_h| / |Ψ̇|`` (Ω = s a + Ψ̇ ẑ),
  and at low speed ``R1 / tan λ`` (the legs hang straight down: worked by hand).
* MuJoCo builds the same robots (``app/core/validation/mujoco_rolling.py``, shared with ``bench/bench_rolling.py``):
  a sphere on a stiff no-slip contact with a ball joint whose damping is the viscous rolling
  resistance γ_v, carrying the pendulum rig (one body on a drive and a tilt hinge, MuJoCo's
  own servos and stepping) or the cross rig (four point masses pushed by internal forces
  from a PD controller that makes them follow the motor law θ̇_k = u_k − a_k·Ω).

Agreement reached (one run, asserted with margin): circle radius for the paper's four λ within
1.7·10⁻⁵ (relative), path within 0.4 mm over 20 s; compressed square within 0.13 mm.
The remaining difference is MuJoCo's soft contact (the shell sinks 2.7 µm) and, for the cross
rig, the PD tracking and the time step (2·10⁻⁴ s here; 0.06 mm at 1·10⁻⁴ s).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from app.core.motion import compile_expression
from app.core.rolling.design import get_preset
from app.core.rolling.dynamics import simulate as planar_simulate
from app.core.rolling.spatial import (
    Law,
    _quat_mats,
    circle_fit,
    cross_rig,
    pendulum_rig,
    simulate_cross,
    simulate_pendulum,
    sphere_params,
    tilt_ramp,
)
from app.core.rolling.trajectories import PAPER_TILTS_DEG
from app.core.validation.mujoco_rolling import HAVE_MUJOCO, run_cross_mujoco, run_pendulum_mujoco

needs_mujoco = pytest.mark.skipif(not HAVE_MUJOCO, reason="mujoco not installed")

G = 9.81
DEFAULT = get_preset("sqr-default")


# ================================================================ model identities
def test_without_tilt_the_pendulum_rig_is_the_planar_model():
    sp, rig = sphere_params(DEFAULT), pendulum_rig(DEFAULT)
    run = simulate_pendulum(sp, rig, 2.0, 0.0, t_end=3.0, n_out=61, gamma_v=0.01, T_c=0.005)
    pl = planar_simulate(
        DEFAULT, motor_speed=2.0, t_end=3.0, n_out=61, theta0=0.0, gamma_v=0.01, T_c=0.005
    )
    assert np.max(np.abs(run.x - pl.x)) < 1e-8
    assert np.max(np.abs(run.y)) < 1e-12
    np.testing.assert_allclose(run.motor_torques[0], pl.tau, atol=1e-7)
    np.testing.assert_allclose(run.omega[:, 1], pl.phi_dot, atol=1e-7)


def test_cross_rig_with_parallel_axes_is_the_planar_model():
    sp = sphere_params(DEFAULT)
    rig = cross_rig(DEFAULT, azimuths=[math.pi / 2] * 4)  # all four axes along +y
    law = compile_expression("IF(time-1: 1.5, 0, -2)")
    run = simulate_cross(sp, rig, [law] * 4, t_end=2.5, n_out=51, gamma_v=0.02)
    pl = planar_simulate(DEFAULT, motor_speed=law, t_end=2.5, n_out=51, theta0=0.0, gamma_v=0.02)
    assert np.max(np.abs(run.x - pl.x)) < 1e-7
    sel = np.abs(run.t - 1.0) > 1e-9
    np.testing.assert_allclose(run.motor_torques.sum(0)[sel], pl.tau[sel], atol=1e-6)


def _H_cross(sp, rig, Om, th, u):
    """Angular momentum about the ground point from its definition."""
    Z = np.array([0.0, 0.0, 1.0])
    H = sp.I_s * Om + sp.M_s * sp.R1**2 * np.array([Om[0], Om[1], 0.0])
    vO = sp.R1 * np.cross(Om, Z)
    for k in range(rig.n):
        a = rig.axes[k]
        e = np.cross(a, Z)
        thd = u[k] - a @ Om
        rho = rig.arm[k] * (math.sin(th[k]) * e - math.cos(th[k]) * Z)
        rhod = rig.arm[k] * thd * (math.cos(th[k]) * e + math.sin(th[k]) * Z)
        H += rig.mass[k] * np.cross(rho + sp.R1 * Z, vO + rhod) - rig.inertia[k] * thd * a
    return H


def test_cross_rig_obeys_the_angular_momentum_balance_about_the_ground_point():
    """dH_Q/dt = −g Σ m ρ × ẑ − T_f − v_O × Σ m ρ̇, with H_Q rebuilt from its definition
    from the run's outputs (Ω, θ_k) and differentiated numerically."""
    sp = sphere_params(DEFAULT)
    rig = replace(cross_rig(DEFAULT), inertia=np.array([1e-4, 2e-4, 3e-4, 4e-4]))
    u = [1.0, -0.5, 0.3, 2.0]
    gv = 0.01
    run = simulate_cross(sp, rig, u, t_end=1.5, n_out=1501, gamma_v=gv)
    Z = np.array([0.0, 0.0, 1.0])
    H = np.array(
        [_H_cross(sp, rig, run.omega[i], run.motor_angles[:, i], u) for i in range(run.t.size)]
    )
    tq = np.empty_like(H)
    for i in range(run.t.size):
        Om, th = run.omega[i], run.motor_angles[:, i]
        vO = sp.R1 * np.cross(Om, Z)
        m_rho = np.zeros(3)
        m_rhod = np.zeros(3)
        for k in range(4):
            a = rig.axes[k]
            e = np.cross(a, Z)
            thd = u[k] - a @ Om
            m_rho += rig.mass[k] * rig.arm[k] * (math.sin(th[k]) * e - math.cos(th[k]) * Z)
            m_rhod += rig.mass[k] * rig.arm[k] * thd * (math.cos(th[k]) * e + math.sin(th[k]) * Z)
        tq[i] = -G * np.cross(m_rho, Z) - gv * Om - np.cross(vO, m_rhod)
    dH = np.gradient(H, run.t, axis=0)
    assert np.max(np.abs(dH - tq)[3:-3]) < 1e-5 * np.max(np.abs(tq))
    assert np.max(np.abs(run.omega[:, 2])) > 1e-4  # a genuinely 3-D run (it spins)


def test_pendulum_energy_balance_closes_with_the_reported_torques():
    """d/dt (kinetic + potential energy) = drive and tilt power − friction power."""
    sp, rig = sphere_params(DEFAULT), pendulum_rig(DEFAULT)
    gv = 0.02
    run = simulate_pendulum(sp, rig, 2.0, tilt_ramp(0.3, 1.0), t_end=3.0, n_out=3001, gamma_v=gv)
    Z = np.array([0.0, 0.0, 1.0])
    E = np.empty(run.t.size)
    P = np.empty(run.t.size)
    lamf = tilt_ramp(0.3, 1.0)
    for i, t in enumerate(run.t):
        Rs = _quat_mats(run.quat[i])
        a, lam = run.motor_angles[:, i]
        ca, sa, cl, sl = math.cos(a), math.sin(a), math.cos(lam), math.sin(lam)
        Ry = Rs @ np.array([[ca, 0, -sa], [0, 1, 0], [sa, 0, ca]])
        Rp = Ry @ np.array([[1, 0, 0], [0, cl, -sl], [0, sl, cl]])
        Om = run.omega[i]
        lamd = float(lamf(t)[1])
        wp = Om - 2.0 * Rs[:, 1] + lamd * Ry[:, 0]
        rho = Rp @ rig.com
        vO = sp.R1 * np.cross(Om, Z)
        vP = vO + np.cross(wp, rho)
        Jw = Rp @ rig.inertia @ Rp.T
        E[i] = (
            0.5 * sp.I_s * Om @ Om
            + 0.5 * sp.M_s * vO @ vO
            + 0.5 * rig.mass * vP @ vP
            + 0.5 * wp @ Jw @ wp
            + rig.mass * G * rho[2]
        )
        P[i] = run.motor_torques[0, i] * 2.0 + run.motor_torques[1, i] * lamd - gv * Om @ Om
    dE = np.gradient(E, run.t)
    # away from the ends and the end of the tilt ramp at 1 s (λ̈ jumps there)
    sel = (run.t > 0.005) & (run.t < 2.995) & (np.abs(run.t - 1.0) > 0.0025)
    assert np.max(np.abs(dE[sel] - P[sel])) < 1e-5 * np.max(np.abs(P))


def test_law_ignores_the_value_at_the_switch_instant():
    """An IF's '= 0' branch (the paper's 5) has measure zero: replacing it changes nothing."""
    sp, rig = sphere_params(DEFAULT), cross_rig(DEFAULT)
    a = [compile_expression(f"IF(time-1: {s}, 5, {-s})") for s in (1, 1, -1, -1)]
    b = [compile_expression(f"IF(time-1: {s}, -99, {-s})") for s in (1, 1, -1, -1)]
    ra = simulate_cross(sp, rig, a, t_end=2.0, n_out=5)
    rb = simulate_cross(sp, rig, b, t_end=2.0, n_out=5)
    np.testing.assert_array_equal(ra.x, rb.x)
    assert ra.motor_speeds[0, 2] == -1.0  # the sample at t = 1 s uses the interval before
    assert Law(3.0).on_interval(0, 1)(0.5) == 3.0


# ======================================================= kinematics of the circle
def test_steady_circle_radius_from_rolling_kinematics_and_the_low_speed_limit():
    """Ω = s a + Ψ̇ ẑ: the centre moves at R1|Ω_h| and turns at Ψ̇, so R = R1|Ω_h|/|Ψ̇|.  At low
    speed the legs hang straight down: the axle tilts by λ and R → R1/tan λ (by hand:
    0.12 m / tan 15.3° = 0.43865 m)."""
    sp, rig = sphere_params(DEFAULT), pendulum_rig(DEFAULT)
    lam = math.radians(15.3)
    run = simulate_pendulum(sp, rig, 2.0, lam, t_end=40, dt=0.02, gamma_v=0.03)
    sel = run.t >= 25
    R = circle_fit(run.x[sel], run.y[sel])[2]
    a = _quat_mats(run.quat[-1])[:, 1]
    Om = run.omega[-1]
    s = math.hypot(Om[0], Om[1]) / math.hypot(a[0], a[1])
    psid = Om[2] - s * a[2]
    assert R == pytest.approx(sp.R1 * math.hypot(Om[0], Om[1]) / abs(psid), rel=1e-6)
    assert s == pytest.approx(2.0, rel=1e-4)  # the shell spins about its axle at the motor speed
    slow = simulate_pendulum(sp, rig, 0.1, lam, t_end=150, dt=0.1, gamma_v=0.03)
    Rs = circle_fit(slow.x[slow.t > 100], slow.y[slow.t > 100])[2]
    assert Rs == pytest.approx(0.12 / math.tan(lam), rel=2e-3)
    assert 0.12 / math.tan(lam) == pytest.approx(0.43865, abs=1e-5)


def test_tilted_pendulum_at_rest_rolls_sideways_by_lambda():
    """Drive locked (α̇ = 0), legs' mass below the axle tilted sideways by λ from rest: the
    robot rolls sideways until the mass hangs below the centre, i.e. it turns by λ about x
    and moves R1 λ towards the mass (by hand: 0.1 m · 0.2 = 0.02 m towards +y)."""
    from app.core.rolling.spatial import PendulumRig, SphereParams

    sp = SphereParams(R1=0.1, M_s=0.5, I_s=0.0032)
    rig = PendulumRig(mass=0.4, com=np.array([0.0, 0.0, -0.05]), inertia=np.diag([1e-5] * 3))
    run = simulate_pendulum(sp, rig, 0.0, 0.2, t_end=40, n_out=401, gamma_v=0.05)
    np.testing.assert_allclose(run.com[-1], [0.0, 0.0, -0.05], atol=1e-7)
    assert run.y[-1] == pytest.approx(0.1 * 0.2, rel=1e-5)
    assert run.x[-1] == pytest.approx(0.0, abs=1e-9)


# ============================================================== against MuJoCo
@needs_mujoco
@pytest.mark.parametrize("lam_deg", PAPER_TILTS_DEG)
def test_circle_radius_against_mujoco(lam_deg):
    gv, w, t_end = 0.03, 2.0, 20.0
    lam = math.radians(lam_deg)
    out, sink = run_pendulum_mujoco(DEFAULT, lam, w, t_end, gamma_v=gv)
    assert abs(sink) < 1e-5  # stiff contact: rolling radius R1 within 1e-4
    run = simulate_pendulum(
        sphere_params(DEFAULT), pendulum_rig(DEFAULT), w, lam, t_end=t_end, dt=0.01, gamma_v=gv
    )
    sel_m, sel = out[:, 0] >= 12, run.t >= 12
    R_mj = circle_fit(out[sel_m, 1], out[sel_m, 2])[2]
    R = circle_fit(run.x[sel], run.y[sel])[2]
    assert R == pytest.approx(R_mj, rel=2e-4)
    xi, yi = np.interp(run.t, out[:, 0], out[:, 1]), np.interp(run.t, out[:, 0], out[:, 2])
    assert np.max(np.hypot(xi - run.x, yi - run.y)) < 1.5e-3  # m, over a path of ~4.7 m


@needs_mujoco
def test_compressed_square_against_mujoco():
    """The paper's motor pattern with 2 s sides: corners and path as in MuJoCo."""
    sp = sphere_params(DEFAULT)
    rig = replace(cross_rig(DEFAULT), inertia=np.zeros(4))  # point-mass legs in MuJoCo
    table = [(1, 1, -1, -1), (-1, 1, 1, -1), (-1, -1, 1, 1), (1, -1, -1, 1), (0, 0, 0, 0)]
    sw = (2.0, 4.0, 6.0, 8.0)

    def speeds(t):
        return table[sum(t > s for s in sw)]

    laws = [
        compile_expression(
            "IF(time-2: {}, 5, IF(time-4: {}, 5, IF(time-6: {}, 5, IF(time-8: {}, 5, 0))))".format(
                *[row[k] for row in table[:4]]
            )
        )
        for k in range(4)
    ]
    gv = 0.01
    out = run_cross_mujoco(sp, rig, speeds, 9.0, gamma_v=gv)
    run = simulate_cross(sp, rig, laws, t_end=9.0, dt=0.01, gamma_v=gv)
    xi, yi = np.interp(run.t, out[:, 0], out[:, 1]), np.interp(run.t, out[:, 0], out[:, 2])
    err = np.hypot(xi - run.x, yi - run.y)
    side = run.x[200]  # after the first 2 s side
    assert side == pytest.approx(0.3495, abs=1e-3)
    assert np.max(err) < 1e-3 * side
