"""The fit check's vectorized kernel: N configurations in one pass (method in :mod:`.fit`).

Layout: every quantity is a float64 row over the configurations, stacked per side (2, N) or
per arm (4, N) - structure of arrays, so each numpy call runs over contiguous memory and the
number of calls does not grow with the parts.  The outlines are kept as rectangles (centre,
unit axes, half sizes) instead of corner lists, and the clearances are closed forms of them:

* farthest corner of a rectangle from a point o (round wall): ``|c−o|² + a² + b² +
  2a|(c−o)·u| + 2b|(c−o)·v|`` for half sizes a, b along the unit axes u, v;
* farthest |y| of a rectangle (duct wall): ``|c_y| + a|u_y| + b|v_y|``;
* separation of two rectangles along an axis n (separating-axis test):
  ``|Δc·n| − r_A(n) − r_B(n)``, ``r(n) = a|u·n| + b|v·n|``;
* signed distance of the body axis to a rectangle: ``q_u = |c·u| − a``, ``q_v = |c·v| − b``.

Distances to a round wall are taken in the body frame from the pipe centre (rotation
invariant), so only the few points the result reports (edges, normals, centre of mass, the
worst corners) are turned into the pipe frame.  Sines and cosines of the five-bar come from
those of μ, Δ and θ by the addition formulas (six transcendental calls per side).
"""

from __future__ import annotations

import math

import numpy as np

from .mechanism import Mechanism, joints_within_limits
from .pipes import Pipe, point_clearance

EPS = 1e-7
"""Numerical allowance (m) below which a negative clearance is not an interference."""

SIDES_Y = np.array([[1.0], [-1.0]])  # body-frame y of the mirrored cross-section: y = ±a
PART_NAMES = (
    "body",
    "left_front_ring",
    "left_rear_ring",
    "right_front_ring",
    "right_rear_ring",
    "left_front_arm",
    "left_rear_arm",
    "right_front_arm",
    "right_rear_arm",
    "left_track",
    "right_track",
)
SELF_NAMES = (
    "left_track/right_track",
    "left_track/body",
    "right_track/body",
    "left_front_arm/body",
    "left_rear_arm/body",
    "right_front_arm/body",
    "right_rear_arm/body",
)
SELF_PARTS = tuple(tuple(PART_NAMES.index(n) for n in pair.split("/")) for pair in SELF_NAMES)
"""Per self-clearance pair, the indices into ``PART_NAMES`` of its two parts."""
TRACKS = slice(PART_NAMES.index("left_track"), PART_NAMES.index("right_track") + 1)
ARMS = slice(PART_NAMES.index("left_front_arm"), PART_NAMES.index("right_rear_arm") + 1)
_ARM_SIDE = [0, 0, 1, 1]  # arms: left front, left rear, right front, right rear


def beyond_treads(gap, tol):
    """How far (≤ 0) each running surface is beyond the treads' allowance (m), +inf where it
    is not: a running surface at the wall is the intended contact, not a clearance."""
    over = gap + tol
    return np.where(over < -EPS, over, np.inf)


def part_verdicts(part_cl, self_cl, gap, tol):
    """The one list the verdict comes from, per part (P, N: a row per part): the smallest of
    its clearance to the wall, of every self-clearance pair it is in (``self_cl`` (S, N))
    and (tracks) of its running surface beyond the treads' allowance (``gap`` (2, N)).  A
    part interferes where it is < −EPS; the fit's smallest clearance is its minimum."""
    clearance = part_cl.copy()
    for k, (a, b) in enumerate(SELF_PARTS):
        np.minimum(clearance[a], self_cl[k], out=clearance[a])
        np.minimum(clearance[b], self_cl[k], out=clearance[b])
    np.minimum(clearance[TRACKS], beyond_treads(gap, tol), out=clearance[TRACKS])
    return clearance


