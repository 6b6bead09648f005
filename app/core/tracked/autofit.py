"""Auto-fit: drive angles that put both tracks on the wall (paper section 6, Figs 7, 8).

Closed-form pose families (``docs/mechanism.md``), searched with the vectorized fit check:

* resting in a circular pipe (radius R): both tracks symmetric, tangent to the wall at the
  angle θ from the bottom, each touching with both running-surface edges, so the surface
  centre is at ``h = √(R² − (w/2)²)`` from the pipe axis and the track pivot at
  ``d = h − pivot_height``.  With the body axis a height e above the pipe axis the pivot is
  at ``q = (d sin θ, −d cos θ − e)`` from the body axis, so μ = atan2(q_y, −q_z), ρ = |q|,
  τ = θ → drives by :func:`~.mechanism.joints_for_track_pose`.  Free: (θ, e).
* resting in a duct: tracks flat on the floor (τ = 0) at ±Y, the body a height above the
  pivots; free: (Y, body height).
* pressing (vertical pipes): parallel extension - the tracks face ±y (μ = τ = 90°) with the
  running surfaces at ±E/2, E/2 = √(R² − (w/2)²) (circular) or W/2 (duct): one closed form.

For the resting families the stance (θ or Y) is maximised subject to a *slack* ≥ ``margin``
(the smallest of all part and self clearances and of the joint-limit margins, expressed as
lengths); if no pose has that margin, the widest pose with slack ≥ 0 is taken; the free
height is chosen for the largest slack at that stance.  Work is bounded: a 32 × 12 grid and
a refinement of 24 × 12 (about 750 fit checks in four vectorized calls); each margin is
interpolated between grid heights (:func:`_best_free`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from app.core.errors import FieldError

from .fit import ANGLE_TOL, GAP_TOL, FitResult, check_fit, check_fit_batch, resolve_mode
from .fit_batches import run_search
from .mechanism import (
    Joints,
    Mechanism,
    check_joints,
    joint_limits,
    joints_for_track_pose,
)
from .pipes import Pipe, check_pipe_for_track

__all__ = ["AutofitResult", "MAX_WALL_ANGLE", "autofit", "pose_family", "slack"]

MAX_WALL_ANGLE = math.radians(60.0)
"""Largest angle of a resting track from the pipe bottom: beyond it each track's normal
force exceeds the robot's weight and the stance becomes a wedge."""

_N_STANCE, _N_FREE, _N_FINE = 32, 12, 24


@dataclass(frozen=True)
class AutofitResult:
    """``joints`` and the ``fit`` of the found pose (None if none exists), a ``message``,
    the ``stance`` parameter (θ rad, Y m or E m) and the ``slack`` (m)."""

    joints: Joints | None
    fit: FitResult | None
    message: str
    stance: float | None = None
    slack: float | None = None

    def to_dict(self) -> dict:
        """JSON-ready dict: the typed :class:`~app.core.tracked.reports.AutofitReport` dumped."""
        from .reports import AutofitReport

        return AutofitReport.model_validate(self).model_dump(mode="json")


@lru_cache(maxsize=64)
def _limits(mech: Mechanism) -> tuple[np.ndarray, np.ndarray, tuple[float, float]]:
    """The joint limits as columns (6, 1) and ``mech.rho_range``, once per mechanism (the
    searches ask for them on every check)."""
    lo, hi = np.array(list(joint_limits(mech).values())).T[..., None]
    lo.setflags(write=False)
    hi.setflags(write=False)
    return lo, hi, mech.rho_range


def _components(mech: Mechanism, q: np.ndarray, res: dict):
    """Margins (C, N) (m; a row per margin, so that the minimum over them runs along rows)
    whose minimum is the slack, and a validity flag (N,): part and self clearances, the
    joint-limit margins (ring and arm angles times the ring pivot radius) and the ρ margins
    of the spread stops.  Valid: both tracks in contact, stable, fits apart from the
    margins."""
    qT = np.atleast_2d(q).T  # a row per joint
    lo, hi, (r_lo, r_hi) = _limits(mech)
    spread = qT[[0, 3]] - qT[[1, 4]]  # left, right: front ring − rear ring
    rho = np.where(spread > 0, mech.rho_from_half_spread(0.5 * spread), -1.0)
    rows = [
        res["part_clearance"].T,
        res["self_clearance"].T,
        mech.ring_pivot_radius * np.minimum(qT - lo, hi - qT),
        rho[:1] - r_lo,
        r_hi - rho[:1],
        rho[1:] - r_lo,
        r_hi - rho[1:],
    ]
    comp = np.nan_to_num(np.concatenate(rows, 0), copy=False, nan=-1.0)
    gap = res["track_gap"]
    contact = res["track_in_contact"]
    valid = (
        contact[:, 0] & contact[:, 1] & res["stable"] & (gap[:, 0] >= -1e-9) & (gap[:, 1] >= -1e-9)
    )
    return comp, valid


