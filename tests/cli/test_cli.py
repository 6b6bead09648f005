"""``python -m app simulate|export|presets``: designs in, JSON/CSV out, one-line errors."""

from __future__ import annotations

import csv
import io
import json
import subprocess
import sys
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from app.__main__ import build_parser, main
from app.api.main import create_app
from app.cli import COMMANDS
from app.core.config import Settings
from app.core.designs import Design
from app.core.documents import FILE_FORMAT
from app.core.tracked.design import TrackedDesign
from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.params import PRESETS
from app.core.tracked.profiles import StraightProfile
from app.core.tracked.simulate import simulate

ROOT = Path(__file__).resolve().parents[2]


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _design_file(tmp_path: Path, design: Design, name: str = "d.json") -> Path:
    path = tmp_path / name
    path.write_text(design.model_dump_json())
    return path


def test_commands_are_registered_and_serve_stays_the_default():
    assert {"simulate", "export", "presets"} <= set(COMMANDS)
    assert build_parser().parse_args([]).command is None
    assert build_parser().parse_args(["simulate", "x"]).command == "simulate"


def test_simulate_a_preset_matches_the_core(capsys):
    code, out, err = _run(capsys, "simulate", "paper-section-8", "--t-end", "1", "--dt", "0.1")
    assert code == 0 and err == ""
    got = json.loads(out)
    expected = simulate(
        TrackedModel(PRESETS["paper-section-8"]), torques=(0.2, 0.2), t_end=1.0, dt=0.1
    )
    in_pipe = {
        k: got.pop(k)
        for k in ("gamma", "gamma_source", "pipe", "clearance", "contacts", "stopped_at")
        + ("verdict", "traction")
    }
    assert got == json.loads(json.dumps(expected.as_dict()))
    assert in_pipe["gamma_source"] == "pipe" and in_pipe["stopped_at"] is None
    # the design's Ø250 mm horizontal pipe: γ = 0, a straight run touches nothing
    assert in_pipe["gamma"] == 0.0 and in_pipe["contacts"] == []
    assert in_pipe["verdict"].startswith("No wall contact")


def test_simulate_csv_file_has_the_json_values(tmp_path, capsys):
    # equal torques: a straight run, no wall contact stops it in the design's pipe
    args = (
        "simulate",
        "paper-section-8",
        "--torques",
        "0.1*sin(time)",
        "0.1*sin(time)",
        "--t-end",
        "0.5",
    )
    code, out, _ = _run(capsys, *args)
    assert code == 0
    as_json = json.loads(out)
    target = tmp_path / "run.csv"
    code, out, _ = _run(capsys, *args, "-o", str(target))
    assert code == 0 and out == ""
    rows = list(csv.reader(io.StringIO(target.read_text())))
    in_pipe = ("warnings", "gamma", "gamma_source", "pipe", "contacts", "stopped_at")
    in_pipe += ("verdict", "traction")  # JSON only; the clearance is a column
    assert rows[0] == [k for k in as_json if k not in in_pipe]
    assert len(rows) - 1 == len(as_json["t"]) == 51
    for j, name in enumerate(rows[0]):
        assert [float(r[j]) for r in rows[1:]] == as_json[name]
    # --format wins over the suffix
    code, out, _ = _run(capsys, *args, "--format", "csv")
    assert out.splitlines()[0].startswith("t,x_C,")


def test_simulate_a_design_file_with_a_profile(tmp_path, capsys):
    profile = StraightProfile(distance=0.2, v_max=0.1, a_max=0.2)
    tracked = TrackedDesign(
        params=PRESETS["paper-section-8"].model_copy(update={"H": 0.14}),
        simulation={"mode": "profile", "profile": profile, "dt": 0.05},
    )
    path = _design_file(tmp_path, Design(name="profiled", tracked=tracked))
    code, out, _ = _run(capsys, "simulate", str(path))
    assert code == 0
    got = json.loads(out)
    expected = simulate(TrackedModel(tracked.params), profile=profile, dt=0.05).as_dict()
    assert got["t"] == expected["t"] and got["M_n1"] == expected["M_n1"]
    assert got["y_C"][-1] == pytest.approx(0.2, abs=1e-9)


def test_simulate_reads_stdin(monkeypatch, capsys):
    doc = Design(name="piped").model_dump_json()
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(doc.encode())))
    code, out, _ = _run(capsys, "simulate", "-", "--t-end", "0.2", "--dt", "0.1")
    assert code == 0 and len(json.loads(out)["t"]) == 3