class _Rects:
    """Rectangles (K, N): centre (cy, cz), unit axes u = (uy, uz), v = (vy, vz), half sizes
    a along u, b along v (arrays or floats)."""

    __slots__ = ("cy", "cz", "uy", "uz", "vy", "vz", "a", "b")

    def __init__(self, cy, cz, uy, uz, vy, vz, a, b) -> None:
        self.cy, self.cz, self.uy, self.uz = cy, cz, uy, uz
        self.vy, self.vz, self.a, self.b = vy, vz, a, b

    def corner(self, su, sv):
        """Corner with signs (σu, σv) of the axes (arrays of ±1)."""
        au, bv = su * self.a, sv * self.b
        return self.cy + au * self.uy + bv * self.vy, self.cz + au * self.uz + bv * self.vz

    def far_squared(self, oy, oz):
        """Squared distance from the point o to the farthest corner, and that corner's axis
        signs."""
        dy, dz = self.cy - oy, self.cz - oz
        pu = dy * self.uy + dz * self.uz
        pv = dy * self.vy + dz * self.vz
        a, b = self.a, self.b
        far = dy * dy + dz * dz + (a * a + b * b) + 2.0 * (a * np.abs(pu) + b * np.abs(pv))
        return far, _sign(pu), _sign(pv)

    def reach(self, axis: str):
        """Half extent along the body's y or z axis."""
        if axis == "y":
            return self.a * np.abs(self.uy) + self.b * np.abs(self.vy)
        return self.a * np.abs(self.uz) + self.b * np.abs(self.vz)

    def axis_distance(self):
        """Signed distance of the body axis (the origin) to each rectangle."""
        qu = np.abs(self.cy * self.uy + self.cz * self.uz) - self.a
        qv = np.abs(self.cy * self.vy + self.cz * self.vz) - self.b
        outside = np.sqrt(np.maximum(qu, 0.0) ** 2 + np.maximum(qv, 0.0) ** 2)
        return outside + np.minimum(np.maximum(qu, qv), 0.0)


def _sign(x):
    """+1 where x ≥ 0, −1 elsewhere (arithmetic: np.where is slow on random masks)."""
    return (x >= 0) * 2.0 - 1.0


def _pick(mask, a, b):
    """a where mask else b, for finite a and b (arithmetic instead of np.where)."""
    return b + mask * (a - b)


def _corner_index(su, sv):
    """Index of a corner in the order (−,−), (+,−), (+,+), (−,+) of (σu, σv)."""
    up = sv > 0
    return (up * 2 + (su > 0) * (1 - 2 * up) + up).astype(np.intp)


