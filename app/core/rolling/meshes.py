"""The rolling quadrupeds SQR/CQR as meshes: a trimesh scene and its GLB file.

The paper (Mahboubi et al., sections 1–2; ``docs/derivations.md``) gives the robots' make-up —
a shell of two hollow hemispheres (SQR) or hemi-cylinders (CQR) joined by a motorised
revolute joint, four legs of two links with motors at the hip and the knee, folded inside
the closed shell (Fig. 12) — but no drawings.  This module draws exactly what the studio's
viewer draws (``app/viewer/rolling_scene.py``) from the same core model
(:class:`~app.core.rolling.design.RollingDesign` and :func:`~.mass.mass_properties`):

Frame: the shell frame at rest (:mod:`.design`: the paper's o'x'y'z' of Fig. 8 with
``x' = x``, ``y' = −z``, ``z' = y``): ``x`` forward (rolling direction), ``y`` along the
rolling axis, ``z`` up, the shell centre at height ``R1`` above the ground ``z = 0`` (the
robot resting on its shell; the viewer's design view lifts it further only when open legs
reach below the shell).  Metres.  The GLB keeps these axes (z up, like ``robot_glb`` of the
tracked robot), it does not turn them to glTF's y-up convention.

Nodes (each node's transform places the shell frame — a translation by ``(0, 0, R1)`` —,
for ``shell_upper`` followed by the lid's hinge rotation; each mesh is in the shell frame
at rest):

* ``shell_lower`` — the lower half (the frame carrying the hips), ``z ≤ 0``: a thick
  hemispherical (SQR) or hemi-cylindrical (CQR, axis ``y``, ``|y| ≤ L/2`` with
  ``L = shell.length``) shell of outer radius ``R1`` and inner radius ``R2`` (the radii of
  eq. 28; ``R2 = 0`` gives a solid half), closed (watertight).
* ``shell_upper`` — the upper half (lid): the lower half turned by π about ``x`` (so
  ``z ≥ 0``), then, in the open state, turned about the rear hinge line ``(−R1, ·, 0)``
  (parallel to ``y``) by ``shell.open_angle`` δ_open, front edge up: a point ``p`` goes to
  ``h + R_y(−δ)(p − h)``, ``h = (−R1, 0, 0)`` (``mass.hinge_transform``, which also turns
  the lid's mass centre in ``mass.shell_half_mass_centres``; the viewer's ``set_opening``).
  Closed: no rotation.
* ``leg_<name>_thigh``, ``leg_<name>_shank`` — link 1 (hip → knee) and link 2 (knee →
  foot) as cylinders whose end faces are centred on the core's joint positions
  (``RollingDesign.joint_positions()``: ``knee = hip + l1 u(q_h)``,
  ``foot = knee + l2 u(q_h + q_k)``, ``u(q) = (sin q, 0, −cos q)``, ``q_k = π`` closed).
  The design gives no link radius: the rods have :data:`LINK_RADIUS` (5 mm, the viewer's).
  A link of zero length (e.g. the prototype's pendulums have no link 2) has no node.
* ``leg_<name>_foot`` — the end weight ``m_end`` at the foot: a steel ball of its mass, at
  least 5 mm in radius (as the viewer draws it).
* ``leg_<name>_mass`` — instead of the three above for a design given by ``leg_masses``:
  a 12 mm sphere at the leg's mass centre (the paper's ``(x'_n, y'_n, z'_n)``, eq. 26).
* ``cm`` — the legs' mass centre ``mc`` (eq. 26, mass-weighted), a 16 mm sphere.

``<name>`` is the leg's name with every character other than letters, digits, ``-`` and
``_`` replaced by ``_`` (a repeated name gets ``_2``, ``_3`` …).
"""

from __future__ import annotations

import math
import re
from typing import TYPE_CHECKING

import numpy as np

from app.core.errors import FieldError

from .design import RollingDesign
from .mass import hinge_transform, lid_opening, mass_properties

if TYPE_CHECKING:
    import trimesh

__all__ = [
    "CM_RADIUS",
    "LINK_RADIUS",
    "MASS_RADIUS",
    "hinge_transform",
    "leg_node_names",
    "rolling_scene",
    "scene_glb",
    "shell_half",
]

#: Radius of the leg links (m): the design has no link radius; the viewer's 5 mm.
LINK_RADIUS = 0.005
#: Smallest radius of the end-weight ball at the foot (m).
FOOT_MIN_RADIUS = 0.005
#: Density of the end-weight ball (steel, kg/m³), as the viewer sizes it.
FOOT_DENSITY = 7850.0
#: Radius of a ``leg_masses`` point (m) and of the ``cm`` marker (m), as in the viewer.
MASS_RADIUS = 0.012
CM_RADIUS = 0.016

