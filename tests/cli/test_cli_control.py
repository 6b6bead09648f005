"""The CLI's closed-loop options of ``simulate``, and a controller kept through a design file."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from app.__main__ import main
from app.api.main import create_app
from app.core.config import Settings
from app.core.designs import Design
from app.core.documents import read_design_file


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_heading_hold_flag_against_the_same_disturbance(capsys):
    base = ("simulate", "paper-section-8", "--t-end", "2", "--disturbance", '{"s2": 0.021}')
    code, out, err = _run(capsys, *base)
    assert code == 0, err
    opened = json.loads(out)
    code, out, err = _run(capsys, *base, "--heading-hold", "--speed-control", "0.1")
    assert code == 0, err
    closed = json.loads(out)
    assert set(closed["control"]["gains"]) == {"speed", "heading", "lateral"}
    # equal torques on unequal slips turn the open-loop robot into the wall (the run stops)
    assert opened["stopped_at"] is not None and "control" in opened
    assert closed["stopped_at"] is None and max(map(abs, closed["x_C"])) < 1e-3
    assert abs(closed["control"]["speed"][-1] - 0.1) < 1e-3


def test_bad_controller_json_is_a_usage_error_naming_the_field(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "paper-section-8", "--controller", '{"period": 0}'])
    assert exc.value.code == 2
    assert (
        "--controller: period: Input should be greater than or equal to" in capsys.readouterr().err
    )


def test_a_design_files_controller_survives_export_and_import(tmp_path: Path, capsys):
    ctl = {"heading_hold": True, "heading_bandwidth": 8.0, "heading": "0.01*time"}
    design = Design(name="held", tracked={"simulation": {"controller": ctl}})
    src = tmp_path / "held.json"
    src.write_text(design.model_dump_json())
    target = tmp_path / "held.design.json"
    code, _, err = _run(capsys, "export", str(src), "-o", str(target))
    assert code == 0, err
    again = read_design_file(json.loads(target.read_text()))
    kept = again.tracked.simulation.controller.model_dump()
    assert {k: kept[k] for k in ctl} == ctl
    with TestClient(create_app(Settings(viewer_enabled=False, data_dir=tmp_path / "db"))) as c:
        r = c.post("/api/designs/import", content=target.read_bytes())
        assert r.status_code == 201, r.text
        stored = r.json()["tracked"]["simulation"]["controller"]
        assert stored["heading_hold"] is True and stored["heading"] == "0.01*time"
        # a stored design's controller drives its run
        r = c.post("/api/tracked/simulate", json={"design_id": r.json()["id"], "t_end": 1})
        assert r.status_code == 200, r.text
        assert r.json()["control"]["gains"]["heading"]["kp"] > 0
