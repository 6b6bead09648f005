"""Fit check of the robot in a straight pipe (paper section 6, Figs 7, 8).

In a straight pipe the robot's axis is parallel to the pipe's, so the check is done on the
cross-section: the body and the rings project to circles, arms and tracks (box + rounded
ends) to rectangles.  Steps, vectorized over N configurations (``check_fit_batch``; the
single ``check_fit`` runs the same kernel with N = 1 and adds the words):

1. five-bar → part outlines in the body frame (``mechanism.solve_loop``);
2. placement of the body in the pipe (``mode``):

   * ``resting`` (horizontal, inclined): circular pipes - the robot is lowered upright
     until both tracks touch (one running-surface edge of each at the wall, all four edges
     inside, the pipe centre behind both running surfaces; the first such contact, i.e. the
     highest pipe centre in the body frame), then it rolls freely about the pipe axis until
     its centre of mass is straight below the axis.  Rectangular ducts - the body is kept
     level, centred between the side walls and lowered until the first running-surface
     edge touches the floor.
   * ``pressing`` (vertical): body level; the tracks face the side walls; the robot is
     centred so that both tracks have the same gap.

3. clearances: every part to the wall (the tracks without their running surface, which is
   measured by the track gap), the tracks to the body and to each other, arms to the body;
4. contact of each track: gap of its running surface (nearest edge), tangency error (angle
   of its normal to the wall normal), the wall it faces;
5. verdict: ``fits`` = no interference (part clearance < −1e-7 m, running surface more than
   ``tol`` beyond the wall, overlaps) and both tracks in contact (|gap| ≤ ``tol``,
   |angle error| ≤ ``angle_tol``); ``stable``: resting - both tracks in contact on the lower
   wall with the centre of mass between them; pressing - both in contact on opposite walls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from app.core.errors import FieldError

from .fit_compiled import batch_kernel
from .fit_kernel import EPS, PART_NAMES, SELF_NAMES, beyond_treads, kernel
from .mechanism import JOINT_NAMES, SIDES, Joints, Mechanism, check_joints
from .pipes import WALLS, Pipe, check_pipe_for_track, pipe_frame

__all__ = [
    "ANGLE_TOL",
    "EPS",
    "GAP_TOL",
    "FitResult",
    "PartClearance",
    "PartVerdict",
    "TREADS",
    "TrackContact",
    "check_fit",
    "check_fit_batch",
    "fit_part_names",
    "part_label",
]

GAP_TOL = 1e-3
"""Default contact tolerance (m): |gap| of a running surface; also the tread compliance a
pressing track may be pushed beyond the nominal wall."""
ANGLE_TOL = math.radians(1.0)
"""Default tangency tolerance (rad)."""

TRACK_CORNERS = (
    "running surface inner edge",
    "running surface outer edge",
    "top outer edge",
    "top inner edge",
)
ARM_CORNERS = ("ring end", "track end", "track end", "ring end")


def fit_part_names() -> tuple[str, ...]:
    """Names of the parts reported by the fit check (= names in ``robot_parts``)."""
    return PART_NAMES


def part_label(name: str) -> str:
    """A part's (or drive's) name in words, as the verdict and the reasons write it:
    ``"left_front_ring"`` → ``"left front ring"``."""
    return name.replace("_", " ")


# ----------------------------------------------------------------------------- kernel
def wall_code(pipe: Pipe, direction: np.ndarray) -> np.ndarray:
    """Wall a direction (..., 2) points at, as an index into ``WALLS`` (lower, upper, left,
    right).  Ducts: the dominant axis.  Round pipes: lower/upper within 62° of the bottom/
    top (the resting stances of :mod:`.autofit` go up to 60°), left/right within 28° of the
    horizontal."""
    y, z = direction[..., 0], direction[..., 1]
    k = 1.0 if pipe.shape == "rectangular" else math.tan(math.radians(28.0))
    vertical = np.abs(z) >= k * np.abs(y)
    return np.where(vertical, np.where(z < 0, 0, 1), np.where(y > 0, 2, 3))


def _kernel(mech: Mechanism, q, pipe: Pipe, mode: str, tol: float, angle_tol: float, **kw):
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if q.ndim != 2 or q.shape[-1] != 6:
        raise FieldError(
            ("joints",),
            f"joints: expected rows of 6 values ({', '.join(JOINT_NAMES)}), got {q.shape}",
        )
    if kw.get("details"):  # the single check's words: the numpy kernel's extra arrays
        return kernel(mech, q, pipe, mode, tol, angle_tol, **kw)
    return batch_kernel(mech, q, pipe, mode, tol, angle_tol)


FitMode = Literal["auto", "resting", "pressing"]
"""How the robot sits in its pipe: ``resting`` on the lower wall, ``pressing`` opposite walls,
``auto`` the pipe's default (pressing in vertical pipes, resting otherwise)."""


