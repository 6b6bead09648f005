"""Elbow passage: can the robot pass a 90° elbow (paper section 6)?

The robot keeps the cross-sectional pose it has in the straight pipe (offset and roll of
the body axis, :func:`~.fit.check_fit`) and is moved along the elbow's centreline.  Like a
vehicle on a curved road it spans the curve: at each sample its axis is the chord between
the centreline points at ± half a track length from the body centre (arc length s), the
cross-section axes are the centreline's at s made orthogonal to that chord.  Every part is
represented by points on its surface (at most 15 mm apart, :func:`~.geometry.part_surface_points`)
which are checked against the elbow wall in 3D (:func:`~.pipes.elbow_clearance`).

* Running surfaces.  A straight track cannot follow a curved wall: its ends (outer wall) or
  its middle (inner wall) would go beyond it.  A *resting* robot rides up on its tracks:
  at each sample it is moved in the cross-section (sideways and up) to the lowest pose in
  which no point of a track's outer half (belt and rollers) is beyond the wall, found
  within the section (:func:`_settle_shift`, repeated until the shift changes < 1 µm: far
  along the body the section is rotated).  Where no such pose exists (the tracks span more
  than the section) the tracks are centred in it instead and the description says so; the
  worst clearance is then their least penetration, bounded by the section.  Points behind
  the bend centre belong to the nearer run (:func:`.pipes.elbow_local`).  A *pressing* robot keeps its
  joints; its running surfaces may be pushed ``tol`` beyond the wall (tread compliance, as
  in the fit check).
* ``joints=None`` re-runs auto-fit along the way: resting - at each sample the best of
  four stances of the auto-fit family (the widest that fits the straight pipe and
  narrower ones); pressing - each track is retracted (ρ reduced) by its running
  surface's excess, down to the mechanism's smallest extension.
* Result: ``worst_clearance`` = the smallest clearance of any part point that is not a
  running surface; if a running surface goes further beyond the wall than allowed, that
  excess (negative) instead.  ``passes`` = worst_clearance ≥ −1e-7 m at every sample.
  The worst sample is refined by a golden-section search on the arc position.
* ``min_bend_radius`` - bisection (0.1 mm, ≤ 24 steps) on the bend radius between half the
  section and 20 m; None if the robot does not pass even a 20 m bend.

Transitions between stances (in the adaptive mode) are not checked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .autofit import (
    MAX_WALL_ANGLE,
    _best_free,
    _stance_range,
    autofit,
    pose_family,
    search_resting,
)
from .fit import ANGLE_TOL, EPS, GAP_TOL, check_fit_batch, resolve_mode, wall_code
from .geometry import part_surface_points, transform_points
from .mechanism import Joints, Mechanism, check_joints, robot_parts
from .pipes import (
    WALLS,
    Elbow,
    Pipe,
    elbow_centreline,
    elbow_local,
    half_in_plane,
    pipe_frame,
    point_clearance,
)

__all__ = ["ElbowResult", "elbow_passage", "elbow_pose"]

MAX_SAMPLES = 201
MAX_BEND_RADIUS = 20.0
_SPACING = 0.015
_N_STANCES = 4
_SETTLE_ITERATIONS = 8
_HULL_DIRECTIONS = 64
_SETTLE_TOL = 1e-6  # m, the settling iteration stops when the shift changes less


@dataclass(frozen=True)
class ElbowResult:
    """``where``: ``{"description", "part", "arc_position" (m of the body centre along the
    centreline from the start of the arc), "angle" (rad turned at that point, 0…π/2),
    "fraction" (0 before … 1 after the arc), "wall"}``; ``worst_transform``: 4×4 world
    pose of the body at the worst sample (for the viewer)."""

    passes: bool
    worst_clearance: float
    where: dict
    min_bend_radius: float | None
    adaptive: bool
    message: str
    worst_transform: np.ndarray = field(default_factory=lambda: np.eye(4))
    joints: Joints | None = None

    def to_dict(self) -> dict:
        """JSON-ready dict: the typed :class:`~app.core.tracked.reports.ElbowReport` dumped."""
        from .reports import ElbowReport

        return ElbowReport.model_validate(self).model_dump(mode="json")


@dataclass(frozen=True)
class _Robot:
    """Sample points of one configuration in the body frame."""

    points: np.ndarray  # (K, 3)
    part: np.ndarray  # (K,) index into names
    running: np.ndarray  # (K,) bool: outer half of a track
    contact: np.ndarray  # (K,) bool: running points on the track's side edges
    side: np.ndarray  # (K,) 0 left, 1 right, -1 other
    normals: np.ndarray  # (2, 3) outward track normals (body frame)
    names: tuple[str, ...]
    labels: tuple[str, ...]
    pose: np.ndarray  # (3,) y, z, roll of the body axis in the straight pipe
    q: np.ndarray  # (6,)


def _robot(mech: Mechanism, q: np.ndarray, pose: np.ndarray) -> _Robot:
    parts = robot_parts(mech, q)
    pts, idx, run, side, edge = [], [], [], [], []
    normals = np.zeros((2, 3))
    for i, p in enumerate(parts):
        local = part_surface_points(p, _SPACING)
        world = transform_points(p.transform, local)
        pts.append(world)
        idx.append(np.full(len(local), i))
        s = 0 if p.link == "left_track" else 1 if p.link == "right_track" else -1
        side.append(np.full(len(local), s))
        if s >= 0:
            track = next(pp for pp in parts if pp.name == p.link)
            n = -track.transform[:3, 2]  # outward normal = −z of the track box
            normals[s] = n
            r = (world - track.transform[:3, 3]) @ n > 1e-9
            run.append(r)
            lateral = (world - track.transform[:3, 3]) @ track.transform[:3, 1]
            edge.append(r & (np.abs(lateral) >= mech.track_width / 2 - 1e-9))
        else:
            run.append(np.zeros(len(local), dtype=bool))
            edge.append(np.zeros(len(local), dtype=bool))
    return _Robot(
        np.concatenate(pts),
        np.concatenate(idx),
        np.concatenate(run),
        np.concatenate(edge),
        np.concatenate(side),
        normals,
        tuple(p.name for p in parts),
        tuple(p.label for p in parts),
        np.asarray(pose, dtype=float),
        np.asarray(q, dtype=float),
    )


def elbow_pose(s, pose, bend_radius: float, plane: str, half_span: float = 0.085):
    """4×4 poses (…, 4, 4) of the body frame in the incoming pipe frame: the body centre at
    arc position ``s``, the axis along the chord of the centreline between ``s ± half_span``
    and the cross-sectional pose ``(y, z, roll)`` (module docstring)."""
    s = np.asarray(s, dtype=float)
    pa = elbow_centreline(s - half_span, bend_radius, plane)[0]
    pb = elbow_centreline(s + half_span, bend_radius, plane)[0]
    _, _, left, up = elbow_centreline(s, bend_radius, plane)
    t = pb - pa
    t = t / np.linalg.norm(t, axis=-1, keepdims=True)
    up = up - (up * t).sum(-1, keepdims=True) * t
    up = up / np.linalg.norm(up, axis=-1, keepdims=True)
    left = np.cross(up, t)
    y, z, psi = pose
    c, sn = math.cos(psi), math.sin(psi)
    ey = c * left + sn * up
    ez = -sn * left + c * up
    T = np.zeros(s.shape + (4, 4))
    T[..., :3, 0], T[..., :3, 1], T[..., :3, 2] = t, ey, ez
    T[..., :3, 3] = 0.5 * (pa + pb) + y * left + z * up
    T[..., 3, 3] = 1.0
    return T


def _stack(robots: list[_Robot]):
    """Points of all candidate robots stacked (R, K, 3); they share the part layout."""
    return np.stack([r.points for r in robots]), np.stack([r.pose for r in robots])


def _golden_min(f, a: np.ndarray, b: np.ndarray, steps: int) -> np.ndarray:
    """Minimiser (…,) of a convex function f on [a, b] (elementwise) by golden section."""
    g = (math.sqrt(5) - 1) / 2
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(steps):
        left = fc < fd
        b, a = np.where(left, d, b), np.where(left, a, c)
        c_new = np.where(left, b - g * (b - a), d)
        d_new = np.where(left, c, a + g * (b - a))
        fx = f(np.where(left, c_new, d_new))
        fc, fd = np.where(left, fx, fd), np.where(left, fc, fx)
        c, d = c_new, d_new
    return 0.5 * (a + b)


def _settle_shift(pipe: Pipe, yl: np.ndarray, zl: np.ndarray):
    """Translation (dy, dz) (…,) of the cross-section that puts the track points (…, K) at
    the lowest position with none beyond the wall, free to move sideways, and whether such
    a pose exists (…,) bool.

    Round pipes: the shift must lie in every disc of radius R about −(y_k, z_k), so
    |y_k + dy| ≤ R: dy ∈ [−R − min y, R − max y] (empty: the points span more than the
    diameter).  There the lowest lift, max_k(−√(R² − (y_k + dy)²) − z_k), is convex in dy
    (golden-section search, 30 steps); the pose exists if no point is then above the upper
    arc, z_k + dz ≤ √(R² − (y_k + dy)²).  Ducts: the floor, dy clipped into
    [−hw − min y, hw − max y].  Where no pose exists the points are centred in the section
    instead - the centre of their smallest enclosing circle (round; nested golden-section
    searches) or box (duct) - so the worst penetration is the least possible one, bounded by
    the points' own extent, not an arbitrary lift."""
    hw, hh = pipe.half_extents
    if yl.shape[-1] == 0:
        z = np.zeros(yl.shape[:-1])
        return z, z, np.ones(yl.shape[:-1], dtype=bool)
    ymin, ymax = yl.min(-1), yl.max(-1)
    zmin, zmax = zl.min(-1), zl.max(-1)
    if pipe.shape == "rectangular":
        dz = -hh - zmin
        lo, hi = -hw - ymin, hw - ymax
        ok = (lo <= hi) & (zmax - zmin <= 2 * hh)
        dy = np.where(lo <= hi, np.clip(0.0, lo, hi), -0.5 * (ymin + ymax))
        dz = np.where(zmax - zmin <= 2 * hh, dz, -0.5 * (zmin + zmax))
        return dy, dz, ok
    R = pipe.diameter / 2
    lo, hi = -R - ymin, R - ymax
    span = lo <= hi
    lo_s = np.where(span, lo, 0.0)
    hi_s = np.where(span, hi, 0.0)

    def half_chord(dy):
        return np.sqrt(np.maximum(R**2 - (yl + dy[..., None]) ** 2, 0.0))

    def need(dy):  # + tie-break: the smallest shift
        return (-half_chord(dy) - zl).max(-1) + 1e-3 * np.abs(dy)

    dy = _golden_min(need, lo_s, hi_s, 30)
    h = half_chord(dy)
    dz = (-h - zl).max(-1)
    ok = span & ((zl + dz[..., None] - h).max(-1) <= 1e-9)
    if not ok.all():
        bad = ~ok
        # the enclosing circle of the points' extremes in 64 directions (the support points
        # of the hull; the radius is at most ρ(1/cos(π/64) − 1) < 0.1 % short of the exact)
        a = np.linspace(0.0, 2 * math.pi, _HULL_DIRECTIONS, endpoint=False)
        proj = yl[bad][..., None] * np.cos(a) + zl[bad][..., None] * np.sin(a)
        far = proj.argmax(-2)  # (B, directions)
        y = np.take_along_axis(yl[bad], far, -1)
        z = np.take_along_axis(zl[bad], far, -1)

        def radius_at(cy):  # smallest enclosing radius about (−cy, ·): inner search on dz
            def r2(cz):
                return ((y + cy[..., None]) ** 2 + (z + cz[..., None]) ** 2).max(-1)

            cz = _golden_min(r2, -z.max(-1), -z.min(-1), 22)
            return r2(cz), cz

        cy = _golden_min(lambda c: radius_at(c)[0], -y.max(-1), -y.min(-1), 22)
        dy, dz = dy.copy(), dz.copy()
        dy[bad], dz[bad] = cy, radius_at(cy)[1]
    return dy, dz, ok


