"""The vectorized fit kernel against the corner-by-corner reference it replaced
(``fit_reference.py``), over random configurations in every kind of pipe and mode: the same
placement, clearances, contacts, walls and verdicts to rounding."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.core.tracked.autofit import MAX_WALL_ANGLE, _free_range, _stance_range, pose_family
from app.core.tracked.fit import ANGLE_TOL, GAP_TOL, check_fit_batch, resolve_mode
from app.core.tracked.fit_kernel import CHUNK, EPS, kernel
from app.core.tracked.mechanism import Mechanism
from app.core.tracked.pipes import Pipe
from tests.core.tracked.fit_reference import reference_kernel

M = Mechanism()
PIPES = {
    "round": Pipe(diameter=0.25),
    "round near the limit": Pipe(diameter=0.211),
    "round wide": Pipe(diameter=0.45),
    "duct": Pipe(shape="rectangular", width=0.25, height=0.22),
    "inclined": Pipe(diameter=0.25, orientation="inclined", inclination=0.3),
    "vertical round": Pipe(diameter=0.25, orientation="vertical"),
    "vertical duct": Pipe(shape="rectangular", width=0.24, height=0.3, orientation="vertical"),
}
FLOATS = (
    "min_clearance",
    "clearance",
    "part_clearance",
    "self_clearance",
    "track_gap",
    "track_edges",
    "track_edge_clearance",
    "track_normal",
    "com",
)


def _family_rows(pipe: Pipe, mode: str) -> np.ndarray:
    """Auto-fit's pose family over its stance and free ranges: rows that touch the wall."""
    if mode == "pressing":
        r_lo, r_hi = M.rho_range
        e = np.linspace(2 * (r_lo + M.pivot_height), 2 * (r_hi + M.pivot_height), 200)
        return pose_family(M, pipe, mode, 0.0, e)
    a, b = _stance_range(M, pipe, MAX_WALL_ANGLE)
    stance = np.repeat(np.linspace(a, b, 20), 20)
    lo, hi = _free_range(M, pipe, stance)
    free = lo + (hi - lo) * np.tile(np.linspace(0, 1, 20), 20)
    ok = np.isfinite(free)
    return pose_family(M, pipe, mode, stance[ok], free[ok])


def _ambiguous_balance(ref) -> np.ndarray:
    """Rows whose sideways centring in a round pipe has two different exact solutions (two
    pairs of farthest edges balance): either is right, rounding picks one."""
    e = ref["track_edges"].reshape(-1, 4, 2).copy()
    e[..., 0] -= ref["body_pose"][:, None, 0]
    ys = []
    for i in (0, 1):
        for j in (2, 3):
            a, b = e[:, i], e[:, j]
            with np.errstate(invalid="ignore", divide="ignore"):
                y = ((b**2).sum(-1) - (a**2).sum(-1)) / (2 * (a[:, 0] - b[:, 0]))
            y = np.where(np.isfinite(y), y, 0.0)
            r = np.hypot(e[..., 0] + y[:, None], e[..., 1])
            err = np.abs(r[:, :2].max(1) - r[:, 2:].max(1))
            ys.append(np.where(err < 1e-12, y, np.nan))
    ys = np.stack(ys, 1)
    return (np.nanmax(ys, 1) - np.nanmin(ys, 1)) > 1e-9


def _random_rows(n: int, seed: int) -> np.ndarray:
    """Rows across the whole box of joint limits (in and out of the spread stops)."""
    rng = np.random.default_rng(seed)
    q = np.empty((n, 6))
    for k, (lo, hi) in enumerate([(M.ring_min, M.ring_max)] * 2 + [(M.arm_min, M.arm_max)]):
        q[:, k] = q[:, k + 3] = 0.0
        q[:, k] = rng.uniform(lo, hi, n)
        q[:, k + 3] = rng.uniform(lo, hi, n)
    for f, r in ((0, 1), (3, 4)):  # most rows within the spread stops
        near = rng.random(n) < 0.8
        q[near, r] = q[near, f] - rng.uniform(M.spread_min, M.spread_max, near.sum())
    return q


@pytest.mark.parametrize("name", list(PIPES))
def test_kernel_equals_the_reference(name):
    pipe = PIPES[name]
    mode = resolve_mode(pipe, None)
    q = np.concatenate([_random_rows(3000, seed=len(name)), _family_rows(pipe, mode)])
    q = np.concatenate([q] * (CHUNK // len(q) + 1))  # more than one pass
    new = kernel(M, q, pipe, mode, GAP_TOL, ANGLE_TOL, details=True)
    ref = reference_kernel(M, q, pipe, mode, GAP_TOL, ANGLE_TOL)
    # rows where the five-bar does not close (spread beyond the loop) are not comparable
    h = M.ring_pivot_radius * np.abs(np.sin(0.5 * (q[:, [0, 3]] - q[:, [1, 4]])))
    closes = np.all(h < M.arm_length, axis=1)
    assert closes.mean() > 0.9
    if mode == "pressing" and pipe.shape == "circular":
        closes &= ~_ambiguous_balance(ref)
    for key in FLOATS:
        np.testing.assert_allclose(new[key][closes], ref[key][closes], atol=1e-9, err_msg=key)
    np.testing.assert_allclose(
        new["body_pose"][closes, :2], ref["body_pose"][closes, :2], atol=1e-9
    )
    for new_angle, ref_angle in (
        (new["track_angle_error"], ref["track_angle_error"]),
        (new["body_pose"][:, 2], ref["body_pose"][:, 2]),
    ):  # angles near ±π may wrap either way
        assert np.abs(np.angle(np.exp(1j * (new_angle - ref_angle))))[closes].max() < 1e-9
    for key in ("no_settle", "track_wall", "valid"):
        np.testing.assert_array_equal(new[key][closes], ref[key][closes], err_msg=key)
    # verdicts: equal except within rounding of a threshold
    edge = (
        (np.abs(ref["min_clearance"] + EPS) < 1e-9)
        | np.any(np.abs(np.abs(ref["track_gap"]) - GAP_TOL) < 1e-9, axis=1)
        | np.any(np.abs(np.abs(ref["track_angle_error"]) - ANGLE_TOL) < 1e-9, axis=1)
    )
    clear = closes & ~edge
    for key in ("fits", "interference", "track_in_contact", "stable"):
        np.testing.assert_array_equal(new[key][clear], ref[key][clear], err_msg=key)
    # the worst corners of interfering parts (they name the corner and the wall)
    bad = (ref["part_clearance"] < -1e-6) & clear[:, None]
    np.testing.assert_array_equal(new["part_worst"][bad], ref["part_worst"][bad])
    np.testing.assert_allclose(
        new["part_worst_point"][bad], ref["part_worst_point"][bad], atol=1e-9
    )
    assert new["fits"].any() and new["stable"].any() and (~new["fits"]).any()
    assert new["interference"].any() and (~new["interference"]).any()


def test_rows_with_no_two_track_pose_are_settled_as_before():
    """The narrow pipe makes many rows rest on one track or nowhere (the fallback path)."""
    pipe = PIPES["round near the limit"]
    q = _random_rows(3000, seed=5)
    new = check_fit_batch(M, q, pipe)
    assert "part_worst" not in new  # the words' details are the single check's
    assert new["no_settle"].any() and (~new["no_settle"]).any()
    assert math.isfinite(float(np.nanmax(new["body_pose"])))
