"""MuJoCo reference models of the rolling robots (an independent physics reference).

The validation report (:mod:`app.core.validation`), the MuJoCo tests
(``tests/core/rolling/test_mujoco_validation.py``, ``test_spatial.py``) and
``bench/bench_rolling.py`` build their MuJoCo models and run them from here, so each robot
is written once.  MuJoCo (package ``mujoco``, from ``mujoco-core``) is a test extra: this
module imports without it (``HAVE_MUJOCO`` is then false) and only building or running a
model needs it; nothing outside :mod:`app.core.validation` imports it at run time.

Every model is a sphere of radius R1 rolling on a plane with a stiff, no-slip contact
(``SETTINGS``: a stiff contact); the legs are thin cylinders (links)
and tiny spheres (knee motors, end weights) at the design-pose positions (:func:`leg_geoms`),
their inertia computed by MuJoCo.

**Planar SQR** (:func:`sqr_xml`, :class:`SQRSim`): the shell has planar joints (slide x,
slide z, hinge y); the internal masses hang from hinges on the rolling axis inside the shell
and are driven by motors between shell and internal body:

* ``kind="pendulums"``: one body per leg (the prototype's four pendulums, Fig. 4b), each with
  its own hinge and motor;
* ``kind="assembly"``: all leg elements in one body on one hinge (legs locked to each other).

An incline γ (rising towards +x) is made by tilting gravity, ``g = (−g sin γ, 0, −g cos γ)``,
so MuJoCo's x axis runs along the plane.  The motor hinges have the axis −y so that the
motor angle is the studio's α = θ + φ (θ measured in the plane's frame, θ_plane = θ − γ).
Rolling resistance: viscous ``damping`` and Coulomb ``frictionloss`` on the shell's hinge
(a torque on the shell about its centre, conjugate to φ).

**3-D rigs** (:func:`pendulum_xml`, :func:`cross_xml`): the shell has slide x, y, z and a
ball joint whose damping is the viscous rolling resistance γ_v, carrying

* the pendulum rig: one body on two hinges (drive about the shell's −y, tilt about x) with
  a velocity servo and a position servo, run by MuJoCo's own stepping
  (:func:`run_pendulum_mujoco`, no Python controller);
* the cross rig: four point masses on slide joints in the shell, pushed by internal forces
  (actuators between shell and mass) from a PD controller that makes them follow the motor
  law θ̇_k = u_k − a_k·Ω in the non-rotating frame (:func:`run_cross_mujoco`).

Nothing here imports the model under test except the design's geometry (leg positions,
masses, radii, the pendulum rig's design tilt and the cross rig's arms and axes); the shell
inertia is passed in explicitly or taken from eq. 28.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from app.core.rolling.design import RollingDesign
from app.core.rolling.mass import shell_inertia_eq28
from app.core.rolling.spatial import CrossRig, SphereParams, pendulum_rig

try:
    import mujoco
except ImportError:  # pragma: no cover - mujoco is a test dependency
    mujoco = None

HAVE_MUJOCO = mujoco is not None

G = 9.81
SETTINGS = dict(
    timestep=1e-4,
    friction="1 0.005 0.0001",
    solref="0.002 1",
    solimp="0.95 0.99 0.001",
)


def _mj():
    """The mujoco module, or a clear error where the test dependency is missing."""
    if mujoco is None:
        raise ModuleNotFoundError("mujoco is a test extra: pip install -e '.[test]'")
    return mujoco


# ==================================================================== MJCF builders
def _mjcf(
    name: str,
    *,
    R1: float,
    M_s: float,
    I_s: float,
    ts: float,
    gravity: str,
    floor_size: str,
    shell_joints: str,
    inner: str,
    acts: str,
) -> str:
    """A sphere (mass M_s, inertia I_s) on the floor with the given shell joints, carrying
    the ``inner`` bodies; ``acts`` are the actuators."""
    s = SETTINGS
    contact = f'friction="{s["friction"]}" solref="{s["solref"]}" solimp="{s["solimp"]}"'
    return f"""<mujoco model="{name}">
  <compiler angle="radian" inertiafromgeom="auto"/>
  <option timestep="{ts}" integrator="implicitfast" cone="elliptic" impratio="10"
          gravity="{gravity}"/>
  <default><geom contype="0" conaffinity="0" condim="3"/></default>
  <worldbody>
    <geom name="floor" type="plane" size="{floor_size}" contype="1" conaffinity="1" condim="3"
          {contact}/>
    <body name="shell" pos="0 0 {R1:.15g}">
{shell_joints}
      <inertial pos="0 0 0" mass="{M_s:.15g}" diaginertia="{I_s:.15g} {I_s:.15g} {I_s:.15g}"/>
      <geom name="ball" type="sphere" size="{R1:.15g}" contype="1" conaffinity="1" condim="3"
            {contact}/>
{inner}
    </body>
  </worldbody>
  <actuator>
{acts}
  </actuator>