def _evaluate(
    robots,
    pipe: Pipe,
    Rb: float,
    plane: str,
    s: np.ndarray,
    mode: str,
    tol: float,
    retract,
    half_span: float,
):
    """Margins (R, N) of the candidate robots at the samples s, the worst point (R, N), the
    settling shift (R, N, 2), the local coordinates (R, N, K) of all points and whether a
    resting pose with no running point beyond the wall exists (R, N)."""
    pts, poses = _stack(robots)
    T = np.stack([elbow_pose(s, pose, Rb, plane, half_span) for pose in poses])  # (R, N, 4, 4)
    P = transform_points(T, pts[:, None, :, :])  # (R, N, K, 3)
    run, side = robots[0].running, robots[0].side
    _, _, left, up = elbow_centreline(s, Rb, plane)  # cross-section axes at the body centre
    shift = np.zeros(T.shape[:2] + (2,))
    rests = np.ones(T.shape[:2], dtype=bool)

    def move(d):
        nonlocal P
        P = (
            P
            + d[..., 0, None, None] * left[None, :, None, :]
            + d[..., 1, None, None] * up[None, :, None, :]
        )

    if mode == "resting" and run.any():
        # the shift is along the cross-section axes at the body centre; points far along
        # the body see a rotated section, so repeat until the shift settles (fixed point)
        for _ in range(_SETTLE_ITERATIONS):
            yl, zl, _ = elbow_local(P[:, :, run], Rb, plane)
            dy, dz, rests = _settle_shift(pipe, yl, zl)
            d = np.stack([dy, dz], -1)
            shift += d
            move(d)
            # converged: resting poses to 1 µm, centred ones (searched to ~10 µm) to 0.1 mm
            if np.all(np.abs(d).max(-1) < np.where(rests, _SETTLE_TOL, 1e-4)):
                break
    yl, zl, _ = elbow_local(P, Rb, plane)
    cl = point_clearance(pipe, np.stack([yl, zl], -1))  # (R, N, K)
    if mode == "pressing" and run.any():
        for _ in range(2):  # the robot centres itself between the walls it presses
            ex = [np.maximum(-cl[..., run & (side == k)].min(-1), 0.0) for k in range(2)]
            d = np.stack([0.5 * (ex[1] - ex[0]), np.zeros_like(ex[0])], -1)
            shift += d
            move(d)
            yl, zl, _ = elbow_local(P, Rb, plane)
            cl = point_clearance(pipe, np.stack([yl, zl], -1))
        if retract is not None:
            for k in range(2):
                excess = np.maximum(-cl[..., run & (side == k)].min(-1), 0.0)
                dk = np.minimum(excess, np.asarray(retract)[:, None])
                n_w = np.einsum(
                    "rnij,rj->rni", T[..., :3, :3], np.stack([r.normals[k] for r in robots])
                )
                P[:, :, side == k] -= dk[..., None, None] * n_w[:, :, None, :]
            yl, zl, _ = elbow_local(P, Rb, plane)
            cl = point_clearance(pipe, np.stack([yl, zl], -1))
    other = np.where(run, np.inf, cl)
    running = np.where(run, cl + tol, np.inf)
    m_other = other.min(-1)
    m_run = running.min(-1)
    m_run = np.where(m_run < 0, m_run, np.inf)  # counts only beyond the tread allowance
    worst = np.where(m_other <= m_run, other.argmin(-1), running.argmin(-1))
    return np.minimum(m_other, m_run), worst, shift, (yl, zl), rests