def slack(mech: Mechanism, q: np.ndarray, res: dict) -> np.ndarray:
    """Smallest margin (m) of a batch result (:func:`_components`); a pose whose tracks are
    not both in contact, or that is not stable, gets at most −1 mm."""
    comp, valid = _components(mech, q, res)
    s = comp.min(0)
    return np.where(valid, s, np.minimum(s, -1e-3))


def _sym(fr, rr, arm):
    fr, rr, arm = np.broadcast_arrays(fr, rr, arm)
    return np.stack([fr, rr, arm, fr, rr, arm], -1)


def pose_family(mech: Mechanism, pipe: Pipe, mode: str, stance, free) -> np.ndarray:
    """Joint rows (…, 6) of the symmetric pose family of ``mode`` (module docstring) for
    the stance (θ or Y; ignored when pressing) and the free parameter (e or the body height
    above the pivots; pressing: the extension E)."""
    w, hp = mech.track_width, mech.pivot_height
    stance = np.asarray(stance, dtype=float)
    free = np.asarray(free, dtype=float)
    if mode == "pressing":
        rho = free / 2 - hp
        return _sym(*joints_for_track_pose(mech, math.pi / 2, rho, math.pi / 2))
    if pipe.shape == "circular":
        R = pipe.diameter / 2
        d = math.sqrt(max(R**2 - (w / 2) ** 2, 0.0)) - hp
        qy = d * np.sin(stance)
        qz = -d * np.cos(stance) - free
        tau = stance
    else:
        qy = stance
        qz = -free
        tau = np.zeros_like(stance)
    mu = np.arctan2(qy, -qz)
    rho = np.hypot(qy, qz)
    return _sym(*joints_for_track_pose(mech, mu, rho, tau + 0 * mu))


def _free_range(mech: Mechanism, pipe: Pipe, stance: np.ndarray):
    """Interval of the free parameter where ρ is within the spread limits (NaN if empty)."""
    r_lo, r_hi = _limits(mech)[2]
    if pipe.shape == "circular":
        R = pipe.diameter / 2
        d = math.sqrt(max(R**2 - (mech.track_width / 2) ** 2, 0.0)) - mech.pivot_height
        lat = d * np.sin(stance)
        base = -d * np.cos(stance)
    else:
        lat = stance
        base = np.zeros_like(stance)
    with np.errstate(invalid="ignore"):
        lo = base + np.sqrt(np.maximum(r_lo**2 - lat**2, 0.0))
        hi = base + np.sqrt(r_hi**2 - lat**2)
    return lo, hi


def _stance_range(mech: Mechanism, pipe: Pipe, max_wall_angle: float):
    if pipe.shape == "circular":
        return math.radians(1.0), max_wall_angle
    hw, _ = pipe.half_extents
    return mech.track_width / 2, max(hw - mech.track_width / 2, mech.track_width / 2)


_UPSAMPLE = 8


def _best_free(mech, pipe, mode, stances, n_free, tol, angle_tol):
    """For each stance: the best slack over the free parameter and where (and the grid)
    (:func:`_best_free_search` run alone)."""
    return run_search(mech, _best_free_search(mech, pipe, mode, stances, n_free), tol, angle_tol)


