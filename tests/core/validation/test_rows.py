"""Verdicts of a row, decided by hand: studio vs check within the tolerance, the paper vs
the check, the studio's transcription of the print vs the paper, a missing engine."""

from __future__ import annotations

import math

from app.core.validation.rows import MAX_CURVE_POINTS, Curve, Value, judge, make_row


def _v(value, role="model", label="studio"):
    return Value(label=label, value=value, role=role)


def test_agrees_differs_fails():
    check = Value(label="check", value=2.0)
    verdict, reason, d, dp = judge([_v(2.0 + 2e-10)], check, Value(label="p", value=2.0), tol=1e-9)
    assert (verdict, reason) == ("agrees", "")
    assert abs(d - 1e-10) < 1e-15 and dp == 0.0
    verdict, reason, d, dp = judge(
        [_v(2.0)], check, Value(label="p", value=2.5), tol=1e-9, differs_because="D9"
    )
    assert (verdict, reason) == ("differs", "D9") and dp == 0.25
    verdict, reason, d, _ = judge([_v(2.2)], check, Value(label="p", value=2.0), tol=1e-3)
    assert verdict == "fails" and "+1.00e-01" in reason and abs(d - 0.1) < 1e-12


def test_paper_without_a_number():
    check = Value(label="check", value=1.0)
    assert judge([_v(1.0)], check, Value(label="p", text="curve"), tol=1e-9)[0] == "agrees"
    out = judge([_v(1.0)], check, Value(label="p", text="curve"), tol=1e-9, differs_because="x")
    assert out[:2] == ("differs", "x")


def test_the_studio_transcription_must_reproduce_the_print():
    check = Value(label="check", value=1.0)
    paper = Value(label="p", value=3.0)
    ok = judge([_v(1.0), _v(3.0, role="print")], check, paper, tol=1e-9, differs_because="D2")
    assert ok[0] == "differs"
    bad = judge([_v(1.0), _v(3.1, role="print")], check, paper, tol=1e-9)
    assert bad[0] == "fails" and "does not reproduce the print" in bad[1]


def test_zero_check_uses_the_absolute_tolerance():
    zero = Value(label="check", value=0.0)
    assert judge([_v(1e-16)], zero, Value(label="p", value=0.0), tol=1e-6)[0] == "agrees"
    assert judge([_v(1e-3)], zero, Value(label="p", value=0.0), tol=1e-6)[0] == "fails"
    # a paper bound (infinite paper tolerance) holds whatever the check
    out = judge([_v(0.0)], zero, Value(label="p", value=3.6), tol=1e-6, paper_tol=math.inf)
    assert out[0] == "agrees"
    out = judge([_v(0.0)], zero, Value(label="p", value=0.0055), tol=1e-6, paper_tol=1e-9)
    assert out[0] == "differs"


def test_missing_engine():
    row = make_row(
        id="x",
        family="tracked",
        source="eq. 1",
        quantity="q",
        unit="m",
        paper=Value(label="p", value=1.0),
        studio=[_v(1.0)],
        check=Value(label="MuJoCo", text="not installed"),
        check_method="MuJoCo",
        tol=1e-9,
        missing="MuJoCo (pip install mujoco-core)",
    )
    assert row.verdict == "not run" and "MuJoCo" in row.reason and row.rel_diff is None


def test_curves_are_thinned_and_keep_their_ends():
    n = 1001
    c = Curve(label="c", x=[i / 7 for i in range(n)], y=[i * i / 3 for i in range(n)])
    assert len(c.x) == len(c.y) <= MAX_CURVE_POINTS + 1
    assert (
        c.x[0] == 0 and c.x[-1] == float(f"{1000 / 7:.6g}") and c.y[-1] == float(f"{1e6 / 3:.6g}")
    )
