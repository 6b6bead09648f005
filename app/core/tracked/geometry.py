"""Rigid parts of the tracked robot: boxes and cylinders, transforms, inertia, meshes.

Every part of the positioning system (paper section 2, Fig. 1) is a primitive:

* ``box`` - ``size = (lx, ly, lz)``, centred at its frame origin, edges along the axes;
* ``cylinder`` - ``size = (radius, height)``, axis along the local z axis, centred.

``Part.transform`` is the 4×4 pose of the part frame in the robot body frame (x forward
along the body axis, y to the left, z up).  ``Part.inertia`` is the 3×3 inertia tensor
about the part's centroid (its frame origin) in the part frame, so that the drives' inverse
dynamics / URDF export can combine them per link (:func:`combine_inertia`).

Everything here is numpy; trimesh is used only to build meshes for the viewer.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

__all__ = [
    "Part",
    "PartShape",
    "annulus_inertia",
    "box_inertia",
    "combine_inertia",
    "cylinder_inertia",
    "part_mesh",
    "part_surface_points",
    "rot_x",
    "rot_y",
    "rot_z",
    "transform",
    "transform_points",
    "translation",
]

PartShape = Literal["box", "cylinder"]


# ----------------------------------------------------------------------------- transforms
def rot_x(a: float) -> np.ndarray:
    """3×3 rotation about x by ``a`` (rad)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    """3×3 rotation about y by ``a`` (rad)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    """3×3 rotation about z by ``a`` (rad)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def transform(rotation=None, origin=(0.0, 0.0, 0.0)) -> np.ndarray:
    """4×4 homogeneous transform from a 3×3 rotation (default identity) and an origin."""
    T = np.eye(4)
    if rotation is not None:
        T[:3, :3] = rotation
    T[:3, 3] = origin
    return T


def translation(x: float, y: float, z: float) -> np.ndarray:
    return transform(None, (x, y, z))


def transform_points(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply a 4×4 transform (or a stack ``(..., 4, 4)``) to points ``(..., K, 3)``."""
    T = np.asarray(T, dtype=float)
    p = np.asarray(points, dtype=float)
    return p @ np.swapaxes(T[..., :3, :3], -1, -2) + T[..., None, :3, 3]


# ----------------------------------------------------------------------------- inertia
def box_inertia(m: float, lx: float, ly: float, lz: float) -> np.ndarray:
    """Solid box about its centroid: ``m(ly²+lz²)/12`` etc."""
    return np.diag([m * (ly**2 + lz**2), m * (lx**2 + lz**2), m * (lx**2 + ly**2)]) / 12.0


def cylinder_inertia(m: float, r: float, h: float) -> np.ndarray:
    """Solid cylinder, axis z: ``I_zz = m r²/2``, ``I_xx = I_yy = m(3r² + h²)/12``."""
    ixx = m * (3 * r**2 + h**2) / 12.0
    return np.diag([ixx, ixx, m * r**2 / 2.0])


def annulus_inertia(m: float, r_in: float, r_out: float, h: float) -> np.ndarray:
    """Thick ring (hollow cylinder), axis z: ``I_zz = m(r_i² + r_o²)/2``."""
    s = r_in**2 + r_out**2
    ixx = m * (3 * s + h**2) / 12.0
    return np.diag([ixx, ixx, m * s / 2.0])


# ----------------------------------------------------------------------------- parts
@dataclass(frozen=True)
class Part:
    """One rigid primitive of the robot.

    ``name`` - unique part name (also used by the viewer and in fit reasons);
    ``link`` - the kinematic link (URDF/MJCF body) the part belongs to;
    ``shape``/``size`` - see the module docstring; ``transform`` - pose in the body frame;
    ``mass`` (kg) and ``inertia`` (kg·m², about the centroid, part frame);
    ``label`` - words used in messages ("left front arm").
    """

    name: str
    link: str
    shape: PartShape
    size: tuple[float, ...]
    transform: np.ndarray
    mass: float
    inertia: np.ndarray
    label: str = ""
    color: tuple[int, int, int] = field(default=(160, 160, 160))

    @property
    def centre(self) -> np.ndarray:
        return self.transform[:3, 3].copy()


def combine_inertia(parts: Iterable[Part], frame: np.ndarray | None = None):
    """Mass, centre of mass and inertia (about the CoM) of several parts.

    The result is expressed in ``frame`` (a 4×4 pose in the body frame; default: the body
    frame), using the parallel-axis theorem ``I = Σ R I_i Rᵀ + m_i (|d|² 1 − d dᵀ)``.
    """
    parts = list(parts)
    Tinv = np.linalg.inv(frame) if frame is not None else np.eye(4)
    m = sum(p.mass for p in parts)
    if m <= 0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    poses = [Tinv @ p.transform for p in parts]
    com = sum(p.mass * T[:3, 3] for p, T in zip(parts, poses, strict=True)) / m
    inertia = np.zeros((3, 3))
    for p, T in zip(parts, poses, strict=True):
        R = T[:3, :3]
        d = T[:3, 3] - com
        inertia += R @ p.inertia @ R.T + p.mass * (d @ d * np.eye(3) - np.outer(d, d))
    return m, com, inertia


def part_mesh(part: Part, sections: int = 32):
    """trimesh mesh of ``part`` placed in the body frame."""
    import trimesh

    if part.shape == "box":
        mesh = trimesh.creation.box(extents=part.size)
    else:
        r, h = part.size
        mesh = trimesh.creation.cylinder(radius=r, height=h, sections=sections)
    mesh.apply_transform(part.transform)
    mesh.visual.face_colors = (*part.color, 255)
    return mesh


def _grid(n: int) -> np.ndarray:
    return np.linspace(-0.5, 0.5, max(int(n), 2))


def part_surface_points(part: Part, spacing: float = 0.01) -> np.ndarray:
    """Points on the surface of ``part`` (part frame, ``(K, 3)``), at most ``spacing`` apart
    along every edge, for clearance checks against curved walls (elbows).  Bounded: at most
    ~40 points along any edge."""
    cap = 40
    if part.shape == "box":
        size = np.asarray(part.size, dtype=float)
        n = np.minimum(np.ceil(size / spacing).astype(int) + 1, cap)
        pts = []
        for axis in range(3):  # the two faces normal to `axis`
            a, b = [k for k in range(3) if k != axis]
            ga, gb = np.meshgrid(_grid(n[a]) * size[a], _grid(n[b]) * size[b], indexing="ij")
            for sign in (-0.5, 0.5):
                face = np.zeros((ga.size, 3))
                face[:, a] = ga.ravel()
                face[:, b] = gb.ravel()
                face[:, axis] = sign * size[axis]
                pts.append(face)
        return np.unique(np.round(np.concatenate(pts), 12), axis=0)
    r, h = part.size
    n_around = int(min(max(math.ceil(2 * math.pi * r / spacing), 12), 2 * cap))
    n_along = int(min(math.ceil(h / spacing) + 1, cap))
    ang = np.linspace(0.0, 2 * math.pi, n_around, endpoint=False)
    zz = _grid(n_along) * h
    A, Z = np.meshgrid(ang, zz, indexing="ij")
    side = np.stack([r * np.cos(A).ravel(), r * np.sin(A).ravel(), Z.ravel()], axis=1)
    return side
