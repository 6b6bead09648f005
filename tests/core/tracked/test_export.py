"""Robot export: the MJCF loads in MuJoCo and reproduces the studio's drive torques; the
URDF parses (yourdfpy) with the same kinematics; STL/GLB/pipe meshes load in trimesh.

Drive torques in MuJoCo on the closed loops.  The exported MJCF keeps the spanning tree
(10 hinges) and closes each five-bar with a ``connect`` equality.  At the keyframe
``configured`` (loop closed to ~1e-16 m) with ``qvel = qacc = 0``, ``mj_inverse`` gives
the tree's generalized forces ``f = qfrc_inverse + qfrc_constraint = qfrc_bias`` (MuJoCo's own
soft-constraint force is removed: it is ~0 here and not the one we want).  The external forces
are mapped by ``mj_applyFT`` (MuJoCo's body Jacobians) into ``f_ext``.  The drives' torques
are then the tree torques with loop forces λ such that the passive joints carry nothing:
``f − f_ext = τ + J_eqᵀ λ``, τ_passive = 0 ⇒ ``J_eq,pᵀ λ = (f − f_ext)_p`` and
``τ_drive = (f − f_ext)_d − J_eq,dᵀ λ``, with ``J_eq`` MuJoCo's equality-constraint Jacobian
(``efc_J``).  Nothing of the studio's kinematics is used on the MuJoCo side.  The MuJoCo
side (:class:`~app.core.validation.mujoco_tracked.ExportedMJCF`) is shared with the validation
report.
"""

import io
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import trimesh

mujoco = pytest.importorskip("mujoco")

from app.core.tracked.drives import (  # noqa: E402
    Loads,
    TrackForce,
    holding_torques,
    inverse_dynamics,
    load_case,
)
from app.core.tracked.export import mjcf, pipe_file, robot_glb, robot_stl, urdf  # noqa: E402
from app.core.tracked.geometry import combine_inertia  # noqa: E402
from app.core.tracked.mechanism import (  # noqa: E402
    JOINT_NAMES,
    Joints,
    Mechanism,
    joint_values,
    kinematic_tree,
    link_transforms,
    robot_meshes,
    robot_parts,
)
from app.core.tracked.pipes import Pipe  # noqa: E402
from app.core.validation.mujoco_tracked import ExportedMJCF as Sim  # noqa: E402
from tests.core.tracked.test_drives import random_joints  # noqa: E402

M = Mechanism()
REL = 1e-6


def _close(a, b, rel=REL):
    scale = max(np.max(np.abs(b)), 1e-12)
    assert np.max(np.abs(np.asarray(a) - np.asarray(b))) <= rel * scale, (a, b)


def _edge_loads(mech):
    """Tilted gravity and off-centre forces in both frames (a general custom case)."""
    w = mech.track_width / 2
    return Loads(
        gravity=(2.0, -3.0, -8.9),
        track_forces=(
            TrackForce(side="left", force=(5.0, 12.0, 40.0), point=(0.06, w, -mech.pivot_height)),
            TrackForce(
                side="right", force=(0.0, -7.0, 25.0), point=(-0.05, -w, -mech.pivot_height)
            ),
            TrackForce(side="right", force=(1.0, 6.0, -4.0), point=(0.0, 0.0, 0.01), frame="body"),
        ),
    )


POSES = random_joints(M, 4, seed=42)


@pytest.fixture(scope="module", params=range(len(POSES)))
def pose(request):
    q = POSES[request.param]
    return q, Sim(M, Joints.from_array(q))


