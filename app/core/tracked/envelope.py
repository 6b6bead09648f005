"""Operating envelope of a mechanism (paper section 6, Figs 7, 8).

* ``round_min_diameter`` - smallest horizontal circular pipe with a resting auto-fit pose;
* ``duct_min_width`` - smallest horizontal rectangular duct (height = ``duct_aspect`` ×
  width, default square) with a resting pose, tracks flat on the floor;
* ``parallel_extension_range`` - range of the distance between the running surfaces in the
  parallel-extension pose (tracks facing ±y, Fig. 8c, d) allowed by the joint limits and
  free of self-interference;
* ``vertical_diameter_range`` - vertical circular pipes in which that pose presses both
  tracks on opposite walls: a flat track of width w touches a round wall with its edges, so
  ``D = 2 √((E/2)² + (w/2)²)`` (and the rest of the robot must fit).

Limits are found to 0.01 mm on the auto-fit searches of :mod:`.autofit`, so "fits just
above, no fit just below" holds for :func:`~.autofit.autofit` by construction.  The smallest
pipe and duct are bracketed first by the zero of auto-fit's best slack (a single vectorized
check a size) so that only a 0.4 mm bracket is bisected (the bracket's ends and midpoint
searched together, :mod:`.fit_batches`); the ranges scan 11 sizes, then check every 0.01 mm
across the scan step at each end in one vectorized pass.  Bounded: at most 40 bisection
steps per limit.  ``paper`` holds the paper's figures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from app.core.errors import FieldError

from .autofit import (
    MAX_WALL_ANGLE,
    max_slack,
    max_slack_search,
    pose_family,
    resting_search,
    search_resting,
)
from .fit import ANGLE_TOL, GAP_TOL
from .fit_batches import PipeRows, run_searches
from .fit_compiled import batch_kernel
from .mechanism import Mechanism
from .pipes import Pipe

__all__ = ["PAPER_ENVELOPE", "Envelope", "envelope"]

PAPER_ENVELOPE: dict[str, object] = {
    "round_min_diameter": 0.210,
    "duct_min_width": 0.230,
    "vertical_diameter_range": (0.225, 0.270),
    "parallel_extension_range": (0.230, 0.270),
}
"""Section 6: Ø210 mm in the most compact alignment (Fig. 7a), ducts from 230 mm width
(Fig. 7c), vertical pipes Ø225-270 mm (Fig. 8a, b), parallel extension 230-270 mm (Fig. 8c, d)."""

_RES = 1e-5  # m, bisection resolution
_FALSI_STEPS = 8  # regula-falsi steps on the best slack that narrow a limit's bracket
_GUESS = 2e-4  # m, half width of the bracket about the slack's zero
_SCAN = 11  # sizes scanned for a range before its ends are bisected


@dataclass(frozen=True)
class Envelope:
    """Envelope figures (m) with the paper's beside them (``paper``)."""

    round_min_diameter: float | None
    duct_min_width: float | None
    vertical_diameter_range: tuple[float, float] | None
    parallel_extension_range: tuple[float, float] | None
    duct_aspect: float = 1.0
    paper: dict = field(default_factory=lambda: dict(PAPER_ENVELOPE))

    def to_dict(self) -> dict:
        """JSON-ready dict: the typed :class:`~app.core.tracked.reports.EnvelopeReport` dumped."""
        from .reports import EnvelopeReport

        return EnvelopeReport.model_validate(self).model_dump(mode="json")

    def deviations(self) -> dict[str, object]:
        """Studio − paper (m) per figure."""
        out: dict[str, object] = {}
        for k, ref in self.paper.items():
            v = getattr(self, k)
            if v is None:
                out[k] = None
            elif isinstance(ref, tuple):
                out[k] = (v[0] - ref[0], v[1] - ref[1])
            else:
                out[k] = v - ref
        return out


def _bisect(feasible, lo: float, hi: float, n: int = 40) -> float:
    """Smallest x in [lo, hi] with feasible(x), assuming infeasible(lo), feasible(hi)."""
    for _ in range(n):
        if hi - lo <= _RES:
            break
        mid = 0.5 * (lo + hi)
        if feasible(mid):
            hi = mid
        else:
            lo = mid
    return hi


def _resting_ok(mech: Mechanism, pipe: Pipe) -> bool:
    """Exactly auto-fit's criterion: a resting pose with slack ≥ 0 exists."""
    found = search_resting(
        mech, pipe, margin=0.0, tol=GAP_TOL, angle_tol=ANGLE_TOL, max_wall_angle=MAX_WALL_ANGLE
    )
    return found is not None