class _Outlines:
    """Cross-section of N configurations in the body frame (y, z): per side (2, N) the
    track (a rectangle; axes t along the running surface, n its outward normal), its two
    running-surface edges, per arm (4, N) a rectangle, and the centre of mass (N,)."""

    def __init__(self, mech: Mechanism, qT: np.ndarray) -> None:
        rp, la = mech.ring_pivot_radius, mech.arm_length
        w, H, hp = mech.track_width, mech.track_height, mech.pivot_height
        phi_f, phi_r, theta = qT[[0, 3]], qT[[1, 4]], qT[[2, 5]]
        mu, delta = 0.5 * (phi_f + phi_r), 0.5 * (phi_f - phi_r)
        sm, cm, sd, cd = np.sin(mu), np.cos(mu), np.sin(delta), np.cos(delta)
        st, ct = np.sin(theta), np.cos(theta)
        h = rp * sd
        root = np.sqrt(np.maximum(la * la - h * h, 0.0))
        rho = rp * cd + root  # |BQ| (solve_loop)
        hyp = np.sqrt(h * h + root * root)
        sb, cb = h / hyp, root / hyp  # β = atan2(h, root)
        smb, cmb = sm * cb - cm * sb, cm * cb + sm * sb  # μ − β
        stau, ctau = smb * ct + cmb * st, cmb * ct - smb * st  # τ = μ − β + θ
        s = SIDES_Y
        self.ny, self.nz = s * stau, -ctau  # n = u(τ) = (sin τ, −cos τ), mirrored
        ty, tz = s * ctau, stau
        qy, qz = s * rho * sm, -rho * cm  # pivot Q = ρ u(μ)
        my, mz = qy + hp * self.ny, qz + hp * self.nz  # running-surface centre
        self.mid_y, self.mid_z = my, mz
        half = 0.5 * w
        self.edges = ((my - half * ty, mz - half * tz), (my + half * ty, mz + half * tz))
        c = hp - 0.5 * H
        self.track = _Rects(
            qy + c * self.ny, qz + c * self.nz, ty, tz, self.ny, self.nz, half, 0.5 * H
        )
        self.tops = (  # corners 2 (top outer) and 3 (top inner)
            (self.edges[1][0] - H * self.ny, self.edges[1][1] - H * self.nz),
            (self.edges[0][0] - H * self.ny, self.edges[0][1] - H * self.nz),
        )
        # ring pivots: φ_f = μ + Δ, φ_r = μ − Δ
        sf, cf = sm * cd + cm * sd, cm * cd - sm * sd
        sr, cr = sm * cd - cm * sd, cm * cd + sm * sd
        py = np.stack([s[0] * rp * sf[0], s[0] * rp * sr[0], s[1] * rp * sf[1], s[1] * rp * sr[1]])
        pz = np.stack([-rp * cf[0], -rp * cr[0], -rp * cf[1], -rp * cr[1]])
        qy4, qz4 = qy[_ARM_SIDE], qz[_ARM_SIDE]
        dy, dz = (qy4 - py) / la, (qz4 - pz) / la
        dn = np.sqrt(dy * dy + dz * dz)  # |Q − P| / L_a: 1 where the loop closes
        uy, uz = dy / dn, dz / dn
        s4 = s[_ARM_SIDE]
        aw = mech.arm_width
        self.arms = _Rects(
            0.5 * (qy4 + py),
            0.5 * (qz4 + pz),
            uy,
            uz,
            -s4 * uz,
            s4 * uy,
            0.5 * (la + aw) * dn,
            0.5 * aw * dn,
        )
        m_arm = np.array([[mech.arm_mass + mech.servo_mass], [mech.arm_mass]] * 2)
        mt = mech.track_mass
        self.com_y = (mt * self.track.cy.sum(0) + (m_arm * self.arms.cy).sum(0)) / mech.total_mass
        self.com_z = (mt * self.track.cz.sum(0) + (m_arm * self.arms.cz).sum(0)) / mech.total_mass

    def edge_list(self):
        """The four running-surface edges (left inner, left outer, right inner, right outer)
        as (y, z) rows of shape (N,)."""
        (ay, az), (by, bz) = self.edges
        return [(ay[0], az[0]), (by[0], bz[0]), (ay[1], az[1]), (by[1], bz[1])]

    def extent(self, axis: str, r: float):
        """(lowest, highest) body-frame y or z of the tracks, the arms and a circle of radius
        r about the body axis."""
        tc = self.track.cy if axis == "y" else self.track.cz
        ac = self.arms.cy if axis == "y" else self.arms.cz
        tr, ar = self.track.reach(axis), self.arms.reach(axis)
        lo = np.minimum((tc - tr).min(0), (ac - ar).min(0))
        hi = np.maximum((tc + tr).max(0), (ac + ar).max(0))
        return np.minimum(lo, -r), np.maximum(hi, r)


# --------------------------------------------------------------------------- placement
def _circle_pair(ay, az, by, bz, R):
    """Both intersections of the circles of radius R about a and b (NaN where none)."""
    dy, dz = by - ay, bz - az
    d2 = dy * dy + dz * dz
    d = np.sqrt(d2)
    with np.errstate(invalid="ignore", divide="ignore"):
        h = np.sqrt(R * R - 0.25 * d2) / d
    my, mz = 0.5 * (ay + by), 0.5 * (az + bz)
    return (my - h * dz, mz + h * dy), (my + h * dz, mz - h * dy)


def _highest(cy, cz, ok):
    """The highest admissible of the candidate centres (K, n): the first of equally high ones
    wins (an argmax over the rows in order); (y, z, found) per column."""
    score = np.fmax(cz, -1e300) + (ok - 1.0) * 1e301  # masked without np.where
    pick = (np.argmax(score, 0), np.arange(cy.shape[1]))
    return cy[pick], cz[pick], score[pick] > -1e299


