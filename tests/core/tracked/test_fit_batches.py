"""Several searches' fit checks in one kernel pass give each search its own answer exactly,
and the envelope's batched range ends keep its 0.01 mm resolution."""

import numpy as np
import pytest

from app.core.tracked import envelope as env
from app.core.tracked.autofit import (
    ANGLE_TOL,
    GAP_TOL,
    MAX_WALL_ANGLE,
    pose_family,
    resting_search,
    search_resting,
)
from app.core.tracked.fit import check_fit_batch
from app.core.tracked.fit_batches import PipeRows, run_searches
from app.core.tracked.fit_kernel import kernel
from app.core.tracked.mechanism import Mechanism
from app.core.tracked.pipes import Pipe

M = Mechanism()


def _rows(pipe, n, seed):
    rng = np.random.default_rng(seed)
    mode = "pressing" if pipe.orientation == "vertical" else "resting"
    if mode == "pressing":
        return pose_family(M, pipe, mode, 0.0, rng.uniform(0.2, 0.28, n)), mode
    lo, hi = (0.05, 1.1) if pipe.shape == "circular" else (0.03, 0.08)
    return pose_family(M, pipe, mode, rng.uniform(lo, hi, n), rng.uniform(0.0, 0.04, n)), mode


@pytest.mark.parametrize(
    "pipes",
    [
        [Pipe(diameter=d) for d in (0.2, 0.2097, 0.23, 0.3)],
        [Pipe(shape="rectangular", width=w, height=w) for w in (0.17, 0.18, 0.25)],
        [Pipe(diameter=d, orientation="vertical") for d in (0.23, 0.25, 0.27)],
    ],
)
def test_a_pass_over_several_pipes_gives_each_row_its_own_pipes_arrays(pipes):
    parts = [_rows(p, 50, k) for k, p in enumerate(pipes)]
    mode = parts[0][1]
    q = np.concatenate([rows for rows, _ in parts])
    both = kernel(M, q, PipeRows.repeat(pipes, [50] * len(pipes)), mode, GAP_TOL, ANGLE_TOL)
    for k, (pipe, (rows, _)) in enumerate(zip(pipes, parts, strict=True)):
        alone = check_fit_batch(M, rows, pipe, mode=mode)
        for key, value in both.items():
            np.testing.assert_array_equal(value[50 * k : 50 * (k + 1)], alone[key], err_msg=key)


def test_searches_in_lockstep_answer_as_alone():
    sizes = (0.2, 0.2096, 0.2098, 0.215, 0.26)
    pipes = [Pipe(diameter=d) for d in sizes] + [
        Pipe(shape="rectangular", width=w, height=w) for w in (0.17, 0.1736)
    ]
    searches = [resting_search(M, p, margin=0.0, max_wall_angle=MAX_WALL_ANGLE) for p in pipes]
    together = run_searches(M, searches, GAP_TOL, ANGLE_TOL)
    alone = [
        search_resting(
            M, p, margin=0.0, tol=GAP_TOL, angle_tol=ANGLE_TOL, max_wall_angle=MAX_WALL_ANGLE
        )
        for p in pipes
    ]
    assert together == alone
    assert together[0] is None and together[-3] is not None  # both answers occur


def _bisect_lower(ok, a, b):
    """Smallest feasible x in (a, b] by plain bisection to 1 µm (the reference)."""
    while b - a > 1e-6:
        m = 0.5 * (a + b)
        a, b = (a, m) if ok(m) else (m, b)
    return b


def test_interval_ends_within_the_resolution():
    # a feasible band [0.2113, 0.2587] inside an 11-point scan: both ends fall between
    # scan points, so both fine grids are used
    def ok_many(xs):
        return [0.2113 <= x <= 0.2587 for x in np.asarray(xs, dtype=float)]

    xs = np.linspace(0.2, 0.27, 11)
    lo, hi = env._interval(ok_many, xs)
    assert ok_many([lo, hi]) == [True, True]
    assert 0.2113 <= lo < 0.2113 + env._RES and 0.2587 - env._RES < hi <= 0.2587


def test_an_interior_range_end_matches_bisection():
    mech = Mechanism(track_height=0.07)  # taller tracks: self-interference sets E_lo

    def fits(e):
        pipe = Pipe(shape="rectangular", width=e, height=2.0)
        q = pose_family(mech, pipe, "pressing", 0.0, e)
        return bool(check_fit_batch(mech, q[None], pipe, mode="pressing")["fits"][0])

    r_lo, r_hi = mech.rho_range
    hp = mech.pivot_height
    xs = np.linspace(2 * (r_lo + hp), 2 * (r_hi + hp), env._SCAN)
    lo, hi = env.parallel_extension_range(mech)
    k = int(np.searchsorted(xs, lo))  # E_lo between two scan points, E_hi the stop
    assert xs[k - 1] < lo < xs[k] and hi == xs[-1]
    ref = _bisect_lower(fits, float(xs[k - 1]), float(xs[k]))
    assert lo == pytest.approx(ref, abs=env._RES)
    assert fits(lo) and not fits(lo - env._RES)
