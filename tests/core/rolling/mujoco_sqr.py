"""MuJoCo model of an SQR for the validation tests (independent physics reference).

The shell is a sphere of radius R1 with planar joints (slide x, slide z, hinge y) that
rolls on a plane with a stiff, no-slip contact (settings of ``/work/shared/notes/mujoco.md``).
The internal masses hang from hinges on the rolling axis inside the shell and are driven by
motors between shell and internal body:

* ``kind="pendulums"``: one body per leg (the prototype's four pendulums, Fig. 4b), each with
  its own hinge and motor; the bodies' inertia is computed by MuJoCo from thin cylinders
  (links) and tiny spheres (motors, end weights) placed at the design-pose positions;
* ``kind="assembly"``: all leg elements in one body on one hinge (legs locked to each other).

An incline γ (rising towards +x) is made by tilting gravity, ``g = (−g sin γ, 0, −g cos γ)``,
so MuJoCo's x axis runs along the plane.  The motor hinges have the axis −y so that the
motor angle is the studio's α = θ + φ (θ measured in the plane's frame, θ_plane = θ − γ).

Rolling resistance: viscous ``damping`` and Coulomb ``frictionloss`` on the shell's hinge
(a torque on the shell about its centre, conjugate to φ).

Nothing here imports the model under test except the design's geometry (leg positions,
masses, radii); the shell inertia is passed in explicitly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from app.core.rolling.design import RollingDesign

G = 9.81
SETTINGS = dict(
    timestep=1e-4,
    friction="1 0.005 0.0001",
    solref="0.002 1",
    solimp="0.95 0.99 0.001",
)


def _leg_geoms(design: RollingDesign, legs, indent: str) -> list[str]:
    """XML geoms of the given legs (design pose, relative to the centre)."""
    joints = design.joint_positions()
    out = []
    for i in legs:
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
    return out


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
) -> str:
    """MJCF text of the SQR. ``actuator``: ``motor`` (torque) or ``velocity`` (speed servo)."""
    R1 = design.shell.R1
    M = design.shell.M_ball
    gx, gz = -G * math.sin(gamma), -G * math.cos(gamma)
    groups = [[i] for i in range(4)] if kind == "pendulums" else [[0, 1, 2, 3]]
    bodies, acts = [], []
    for k, legs in enumerate(groups):
        geoms = "\n".join(_leg_geoms(design, legs, "        "))
        bodies.append(
            f"""      <body name="int{k}">
        <joint name="m{k}" type="hinge" axis="0 -1 0" pos="0 0 0"/>
{geoms}
      </body>"""
        )
        if actuator == "motor":
            acts.append(f'    <motor name="a{k}" joint="m{k}" gear="1"/>')
        else:
            acts.append(f'    <velocity name="a{k}" joint="m{k}" kv="{kv:.12g}"/>')
    s = SETTINGS
    return f"""<mujoco model="sqr">
  <compiler angle="radian" inertiafromgeom="auto"/>
  <option timestep="{s["timestep"]}" integrator="implicitfast" cone="elliptic" impratio="10"
          gravity="{gx:.15g} 0 {gz:.15g}"/>
  <default>
    <geom contype="0" conaffinity="0" condim="3"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="50 1 0.1" contype="1" conaffinity="1" condim="3"
          friction="{s["friction"]}" solref="{s["solref"]}" solimp="{s["solimp"]}"/>
    <body name="shell" pos="0 0 {R1:.15g}">
      <joint name="sx" type="slide" axis="1 0 0"/>
      <joint name="sz" type="slide" axis="0 0 1"/>
      <joint name="roll" type="hinge" axis="0 1 0" damping="{damping:.12g}"
             frictionloss="{frictionloss:.12g}"/>
      <inertial pos="0 0 0" mass="{M:.15g}" diaginertia="{I_ball:.15g} {I_ball:.15g} {I_ball:.15g}"/>
      <geom name="ball" type="sphere" size="{R1:.15g}" contype="1" conaffinity="1" condim="3"
            friction="{s["friction"]}" solref="{s["solref"]}" solimp="{s["solimp"]}"/>
{chr(10).join(bodies)}
    </body>
  </worldbody>
  <actuator>
{chr(10).join(acts)}
  </actuator>
</mujoco>
"""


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
