"""The fit check compiled with numba: :mod:`.fit_kernel`'s closed forms, a loop per configuration.

The same method and the same float operations in the same order as the numpy kernel (whose
docstring gives the closed forms; this file names the numpy function each step mirrors), written
a configuration at a time so that nothing is stored between the steps: the numpy kernel's
temporaries (~200 arrays a pass) become registers.  ``fastmath`` is off (no reassociation, no
fused multiply-adds) and ``error_model="numpy"`` (a division by zero gives inf/NaN as numpy
does).  Two things may differ from the numpy kernel in the last bits: sin/cos/atan2 come from
the C library here and from numpy's own loops there, and the sums of the centre of mass are
taken left to right here, pairwise in numpy for one-row passes.  The comparison tests therefore
compare floats to 1e-12 m (rad) and the verdicts exactly.

Importing this module imports numba (and fails without it); :mod:`.fit_compiled` chooses the
kernel and compiles this one in the background.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .mechanism import JOINT_NAMES, Mechanism, joint_limits, spread_limits

LIMIT_TOL = 1e-9
"""Allowance of the joint-limit test (the default of ``mechanism.joints_within_limits``)."""
EPS = 1e-7  # fit_kernel.EPS (equal: the tests compare the two kernels' verdicts)
_JIT = {"cache": True, "fastmath": False, "error_model": "numpy", "nogil": True}


@njit(**_JIT)
def _min(a, b):
    """np.minimum of two floats (NaN if either is)."""
    if a != a or b != b:
        return a + b
    return a if a <= b else b


@njit(**_JIT)
def _max(a, b):
    """np.maximum of two floats (NaN if either is)."""
    if a != a or b != b:
        return a + b
    return a if a >= b else b


@njit(**_JIT)
def _side(pf, pr, th, s, rp, la, w, H, hp):
    """One side of ``_Outlines``: five-bar by the addition formulas, track normal n, tangent t,
    pivot Q, running-surface centre, edges, track rectangle centre, top corners and the ring
    pivot sines and cosines."""
    mu, delta = 0.5 * (pf + pr), 0.5 * (pf - pr)
    sm, cm, sd, cd = np.sin(mu), np.cos(mu), np.sin(delta), np.cos(delta)
    st, ct = np.sin(th), np.cos(th)
    h = rp * sd
    root = np.sqrt(_max(la * la - h * h, 0.0))
    rho = rp * cd + root
    hyp = np.sqrt(h * h + root * root)
    sb, cb = h / hyp, root / hyp
    smb, cmb = sm * cb - cm * sb, cm * cb + sm * sb
    stau, ctau = smb * ct + cmb * st, cmb * ct - smb * st
    ny, nz = s * stau, -ctau
    ty, tz = s * ctau, stau
    qy, qz = s * rho * sm, -rho * cm
    my, mz = qy + hp * ny, qz + hp * nz
    half = 0.5 * w
    e0y, e0z = my - half * ty, mz - half * tz
    e1y, e1z = my + half * ty, mz + half * tz
    c = hp - 0.5 * H
    tcy, tcz = qy + c * ny, qz + c * nz
    top0 = (e1y - H * ny, e1z - H * nz)
    top1 = (e0y - H * ny, e0z - H * nz)
    sf, cf = sm * cd + cm * sd, cm * cd - sm * sd
    sr, cr = sm * cd - cm * sd, cm * cd + sm * sd
    return (
        (ny, nz, ty, tz, qy, qz, my, mz),
        (e0y, e0z, e1y, e1z, tcy, tcz),
        (top0[0], top0[1], top1[0], top1[1]),
        (sf, cf, sr, cr),
    )


@njit(**_JIT)
def _arm(qy, qz, py, pz, s, la, aw):
    """One arm rectangle of ``_Outlines``: (cy, cz, uy, uz, vy, vz, a, b)."""
    dy, dz = (qy - py) / la, (qz - pz) / la
    dn = np.sqrt(dy * dy + dz * dz)
    uy, uz = dy / dn, dz / dn
    return (
        0.5 * (qy + py),
        0.5 * (qz + pz),
        uy,
        uz,
        -s * uz,
        s * uy,
        0.5 * (la + aw) * dn,
        0.5 * aw * dn,
    )


@njit(**_JIT)
def _circle_pair(ay, az, by, bz, R):
    """``_circle_pair``: both intersections of the circles of radius R about a and b."""
    dy, dz = by - ay, bz - az
    d2 = dy * dy + dz * dz
    d = np.sqrt(d2)
    h = np.sqrt(R * R - 0.25 * d2) / d
    my, mz = 0.5 * (ay + by), 0.5 * (az + bz)
    return my - h * dz, mz + h * dy, my + h * dz, mz - h * dy


@njit(**_JIT)
def _behind(cy, cz, my, mz, ny, nz):
    """The centre c is behind the running surface (mid m, normal n)."""
    return (cy - my) * ny + (cz - mz) * nz < 0


@njit(**_JIT)
def _settle(ey, ez, mid, R, r2):
    """``_settle_circle`` then ``_rest_on_one_track`` of one configuration: the pipe centre in
    the body frame and "the tracks fit in no pose".  ``ey, ez``: the four edges (left inner,
    left outer, right inner, right outer); ``mid``: per side (my, mz, ny, nz)."""
    found, best_y, best_z = False, 0.0, 0.0
    for p in range(4):  # edge pairs (0, 2), (0, 3), (1, 2), (1, 3), two intersections each
        i, j = p // 2, 2 + p % 2
        o1, o2 = 1 - i, 5 - j
        c0y, c0z, c1y, c1z = _circle_pair(ey[i], ez[i], ey[j], ez[j], R)
        for c in range(2):
            cy, cz = (c0y, c0z) if c == 0 else (c1y, c1z)
            if found and not cz > best_z:
                continue  # cannot be the highest (the first of equally high ones wins)
            if not (
                np.isfinite(cy + cz)
                and (cy - ey[o1]) ** 2 + (cz - ez[o1]) ** 2 <= r2
                and (cy - ey[o2]) ** 2 + (cz - ez[o2]) ** 2 <= r2
                and _behind(cy, cz, mid[0][0], mid[0][1], mid[0][2], mid[0][3])
                and _behind(cy, cz, mid[1][0], mid[1][1], mid[1][2], mid[1][3])
            ):
                continue
            found, best_y, best_z = True, cy, cz
    if found:
        return best_y, best_z, False
    for k in range(2):  # resting on track k: its edges' circles, then the top of each
        a, b = 2 * k, 2 * k + 1
        c0y, c0z, c1y, c1z = _circle_pair(ey[a], ez[a], ey[b], ez[b], R)
        for c in range(4):
            if c == 0:
                cy, cz = c0y, c0z
            elif c == 1:
                cy, cz = c1y, c1z
            elif c == 2:
                cy, cz = ey[a], ez[a] + R
            else:
                cy, cz = ey[b], ez[b] + R
            if found and not cz > best_z:
                continue
            if not (np.isfinite(cy + cz) and _behind(cy, cz, *mid[k])):
                continue
            inside = True
            for e in range(4):
                inside = inside and (cy - ey[e]) ** 2 + (cz - ez[e]) ** 2 <= r2
            if inside:
                found, best_y, best_z = True, cy, cz
    if found:
        return best_y, best_z, False
    return (ey[0] + ey[1] + ey[2] + ey[3]) / 4, (ez[0] + ez[1] + ez[2] + ez[3]) / 4, True


@njit(**_JIT)
def _balance(ey, ez, tz):
    """``_balance``: the sideways shift giving both tracks the same farthest-edge distance."""
    e0, e1, e2, e3 = ez[0] + tz, ez[1] + tz, ez[2] + tz, ez[3] + tz
    zs = (e0, e1, e2, e3)
    best, y_out = np.inf, 0.0
    for i in range(2):
        for j in range(2, 4):
            ay, az, by, bz = ey[i], zs[i], ey[j], zs[j]
            y = ((by * by + bz * bz) - (ay * ay + az * az)) / (2.0 * (ay - by))
            if not np.isfinite(y):
                y = 0.0
            r0 = (ey[0] + y) ** 2 + e0 * e0
            r1 = (ey[1] + y) ** 2 + e1 * e1
            r2 = (ey[2] + y) ** 2 + e2 * e2
            r3 = (ey[3] + y) ** 2 + e3 * e3
            err = np.abs(np.sqrt(_max(r0, r1)) - np.sqrt(_max(r2, r3)))
            if err < best:
                best, y_out = err, y
    return y_out


@njit(**_JIT)
def _axis_distance(cy, cz, uy, uz, vy, vz, a, b):
    """``_Rects.axis_distance``: signed distance of the body axis to a rectangle."""
    qu = np.abs(cy * uy + cz * uz) - a
    qv = np.abs(cy * vy + cz * vz) - b
    outside = np.sqrt(_max(qu, 0.0) ** 2 + _max(qv, 0.0) ** 2)
    return outside + _min(_max(qu, qv), 0.0)


@njit(**_JIT)
def _wall_code(y, z, k):
    """``_wall_code`` of one direction."""
    if np.abs(z) >= k * np.abs(y):
        return 1 if z >= 0 else 0
    return 3 if y <= 0 else 2


@njit(**_JIT)
def _in_limits(q, lo, hi):
    """``joints_within_limits`` of one row: six drives, then the two ring spreads."""
    ok = True
    for k in range(6):
        ok &= (q[k] >= lo[k]) & (q[k] <= hi[k])
    for f, k in ((0, 6), (3, 7)):
        s = q[f] - q[f + 1]
        ok &= (s >= lo[k]) & (s <= hi[k])
    return ok


# Output columns: every float of a row in one (N, 55) array, every flag in one (N, 7) array;
# the result's arrays are views of their columns (the shapes of the numpy kernel's arrays).
_FLOATS = (
    ("min_clearance", ()),
    ("clearance", (11,)),
    ("part_clearance", (11,)),
    ("self_clearance", (7,)),
    ("track_gap", (2,)),
    ("track_angle_error", (2,)),
    ("track_edges", (2, 2, 2)),
    ("track_edge_clearance", (2, 2)),
    ("track_normal", (2, 2)),
    ("com", (2,)),
    ("body_pose", (3,)),
)
_FLAGS = (
    ("fits", ()),
    ("valid", ()),
    ("interference", ()),
    ("stable", ()),
    ("track_in_contact", (2,)),
    ("no_settle", ()),
)


def _offsets(columns):
    out, at = {}, 0
    for name, shape in columns:
        out[name] = at
        at += math.prod(shape)
    return out, at


_AT, _N_FLOATS = _offsets(_FLOATS)
_MIN, _CLEAR, _PART, _SELF = (
    _AT[k] for k in ("min_clearance", "clearance", "part_clearance", "self_clearance")
)
_GAP, _ANGLE, _EDGES, _EDGE_CL = (
    _AT[k] for k in ("track_gap", "track_angle_error", "track_edges", "track_edge_clearance")
)
_NORMAL, _COM, _POSE = (_AT[k] for k in ("track_normal", "com", "body_pose"))
_AT_FLAG, _N_FLAGS = _offsets(_FLAGS)
_FITS, _VALID, _INTERFERENCE, _STABLE, _CONTACT, _NO_SETTLE = (_AT_FLAG[k] for k, _ in _FLAGS)


@njit(inline="always", **_JIT)
def _row(i, q, hw, hh, R, r2, g, lo, hi, circular, resting, tol, angle_tol, kw, cos2a, F, B, W):
    """The fit check of row i into row i of the outputs: floats F, flags B, wall codes W (the
    columns: ``_FLOATS``, ``_FLAGS``)."""
    rp, la, w, H, hp, aw = g[0], g[1], g[2], g[3], g[4], g[5]
    m_front, m_rear, mt, mtot, r_body, r_ring, r_ext = g[6], g[7], g[8], g[9], g[10], g[11], g[12]
    L = _side(q[i, 0], q[i, 1], q[i, 2], 1.0, rp, la, w, H, hp)
    Rr = _side(q[i, 3], q[i, 4], q[i, 5], -1.0, rp, la, w, H, hp)
    sides = (L, Rr)
    half, bh = 0.5 * w, 0.5 * H
    ey = (L[1][0], L[1][2], Rr[1][0], Rr[1][2])
    ez = (L[1][1], L[1][3], Rr[1][1], Rr[1][3])
    mid = ((L[0][6], L[0][7], L[0][0], L[0][1]), (Rr[0][6], Rr[0][7], Rr[0][0], Rr[0][1]))
    # arms: left front, left rear, right front, right rear (ring pivots P, then the rectangle)
    arms = (
        _arm(L[0][4], L[0][5], rp * L[3][0], -rp * L[3][1], 1.0, la, aw),
        _arm(L[0][4], L[0][5], rp * L[3][2], -rp * L[3][3], 1.0, la, aw),
        _arm(Rr[0][4], Rr[0][5], -rp * Rr[3][0], -rp * Rr[3][1], -1.0, la, aw),
        _arm(Rr[0][4], Rr[0][5], -rp * Rr[3][2], -rp * Rr[3][3], -1.0, la, aw),
    )
    masses = (m_front, m_rear, m_front, m_rear)
    acy = masses[0] * arms[0][0] + masses[1] * arms[1][0]
    acz = masses[0] * arms[0][1] + masses[1] * arms[1][1]
    for k in range(2, 4):
        acy += masses[k] * arms[k][0]
        acz += masses[k] * arms[k][1]
    com_y = (mt * (L[1][4] + Rr[1][4]) + acy) / mtot
    com_z = (mt * (L[1][5] + Rr[1][5]) + acz) / mtot

    # --- placement (_Placement)
    rolled, none, psi, cs, sn = False, False, 0.0, 1.0, 0.0
    if resting and circular:
        cy, cz, none = _settle(ey, ez, mid, hw[i], r2[i])
        vy, vz = com_y - cy, com_z - cz
        norm = np.sqrt(vy * vy + vz * vz)
        if norm > 1e-12:  # else upright: ψ = 0 (wrapped: (0 + π) mod 2π − π = 0 exactly)
            psi = (-0.5 * math.pi - np.arctan2(vz, vy) + math.pi) % (2 * math.pi) - math.pi
            cs, sn = -vz / norm, -vy / norm
        rolled = True
        oy, oz = cy, cz
        ty = -(cs * cy - sn * cz)
        tz = -(sn * cy + cs * cz)
    else:
        ext_lo, ext_hi = 0.0, 0.0
        if resting or not circular:  # the extent of the tracks, the arms and a circle
            ax = 0 if resting else 1  # along y (resting in a duct) or z (pressing in a duct)
            t_lo, t_hi, a_lo, a_hi = np.inf, -np.inf, np.inf, -np.inf
            for k in range(2):
                S = sides[k]
                tc = S[1][4 + ax]
                tr = half * np.abs(S[0][2 + ax]) + bh * np.abs(S[0][ax])
                t_lo = tc - tr if k == 0 else _min(t_lo, tc - tr)
                t_hi = tc + tr if k == 0 else _max(t_hi, tc + tr)
            for k in range(4):
                A = arms[k]
                ar = A[6] * np.abs(A[2 + ax]) + A[7] * np.abs(A[4 + ax])
                a_lo = A[ax] - ar if k == 0 else _min(a_lo, A[ax] - ar)
                a_hi = A[ax] + ar if k == 0 else _max(a_hi, A[ax] + ar)
            ext_lo = _min(_min(t_lo, a_lo), -r_ext)
            ext_hi = _max(_max(t_hi, a_hi), r_ext)
        if resting:  # duct
            ty = -0.5 * (ext_lo + ext_hi)
            tz = -hh[i] - _min(_min(ez[0], ez[1]), _min(ez[2], ez[3]))
        elif not circular:
            y_hi = _max(_max(ey[0], ey[1]), _max(ey[2], ey[3]))
            y_lo = _min(_min(ey[0], ey[1]), _min(ey[2], ey[3]))
            ty = -0.5 * (y_hi + y_lo)
            tz = -0.5 * (ext_lo + ext_hi)
        else:
            tz = -(ez[0] + ez[1] + ez[2] + ez[3]) / 4
            ty = _balance(ey, ez, tz)
        oy, oz = -ty, -tz

    # --- wall clearances: body and rings, arms, track tops (part order of fit_kernel)
    if circular:
        c_axis = R[i] - np.sqrt(ty * ty + tz * tz)
    else:
        c_axis = _min(hw[i] - np.abs(ty), hh[i] - np.abs(tz))
    F[i, _PART + 0] = c_axis - r_body
    for k in range(1, 5):
        F[i, _PART + k] = c_axis - r_ring
    for k in range(4):
        cy, cz, uy, uz, vy, vz, a, b = arms[k]
        if circular:
            dy, dz = cy - oy, cz - oz
            pu = dy * uy + dz * uz
            pv = dy * vy + dz * vz
            far = dy * dy + dz * dz + (a * a + b * b) + 2.0 * (a * np.abs(pu) + b * np.abs(pv))
            F[i, _PART + 5 + k] = R[i] - np.sqrt(far)
        else:
            py, pz = cy + ty, cz + tz
            cl_y = hw[i] - (np.abs(py) + (a * np.abs(uy) + b * np.abs(vy)))
            cl_z = hh[i] - (np.abs(pz) + (a * np.abs(uz) + b * np.abs(vz)))
            F[i, _PART + 5 + k] = _min(cl_y, cl_z)
    for k in range(2):
        t0y, t0z, t1y, t1z = sides[k][2]
        if circular:
            top0 = R[i] - np.sqrt((t0y - oy) ** 2 + (t0z - oz) ** 2)
            top1 = R[i] - np.sqrt((t1y - oy) ** 2 + (t1z - oz) ** 2)
        else:  # a duct: never rolled
            top0 = _min(hw[i] - np.abs(t0y + ty), hh[i] - np.abs(t0z + tz))
            top1 = _min(hw[i] - np.abs(t1y + ty), hh[i] - np.abs(t1z + tz))
        F[i, _PART + 9 + k] = _min(top0, top1)

    # --- tracks: running-surface edges, gap, tilt, wall
    for k in range(2):
        S = sides[k]
        bny, bnz = S[0][0], S[0][1]
        if rolled:
            ny, nz = cs * bny - sn * bnz, sn * bny + cs * bnz
        else:
            ny, nz = bny, bnz
        code = _wall_code(ny, nz, kw)
        W[i, k] = code
        F[i, _NORMAL + 2 * k + 0], F[i, _NORMAL + 2 * k + 1] = ny, nz
        pts = (S[1][0], S[1][1], S[1][2], S[1][3])
        for e in range(2):
            y, z = pts[2 * e], pts[2 * e + 1]
            if rolled:
                F[i, _EDGES + 4 * k + 2 * e + 0] = cs * y - sn * z + ty
                F[i, _EDGES + 4 * k + 2 * e + 1] = sn * y + cs * z + tz
            else:
                F[i, _EDGES + 4 * k + 2 * e + 0] = y + ty
                F[i, _EDGES + 4 * k + 2 * e + 1] = z + tz
        if circular:
            for e in range(2):
                y, z = pts[2 * e], pts[2 * e + 1]
                F[i, _EDGE_CL + 2 * k + e] = R[i] - np.sqrt((y - oy) ** 2 + (z - oz) ** 2)
            ry, rz = S[0][6] - oy, S[0][7] - oz
            angle = np.arctan2(ry * bnz - rz * bny, ry * bny + rz * bnz)
            if ry * ry + rz * rz == 0:
                angle = math.pi
        else:
            vertical = code < 2
            wny = (not vertical) * (1.0 - 2.0 * (code == 3))
            wnz = vertical * (2.0 * code - 1.0)
            limit = hw[i] + vertical * (hh[i] - hw[i])
            for e in range(2):
                F[i, _EDGE_CL + 2 * k + e] = limit - (
                    F[i, _EDGES + 4 * k + 2 * e + 0] * wny + F[i, _EDGES + 4 * k + 2 * e + 1] * wnz
                )
            angle = np.arctan2(wny * nz - wnz * ny, wny * ny + wnz * nz)
        if angle != angle:
            angle = math.pi
        F[i, _ANGLE + k] = angle
        g_k = _min(F[i, _EDGE_CL + 2 * k + 0], F[i, _EDGE_CL + 2 * k + 1])
        F[i, _GAP + k] = g_k
        B[i, _CONTACT + k] = (np.abs(g_k) <= tol) & (np.abs(angle) <= angle_tol)

    # --- self clearances (body frame): tracks apart (SAT), tracks and arms to the body
    dy, dz = Rr[1][4] - L[1][4], Rr[1][5] - L[1][5]
    best = 0.0
    for k in range(2):
        own_s, other_s = sides[k][0], sides[1 - k][0]
        for m in range(2):  # the axis u = t (own half) then v = n (own half height)
            ay, az = (own_s[2], own_s[3]) if m == 0 else (own_s[0], own_s[1])
            own = half if m == 0 else bh
            other = half * np.abs(other_s[2] * ay + other_s[3] * az) + bh * np.abs(
                other_s[0] * ay + other_s[1] * az
            )
            sep = np.abs(dy * ay + dz * az) - own - other
            best = sep if (k == 0 and m == 0) else _max(best, sep)
    F[i, _SELF + 0] = best
    for k in range(2):
        S = sides[k]
        F[i, _SELF + 1 + k] = (
            _axis_distance(S[1][4], S[1][5], S[0][2], S[0][3], S[0][0], S[0][1], half, bh) - r_body
        )
    for k in range(4):
        A = arms[k]
        F[i, _SELF + 3 + k] = (
            _axis_distance(A[0], A[1], A[2], A[3], A[4], A[5], A[6], A[7]) - r_body
        )

    # --- verdict (part_verdicts, then the stance)
    for k in range(11):
        F[i, _CLEAR + k] = F[i, _PART + k]
    for k in range(7):  # SELF_NAMES' pairs: tracks; each track and the body; each arm and the body
        a, b = _SELF_A[k], _SELF_B[k]
        F[i, _CLEAR + a] = _min(F[i, _CLEAR + a], F[i, _SELF + k])
        F[i, _CLEAR + b] = _min(F[i, _CLEAR + b], F[i, _SELF + k])
    for k in range(2):
        over = F[i, _GAP + k] + tol
        F[i, _CLEAR + 9 + k] = _min(F[i, _CLEAR + 9 + k], over if over < -EPS else np.inf)
    least = F[i, _CLEAR + 0]
    for k in range(1, 11):
        least = _min(least, F[i, _CLEAR + k])
    F[i, _MIN] = least
    ok = _in_limits(q[i], lo, hi)
    B[i, _VALID] = ok
    bad = least < -EPS
    B[i, _INTERFERENCE] = bad
    both = B[i, _CONTACT + 0] & B[i, _CONTACT + 1]
    B[i, _FITS] = ok & (not bad) & both
    if rolled:
        F[i, _COM + 0] = cs * com_y - sn * com_z + ty
        F[i, _COM + 1] = sn * com_y + cs * com_z + tz
    else:
        F[i, _COM + 0] = com_y + ty
        F[i, _COM + 1] = com_z + tz
    # the stance, from the pipe-frame normals, wall codes and edges written above
    ny0, nz0, ny1, nz1 = F[i, _NORMAL], F[i, _NORMAL + 1], F[i, _NORMAL + 2], F[i, _NORMAL + 3]
    if resting:  # both running surfaces face the lower half, the CoM between their middles
        mid0 = 0.5 * (F[i, _EDGES + 0] + F[i, _EDGES + 2])
        mid1 = 0.5 * (F[i, _EDGES + 4] + F[i, _EDGES + 6])
        m_lo, m_hi = _min(mid0, mid1), _max(mid0, mid1)
        down = (nz0 < 0) & (nz1 < 0)
        if not circular:
            down &= (W[i, 0] == 0) & (W[i, 1] == 0)
        B[i, _STABLE] = both & down & (F[i, _COM + 0] > m_lo) & (F[i, _COM + 0] < m_hi)
    else:  # both on opposite walls
        opposite = ny0 * ny1 + nz0 * nz1 < -cos2a
        B[i, _STABLE] = both & opposite & (W[i, 0] != W[i, 1])
    F[i, _POSE + 0], F[i, _POSE + 1], F[i, _POSE + 2] = ty, tz, psi
    B[i, _NO_SETTLE] = none


# SELF_NAMES' pairs as indices into PART_NAMES (fit_kernel.SELF_PARTS; a test compares them)
_SELF_A = (9, 9, 10, 5, 6, 7, 8)
_SELF_B = (10, 0, 0, 0, 0, 0, 0)


@njit(**_JIT)
def _rows(q, hw, hh, R, r2, g, lo, hi, circular, resting, tol, angle_tol, kw, cos2a, F, B, W):
    """Every row (the row's body inlined into the loop: no call and no reference counting of
    the arrays per row).  Serial: the server's threads may call it at once, and on two cores
    the other requests and the heavy workers have the second one."""
    for i in range(q.shape[0]):
        _row(i, q, hw, hh, R, r2, g, lo, hi, circular, resting, tol, angle_tol, kw, cos2a, F, B, W)


_TAN_28 = math.tan(math.radians(28.0))


def fit_rows(mech: Mechanism, q, pipe, mode: str, tol: float, angle_tol: float) -> dict:
    """The arrays of :func:`.fit_kernel.kernel` (without ``details``) for joint rows q (N, 6)
    in ``pipe`` (a ``Pipe`` or ``fit_batches.PipeRows``: one size per row) and ``mode``."""
    q = np.ascontiguousarray(q, dtype=np.float64)
    n = len(q)
    circular = pipe.shape == "circular"
    hw, hh = pipe.half_extents
    radius = 0.5 * pipe.diameter if circular else 0.0
    r2 = (hw * (1 + 1e-12) + 1e-12) ** 2  # the same expressions as fit_kernel, then per row

    def rows(x):
        return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=np.float64), (n,)))

    g = np.array(
        [
            mech.ring_pivot_radius,
            mech.arm_length,
            mech.track_width,
            mech.track_height,
            mech.pivot_height,
            mech.arm_width,
            mech.arm_mass + mech.servo_mass,
            mech.arm_mass,
            mech.track_mass,
            mech.total_mass,
            mech.body_radius,
            mech.ring_radius,
            max(mech.ring_radius, mech.body_radius),
        ]
    )
    lim = joint_limits(mech)
    bounds = [lim[name] for name in JOINT_NAMES] + [spread_limits(mech)] * 2
    lo = np.array([b[0] - LIMIT_TOL for b in bounds])
    hi = np.array([b[1] + LIMIT_TOL for b in bounds])
    F = np.empty((n, _N_FLOATS))
    B = np.empty((n, _N_FLAGS), dtype=np.bool_)
    W = np.empty((n, 2), dtype=np.intp)
    args = (
        q,
        rows(hw),
        rows(hh),
        rows(radius),
        rows(r2),
        g,
        lo,
        hi,
        circular,
        mode == "resting",
        float(tol),
        float(angle_tol),
        1.0 if pipe.shape == "rectangular" else _TAN_28,
        math.cos(2 * angle_tol),
        F,
        B,
        W,
    )
    _rows(*args)
    res = _columns(F, _FLOATS, _AT) | _columns(B, _FLAGS, _AT_FLAG)
    res["track_wall"] = W
    return {key: res[key] for key in _ORDER}


_ORDER = (
    "fits",
    "valid",
    "interference",
    "stable",
    "min_clearance",
    "clearance",
    "part_clearance",
    "self_clearance",
    "track_gap",
    "track_angle_error",
    "track_wall",
    "track_in_contact",
    "track_edges",
    "track_edge_clearance",
    "track_normal",
    "com",
    "body_pose",
    "no_settle",
)
"""The keys in the numpy kernel's order."""


def _columns(table, columns, at) -> dict:
    n = len(table)
    return {
        name: table[:, at[name] : at[name] + math.prod(shape)].reshape(n, *shape)
        if shape
        else table[:, at[name]]
        for name, shape in columns
    }
