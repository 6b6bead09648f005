"""``python -m app fit|autofit|envelope|elbow``: the same numbers as the REST endpoints."""

from __future__ import annotations

import csv
import io
import json
import math

import pytest

from app.__main__ import main
from app.core.designs import Design
from app.core.tracked.design import TrackedDesign
from app.core.tracked.pipes import Pipe


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _file(tmp_path, pipe: Pipe):
    d = Design(tracked=TrackedDesign(pipe=pipe))
    path = tmp_path / "d.json"
    path.write_text(d.model_dump_json())
    return str(path)


def test_fit_json_and_csv(capsys):
    code, out, _ = _run(capsys, "fit", "paper-section-8")
    assert code == 0
    result = json.loads(out)
    assert result["fits"] and result["min_clearance"] == min(
        v["clearance"] for v in result["verdicts"]
    )
    code, out, _ = _run(capsys, "fit", "paper-section-8", "--format", "csv")
    rows = list(csv.DictReader(io.StringIO(out)))
    assert {r["name"] for r in rows} == {p["name"] for p in result["parts"]}


def test_autofit_vertical_presses(capsys, tmp_path):
    path = _file(tmp_path, Pipe(shape="circular", diameter=0.26, orientation="vertical"))
    code, out, _ = _run(capsys, "autofit", path)
    assert code == 0
    result = json.loads(out)
    # Flat 50 mm tracks press the wall with their edges: 2·√(R² − 25²) between running surfaces.
    assert result["stance"] == pytest.approx(2 * math.sqrt(0.13**2 - 0.025**2), abs=1e-6)


def test_envelope_csv_has_the_paper_figures(capsys):
    code, out, _ = _run(capsys, "envelope", "paper-section-8", "--format", "csv")
    assert code == 0
    rows = {r["quantity"]: float(r["value"]) for r in csv.DictReader(io.StringIO(out))}
    assert rows["paper.round_min_diameter"] == 0.21
    assert rows["round_min_diameter"] == pytest.approx(0.21, abs=0.003)


def test_elbow_and_a_one_line_error(capsys, tmp_path):
    code, out, _ = _run(capsys, "elbow", "paper-section-8", "--bend-radius", "0.6")
    assert code == 0 and json.loads(out)["passes"]
    code, out, err = _run(capsys, "elbow", "paper-section-8", "--bend-radius", "0.05")
    assert code == 1 and out == ""
    assert err.startswith("error: bend_radius") and err.count("\n") == 1


def test_fit_tables_are_the_json_items(capsys):
    _, out, _ = _run(capsys, "fit", "paper-section-8")
    result = json.loads(out)
    code, out, err = _run(capsys, "fit", "paper-section-8", "--format", "csv", "--table", "tracks")
    assert code == 0, err
    rows = list(csv.DictReader(io.StringIO(out)))
    assert [r["side"] for r in rows] == [t["side"] for t in result["tracks"]] == ["left", "right"]
    code, out, _ = _run(capsys, "fit", "paper-section-8", "--format", "csv", "--table", "summary")
    summary = {r["quantity"]: r["value"] for r in csv.DictReader(io.StringIO(out))}
    assert summary["fits"] == "True" and float(summary["min_clearance"]) == result["min_clearance"]
    assert "reasons" not in summary and not any(q.startswith("parts") for q in summary)