def _best_free_search(mech, pipe, mode, stances, n_free):
    """The search of :func:`_best_free` (a :mod:`.fit_batches` search).

    The margins (:func:`_components`) are evaluated on a grid of ``n_free`` values and each
    margin is interpolated linearly between neighbouring grid points (they are smooth; their
    minimum has kinks where the binding constraint changes), ``_UPSAMPLE`` points per
    interval - one vectorized fit check for all stances."""
    stances = np.asarray(stances, dtype=float)
    lo, hi = _free_range(mech, pipe, stances)
    t = np.linspace(0.0, 1.0, n_free)
    free = lo[:, None] + (hi - lo)[:, None] * t[None, :]
    ok = np.isfinite(free)
    S = np.repeat(stances[:, None], n_free, 1)
    comp = None
    valid = np.zeros(free.shape, dtype=bool)
    if ok.any():
        q = pose_family(mech, pipe, mode, S[ok], free[ok])
        res = yield pipe, q, mode
        c, v = _components(mech, q, res)
        comp = np.full((len(c),) + free.shape, -1.0)  # (C, S, F): a margin per row
        comp[:, ok] = c
        valid[ok] = v
    if comp is None:
        nan = np.full(len(stances), np.nan)
        return np.full(len(stances), -np.inf), nan, free, np.full(free.shape, -np.inf)
    grid_min = comp.min(0)
    grid_sl = np.where(valid, grid_min, np.minimum(grid_min, -1e-3))
    grid_sl[~ok] = -np.inf
    # interpolation between valid neighbours
    u = np.arange(_UPSAMPLE) / _UPSAMPLE
    left, right = comp[:, :, :-1], comp[:, :, 1:]  # (C, S, F-1)
    # Between two grid points the interpolated minimum is at most ``upper``, the smallest of
    # the margins' larger ends.  Only intervals where that can reach the stance's best grid
    # slack can hold the stance's best (the first best wins, interpolated points first), and
    # only margins whose smaller end is within ``upper`` can be the minimum there: the rest
    # are not interpolated (the same best slack and place, less work).
    upper = np.maximum(left, right).min(0)  # (S, F-1)
    pair_ok = valid[:, :-1] & valid[:, 1:]
    hot = pair_ok & (upper >= grid_sl.max(1)[:, None])
    mid_sl = np.full((*hot.shape, _UPSAMPLE), -np.inf)  # (S, F-1, U)
    if hot.any():
        lh, rh = left[:, hot], right[:, hot]  # (C, K)
        binding = (np.minimum(lh, rh) <= upper[hot]).any(axis=1)
        w = u[:, None, None]  # (U, 1, 1) against (C, K): all upsampled points at once
        mid_sl[hot] = ((1 - w) * lh[binding] + w * rh[binding]).min(1).T
    mid_free = (1 - u) * free[:, :-1, None] + u * free[:, 1:, None]
    all_sl = np.concatenate([mid_sl.reshape(len(stances), -1), grid_sl], 1)
    all_free = np.concatenate([mid_free.reshape(len(stances), -1), free], 1)
    k = np.argmax(all_sl, axis=1)
    rows = np.arange(len(stances))
    return all_sl[rows, k], all_free[rows, k], free, grid_sl


def max_slack(mech, pipe, *, tol=GAP_TOL, angle_tol=ANGLE_TOL, max_wall_angle=MAX_WALL_ANGLE):
    """Largest slack of any resting pose on the stance grid: (slack, stance, free)."""
    return run_search(mech, max_slack_search(mech, pipe, max_wall_angle), tol, angle_tol)


def max_slack_search(mech, pipe, max_wall_angle=MAX_WALL_ANGLE):
    """The search of :func:`max_slack` (for :func:`.fit_batches.run_searches`)."""
    a, b = _stance_range(mech, pipe, max_wall_angle)
    stances = np.linspace(a, b, _N_STANCE)
    best, free, _, _ = yield from _best_free_search(mech, pipe, "resting", stances, _N_FREE)
    i = int(np.argmax(best))
    return float(best[i]), float(stances[i]), float(free[i])


def _verify(mech, pipe, cands, need):
    """Widest of the candidate (stance, free, step) triples whose pose really has slack ≥
    need, trying nine free values within ± half a grid step (one vectorized check)."""
    cands = sorted(cands, key=lambda c: -c[0])[:8]
    if not cands:
        return None
    off = np.linspace(-0.5, 0.5, 9)
    st = np.repeat([c[0] for c in cands], len(off))
    fr = np.concatenate([c[1] + off * c[2] for c in cands])
    lo, hi = _free_range(mech, pipe, st)
    fr = np.clip(fr, lo, hi)
    q = pose_family(mech, pipe, "resting", st, fr)
    res = yield pipe, q, "resting"
    sl = np.where(res["fits"], np.nan_to_num(slack(mech, q, res), nan=-np.inf), -np.inf)
    sl = sl.reshape(len(cands), len(off))
    for k, c in enumerate(cands):
        j = int(np.argmax(sl[k]))
        if sl[k, j] >= need:
            return float(c[0]), float(fr[k * len(off) + j]), float(sl[k, j])
    return None


