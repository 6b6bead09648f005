"""The fast part of the validation report as a regression guard: point checks, closed forms
and short MuJoCo runs (``build_report("fast")``), compared row by row with the committed
report ``docs/validation/report.json`` (``make validate``).  A row whose verdict changes, a
row that appears or disappears, or a row that fails makes this test fail; regenerate and
commit the report when the change is meant."""

from __future__ import annotations

import re

import pytest

import app
from app.core.validation import build_report, read_report, report_html
from app.core.validation.stored import STORED_REPORT

REGENERATE = "run `make validate` and commit docs/validation/report.json if this is meant"


@pytest.fixture(scope="module")
def fast():
    pytest.importorskip("mujoco")  # the committed report was made with MuJoCo
    return build_report("fast")


@pytest.fixture(scope="module")
def committed():
    return read_report(STORED_REPORT)


def test_no_row_fails(fast):
    bad = [(r.id, r.reason) for r in fast.rows if r.verdict in ("fails", "not run")]
    assert not bad


def test_verdicts_match_the_committed_report(fast, committed):
    before = {r.id: r for r in committed.rows if not r.slow}
    now = {r.id: r for r in fast.rows}
    assert sorted(now) == sorted(before), REGENERATE
    changed = {
        i: (before[i].verdict, now[i].verdict) for i in now if now[i].verdict != before[i].verdict
    }
    assert not changed, f"verdicts changed (committed → now): {changed}; {REGENERATE}"


def test_the_committed_report_covers_both_papers(committed):
    """Every equation and figure of the papers that the studio implements has a row."""
    sources = " | ".join(r.source for r in committed.rows)
    tracked = [
        "3.1",
        "3.2",
        "3.3",
        "3.4",
        "3.5",
        "3.6",
        "4.1",
        "4.15",
        "4.16",
        "4.17",
        "4.18",
        "4.19",
        "4.20",
        "Fig. 11c",
        "Fig. 11d",
        "Fig. 11e",
        "section 5",
        "section 6",
        "HS-7950TH",
    ]
    rolling = [
        "1",
        "2",
        "14",
        "15",
        "18",
        "19",
        "20",
        "21",
        "22",
        "25",
        "26",
        "27",
        "28",
        "29",
        "30",
        "31",
        "32",
        "33",
        "34",
        "35",
        "36",
        "37",
        "38",
        "39",
        "Fig. 13a",
        "Fig. 13b",
        "Fig. 13c",
        "Fig. 14",
        "Fig. 15a",
        "Fig. 15b",
    ]
    for fam, wanted in (("tracked", tracked), ("rolling", rolling)):
        text = " | ".join(r.source for r in committed.rows if r.family == fam)
        missing = [w for w in wanted if not re.search(rf"(?<![\d.]){re.escape(w)}(?![\d])", text)]
        assert not missing, (fam, missing, sources)
    assert {r.verdict for r in committed.rows} <= {"agrees", "differs"}
    assert committed.subset == "full" and set(committed.seconds) == {"fast", "slow"}
    assert any(r.slow for r in committed.rows)


def test_the_report_states_version_date_and_engines(fast):
    import mujoco

    assert fast.studio_version == app.__version__
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\+00:00", fast.created)
    engines = {e.name: e.version for e in fast.engines}
    assert engines["MuJoCo"] == mujoco.__version__
    assert {"Python", "NumPy", "SciPy", "SymPy"} <= set(engines)


def test_the_html_report_is_self_contained(fast):
    html = report_html(fast)
    assert "<script" not in html and "<link" not in html and " src=" not in html
    assert re.findall(r"https?://[^\"' ]+", html) == ["http://www.w3.org/2000/svg"] * html.count(
        "<svg"
    )
    assert html.count("<svg") == sum(r.plot is not None for r in fast.rows) > 0
    for row in fast.rows:
        assert f"id='{row.id}'" in html
    assert f"Locomotion Studio <b>{app.__version__}</b>" in html and fast.created in html