def _half_span(mech: Mechanism) -> float:
    return mech.track_length / 2


class _Passage:
    """Evaluations of one robot set in one elbow (bounded number of samples)."""

    def __init__(self, mech, robots, pipe, plane, mode, tol, retract, n):
        self.robots, self.pipe, self.plane, self.mode = robots, pipe, plane, mode
        self.tol, self.retract, self.n = tol, retract, n
        self.half_span = _half_span(mech)
        self.reach = float(np.abs(robots[0].points[:, 0]).max()) + 0.01

    def margins(self, Rb: float, s: np.ndarray):
        m, w, lift, loc, rests = _evaluate(
            self.robots,
            self.pipe,
            Rb,
            self.plane,
            s,
            self.mode,
            self.tol,
            self.retract,
            self.half_span,
        )
        return m.max(0), m, w, lift, loc, rests  # the best candidate at every sample

    def samples(self, Rb: float, n: int | None = None) -> np.ndarray:
        arc = Rb * math.pi / 2
        return np.linspace(-self.reach, arc + self.reach, n or self.n)

    def worst(self, Rb: float, refine: bool = True):
        """(margin, s) of the worst sample, refined by a golden-section search."""
        s = self.samples(Rb)
        best = self.margins(Rb, s)[0]
        i = int(np.argmin(best))
        if not refine:
            return float(best[i]), float(s[i])
        a, b = s[max(i - 1, 0)], s[min(i + 1, len(s) - 1)]
        g = (math.sqrt(5) - 1) / 2
        xs = np.array([b - g * (b - a), a + g * (b - a)])
        fs = self.margins(Rb, xs)[0]
        for _ in range(10):
            if fs[0] < fs[1]:
                b = xs[1]
                xs = np.array([b - g * (b - a), xs[0]])
                fs = np.array([self.margins(Rb, xs[:1])[0][0], fs[0]])
            else:
                a = xs[0]
                xs = np.array([xs[1], a + g * (b - a)])
                fs = np.array([fs[1], self.margins(Rb, xs[1:])[0][0]])
        k = int(np.argmin(fs))
        if fs[k] < best[i]:
            return float(fs[k]), float(xs[k])
        return float(best[i]), float(s[i])

    def passes(self, Rb: float) -> bool:
        s = self.samples(Rb)
        best = self.margins(Rb, s)[0]
        if best.min() < -EPS:
            return False
        if best.min() > 2e-3:  # far from touching: no refinement needed
            return True
        return self.worst(Rb)[0] >= -EPS

    def describe(self, Rb: float, s_w: float, margin: float) -> dict:
        best, m, w, lift, (yl, zl), rests = self.margins(Rb, np.array([s_w]))
        k = int(np.argmax(m[:, 0]))
        i = int(w[k, 0])
        rb = self.robots[k]
        label = rb.labels[rb.part[i]] + (" running surface" if rb.running[i] else "")
        wall = WALLS[int(wall_code(self.pipe, np.array([yl[k, 0, i], zl[k, 0, i]])))]
        arc = Rb * math.pi / 2
        angle = min(max(s_w / Rb, 0.0), math.pi / 2)
        if s_w < 0:
            at = f"{-s_w * 1e3:.0f} mm before the bend"
        elif s_w > arc:
            at = f"{(s_w - arc) * 1e3:.0f} mm after the bend"
        else:
            at = f"{100 * s_w / arc:.0f}% through the bend ({math.degrees(angle):.0f}°)"
        verb = "clears the" if margin >= 0 else "is beyond the"
        desc = f"{label} {verb} {wall} wall by {abs(margin) * 1e3:.1f} mm, body centre {at}"
        dy, dz = lift[k, 0]
        if self.mode == "resting" and not rests[k, 0]:
            desc += (
                " (no pose rests on its tracks within the section here; centred in it,"
                f" {dz * 1e3:+.1f} mm up, {dy * 1e3:+.1f} mm left)"
            )
        elif self.mode == "resting" and math.hypot(dy, dz) > 1e-4:
            desc += f" (settled on its tracks {dz * 1e3:+.1f} mm up, {dy * 1e3:+.1f} mm left)"
        elif self.mode == "pressing" and abs(dy) > 1e-4:
            desc += f" (centred {dy * 1e3:+.1f} mm left between the walls)"
        return {
            "description": desc,
            "part": rb.names[rb.part[i]],
            "arc_position": float(s_w),
            "angle": float(angle),
            "fraction": float(min(max(s_w / arc, 0.0), 1.0)),
            "wall": wall,
            "stance": k,
        }