def _settle_circle(out: _Outlines, R: float, n: int):
    """Pipe centre in the body frame of the resting pose in a circle of radius R and a flag
    for "the tracks fit in no pose" (see :mod:`.fit`): the highest of the candidate centres
    (one running-surface edge of each track on the wall) with all four edges inside and the
    centre behind both running surfaces."""
    edges = out.edge_list()
    r2 = (R * (1 + 1e-12) + 1e-12) ** 2
    # the eight candidates at once, rows in the order (edge i, edge j, side): i of the left
    # track, j of the right, each pair's two circle intersections (first of equal ones wins)
    pairs = [(i, j) for i in (0, 1) for j in (2, 3)]
    ay, az, by, bz, oy1, oz1, oy2, oz2 = (
        np.stack([edges[e(i, j)][c] for i, j in pairs])
        for e in (lambda i, j: i, lambda i, j: j, lambda i, j: 1 - i, lambda i, j: 5 - j)
        for c in (0, 1)
    )
    (c0y, c0z), (c1y, c1z) = _circle_pair(ay, az, by, bz, R)
    cy = np.stack([c0y, c1y], 1).reshape(8, n)
    cz = np.stack([c0z, c1z], 1).reshape(8, n)
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(cy + cz)
        for ey, ez in ((oy1, oz1), (oy2, oz2)):
            ok &= (cy - ey.repeat(2, 0)) ** 2 + (cz - ez.repeat(2, 0)) ** 2 <= r2
        for k in (0, 1):
            ok &= (cy - out.mid_y[k]) * out.ny[k] + (cz - out.mid_z[k]) * out.nz[k] < 0
    best_y, best_z, found = _highest(cy, cz, ok)
    missing = ~found
    if np.any(missing):
        rows = np.nonzero(missing)[0]
        cy, cz, none = _rest_on_one_track(out, edges, rows, R, r2)
        best_y[rows], best_z[rows] = cy, cz
        missing[rows] = none
    return best_y, best_z, missing


def _rest_on_one_track(out: _Outlines, edges, rows, R: float, r2: float):
    """Centres for the rows where no pose touches both tracks: resting on one track (its two
    edges, or the top of one edge's circle; the higher of the two tracks' poses); where the
    tracks fit in no pose, the edges' centroid."""
    sub = [(ey[rows], ez[rows]) for ey, ez in edges]
    if np.ndim(R):  # a pipe size per row (several pipes in one pass)
        R, r2 = R[rows], r2[rows]
    # per track k (edges i, j): the two circle intersections, then the top of each edge's
    # circle - eight candidate rows in that order
    ay, az, by, bz = (
        np.stack([sub[e][c] for e in ends]) for ends in ((0, 2), (1, 3)) for c in (0, 1)
    )
    (c0y, c0z), (c1y, c1z) = _circle_pair(ay, az, by, bz, R)
    cy = np.stack([c0y, c1y, ay, by], 1).reshape(8, len(rows))
    cz = np.stack([c0z, c1z, az + R, bz + R], 1).reshape(8, len(rows))
    mid = [
        np.stack([a[k][rows] for k in (0, 1)]).repeat(4, 0)
        for a in (out.mid_y, out.mid_z, out.ny, out.nz)
    ]
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(cy + cz)
        for ey, ez in sub:
            ok &= (cy - ey) ** 2 + (cz - ez) ** 2 <= r2
        ok &= (cy - mid[0]) * mid[2] + (cz - mid[1]) * mid[3] < 0
    cy, cz, found = _highest(cy, cz, ok)
    none = ~found
    cy[none] = sum(e[0][none] for e in sub) / 4
    cz[none] = sum(e[1][none] for e in sub) / 4
    return cy, cz, none


def _balance(edges, tz):
    """Sideways shift y that gives both tracks the same farthest-edge distance from the pipe
    axis (the pair of farthest edges whose equation holds; see :mod:`.fit`)."""
    e = [(ey, ez + tz) for ey, ez in edges]
    best = np.full(len(tz), np.inf)
    y_out = np.zeros(len(tz))
    for i in (0, 1):
        for j in (2, 3):
            (ay, az), (by, bz) = e[i], e[j]
            with np.errstate(invalid="ignore", divide="ignore"):
                y = ((by * by + bz * bz) - (ay * ay + az * az)) / (2.0 * (ay - by))
            y = np.where(np.isfinite(y), y, 0.0)
            r2 = [(ey + y) ** 2 + ez * ez for ey, ez in e]
            err = np.abs(np.sqrt(np.maximum(r2[0], r2[1])) - np.sqrt(np.maximum(r2[2], r2[3])))
            better = err < best
            best = np.where(better, err, best)
            y_out = np.where(better, y, y_out)
    return y_out