def search_resting(mech, pipe, *, margin, tol, angle_tol, max_wall_angle):
    """(stance, free, slack) of the widest resting pose with slack ≥ ``margin`` (else ≥ 0),
    None if none (:func:`resting_search` run alone)."""
    search = resting_search(mech, pipe, margin=margin, max_wall_angle=max_wall_angle)
    return run_search(mech, search, tol, angle_tol)


def resting_search(mech, pipe, *, margin, max_wall_angle):
    """The search of :func:`search_resting` (for :func:`.fit_batches.run_searches`).

    A grid of 32 stances, then a finer grid of 24 stances between the last feasible one and
    the next (about 0.08° or 0.15 mm resolution); the widest candidates are verified by the
    fit check itself (:func:`_verify`)."""
    a, b = _stance_range(mech, pipe, max_wall_angle)
    stances = np.linspace(a, b, _N_STANCE)
    best, free, _, _ = yield from _best_free_search(mech, pipe, "resting", stances, _N_FREE)
    lo_f, hi_f = _free_range(mech, pipe, stances)
    step = np.nan_to_num((hi_f - lo_f) / (_N_FREE - 1))
    if not np.any(best >= 0.0):
        # a feasible band narrower than the stance grid: look around the best stance
        i = int(np.argmax(best))
        if best[i] > -3e-3:
            fine = np.linspace(
                stances[max(i - 1, 0)], stances[min(i + 1, len(stances) - 1)], _N_FINE
            )
            fb, ff, _, _ = yield from _best_free_search(mech, pipe, "resting", fine, _N_FREE)
            l2, h2 = _free_range(mech, pipe, fine)
            stances = np.concatenate([stances, fine])
            best, free = np.concatenate([best, fb]), np.concatenate([free, ff])
            step = np.concatenate([step, np.nan_to_num((h2 - l2) / (_N_FREE - 1))])
            order = np.argsort(stances)
            stances, best, free, step = stances[order], best[order], free[order], step[order]
    for need in dict.fromkeys((margin, 0.0)):  # margin 0: one pass, not the same twice
        idx = np.nonzero(best >= need)[0]
        if not len(idx):
            continue
        cands = [(stances[k], free[k], step[k]) for k in idx]
        i = idx[-1]
        lo, hi = stances[i], (stances[i + 1] if i + 1 < len(stances) else None)
        for _ in range(1):
            if hi is None:
                break
            fine = np.linspace(lo, hi, _N_FINE + 2)[1:-1]
            fb, ff, _, _ = yield from _best_free_search(mech, pipe, "resting", fine, _N_FREE)
            l2, h2 = _free_range(mech, pipe, fine)
            good = np.nonzero(fb >= need)[0]
            cands += [(fine[k], ff[k], (h2[k] - l2[k]) / (_N_FREE - 1)) for k in good]
            if len(good):
                j = good[-1]
                lo, hi = fine[j], (fine[j + 1] if j + 1 < len(fine) else hi)
            else:
                hi = fine[0]
        found = yield from _verify(mech, pipe, cands, need)
        if found is not None:
            return found
    return None


def pressing_extension(mech: Mechanism, pipe: Pipe) -> float:
    """Distance E between the running surfaces when both press opposite walls (±y)."""
    if pipe.shape == "circular":
        R = pipe.diameter / 2
        return 2 * math.sqrt(max(R**2 - (mech.track_width / 2) ** 2, 0.0))
    return pipe.width


