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
    "wall_pieces",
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


def _roots(qa: np.ndarray, qb: np.ndarray, qc: np.ndarray) -> np.ndarray:
    """(N, 2) real roots of ``qa s² + qb s + qc = 0`` (qa ≥ 0; NaN where there are none)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = qb * qb - 4 * qa * qc
        r = np.sqrt(disc)
        two_a = 2 * qa
        quad = np.stack([(-qb - r) / two_a, (-qb + r) / two_a], -1)
        linear = np.where(qb != 0, -qc / qb, np.nan)
    return np.where((qa > 0)[:, None], quad, np.stack([linear, linear], -1))


def wall_pieces(
    a: np.ndarray,
    b: np.ndarray,
    *,
    R_in: float,
    R_out: float,
    lower: bool,
    half_length: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Segments a→b (N, 3) against a half-shell's wall (in the half's own frame):
    ``R_in ≤ ρ ≤ R_out`` with ρ = |p| (sphere, ``half_length`` None) or ρ = √(x² + z²) and
    ``|y| ≤ half_length`` (cylinder), and ``z ≤ 0`` (``lower``) or ``z ≥ 0``.

    Returns the sorted cuts ``s (N, K)`` in [0, 1] and whether each piece between two cuts
    lies in the wall ``(N, K − 1)`` (tested at its middle: a piece is wholly in or out)."""
    a = np.atleast_2d(np.asarray(a, float))
    d = np.atleast_2d(np.asarray(b, float)) - a
    comps = [0, 1, 2] if half_length is None else [0, 2]
    qa = np.sum(d[:, comps] ** 2, -1)
    qb = 2 * np.sum(a[:, comps] * d[:, comps], -1)
    qc = np.sum(a[:, comps] ** 2, -1)
    n = len(a)
    cuts = [np.zeros((n, 1)), np.ones((n, 1))]
    for R in (R_in, R_out):
        cuts.append(_roots(qa, qb, qc - R * R))
    with np.errstate(divide="ignore", invalid="ignore"):
        cuts.append(np.where(d[:, 2] != 0, -a[:, 2] / d[:, 2], np.nan)[:, None])
        if half_length is not None:
            for edge in (half_length, -half_length):
                cuts.append(np.where(d[:, 1] != 0, (edge - a[:, 1]) / d[:, 1], np.nan)[:, None])
    s = np.concatenate(cuts, -1)
    s = np.sort(np.clip(np.where(np.isfinite(s), s, 0.0), 0.0, 1.0), -1)
    mid = 0.5 * (s[:, :-1] + s[:, 1:])
    p = a[:, None, :] + mid[..., None] * d[:, None, :]
    rho2 = np.sum(p[..., comps] ** 2, -1)
    inside = (rho2 >= R_in * R_in) & (rho2 <= R_out * R_out) & (s[:, 1:] > s[:, :-1])
    if half_length is not None:
        inside &= np.abs(p[..., 1]) <= half_length
    inside &= (p[..., 2] <= 0.0) if lower else (p[..., 2] >= 0.0)
    return s, inside


def segment_in_wall(
    a: Sequence[float],
    b: Sequence[float],
    *,
    R_in: float,
    R_out: float,
    lower: bool,
    half_length: float | None = None,
) -> list[tuple[float, float]]:
    """The parts ``[(s0, s1), …]`` of the one segment a→b inside a half-shell's wall
    (:func:`wall_pieces`), adjacent pieces joined."""
    s, inside = wall_pieces(
        np.asarray(a, float)[None],
        np.asarray(b, float)[None],
        R_in=R_in,
        R_out=R_out,
        lower=lower,
        half_length=half_length,
    )
    parts: list[tuple[float, float]] = []
    for k in np.flatnonzero(inside[0]):
        s0, s1 = float(s[0, k]), float(s[0, k + 1])
        if parts and parts[-1][1] == s0:
            parts[-1] = (parts[-1][0], s1)  # a cut that does not leave the wall
        else:
            parts.append((s0, s1))
    return parts


def _inside(design: RollingDesign, joints: np.ndarray, open_angle: float) -> dict:
    """Per half: (first cut in the wall (…, 4, 2), length in the wall (…, 4, 2)) of every
    link of poses ``joints (…, 4, 3, 3)`` (hip, knee, foot; shell frame)."""
    sh = design.shell
    half_length = sh.length / 2 if design.family == "cqr" else None
    out = {}
    for half, J in (("lower", joints), ("upper", _to_lid(joints, sh.R1, open_angle))):
        a = J[..., :2, :].reshape(-1, 3)  # hip→knee, knee→foot
        b = J[..., 1:, :].reshape(-1, 3)
        s, inside = wall_pieces(
            a, b, R_in=sh.R2, R_out=sh.R1, lower=half == "lower", half_length=half_length
        )
        length = np.linalg.norm(b - a, axis=-1)
        depth = np.sum(np.where(inside, s[:, 1:] - s[:, :-1], 0.0), -1) * length
        first = np.where(inside.any(-1), s[np.arange(len(s)), np.argmax(inside, -1)], np.nan)
        shape = J.shape[:-2] + (2,)
        out[half] = (first.reshape(shape), depth.reshape(shape))
    return out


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
    walls = _inside(design, J, open_angle)
    found = []
    for i, leg in enumerate(design.legs):
        for link in (1, 2):
            for half, (first, depth) in walls.items():
                if depth[i, link - 1] > TOUCH_TOL:
                    A, B = J[i, link - 1], J[i, link]  # the entry in the shell frame
                    entry = tuple(float(v) for v in A + first[i, link - 1] * (B - A))
                    found.append(
                        ShellCrossing(i, leg.name, link, half, entry, float(depth[i, link - 1]))
                    )
    return found


@dataclass(frozen=True)
class GaitCrossings:
    """Per leg, whether it passes through a half-shell at each gait sample (``clash (n, 4)``),
    and the first crossing of each leg that ever does (with its time)."""

    clash: np.ndarray
    first: list[tuple[float, ShellCrossing]]


def gait_crossings(design: RollingDesign, gait) -> GaitCrossings:
    """:func:`pose_crossings` along a gait (:class:`.walking.Gait`: world joints and the
    shell centre ``body``; the shell does not turn while walking), all samples at once."""
    open_angle = design.shell.open_angle if gait.state == "open" else 0.0
    body = np.asarray(gait.body, float)[:, None, :]
    joints = np.stack(
        [np.asarray(gait.hips) - body, np.asarray(gait.knees) - body, np.asarray(gait.feet) - body],
        axis=2,
    )  # (n, 4, 3, 3)
    if design.legs is None:
        return GaitCrossings(np.zeros((len(gait.t), 4), bool), [])
    walls = _inside(design, joints, open_angle)
    clash = np.zeros((len(gait.t), len(design.legs)), bool)
    for _first, depth in walls.values():
        clash |= np.any(depth > TOUCH_TOL, axis=-1)
    first = []
    for leg in range(clash.shape[1]):
        hits = np.flatnonzero(clash[:, leg])
        if hits.size:
            k = int(hits[0])
            crossing = next(
                c for c in pose_crossings(design, joints[k], open_angle) if c.leg == leg
            )
            first.append((float(gait.t[k]), crossing))
    return GaitCrossings(clash, first)