</mujoco>
"""


def leg_geoms(design: RollingDesign, indent: str, legs: Iterable[int] | None = None) -> str:
    """XML geoms of the given legs (all by default; design pose, relative to the centre):
    thin cylinders (links) and tiny spheres (knee motors, end weights)."""
    joints = design.joint_positions()
    out = []
    for i in range(len(design.legs)) if legs is None else legs:
        leg = design.legs[i]
        hip, knee, foot = joints[i]
        for a, b, m in ((hip, knee, leg.m1), (knee, foot, leg.m2)):
            if m > 0 and np.linalg.norm(b - a) > 0:
                ft = " ".join(f"{v:.12g}" for v in (*a, *b))
                out.append(
                    f'{indent}<geom type="cylinder" size="0.0002" fromto="{ft}" mass="{m:.12g}"/>'
                )
        for p, m in ((knee, leg.m_knee), (foot, leg.m_end)):
            if m > 0:
                pos = " ".join(f"{v:.12g}" for v in p)
                out.append(
                    f'{indent}<geom type="sphere" size="0.0005" pos="{pos}" mass="{m:.12g}"/>'
                )
    return "\n".join(out)


def sqr_xml(
    design: RollingDesign,
    *,
    I_ball: float,
    gamma: float = 0.0,
    kind: str = "pendulums",
    actuator: str = "motor",
    kv: float = 200.0,
    damping: float = 0.0,
    frictionloss: float = 0.0,
    ramp_to: float | None = None,
) -> str:
    """MJCF text of the planar SQR. ``actuator``: ``motor`` (torque), ``velocity`` (speed
    servo) or ``ramp`` (a speed servo whose set speed is an integrator state: ``ctrl`` is its
    rate, and it stops at ``ramp_to``, so a constant ``ctrl = a`` ramps the motor at ``a``
    to ``ramp_to`` within MuJoCo's own stepping)."""
    gx, gz = -G * math.sin(gamma), -G * math.cos(gamma)
    groups = [[i] for i in range(4)] if kind == "pendulums" else [[0, 1, 2, 3]]
    bodies, acts = [], []
    for k, legs in enumerate(groups):
        bodies.append(
            f"""      <body name="int{k}">
        <joint name="m{k}" type="hinge" axis="0 -1 0" pos="0 0 0"/>
{leg_geoms(design, "        ", legs)}
      </body>"""
        )
        if actuator == "motor":
            acts.append(f'    <motor name="a{k}" joint="m{k}" gear="1"/>')
        elif actuator == "ramp":
            lo, hi = sorted((0.0, float(ramp_to)))
            acts.append(
                f'    <general name="a{k}" joint="m{k}" dyntype="integrator" gainprm="{kv:.12g}" '
                f'biastype="affine" biasprm="0 0 {-kv:.12g}" actlimited="true" '
                f'actrange="{lo:.12g} {hi:.12g}"/>'
            )
        else:
            acts.append(f'    <velocity name="a{k}" joint="m{k}" kv="{kv:.12g}"/>')
    joints = f"""      <joint name="sx" type="slide" axis="1 0 0"/>
      <joint name="sz" type="slide" axis="0 0 1"/>
      <joint name="roll" type="hinge" axis="0 1 0" damping="{damping:.12g}"
             frictionloss="{frictionloss:.12g}"/>"""
    return _mjcf(
        "sqr",
        R1=design.shell.R1,
        M_s=design.shell.M_ball,
        I_s=I_ball,
        ts=SETTINGS["timestep"],
        gravity=f"{gx:.15g} 0 {gz:.15g}",
        floor_size="50 1 0.1",
        shell_joints=joints,
        inner="\n".join(bodies),
        acts="\n".join(acts),
    )


def _shell3d_xml(
    R1: float, M_s: float, I_s: float, gamma_v: float, inner: str, acts: str, ts: float
) -> str:
    """The 3-D shell: slide x, y, z and a ball joint damped by γ_v, level ground."""
    joints = f"""      <joint name="sx" type="slide" axis="1 0 0"/>
      <joint name="sy" type="slide" axis="0 1 0"/>
      <joint name="sz" type="slide" axis="0 0 1"/>
      <joint name="rot" type="ball" damping="{gamma_v:.12g}"/>"""
    return _mjcf(
        "sqr3d",
        R1=R1,
        M_s=M_s,
        I_s=I_s,
        ts=ts,
        gravity=f"0 0 {-G}",
        floor_size="50 50 0.1",
        shell_joints=joints,
        inner=inner,
        acts=acts,
    )


# ============================================================ 3-D rigs
def pendulum_xml(design: RollingDesign, *, gamma_v: float, ts: float = 1e-4) -> str:
    """The pendulum rig: the legs (design pose, turned back by their tilt θ_mc so that the
    mass centre hangs below the axle) on a drive hinge (axis −y: angle α) and a tilt hinge
    (axis x: angle λ) at the centre.  MuJoCo composes body rotations as R_s R_{−y}(α) R_x(λ)."""
    mc = design.joint_positions()  # only to check legs exist
    assert mc.shape == (4, 3, 3)
    el_theta = pendulum_rig(design).pose_angle  # the design tilt (geometry, not dynamics)
    R1 = design.shell.R1
    I_s = float(shell_inertia_eq28(design.shell.M_ball, R1, design.shell.R2))
    inner = f"""      <body name="pend">
        <joint name="drive" type="hinge" axis="0 -1 0"/>
        <joint name="tilt" type="hinge" axis="1 0 0"/>
        <frame euler="0 {el_theta:.15g} 0">
{leg_geoms(design, "          ")}
        </frame>
      </body>"""
    acts = """    <velocity name="drive" joint="drive" kv="1000"/>
    <position name="tilt" joint="tilt" kp="2000" kv="5"/>"""
    return _shell3d_xml(R1, design.shell.M_ball, I_s, gamma_v, inner, acts, ts)


def run_pendulum_mujoco(design, lam, omega, t_end, *, gamma_v, ts=1e-4, every=100):
    """Start at rest, legs hanging with the tilt λ, drive at ω; (t, x, y) every ``every``
    steps (MuJoCo's C stepping)."""
    _mj()
    m = mujoco.MjModel.from_xml_string(pendulum_xml(design, gamma_v=gamma_v, ts=ts))
    d = mujoco.MjData(m)
    d.qpos[8] = lam
    d.ctrl[:] = [0.0, lam]
    for _ in range(2000):  # settle into the contact
        d.qvel[:] = 0.0
        mujoco.mj_step(m, d)
    sink = float(d.qpos[2])
    mujoco.mj_resetData(m, d)
    d.qpos[2] = sink
    d.qpos[8] = lam
    d.qvel[6] = omega
    d.ctrl[:] = [omega, lam]
    mujoco.mj_forward(m, d)
    n = int(round(t_end / (every * ts)))
    out = np.empty((n + 1, 3))
    out[0] = 0.0, d.qpos[0], d.qpos[1]
    for i in range(n):
        mujoco.mj_step(m, d, nstep=every)
        out[i + 1] = d.time, d.qpos[0], d.qpos[1]
    return out, sink


def cross_xml(sp: SphereParams, rig: CrossRig, *, gamma_v: float, ts: float = 1e-4) -> str:
    legs, acts = [], []
    for k in range(rig.n):
        legs.append(
            f"""      <body name="leg{k}" pos="0 0 {-rig.arm[k]:.15g}">
        <joint name="l{k}x" type="slide" axis="1 0 0"/>
        <joint name="l{k}y" type="slide" axis="0 1 0"/>
        <joint name="l{k}z" type="slide" axis="0 0 1"/>
        <geom type="sphere" size="0.0005" mass="{rig.mass[k]:.15g}"/>
      </body>"""
        )
        acts += [f'    <motor joint="l{k}{a}" gear="1"/>' for a in "xyz"]
    return _shell3d_xml(sp.R1, sp.M_s, sp.I_s, gamma_v, "\n".join(legs), "\n".join(acts), ts)


def run_cross_mujoco(
    sp: SphereParams,
    rig: CrossRig,
    speeds,
    t_end,
    *,
    gamma_v,
    ts=2e-4,
    kp=1e5,
    every=50,
    control=None,
    period=None,
):
    """Point-mass legs made to follow θ̇_k = u_k − a_k·Ω (``speeds(t)`` → 4 values) by a PD
    controller whose forces act between shell and mass (internal); (t, x, y) samples.

    With ``control(t, alpha) -> speeds`` (and ``speeds`` None) the speeds come from a sampled
    controller instead, called every ``period`` s and held in between; ``alpha`` are the
    motor angles its encoders read, from MuJoCo's state: each leg's tilt about its axis
    (``atan2(ρ·e_k, −ρ_z)``) plus the shell's rotation about that axis (``∫ a_k·Ω dt``)."""
    _mj()
    held: list[float] = []
    if control is not None:
        held[:] = [float(v) for v in control(0.0, np.zeros(rig.n))]
        every_sample = max(int(round(period / ts)), 1)

        def speeds(_t):
            return held

        psi = [0.0] * rig.n
    m = mujoco.MjModel.from_xml_string(cross_xml(sp, rig, gamma_v=gamma_v, ts=ts))
    d = mujoco.MjData(m)
    kd = 2 * math.sqrt(kp * float(rig.mass[0]))
    e = np.cross(rig.axes, [0.0, 0.0, 1.0])
    legs = [
        (float(rig.mass[k]), float(rig.arm[k]), *rig.axes[k, :2].tolist(), *e[k, :2].tolist())
        for k in range(rig.n)
    ]
    u0 = speeds(0.0)
    for k, (_, r, _, _, ex, ey) in enumerate(legs):  # legs start moving with the motors
        d.qvel[6 + 3 * k : 9 + 3 * k] = [r * u0[k] * ex, r * u0[k] * ey, 0.0]
    mujoco.mj_forward(m, d)
    th = [0.0] * rig.n
    n = int(round(t_end / ts))
    out = [(0.0, 0.0, 0.0)]
    qpos, qvel = d.qpos, d.qvel
    Rb = np.empty(9)
    for i in range(n):
        mujoco.mju_quat2Mat(Rb, qpos[3:7])
        R = Rb.tolist()
        w0, w1, w2 = qvel[3], qvel[4], qvel[5]
        Ox = R[0] * w0 + R[1] * w1 + R[2] * w2
        Oy = R[3] * w0 + R[4] * w1 + R[5] * w2
        Oz = R[6] * w0 + R[7] * w1 + R[8] * w2
        P, V = qpos[7:19].tolist(), qvel[6:18].tolist()
        if control is not None:
            if i and i % every_sample == 0:
                alpha = []
                for k, (_, r, _ax, _ay, ex, ey) in enumerate(legs):
                    lx, ly, lz = P[3 * k], P[3 * k + 1], P[3 * k + 2] - r
                    px = R[0] * lx + R[1] * ly + R[2] * lz
                    py = R[3] * lx + R[4] * ly + R[5] * lz
                    pz = R[6] * lx + R[7] * ly + R[8] * lz
                    alpha.append(math.atan2(px * ex + py * ey, -pz) + psi[k])
                held[:] = [float(v) for v in control(i * ts, np.array(alpha))]
            for k, (_, _, ax, ay, _, _) in enumerate(legs):
                psi[k] += ts * (ax * Ox + ay * Oy)
        u = speeds(d.time + 0.5 * ts)
        ctrl = []
        for k, (mk, r, ax, ay, ex, ey) in enumerate(legs):
            thd = u[k] - (ax * Ox + ay * Oy)
            s, c = math.sin(th[k]), math.cos(th[k])
            tx, ty, tz = r * s * ex, r * s * ey, -r * c  # target ρ (world)
            vx, vy, vz = r * thd * c * ex, r * thd * c * ey, r * thd * s
            lx, ly, lz = P[3 * k], P[3 * k + 1], P[3 * k + 2] - r
            px = R[0] * lx + R[1] * ly + R[2] * lz
            py = R[3] * lx + R[4] * ly + R[5] * lz
            pz = R[6] * lx + R[7] * ly + R[8] * lz
            a0, a1, a2 = V[3 * k], V[3 * k + 1], V[3 * k + 2]
            qx = R[0] * a0 + R[1] * a1 + R[2] * a2 + (Oy * pz - Oz * py)
            qy = R[3] * a0 + R[4] * a1 + R[5] * a2 + (Oz * px - Ox * pz)
            qz = R[6] * a0 + R[7] * a1 + R[8] * a2 + (Ox * py - Oy * px)
            Fx = kp * (tx - px) + kd * (vx - qx)
            Fy = kp * (ty - py) + kd * (vy - qy)
            Fz = kp * (tz - pz) + kd * (vz - qz) + mk * G
            ctrl += [
                R[0] * Fx + R[3] * Fy + R[6] * Fz,
                R[1] * Fx + R[4] * Fy + R[7] * Fz,
                R[2] * Fx + R[5] * Fy + R[8] * Fz,
            ]
            th[k] += ts * thd
        d.ctrl[:] = ctrl
        mujoco.mj_step(m, d)
        if (i + 1) % every == 0:
            out.append((d.time, qpos[0], qpos[1]))
    return np.array(out)


# ====================================================== planar SQR helpers
@dataclass
class SQRSim:
    """A MuJoCo SQR with helpers for the studio's angles."""

    design: RollingDesign
    model: mujoco.MjModel
    data: mujoco.MjData
    gamma: float
    n_int: int
    theta_design: float  # θ of the internal masses' common mass centre at α = 0 (plane frame)

    @classmethod
    def build(cls, design: RollingDesign, *, I_ball: float, gamma: float = 0.0, **kw) -> SQRSim:
        _mj()
        m = mujoco.MjModel.from_xml_string(sqr_xml(design, I_ball=I_ball, gamma=gamma, **kw))
        d = mujoco.MjData(m)
        n_int = 4 if kw.get("kind", "pendulums") == "pendulums" else 1
        # common mass centre of the internal bodies at α = 0, from MuJoCo's own body data
        mujoco.mj_forward(m, d)
        ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"int{k}") for k in range(n_int)]
        mass = np.array([m.body_mass[i] for i in ids])
        pos = np.array([d.xipos[i] for i in ids]) - d.xpos[m.body("shell").id]
        c = mass @ pos / mass.sum()
        th = math.atan2(c[0], -c[2])
        return cls(design, m, d, gamma, n_int, th)

    def set_gamma(self, gamma: float) -> None:
        """Tilt gravity for a plane inclined by γ (no rebuild needed)."""
        self.model.opt.gravity[:] = (-G * math.sin(gamma), 0.0, -G * math.cos(gamma))
        self.gamma = gamma

    # state helpers ---------------------------------------------------------
    @property
    def phi(self) -> float:
        return float(self.data.qpos[2])

    @property
    def phi_dot(self) -> float:
        return float(self.data.qvel[2])

    def motor_angle(self, k: int = 0) -> float:
        return float(self.data.qpos[3 + k])

    def theta(self, k: int = 0) -> float:
        """θ (from the true vertical) of the internal mass centre: θ_design + α − φ + γ."""
        return self.theta_design + self.motor_angle(k) - self.phi + self.gamma

    def theta_dot(self, k: int = 0) -> float:
        return float(self.data.qvel[3 + k]) - self.phi_dot

    def internal_mass(self) -> float:
        return float(
            sum(self.model.body_mass[self.model.body(f"int{k}").id] for k in range(self.n_int))
        )

    def internal_r(self) -> float:
        """Distance of the internal mass centre from the rolling axis (from MuJoCo)."""
        m, d = self.model, self.data
        ids = [m.body(f"int{k}").id for k in range(self.n_int)]
        mass = np.array([m.body_mass[i] for i in ids])
        pos = np.array([d.xipos[i] for i in ids]) - d.xpos[m.body("shell").id]
        c = mass @ pos / mass.sum()
        return float(math.hypot(c[0], c[2]))

    def set_state(
        self, *, theta: float, phi_dot: float = 0.0, theta_dot: float = 0.0, z: float | None = None
    ) -> None:
        """Place the robot at rest (or moving) with the internal masses at θ (true vertical)."""
        d = self.data
        mujoco.mj_resetData(self.model, d)
        d.qpos[0] = 0.0
        d.qpos[1] = 0.0 if z is None else z  # slide z relative to the body's R1 height
        d.qpos[2] = 0.0
        alpha = theta - self.gamma - self.theta_design
        d.qpos[3 : 3 + self.n_int] = alpha
        d.qvel[0] = self.design.shell.R1 * phi_dot
        d.qvel[2] = phi_dot
        d.qvel[3 : 3 + self.n_int] = theta_dot + phi_dot
        mujoco.mj_forward(self.model, d)

    def settle_depth(self, steps: int = 3000) -> float:
        """Equilibrium sink of the shell into the floor (slide z, negative) at θ = γ-free rest."""
        d = self.data
        mujoco.mj_resetData(self.model, d)
        alpha = -self.gamma - self.theta_design  # mass centre along the true vertical
        d.qpos[3 : 3 + self.n_int] = alpha
        for _ in range(steps):
            d.qvel[0] = d.qvel[2] = 0.0
            d.qvel[3:] = 0.0
            mujoco.mj_step(self.model, d)
        return float(d.qpos[1])

    def hold_world_angle(
        self, theta_target: float, steps: int, *, kp: float = 50.0, kd: float = 0.2
    ) -> np.ndarray:
        """Step with PD motors holding every internal body at θ_target (true vertical);
        returns (steps, 3) of t, φ, φ̇."""
        m, d = self.model, self.data
        out = np.empty((steps, 3))
        for i in range(steps):
            phi, phid = d.qpos[2], d.qvel[2]
            for k in range(self.n_int):
                th = self.theta_design + d.qpos[3 + k] - phi + self.gamma
                thd = d.qvel[3 + k] - phid
                d.ctrl[k] = kp * (theta_target - th) - kd * thd
            mujoco.mj_step(m, d)
            out[i] = d.time, d.qpos[2], d.qvel[2]
        return out

    def run(self, steps: int) -> None:
        mujoco.mj_step(self.model, self.data, nstep=int(steps))