def autofit(
    mech: Mechanism,
    pipe: Pipe,
    *,
    mode: str | None = None,
    margin: float = 0.002,
    tol: float = GAP_TOL,
    angle_tol: float = ANGLE_TOL,
    max_wall_angle: float = MAX_WALL_ANGLE,
) -> AutofitResult:
    """Joint angles that put both tracks on the wall of ``pipe`` (module docstring)."""
    check_pipe_for_track(pipe, mech.track_width, mech.track_height)
    if not (math.isfinite(margin) and 0 <= margin <= 0.05):
        raise FieldError(("margin",), f"margin: {margin} must be within [0, 0.05] m")
    if not (math.isfinite(max_wall_angle) and 0 < max_wall_angle < math.pi / 2):
        raise FieldError(("max_wall_angle",), "max_wall_angle: must be within (0, π/2)")
    m = resolve_mode(pipe, mode)
    if m == "pressing":
        E = pressing_extension(mech, pipe)
        r_lo, r_hi = mech.rho_range
        e_lo, e_hi = 2 * (r_lo + mech.pivot_height), 2 * (r_hi + mech.pivot_height)
        if not (e_lo - 1e-12 <= E <= e_hi + 1e-12):
            return AutofitResult(
                None,
                None,
                f"the tracks must be {E * 1e3:.1f} mm apart to press on opposite walls; the "
                f"parallel extension of the mechanism is {e_lo * 1e3:.1f}–{e_hi * 1e3:.1f} mm",
            )
        q = pose_family(mech, pipe, m, 0.0, min(max(E, e_lo), e_hi))
        j = Joints.from_array(q)
        fit = check_fit(mech, j, pipe, tol=tol, angle_tol=angle_tol, mode=m)
        if not fit.fits:
            return AutofitResult(
                None, fit, "parallel extension does not fit: " + "; ".join(fit.reasons), E
            )
        res = check_fit_batch(mech, q[None], pipe, tol=tol, angle_tol=angle_tol, mode=m)
        return AutofitResult(
            j, fit, f"parallel extension {E * 1e3:.1f} mm", E, float(slack(mech, q, res)[0])
        )
    found = search_resting(
        mech, pipe, margin=margin, tol=tol, angle_tol=angle_tol, max_wall_angle=max_wall_angle
    )
    if found is None:
        return AutofitResult(None, None, _why_not(mech, pipe, tol, angle_tol, max_wall_angle))
    stance, free, sl = found
    q = pose_family(mech, pipe, m, stance, free)
    j = Joints.from_array(q)
    fit = check_fit(mech, j, pipe, tol=tol, angle_tol=angle_tol, mode=m)
    if pipe.shape == "circular":
        what = f"tracks at ±{math.degrees(stance):.1f}° from the bottom"
    else:
        what = f"tracks flat, {2 * stance * 1e3:.1f} mm between centres"
    note = (
        "" if sl >= margin else f" (tight: {sl * 1e3:.2f} mm margin, wanted {margin * 1e3:.1f} mm)"
    )
    return AutofitResult(j, fit, f"widest resting stance: {what}{note}", stance, sl)


def _why_not(mech, pipe, tol, angle_tol, max_wall_angle) -> str:
    """Explain why no resting pose fits, from the pose of the family with the best slack."""
    a, b = _stance_range(mech, pipe, max_wall_angle)
    stances = np.linspace(a, b, _N_STANCE)
    best, free, _, _ = _best_free(mech, pipe, "resting", stances, _N_FREE, tol, angle_tol)
    if not np.any(np.isfinite(best) & (best > -1.0)):
        r_lo, r_hi = mech.rho_range
        return (
            "no resting pose: the track pivots cannot reach the wall (pivot distance "
            f"{r_lo * 1e3:.1f}–{r_hi * 1e3:.1f} mm from the body axis)"
        )
    i = int(np.argmax(best))
    q = pose_family(mech, pipe, "resting", stances[i], free[i])
    where = (
        f"tracks at ±{math.degrees(stances[i]):.1f}° from the bottom"
        if pipe.shape == "circular"
        else f"tracks flat, {2 * stances[i] * 1e3:.1f} mm between centres"
    )
    try:
        check_joints(mech, q)
    except ValueError as exc:
        return f"no resting pose fits; the closest ({where}) would need {exc}"
    fit = check_fit(mech, Joints.from_array(q), pipe, tol=tol, angle_tol=angle_tol, mode="resting")
    seen, reasons = set(), []
    for r in fit.reasons:  # the four rings have the same clearance in the cross-section
        key = (
            r.replace("front ", "").replace("rear ", "").replace("left ", "").replace("right ", "")
        )
        if key not in seen:
            seen.add(key)
            reasons.append(r)
    return f"no resting pose fits; the closest ({where}) has: " + "; ".join(reasons[:4])
