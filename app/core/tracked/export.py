"""Export of the tracked robot: URDF, MJCF, STL and GLB meshes, and the pipe as a mesh.

Both robot descriptions are written from the studio's own model (``mechanism.py``):
``kinematic_tree`` (10 revolute joints: the six drives and four passive pivots, URDF
convention child = origin · R(axis, q)), ``loop_closures`` and ``robot_parts`` (boxes and
cylinders with masses; the inertia of each link is their sum about the link's centre of mass,
``geometry.combine_inertia``).  Units SI (m, kg, rad); the body frame is x forward along the
body axis, y left, z up.  Each positioning drive's joint is named as in the API
(:data:`~.mechanism.JOINT_NAMES`).

Closed loops.  Per side the mechanism is a five-bar (body, two rings, two arms, track), which
a tree cannot hold.  The spanning tree keeps the front chain to the track
(``<side>_front_ring`` → ``<side>_front_pivot`` → ``<side>_arm``) and the rear chain to the
rear arm (``<side>_rear_ring`` → ``<side>_rear_pivot``); the loop is **cut at the joint
``<side>_rear_closure``** between the rear arm and the track: the point (0, 0, −L_a) of
``<side>_rear_arm`` coincides with the point (−x_arm, 0, 0) of ``<side>_track``, and the two
turn relative to each other about the side's x axis (a revolute closure).

* MJCF: one ``<connect>`` equality per side, ``name="<side>_rear_closure"``, between the sites
  ``<side>_rear_closure_arm`` and ``<side>_rear_closure_track`` at those two points (a point
  coincidence; the loop is planar, so the point constraint closes it - its axial component is
  identically satisfied).  The keyframe ``configured`` holds the exported configuration: the
  six drives and the solved passive pivots, so the loop is closed there to ~1e-12 m.
  ``<motor>`` actuators, named like the drives, act on the six drive joints
  (``ctrlrange`` ± the servo's stall torque).  Robot geoms collide with the world, not with
  each other (``contype 1``, ``conaffinity 0``).
* URDF: the tree as is; the cut joint ``<side>_rear_closure`` is not in it.  Two massless
  frames ``<side>_rear_closure_arm`` / ``<side>_rear_closure_track`` (fixed joints) mark the two
  points so that a tool with loop constraints (Pinocchio, Drake, ...) can close it.  URDF has no
  joint state: the configuration is in a comment (``configured: name=value, ...``), and the
  passive pivots' limits are the arm-ring stops.

The ring-spread stop (``spread_min ≤ φ_front − φ_rear ≤ spread_max``) is a limit between two
drives; it is expressed by the passive pivots' limits (they are functions of the spread).
Drive limits: the joint limits of the mechanism; effort: the servo's stall torque; velocity:
its no-load speed (``servos.py``).

Meshes: ``robot_meshes`` (trimesh) in the configuration, in the body frame - or, with a pipe,
placed in it by the fit check's ``body_transform`` (world, z up); STL is one mesh, GLB a scene
with one named node per part (and the pipe).  ``pipe_file`` writes a straight piece of pipe.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, get_args
from xml.sax.saxutils import quoteattr

import numpy as np
from pydantic import Field

from app.core.errors import FieldError

from .drives import DEFAULT_G, link_properties
from .mechanism import (
    JOINT_NAMES,
    SIDES,
    Joints,
    Mechanism,
    check_joints,
    joint_values,
    kinematic_tree,
    link_transforms,
    loop_closures,
    robot_meshes,
    robot_parts,
)
from .pipes import Pipe, pipe_mesh
from .servos import DEFAULT_SERVO, SERVOS

__all__ = [
    "FORMATS",
    "MEDIA_TYPES",
    "mjcf",
    "pipe_file",
    "robot_file",
    "robot_glb",
    "robot_stl",
    "urdf",
]

RobotFormat = Literal["urdf", "mjcf", "stl", "glb"]
PipeFormat = Literal["stl", "glb"]
FORMATS: tuple[str, ...] = get_args(RobotFormat)
PIPE_FORMATS: tuple[str, ...] = get_args(PipeFormat)
MEDIA_TYPES = {
    "urdf": "application/xml",
    "mjcf": "application/xml",
    "stl": "model/stl",
    "glb": "model/gltf-binary",
}
SUFFIXES = {"urdf": ".urdf", "mjcf": ".xml", "stl": ".stl", "glb": ".glb"}


def _n(x: float) -> str:
    """Number text: repr of a float (round-trips exactly), -0 → 0."""
    x = float(x)
    if x == 0.0:
        return "0"
    return repr(x)


def _v(values) -> str:
    return " ".join(_n(x) for x in values)


def _rpy(R: np.ndarray) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    sy = -R[2, 0]
    pitch = math.asin(max(-1.0, min(1.0, sy)))
    if abs(sy) < 1 - 1e-12:
        roll = math.atan2(R[2, 1], R[2, 2])
        yaw = math.atan2(R[1, 0], R[0, 0])
    else:  # gimbal lock
        roll = math.atan2(-R[1, 2], R[1, 1])
        yaw = 0.0
    return roll, pitch, yaw


def _quat(R: np.ndarray) -> tuple[float, float, float, float]:
    """Unit quaternion (w, x, y, z) of a rotation matrix."""
    t = np.trace(R)
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        w, x, y, z = (
            0.25 * s,
            (R[2, 1] - R[1, 2]) / s,
            (R[0, 2] - R[2, 0]) / s,
            (R[1, 0] - R[0, 1]) / s,
        )
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2]) * 2
        w, x, y, z = (
            (R[2, 1] - R[1, 2]) / s,
            0.25 * s,
            (R[0, 1] + R[1, 0]) / s,
            (R[0, 2] + R[2, 0]) / s,
        )
    elif R[1, 1] > R[2, 2]:
        s = math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2]) * 2
        w, x, y, z = (
            (R[0, 2] - R[2, 0]) / s,
            (R[0, 1] + R[1, 0]) / s,
            0.25 * s,
            (R[1, 2] + R[2, 1]) / s,
        )
    else:
        s = math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1]) * 2
        w, x, y, z = (
            (R[1, 0] - R[0, 1]) / s,
            (R[0, 2] + R[2, 0]) / s,
            (R[1, 2] + R[2, 1]) / s,
            0.25 * s,
        )
    q = np.array([w, x, y, z])
    q /= np.linalg.norm(q)
    if q[0] < 0:
        q = -q
    return tuple(float(c) for c in q)


def _clean(R: np.ndarray) -> np.ndarray:
    """Snap rotation entries within 1e-15 of 0/±1 (cos(π/2) = 6e-17)."""
    R = np.array(R, dtype=float)
    for target in (0.0, 1.0, -1.0):
        R[np.abs(R - target) < 1e-15] = target
    return R


def _mass_props(mech: Mechanism):
    """Link mass properties with round-off (< 1e-14 of the largest moment; CoM < 1e-15 m)
    snapped to zero, so that the files show exact zeros."""
    out = {}
    for link, lp in link_properties(mech).items():
        inertia = np.array(lp.inertia)
        inertia[np.abs(inertia) < 1e-14 * max(np.max(np.abs(np.diag(inertia))), 1e-300)] = 0.0
        com = np.array(lp.com)
        com[np.abs(com) < 1e-15] = 0.0
        out[link] = (lp.mass, com, inertia)
    return out


def _link_geometry(mech: Mechanism, joints: Joints):
    """Per link: the parts with their transforms relative to the link frame."""
    poses = link_transforms(mech, joints)
    out: dict[str, list] = {link: [] for link in poses}
    for p in robot_parts(mech, joints):
        rel = np.linalg.inv(poses[p.link]) @ p.transform
        rel[:3, :3] = _clean(rel[:3, :3])
        rel[:3, 3][np.abs(rel[:3, 3]) < 1e-15] = 0.0
        out[p.link].append((p, rel))
    return out


def _configured(mech: Mechanism, joints: Joints) -> dict[str, float]:
    values = joint_values(mech, joints)
    return {j.name: values[j.name] for j in kinematic_tree(mech)}


def _comment(text: str) -> str:
    return "<!--\n" + text.replace("--", "- -").rstrip() + "\n-->"


def _header(mech: Mechanism, joints: Joints, kind: str) -> str:
    cl = loop_closures(mech)
    conf = _configured(mech, joints)
    lines = [
        f"Locomotion Studio - tracked in-pipe robot, {kind} export (SI units: m, kg, rad).",
        "Joints: the six positioning drives " + ", ".join(JOINT_NAMES) + " (API names) and the",
        "passive pivots " + ", ".join(f"{s}_front_pivot, {s}_rear_pivot" for s in SIDES) + ".",
        "Closed loops (one five-bar per side): the loop is cut at the joint <side>_rear_closure",
        "between <side>_rear_arm and <side>_track; it is revolute about the side's x axis and",
        "closes where these points coincide:",
    ]
    for c in cl:
        lines.append(
            f"  {c.name}: {c.link_a} ({_v(c.point_a)}) == {c.link_b} ({_v(c.point_b)}), "
            f"axis ({_v(c.axis)})"
        )
    if kind == "MJCF":
        lines.append(
            "Here: <connect> equalities of the same names between the sites "
            "<side>_rear_closure_arm and <side>_rear_closure_track; keyframe 'configured'."
        )
    else:
        lines.append(
            "URDF cannot hold the loop: the joint <side>_rear_closure is left out; the massless "
            "frames <side>_rear_closure_arm and <side>_rear_closure_track mark the two points."
        )
    lines.append("The ring-spread stops (front - rear ring) are the passive pivots' limits.")
    lines.append("configured: " + ", ".join(f"{k}={_n(v)}" for k, v in conf.items()))
    return _comment("\n".join(lines))


def _drive_limits(servo: str):
    sv = SERVOS[servo] if servo in SERVOS else None
    if sv is None:
        raise FieldError(("servo",), f"servo: unknown servo {servo!r}; known: {', '.join(SERVOS)}")
    return sv.stall_torque, sv.speed


# ----------------------------------------------------------------------------- URDF
def urdf(mech: Mechanism, joints: Joints | None = None, *, servo: str = DEFAULT_SERVO) -> str:
    """URDF of the robot (module docstring); the tree's geometry does not depend on the
    configuration, which is recorded in the header comment."""
    joints = joints or Joints()
    check_joints(mech, joints)
    effort, velocity = _drive_limits(servo)
    props = _mass_props(mech)
    geo = _link_geometry(mech, joints)
    out = [
        '<?xml version="1.0"?>',
        _header(mech, joints, "URDF"),
        '<robot name="tracked_in_pipe_robot">',
    ]
    for link, parts in geo.items():
        mass, com, inr = props[link]
        out.append(f"  <link name={quoteattr(link)}>")
        out.append("    <inertial>")
        out.append(f'      <origin xyz="{_v(com)}" rpy="0 0 0"/>')
        out.append(f'      <mass value="{_n(mass)}"/>')
        out.append(
            f'      <inertia ixx="{_n(inr[0, 0])}" ixy="{_n(inr[0, 1])}" ixz="{_n(inr[0, 2])}" '
            f'iyy="{_n(inr[1, 1])}" iyz="{_n(inr[1, 2])}" izz="{_n(inr[2, 2])}"/>'
        )
        out.append("    </inertial>")
        for p, rel in parts:
            if p.shape == "box":
                shape = f'<box size="{_v(p.size)}"/>'
            else:
                shape = f'<cylinder radius="{_n(p.size[0])}" length="{_n(p.size[1])}"/>'
            origin = f'<origin xyz="{_v(rel[:3, 3])}" rpy="{_v(_rpy(rel[:3, :3]))}"/>'
            rgba = _v([c / 255 for c in p.color] + [1.0])
            out.append(f"    <visual name={quoteattr(p.name)}>")
            out.append(f"      {origin}")
            out.append(f"      <geometry>{shape}</geometry>")
            out.append(
                f'      <material name={quoteattr(p.name + "_material")}><color rgba="{rgba}"/></material>'
            )
            out.append("    </visual>")
            out.append(f"    <collision name={quoteattr(p.name)}>")
            out.append(f"      {origin}")
            out.append(f"      <geometry>{shape}</geometry>")
            out.append("    </collision>")
        out.append("  </link>")
    for c in loop_closures(mech):
        for suffix in ("arm", "track"):
            out.append(f'  <link name="{c.name}_{suffix}"/>')
    for j in kinematic_tree(mech):
        eff, vel = (effort, velocity) if j.actuated else (0.0, velocity)
        out.append(f'  <joint name={quoteattr(j.name)} type="revolute">')
        out.append(f"    <parent link={quoteattr(j.parent)}/>")
        out.append(f"    <child link={quoteattr(j.child)}/>")
        out.append(f'    <origin xyz="{_v(j.origin[:3, 3])}" rpy="0 0 0"/>')
        out.append(f'    <axis xyz="{_v(j.axis)}"/>')
        out.append(
            f'    <limit lower="{_n(j.lower)}" upper="{_n(j.upper)}" effort="{_n(eff)}" '
            f'velocity="{_n(vel)}"/>'
        )
        out.append("  </joint>")
    for c in loop_closures(mech):
        for suffix, link, point in (("arm", c.link_a, c.point_a), ("track", c.link_b, c.point_b)):
            out.append(f'  <joint name="{c.name}_{suffix}_frame" type="fixed">')
            out.append(f'    <parent link="{link}"/>')
            out.append(f'    <child link="{c.name}_{suffix}"/>')
            out.append(f'    <origin xyz="{_v(point)}" rpy="0 0 0"/>')
            out.append("  </joint>")
    out.append("</robot>")
    return "\n".join(out) + "\n"


# ----------------------------------------------------------------------------- MJCF
def mjcf(
    mech: Mechanism,
    joints: Joints | None = None,
    *,
    servo: str = DEFAULT_SERVO,
    floating: bool = False,
    gravity: float = DEFAULT_G,
) -> str:
    """MJCF of the robot (module docstring).  ``floating``: the body gets a free joint (its
    7 values come first in ``qpos``); otherwise it is fixed to the world at the origin."""
    joints = joints or Joints()
    check_joints(mech, joints)
    effort, _ = _drive_limits(servo)
    if not (math.isfinite(gravity) and 0 <= gravity <= 100):
        raise FieldError(("gravity",), f"gravity: {gravity} must be within [0, 100] m/s²")
    props = _mass_props(mech)
    geo = _link_geometry(mech, joints)
    tree = kinematic_tree(mech)
    children: dict[str, list] = {}
    for j in tree:
        children.setdefault(j.parent, []).append(j)
    sites = {}
    for c in loop_closures(mech):
        sites.setdefault(c.link_a, []).append((f"{c.name}_arm", c.point_a))
        sites.setdefault(c.link_b, []).append((f"{c.name}_track", c.point_b))
    conf = _configured(mech, joints)
    order: list[str] = []

    def body(link: str, joint, depth: int) -> list[str]:
        pad = "  " * depth
        pos = "0 0 0" if joint is None else _v(joint.origin[:3, 3])
        lines = [f'{pad}<body name={quoteattr(link)} pos="{pos}">']
        if joint is None and floating:
            lines.append(f'{pad}  <freejoint name="root"/>')
        if joint is not None:
            order.append(joint.name)
            lines.append(
                f'{pad}  <joint name={quoteattr(joint.name)} type="hinge" axis="{_v(joint.axis)}" '
                f'range="{_n(joint.lower)} {_n(joint.upper)}"/>'
            )
        mass, com, inr = props[link]
        lines.append(
            f'{pad}  <inertial pos="{_v(com)}" mass="{_n(mass)}" fullinertia="'
            f'{_v([inr[0, 0], inr[1, 1], inr[2, 2], inr[0, 1], inr[0, 2], inr[1, 2]])}"/>'
        )
        for p, rel in geo[link]:
            if p.shape == "box":
                size = _v([s / 2 for s in p.size])
                kind = "box"
            else:
                size = _v([p.size[0], p.size[1] / 2])
                kind = "cylinder"
            rgba = _v([c / 255 for c in p.color] + [1.0])
            lines.append(
                f'{pad}  <geom name={quoteattr(p.name)} type="{kind}" size="{size}" '
                f'pos="{_v(rel[:3, 3])}" quat="{_v(_quat(rel[:3, :3]))}" rgba="{rgba}"/>'
            )
        for name, point in sites.get(link, []):
            lines.append(f'{pad}  <site name="{name}" pos="{_v(point)}" size="0.004"/>')
        for j in children.get(link, []):
            lines += body(j.child, j, depth + 1)
        lines.append(f"{pad}</body>")
        return lines

    bodies = body("body", None, 2)
    qpos = ([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0] if floating else []) + [conf[n] for n in order]
    out = [
        _header(mech, joints, "MJCF"),
        '<mujoco model="tracked_in_pipe_robot">',
        '  <compiler angle="radian" autolimits="true"/>',
        f'  <option gravity="0 0 {_n(-gravity)}" integrator="implicitfast" timestep="0.001"/>',
        "  <default>",
        '    <geom contype="1" conaffinity="0"/>',
        "  </default>",
        "  <worldbody>",
        *bodies,
        "  </worldbody>",
        "  <equality>",
    ]
    for c in loop_closures(mech):
        out.append(f'    <connect name="{c.name}" site1="{c.name}_arm" site2="{c.name}_track"/>')
    out.append("  </equality>")
    out.append("  <actuator>")
    for name in JOINT_NAMES:
        out.append(
            f'    <motor name="{name}" joint="{name}" gear="1" ctrlrange="{_n(-effort)} {_n(effort)}"/>'
        )
    out.append("  </actuator>")
    out.append("  <keyframe>")
    out.append(f'    <key name="configured" qpos="{_v(qpos)}"/>')
    out.append("  </keyframe>")
    out.append("</mujoco>")
    return "\n".join(out) + "\n"


# ----------------------------------------------------------------------------- meshes
def _placed(mech: Mechanism, joints: Joints, pipe: Pipe | None):
    if pipe is None:
        return None
    from .fit import check_fit

    return check_fit(mech, joints, pipe).body_transform


def robot_stl(mech: Mechanism, joints: Joints | None = None, pipe: Pipe | None = None) -> bytes:
    """Binary STL of all robot parts (one mesh); in the body frame, or placed in ``pipe``."""
    import trimesh

    joints = joints or Joints()
    check_joints(mech, joints)
    meshes = list(robot_meshes(mech, joints, _placed(mech, joints, pipe)).values())
    return trimesh.util.concatenate(meshes).export(file_type="stl")


def robot_glb(
    mech: Mechanism,
    joints: Joints | None = None,
    pipe: Pipe | None = None,
    *,
    pipe_length: float | None = None,
) -> bytes:
    """GLB scene with one node per part (named as in ``robot_parts``); with ``pipe`` the
    robot is placed in it and the pipe is a node ``pipe`` (length: twice the body's)."""
    import trimesh

    joints = joints or Joints()
    check_joints(mech, joints)
    scene = trimesh.Scene()
    for name, mesh in robot_meshes(mech, joints, _placed(mech, joints, pipe)).items():
        scene.add_geometry(mesh, node_name=name, geom_name=name)
    if pipe is not None:
        length = pipe_length if pipe_length is not None else 2 * mech.body_length
        pm = pipe_mesh(pipe, length)
        pm.visual.face_colors = (150, 170, 190, 120)
        scene.add_geometry(pm, node_name="pipe", geom_name="pipe")
    return scene.export(file_type="glb")


def robot_file(
    fmt: str,
    mech: Mechanism,
    joints: Joints | None = None,
    *,
    pipe: Pipe | None = None,
    servo: str = DEFAULT_SERVO,
    floating: bool = False,
) -> bytes:
    """The robot as ``fmt`` (urdf, mjcf, stl, glb), as bytes (XML in UTF-8)."""
    if fmt == "urdf":
        return urdf(mech, joints, servo=servo).encode()
    if fmt == "mjcf":
        return mjcf(mech, joints, servo=servo, floating=floating).encode()
    if fmt == "stl":
        return robot_stl(mech, joints, pipe)
    if fmt == "glb":
        return robot_glb(mech, joints, pipe)
    raise FieldError(("format",), f"format: {fmt!r} is not one of {', '.join(FORMATS)}")


PipeLength = Annotated[float, Field(ge=0.01, le=100, allow_inf_nan=False)]
"""Length (m) of an exported straight piece of pipe."""


def pipe_file(pipe: Pipe, fmt: str = "stl", length: float = 1.0) -> bytes:
    """A straight piece of ``pipe`` (world frame, centred at the origin) as STL or GLB."""
    if not (math.isfinite(length) and 0.01 <= length <= 100):
        raise FieldError(("length",), f"length: {length} must be within [0.01, 100] m")
    mesh = pipe_mesh(pipe, length)
    if fmt == "stl":
        return mesh.export(file_type="stl")
    if fmt == "glb":
        import trimesh

        scene = trimesh.Scene()
        scene.add_geometry(mesh, node_name="pipe", geom_name="pipe")
        return scene.export(file_type="glb")
    raise FieldError(("format",), f"format: {fmt!r} is not one of stl, glb")
