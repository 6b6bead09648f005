"""Clearances of a rigid point set moving in the pipe's plane of motion, sample after sample.

Over a run the configuration (the joints) is fixed; only the pose changes: the heading β
about the plane's normal through C, the lateral shift x_C and, for a resting robot, the
seating lift.  A point's cross-section coordinates at a sample are

    Y = C_y + (−d_x sin β + d_y cos β) − x_C,    Z = z (+ lift)

(:mod:`.wall_contacts`).  Evaluating every point at every sample (n × P values) cost several
times the run; yet most points are never the worst of their part.  So samples are taken in
blocks of consecutive ones, and per block a conservative bound on every point (its Y within
``r β-spread + x_C-spread`` of its value at the block's middle pose, ``r`` its distance from C
in the plane; the lift within the block's exact range) discards the points that cannot be the
highest running point of the seat, or the least clearance of their part, anywhere in the
block.  The points left are evaluated at the block's samples with the same formulas as a full
evaluation, so the result is the full evaluation's, value for value.  The bound and why it is
safe: docs/derivations.md, "Wall check of a run: points that cannot be the worst".  With
numba installed the blocks run in the compiled loop of :mod:`.wall_sweep_jit` (the same
values); this module's numpy path is the fallback.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from . import wall_sweep_jit
from .pipes import Pipe

__all__ = ["BLOCK", "MovingPoints", "needed_lift", "point_yz", "sweep", "worst_points"]

BLOCK = 128
"""Longest block (samples).  The bound's cost per sample falls with the block's length L
(P points bounded once per block) and the kept points grow with the turn in it (about
1000 ω L / 2 more for ω rad a sample, measured); the sum is least near L = √(3e-3 P / ω):
a block of ``BLOCK`` samples that turns faster is split into blocks of that length (a power
of two, at least 4)."""
CHUNK = 1024
"""Poses per pass (whole blocks): a pass' temporaries (≈ 40 kept points a pose) stay in the
cache."""
MARGIN = 1e-9
"""m: widens every bound, far above the rounding of the formulas (≈ 1e-15 m at |Y| ≤ 10 m)."""
MARGIN_SQ = 1e-12
"""m²: the same for squared distances."""


@dataclass(frozen=True)
class MovingPoints:
    """Points of the robot at β = 0, x_C = 0, no lift: offsets (d_x, d_y) from C in the plane,
    height z in the cross-section, part index (non-decreasing), wall allowance, running flag."""

    c_y: float
    dx: np.ndarray
    dy: np.ndarray
    z: np.ndarray
    part: np.ndarray
    allowance: np.ndarray
    running: np.ndarray

    @property
    def parts(self) -> int:
        return int(self.part[-1]) + 1

    @cached_property
    def part_starts(self) -> np.ndarray:
        return np.flatnonzero(np.r_[True, self.part[1:] != self.part[:-1]])

    @cached_property
    def klass(self) -> np.ndarray:
        """Class of each point: its part and whether it is running (one allowance each);
        the points are ordered by it."""
        return np.cumsum(np.r_[False, np.diff(self.part * 2 + self.running) != 0])

    @cached_property
    def class_starts(self) -> np.ndarray:
        return np.flatnonzero(np.r_[True, np.diff(self.klass) != 0])

    @cached_property
    def clusters(self) -> tuple:
        """The points in clusters for the compiled loop (:func:`.wall_sweep_jit.clusters`)."""
        return wall_sweep_jit.clusters(self)

    @cached_property
    def reach(self) -> np.ndarray:
        """Distance of each point from C in the plane (m)."""
        return np.hypot(self.dx, self.dy)

    def separation(self, q: np.ndarray) -> np.ndarray:
        """Distance in the plane from the point ``q[:, class]`` of each point's class to the
        point (B, P), for one point per class and block ``q`` (B, classes)."""
        dx, dy, klass = self.dx, self.dy, self.klass
        if len(q) * len(dx) < 4 * self._table_size:  # few blocks: not worth a table
            ex, ey = dx[q][:, klass] - dx, dy[q][:, klass] - dy
            return np.sqrt(ex * ex + ey * ey)
        table, row, col = self._table
        return table[row[q][:, klass] + col]

    @cached_property
    def _table_size(self) -> int:
        return int((np.diff(np.r_[self.class_starts, len(self.dx)]) ** 2).sum())

    @cached_property
    def _table(self):
        """Distances in the plane between the points of each class, one flat table: points
        q and p of a class at ``row[q] + col[p]``."""
        ends = np.r_[self.class_starts[1:], len(self.dx)]
        row, col, tables, done = np.empty_like(self.part), np.empty_like(self.part), [], 0
        for a, b in zip(self.class_starts, ends, strict=True):
            dx, dy, k = self.dx[a:b], self.dy[a:b], b - a
            tables.append(np.hypot(dx[:, None] - dx, dy[:, None] - dy).reshape(-1))
            row[a:b], col[a:b] = done + np.arange(k) * k, np.arange(k)
            done += k * k
        return np.concatenate(tables), row, col


def point_yz(mp: MovingPoints, cols, lateral, beta, lift=0.0):
    """Cross-section coordinates of the points ``cols`` at the poses (broadcast: a pose per
    row and a point per column, or a (pose, point) per entry)."""
    Y = mp.c_y + (-mp.dx[cols] * np.sin(beta) + mp.dy[cols] * np.cos(beta)) - lateral
    return Y, mp.z[cols] + lift


def needed_lift(pipe: Pipe, Y: np.ndarray, Z: np.ndarray) -> np.ndarray:
    """Least lift that puts each point on or above the lower wall (nan: it cannot be)."""
    if pipe.shape == "circular":
        R = pipe.diameter / 2
        under = R * R - Y * Y
        return np.where(under >= 0, -np.sqrt(np.maximum(under, 0.0)) - Z, np.nan)
    return -pipe.half_extents[1] - Z


def sweep(
    mp: MovingPoints,
    pipe: Pipe,
    resting: bool,
    lateral,
    beta,
    block: int = BLOCK,
    compiled: bool | None = None,
):
    """Clearance of every part at every pose ``(n, parts)`` and the seating lift ``(n,)``
    (zero unless ``resting``): the least over each part's points of ``point_clearance`` plus
    the allowance, after seating on the highest needed lift of the running points.

    ``compiled`` (default: when numba is installed) runs the blocks in the compiled loop of
    :mod:`.wall_sweep_jit`; otherwise numpy, in chunks of :data:`CHUNK` poses (whole
    blocks) whose temporaries stay in the cache.  Both give the full evaluation's values."""
    lateral = np.ascontiguousarray(lateral, dtype=float)
    beta = np.ascontiguousarray(beta, dtype=float)
    n = len(beta)
    out = np.empty((n, mp.parts))
    lift = np.zeros(n)
    if wall_sweep_jit.AVAILABLE if compiled is None else compiled:
        if n:
            starts = _block_starts(beta, len(mp.z), block)
            wall_sweep_jit.sweep_blocks(mp, pipe, resting, lateral, beta, starts, out, lift)
        return out, lift
    step = max(block, CHUNK // block * block)
    for lo in range(0, n, step):
        sl = slice(lo, min(n, lo + step))
        out[sl], lift[sl] = _sweep(mp, pipe, resting, lateral[sl], beta[sl], block)
    return out, lift


def worst_points(mp: MovingPoints, pipe: Pipe, lateral, beta, lift, parts) -> np.ndarray | None:
    """Index of the worst point of the part ``parts[i]`` at the pose i lifted by ``lift[i]``:
    the first of its points with the least clearance (as ``argmin`` over all of them);
    ``None`` without numba (the compiled loop finds them)."""
    if not wall_sweep_jit.AVAILABLE:
        return None
    n = len(beta)
    out, arg = np.empty((n, mp.parts)), np.empty((n, mp.parts), dtype=np.intp)
    lift = np.array(lift, dtype=float)
    lateral, beta = (np.ascontiguousarray(v, dtype=float) for v in (lateral, beta))
    parts = np.asarray(parts, dtype=np.intp)
    if n:  # a block per pose, its one part
        sweep = wall_sweep_jit.sweep_blocks
        sweep(mp, pipe, False, lateral, beta, np.arange(n), out, lift, arg, only=parts)
    return arg[np.arange(n), parts]


def _sweep(mp: MovingPoints, pipe: Pipe, resting: bool, lateral, beta, block: int):
    n = len(beta)
    out = np.empty((n, mp.parts))
    lift = np.zeros(n)
    blocks = _Blocks(mp, lateral, beta, block)
    trig = np.sin(beta), np.cos(beta)
    if resting:
        lift = _seat(mp, pipe, blocks, lateral, trig)
    keep = _worst_candidates(mp, pipe, blocks, lift)
    col, per = blocks.pairs(keep)
    Y, Z = blocks.yz(mp, col, per, lateral, trig, lift)
    cl = _clearance(pipe, Y, Z) + mp.allowance[col]
    # a new (sample, part) where the part changes or a sample's pairs start
    part = mp.part[col]
    seg = np.r_[True, part[1:] != part[:-1]]
    seg[np.cumsum(per)[:-1]] = True
    seg = np.flatnonzero(seg)
    key = np.repeat(np.arange(n) * mp.parts, per)[seg] + part[seg]
    out.reshape(-1)[key] = np.minimum.reduceat(cl, seg)
    return out, lift


def _clearance(pipe: Pipe, Y, Z):
    """:func:`.pipes.point_clearance` of the points (Y, Z)."""
    if pipe.shape == "circular":
        return pipe.diameter / 2 - np.hypot(Y, Z)
    hw, hh = pipe.half_extents
    return np.minimum(hw - np.abs(Y), hh - np.abs(Z))


class _Blocks:
    """Blocks of consecutive poses: their middle pose, half spreads, and every point's Y at
    the middle pose (B, P)."""

    def __init__(self, mp: MovingPoints, lateral, beta, block: int) -> None:
        n = len(beta)
        self.starts = _block_starts(beta, len(mp.z), block)
        self.counts = np.diff(np.r_[self.starts, n])
        b_mid, self.b_half = _spread(beta, self.starts)
        l_mid, self.l_half = _spread(lateral, self.starts)
        self.Ym, _ = point_yz(mp, slice(None), l_mid[:, None], b_mid[:, None])

    def abs_y(self, mp: MovingPoints, cols):
        """Interval of |Y| of the points ``cols`` over each block: within r ∆β + ∆x_C of the
        middle pose's (r: the point's distance from C in the plane)."""
        reach = mp.reach[cols]
        delta = reach * self.b_half[:, None] + self.l_half[:, None] + MARGIN
        mid = np.abs(self.Ym[:, cols])
        return np.maximum(mid - delta, 0.0), mid + delta

    def span(self, x: np.ndarray):
        """Least and largest of a per-sample quantity over each block."""
        return np.minimum.reduceat(x, self.starts), np.maximum.reduceat(x, self.starts)

    def pairs(self, keep: np.ndarray):
        """(sample, point) of every kept point at every sample of its block, ordered by
        sample, then point; and how many pairs each sample has."""
        b, p = np.nonzero(keep)
        k = np.bincount(b, minlength=len(self.starts))
        per = np.repeat(k, self.counts)  # kept points of each sample's block
        first = np.repeat(np.cumsum(k) - k, self.counts)  # where they start in p
        start = np.cumsum(per) - per  # where each sample's pairs start
        return p[np.repeat(first - start, per) + np.arange(int(per.sum()))], per

    @staticmethod
    def yz(mp: MovingPoints, col, per, lateral, trig, lift=None):
        """Y and Z of the points ``col`` at the samples, ``per`` pairs each (the formulas of
        :func:`point_yz`; a sample's values repeated, not gathered)."""
        sb, cb = np.repeat(trig[0], per), np.repeat(trig[1], per)
        Y = mp.c_y + (-mp.dx[col] * sb + mp.dy[col] * cb) - np.repeat(lateral, per)
        Z = mp.z[col] if lift is None else mp.z[col] + np.repeat(lift, per)
        return Y, Z


def _block_starts(beta: np.ndarray, points: int, block: int) -> np.ndarray:
    """First sample of each block: every ``block`` samples, more often where the heading
    turns fast (:data:`BLOCK`)."""
    coarse = np.arange(0, len(beta), block)
    counts = np.minimum(block, len(beta) - coarse)
    _, b_half = _spread(beta, coarse)
    rate = 2.0 * b_half / np.maximum(counts - 1, 1)  # rad per sample
    with np.errstate(divide="ignore"):
        best = np.sqrt(3e-3 * points / rate)
    per = np.clip(2 ** np.floor(np.log2(np.minimum(best, block))), 4, block).astype(np.intp)
    pieces = -(-counts // per)  # sub-blocks per block
    first = np.repeat(coarse, pieces)
    k = np.arange(pieces.sum()) - np.repeat(np.cumsum(pieces) - pieces, pieces)
    return first + k * np.repeat(per, pieces)


def _spread(x: np.ndarray, starts: np.ndarray):
    lo, hi = np.minimum.reduceat(x, starts), np.maximum.reduceat(x, starts)
    return 0.5 * (lo + hi), 0.5 * (hi - lo)


def _seat(mp: MovingPoints, pipe: Pipe, blocks: _Blocks, lateral, trig) -> np.ndarray:
    """The seating lift per sample: the highest needed lift of the running points (none
    possible: 0), evaluated on the running points that can be the highest in their block."""
    run = np.flatnonzero(mp.running)
    (ya, yb), z = blocks.abs_y(mp, run), mp.z[run]
    if pipe.shape == "circular":
        R = pipe.diameter / 2
        sure, maybe = yb <= R, ya <= R  # the point is above the wall's reach for certain / may be
        need_lo = np.where(sure, -np.sqrt(np.maximum(R * R - ya * ya, 0.0)) - z, -np.inf)
        top = np.minimum(yb, R)
        need_hi = np.where(maybe, -np.sqrt(np.maximum(R * R - top * top, 0.0)) - z, -np.inf)
    else:
        need_lo = need_hi = np.broadcast_to(-pipe.half_extents[1] - z, ya.shape)
    best = need_lo.max(axis=1, keepdims=True)  # the needed lift is at least this
    keep = (need_hi > -np.inf) & (need_hi >= best - MARGIN)
    keep[~keep.any(axis=1), 0] = True  # no running point can seat: one gives "none"
    k, per = blocks.pairs(keep)
    Y, Z = blocks.yz(mp, run[k], per, lateral, trig)
    need = needed_lift(pipe, Y, Z)
    need = np.where(np.isfinite(need), need, -np.inf)
    high = np.maximum.reduceat(need, np.cumsum(per) - per)
    return np.where(high > -np.inf, high, 0.0)


def _worst_candidates(mp: MovingPoints, pipe: Pipe, blocks: _Blocks, lift) -> np.ndarray:
    """(B, P): the points whose clearance can be their part's least somewhere in the block."""
    if pipe.shape == "circular":
        return _farthest_candidates(mp, blocks, lift)
    lo_lift, hi_lift = blocks.span(lift)
    z_a = mp.z + lo_lift[:, None]
    z_b = mp.z + hi_lift[:, None]
    z_hi = np.maximum(np.abs(z_a), np.abs(z_b))
    z_lo = np.where(z_a * z_b > 0, np.minimum(np.abs(z_a), np.abs(z_b)), 0.0)
    ya, yb = blocks.abs_y(mp, slice(None))
    hw, hh = pipe.half_extents
    cl_lo = np.minimum(hw - yb, hh - z_hi) + mp.allowance
    cl_hi = np.minimum(hw - ya, hh - z_lo) + mp.allowance
    least_hi = np.minimum.reduceat(cl_hi, mp.part_starts, axis=1)[:, mp.part]
    return cl_lo <= least_hi + MARGIN


def _farthest_candidates(mp: MovingPoints, blocks: _Blocks, lift) -> np.ndarray:
    """Round pipe: per block and class (part, allowance) the point q farthest from the axis
    at the middle pose; a point p is dropped where ``r_q² − r_p² > 0`` over the whole block
    (docs/derivations.md): p is then never its part's least clearance."""
    lo_lift, hi_lift = blocks.span(lift)
    L_mid, L_half = 0.5 * (lo_lift + hi_lift)[:, None], 0.5 * (hi_lift - lo_lift)[:, None]
    Ym, z = blocks.Ym, mp.z
    Zm = z + L_mid
    r2 = Ym * Ym + Zm * Zm
    starts, klass = mp.class_starts, mp.klass
    best = np.maximum.reduceat(r2, starts, axis=1)
    # the farthest point of each class (B, classes), then its values beside every point
    q = np.maximum.reduceat(np.where(r2 == best[:, klass], np.arange(len(z)), -1), starts, axis=1)
    Yq = np.take_along_axis(Ym, q, axis=1)[:, klass]
    zq = z[q][:, klass]
    e_diff = mp.separation(q) * blocks.b_half[:, None]
    e_both = (mp.reach[q][:, klass] + mp.reach) * blocks.b_half[:, None]
    e_both += 2.0 * blocks.l_half[:, None]
    diff, both = Yq - Ym, Yq + Ym
    dz = zq - z
    gap = diff * both + dz * (zq + z + 2.0 * L_mid)
    slack = np.abs(diff) * e_both + (np.abs(both) + e_both) * e_diff
    slack += 2.0 * np.abs(dz) * L_half
    return gap - slack <= MARGIN_SQ
