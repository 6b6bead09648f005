"""``python -m app validate``: the report's rows on stdout, ``--out`` files by suffix, exit
code 1 when a row fails, one-line errors for bad output names."""

from __future__ import annotations

import json

import pytest

from app.__main__ import main
from app.core.validation import Report, read_report
from app.core.validation.cases import CASES, Case


@pytest.fixture
def two_cases(monkeypatch):
    """Two quick cases instead of the whole report (the report's own test runs it)."""
    chosen = [CASES["tracked-kinematics"], CASES["tracked-servo"]]
    monkeypatch.setattr("app.core.validation.report.selected", lambda subset: chosen)
    return chosen


def test_validate_writes_json_and_html(tmp_path, capsys, two_cases):
    js, html = tmp_path / "r.json", tmp_path / "r.html"
    code = main(["validate", "--subset", "fast", "--out", str(js), "--out", str(html)])
    out, err = capsys.readouterr()
    assert code == 0, out + err
    report = read_report(js)
    expected = [r.id for c in two_cases for r in c.run()]
    assert [r.id for r in report.rows] == expected
    assert isinstance(report, Report) and report.subset == "fast"
    text = html.read_text()
    assert text.startswith("<!doctype html>") and all(f"id='{i}'" in text for i in expected)
    lines = out.strip().splitlines()
    assert len(lines) == len(expected) + 1
    assert lines[-1].startswith(f"{len(expected)} rows: ")
    assert "validate: tracked-kinematics" in err
    assert json.loads(js.read_text())["engines"][0]["name"] == "Python"


def test_validate_exits_1_when_a_row_fails(tmp_path, capsys, monkeypatch):
    def broken():
        raise RuntimeError("core changed")

    case = Case("broken", "tracked", False, broken)
    monkeypatch.setattr("app.core.validation.report.selected", lambda subset: [case])
    code = main(["validate", "--quiet", "--out", str(tmp_path / "r.json")])
    out, _ = capsys.readouterr()
    assert code == 1
    row = read_report(tmp_path / "r.json").rows[0]
    assert row.verdict == "fails" and "RuntimeError: core changed" in row.reason
    assert "fails" in out.splitlines()[0]


@pytest.mark.parametrize(
    ("name", "message"),
    [("r.txt", "must end in .html or .json"), ("missing/r.json", "does not exist")],
)
def test_validate_rejects_bad_output_names(tmp_path, capsys, name, message):
    code = main(["validate", "--out", str(tmp_path / name)])
    _, err = capsys.readouterr()
    assert code == 1 and message in err and err.count("\n") == 1
