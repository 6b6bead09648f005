"""Legs that pass through a half-shell: the links (segments) against the shell's wall.

The shell is two halves split by the plane ``z = 0`` of the design pose (see
:mod:`.design`): the lower half (the frame that carries the hips) and the upper half (the
lid), which the open state turns about the rear hinge line ``(−R1, ·, 0)`` by
``open_angle``, front edge up.  A half's wall is the material between the inner and the
outer surface:

* SQR (hemispheres): ``R2 ≤ |p| ≤ R1`` and ``z ≤ 0`` (lower) / ``z ≥ 0`` (lid, in its own
  frame);
* CQR (hemi-cylinders, open ends): ``R2 ≤ √(x² + z²) ≤ R1``, ``|y| ≤ L/2`` and the same
  half-space.

A link is the segment ``p(s) = a + s (b − a)``, ``s ∈ [0, 1]`` (links drawn as lines: the
rods' thickness is not counted).  Along it ``|p(s)|²`` is a quadratic and ``z(s)``, ``y(s)``
are linear in s, so the parts of the link inside the wall are found exactly: the roots of
``|p|² = R2²``, ``|p|² = R1²``, ``z = 0`` and ``y = ±L/2`` cut [0, 1] into pieces that lie
wholly in or out of the wall.  The closed state keeps every joint inside R2 (validation),
so only the open state's legs (and the gait's) can pass through.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .design import RollingDesign

__all__ = [
    "HALVES",
    "GaitCrossings",
    "ShellCrossing",
    "gait_crossings",
    "pose_crossings",
    "segment_in_wall",
]

#: The half-shells by name, with the words the studio uses for them.
HALVES = {"lower": "the lower half-shell", "upper": "the lid (upper half-shell)"}
#: A link inside a wall for less than this (m) only touches it (round-off of input).
TOUCH_TOL = 1e-9


@dataclass(frozen=True)
class ShellCrossing:
    """Leg ``leg`` (index, ``name``) has link ``link`` (1 hip→knee, 2 knee→foot) in the wall
    of half ``half`` (``"lower"`` | ``"upper"``): it enters at ``entry`` (shell frame, m) and
    runs ``inside`` metres within the wall."""

    leg: int
    name: str
    link: int
    half: str
    entry: tuple[float, float, float]
    inside: float

    def words(self) -> str:
        """ "front-left (leg 1) passes through the lower half-shell (link 2, 3.3 mm in the wall)"."""
        return (
            f"{self.name} (leg {self.leg + 1}) passes through {HALVES[self.half]} "
            f"(link {self.link}, {self.inside * 1e3:.1f} mm in the wall)"
        )


def _quadratic_roots(a: float, b: float, c: float) -> list[float]:
    """Real roots of ``a s² + b s + c = 0`` (a ≥ 0)."""
    if a <= 0.0:
        return [-c / b] if b != 0.0 else []
    disc = b * b - 4 * a * c
    if disc < 0.0:
        return []
    r = math.sqrt(disc)
    return [(-b - r) / (2 * a), (-b + r) / (2 * a)]


def segment_in_wall(
    a: Sequence[float],
    b: Sequence[float],
    *,
    R_in: float,
    R_out: float,
    lower: bool,
    half_length: float | None = None,
) -> list[tuple[float, float]]:
    """The parts ``[(s0, s1), …]`` of the segment a→b inside a half-shell's wall (in the
    half's own frame): ``R_in ≤ ρ ≤ R_out`` with ρ = |p| (sphere, ``half_length`` None) or
    ρ = √(x² + z²) and ``|y| ≤ half_length`` (cylinder), and ``z ≤ 0`` (``lower``) or
    ``z ≥ 0``."""
    a = [float(v) for v in a]
    d = [float(bv) - av for av, bv in zip(a, b, strict=True)]
    comps = (0, 1, 2) if half_length is None else (0, 2)
    qa = sum(d[i] * d[i] for i in comps)
    qb = 2 * sum(a[i] * d[i] for i in comps)
    qc = sum(a[i] * a[i] for i in comps)
    cuts = {0.0, 1.0}
    for R in (R_in, R_out):
        cuts.update(_quadratic_roots(qa, qb, qc - R * R))
    if d[2] != 0.0:
        cuts.add(-a[2] / d[2])
    if half_length is not None and d[1] != 0.0:
        cuts.update(((half_length - a[1]) / d[1], (-half_length - a[1]) / d[1]))
    pts = sorted(s for s in cuts if 0.0 <= s <= 1.0)

    def inside(s: float) -> bool:
        p = [a[i] + s * d[i] for i in range(3)]
        rho2 = sum(p[i] * p[i] for i in comps)
        if not (R_in * R_in <= rho2 <= R_out * R_out):
            return False
        if half_length is not None and abs(p[1]) > half_length:
            return False
        return p[2] <= 0.0 if lower else p[2] >= 0.0

    parts: list[tuple[float, float]] = []
    for s0, s1 in zip(pts[:-1], pts[1:], strict=True):
        if s1 > s0 and inside(0.5 * (s0 + s1)):
            if parts and math.isclose(parts[-1][1], s0, abs_tol=1e-15):
                parts[-1] = (parts[-1][0], s1)  # a cut that does not leave the wall
            else:
                parts.append((s0, s1))
    return parts


def _to_lid(points: np.ndarray, R1: float, open_angle: float) -> np.ndarray:
    """Shell-frame points in the lid's own frame (the lid turned back about its hinge)."""
    if open_angle == 0.0:
        return points
    c, s = math.cos(open_angle), math.sin(open_angle)
    # the lid turns by R_y(−open_angle) about the hinge (−R1, ·, 0); undo it with R_y(+)
    rel = points - np.array([-R1, 0.0, 0.0])
    x, y, z = rel[..., 0], rel[..., 1], rel[..., 2]
    back = np.stack([c * x + s * z, y, -s * x + c * z], -1)
    return back + np.array([-R1, 0.0, 0.0])


