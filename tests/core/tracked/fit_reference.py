"""The fit checker's kernel as it was before it was vectorized over structure-of-arrays
closed forms: corner by corner, the outlines as (N, parts, 4, 2) arrays.  The tests compare
the production kernel with it over random configurations (same placement, clearances,
contacts and verdict to rounding)."""

# ruff: noqa: E501

from __future__ import annotations

import math

import numpy as np

from app.core.tracked.fit_kernel import EPS, PART_NAMES, SELF_NAMES, part_verdicts
from app.core.tracked.mechanism import (
    JOINT_NAMES,
    SIDES,
    Mechanism,
    joints_within_limits,
    solve_loop,
)
from app.core.tracked.pipes import Pipe, point_clearance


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


def reference_kernel(
    mech: Mechanism, q: np.ndarray, pipe: Pipe, mode: str, tol: float, angle_tol: float
):
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if q.shape[-1] != 6:
        raise ValueError(
            f"joints: expected rows of 6 values ({', '.join(JOINT_NAMES)}), got {q.shape}"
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
    clearance = part_verdicts(part_cl.T, self_cl.T, gap.T, tol).T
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
