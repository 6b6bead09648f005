"""The wall sweep of a run as a compiled loop (numba): the values of :func:`.wall_sweep.sweep`.

Per block of consecutive samples the loop bounds clusters of neighbouring points first
(a cluster's members are within its radius of its centre), then the members of the clusters
left: the running points that can give the seat, and per class (part, allowance) the points
that can be the farthest from the axis (the relative bound of docs/derivations.md, "Wall
check of a run: points that cannot be the worst"; a duct: the largest |Y| or |Z|).  The kept
points are then evaluated at the block's samples with the formulas of the full evaluation.
In a round pipe the squared distance picks a class' farthest point and ``hypot`` (the costly
call) is taken only within 1e-12 (relative) of the largest, far above its rounding; so every
value is the full evaluation's, and each part's worst point is the first of the least, as
``argmin``.  Without numba :data:`AVAILABLE` is false and the numpy sweep is used.
"""

from __future__ import annotations

import math

import numpy as np

try:
    from numba import njit
except ImportError:  # pragma: no cover - numba is a pinned dependency
    njit = None

__all__ = ["AVAILABLE", "clusters", "sweep_blocks"]

AVAILABLE = njit is not None

MARGIN = 1e-9  # m, as in wall_sweep
MARGIN_SQ = 1e-12  # m²
CLUSTER = 16
"""Most points in a cluster (consecutive points of a class)."""
EXTENT = 8e-3
"""m: a cluster's points are within this of its first (of the sizes tried, 2–8 mm and one
point a cluster, the cheapest for a drifting and a spinning run)."""
NEAR = 1e-12
"""Relative band below the largest squared distance of a class where ``hypot`` is taken."""