def resolve_mode(pipe: Pipe, mode: str | None) -> str:
    """``auto`` → ``pipe.default_mode``; ``resting`` needs a non-vertical pipe."""
    m = pipe.default_mode if mode in (None, "auto") else mode
    if m not in ("resting", "pressing"):
        raise FieldError(("mode",), f"mode: must be 'auto', 'resting' or 'pressing', got {mode!r}")
    if m == "resting" and pipe.orientation == "vertical":
        raise FieldError(
            ("mode",), "mode: a robot cannot rest on the wall of a vertical pipe; use 'pressing'"
        )
    return m


def _check_tols(tol: float, angle_tol: float) -> None:
    if not (math.isfinite(tol) and 0 <= tol <= 0.05):
        raise FieldError(("tol",), f"tol: {tol} must be within [0, 0.05] m")
    if not (math.isfinite(angle_tol) and 0 <= angle_tol <= math.pi / 4):
        raise FieldError(("angle_tol",), f"angle_tol: {angle_tol} must be within [0, π/4] rad")


def check_fit_batch(
    mech: Mechanism,
    joint_array,
    pipe: Pipe,
    *,
    tol: float = GAP_TOL,
    angle_tol: float = ANGLE_TOL,
    mode: str | None = None,
) -> dict[str, np.ndarray]:
    """Vectorized fit check of joint rows ``(N, 6)`` (order ``JOINT_NAMES``).

    Returns arrays: ``fits, valid (within joint limits), interference, stable,
    min_clearance (N,)``, ``part_clearance (N, P)`` (names ``part_names``),
    ``self_clearance (N, S)`` (``self_names``), ``clearance (N, P)`` (the verdict per part:
    the smallest of its wall clearance, its self-clearance pairs and its running surface
    beyond the treads; ``min_clearance`` is its minimum), ``track_gap, track_angle_error,
    track_wall (N, 2)`` (left, right; wall codes index ``wall_names``), ``track_in_contact``,
    ``com (N, 2)`` and ``body_pose (N, 3)`` = (y, z, roll) of the body axis in the pipe
    frame.  Rows outside the joint limits are evaluated but have ``fits = False``.
    """
    _check_tols(tol, angle_tol)
    check_pipe_for_track(pipe, mech.track_width, mech.track_height)
    res = _kernel(mech, joint_array, pipe, resolve_mode(pipe, mode), tol, angle_tol)
    res["part_names"] = np.array(PART_NAMES)
    res["self_names"] = np.array(SELF_NAMES)
    res["wall_names"] = np.array(WALLS)
    return res


# ----------------------------------------------------------------------------- results
@dataclass(frozen=True)
class PartClearance:
    name: str
    clearance: float


@dataclass(frozen=True)
class PartVerdict:
    """One part's share of the verdict: its smallest ``clearance`` (m) over everything it is
    checked against, what that is (``against``: a wall, another part, or "the treads'
    allowance" for a running surface pushed too far) and whether it ``interferes``
    (clearance < −EPS).  The viewer colours the part from this, the headline's smallest
    clearance is the least of these, and every interfering part has a reason."""

    name: str
    clearance: float
    against: str
    interferes: bool


@dataclass(frozen=True)
class TrackContact:
    side: str
    gap: float
    angle_error: float
    wall: str
    in_contact: bool


@dataclass(frozen=True)
class FitResult:
    """Result of :func:`check_fit` (SI units).  ``body_transform``: 4×4 pose of the body
    frame in the world (``pipe_frame(pipe)`` included) - the viewer draws ``robot_parts``
    with it; ``contact_points``: world points of the touching running-surface edges at the
    tracks' mid-length, ``[(side, (x, y, z)), ...]``."""

    fits: bool
    min_clearance: float
    parts: list[PartClearance]
    tracks: list[TrackContact]
    reasons: list[str]
    stable: bool
    contact_points: list[tuple[str, tuple[float, float, float]]]
    mode: str
    self_clearance: list[PartClearance] = field(default_factory=list)
    body_transform: np.ndarray = field(default_factory=lambda: np.eye(4))
    centre_of_mass: tuple[float, float, float] = (0.0, 0.0, 0.0)
    verdicts: list[PartVerdict] = field(default_factory=list)
    cause: str = ""
    smallest: str = ""

    @property
    def headline(self) -> str:
        """The verdict in one line, from the same list as the colours and the reasons:
        "Fits · smallest clearance 3.2 mm (left track to the body)" or "Does not fit: 2 parts
        interfere · smallest clearance −0.6 mm (left track to the body)"."""
        verdict = "Fits" if self.fits else f"Does not fit: {self.cause}"
        return f"{verdict} · smallest clearance {self.smallest}"

    def to_dict(self) -> dict:
        """JSON-ready dict: the typed :class:`~app.core.tracked.reports.FitReport` dumped."""
        from .reports import FitReport

        return FitReport.model_validate(self).model_dump(mode="json")