class _Placement:
    """Roll ψ (cos, sin and the angle) and translation t of the body frame in the pipe
    cross-section, and the pipe centre o in the body frame."""

    def __init__(self, mech: Mechanism, out: _Outlines, pipe: Pipe, mode: str, n: int) -> None:
        hw, hh = pipe.half_extents
        self.no_settle = np.zeros(n, dtype=bool)
        self.rolled = False
        self.psi = np.zeros(n)
        self.cos, self.sin = 1.0, 0.0
        edges = out.edge_list()
        if mode == "resting" and pipe.shape == "circular":
            cy, cz, self.no_settle = _settle_circle(out, hw, n)
            vy, vz = out.com_y - cy, out.com_z - cz
            norm = np.sqrt(vy * vy + vz * vz)
            up = norm > 1e-12
            psi = np.where(up, -0.5 * math.pi - np.arctan2(vz, vy), 0.0)
            self.psi = (psi + math.pi) % (2 * math.pi) - math.pi
            safe = np.where(up, norm, 1.0)
            self.cos, self.sin = np.where(up, -vz / safe, 1.0), np.where(up, -vy / safe, 0.0)
            self.rolled = True
            self.oy, self.oz = cy, cz
            self.ty = -(self.cos * cy - self.sin * cz)
            self.tz = -(self.sin * cy + self.cos * cz)
            return
        if mode == "resting":
            lo, hi = out.extent("y", max(mech.ring_radius, mech.body_radius))
            self.ty = -0.5 * (lo + hi)
            self.tz = -hh - np.minimum(
                np.minimum(edges[0][1], edges[1][1]), np.minimum(edges[2][1], edges[3][1])
            )
        elif pipe.shape == "rectangular":
            ys = [ey for ey, _ in edges]
            hi = np.maximum(np.maximum(ys[0], ys[1]), np.maximum(ys[2], ys[3]))
            lo = np.minimum(np.minimum(ys[0], ys[1]), np.minimum(ys[2], ys[3]))
            self.ty = -0.5 * (hi + lo)
            lo, hi = out.extent("z", max(mech.ring_radius, mech.body_radius))
            self.tz = -0.5 * (lo + hi)
        else:
            self.tz = -(edges[0][1] + edges[1][1] + edges[2][1] + edges[3][1]) / 4
            self.ty = _balance(edges, self.tz)
        self.oy, self.oz = -self.ty, -self.tz

    def to_pipe(self, y, z):
        """Body-frame points to the pipe frame: R(ψ) p + t."""
        if not self.rolled:
            return y + self.ty, z + self.tz
        return self.cos * y - self.sin * z + self.ty, self.sin * y + self.cos * z + self.tz

    def turn(self, y, z):
        """Body-frame directions to the pipe frame: R(ψ) v."""
        if not self.rolled:
            return y, z
        return self.cos * y - self.sin * z, self.sin * y + self.cos * z


# --------------------------------------------------------------------------- clearances
def _wall_code(pipe: Pipe, y, z):
    """:func:`.fit.wall_code` of directions (y, z), in integer arithmetic."""
    k = 1.0 if pipe.shape == "rectangular" else math.tan(math.radians(28.0))
    vertical = np.abs(z) >= k * np.abs(y)
    return np.where(vertical, z >= 0, 2 + (y <= 0)).astype(np.intp)


def _circle_far_point(pipe: Pipe, y, z):
    """A point beyond (y, z) towards the wall nearest to a circle centred there."""
    if pipe.shape == "circular":
        r = np.sqrt(y * y + z * z)
        big = r > 1e-12
        safe = np.where(big, r, 1.0)
        return y + np.where(big, y / safe, 0.0), z + np.where(big, z / safe, 1.0)
    hw, hh = pipe.half_extents
    side = (hw - np.abs(y)) < (hh - np.abs(z))
    return (
        y + np.where(side, np.where(y >= 0, 1.0, -1.0), 0.0),
        z + np.where(side, 0.0, np.where(z >= 0, 1.0, -1.0)),
    )


def _wall_clearance(pipe: Pipe, y, z):
    """Clearance of pipe-frame points to the wall."""
    if pipe.shape == "circular":
        return 0.5 * pipe.diameter - np.sqrt(y * y + z * z)
    hw, hh = pipe.half_extents
    return np.minimum(hw - np.abs(y), hh - np.abs(z))


def _arm_clearance(pipe: Pipe, arms: _Rects, place: _Placement):
    """Wall clearance of each arm (4, N) and its worst corner's signs."""
    if pipe.shape == "circular":
        far, su, sv = arms.far_squared(place.oy, place.oz)
        return 0.5 * pipe.diameter - np.sqrt(far), su, sv
    hw, hh = pipe.half_extents
    cy, cz = arms.cy + place.ty, arms.cz + place.tz
    cl_y = hw - (np.abs(cy) + arms.reach("y"))
    cl_z = hh - (np.abs(cz) + arms.reach("z"))
    by_y = cl_y <= cl_z
    sy = np.where(by_y, np.where(cy >= 0, 1.0, -1.0), np.where(cz >= 0, 1.0, -1.0))
    au = np.where(by_y, arms.uy, arms.uz)
    av = np.where(by_y, arms.vy, arms.vz)
    return (
        np.minimum(cl_y, cl_z),
        np.where(sy * au >= 0, 1.0, -1.0),
        np.where(sy * av >= 0, 1.0, -1.0),
    )


