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

import numpy as np

from app.core.errors import FieldError

from .mechanism import (
    JOINT_NAMES,
    SIDES,
    Joints,
    Mechanism,
    check_joints,
    joints_within_limits,
    solve_loop,
)
from .pipes import WALLS, Pipe, check_pipe_for_track, pipe_frame, point_clearance

__all__ = [
    "ANGLE_TOL",
    "EPS",
    "GAP_TOL",
    "FitResult",
    "PartClearance",
    "PartVerdict",
    "TrackContact",
    "check_fit",
    "check_fit_batch",
    "fit_part_names",
]

GAP_TOL = 1e-3
"""Default contact tolerance (m): |gap| of a running surface; also the tread compliance a
pressing track may be pushed beyond the nominal wall."""
ANGLE_TOL = math.radians(1.0)
"""Default tangency tolerance (rad)."""
EPS = 1e-7
"""Numerical allowance (m) below which a negative clearance is not an interference."""

_ARMS = ("front_arm", "rear_arm")
_RING_NAMES = tuple(f"{s}_{e}_ring" for s in SIDES for e in ("front", "rear"))
_ARM_NAMES = tuple(f"{s}_{a}" for s in SIDES for a in _ARMS)
_TRACK_NAMES = tuple(f"{s}_track" for s in SIDES)
PART_NAMES = ("body",) + _RING_NAMES + _ARM_NAMES + _TRACK_NAMES
SELF_NAMES = (
    "left_track/right_track",
    "left_track/body",
    "right_track/body",
) + tuple(f"{a}/body" for a in _ARM_NAMES)
TRACK_CORNERS = (
    "running surface inner edge",
    "running surface outer edge",
    "top outer edge",
    "top inner edge",
)
ARM_CORNERS = ("ring end", "track end", "track end", "ring end")
SELF_PARTS = tuple(tuple(PART_NAMES.index(n) for n in pair.split("/")) for pair in SELF_NAMES)
"""Per self-clearance pair, the indices into ``PART_NAMES`` of its two parts."""
_TRACKS = slice(PART_NAMES.index("left_track"), PART_NAMES.index("right_track") + 1)


def fit_part_names() -> tuple[str, ...]:
    """Names of the parts reported by the fit check (= names in ``robot_parts``)."""
    return PART_NAMES


def _label(name: str) -> str:
    return name.replace("_", " ")


# ----------------------------------------------------------------------------- geometry
def _rect(centre, axis_u, half_u, half_v):
    """Corners (N, 4, 2) of rectangles with centre, unit axis u and half sizes."""
    v = np.stack([-axis_u[..., 1], axis_u[..., 0]], -1)
    hu = np.asarray(half_u)[..., None] * axis_u
    hv = np.asarray(half_v)[..., None] * v
    return np.stack([centre - hu - hv, centre + hu - hv, centre + hu + hv, centre - hu + hv], -2)


def _outlines(mech: Mechanism, q: np.ndarray) -> dict[str, np.ndarray]:
    """Cross-section outlines in the body frame (y, z) for joint rows q (N, 6)."""
    w, H, hp = mech.track_width, mech.track_height, mech.pivot_height
    la, ba = mech.arm_length, mech.arm_width
    track = np.empty((len(q), 2, 4, 2))
    normal = np.empty((len(q), 2, 2))
    arms = np.empty((len(q), 4, 4, 2))
    com_num = np.zeros((len(q), 2))
    for k, side in enumerate(SIDES):
        s = 1.0 if side == "left" else -1.0
        st = solve_loop(mech, q[:, 3 * k], q[:, 3 * k + 1], q[:, 3 * k + 2])
        n = np.stack([np.sin(st.tau), -np.cos(st.tau)], -1)
        t = np.stack([np.cos(st.tau), np.sin(st.tau)], -1)
        m = st.q + hp * n  # running-surface centre
        corners = np.stack(
            [m - 0.5 * w * t, m + 0.5 * w * t, m + 0.5 * w * t - H * n, m - 0.5 * w * t - H * n], 1
        )
        flip = np.array([s, 1.0])
        track[:, k] = corners * flip
        normal[:, k] = n * flip
        centre_t = st.q + (hp - H / 2) * n
        com_num += mech.track_mass * centre_t * flip
        for j, p in enumerate((st.p_front, st.p_rear)):
            d = (st.q - p) / la
            mid = 0.5 * (st.q + p)
            arms[:, 2 * k + j] = _rect(mid, d, 0.5 * (la + ba), 0.5 * ba) * flip
            m_arm = mech.arm_mass + (mech.servo_mass if j == 0 else 0.0)
            com_num += m_arm * mid * flip
    com = com_num / mech.total_mass
    return {"track": track, "normal": normal, "arms": arms, "com": com}