def _setup(mech: Mechanism, joints, pipe: Pipe, mode: str):
    """Candidate robots (sample points, straight-pipe pose) and the retraction allowances."""
    if joints is not None:
        q = joints.as_array() if isinstance(joints, Joints) else np.asarray(joints, dtype=float)
        check_joints(mech, q)
        res = check_fit_batch(mech, q[None], pipe, mode=mode)
        return [_robot(mech, q, res["body_pose"][0])], None, res
    fit = autofit(mech, pipe, mode=mode)
    if fit.joints is None:
        return [], None, fit
    if mode == "pressing":
        q = fit.joints.as_array()
        res = check_fit_batch(mech, q[None], pipe, mode=mode)
        rho = float(mech.rho_from_half_spread(0.5 * (q[0] - q[1])))
        allow = max(rho - mech.rho_range[0], 0.0)
        return [_robot(mech, q, res["body_pose"][0])], [allow], res
    found = search_resting(
        mech, pipe, margin=0.0, tol=GAP_TOL, angle_tol=ANGLE_TOL, max_wall_angle=MAX_WALL_ANGLE
    )
    robots = []
    if found is not None:
        # the widest stance (verified) and narrower ones of the family that the check confirms
        a, _ = _stance_range(mech, pipe, MAX_WALL_ANGLE)
        narrower = np.linspace(found[0], a, _N_STANCES + 3)[1:]
        sl, free, _, _ = _best_free(mech, pipe, "resting", narrower, 16, GAP_TOL, ANGLE_TOL)
        stances = np.concatenate([[found[0]], narrower[sl >= 0]])
        frees = np.concatenate([[found[1]], free[sl >= 0]])
        qs = pose_family(mech, pipe, "resting", stances, frees)
        res = check_fit_batch(mech, qs, pipe, mode=mode)
        keep = np.nonzero(res["fits"])[0][:_N_STANCES]
        robots = [_robot(mech, qs[k], res["body_pose"][k]) for k in keep]
    if not robots:
        q = fit.joints.as_array()
        res = check_fit_batch(mech, q[None], pipe, mode=mode)
        robots = [_robot(mech, q, res["body_pose"][0])]
    return robots, None, res