def _resting_ok_many(mech: Mechanism, pipes: list[Pipe]) -> list[bool]:
    """:func:`_resting_ok` of several pipes, their searches' fit checks in shared passes."""
    searches = [
        resting_search(mech, pipe, margin=0.0, max_wall_angle=MAX_WALL_ANGLE) for pipe in pipes
    ]
    return [found is not None for found in run_searches(mech, searches, GAP_TOL, ANGLE_TOL)]


def _slack_many(mech: Mechanism, pipes: list[Pipe]) -> list[float]:
    """:func:`_slack` of several pipes, their checks in one pass."""
    searches = [max_slack_search(mech, pipe, MAX_WALL_ANGLE) for pipe in pipes]
    return [best[0] for best in run_searches(mech, searches, GAP_TOL, ANGLE_TOL)]


def _slack(mech: Mechanism, pipe: Pipe) -> float:
    return max_slack(mech, pipe, tol=GAP_TOL, angle_tol=ANGLE_TOL, max_wall_angle=MAX_WALL_ANGLE)[0]


def _min_size(mech: Mechanism, make, lo: float, hi: float) -> float | None:
    """Smallest size with a resting pose: a scan of auto-fit's best slack (one vectorized
    check a size, where a full search takes four), its zero by regula falsi, then the
    bisection on auto-fit's own criterion between a verified infeasible and a verified
    feasible size about it - so the answer is auto-fit's, however good the guess was."""
    ok = lambda x: _resting_ok(mech, make(x))  # noqa: E731
    slack_at = lru_cache(maxsize=None)(lambda x: _slack(mech, make(x)))  # falsi may repeat
    sizes = np.geomspace(lo, hi, 12)
    slack = {}  # the scan's first size with slack ≥ 0, by binary search over the scan
    i, j = 0, len(sizes) - 1
    slack[i], slack[j] = _slack_many(mech, [make(float(sizes[i])), make(float(sizes[j]))])
    if slack[i] >= 0:
        return float(sizes[0]) if ok(float(sizes[0])) else _scan(ok, sizes)
    if slack[j] < 0:
        return _scan(ok, sizes)
    while j - i > 1:
        m = (i + j) // 2
        slack[m] = _slack(mech, make(float(sizes[m])))
        i, j = (m, j) if slack[m] < 0 else (i, m)
    k = j
    a, b = float(sizes[k - 1]), float(sizes[k])
    guess = _slack_zero(slack_at, a, slack[k - 1], b, slack[k])
    step = _GUESS
    lo_g, hi_g = max(guess - step, a), min(guess + step, b)
    for _ in range(8):  # widen until auto-fit's criterion brackets the limit
        # the bracket's ends and its midpoint, the bisection's first step, in shared passes
        mid = 0.5 * (lo_g + hi_g)
        lo_ok, hi_ok, mid_ok = _resting_ok_many(mech, [make(lo_g), make(hi_g), make(mid)])
        if not lo_ok and hi_ok:
            if hi_g - lo_g <= _RES:
                return hi_g
            return _bisect(ok, lo_g, mid) if mid_ok else _bisect(ok, mid, hi_g)
        step *= 4
        lo_g = max(lo_g - step, a) if lo_ok else lo_g
        hi_g = min(hi_g + step, b) if not hi_ok else hi_g
        if lo_ok and lo_g == a and ok(a):
            break  # feasible at the scan's last infeasible-by-slack size: scan again
    return _scan(ok, sizes)


def _scan(ok, sizes: np.ndarray) -> float | None:
    """The first size of the scan with ``ok``, bisected from the one before (the fall-back
    when the slack does not bracket the limit)."""
    good = [ok(float(x)) for x in sizes]
    k = good.index(True) if any(good) else None
    if k is None:
        return None
    return float(sizes[0]) if k == 0 else _bisect(ok, float(sizes[k - 1]), float(sizes[k]))


def _slack_zero(slack, a: float, sa: float, b: float, sb: float) -> float:
    """Zero of the slack between a (< 0) and b (≥ 0) by regula falsi (Illinois): the slack
    saturates above the limit, so plain secant steps crawl."""
    side = 0
    for _ in range(_FALSI_STEPS):
        if b - a <= _GUESS:
            break
        x = b - sb * (b - a) / (sb - sa)
        sx = slack(x)
        if sx < 0:
            a, sa = x, sx
            if side == -1:
                sb *= 0.5
            side = -1
        else:
            b, sb = x, sx
            if side == 1:
                sa *= 0.5
            side = 1
    return b - sb * (b - a) / (sb - sa)


