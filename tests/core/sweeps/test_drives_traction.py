"""Sweep analyses ``drives`` and ``traction`` against direct calls and hand formulas."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from app.core.designs import new_design
from app.core.sweeps import ANALYSES, JobManager, SweepSpec, SweepSpecError, evaluate_point, plan
from app.core.tracked.autofit import autofit
from app.core.tracked.drives import drive_torques
from app.core.tracked.mechanism import JOINT_NAMES
from app.core.tracked.pipes import Pipe
from app.core.tracked.servos import SERVOS
from app.core.tracked.sweep_analyses import LIMITED_BY_CODES, drives_vectorized
from app.core.tracked.traction import FRICTION, traction
from tests.core.sweeps.test_sweeps import _assert_rows_equal_reference

BIG = 10**6
TORQUES = [f"drives.{n}_torque" for n in JOINT_NAMES]
MARGINS = [f"drives.{n}_margin" for n in JOINT_NAMES]


def _plan(**kw):
    return plan(SweepSpec.model_validate({"family": "tracked", **kw}), max_points=BIG)


def _run(tmp_path, p, timeout=120.0):
    m = JobManager(tmp_path)
    job = m.submit(p)
    m.wait(job.id, timeout)
    assert job.status == "done", job.error
    return job.table.rows()


def test_registered_for_the_tracked_family_with_descriptions():
    for name in ("drives", "traction"):
        a = ANALYSES[name]
        assert a.families == ("tracked",) and a.description
    assert ANALYSES["drives"].vectorized and not ANALYSES["traction"].vectorized
    cols = ANALYSES["drives"].columns()
    assert {*TORQUES, *MARGINS, "drives.min_margin", "drives.limiting_drive_index"} <= set(cols)
    assert cols["drives.ok"] == "b"
    assert ANALYSES["traction"].columns()["traction.can_hold"] == "b"


# ----------------------------------------------------------------------------- drives
def test_payload_sweep_matches_drive_torques_and_is_linear_in_the_payload(tmp_path):
    payloads = [0.0, 15.0, 45.0]
    rings = [1.7777, 1.6]  # two configurations (the second: a narrower left ring spread)
    p = _plan(
        parameters={
            "drives.payload": {"values": payloads},
            "joints.left_front_ring": {"values": rings},
        },
        fixed={"drives.load_case": "vertical_press"},
        analyses=["drives"],
    )
    rows = _run(tmp_path, p)
    assert len(rows) == 6 and not any(r["error"] for r in rows)
    d = new_design("tracked").tracked
    by = {}
    for r in rows:
        joints = d.joints.model_copy(update={"left_front_ring": r["joints.left_front_ring"]})
        ref = drive_torques(
            d.mechanism,
            joints,
            "vertical_press",
            payload=r["drives.payload"],
            servo=d.drives.servo,
            rated_fraction=d.drives.rated_fraction,
        )
        for k in range(6):
            assert r[TORQUES[k]] == pytest.approx(ref.peak[k], rel=1e-12, abs=1e-12)
            assert r[MARGINS[k]] == pytest.approx(ref.ratings[k].margin, rel=1e-12, abs=1e-12)
        assert r["drives.ok"] == all(x.ok for x in ref.ratings)
        assert r["drives.min_margin"] == pytest.approx(min(x.margin for x in ref.ratings))
        by[(r["joints.left_front_ring"], r["drives.payload"])] = np.array([r[c] for c in TORQUES])
    # hand-derivable: τ(P) − τ(0) ∝ P (the press force enters the statics linearly), so from
    # three payloads (τ(45) − τ(0))·15 = (τ(15) − τ(0))·45; the wall normal force acts through
    # the track's pivot axis, so the arm drives carry none of it, the ring drives do
    for ring in rings:
        t0, t1, t2 = (by[(ring, P)] for P in payloads)
        np.testing.assert_allclose((t2 - t0) * 15.0, (t1 - t0) * 45.0, rtol=1e-9, atol=1e-12)
        assert np.all(t2[[0, 1, 3, 4]] - t0[[0, 1, 3, 4]] > 1e-3)
        np.testing.assert_allclose(t2[[2, 5]], 0.0, atol=1e-9)


def test_rated_fraction_sweep_gives_margin_one_minus_peak_over_fraction_of_stall(tmp_path):
    servos = ["hitec_hs7950th", "dynamixel_xm430_w350"]
    # A fraction outside the field's bounds (0, 1] is refused when the sweep is planned.
    for bad, at in (([0.0, 0.5], 0), ([0.5, 1.5], 1)):
        with pytest.raises(SweepSpecError) as info:
            _plan(parameters={"drives.rated_fraction": {"values": bad}}, analyses=["drives"])
        assert info.value.loc == ("parameters", "drives.rated_fraction", "values", at)
    fractions = [0.1, 0.25, 0.5, 1.0]
    p = _plan(
        parameters={
            "drives.rated_fraction": {"values": fractions},
            "drives.servo": {"values": servos},
        },
        analyses=["drives"],
    )
    rows = _run(tmp_path, p)
    assert len(rows) == 8
    peaks = None
    oks = set()
    for r in rows:
        f, servo = r["drives.rated_fraction"], r["drives.servo"]
        if not 0 < f <= 1:
            assert r["error"] and "rated_fraction" in r["error"], r
            assert r["drives.min_margin"] is None and r["drives.ok"] is None
            continue
        assert r["error"] is None, r
        peak = np.array([r[c] for c in TORQUES])
        if peaks is None:
            peaks = peak
        np.testing.assert_array_equal(peak, peaks)  # the rating does not change the torques
        rated = f * SERVOS[servo].stall_torque
        margin = 1.0 - peak / rated
        np.testing.assert_allclose([r[c] for c in MARGINS], margin, rtol=1e-12, atol=1e-12)
        assert r["drives.min_margin"] == pytest.approx(margin.min(), rel=1e-12)
        assert r["drives.ok"] == bool(np.all(peak <= rated))
        assert r["drives.rated_torque"] == pytest.approx(rated, rel=1e-12)
        # one servo for all drives: the limiting drive is the one with the largest torque
        assert peak[int(r["drives.limiting_drive_index"])] == pytest.approx(peak.max())
        oks.add(r["drives.ok"])
    assert oks == {True, False}  # the sweep crosses the rating


def test_vectorized_drives_equal_point_by_point_with_invalid_joints(tmp_path):
    p = _plan(
        parameters={
            "joints.left_arm": {"values": [0.4, 0.6723, 0.9, 9.0]},
            "joints.left_front_ring": {"values": [1.6, 1.7777, 1.9]},
            "drives.load_case": {"values": ["lift_track", "vertical_press", "axial_gravity"]},
            "mechanism.arm_length": {"values": [0.053, 0.06]},
        },
        fixed={"drives.payload": 20.0},
        analyses=["fit", "drives"],
    )
    out, errors = drives_vectorized(p, np.arange(p.n_points))
    bad = {i for i, _ in errors}
    assert 0 < len(bad) < p.n_points
    assert not np.any(out["_ok"][sorted(bad)]) and np.all(np.delete(out["_ok"], sorted(bad)))
    rows = _run(tmp_path, p)
    assert any(r["error"] for r in rows) and any(r["drives.ok"] is not None for r in rows)
    _assert_rows_equal_reference(p, rows, ["fit", "drives"])


def test_vectorized_drives_apply_the_load_placement(tmp_path):
    # a force at a track's edge gives the arm drives P·w/2 (docs/mechanism.md): the vectorized
    # path must place it as the per-point reference does
    p = _plan(
        parameters={
            "joints.left_arm": {"values": [0.5, 0.6723, 0.8]},
            "drives.placement": {"values": ["centre", "outer_edge", "front_end"]},
        },
        fixed={"drives.payload": 20.0, "drives.load_case": "vertical_press"},
        analyses=["drives"],
    )
    rows = _run(tmp_path, p)
    _assert_rows_equal_reference(p, rows, ["drives"])
    arm = {r["drives.placement"]: r["drives.left_arm_torque"] for r in rows}
    assert arm["outer_edge"] > arm["centre"] + 0.1


# ----------------------------------------------------------------------------- traction
def _direct(design, **pipe):
    t = design.tracked
    return traction(
        t.mechanism,
        Pipe(**pipe),
        joints=t.joints,
        safety_factor=t.drives.safety_factor,
        servo=t.drives.servo,
        rated_fraction=t.drives.rated_fraction,
        params=t.params,
    )


def _check_direct(rows, pipe_of):
    base = new_design("tracked")
    for r in rows:
        ref = _direct(base, **pipe_of(r))
        assert r["traction.can_hold"] == ref.can_hold, r
        assert r["traction.can_climb"] == ref.can_climb, r
        assert r["traction.limited_by_code"] == LIMITED_BY_CODES[ref.limited_by]
        assert r["traction.hold_limited_by_code"] == LIMITED_BY_CODES[ref.hold_limited_by]
        for k in ("required_press_force", "required_drive_torque", "sprocket_torque", "mu"):
            v = getattr(ref, k)
            assert r[f"traction.{k}"] == (None if v is None else pytest.approx(v, rel=1e-12))


def _monotone_in_mu(rows, keys):
    """Per combination of ``keys``: sorted by μ, can_hold never goes from true to false."""
    mixed = 0
    for _, group in itertools.groupby(
        sorted(rows, key=lambda r: [r[k] for k in keys]), key=lambda r: [r[k] for k in keys]
    ):
        group = sorted(group, key=lambda r: r["traction.mu"])
        holds = [r["traction.can_hold"] for r in group]
        for lo, hi in itertools.pairwise(holds):
            assert not (lo and not hi), [(r["traction.mu"], r["traction.can_hold"]) for r in group]
        mixed += len(set(holds)) == 2
    return mixed


def test_traction_over_surface_inclination_and_diameter(tmp_path):
    surfaces = list(FRICTION)
    p = _plan(
        parameters={
            "pipe.surface": {"values": surfaces},
            "pipe.inclination": {"values": [0.0, 0.3, 0.6]},
            "pipe.diameter": {"values": [0.05, 0.2, 0.25]},  # no track fits, too small (fit), fits
        },
        fixed={"pipe.orientation": "inclined"},
        analyses=["traction"],
    )
    rows = _run(tmp_path, p)
    assert len(rows) == 81
    bad = [r for r in rows if r["pipe.diameter"] < 0.1]
    assert all(r["error"] and "diameter" in r["error"] for r in bad)
    assert all(r["traction.can_hold"] is None for r in bad)
    good = [r for r in rows if r["pipe.diameter"] > 0.1]
    assert not any(r["error"] for r in good)
    assert {r["traction.limited_by_code"] for r in good} >= {0, 1, 2}
    assert all(r["traction.mu"] == FRICTION[r["pipe.surface"]][0] for r in good)

    def pipe_of(r):
        return {
            "diameter": r["pipe.diameter"],
            "orientation": "inclined",
            "inclination": r["pipe.inclination"],
            "surface": r["pipe.surface"],
        }

    _check_direct(good, pipe_of)
    assert _monotone_in_mu(good, ["pipe.inclination", "pipe.diameter"]) >= 2


def test_traction_in_a_vertical_pipe_press_force_by_hand(tmp_path):
    base = new_design("tracked").tracked
    vertical = {"diameter": 0.25, "orientation": "vertical"}
    joints = autofit(base.mechanism, Pipe(**vertical)).joints
    assert joints is not None
    p = _plan(
        parameters={
            "pipe.surface": {"values": list(FRICTION)},
            "drives.rated_fraction": {"values": [0.5, 1.0]},
            "params.P_u": {"values": [0.0, 10.0]},
        },
        fixed={
            "pipe.orientation": "vertical",
            **{f"joints.{n}": getattr(joints, n) for n in JOINT_NAMES},
        },
        analyses=["traction"],
    )
    rows = _run(tmp_path, p)
    assert len(rows) == 36 and not any(r["error"] for r in rows)
    pr = base.params
    sf = base.drives.safety_factor
    for r in rows:
        mu = FRICTION[r["pipe.surface"]][0]
        # vertical pipe, no cross weight, no rolling loss: 2 μ P = SF (G − F_w + P_u)
        P = sf * (pr.G - pr.F_w + r["params.P_u"]) / (2 * mu)
        assert r["traction.required_press_force"] == pytest.approx(P, rel=1e-9)
        # friction is always enough with a press force; the drives' rating decides
        assert r["traction.can_hold"] == (P <= r["traction.max_press_force"] + 1e-9)
        assert r["traction.limited_by_code"] in (0, LIMITED_BY_CODES["servo"])
    codes = {r["traction.limited_by_code"] for r in rows}
    assert codes == {0, 3}
    assert _monotone_in_mu(rows, ["drives.rated_fraction", "params.P_u"]) >= 1
    # against single traction calls (the design's joints, rating and params)
    for r in rows[::5]:
        design = p.design(r["index"])
        t = design.tracked
        ref = traction(
            t.mechanism,
            t.pipe,
            joints=t.joints,
            safety_factor=t.drives.safety_factor,
            servo=t.drives.servo,
            rated_fraction=r["drives.rated_fraction"],
            params=base.params.model_copy(update={"P_u": r["params.P_u"]}),
        )
        assert r["traction.can_hold"] == ref.can_hold
        assert r["traction.max_press_force"] == pytest.approx(ref.max_press_force, rel=1e-12)
        assert math.isfinite(r["traction.sprocket_torque"] or 0.0)


def test_traction_rows_equal_evaluate_point(tmp_path):
    p = _plan(
        parameters={
            "pipe.surface": {"values": ["steel", "pvc_oily"]},
            "joints.left_arm": {
                "values": [0.6723, 9.0]
            },  # 9 rad: beyond the joint limits, row errors
            "drives.safety_factor": {"values": [1.0, 3.0]},
        },
        analyses=["traction", "drives"],
    )
    rows = _run(tmp_path, p)
    assert sum(1 for r in rows if r["error"]) == 4
    _assert_rows_equal_reference(p, rows, ["traction", "drives"])
    for r in rows:
        if r["error"] is None:
            ref, err = evaluate_point(p.design(r["index"]), ["traction"])
            assert err is None and r["traction.can_hold"] == ref["traction.can_hold"]