def test_mjcf_model_names_keyframe_and_closed_loop(pose):
    q, sim = pose
    m, d = sim.m, sim.d
    actuators = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(m.nu)]
    assert actuators == list(JOINT_NAMES)
    assert set(sim.dof) == {j.name for j in kinematic_tree(M)}
    values = joint_values(M, Joints.from_array(q))
    for name, adr in sim.dof.items():
        assert d.qpos[m.jnt_qposadr[adr]] == pytest.approx(values[name], abs=1e-15)
    for side in ("left", "right"):
        a = d.site_xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{side}_rear_closure_arm")]
        b = d.site_xpos[
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{side}_rear_closure_track")
        ]
        assert np.linalg.norm(a - b) < 1e-12
    # mass and centre of mass of the whole robot (parts → MuJoCo)
    mass, com, _ = combine_inertia(robot_parts(M, Joints.from_array(q)))
    assert m.body_mass.sum() == pytest.approx(5.14, abs=1e-12) and mass == pytest.approx(5.14)
    assert np.allclose(d.subtree_com[1], com, atol=1e-12)
    # link poses: MuJoCo's forward kinematics = the studio's tree walk
    poses = link_transforms(M, Joints.from_array(q))
    for link, T in poses.items():
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, link)
        assert np.allclose(d.xpos[b], T[:3, 3], atol=1e-12)
        assert np.allclose(d.xmat[b].reshape(3, 3), T[:3, :3], atol=1e-12)


@pytest.mark.parametrize("case", ["lift_track", "vertical_press", "axial_gravity", "edges"])
def test_holding_torques_agree_with_mj_inverse(pose, case):
    q, sim = pose
    loads = (
        _edge_loads(M)
        if case == "edges"
        else load_case(case, M, 45.0 if case != "lift_track" else None)
    )
    _close(holding_torques(M, q, loads), sim.drive_torques(loads))


def test_holding_torques_of_another_mechanism():
    mech = Mechanism(
        pivot_height=0.012,
        arm_length=0.06,
        ring_pivot_radius=0.065,
        ring_radius=0.075,
        track_mass=1.4,
    )
    for q in random_joints(mech, 2, seed=3):
        sim = Sim(mech, Joints.from_array(q))
        for loads in (load_case("lift_track", mech), _edge_loads(mech)):
            _close(holding_torques(mech, q, loads), sim.drive_torques(loads))


def test_inverse_dynamics_agree_with_mujoco(pose):
    """Moving: the passive rates from MuJoCo's loop Jacobian (J q̇ = 0), the passive
    accelerations from J q̈ = −J̇ q̇ (J̇ q̇ by central differences of MuJoCo's J along q̇)."""
    q, sim = pose
    rng = np.random.default_rng(7)
    m, d = sim.m, sim.d
    qd_drv, qdd_drv = rng.normal(size=6) * 1.5, rng.normal(size=6) * 4.0
    sim.reset()
    q0 = d.qpos.copy()
    J = sim.eq_jacobian()
    v = np.zeros(m.nv)
    v[sim.drv] = qd_drv
    v[sim.pas] = np.linalg.lstsq(J[:, sim.pas], -J[:, sim.drv] @ qd_drv, rcond=None)[0]

    def jac_at(h):
        qq = q0.copy()
        mujoco.mj_integratePos(m, qq, v, h)
        d.qpos[:] = qq
        mujoco.mj_forward(m, d)
        return sim.eq_jacobian()

    eps = 1e-6
    jdot_v = (jac_at(eps) - jac_at(-eps)) @ v / (2 * eps)
    a = np.zeros(m.nv)
    a[sim.drv] = qdd_drv
    a[sim.pas] = np.linalg.lstsq(J[:, sim.pas], -J[:, sim.drv] @ qdd_drv - jdot_v, rcond=None)[0]
    loads = load_case("lift_track", M)
    ours = inverse_dynamics(M, q, qd_drv, qdd_drv, loads)
    _close(ours, sim.drive_torques(loads, qvel=v, qacc=a))


def test_floating_base_mjcf():
    sim = Sim(M, Joints(), floating=True)
    assert sim.m.nq == 17 and sim.m.nv == 16
    loads = load_case("lift_track", M)
    _close(holding_torques(M, Joints().as_array(), loads), sim.drive_torques(loads))