def _track_overlap(t: _Rects):
    """Separation of the two track rectangles along the best of their four axes (SAT)."""
    dy, dz = t.cy[1] - t.cy[0], t.cz[1] - t.cz[0]
    best = None
    for k in (0, 1):
        o = 1 - k
        for ay, az, own in ((t.uy[k], t.uz[k], t.a), (t.vy[k], t.vz[k], t.b)):
            other = t.a * np.abs(t.uy[o] * ay + t.uz[o] * az) + t.b * np.abs(
                t.vy[o] * ay + t.vz[o] * az
            )
            sep = np.abs(dy * ay + dz * az) - own - other
            best = sep if best is None else np.maximum(best, sep)
    return best


def _signed_angle(ay, az, by, bz):
    return np.arctan2(ay * bz - az * by, ay * by + az * bz)


CHUNK = 8192
"""Rows per pass: the temporaries of a pass stay in the cache (fewer, larger passes are
slower on a 1 MB L2: measured with bench/bench_fit.py)."""


def kernel(
    mech: Mechanism,
    q: np.ndarray,
    pipe: Pipe,
    mode: str,
    tol: float,
    angle_tol: float,
    *,
    details: bool = False,
):
    """The fit check of joint rows q (N, 6): the arrays of :func:`.fit.check_fit_batch`, in
    passes of :data:`CHUNK` rows written into one set of arrays.  ``details`` adds each
    part's worst corner and its point (``part_worst``, ``part_worst_point``: the words of a
    single check)."""
    if len(q) <= CHUNK:
        return _pass(mech, q, pipe, mode, tol, angle_tol, details)
    res = None
    for lo in range(0, len(q), CHUNK):
        part = _pass(mech, q[lo : lo + CHUNK], pipe, mode, tol, angle_tol, details)
        if res is None:
            res = {k: np.empty((len(q), *v.shape[1:]), dtype=v.dtype) for k, v in part.items()}
        for k, v in part.items():
            res[k][lo : lo + CHUNK] = v
    return res