def _mm(x: float) -> str:
    return f"{x * 1e3:.1f} mm" if abs(x) >= 1e-4 else f"{x * 1e3:.2f} mm"


_TAN_28 = math.tan(math.radians(28.0))


def _wall_word(pipe: Pipe, yz) -> str:
    """Wall nearest to a point beyond it (:func:`wall_code` of one point, on floats)."""
    y, z = float(yz[0]), float(yz[1])
    k = _TAN_28
    if pipe.shape == "rectangular":
        hw, hh = pipe.half_extents
        y, z, k = y / hw, z / hh, 1.0
    if abs(z) >= k * abs(y):
        return WALLS[0 if z < 0 else 1] + " wall"
    return WALLS[2 if y > 0 else 3] + " wall"


def check_fit(
    mech: Mechanism,
    joints: Joints,
    pipe: Pipe,
    *,
    tol: float = GAP_TOL,
    angle_tol: float = ANGLE_TOL,
    mode: str | None = None,
) -> FitResult:
    """Fit check of one configuration with reasons in words (see the module docstring).
    Raises ``ValueError`` naming the field for joints outside their limits, a pipe smaller
    than a track or a bad tolerance."""
    _check_tols(tol, angle_tol)
    check_pipe_for_track(pipe, mech.track_width, mech.track_height)
    q = joints.as_array() if isinstance(joints, Joints) else np.asarray(joints, dtype=float)
    check_joints(mech, q)
    m = resolve_mode(pipe, mode)
    r = _kernel(mech, q[None, :], pipe, m, tol, angle_tol, details=True)
    return _result(mech, pipe, m, r, tol, angle_tol)


TREADS = "the treads' allowance"
"""What a running surface pushed beyond the tread compliance is against (``PartVerdict``)."""


def _items(pipe, r, tol, row: int) -> list[tuple[tuple[str, ...], float, str, str | None]]:
    """Every clearance the verdict is made of, one row: ``(parts, clearance, against,
    reason)`` for each part to the wall, each self-clearance pair and each running surface
    beyond the treads' allowance; ``reason`` is None unless the item interferes."""
    items: list[tuple[tuple[str, ...], float, str, str | None]] = []
    for k, name in enumerate(PART_NAMES):
        c = float(r["part_clearance"][row, k])
        wall = _wall_word(pipe, r["part_worst_point"][row, k])
        reason = None
        if c < -EPS:
            where = ""
            if k >= 9:
                where = " " + TRACK_CORNERS[int(r["part_worst"][row, k])]
            elif k >= 5:
                where = " (" + ARM_CORNERS[int(r["part_worst"][row, k])] + ")"
            reason = f"{part_label(name)}{where} {_mm(-c)} beyond the {wall}"
        items.append(((name,), c, f"the {wall}", reason))
    for k, name in enumerate(SELF_NAMES):
        c = float(r["self_clearance"][row, k])
        a, b = name.split("/")
        reason = f"{part_label(a)} overlaps the {part_label(b)} by {_mm(-c)}" if c < -EPS else None
        items.append(((a, b), c, "", reason))
    over = beyond_treads(r["track_gap"][row], tol)
    for k, side in enumerate(SIDES):
        if np.isfinite(over[k]):
            gap = float(r["track_gap"][row, k])
            wall = WALLS[int(r["track_wall"][row, k])]
            reason = (
                f"{side} track running surface {_mm(-gap)} beyond the {wall} wall, "
                f"{_mm(-float(over[k]))} more than the treads allow ({_mm(tol)})"
            )
            items.append(((f"{side}_track",), float(over[k]), TREADS, reason))
    return items


def _verdicts(items) -> list[PartVerdict]:
    """Per part, the least of the items it is in (the kernel's ``clearance`` column)."""
    out = []
    for name in PART_NAMES:
        mine = [(c, parts, against) for parts, c, against, _ in items if name in parts]
        c, parts, against = min(mine, key=lambda m: m[0])
        if len(parts) == 2:
            against = "the " + part_label(parts[1] if parts[0] == name else parts[0])
        out.append(PartVerdict(name, c, against, c < -EPS))
    return out


