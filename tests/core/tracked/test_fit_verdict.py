"""One verdict: the headline, the per-part verdicts (the viewer's colours), the reasons and
the smallest clearance of a fit check all come from the same list of clearances - every
part to the wall, every self-clearance pair, every running surface beyond the treads."""

import math

import numpy as np
import pytest

from app.core.tracked.fit import EPS, GAP_TOL, check_fit
from app.core.tracked.mechanism import JOINT_NAMES, Joints, Mechanism, joints_for_track_pose
from app.core.tracked.pipes import Pipe

M = Mechanism()
W, H, HP = M.track_width, M.track_height, M.pivot_height


def _overlap_pose(overlap: float) -> Joints:
    """Left track rolled so that its inner top corner points at the body axis and sits
    ``overlap`` inside the body (by hand: the corner is at ρ − √((w/2)² + (H/2)²) from the
    axis); the right track in the parallel pose."""
    rho = M.body_radius - overlap + math.hypot(W / 2, H / 2)
    f, r, a = joints_for_track_pose(M, math.pi / 2, rho, math.atan2(H / 2, W / 2))
    rf, rr, ra = joints_for_track_pose(M, math.pi / 2, 0.125 - HP, math.pi / 2)
    return Joints.from_array([float(x) for x in (f, r, a, rf, rr, ra)])


def _verdict(fit, name):
    return next(v for v in fit.verdicts if v.name == name)


def test_an_overlap_is_the_smallest_clearance_and_both_parts_interfere():
    fit = check_fit(M, _overlap_pose(0.0006), Pipe(diameter=0.26))
    assert not fit.fits
    assert fit.min_clearance == pytest.approx(-0.0006, abs=1e-12)
    assert _verdict(fit, "left_track").interferes and _verdict(fit, "body").interferes
    assert _verdict(fit, "left_track").against == "the body"
    assert _verdict(fit, "body").clearance == pytest.approx(-0.0006, abs=1e-12)
    assert "left track overlaps the body by 0.6 mm" in fit.reasons
    assert fit.headline.startswith("Does not fit: 2 parts interfere")
    assert "smallest clearance -0.6 mm (between the left track and the body)" in fit.headline
    assert fit.to_dict()["headline"] == fit.headline


def test_tilted_tracks_do_not_fit_with_no_part_interfering():
    """Tracks off the wall: nothing interferes, so no part is red, and the headline says
    why it does not fit; the smallest clearance is the least of parts and pairs."""
    q = Joints().as_array()
    q[[2, 5]] += 0.3  # roll both tracks away from the tangent pose
    fit = check_fit(M, Joints.from_array(q), Pipe(diameter=0.25))
    assert not fit.fits and not any(v.interferes for v in fit.verdicts)
    everything = [p.clearance for p in fit.parts] + [p.clearance for p in fit.self_clearance]
    assert fit.min_clearance == min(everything) > 0
    assert fit.cause == "neither track is on the wall"
    assert any("tilted" in r for r in fit.reasons)


def test_a_running_surface_beyond_the_treads_is_an_interference_of_its_track():
    """Parallel pose 3 mm too wide for a vertical Ø250 pipe: the edges (E/2, ±w/2) are at
    √((E/2)² + (w/2)²) = R + 3 mm, so each running surface is 3 mm beyond the wall, 2 mm
    more than the treads allow."""
    R = 0.125
    E = 2 * math.sqrt((R + 0.003) ** 2 - (W / 2) ** 2)
    f, r, a = joints_for_track_pose(M, math.pi / 2, E / 2 - HP, math.pi / 2)
    joints = Joints.symmetric(float(f), float(r), float(a))
    fit = check_fit(M, joints, Pipe(diameter=2 * R, orientation="vertical"))
    for t in fit.tracks:
        assert t.gap == pytest.approx(-0.003, abs=1e-9)
        v = _verdict(fit, f"{t.side}_track")
        assert v.interferes and v.clearance == pytest.approx(-0.002, abs=1e-9)
        assert v.against == "the treads' allowance"
        assert (
            f"{t.side} track running surface 3.0 mm beyond the {t.wall} wall, 2.0 mm more "
            "than the treads allow (1.0 mm)" in fit.reasons
        )
    assert fit.min_clearance == pytest.approx(-0.002, abs=1e-9)
    assert fit.cause == "2 parts interfere" and not fit.fits


def _random_joints(n, seed):
    rng = np.random.default_rng(seed)
    rows = []
    while len(rows) < n:
        f = rng.uniform(M.ring_min, M.ring_max, 2)
        r = f - rng.uniform(M.spread_min, M.spread_max, 2)
        a = rng.uniform(M.arm_min, M.arm_max, 2)
        if np.all(r >= M.ring_min):
            rows.append([f[0], r[0], a[0], f[1], r[1], a[1]])
    return np.array(rows)


@pytest.mark.parametrize(
    "pipe",
    [
        Pipe(diameter=0.25),
        Pipe(shape="rectangular", width=0.25, height=0.22),
        Pipe(diameter=0.25, orientation="vertical"),
    ],
    ids=["round", "duct", "vertical"],
)
def test_headline_verdicts_reasons_and_smallest_clearance_agree(pipe):
    """Over random configurations: the smallest clearance is the least of every part's
    wall clearance, every pair and every running surface beyond the treads; a part
    interferes exactly when one of those it is in is below −EPS and then a reason names it;
    a configuration with an interfering part never fits."""
    for row in _random_joints(150, seed=7):
        fit = check_fit(M, Joints(**dict(zip(JOINT_NAMES, row, strict=True))), pipe)
        own = {p.name: [p.clearance] for p in fit.parts}
        for pair in fit.self_clearance:
            for name in pair.name.split("/"):
                own[name].append(pair.clearance)
        for t in fit.tracks:
            if t.gap + GAP_TOL < -EPS:
                own[f"{t.side}_track"].append(t.gap + GAP_TOL)
        for v in fit.verdicts:
            assert v.clearance == min(own[v.name])
            assert v.interferes == (v.clearance < -EPS)
            if v.interferes:
                label = v.name.replace("_", " ")
                assert any(label in r for r in fit.reasons), (v, fit.reasons)
        assert fit.min_clearance == min(min(c) for c in own.values())
        interfering = sum(v.interferes for v in fit.verdicts)
        if interfering:
            assert not fit.fits
            assert fit.cause == f"{interfering} part{'s' if interfering > 1 else ''} interfere" + (
                "s" if interfering == 1 else ""
            )
        assert fit.headline.startswith("Fits" if fit.fits else "Does not fit: ")