def elbow_passage(
    mech: Mechanism,
    joints: Joints | None,
    pipe: Pipe,
    bend_radius: float,
    plane: str = "horizontal",
    *,
    samples: int = 33,
    tol: float = GAP_TOL,
    mode: str | None = None,
    find_min: bool = True,
) -> ElbowResult:
    """Elbow passage of the robot (module docstring).  ``joints=None``: auto-fit re-run
    along the way.  Raises ``ValueError`` naming the field for bad input."""
    elbow = Elbow(pipe=pipe, bend_radius=bend_radius, plane=plane)  # validates
    n = int(min(max(int(samples), 5), MAX_SAMPLES))
    m = resolve_mode(pipe, mode)
    robots, retract, straight = _setup(mech, joints, pipe, m)
    adaptive = joints is None
    empty = {"part": "", "arc_position": 0.0, "angle": 0.0, "fraction": 0.0, "wall": ""}
    if not robots:
        msg = "no pose fits the straight pipe: " + straight.message
        return ElbowResult(False, -math.inf, {"description": msg, **empty}, None, adaptive, msg)
    if not adaptive and not bool(straight["fits"][0]):
        msg = "the configuration does not fit the straight pipe (see check_fit)"
        mc = float(straight["min_clearance"][0])
        return ElbowResult(False, mc, {"description": msg, **empty}, None, adaptive, msg)
    run = _Passage(mech, robots, pipe, plane, m, tol, retract, n)
    Rb = elbow.bend_radius
    f_w, s_w = run.worst(Rb)
    where = run.describe(Rb, s_w, f_w)
    passes = f_w >= -EPS
    r_min = _min_radius(run, pipe, plane, Rb, passes) if find_min else None
    k = int(where["stance"])
    T = pipe_frame(pipe) @ elbow_pose(s_w, robots[k].pose, Rb, plane, _half_span(mech))
    msg = ("passes" if passes else "does not pass") + f" the {Rb * 1e3:.0f} mm {plane} elbow"
    if find_min:
        msg += (
            f"; smallest bend radius {r_min * 1e3:.1f} mm"
            if r_min is not None
            else f"; no bend radius up to {MAX_BEND_RADIUS:.0f} m passes"
        )
    return ElbowResult(passes, f_w, where, r_min, adaptive, msg, T, Joints.from_array(robots[k].q))


def _min_radius(run: _Passage, pipe: Pipe, plane: str, Rb: float, passes: bool) -> float | None:
    """Smallest passing bend radius by bisection (0.1 mm, at most 24 steps)."""
    lo = half_in_plane(pipe, plane) * (1 + 1e-6) + 1e-4
    if passes:
        hi = Rb
    else:
        if not run.passes(MAX_BEND_RADIUS):
            return None
        lo, hi = Rb, MAX_BEND_RADIUS
    if run.passes(lo):
        return lo
    for _ in range(24):
        if hi - lo <= 1e-4:
            break
        mid = 0.5 * (lo + hi)
        if run.passes(mid):
            hi = mid
        else:
            lo = mid
    return hi