def _smallest(items) -> str:
    """Where the smallest clearance of all the items is, in words."""
    parts, c, against, _ = min(items, key=lambda item: item[1])
    if len(parts) == 2:
        where = f"between the {part_label(parts[0])} and the {part_label(parts[1])}"
    elif against == TREADS:
        where = f"{part_label(parts[0])} running surface beyond the treads"
    else:
        where = f"{part_label(parts[0])} to {against}"
    return f"{_mm(c)} ({where})"


def _cause(r, verdicts: list[PartVerdict], row: int) -> str:
    """Why a configuration does not fit, in a few words (first of: interference, joint
    limits, contact); empty when it fits."""
    if r["fits"][row]:
        return ""
    n = sum(v.interferes for v in verdicts)
    if n:
        return f"{n} part{'s' if n != 1 else ''} interfere{'s' if n == 1 else ''}"
    if not r["valid"][row]:
        return "joints outside their limits"
    off = [side for k, side in enumerate(SIDES) if not r["track_in_contact"][row, k]]
    if len(off) == 2:
        return "neither track is on the wall"
    return f"the {off[0]} track is not on the wall"


def _result(mech, pipe, m, r, tol, angle_tol, row: int = 0) -> FitResult:
    items = _items(pipe, r, tol, row)
    reasons = [reason for *_, reason in items if reason is not None]
    parts = [PartClearance(n, float(r["part_clearance"][row, k])) for k, n in enumerate(PART_NAMES)]
    selfs = [PartClearance(n, float(r["self_clearance"][row, k])) for k, n in enumerate(SELF_NAMES)]
    verdicts = _verdicts(items)
    tracks = []
    pts = []
    pose = r["body_pose"][row]
    for k, side in enumerate(SIDES):
        gap = float(r["track_gap"][row, k])
        ang = float(r["track_angle_error"][row, k])
        wall = WALLS[int(r["track_wall"][row, k])]
        contact = bool(r["track_in_contact"][row, k])
        tracks.append(TrackContact(side, gap, ang, wall, contact))
        if gap > tol:
            reasons.append(f"{side} track {_mm(gap)} off the {wall} wall")
        if abs(ang) > angle_tol:
            edge_cl = r["track_edge_clearance"][row, k]
            edge = "inner" if edge_cl[0] < edge_cl[1] else "outer"
            reasons.append(
                f"{side} track tilted {math.degrees(abs(ang)):.1f}° from the {wall} wall "
                f"(touches with its {edge} edge only)"
            )
        for e in range(2):
            if abs(r["track_edge_clearance"][row, k, e]) <= tol:
                y, z = r["track_edges"][row, k, e]
                pts.append((side, (0.0, float(y), float(z))))
    if not r["valid"][row]:
        reasons.append("joints outside their limits")
    if r["no_settle"][row]:
        reasons.append("the tracks do not fit in the pipe in any pose")
    stable = bool(r["stable"][row])
    both = all(t.in_contact for t in tracks)
    if both and not stable:
        if m == "resting":
            if not all(n[1] < 0 for n in r["track_normal"][row]) or (
                pipe.shape == "rectangular" and {t.wall for t in tracks} != {"lower"}
            ):
                reasons.append(
                    "the tracks do not rest on the lower wall ("
                    + ", ".join(f"{t.side} track on the {t.wall} wall" for t in tracks)
                    + ")"
                )
            else:
                reasons.append("the centre of mass is not between the tracks: the robot would tip")
        else:
            reasons.append("the tracks do not press on opposite walls")
    # 3D transforms
    T = np.eye(4)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    T[1:3, 1:3] = [[c, -s], [s, c]]
    T[1, 3], T[2, 3] = pose[0], pose[1]
    W = pipe_frame(pipe) @ T
    P = pipe_frame(pipe)
    world_pts = [
        (side, tuple(float(x) for x in (P @ np.array([0.0, p[1], p[2], 1.0]))[:3]))
        for side, p in pts
    ]
    com = pipe_frame(pipe) @ np.array([0.0, *r["com"][row], 1.0])
    return FitResult(
        fits=bool(r["fits"][row]),
        min_clearance=float(r["min_clearance"][row]),
        parts=parts,
        tracks=tracks,
        reasons=reasons,
        stable=stable,
        contact_points=world_pts,
        mode=m,
        self_clearance=selfs,
        body_transform=W,
        centre_of_mass=tuple(float(x) for x in com[:3]),
        verdicts=verdicts,
        cause=_cause(r, verdicts, row),
        smallest=_smallest(items),
    )
