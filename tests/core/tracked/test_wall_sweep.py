"""The run's wall check evaluates only the points its bound keeps: the result must be, value
for value, that of evaluating every point of the robot at every sample."""

from __future__ import annotations

import numpy as np
import pytest

from app.core.tracked import wall_sweep_jit
from app.core.tracked.autofit import autofit
from app.core.tracked.fit import GAP_TOL, check_fit_batch, resolve_mode
from app.core.tracked.mechanism import Joints, Mechanism
from app.core.tracked.pipes import Pipe, point_clearance
from app.core.tracked.wall_contacts import (
    COARSE_RIM_POINTS,
    RIM_POINTS,
    _place,
    _Placed,
    part_points,
    wall_check,
)
from app.core.tracked.wall_sweep import needed_lift, point_yz, sweep, worst_points
from app.core.tracked.wall_sweep_jit import AVAILABLE

PATHS = [
    pytest.param(False, id="numpy"),
    pytest.param(
        True, id="compiled", marks=pytest.mark.skipif(not AVAILABLE, reason="numba absent")
    ),
]

MECH = Mechanism()


def _every_point(placed: _Placed, lateral, beta):
    """Every point at every sample: the lift from all running points, the least clearance
    of each part over all of its points."""
    mp = placed.mp
    Y, Z = point_yz(mp, slice(None), lateral[:, None], beta[:, None])
    Z = np.broadcast_to(Z, Y.shape)
    lift = np.zeros(len(beta))
    if placed.resting:
        need = needed_lift(placed.pipe, Y[:, mp.running], Z[:, mp.running])
        ok = np.isfinite(need)
        lift = np.where(ok.any(axis=1), np.max(np.where(ok, need, -np.inf), axis=1), 0.0)
    cl = point_clearance(placed.pipe, np.stack([Y, Z + lift[:, None]], -1)) + mp.allowance
    out = np.stack([cl[:, mp.part == j].min(axis=1) for j in range(mp.parts)], -1)
    return out, lift


def _placed(pipe: Pipe, joints: Joints, rim: int) -> _Placed:
    mode = resolve_mode(pipe, None)
    res = check_fit_batch(MECH, joints.as_array()[None], pipe, tol=GAP_TOL, mode=mode)
    R, C = _place(res)
    return _Placed(part_points(MECH, joints, rim), R, C, pipe, mode, GAP_TOL)


def _poses(kind: str, n: int = 3000):
    """Heading and lateral shift per sample (1 kHz): a straight run, a slow drift that leaves
    the pipe sideways, a fast spin, a random walk with jumps, a hold with a step."""
    t = np.arange(n) * 1e-3
    rng = np.random.default_rng(7)
    if kind == "straight":
        return np.zeros(n), np.zeros(n)
    if kind == "drift":
        beta = -0.4 * t**2
        return np.cumsum(0.8 * np.sin(beta)) * 1e-3, beta
    if kind == "spin":
        beta = 14.0 * t
        return 0.02 * np.sin(3 * t) + 0.01 * t, beta
    if kind == "walk":
        beta = np.cumsum(rng.normal(0, 0.01, n)) + np.where(t > 1.5, 0.7, 0.0)
        return np.cumsum(rng.normal(0, 5e-4, n)), beta
    beta = np.where(t > 1.0, 0.05, 0.0)
    return np.where(t > 2.0, -0.01, 0.0), beta


@pytest.mark.parametrize("compiled", PATHS)
@pytest.mark.parametrize("kind", ["straight", "drift", "spin", "walk", "steps"])
@pytest.mark.parametrize(
    "pipe",
    [
        Pipe(diameter=0.25),
        Pipe(diameter=0.40),
        Pipe(diameter=0.25, orientation="vertical"),
        Pipe(shape="rectangular", width=0.26, height=0.22),
    ],
    ids=["round", "wide", "vertical", "duct"],
)
def test_the_kept_points_give_the_full_evaluation(pipe, kind, compiled):
    joints = Joints() if pipe.orientation != "vertical" else autofit(MECH, pipe).joints
    lateral, beta = _poses(kind)
    placed = _placed(pipe, joints, COARSE_RIM_POINTS)
    want, want_lift = _every_point(placed, lateral, beta)
    for block in (1, 8, 32, 100):
        got, lift = sweep(placed.mp, pipe, placed.resting, lateral, beta, block, compiled)
        assert np.array_equal(lift, want_lift)
        assert np.array_equal(got, want), np.argwhere(got != want)[:5]


@pytest.mark.parametrize("compiled", PATHS)
def test_fine_rims_and_a_subset_of_samples(compiled):
    pipe = Pipe(diameter=0.25)
    placed = _placed(pipe, Joints(), RIM_POINTS)
    lateral, beta = _poses("walk", 1500)
    pick = np.flatnonzero(np.arange(1500) % 7 < 3)  # samples that are not consecutive
    want, want_lift = _every_point(placed, lateral[pick], beta[pick])
    got, lift = sweep(placed.mp, pipe, True, lateral[pick], beta[pick], compiled=compiled)
    assert np.array_equal(got, want) and np.array_equal(lift, want_lift)
    empty = sweep(placed.mp, pipe, True, np.zeros(0), np.zeros(0), compiled=compiled)
    assert empty[0].shape == (0, 11)


@pytest.mark.skipif(not AVAILABLE, reason="numba absent")
@pytest.mark.parametrize("kind", ["straight", "spin", "walk"])
@pytest.mark.parametrize(
    "pipe",
    [Pipe(diameter=0.25), Pipe(shape="rectangular", width=0.26, height=0.22)],
    ids=["round", "duct"],
)
def test_the_worst_point_of_each_part_is_the_first_least(pipe, kind):
    """The compiled loop's worst points (the contact's wall is read from them) are numpy's
    argmin over every point of the part, ties (a symmetric pose) going to the first."""
    placed = _placed(pipe, Joints(), RIM_POINTS)
    mp = placed.mp
    lateral, beta = (v[::29] for v in _poses(kind))
    _, lift = _every_point(placed, lateral, beta)
    Y, Z = point_yz(mp, slice(None), lateral[:, None], beta[:, None], lift[:, None])
    cl = point_clearance(pipe, np.stack([Y, Z], -1)) + mp.allowance
    want = np.stack(
        [np.flatnonzero(mp.part == j)[np.argmin(cl[:, mp.part == j], axis=1)] for j in range(11)],
        -1,
    )
    for j in range(11):
        parts = np.full(len(beta), j)
        assert np.array_equal(worst_points(mp, pipe, lateral, beta, lift, parts), want[:, j])


@pytest.mark.skipif(not AVAILABLE, reason="numba absent")
@pytest.mark.parametrize("kind", ["drift", "spin"])
def test_a_run_checked_without_numba_is_the_same(monkeypatch, kind):
    """The whole check of a run (clearances, lifts, contacts with their walls and words)
    is the same on the numpy path as in the compiled loop."""
    pipe = Pipe(diameter=0.25)
    lateral, beta = _poses(kind)
    t = np.arange(len(beta)) * 1e-3
    fast = wall_check(MECH, Joints(), pipe, t, lateral, beta)
    monkeypatch.setattr(wall_sweep_jit, "AVAILABLE", False)
    slow = wall_check(MECH, Joints(), pipe, t, lateral, beta)
    assert fast.contacts and fast.contacts == slow.contacts
    assert np.array_equal(fast.clearance, slow.clearance)
    assert np.array_equal(fast.lift, slow.lift)