def _apply(psi, t, pts):
    """p' = R(ψ) p + t for points (N, ..., 2)."""
    shape = (len(psi),) + (1,) * (pts.ndim - 2)
    c, s = np.cos(psi).reshape(shape), np.sin(psi).reshape(shape)
    x, y = pts[..., 0], pts[..., 1]
    return np.stack(
        [c * x - s * y + t[:, 0].reshape(shape), s * x + c * y + t[:, 1].reshape(shape)], -1
    )


def _rotate(psi, v):
    """R(ψ) v for vectors (N, ..., 2)."""
    return _apply(psi, np.zeros((len(psi), 2)), v)


def _circle_pair(a, b, R):
    """Both intersections (2 × (N, 2)) of the circles of radius R around a and b."""
    d_vec = b - a
    d = np.hypot(d_vec[:, 0], d_vec[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        h = np.sqrt(R**2 - 0.25 * d**2)
        perp = np.stack([-d_vec[:, 1], d_vec[:, 0]], -1) / d[:, None]
    mid = 0.5 * (a + b)
    return mid + h[:, None] * perp, mid - h[:, None] * perp


def _settle_circle(edges: np.ndarray, normals: np.ndarray, R: float):
    """Pipe centre (body frame, (N, 2)) of the resting pose in a circle of radius R, and a
    flag (N,) for "the tracks fit in no pose".

    The robot is lowered upright into the pipe until both tracks touch: among the poses in
    which one running-surface edge of each track is at distance R from the centre, all four
    edges are inside and the centre lies behind both running surfaces, the one with the
    highest centre (in the body's z) is the first contact.  (Then the robot rolls freely
    about the pipe axis, see ``_placement``.)  If no pose touches both tracks, it rests on
    one track (its two edges, or the top of one edge's circle; the higher of the two
    tracks' poses); if the tracks fit in no pose, the centre is the edges' centroid.
    """
    n = len(edges)
    mids = np.stack([0.5 * (edges[:, 0] + edges[:, 1]), 0.5 * (edges[:, 2] + edges[:, 3])], 1)
    r2 = (R * (1 + 1e-12) + 1e-12) ** 2

    def admissible(cand, facing_sides):
        cx, cy = cand[..., 0], cand[..., 1]
        ok = np.isfinite(cx + cy)
        for e in range(4):  # all four edges inside (explicit: faster than a small-axis max)
            ok &= (cx - edges[:, None, e, 0]) ** 2 + (cy - edges[:, None, e, 1]) ** 2 <= r2
        for k in facing_sides:
            rel = cand - mids[:, None, k]
            ok &= rel[..., 0] * normals[:, None, k, 0] + rel[..., 1] * normals[:, None, k, 1] < 0
        return ok

    def highest(cand, ok):
        score = np.where(ok, cand[..., 1], -np.inf)
        best = np.argmax(score, axis=1)
        return cand[np.arange(n), best], score[np.arange(n), best]

    pairs = [_circle_pair(edges[:, i], edges[:, j], R) for i in (0, 1) for j in (2, 3)]
    both = np.stack([c for pair in pairs for c in pair], 1)
    centre, height = highest(both, admissible(both, (0, 1)))
    missing = ~np.isfinite(height)
    if np.any(missing):
        rows = np.nonzero(missing)[0]
        sub, sub_n, sub_mid = edges[rows], normals[rows], mids[rows]
        best_one = np.full(len(rows), -np.inf)
        one = centre[rows].copy()
        for k, (i, j) in enumerate(((0, 1), (2, 3))):
            cand = list(_circle_pair(sub[:, i], sub[:, j], R))
            cand += [sub[:, e] + np.array([0.0, R]) for e in (i, j)]
            cand = np.stack(cand, 1)
            d2 = ((cand[:, :, None, :] - sub[:, None, :, :]) ** 2).sum(-1)
            ok = (d2.max(-1) <= r2) & np.isfinite(cand[..., 0] + cand[..., 1])
            rel = cand - sub_mid[:, None, k]
            ok &= rel[..., 0] * sub_n[:, None, k, 0] + rel[..., 1] * sub_n[:, None, k, 1] < 0
            score = np.where(ok, cand[..., 1], -np.inf)
            kbest = np.argmax(score, axis=1)
            h_k = score[np.arange(len(rows)), kbest]
            better = h_k > best_one
            one = np.where(better[:, None], cand[np.arange(len(rows)), kbest], one)
            best_one = np.maximum(best_one, h_k)
        centre[rows] = one
        missing[rows] = ~np.isfinite(best_one)
    if np.any(missing):
        centre[missing] = edges[missing].mean(axis=1)
    return centre, missing


def _extent_y(out, mech):
    ys = np.concatenate(
        [
            out["track"][..., 0].reshape(len(out["com"]), -1),
            out["arms"][..., 0].reshape(len(out["com"]), -1),
        ],
        1,
    )
    r = max(mech.ring_radius, mech.body_radius)
    return np.minimum(ys.min(1), -r), np.maximum(ys.max(1), r)


def _extent_z(out, mech):
    zs = np.concatenate(
        [
            out["track"][..., 1].reshape(len(out["com"]), -1),
            out["arms"][..., 1].reshape(len(out["com"]), -1),
        ],
        1,
    )
    r = max(mech.ring_radius, mech.body_radius)
    return np.minimum(zs.min(1), -r), np.maximum(zs.max(1), r)


def _balance(edges: np.ndarray) -> np.ndarray:
    """Sideways shift y (N,) that gives both tracks the same farthest-edge distance from the
    pipe axis: for the edges a (left) and b (right) that are the farthest of their tracks,
    (a_y + y)² + a_z² = (b_y + y)² + b_z², a linear equation in y; the pair whose edges are
    indeed the farthest at that y is taken."""
    best = np.full(len(edges), np.inf)
    y_out = np.zeros(len(edges))
    for i in (0, 1):
        for j in (2, 3):
            a, b = edges[:, i], edges[:, j]
            den = 2.0 * (a[:, 0] - b[:, 0])
            with np.errstate(invalid="ignore", divide="ignore"):
                y = ((b**2).sum(-1) - (a**2).sum(-1)) / den
            y = np.where(np.isfinite(y), y, 0.0)
            e = edges + np.stack([y, np.zeros_like(y)], -1)[:, None, :]
            r = np.hypot(e[..., 0], e[..., 1])
            err = np.abs(r[:, :2].max(1) - r[:, 2:].max(1))
            better = err < best
            best = np.where(better, err, best)
            y_out = np.where(better, y, y_out)
    return y_out


def _placement(mech: Mechanism, out, pipe: Pipe, mode: str):
    """Roll ψ and translation t (N, 2) of the body frame in the pipe cross-section."""
    edges = out["track"][:, :, :2, :].reshape(-1, 4, 2)
    n = len(edges)
    psi = np.zeros(n)
    t = np.zeros((n, 2))
    no_settle = np.zeros(n, dtype=bool)
    hw, hh = pipe.half_extents
    if mode == "resting":
        if pipe.shape == "circular":
            centre, no_settle = _settle_circle(edges, out["normal"], hw)
            v = out["com"] - centre
            norm = np.linalg.norm(v, axis=-1)
            psi = np.where(norm > 1e-12, -0.5 * math.pi - np.arctan2(v[:, 1], v[:, 0]), 0.0)
            psi = (psi + math.pi) % (2 * math.pi) - math.pi
            t = -_rotate(psi, centre)
        else:
            lo, hi = _extent_y(out, mech)
            t[:, 0] = -0.5 * (lo + hi)
            t[:, 1] = -hh - edges[..., 1].min(1)
    else:
        if pipe.shape == "rectangular":
            t[:, 0] = -0.5 * (edges[..., 0].max(1) + edges[..., 0].min(1))
            lo, hi = _extent_z(out, mech)
            t[:, 1] = -0.5 * (lo + hi)
        else:
            t[:, 1] = -edges[..., 1].mean(1)
            t[:, 0] = _balance(edges + t[:, None, :])
    return psi, t, no_settle


def _point_rect_sd(p, corners):
    """Signed distance from points p (N, 2) to rectangles given by corners (N, M, 4, 2)."""
    c = 0.5 * (corners[..., 0, :] + corners[..., 2, :])
    u = corners[..., 1, :] - corners[..., 0, :]
    v = corners[..., 3, :] - corners[..., 0, :]
    lu, lv = np.hypot(u[..., 0], u[..., 1]), np.hypot(v[..., 0], v[..., 1])
    d = p[:, None, :] - c
    qu = np.abs((d[..., 0] * u[..., 0] + d[..., 1] * u[..., 1]) / lu) - 0.5 * lu
    qv = np.abs((d[..., 0] * v[..., 0] + d[..., 1] * v[..., 1]) / lv) - 0.5 * lv
    outside = np.hypot(np.maximum(qu, 0), np.maximum(qv, 0))
    inside = np.minimum(np.maximum(qu, qv), 0)
    return outside + inside


def _min4(x):
    """Minimum over a last axis of length 4 (explicit: faster than a small-axis reduce)."""
    return np.minimum(np.minimum(x[..., 0], x[..., 1]), np.minimum(x[..., 2], x[..., 3]))


def _max4(x):
    return np.maximum(np.maximum(x[..., 0], x[..., 1]), np.maximum(x[..., 2], x[..., 3]))


def _sat(a, b):
    """Separation of rectangles a, b (N, 4, 2) along the best separating axis (SAT):
    positive = apart (a lower bound of the distance), negative = penetration depth."""
    best = np.full(len(a), -np.inf)
    for rect in (a, b):
        for e in (rect[:, 1] - rect[:, 0], rect[:, 3] - rect[:, 0]):
            ax = e / np.hypot(e[:, 0], e[:, 1])[:, None]
            pa = a[..., 0] * ax[:, None, 0] + a[..., 1] * ax[:, None, 1]
            pb = b[..., 0] * ax[:, None, 0] + b[..., 1] * ax[:, None, 1]
            sep = np.maximum(_min4(pb) - _max4(pa), _min4(pa) - _max4(pb))
            best = np.maximum(best, sep)
    return best


def _signed_angle(a, b):
    """Signed angle from vectors a to b (..., 2)."""
    cross = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    dot = a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]
    return np.arctan2(cross, dot)


def wall_code(pipe: Pipe, direction: np.ndarray) -> np.ndarray:
    """Wall a direction (..., 2) points at, as an index into ``WALLS`` (lower, upper, left,
    right).  Ducts: the dominant axis.  Round pipes: lower/upper within 62° of the bottom/
    top (the resting stances of :mod:`.autofit` go up to 60°), left/right within 28° of the
    horizontal."""
    y, z = direction[..., 0], direction[..., 1]
    k = 1.0 if pipe.shape == "rectangular" else math.tan(math.radians(28.0))
    vertical = np.abs(z) >= k * np.abs(y)
    return np.where(vertical, np.where(z < 0, 0, 1), np.where(y > 0, 2, 3))


def _circle_far_point(pipe: Pipe, c: np.ndarray) -> np.ndarray:
    """A point beyond ``c`` towards the wall nearest to a circle centred at ``c`` (for
    naming the wall a ring or the body hits)."""
    if pipe.shape == "circular":
        r = np.hypot(c[:, 0], c[:, 1])
        u = np.where(r[:, None] > 1e-12, c / np.maximum(r, 1e-300)[:, None], [0.0, 1.0])
        return c + u
    hw, hh = pipe.half_extents
    side = (hw - np.abs(c[:, 0])) < (hh - np.abs(c[:, 1]))
    out = c.copy()
    out[:, 0] += np.where(side, np.where(c[:, 0] >= 0, 1.0, -1.0), 0.0)
    out[:, 1] += np.where(side, 0.0, np.where(c[:, 1] >= 0, 1.0, -1.0))
    return out


def _kernel(mech: Mechanism, q: np.ndarray, pipe: Pipe, mode: str, tol: float, angle_tol: float):
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if q.shape[-1] != 6:
        raise FieldError(
            ("joints",),
            f"joints: expected rows of 6 values ({', '.join(JOINT_NAMES)}), got {q.shape}",
        )
    n = len(q)
    out = _outlines(mech, q)
    psi, t, no_settle = _placement(mech, out, pipe, mode)
    track = _apply(psi, t, out["track"])  # (N, 2, 4, 2)
    arms = _apply(psi, t, out["arms"])  # (N, 4, 4, 2)
    normal = _rotate(psi, out["normal"])  # (N, 2, 2)
    com = _apply(psi, t, out["com"])
    axis = t  # body axis in the pipe

    # --- wall clearances
    c_axis = point_clearance(pipe, axis)
    part_cl = np.empty((n, len(PART_NAMES)))
    part_worst = np.zeros((n, len(PART_NAMES)), dtype=int)  # corner index
    part_cl[:, 0] = c_axis - mech.body_radius
    part_cl[:, 1:5] = (c_axis - mech.ring_radius)[:, None]
    arm_cl = point_clearance(pipe, arms)  # (N, 4, 4)
    part_cl[:, 5:9] = _min4(arm_cl)
    part_worst[:, 5:9] = arm_cl.argmin(-1)
    top_cl = point_clearance(pipe, track[:, :, 2:, :])  # (N, 2, 2)
    part_cl[:, 9:11] = np.minimum(top_cl[..., 0], top_cl[..., 1])
    part_worst[:, 9:11] = 2 + (top_cl[..., 1] < top_cl[..., 0])
    worst_pts = np.empty((n, len(PART_NAMES), 2))
    worst_pts[:, :5] = _circle_far_point(pipe, axis)[:, None, :]
    worst_pts[:, 5:9] = np.take_along_axis(arms, part_worst[:, 5:9, None, None], 2)[:, :, 0]
    worst_pts[:, 9:11] = np.take_along_axis(track, part_worst[:, 9:11, None, None], 2)[:, :, 0]

    # --- tracks
    edges = track[:, :, :2, :]  # (N, 2, 2 edges, 2)
    mid = 0.5 * (edges[:, :, 0] + edges[:, :, 1])
    code = wall_code(pipe, normal)
    if pipe.shape == "circular":
        R = pipe.diameter / 2
        edge_cl = R - np.hypot(edges[..., 0], edges[..., 1])
        gap = np.minimum(edge_cl[..., 0], edge_cl[..., 1])
        with np.errstate(invalid="ignore", divide="ignore"):
            radial = mid / np.hypot(mid[..., 0], mid[..., 1])[..., None]
        angle = _signed_angle(radial, normal)
    else:
        hw, hh = pipe.half_extents
        wall_n = np.array([[0.0, -1.0], [0.0, 1.0], [1.0, 0.0], [-1.0, 0.0]])[code]
        limit = np.where(code < 2, hh, hw)
        along = edges[..., 0] * wall_n[:, :, None, 0] + edges[..., 1] * wall_n[:, :, None, 1]
        edge_cl = limit[..., None] - along
        gap = np.minimum(edge_cl[..., 0], edge_cl[..., 1])
        angle = _signed_angle(wall_n, normal)
    angle = np.nan_to_num(angle, nan=math.pi)
    in_contact = (np.abs(gap) <= tol) & (np.abs(angle) <= angle_tol)

    # --- self clearances (frame independent; computed in the pipe frame)
    self_cl = np.empty((n, len(SELF_NAMES)))
    self_cl[:, 0] = _sat(track[:, 0], track[:, 1])
    self_cl[:, 1:3] = _point_rect_sd(axis, track) - mech.body_radius
    self_cl[:, 3:7] = _point_rect_sd(axis, arms) - mech.body_radius

    valid = joints_within_limits(mech, q)
    clearance = _part_verdicts(part_cl, self_cl, gap, tol)
    min_cl = clearance.min(1)
    interference = min_cl < -EPS
    both = in_contact[:, 0] & in_contact[:, 1]
    fits = valid & ~interference & both
    if mode == "resting":  # both running surfaces face the lower half, CoM between them
        lo = np.minimum(mid[:, 0, 0], mid[:, 1, 0])
        hi = np.maximum(mid[:, 0, 0], mid[:, 1, 0])
        down = (normal[:, 0, 1] < 0) & (normal[:, 1, 1] < 0)
        if pipe.shape == "rectangular":
            down &= np.all(code == 0, axis=1)
        stable = both & down & (com[:, 0] > lo) & (com[:, 0] < hi)
    else:
        opposite = (normal[:, 0] * normal[:, 1]).sum(-1) < -math.cos(2 * angle_tol)
        stable = both & opposite & (code[:, 0] != code[:, 1])
    return {
        "fits": fits,
        "valid": valid,
        "interference": interference,
        "stable": stable,
        "min_clearance": min_cl,
        "clearance": clearance,
        "part_clearance": part_cl,
        "part_worst": part_worst,
        "part_worst_point": worst_pts,
        "self_clearance": self_cl,
        "track_gap": gap,
        "track_angle_error": angle,
        "track_wall": code,
        "track_in_contact": in_contact,
        "track_edges": edges,
        "track_edge_clearance": edge_cl,
        "track_normal": normal,
        "com": com,
        "body_pose": np.stack([t[:, 0], t[:, 1], psi], -1),
        "no_settle": no_settle,
    }


def _beyond_treads(gap, tol):
    """How far (≤ 0) each running surface is beyond the treads' allowance (m), +inf where it
    is not: a running surface at the wall is the intended contact, not a clearance."""
    over = gap + tol
    return np.where(over < -EPS, over, np.inf)


def _part_verdicts(part_cl, self_cl, gap, tol):
    """The one list the verdict comes from, per part (N, P): the smallest of its clearance
    to the wall, of every self-clearance pair it is in and (tracks) of its running surface
    beyond the treads' allowance.  A part interferes where it is < −EPS; the fit's smallest
    clearance is its minimum."""
    clearance = part_cl.copy()
    for k, (a, b) in enumerate(SELF_PARTS):
        np.minimum(clearance[:, a], self_cl[:, k], out=clearance[:, a])
        np.minimum(clearance[:, b], self_cl[:, k], out=clearance[:, b])
    np.minimum(clearance[:, _TRACKS], _beyond_treads(gap, tol), out=clearance[:, _TRACKS])
    return clearance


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
        """JSON-ready dict (the REST response of ``/api/tracked/fit``)."""
        return {
            "fits": self.fits,
            "min_clearance": self.min_clearance,
            "parts": [{"name": p.name, "clearance": p.clearance} for p in self.parts],
            "tracks": [
                {
                    "side": t.side,
                    "gap": t.gap,
                    "angle_error": t.angle_error,
                    "wall": t.wall,
                    "in_contact": t.in_contact,
                }
                for t in self.tracks
            ],
            "reasons": list(self.reasons),
            "stable": self.stable,
            "mode": self.mode,
            "self_clearance": [
                {"name": p.name, "clearance": p.clearance} for p in self.self_clearance
            ],
            "verdicts": [
                {
                    "name": v.name,
                    "clearance": v.clearance,
                    "against": v.against,
                    "interferes": v.interferes,
                }
                for v in self.verdicts
            ],
            "cause": self.cause,
            "headline": self.headline,
            "contact_points": [{"side": s, "point": list(p)} for s, p in self.contact_points],
            "body_transform": self.body_transform.tolist(),
            "centre_of_mass": list(self.centre_of_mass),
        }


def _mm(x: float) -> str:
    return f"{x * 1e3:.1f} mm" if abs(x) >= 1e-4 else f"{x * 1e3:.2f} mm"


def _wall_word(pipe: Pipe, yz) -> str:
    """Wall nearest to a point beyond it."""
    yz = np.asarray(yz, dtype=float)
    if pipe.shape == "rectangular":
        hw, hh = pipe.half_extents
        yz = yz / np.array([hw, hh])
    return WALLS[int(wall_code(pipe, yz))] + " wall"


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
    r = _kernel(mech, q[None, :], pipe, m, tol, angle_tol)
    return _result(mech, pipe, m, r, tol, angle_tol)


_TREADS = "the treads' allowance"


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
            reason = f"{_label(name)}{where} {_mm(-c)} beyond the {wall}"
        items.append(((name,), c, f"the {wall}", reason))
    for k, name in enumerate(SELF_NAMES):
        c = float(r["self_clearance"][row, k])
        a, b = name.split("/")
        reason = f"{_label(a)} overlaps the {_label(b)} by {_mm(-c)}" if c < -EPS else None
        items.append(((a, b), c, "", reason))
    over = _beyond_treads(r["track_gap"][row], tol)
    for k, side in enumerate(SIDES):
        if np.isfinite(over[k]):
            gap = float(r["track_gap"][row, k])
            wall = WALLS[int(r["track_wall"][row, k])]
            reason = (
                f"{side} track running surface {_mm(-gap)} beyond the {wall} wall, "
                f"{_mm(-float(over[k]))} more than the treads allow ({_mm(tol)})"
            )
            items.append(((f"{side}_track",), float(over[k]), _TREADS, reason))
    return items


def _verdicts(items) -> list[PartVerdict]:
    """Per part, the least of the items it is in (the kernel's ``clearance`` column)."""
    out = []
    for name in PART_NAMES:
        mine = [(c, parts, against) for parts, c, against, _ in items if name in parts]
        c, parts, against = min(mine, key=lambda m: m[0])
        if len(parts) == 2:
            against = "the " + _label(parts[1] if parts[0] == name else parts[0])
        out.append(PartVerdict(name, c, against, c < -EPS))
    return out


def _smallest(items) -> str:
    """Where the smallest clearance of all the items is, in words."""
    parts, c, against, _ = min(items, key=lambda item: item[1])
    if len(parts) == 2:
        where = f"between the {_label(parts[0])} and the {_label(parts[1])}"
    elif against == _TREADS:
        where = f"{_label(parts[0])} running surface beyond the treads"
    else:
        where = f"{_label(parts[0])} to {against}"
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