#: Tessellation: meridians of the hemisphere (a multiple of 4, so that the mesh reaches
#: ±R1 along x and y exactly), rings from rim to pole, arc segments of the hemi-cylinder
#: (even, so that it reaches z = −R1) and sides of the leg rods.
SPHERE_SEGMENTS = 64
SPHERE_RINGS = 16
CYLINDER_SEGMENTS = 48
ROD_SECTIONS = 16

SHELL_COLOR = (70, 130, 190, 110)
LEG_COLOR = (232, 140, 30, 255)
END_COLOR = (90, 90, 100, 255)
CM_COLOR = (220, 30, 60, 255)


# ------------------------------------------------------------------------------ shell
def _lathe(profile: np.ndarray, segments: int) -> tuple[np.ndarray, np.ndarray]:
    """Surface of revolution about z of a polyline ``(r, z)`` whose two ends lie on the
    axis (r = 0): a closed surface (points with r = 0 become single vertices)."""
    theta = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    vertices: list[np.ndarray] = []
    rows: list[np.ndarray] = []  # vertex indices of each profile point (1 or `segments`)
    n = 0
    for r, z in profile:
        if r == 0.0:
            vertices.append(np.array([[0.0, 0.0, z]]))
            rows.append(np.array([n]))
            n += 1
        else:
            ring = np.stack([r * np.cos(theta), r * np.sin(theta), np.full(segments, z)], -1)
            vertices.append(ring)
            rows.append(n + np.arange(segments))
            n += segments
    faces = []
    for a, b in zip(rows[:-1], rows[1:], strict=True):
        if len(a) == 1 and len(b) == 1:
            continue
        if len(a) == 1:  # pole → ring
            b1 = np.roll(b, -1)
            faces.append(np.stack([np.full(segments, a[0]), b1, b], -1))
        elif len(b) == 1:  # ring → pole
            a1 = np.roll(a, -1)
            faces.append(np.stack([a, a1, np.full(segments, b[0])], -1))
        else:
            a1, b1 = np.roll(a, -1), np.roll(b, -1)
            faces += [np.stack([a, a1, b1], -1), np.stack([a, b1, b], -1)]
    return np.concatenate(vertices), np.concatenate(faces)


def _hemisphere(R1: float, R2: float) -> tuple[np.ndarray, np.ndarray]:
    """Lower thick hemispherical shell (outer R1, inner R2, z ≤ 0), closed by its rim."""
    polar = np.linspace(0.5 * np.pi, 0.0, SPHERE_RINGS + 1)  # pole → rim
    outer = np.stack([R1 * np.cos(polar), -R1 * np.sin(polar)], -1)
    outer[0, 0] = 0.0
    if R2 > 0:
        inner = np.stack([R2 * np.cos(polar[::-1]), -R2 * np.sin(polar[::-1])], -1)
        inner[-1, 0] = 0.0
    else:
        inner = np.array([[0.0, 0.0]])
    outer[-1] = (R1, 0.0)
    return _lathe(np.concatenate([outer, inner]), SPHERE_SEGMENTS)