def _interval(ok_many, xs: np.ndarray) -> tuple[float, float] | None:
    """[lo, hi] of the feasible x (assumes one interval): ``ok_many`` on the scan ``xs``,
    then on a grid at most ``_RES`` fine across the scan step at each end (one batch for
    both ends): lo is the first feasible, hi the last feasible point of its grid."""
    good = ok_many(xs)
    if not any(good):
        return None
    i0 = good.index(True)
    i1 = len(good) - 1 - good[::-1].index(True)
    ends = []
    if i0 > 0:
        ends.append(_fine(float(xs[i0 - 1]), float(xs[i0])))
    if i1 < len(xs) - 1:
        ends.append(_fine(float(xs[i1]), float(xs[i1 + 1])))
    verdicts = ok_many(np.concatenate(ends)) if ends else []
    lo, hi = float(xs[i0]), float(xs[i1])
    k = 0
    if i0 > 0:
        grid, k = ends[0], len(ends[0])
        lo = float(grid[verdicts[:k].index(True)])  # the grid ends with a feasible x
    if i1 < len(xs) - 1:
        grid, fine = ends[-1], verdicts[k:]
        hi = float(grid[fine.index(False) - 1])  # the grid starts feasible, ends infeasible
    return lo, hi


def _fine(a: float, b: float) -> np.ndarray:
    """a, b and the points between them at most ``_RES`` apart."""
    return np.linspace(a, b, max(2, math.ceil((b - a) / _RES) + 1))


def _pressing_fits(mech: Mechanism, pipes: PipeRows, extension: np.ndarray) -> list[bool]:
    """Whether the parallel pose with the running surfaces ``extension`` (N,) apart fits the
    pipe of its row pressing: one kernel pass (the sizes are the envelope's own, inside the
    model's bounds)."""
    q = pose_family(mech, None, "pressing", 0.0, extension)
    return batch_kernel(mech, q, pipes, "pressing", GAP_TOL, ANGLE_TOL)["fits"].tolist()


def parallel_extension_range(mech: Mechanism) -> tuple[float, float] | None:
    """(E_lo, E_hi): distances between the running surfaces in the parallel pose (Fig. 8c,
    d) within the joint limits and free of self-interference: the pose fits a tall duct
    (2 m) exactly E wide, the tracks pressing its side walls."""
    r_lo, r_hi = mech.rho_range
    hp = mech.pivot_height
    xs = np.linspace(2 * (r_lo + hp), 2 * (r_hi + hp), _SCAN)

    def ok_many(es):
        es = np.asarray(es, dtype=float)
        return _pressing_fits(mech, PipeRows("rectangular", es / 2, np.full(len(es), 1.0)), es)

    return _interval(ok_many, xs)


def _vertical_range(mech: Mechanism, ext: tuple[float, float] | None):
    """Vertical circular pipes in which the parallel pose presses both tracks: scan from
    D(E_lo) to D(E_hi), the rest of the robot must fit as well."""
    if ext is None:
        return None
    w = mech.track_width

    def ok_many(ds):
        ds = np.asarray(ds, dtype=float)
        e = 2 * np.sqrt((ds / 2) ** 2 - (w / 2) ** 2)
        return _pressing_fits(mech, PipeRows("circular", ds / 2, ds / 2), e)

    xs = np.linspace(2 * math.hypot(ext[0] / 2, w / 2), 2 * math.hypot(ext[1] / 2, w / 2), _SCAN)
    return _interval(ok_many, xs)


@lru_cache(maxsize=32)
def _envelope(mech: Mechanism, duct_aspect: float) -> Envelope:
    lo = math.hypot(mech.track_width, mech.track_height) * 1.01
    hi = 2.0
    rnd = _min_size(mech, lambda d: Pipe(diameter=d), lo, hi)
    duct = _min_size(
        mech,
        lambda w: Pipe(shape="rectangular", width=w, height=w * duct_aspect),
        max(lo, mech.track_height / duct_aspect, mech.track_width) * 1.01,
        hi,
    )
    ext = parallel_extension_range(mech)
    return Envelope(rnd, duct, _vertical_range(mech, ext), ext, duct_aspect)


def envelope(mech: Mechanism, *, duct_aspect: float = 1.0) -> Envelope:
    """The envelope of ``mech`` (module docstring); cached per mechanism."""
    if not (math.isfinite(duct_aspect) and 0.2 <= duct_aspect <= 5.0):
        raise FieldError(("duct_aspect",), f"duct_aspect: {duct_aspect} must be within [0.2, 5]")
    return _envelope(mech, float(duct_aspect))
