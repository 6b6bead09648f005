"""Envelope of the default mechanism against the paper (section 6, Figs 7, 8).

Four of the six figures are reproduced within ±3 mm.  The other two cannot be (see
docs/mechanism.md): a flat 50 mm track touches a round wall with its edges, so the vertical
pipe that the smallest parallel extension E_lo presses is 2√((E_lo/2)² + (25 mm)²), and a
robot that fits Ø210 with tilted tracks fits a narrower square duct once its tracks are
rolled flat.  Those tests check the arithmetic instead of the paper's number.
"""

import json
import math

import numpy as np
import pytest

from app.core.tracked.autofit import autofit
from app.core.tracked.envelope import PAPER_ENVELOPE, envelope
from app.core.tracked.fit import check_fit
from app.core.tracked.mechanism import Joints, Mechanism, joints_for_track_pose
from app.core.tracked.pipes import Pipe

M = Mechanism()
ENV = envelope(M)
MM = 1e-3
W = M.track_width


def test_paper_figures():
    assert PAPER_ENVELOPE == {
        "round_min_diameter": 0.210,
        "duct_min_width": 0.230,
        "vertical_diameter_range": (0.225, 0.270),
        "parallel_extension_range": (0.230, 0.270),
    }
    assert ENV.paper == PAPER_ENVELOPE


def test_reproduced_within_3_mm():
    assert ENV.round_min_diameter == pytest.approx(0.210, abs=3 * MM)
    lo, hi = ENV.parallel_extension_range
    assert lo == pytest.approx(0.230, abs=3 * MM)
    assert hi == pytest.approx(0.270, abs=3 * MM)
    assert ENV.vertical_diameter_range[1] == pytest.approx(0.270, abs=3 * MM)


def test_vertical_range_is_the_extension_range_through_the_edge_contact():
    e_lo, e_hi = ENV.parallel_extension_range
    d_lo, d_hi = ENV.vertical_diameter_range
    assert d_lo == pytest.approx(2 * math.hypot(e_lo / 2, W / 2), abs=0.02 * MM)
    assert d_hi == pytest.approx(2 * math.hypot(e_hi / 2, W / 2), abs=0.02 * MM)
    # the paper's pair (230 mm extension, Ø225 pipe) is inconsistent: any extension within
    # 3 mm of 230 presses pipes of at least Ø232.4, and Ø225 needs 219.4 mm
    assert 2 * math.hypot(0.227 / 2, W / 2) > 0.232
    assert 2 * math.sqrt((0.225 / 2) ** 2 - (W / 2) ** 2) == pytest.approx(0.2194, abs=0.1 * MM)
    assert d_lo - 0.225 == pytest.approx(0.0101, abs=0.3 * MM)


def test_duct_witness_below_the_paper_figure():
    """Fig. 7c posture, tracks flat beside the body: duct width = body width + 2 × 50 mm,
    while the parallel extension needs body width + 2 × 60 mm, so with the paper's 230 mm
    extension a 210 mm duct fits.  Hand-built: tracks at ±80 mm, pivots 45 mm below the axis
    (the rings just clear the floor)."""
    Wd = 0.21
    Y, hq = 0.08, 0.045
    f, r, a = joints_for_track_pose(M, math.atan2(Y, hq), math.hypot(Y, hq), 0.0)
    j = Joints.symmetric(float(f), float(r), float(a))
    fit = check_fit(M, j, Pipe(shape="rectangular", width=Wd, height=Wd))
    assert fit.fits, fit.reasons
    gap_side = Wd / 2 - (Y + W / 2)
    assert next(p.clearance for p in fit.parts if p.name == "left_track") == pytest.approx(
        gap_side, abs=1e-12
    )
    assert ENV.duct_min_width < Wd < PAPER_ENVELOPE["duct_min_width"]
    assert ENV.duct_min_width == pytest.approx(0.1736, abs=1 * MM)


EPS = 0.5 * MM


def test_round_limit_fits_above_not_below():
    d = ENV.round_min_diameter
    assert autofit(M, Pipe(diameter=d + EPS)).fit.fits
    assert autofit(M, Pipe(diameter=d - EPS)).joints is None


def test_duct_limit_fits_above_not_below():
    w = ENV.duct_min_width
    assert autofit(M, Pipe(shape="rectangular", width=w + EPS, height=w + EPS)).fit.fits
    assert autofit(M, Pipe(shape="rectangular", width=w - EPS, height=w - EPS)).joints is None


def test_vertical_limits_fit_inside_not_outside():
    lo, hi = ENV.vertical_diameter_range
    for d, ok in ((lo + EPS, True), (hi - EPS, True), (lo - EPS, False), (hi + EPS, False)):
        res = autofit(M, Pipe(diameter=d, orientation="vertical"))
        assert (res.joints is not None and res.fit.fits) is ok, (d, res.message)


def test_parallel_extension_limits_in_vertical_ducts():
    lo, hi = ENV.parallel_extension_range
    for w, ok in ((lo + EPS, True), (hi - EPS, True), (lo - EPS, False), (hi + EPS, False)):
        res = autofit(M, Pipe(shape="rectangular", width=w, height=0.3, orientation="vertical"))
        assert (res.joints is not None and res.fit.fits) is ok, (w, res.message)


def test_parallel_limits_are_the_spread_stops_by_hand():
    rp, la, hp = M.ring_pivot_radius, M.arm_length, M.pivot_height
    for spread, ext in (
        (M.spread_max, ENV.parallel_extension_range[0]),
        (M.spread_min, ENV.parallel_extension_range[1]),
    ):
        d = spread / 2
        rho = rp * math.cos(d) + math.sqrt(la**2 - (rp * math.sin(d)) ** 2)
        assert ext == pytest.approx(2 * (rho + hp), abs=0.02 * MM)
    f, r, a = joints_for_track_pose(
        M, math.pi / 2, ENV.parallel_extension_range[0] / 2 - hp, math.pi / 2
    )
    assert float(f - r) == pytest.approx(M.spread_max, abs=1e-6)


def test_to_dict_and_deviation():
    d = ENV.to_dict()
    json.dumps(d)
    assert d["vertical_diameter_range"] == list(ENV.vertical_diameter_range)
    dev = ENV.deviations()
    assert dev["round_min_diameter"] == pytest.approx(ENV.round_min_diameter - 0.210)
    np.testing.assert_allclose(
        dev["parallel_extension_range"], np.array(ENV.parallel_extension_range) - [0.23, 0.27]
    )
    with pytest.raises(ValueError, match="duct_aspect"):
        envelope(M, duct_aspect=0.0)


def test_a_narrower_mechanism_changes_the_envelope():
    wide = envelope(Mechanism(spread_min=math.radians(44.0)))
    assert wide.parallel_extension_range[1] > ENV.parallel_extension_range[1] + 1 * MM


def test_round_limit_is_tight_to_the_resolution():
    """The round limit is auto-fit's own to 0.01 mm: a resting pose at the limit, none 0.01 mm
    below it.  (Near the duct limit auto-fit's criterion is not monotone at that scale, so
    only the bisection's own bracket holds there: test_duct_limit_fits_above_not_below.)"""
    from app.core.tracked.envelope import _RES

    d = ENV.round_min_diameter
    assert autofit(M, Pipe(diameter=d)).joints is not None
    assert autofit(M, Pipe(diameter=d - _RES)).joints is None
