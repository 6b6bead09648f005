"""The wall sweep of a run as a compiled loop (numba): the values of :func:`.wall_sweep.sweep`.

Per block of consecutive samples the loop bounds every point once (the intervals of |Y| and
|Z| of docs/derivations.md, "Wall check of a run: points that cannot be the worst"), keeps
the running points that can give the seat and, per class (part, allowance), the points that
can be the farthest from the axis (a duct: the largest |Y| or |Z|), then evaluates the kept
points at the block's samples with the formulas of the full evaluation.  In a round pipe the
squared distance picks the farthest point of a class and ``hypot`` is taken only where it is
within 1e-12 (relative) of the largest, far above its rounding; so every value is the full
evaluation's.  Without numba :data:`AVAILABLE` is false and the numpy sweep is used.
"""

from __future__ import annotations

import math

import numpy as np

try:
    from numba import njit
except ImportError:  # pragma: no cover - numba is a pinned dependency
    njit = None

__all__ = ["AVAILABLE", "sweep_blocks"]

AVAILABLE = njit is not None

MARGIN = 1e-9  # m, as in wall_sweep
MARGIN_SQ = 1e-12  # m²
NEAR = 1e-12
"""Relative band below the largest squared distance of a class where ``hypot`` is taken."""


def _sweep_blocks(
    c_y, dx, dy, z, reach, allowance, cstart, cpart, crun, beta, lateral, sb, cb, starts,
    circular, R, hw, hh, resting, out, lift,
):  # fmt: skip
    n, P, C = beta.shape[0], dx.shape[0], cstart.shape[0] - 1
    ya, yb, za, zb, Ym = np.empty(P), np.empty(P), np.empty(P), np.empty(P), np.empty(P)
    keep, kend, seat = np.empty(P, np.intp), np.empty(C, np.intp), np.empty(P, np.intp)
    sY, sZ, sS = np.empty(P), np.empty(P), np.empty(P)
    RR = R * R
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
        for p in range(P):  # |Y| of every point over the block
            Ym[p] = c_y + (-dx[p] * sm + dy[p] * cm) - lm
            mid, d = abs(Ym[p]), reach[p] * bh + lh + MARGIN
            ya[p], yb[p] = max(mid - d, 0.0), mid + d
        # the seat: the running points that can need the highest lift
        if resting:
            ns = 0
            if circular:
                best = -np.inf
                for c in range(C):
                    if crun[c]:
                        for p in range(cstart[c], cstart[c + 1]):
                            if yb[p] <= R:
                                best = max(best, -math.sqrt(max(RR - ya[p] * ya[p], 0.0)) - z[p])
                for c in range(C):
                    if crun[c]:
                        for p in range(cstart[c], cstart[c + 1]):
                            if ya[p] <= R:
                                top = min(yb[p], R)
                                hi = -math.sqrt(max(RR - top * top, 0.0)) - z[p]
                                if hi >= best - MARGIN:
                                    seat[ns] = p
                                    ns += 1
                for i in range(i0, i1):
                    high = -np.inf
                    for j in range(ns):
                        p = seat[j]
                        Y = c_y + (-dx[p] * sb[i] + dy[p] * cb[i]) - lateral[i]
                        under = RR - Y * Y
                        if under >= 0:
                            high = max(high, -math.sqrt(under) - z[p])
                    lift[i] = high if high > -np.inf else 0.0
            else:
                high = -np.inf
                for c in range(C):
                    if crun[c]:
                        for p in range(cstart[c], cstart[c + 1]):
                            high = max(high, -hh - z[p])
                for i in range(i0, i1):
                    lift[i] = high if high > -np.inf else 0.0
        z_lo, z_hi = lift[i0], lift[i0]
        for i in range(i0 + 1, i1):
            z_lo, z_hi = min(z_lo, lift[i]), max(z_hi, lift[i])
        for p in range(P):  # |Z| of every point over the block
            a, b = z[p] + z_lo, z[p] + z_hi
            za[p] = min(abs(a), abs(b)) if a * b > 0 else 0.0
            zb[p] = max(abs(a), abs(b))
        L_mid, L_half = 0.5 * (z_lo + z_hi), 0.5 * (z_hi - z_lo)
        # per class, the points that can be its worst
        m = 0
        for c in range(C):
            if circular:  # q: the farthest at the middle pose; drop p if q is farther
                q, top = cstart[c], -1.0
                for p in range(cstart[c], cstart[c + 1]):
                    Zm = z[p] + L_mid
                    if Ym[p] * Ym[p] + Zm * Zm > top:
                        q, top = p, Ym[p] * Ym[p] + Zm * Zm
                for p in range(cstart[c], cstart[c + 1]):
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
                by, bz = 0.0, 0.0
                for p in range(cstart[c], cstart[c + 1]):
                    by, bz = max(by, ya[p]), max(bz, za[p])
                for p in range(cstart[c], cstart[c + 1]):
                    if yb[p] >= by - MARGIN or zb[p] >= bz - MARGIN:
                        keep[m] = p
                        m += 1
            kend[c] = m
        for i in range(i0, i1):
            for j in range(out.shape[1]):
                out[i, j] = np.inf
            first = 0
            for c in range(C):
                worst = np.inf
                if circular:
                    top = -1.0
                    for j in range(first, kend[c]):
                        p = keep[j]
                        Y = c_y + (-dx[p] * sb[i] + dy[p] * cb[i]) - lateral[i]
                        Z = z[p] + lift[i]
                        s = Y * Y + Z * Z
                        sY[j], sZ[j], sS[j] = Y, Z, s
                        top = max(top, s)
                    near = top - top * NEAR
                    for j in range(first, kend[c]):
                        if sS[j] >= near:
                            p = keep[j]
                            worst = min(worst, R - math.hypot(sY[j], sZ[j]) + allowance[p])
                else:
                    my, mz = 0.0, 0.0
                    for j in range(first, kend[c]):
                        p = keep[j]
                        Y = c_y + (-dx[p] * sb[i] + dy[p] * cb[i]) - lateral[i]
                        my, mz = max(my, abs(Y)), max(mz, abs(z[p] + lift[i]))
                    worst = min(hw - my, hh - mz) + allowance[keep[first]]
                if worst < out[i, cpart[c]]:
                    out[i, cpart[c]] = worst
                first = kend[c]


_kernel = njit(cache=True, nogil=True)(_sweep_blocks) if AVAILABLE else None


def sweep_blocks(mp, pipe, resting: bool, lateral, beta, starts, out, lift) -> None:
    """Fill ``out`` (n, parts) and ``lift`` (n,) for the samples ``lateral``, ``beta`` taken
    in blocks starting at ``starts`` (the module docstring); ``mp``: :class:`.MovingPoints`."""
    cstart = np.r_[mp.class_starts, len(mp.dx)].astype(np.intp)
    first = mp.class_starts
    circular = pipe.shape == "circular"
    hw, hh = pipe.half_extents
    _kernel(
        mp.c_y, mp.dx, mp.dy, mp.z, mp.reach, mp.allowance, cstart,
        mp.part[first].astype(np.intp), mp.running[first].copy(), beta, lateral,
        np.sin(beta), np.cos(beta), np.asarray(starts, dtype=np.intp),
        circular, pipe.diameter / 2 if circular else 0.0, hw, hh, bool(resting), out, lift,
    )  # fmt: skip