def pose_crossings(
    design: RollingDesign, joints: np.ndarray | None = None, open_angle: float | None = None
) -> list[ShellCrossing]:
    """The links of a pose that lie in a half-shell's wall.  ``joints (4, 3, 3)``: hip,
    knee, foot per leg relative to the shell centre (default the design's); ``open_angle``:
    the lid's (default the design's in the open state, 0 closed).  Empty for a design given
    by leg masses (no links)."""
    if design.legs is None:
        return []
    J = design.joint_positions() if joints is None else np.asarray(joints, float)
    if open_angle is None:
        open_angle = design.shell.open_angle if design.state == "open" else 0.0
    sh = design.shell
    half_length = sh.length / 2 if design.family == "cqr" else None
    frames = {"lower": J, "upper": _to_lid(J, sh.R1, open_angle)}
    found = []
    for i, leg in enumerate(design.legs):
        for link in (1, 2):
            for half, P in frames.items():
                a, b = P[i, link - 1], P[i, link]
                parts = segment_in_wall(
                    a, b, R_in=sh.R2, R_out=sh.R1, lower=half == "lower", half_length=half_length
                )
                length = float(np.linalg.norm(b - a))
                inside = sum(s1 - s0 for s0, s1 in parts) * length
                if inside > TOUCH_TOL:
                    s0 = parts[0][0]
                    A, B = J[i, link - 1], J[i, link]  # the entry in the shell frame
                    entry = tuple(float(v) for v in A + s0 * (B - A))
                    found.append(ShellCrossing(i, leg.name, link, half, entry, inside))
    return found


@dataclass(frozen=True)
class GaitCrossings:
    """Per leg, whether it passes through a half-shell at each gait sample (``clash (n, 4)``),
    and the first crossing of each leg that ever does (with its time)."""

    clash: np.ndarray
    first: list[tuple[float, ShellCrossing]]


def gait_crossings(design: RollingDesign, gait) -> GaitCrossings:
    """:func:`pose_crossings` along a gait (:class:`.walking.Gait`: world joints and the
    shell centre ``body``; the shell does not turn while walking)."""
    open_angle = design.shell.open_angle if gait.state == "open" else 0.0
    body = np.asarray(gait.body, float)[:, None, :]
    joints = np.stack(
        [np.asarray(gait.hips) - body, np.asarray(gait.knees) - body, np.asarray(gait.feet) - body],
        axis=2,
    )  # (n, 4, 3, 3)
    clash = np.zeros((len(gait.t), 4), bool)
    first: dict[int, tuple[float, ShellCrossing]] = {}
    for k in range(len(gait.t)):
        for c in pose_crossings(design, joints[k], open_angle):
            clash[k, c.leg] = True
            first.setdefault(c.leg, (float(gait.t[k]), c))
    return GaitCrossings(clash, [first[leg] for leg in sorted(first)])