def _pass(mech, q, pipe: Pipe, mode: str, tol: float, angle_tol: float, details: bool):
    """One pass of :func:`kernel` (computed a row per part and side, handed out transposed:
    (N, ...) views)."""
    n = len(q)
    qT = np.ascontiguousarray(q.T)
    out = _Outlines(mech, qT)
    place = _Placement(mech, out, pipe, mode, n)
    circular = pipe.shape == "circular"
    R = 0.5 * pipe.diameter if circular else 0.0

    # --- wall clearances: body and rings (circles about the axis), arms, track tops
    c_axis = _wall_clearance(pipe, place.ty, place.tz)
    part_cl = np.empty((len(PART_NAMES), n))
    part_cl[0] = c_axis - mech.body_radius
    part_cl[1:5] = c_axis - mech.ring_radius
    arm_cl, su, sv = _arm_clearance(pipe, out.arms, place)
    part_cl[ARMS] = arm_cl
    if circular:
        top_cl = [R - np.sqrt((y - place.oy) ** 2 + (z - place.oz) ** 2) for y, z in out.tops]
    else:
        top_cl = [_wall_clearance(pipe, *place.to_pipe(y, z)) for y, z in out.tops]
    inner = top_cl[1] < top_cl[0]
    np.minimum(top_cl[0], top_cl[1], out=part_cl[TRACKS])
    extra = _worst_corners(pipe, out, place, su, sv, inner) if details else {}

    # --- tracks: running-surface edges, gap, tilt, wall
    edges = np.stack([np.stack(place.to_pipe(ey, ez)) for ey, ez in out.edges])  # (e, yz, 2, N)
    ny, nz = place.turn(out.ny, out.nz)
    code = _wall_code(pipe, ny, nz)  # (2, N)
    if circular:
        edge_cl = np.stack(
            [R - np.sqrt((ey - place.oy) ** 2 + (ez - place.oz) ** 2) for ey, ez in out.edges]
        )
        ry, rz = out.mid_y - place.oy, out.mid_z - place.oz
        angle = _signed_angle(ry, rz, out.ny, out.nz)
        angle[ry * ry + rz * rz == 0] = math.pi  # no radial direction
    else:
        hw, hh = pipe.half_extents
        vertical = code < 2
        wall_ny = (~vertical) * (1.0 - 2.0 * (code == 3))
        wall_nz = vertical * (2.0 * code - 1.0)
        limit = hw + vertical * (hh - hw)
        edge_cl = np.stack(
            [limit - (edges[e, 0] * wall_ny + edges[e, 1] * wall_nz) for e in (0, 1)]
        )
        angle = _signed_angle(wall_ny, wall_nz, ny, nz)
    angle = np.nan_to_num(angle, nan=math.pi)
    gap = np.minimum(edge_cl[0], edge_cl[1])
    in_contact = (np.abs(gap) <= tol) & (np.abs(angle) <= angle_tol)

    # --- self clearances (rotation invariant: in the body frame)
    self_cl = np.empty((len(SELF_NAMES), n))
    self_cl[0] = _track_overlap(out.track)
    self_cl[1:3] = out.track.axis_distance() - mech.body_radius
    self_cl[3:7] = out.arms.axis_distance() - mech.body_radius

    valid = joints_within_limits(mech, qT.T)
    clearance = part_verdicts(part_cl, self_cl, gap, tol)
    min_cl = clearance.min(0)
    interference = min_cl < -EPS
    both = in_contact[0] & in_contact[1]
    fits = valid & ~interference & both
    com_y, com_z = place.to_pipe(out.com_y, out.com_z)
    mid_y = 0.5 * (edges[0, 0] + edges[1, 0])
    if mode == "resting":  # both running surfaces face the lower half, CoM between them
        lo = np.minimum(mid_y[0], mid_y[1])
        hi = np.maximum(mid_y[0], mid_y[1])
        down = (nz[0] < 0) & (nz[1] < 0)
        if pipe.shape == "rectangular":
            down &= (code[0] == 0) & (code[1] == 0)
        stable = both & down & (com_y > lo) & (com_y < hi)
    else:
        opposite = ny[0] * ny[1] + nz[0] * nz[1] < -math.cos(2 * angle_tol)
        stable = both & opposite & (code[0] != code[1])
    return {
        "fits": fits,
        "valid": valid,
        "interference": interference,
        "stable": stable,
        "min_clearance": min_cl,
        "clearance": clearance.T,
        "part_clearance": part_cl.T,
        "self_clearance": self_cl.T,
        "track_gap": gap.T,
        "track_angle_error": angle.T,
        "track_wall": code.T,
        "track_in_contact": in_contact.T,
        "track_edges": edges.transpose(3, 2, 0, 1),
        "track_edge_clearance": edge_cl.transpose(2, 1, 0),
        "track_normal": np.stack([ny.T, nz.T], -1),
        "com": np.stack([com_y, com_z], -1),
        "body_pose": np.stack([place.ty, place.tz, place.psi], -1),
        "no_settle": place.no_settle,
        **extra,
    }


def _worst_corners(pipe: Pipe, out: _Outlines, place: _Placement, su, sv, inner) -> dict:
    """Each part's worst corner (index into the corner names of :mod:`.fit`) and a point in
    the pipe frame beyond it (the wall it is nearest to)."""
    n = len(place.ty)
    part_worst = np.zeros((len(PART_NAMES), n), dtype=np.intp)
    part_worst[ARMS] = _corner_index(su, sv)
    part_worst[TRACKS] = 2 + inner
    tops = [place.to_pipe(*p) for p in out.tops]
    worst_pts = np.empty((2, len(PART_NAMES), n))
    worst_pts[:, :5] = np.stack(_circle_far_point(pipe, place.ty, place.tz))[:, None]
    worst_pts[:, ARMS] = place.to_pipe(*out.arms.corner(su, sv))
    worst_pts[0, TRACKS] = _pick(inner, tops[1][0], tops[0][0])
    worst_pts[1, TRACKS] = _pick(inner, tops[1][1], tops[0][1])
    return {"part_worst": part_worst.T, "part_worst_point": worst_pts.T}


__all__ = ["EPS", "PART_NAMES", "SELF_NAMES", "kernel", "part_verdicts", "point_clearance"]