def test_export_normalizes_and_the_api_imports_it(tmp_path, capsys):
    old = tmp_path / "old.json"  # unversioned, hand-written
    old.write_text(json.dumps({"name": "Old file", "params": {"H": 0.13}, "variant": "published"}))
    target = tmp_path / "normal.design.json"
    code, out, err = _run(capsys, "export", str(old), "-o", str(target))
    assert code == 0 and out == "" and err == ""
    file = json.loads(target.read_text())
    assert file["format"] == FILE_FORMAT
    design = file["design"]
    assert design["schema_version"] == file["schema_version"] and design["forked_from"] is None
    assert design["tracked"]["params"]["H"] == 0.13 and design["tracked"]["params"]["m"] == 1.1
    # exporting the export changes nothing but the time stamp
    code, out, _ = _run(capsys, "export", str(target))
    again = json.loads(out)
    assert {k: v for k, v in again.items() if k != "exported"} == {
        k: v for k, v in file.items() if k != "exported"
    }
    code, out, _ = _run(capsys, "export", str(target), "--bare")
    assert json.loads(out) == design
    with TestClient(create_app(Settings(viewer_enabled=False, data_dir=tmp_path / "db"))) as c:
        r = c.post("/api/designs/import", content=target.read_bytes())
        assert r.status_code == 201 and r.json()["tracked"] == design["tracked"]


def test_presets(capsys):
    code, out, _ = _run(capsys, "presets")
    assert code == 0 and {line.split("\t")[0] for line in out.splitlines()} == set(PRESETS)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["simulate", "no-such-thing"], "no such file, nor a preset"),
        (["simulate", "BAD_JSON"], "not valid JSON"),
        (["simulate", "BAD_DESIGN"], "invalid design: tracked.params.m"),
        (["simulate", "paper-section-8", "--mode", "profile"], "simulation"),
        (["simulate", "paper-section-8", "--torques", "sin(", "0"], "motion function"),
        (["simulate", "paper-section-8", "--torques", "500", "500", "--t-end", "100"], "diverged"),
        (
            [
                "simulate",
                "paper-section-8",
                "--t-end",
                "100",
                "--dt",
                "0.0001",
                "--max-samples",
                "1000",
            ],
            "at most 1000",
        ),
        (["simulate", "paper-section-8", "-o", "MISSING_DIR/x.json"], "No such file or directory"),
        (["export", "DIRECTORY"], "is a directory"),
    ],
)
def test_errors_are_one_line_and_exit_1(tmp_path, capsys, argv, message):
    (tmp_path / "bad.json").write_text("{nope")
    (tmp_path / "bad-design.json").write_text(
        json.dumps({"schema_version": 2, "tracked": {"params": {"m": -1}}})
    )
    replace = {
        "BAD_JSON": str(tmp_path / "bad.json"),
        "BAD_DESIGN": str(tmp_path / "bad-design.json"),
        "MISSING_DIR/x.json": str(tmp_path / "missing" / "x.json"),
        "DIRECTORY": str(tmp_path),
    }
    code, out, err = _run(capsys, *[replace.get(a, a) for a in argv])
    assert code == 1 and out == ""
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert message in err
    assert not (tmp_path / "missing").exists()


def test_usage_errors_exit_2(capsys):
    for argv in (["simulate"], ["simulate", "x", "--format", "xml"], ["frobnicate"]):
        with pytest.raises(SystemExit) as stop:
            main(argv)
        assert stop.value.code == 2
    capsys.readouterr()


def test_progress_bar_goes_to_stderr_only(capsys):
    code, out, err = _run(capsys, "simulate", "paper-section-8", "--t-end", "0.5", "--progress")
    assert code == 0 and "simulating paper-section-8" in err
    json.loads(out)  # stdout stays clean JSON
    code, out, err = _run(capsys, "simulate", "paper-section-8", "--t-end", "0.5", "--no-progress")
    assert err == ""


def test_process_exit_codes_and_stderr():
    ok = subprocess.run(
        [
            sys.executable,
            "-m",
            "app",
            "simulate",
            "paper-section-8",
            "--t-end",
            "0.1",
            "--format",
            "csv",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert ok.returncode == 0 and ok.stdout.startswith("t,") and ok.stderr == ""
    bad = subprocess.run(
        [sys.executable, "-m", "app", "simulate", "nope"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert bad.returncode == 1 and bad.stdout == "" and len(bad.stderr.strip().splitlines()) == 1
    usage = subprocess.run(
        [sys.executable, "-m", "app", "simulate"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert usage.returncode == 2
