"""MuJoCo references for the tracked robot (an independent physics engine).

* :class:`ExportedMJCF` -- the studio's own MJCF export (:func:`app.core.tracked.export.mjcf`)
  loaded in MuJoCo.  The export keeps the spanning tree (10 hinges) and closes each five-bar
  with a ``connect`` equality.  At the keyframe ``configured`` with ``qvel = qacc = 0``,
  ``mj_inverse`` gives the tree's generalized forces ``f = qfrc_inverse + qfrc_constraint``;
  external forces are mapped by ``mj_applyFT`` (MuJoCo's body Jacobians) into ``f_ext``.  The
  drive torques are the tree torques with loop forces λ such that the passive joints carry
  nothing: ``J_eq,pᵀ λ = (f − f_ext)_p`` and ``τ_drive = (f − f_ext)_d − J_eq,dᵀ λ``, with
  ``J_eq`` MuJoCo's equality-constraint Jacobian.  Nothing of the studio's kinematics is used
  on the MuJoCo side.
* :class:`PlanarTracks` -- the two-track robot of the paper's section 4 built from a
  :class:`~app.core.tracked.params.TrackedParams` alone: a frame (m_R, I_R) on slide x, slide y
  and a hinge about the vertical (angle β), two track modules (m, I_Z) at ±H/2 and two
  sprocket hinges with the armature I_X.  Inverse dynamics by ``mj_inverse`` along q̇ = C ė,
  q̈ = C ë + Ċ ė (the nonholonomic constraints of eq. 4.18, which MuJoCo cannot impose
  itself), then Maggi's projection ``M_n = Cᵀ (f − f_ext)``: MuJoCo supplies the mass matrix
  and the velocity terms, the studio's sympy derivation is not used.

MuJoCo is a test extra (:mod:`.engines`); this module imports without it.
"""

from __future__ import annotations

import math

import numpy as np

from app.core.tracked.export import mjcf
from app.core.tracked.mechanism import JOINT_NAMES, Joints, Mechanism
from app.core.tracked.params import TrackedParams

from .engines import mujoco as _mujoco


def _mj():
    mj = _mujoco()
    if mj is None:
        raise ModuleNotFoundError("mujoco is a test extra: pip install -e '.[test]'")
    return mj


class ExportedMJCF:
    """The exported MJCF in MuJoCo, at its keyframe ``configured``."""

    def __init__(self, mech: Mechanism, joints: Joints, **kw) -> None:
        mj = self.mj = _mj()
        self.m = mj.MjModel.from_xml_string(mjcf(mech, joints, **kw))
        self.d = mj.MjData(self.m)
        m = self.m
        self.key = mj.mj_name2id(m, mj.mjtObj.mjOBJ_KEY, "configured")
        names = [mj.mj_id2name(m, mj.mjtObj.mjOBJ_JOINT, i) for i in range(m.njnt)]
        self.dof = {n: int(m.jnt_dofadr[i]) for i, n in enumerate(names) if m.jnt_type[i] == 3}
        self.drv = [self.dof[n] for n in JOINT_NAMES]
        self.pas = [v for n, v in self.dof.items() if n not in JOINT_NAMES]
        self.reset()

    def reset(self) -> None:
        self.mj.mj_resetDataKeyframe(self.m, self.d, self.key)
        self.mj.mj_forward(self.m, self.d)

    def eq_jacobian(self) -> np.ndarray:
        d = self.d
        J = d.efc_J.reshape(d.nefc, self.m.nv)
        return J[d.efc_type == self.mj.mjtConstraint.mjCNSTR_EQUALITY].copy()

    def external(self, loads) -> np.ndarray:
        mj, m, d = self.mj, self.m, self.d
        ext = np.zeros(m.nv)
        for f in loads.track_forces:
            b = mj.mj_name2id(m, mj.mjtObj.mjOBJ_BODY, f"{f.side}_track")
            R = d.xmat[b].reshape(3, 3)
            force = R @ np.array(f.force) if f.frame == "track" else np.array(f.force)
            point = d.xpos[b] + R @ np.array(f.point)
            mj.mj_applyFT(m, d, force, np.zeros(3), point, b, ext)
        return ext

    def drive_torques(self, loads, qvel=None, qacc=None) -> np.ndarray:
        """The six drive torques (JOINT_NAMES order) holding ``loads``."""
        m, d = self.m, self.d
        m.opt.gravity[:] = loads.gravity
        self.reset()
        if qvel is not None:
            d.qvel[:] = qvel
        J = self.eq_jacobian()
        ext = self.external(loads)
        d.qacc[:] = 0.0 if qacc is None else qacc
        self.mj.mj_inverse(m, d)
        net = d.qfrc_inverse + d.qfrc_constraint - ext
        lam = np.linalg.lstsq(J[:, self.pas].T, net[self.pas], rcond=None)[0]
        return net[self.drv] - J[:, self.drv].T @ lam