# ----------------------------------------------------------------------------- URDF
def test_urdf_parses_and_has_the_same_kinematics():
    yourdfpy = pytest.importorskip("yourdfpy")
    q = POSES[1]
    joints = Joints.from_array(q)
    text = urdf(M, joints)
    robot = yourdfpy.URDF.load(io.StringIO(text))
    assert robot.validate()
    values = joint_values(M, joints)
    robot.update_cfg({n: values[n] for n in robot.actuated_joint_names})
    for link, T in link_transforms(M, joints).items():
        assert np.allclose(robot.get_transform(link, "body"), T, atol=1e-12)
    # the loop is cut at <side>_rear_closure: its two frames coincide in the configuration
    for side in ("left", "right"):
        a = robot.get_transform(f"{side}_rear_closure_arm", "body")
        b = robot.get_transform(f"{side}_rear_closure_track", "body")
        assert np.linalg.norm(a[:3, 3] - b[:3, 3]) < 1e-12
        assert f"{side}_rear_closure" not in robot.joint_map
    # drives: names, limits and efforts; passive pivots unpowered
    lim = robot.joint_map["left_arm"].limit
    assert (lim.lower, lim.upper) == (M.arm_min, M.arm_max) and lim.effort > 0
    assert robot.joint_map["left_front_pivot"].limit.effort == 0
    assert sum(
        robot.link_map[n].inertial.mass for n in robot.link_map if robot.link_map[n].inertial
    ) == pytest.approx(5.14)


def test_urdf_structure_and_header():
    root = ET.fromstring(urdf(M, Joints()).split("\n", 1)[1])
    joints = {j.get("name"): j for j in root.findall("joint")}
    revolute = [n for n, j in joints.items() if j.get("type") == "revolute"]
    assert sorted(revolute) == sorted(j.name for j in kinematic_tree(M))
    assert set(JOINT_NAMES) <= set(revolute)
    text = urdf(M, Joints())
    assert "cut at the joint <side>_rear_closure" in text and "configured: left_front_ring=" in text
    boxes = root.findall("link/visual/geometry/box")
    cylinders = root.findall("link/visual/geometry/cylinder")
    assert len(boxes) + len(cylinders) == len(robot_parts(M, Joints()))


# ----------------------------------------------------------------------------- meshes
def test_stl_glb_and_pipe_meshes():
    joints = Joints()
    stl = trimesh.load(io.BytesIO(robot_stl(M, joints)), file_type="stl")
    ref = trimesh.util.concatenate(list(robot_meshes(M, joints).values()))
    assert np.allclose(stl.bounds, ref.bounds, atol=1e-6)
    scene = trimesh.load(io.BytesIO(robot_glb(M, joints)), file_type="glb")
    assert {p.name for p in robot_parts(M, joints)} <= set(scene.graph.nodes_geometry)
    assert np.allclose(scene.bounds, ref.bounds, atol=1e-5)
    pipe = Pipe(diameter=0.25)
    placed = trimesh.load(io.BytesIO(robot_glb(M, joints, pipe)), file_type="glb")
    assert "pipe" in placed.graph.nodes_geometry
    mesh = trimesh.load(io.BytesIO(pipe_file(pipe, "stl", 0.5)), file_type="stl")
    ext = mesh.bounds[1] - mesh.bounds[0]
    assert ext[0] == pytest.approx(0.5) and ext[1] == pytest.approx(0.25 + 2 * 0.004, abs=1e-3)
    vertical = trimesh.load(
        io.BytesIO(pipe_file(Pipe(diameter=0.25, orientation="vertical"), "stl", 0.5)),
        file_type="stl",
    )
    assert (vertical.bounds[1] - vertical.bounds[0])[2] == pytest.approx(0.5)
    assert trimesh.load(io.BytesIO(pipe_file(pipe, "glb")), file_type="glb").geometry
    with pytest.raises(ValueError, match="length"):
        pipe_file(pipe, "stl", 0.0)
    with pytest.raises(ValueError, match="format"):
        pipe_file(pipe, "obj")


def test_export_rejects_joints_outside_the_limits():
    with pytest.raises(ValueError, match="left_arm"):
        mjcf(M, Joints(left_arm=math.radians(95)))
    with pytest.raises(ValueError, match="servo"):
        urdf(M, Joints(), servo="nope")
