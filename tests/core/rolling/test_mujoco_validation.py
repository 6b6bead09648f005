"""Validation of the rolling model against MuJoCo (an independent physics engine).

The SQR is built in MuJoCo as a sphere rolling on a stiff no-slip contact, with the internal
masses driven by motors between shell and internal bodies (``app/core/validation/mujoco_rolling.py``).  Checked
(rigorous model within 0.5 %): the initial rolling acceleration with the legs held at several
tilts on level ground and uphill, the steepest slope, steady rolling at a constant motor speed
with friction (speed ``v = ω_rel R1`` and tilt), and the undamped oscillation about the bottom.
The paper's eq. 33 and eq. 38/39 are shown to miss by far more.
"""

import math

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from app.core.rolling import analyze  # noqa: E402
from app.core.rolling.design import get_preset  # noqa: E402
from app.core.rolling.dynamics import (  # noqa: E402
    PlanarParams,
    phi_ddot_paper,
    phi_ddot_rigorous,
    simulate,
    steady_rolling,
    undamped_oscillation,
)
from app.core.rolling.mass import shell_inertia_eq28  # noqa: E402
from app.core.rolling.slope import slope_limits  # noqa: E402
from app.core.validation.mujoco_rolling import SQRSim  # noqa: E402

TOL = 0.005  # 0.5 %: the studio's and MuJoCo's models agree within it
PROTO = get_preset("sqr-prototype")
DEFAULT = get_preset("sqr-default")


def _I_ball(d):
    return float(shell_inertia_eq28(d.shell.M_ball, d.shell.R1, d.shell.R2))


@pytest.fixture(scope="module")
def held():
    """Prototype with torque motors (PD hold of the pendulums' angle in the world)."""
    sim = SQRSim.build(PROTO, I_ball=_I_ball(PROTO))
    sim.sink = sim.settle_depth()
    return sim


def _held_acceleration(sim, theta, steps=600):
    sim.set_state(theta=theta, z=sim.sink)
    out = sim.hold_world_angle(theta, steps, kp=500.0, kd=0.7)
    t, _, phid = out.T
    sel = t > 0.01
    acc = np.polyfit(t[sel], phid[sel], 1)[0]
    return acc, sim.theta()


def test_mujoco_model_has_the_design_mass_properties(held):
    p = PlanarParams.from_design(PROTO)
    assert held.internal_mass() == pytest.approx(p.M, rel=1e-9)
    assert held.internal_r() == pytest.approx(p.r, rel=1e-9)
    assert abs(held.sink) < 1e-4 * PROTO.shell.R1  # stiff contact: rolling radius ≈ R1


@pytest.mark.parametrize("gamma_deg", [0.0, 5.0])
def test_initial_rolling_acceleration_at_several_tilts(held, gamma_deg):
    gamma = math.radians(gamma_deg)
    held.set_gamma(gamma)
    p = PlanarParams.from_design(PROTO)
    for deg in (15, 30, 60, 90):
        acc, th = _held_acceleration(held, math.radians(deg))
        model = float(phi_ddot_rigorous(p, th, gamma))
        assert acc == pytest.approx(model, rel=TOL), deg
        paper = float(phi_ddot_paper(p, th, gamma))
        assert abs(paper / acc - 1) > 0.5, deg  # eq. 33/36 overestimates by more than 50 %
    held.set_gamma(0.0)


def test_legged_default_design_initial_acceleration():
    sim = SQRSim.build(DEFAULT, I_ball=_I_ball(DEFAULT), kind="assembly")
    sink = sim.settle_depth()
    th0 = analyze(DEFAULT)["theta_mc"]
    sim.set_state(theta=th0, z=sink)
    out = sim.hold_world_angle(th0, 600, kp=500.0, kd=2.0)
    t, _, phid = out.T
    acc = np.polyfit(t[t > 0.01], phid[t > 0.01], 1)[0]
    assert acc == pytest.approx(analyze(DEFAULT)["phi_ddot"], rel=TOL)
    assert analyze(DEFAULT, model="paper")["phi_ddot"] > 2 * acc