def _hemicylinder(R1: float, R2: float, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Lower thick hemi-cylindrical shell about y (outer R1, inner R2, |y| ≤ L/2, z ≤ 0)."""
    phi = np.linspace(np.pi, 2 * np.pi, CYLINDER_SEGMENTS + 1)
    c, s = np.cos(phi), np.sin(phi)
    c[[0, -1]] = (-1.0, 1.0)
    s[[0, CYLINDER_SEGMENTS // 2, -1]] = (0.0, -1.0, 0.0)
    outer = np.stack([R1 * c, R1 * s], -1)  # (x, z)
    k = CYLINDER_SEGMENTS + 1
    i = np.arange(CYLINDER_SEGMENTS)
    if R2 > 0:
        section = np.concatenate([outer, np.stack([R2 * c, R2 * s], -1)])
        tri = np.concatenate(
            [np.stack([i, i + 1, k + i + 1], -1), np.stack([i, k + i + 1, k + i], -1)]
        )
        boundary = np.concatenate([np.arange(k), k + np.arange(k)[::-1]])
    else:
        section = np.concatenate([outer, [[0.0, 0.0]]])
        tri = np.stack([i, i + 1, np.full(CYLINDER_SEGMENTS, k)], -1)
        boundary = np.concatenate([np.arange(k), [k]])
    m = len(section)
    y0, y1 = -0.5 * length, 0.5 * length
    vertices = np.concatenate(
        [
            np.stack([section[:, 0], np.full(m, y0), section[:, 1]], -1),
            np.stack([section[:, 0], np.full(m, y1), section[:, 1]], -1),
        ]
    )
    a, b = boundary, np.roll(boundary, -1)
    walls = np.concatenate([np.stack([b, a, m + a], -1), np.stack([b, m + a, m + b], -1)])
    faces = np.concatenate([tri, tri[:, ::-1] + m, walls])
    return vertices, faces


def _mesh(vertices: np.ndarray, faces: np.ndarray, color) -> trimesh.Trimesh:
    import trimesh

    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    if mesh.volume < 0:  # wind the faces outwards
        mesh.invert()
    mesh.visual.face_colors = color
    return mesh


def shell_half(design: RollingDesign, half: str = "lower") -> trimesh.Trimesh:
    """One shell half at rest (closed), shell frame: ``lower`` (z ≤ 0) or ``upper`` (z ≥ 0,
    the lower one turned by π about x)."""
    s = design.shell
    if design.family == "sqr":
        v, f = _hemisphere(s.R1, s.R2)
    else:
        v, f = _hemicylinder(s.R1, s.R2, s.length)
    if half == "upper":
        v = v * np.array([1.0, -1.0, -1.0])  # rotation by π about x: winding kept
    elif half != "lower":
        raise FieldError(("half",), f"half: {half!r} is not lower or upper")
    return _mesh(v, f, SHELL_COLOR)


# ------------------------------------------------------------------------------- legs
def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]", "_", name) or "leg"


def leg_node_names(design: RollingDesign) -> list[str]:
    """The ``<name>`` part of the legs' node names, in the design's leg order (unique)."""
    raw = (
        [leg.name for leg in design.legs]
        if design.legs is not None
        else [f"{i + 1}" for i in range(len(design.leg_masses))]
    )
    out: list[str] = []
    for name in raw:
        base = candidate = _safe(name)
        k = 2
        while candidate in out:
            candidate = f"{base}_{k}"
            k += 1
        out.append(candidate)
    return out


def _rod(a: np.ndarray, b: np.ndarray, radius: float) -> trimesh.Trimesh | None:
    import trimesh

    if float(np.linalg.norm(b - a)) < 1e-9:
        return None
    mesh = trimesh.creation.cylinder(radius=radius, segment=np.stack([a, b]), sections=ROD_SECTIONS)
    mesh.visual.face_colors = LEG_COLOR
    return mesh


def _ball(centre, radius: float, color) -> trimesh.Trimesh:
    import trimesh

    mesh = trimesh.creation.icosphere(subdivisions=2, radius=radius)
    mesh.apply_translation(np.asarray(centre, dtype=float))
    mesh.visual.face_colors = color
    return mesh


def foot_radius(m_end: float) -> float:
    """Radius of the end weight's ball: steel of mass ``m_end``, at least 5 mm."""
    return max(FOOT_MIN_RADIUS, (3 * float(m_end) / (4 * math.pi * FOOT_DENSITY)) ** (1 / 3))


# ------------------------------------------------------------------------------ scene
def rolling_scene(design: RollingDesign, *, link_radius: float = LINK_RADIUS) -> trimesh.Scene:
    """The design as a trimesh scene (nodes and frame: see the module docstring)."""
    import trimesh

    if not (math.isfinite(link_radius) and link_radius > 0):
        raise FieldError(
            ("link_radius",), f"link_radius: {link_radius} must be a positive number of metres"
        )
    R1 = design.shell.R1
    place = np.eye(4)
    place[2, 3] = R1  # shell centre at height R1: resting on the ground z = 0
    scene = trimesh.Scene()

    def add(name: str, mesh: trimesh.Trimesh | None, transform: np.ndarray = place) -> None:
        if mesh is not None:
            scene.add_geometry(mesh, node_name=name, geom_name=name, transform=transform)

    add("shell_lower", shell_half(design, "lower"))
    add(
        "shell_upper", shell_half(design, "upper"), place @ hinge_transform(R1, lid_opening(design))
    )
    names = leg_node_names(design)
    if design.legs is not None:
        joints = design.joint_positions()  # (4, 3, 3): hip, knee, foot
        for name, leg, (hip, knee, foot) in zip(names, design.legs, joints, strict=True):
            add(f"leg_{name}_thigh", _rod(hip, knee, link_radius))
            add(f"leg_{name}_shank", _rod(knee, foot, link_radius))
            add(f"leg_{name}_foot", _ball(foot, foot_radius(leg.m_end), END_COLOR))
    else:
        for name, lm in zip(names, design.leg_masses, strict=True):
            add(f"leg_{name}_mass", _ball(lm.position, MASS_RADIUS, LEG_COLOR))
    add("cm", _ball(mass_properties(design).mc, CM_RADIUS, CM_COLOR))
    return scene


def scene_glb(design: RollingDesign, *, link_radius: float = LINK_RADIUS) -> bytes:
    """:func:`rolling_scene` as a binary glTF (GLB) file."""
    return rolling_scene(design, link_radius=link_radius).export(file_type="glb")