def _sweep_blocks(
    c_y, dx, dy, z, reach, allowance, cstart, cpart, crun,
    gstart, cg, gx, gy, gz, g_reach, g_ry, g_rz,
    beta, lateral, sb, cb, starts, only, pc, circular, R, hw, hh, resting, out, lift, arg,
):  # fmt: skip
    n, P, C, G = beta.shape[0], dx.shape[0], cstart.shape[0] - 1, gx.shape[0]
    ya, yb, za, zb, Ym = np.empty(P), np.empty(P), np.empty(P), np.empty(P), np.empty(P)
    gya, gyb, gza, gzb = np.empty(G), np.empty(G), np.empty(G), np.empty(G)
    cand, keep, kend, seat = (
        np.empty(P, np.intp),
        np.empty(P, np.intp),
        np.empty(C, np.intp),
        np.empty(P, np.intp),
    )
    sY, sZ, sS = np.empty(P), np.empty(P), np.empty(P)
    kx, ky, kz, ka = np.empty(P), np.empty(P), np.empty(P), np.empty(P)
    RR, best, by, bz = R * R, -np.inf, 0.0, 0.0
    duct_lift = -np.inf  # a duct's needed lift is the same at every pose
    for c in range(C):
        if crun[c]:
            for p in range(cstart[c], cstart[c + 1]):
                duct_lift = max(duct_lift, -hh - z[p])
    for k in range(starts.shape[0]):
        i0 = starts[k]
        i1 = starts[k + 1] if k + 1 < starts.shape[0] else n
        b_lo, b_hi, l_lo, l_hi = beta[i0], beta[i0], lateral[i0], lateral[i0]
        for i in range(i0 + 1, i1):
            b_lo, b_hi = min(b_lo, beta[i]), max(b_hi, beta[i])
            l_lo, l_hi = min(l_lo, lateral[i]), max(l_hi, lateral[i])
        bm, bh = 0.5 * (b_lo + b_hi), 0.5 * (b_hi - b_lo)
        lm, lh = 0.5 * (l_lo + l_hi), 0.5 * (l_hi - l_lo)
        sm, cm = math.sin(bm), math.cos(bm)
        c0, c1 = (0, C) if only[k] < 0 else (pc[only[k]], pc[only[k] + 1])  # classes checked
        for g in range(cg[c0], cg[c1]):  # |Y| of every member of a cluster over the block
            mid = abs(c_y + (-gx[g] * sm + gy[g] * cm) - lm)
            d = g_reach[g] * bh + lh + MARGIN + g_ry[g]
            gya[g], gyb[g] = max(mid - d, 0.0), mid + d
        # the seat: the running points that can need the highest lift
        if resting and circular:
            best = -np.inf  # a lower bound of the lift over the block
            for c in range(C):
                if crun[c]:
                    for g in range(cg[c], cg[c + 1]):
                        if gyb[g] <= R:
                            low = -math.sqrt(max(RR - gya[g] * gya[g], 0.0)) - (gz[g] + g_rz[g])
                            best = max(best, low)
            nc = 0
            for c in range(C):
                if crun[c]:
                    for g in range(cg[c], cg[c + 1]):
                        if gya[g] <= R:
                            top = min(gyb[g], R)
                            hi = -math.sqrt(max(RR - top * top, 0.0)) - (gz[g] - g_rz[g])
                            if hi >= best - MARGIN:
                                for p in range(gstart[g], gstart[g + 1]):
                                    mid = abs(c_y + (-dx[p] * sm + dy[p] * cm) - lm)
                                    d = reach[p] * bh + lh + MARGIN
                                    ya[p], yb[p] = max(mid - d, 0.0), mid + d
                                    cand[nc] = p
                                    nc += 1
                                    if yb[p] <= R:
                                        low = -math.sqrt(max(RR - ya[p] * ya[p], 0.0)) - z[p]
                                        best = max(best, low)
            ns = 0
            for j in range(nc):
                p = cand[j]
                if ya[p] <= R:
                    top = min(yb[p], R)
                    if -math.sqrt(max(RR - top * top, 0.0)) - z[p] >= best - MARGIN:
                        seat[ns] = p
                        ns += 1
            for j in range(ns):
                p = seat[j]
                kx[j], ky[j], kz[j] = dx[p], dy[p], z[p]
            for i in range(i0, i1):
                high, si, ci, xi = -np.inf, sb[i], cb[i], lateral[i]
                for j in range(ns):
                    Y = c_y + (-kx[j] * si + ky[j] * ci) - xi
                    under = RR - Y * Y
                    if under >= 0:
                        high = max(high, -math.sqrt(under) - kz[j])
                lift[i] = high if high > -np.inf else 0.0
        elif resting:
            for i in range(i0, i1):
                lift[i] = duct_lift if duct_lift > -np.inf else 0.0
        z_lo, z_hi = lift[i0], lift[i0]
        for i in range(i0 + 1, i1):
            z_lo, z_hi = min(z_lo, lift[i]), max(z_hi, lift[i])
        L_mid, L_half = 0.5 * (z_lo + z_hi), 0.5 * (z_hi - z_lo)
        for g in range(cg[c0], cg[c1]):  # |Z| of every member of a cluster over the block
            a, b = gz[g] - g_rz[g] + z_lo, gz[g] + g_rz[g] + z_hi
            gza[g] = min(abs(a), abs(b)) if a * b > 0 else 0.0
            gzb[g] = max(abs(a), abs(b))
        # per class, the points that can be its worst: clusters first, then their members
        m = 0
        for c in range(c0, c1):
            if circular:
                best = -np.inf
                for g in range(cg[c], cg[c + 1]):
                    best = max(best, gya[g] * gya[g] + gza[g] * gza[g])
            else:
                by, bz = 0.0, 0.0
                for g in range(cg[c], cg[c + 1]):
                    by, bz = max(by, gya[g]), max(bz, gza[g])
            nc = 0
            for g in range(cg[c], cg[c + 1]):
                if circular:
                    near = gyb[g] * gyb[g] + gzb[g] * gzb[g] >= best - MARGIN_SQ
                else:
                    near = gyb[g] >= by - MARGIN or gzb[g] >= bz - MARGIN
                if near:
                    for p in range(gstart[g], gstart[g + 1]):
                        Ym[p] = c_y + (-dx[p] * sm + dy[p] * cm) - lm
                        cand[nc] = p
                        nc += 1
            if circular:  # q: the farthest at the middle pose; drop p if q is farther
                q, top = cand[0], -1.0
                for j in range(nc):
                    p = cand[j]
                    Zm = z[p] + L_mid
                    if Ym[p] * Ym[p] + Zm * Zm > top:
                        q, top = p, Ym[p] * Ym[p] + Zm * Zm
                for j in range(nc):
                    p = cand[j]
                    diff, both, dz = Ym[q] - Ym[p], Ym[q] + Ym[p], z[q] - z[p]
                    ex, ey = dx[q] - dx[p], dy[q] - dy[p]
                    e_diff = math.sqrt(ex * ex + ey * ey) * bh
                    e_both = (reach[q] + reach[p]) * bh + 2.0 * lh
                    gap = diff * both + dz * (z[q] + z[p] + 2.0 * L_mid)
                    slack = abs(diff) * e_both + (abs(both) + e_both) * e_diff
                    slack += 2.0 * abs(dz) * L_half
                    if gap - slack <= MARGIN_SQ:
                        keep[m] = p
                        m += 1
            else:
                for j in range(nc):
                    p = cand[j]
                    mid, d = abs(Ym[p]), reach[p] * bh + lh + MARGIN
                    ya[p], yb[p] = max(mid - d, 0.0), mid + d
                    a, b = z[p] + z_lo, z[p] + z_hi
                    za[p] = min(abs(a), abs(b)) if a * b > 0 else 0.0
                    zb[p] = max(abs(a), abs(b))
                    by, bz = max(by, ya[p]), max(bz, za[p])
                for j in range(nc):
                    p = cand[j]
                    if yb[p] >= by - MARGIN or zb[p] >= bz - MARGIN:
                        keep[m] = p
                        m += 1
            kend[c] = m
        for j in range(m):  # the kept points side by side
            p = keep[j]
            kx[j], ky[j], kz[j], ka[j] = dx[p], dy[p], z[p], allowance[p]
        for i in range(i0, i1):
            si, ci, xi, li = sb[i], cb[i], lateral[i], lift[i]
            for j in range(out.shape[1]):
                out[i, j] = np.inf
            first = 0
            for c in range(c0, c1):
                worst, at = np.inf, -1
                if circular:
                    top = -1.0
                    for j in range(first, kend[c]):
                        Y = c_y + (-kx[j] * si + ky[j] * ci) - xi
                        Z = kz[j] + li
                        sY[j], sZ[j], sS[j] = Y, Z, Y * Y + Z * Z
                        top = max(top, sS[j])
                    near = top - top * NEAR
                    if R - math.sqrt(top) + ka[first] > out[i, cpart[c]] + MARGIN:
                        first = kend[c]  # the part has a worse point: no hypot needed
                        continue
                    for j in range(first, kend[c]):
                        if sS[j] >= near:
                            v = R - math.hypot(sY[j], sZ[j]) + ka[j]
                            if v < worst:
                                worst, at = v, keep[j]
                else:
                    for j in range(first, kend[c]):
                        Y = c_y + (-kx[j] * si + ky[j] * ci) - xi
                        v = min(hw - abs(Y), hh - abs(kz[j] + li)) + ka[j]
                        if v < worst:
                            worst, at = v, keep[j]
                if worst < out[i, cpart[c]]:
                    out[i, cpart[c]], arg[i, cpart[c]] = worst, at
                first = kend[c]