def planar_tracks_xml(p: TrackedParams) -> str:
    """MJCF of the two-track robot on level ground (module docstring)."""
    h = p.H / 2
    tiny = "1e-12 1e-12 1e-12"
    # Only the inertias about the vertical enter plane motion (the others satisfy MuJoCo's
    # triangle inequality).
    tracks = []
    for k, y in ((1, h), (2, -h)):
        tracks.append(
            f"""      <body name="track{k}" pos="{y:.15g} 0 0">
        <inertial pos="0 0 0" mass="{p.m:.15g}" diaginertia="{p.I_Z / 2:.15g} {p.I_Z / 2:.15g} {p.I_Z:.15g}"/>
        <body name="sprocket{k}">
          <joint name="alpha{k}" type="hinge" axis="1 0 0" armature="{p.I_X:.15g}"/>
          <inertial pos="0 0 0" mass="1e-12" diaginertia="{tiny}"/>
        </body>
      </body>"""
        )
    return f"""<mujoco model="tracked-planar">
  <option timestep="1e-3" gravity="0 0 -9.81"/>
  <worldbody>
    <body name="frame">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 1 0"/>
      <joint name="beta" type="hinge" axis="0 0 -1"/>
      <inertial pos="0 0 0" mass="{p.m_R:.15g}" diaginertia="{p.I_R / 2:.15g} {p.I_R / 2:.15g} {p.I_R:.15g}"/>
{chr(10).join(tracks)}
    </body>
  </worldbody>
</mujoco>
"""


class PlanarTracks:
    """The section-4 robot in MuJoCo (module docstring); level ground, pull P_u at C.

    The frame's hinge about −z makes the heading ``(sin β, cos β)`` (β positive towards x,
    eq. 3.2); track 1 (F) lies on +x of the frame at β = 0, i.e. at ``+½H`` on the lateral
    axis, as in eqs 3.5–3.6."""

    def __init__(self, p: TrackedParams) -> None:
        mj = self.mj = _mj()
        self.p = p
        self.m = mj.MjModel.from_xml_string(planar_tracks_xml(p))
        self.d = mj.MjData(self.m)

    def constraint(self, beta: float) -> np.ndarray:
        """C of eq. 4.18 at γ = 0 (rows x, y, β, α1, α2: MuJoCo's dof order)."""
        p = self.p
        a1, a2 = 0.5 * p.r * (1 - p.s1), 0.5 * p.r * (1 - p.s2)
        b1, b2 = -p.r * (1 - p.s1) / p.H, p.r * (1 - p.s2) / p.H
        sb, cb = math.sin(beta), math.cos(beta)
        return np.array([[a1 * sb, a2 * sb], [a1 * cb, a2 * cb], [b1, b2], [1, 0], [0, 1]])

    def mass_matrix(self, beta: float) -> np.ndarray:
        """Maggi's 2×2 mass matrix ``Cᵀ M_q C`` with MuJoCo's joint-space M_q."""
        mj, m, d = self.mj, self.m, self.d
        d.qpos[:] = 0.0
        d.qpos[2] = beta
        d.qvel[:] = 0.0
        mj.mj_forward(m, d)
        Mq = np.zeros((m.nv, m.nv))
        mj.mj_fullM(m, d, Mq)  # MuJoCo 4: (model, data, dst)
        C = self.constraint(beta)
        return C.T @ Mq @ C

    def kinetic_energy(self, beta: float, ed) -> float:
        """MuJoCo's own kinetic energy (``mj_energyVel``) at q̇ = C ė."""
        mj, m, d = self.mj, self.m, self.d
        m.opt.enableflags |= mj.mjtEnableBit.mjENBL_ENERGY
        d.qpos[:] = 0.0
        d.qpos[2] = beta
        d.qvel[:] = self.constraint(beta) @ np.asarray(ed, float)
        mj.mj_forward(m, d)
        return float(d.energy[1])

    def sprocket_torques(self, beta, ed, edd) -> np.ndarray:
        """M_n (2,) for sprocket rates ``ed`` and accelerations ``edd`` at heading β, with
        the pull P_u acting at C against the heading."""
        mj, m, d, p = self.mj, self.m, self.d, self.p
        C = self.constraint(beta)
        bd = C[2] @ ed
        dC = np.zeros_like(C)  # ∂C/∂β · β̇
        dC[0] = C[1] * bd
        dC[1] = -C[0] * bd
        d.qpos[:] = 0.0
        d.qpos[2] = beta
        d.qvel[:] = C @ ed
        d.qacc[:] = C @ edd + dC @ ed
        mj.mj_inverse(m, d)
        heading = np.array([math.sin(beta), math.cos(beta), 0.0])
        ext = np.zeros(m.nv)
        body = m.body("frame").id
        mj.mj_applyFT(m, d, -p.P_u * heading, np.zeros(3), d.xpos[body], body, ext)
        return C.T @ (d.qfrc_inverse - ext)