def test_maximum_slope(held):
    lim = slope_limits(PROTO)
    g_max = lim["rigorous_max"]
    accs = {}
    for f in (1 - TOL, 1 + TOL):
        held.set_gamma(f * g_max)
        accs[f], _ = _held_acceleration(held, math.pi / 2)
    assert accs[1 - TOL] > 0 > accs[1 + TOL]  # MuJoCo's limit lies within ±0.5 %
    # eq. 39 (and eq. 38 at 90°) promise a much steeper slope: there the robot rolls back
    held.set_gamma(lim["eq39"])
    acc, _ = _held_acceleration(held, math.pi / 2)
    assert acc < 0 and lim["eq39"] > 2 * g_max
    held.set_gamma(0.0)


@pytest.mark.parametrize("gamma_deg", [0.0, 5.0])
def test_steady_rolling_with_friction(gamma_deg):
    gamma = math.radians(gamma_deg)
    w, T_c, gv = 2.0, 0.01, 0.05
    sim = SQRSim.build(
        PROTO,
        I_ball=_I_ball(PROTO),
        gamma=gamma,
        actuator="velocity",
        kv=100.0,
        damping=gv,
        frictionloss=T_c,
    )
    sink = sim.settle_depth(1000)
    st = steady_rolling(PROTO, w, gamma=gamma, T_c=T_c, gamma_v=gv)
    sim.set_state(theta=0.0, phi_dot=0.0, theta_dot=w, z=sink)  # from rest, motors at ω
    sim.data.ctrl[:] = w
    sim.run(60000)  # 6 s
    v = float(sim.data.qvel[0])
    w_rel = float(np.mean(sim.data.qvel[3:7]))
    R1 = PROTO.shell.R1
    assert v == pytest.approx(w_rel * R1, rel=TOL)
    assert v == pytest.approx(st.v, rel=TOL)
    assert sim.theta() == pytest.approx(st.theta, rel=TOL)
    if gamma_deg:
        paper = steady_rolling(PROTO, w, model="paper", gamma=gamma, T_c=T_c, gamma_v=gv)
        assert abs(paper.theta / sim.theta() - 1) > 0.2  # eq. 36 ignores the shell's weight


@pytest.mark.parametrize(
    ("design", "kind"), [(PROTO, "pendulums"), (DEFAULT, "assembly")], ids=["prototype", "default"]
)
def test_undamped_oscillation_about_the_bottom(design, kind):
    w = 2.0
    sim = SQRSim.build(design, I_ball=_I_ball(design), kind=kind, actuator="velocity", kv=1000.0)
    sink = sim.settle_depth(1000)
    sim.set_state(theta=0.0, phi_dot=0.0, theta_dot=w, z=sink)  # motors start at ω
    sim.data.ctrl[:] = w
    osc = undamped_oscillation(design, w)
    n = int(2.3 * osc.period / 1e-3)
    t, th, phi = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        sim.run(10)
        t[i], th[i], phi[i] = sim.data.time, sim.theta(), sim.phi
    assert th.max() == pytest.approx(osc.amplitude, rel=TOL)
    k = np.where((th[:-1] < 0) & (th[1:] >= 0))[0]
    tc = t[k] - th[k] * (t[k + 1] - t[k]) / (th[k + 1] - th[k])
    assert np.diff(tc).mean() == pytest.approx(osc.period, rel=TOL)
    run = simulate(design, motor_speed=w, t_end=t[-1], n_out=201, theta0=0.0)
    err = np.abs(np.interp(run.t, t, phi) - run.phi)[run.t >= t[0]].max()
    assert err < TOL * np.ptp(phi)
    paper = undamped_oscillation(design, w, model="paper")
    assert abs(paper.period / osc.period - 1) > 0.2