_kernel = njit(cache=True, nogil=True)(_sweep_blocks) if AVAILABLE else None


def clusters(mp, size: int = CLUSTER, extent: float = EXTENT):
    """Runs of consecutive points of a class, each within ``extent`` of its first point and
    at most ``size`` long: member ranges, each class' clusters, and per cluster its centre
    (d_x, d_y, z), the centre's distance from C in the plane and how far the members are
    from the centre in the plane and in z."""
    pts = np.column_stack([mp.dx, mp.dy, mp.z])
    ends = np.r_[mp.class_starts[1:], len(mp.dx)]
    gstart, cg = [], [0]
    for a, b in zip(mp.class_starts, ends, strict=True):
        g = a
        for p in range(a, b):
            if p == g or p - g >= size or np.linalg.norm(pts[p] - pts[g]) > extent:
                gstart.append(p)
                g = p
        cg.append(len(gstart))
    gstart = np.array([*gstart, len(mp.dx)], dtype=np.intp)
    counts = np.diff(gstart)
    owner = np.repeat(np.arange(len(counts)), counts)
    lo, hi = np.minimum.reduceat(pts, gstart[:-1]), np.maximum.reduceat(pts, gstart[:-1])
    gx, gy, gz = (0.5 * (lo + hi)).T
    ry = np.maximum.reduceat(np.hypot(mp.dx - gx[owner], mp.dy - gy[owner]), gstart[:-1])
    rz = np.maximum.reduceat(np.abs(mp.z - gz[owner]), gstart[:-1])
    cg = np.array(cg, dtype=np.intp)
    return gstart, cg, gx, gy, gz, np.hypot(gx, gy), ry + MARGIN, rz + MARGIN


def sweep_blocks(
    mp, pipe, resting: bool, lateral, beta, starts, out, lift, arg=None, only=None
) -> None:
    """Fill ``out`` (n, parts) and ``lift`` (n,) for the samples ``lateral``, ``beta`` taken
    in blocks starting at ``starts`` (the module docstring); ``mp``: :class:`.MovingPoints`.
    Not ``resting``: the points are lifted by the given ``lift``.  ``arg`` (n, parts), if
    given, receives each part's worst point (the first of them in the points' order);
    ``only`` (per block, not resting): the one part checked there (the others stay inf)."""
    cstart = np.r_[mp.class_starts, len(mp.dx)].astype(np.intp)
    first = mp.class_starts
    cpart = mp.part[first].astype(np.intp)
    pc = np.searchsorted(cpart, np.arange(mp.parts + 1)).astype(np.intp)  # a part's classes
    circular = pipe.shape == "circular"
    hw, hh = pipe.half_extents
    starts = np.asarray(starts, dtype=np.intp)
    if arg is None:
        arg = np.empty(out.shape, dtype=np.intp)
    if only is None:
        only = np.full(len(starts), -1, dtype=np.intp)
    elif resting:
        raise ValueError("one part per block is checked only at given lifts")
    _kernel(
        mp.c_y, mp.dx, mp.dy, mp.z, mp.reach, mp.allowance, cstart, cpart,
        mp.running[first].copy(), *mp.clusters, beta, lateral, np.sin(beta), np.cos(beta),
        starts, np.asarray(only, dtype=np.intp), pc, circular,
        pipe.diameter / 2 if circular else 0.0, hw, hh, bool(resting), out, lift, arg,
    )  # fmt: skip
