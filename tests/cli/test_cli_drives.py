"""``python -m app drive-torques|traction|export --format …``: the core's results, files."""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest
import trimesh

from app.__main__ import main
from app.cli import COMMANDS
from app.core.tracked.drives import demo_trajectory, drive_torques
from app.core.tracked.mechanism import JOINT_NAMES, Joints, Mechanism

M = Mechanism()


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_commands_are_registered():
    assert {"drive-torques", "traction", "export"} <= set(COMMANDS)


def test_drive_torques_json_and_csv(capsys):
    code, out, err = _run(
        capsys, "drive-torques", "paper-section-8", "--load-case", "vertical_press"
    )
    assert code == 0, err
    got = json.loads(out)
    # the design's drive set-up with the flag over its load case (the design's own call)
    from app.core.tracked.design import DriveSetup, drive_torques_for

    expected = drive_torques_for(M, Joints(), DriveSetup(load_case="vertical_press")).to_dict()
    assert got == json.loads(json.dumps(expected))
    assert got["drives"] == drive_torques(M, Joints(), "vertical_press").to_dict()["drives"]
    code, out, _ = _run(capsys, "drive-torques", "paper-section-8", "--demo", "--format", "csv")
    assert code == 0
    lines = out.strip().splitlines()
    assert lines[0].split(",") == ["t", *JOINT_NAMES]
    series = drive_torques(M, Joints(), trajectory=demo_trajectory(M, Joints())).series
    assert len(lines) == 1 + len(series.t)
    assert np.allclose(
        [float(x) for x in lines[-1].split(",")[1:]], series.torque[-1], rtol=0, atol=0
    )


def test_drive_torques_errors(capsys):
    code, _, err = _run(
        capsys, "drive-torques", "paper-section-8", "--drive", "left_arm", "3*time", "--t-end", "1"
    )
    assert code == 1 and "left_arm" in err and "outside the joint limits" in err
    code, _, err = _run(capsys, "drive-torques", "paper-section-8", "--drive", "left_arm", "0")
    assert code == 1 and "--t-end" in err


def test_traction_json(capsys):
    code, out, err = _run(capsys, "traction", "paper-section-8", "--mu", "0.6")
    assert code == 0, err
    got = json.loads(out)
    assert got["mode"] == "resting" and got["mu"] == 0.6
    assert set(got) >= {
        "can_hold",
        "can_climb",
        "required_press_force",
        "required_drive_torque",
        "sprocket_torque",
        "limited_by",
    }


def test_export_robot_formats(tmp_path, capsys):
    mujoco = pytest.importorskip("mujoco")
    target = tmp_path / "robot.xml"
    code, _, err = _run(capsys, "export", "paper-section-8", "-o", str(target))  # suffix → mjcf
    assert code == 0, err
    m = mujoco.MjModel.from_xml_string(target.read_text())
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "configured") == 0
    code, out, _ = _run(capsys, "export", "paper-section-8", "--format", "urdf")
    assert code == 0 and "<robot" in out
    stl = tmp_path / "r.stl"
    assert _run(capsys, "export", "paper-section-8", "-o", str(stl), "--in-pipe")[0] == 0
    assert trimesh.load(io.BytesIO(stl.read_bytes()), file_type="stl").volume > 0
    glb = tmp_path / "pipe.glb"
    assert _run(capsys, "export", "paper-section-8", "--format", "pipe-glb", "-o", str(glb))[0] == 0
    assert "pipe" in trimesh.load(str(glb)).graph.nodes_geometry
    # the design file stays the default
    code, out, _ = _run(capsys, "export", "paper-section-8")
    assert code == 0 and json.loads(out)["format"] == "locomotion-studio/design"


def _leaves(value, prefix=""):
    """``name → value`` of every leaf of nested JSON, named as the CSV names them."""
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            out |= _leaves(v, f"{prefix}.{k}" if prefix else k)
        return out
    if isinstance(value, list):
        out = {}
        for i, v in enumerate(value):
            out |= _leaves(v, f"{prefix}[{i}]")
        return out
    return {prefix: value}


def _cell(value) -> str:
    return "" if value is None else str(value) if isinstance(value, bool | str) else repr(value)


def test_traction_csv_is_the_json_but_its_notes(capsys):
    code, out, err = _run(capsys, "traction", "paper-section-8", "--mu", "0.6")
    assert code == 0, err
    got = json.loads(out)
    code, out, err = _run(capsys, "traction", "paper-section-8", "--mu", "0.6", "--format", "csv")
    assert code == 0, err
    header, *rows = list(csv.reader(io.StringIO(out)))
    assert header == ["quantity", "value"]
    notes = got.pop("notes")
    assert notes  # left out of the table
    assert dict(rows) == {k: _cell(v) for k, v in _leaves(got).items()}


def test_drive_torques_table_drives_is_one_row_per_drive(capsys):
    argv = ("drive-torques", "paper-section-8", "--demo")
    code, out, _ = _run(capsys, *argv)
    drives = json.loads(out)["drives"]
    code, out, err = _run(capsys, *argv, "--format", "csv", "--table", "drives")
    assert code == 0, err
    rows = list(csv.DictReader(io.StringIO(out)))
    assert [r["name"] for r in rows] == list(JOINT_NAMES)
    for row, drive in zip(rows, drives, strict=True):
        assert row == {k: _cell(v) for k, v in _leaves(drive).items()}


def test_drive_torques_csv_without_a_trajectory_is_the_drives_table(capsys):
    # as the API's default: no time series to write, so one row per drive
    code, out, err = _run(capsys, "drive-torques", "paper-section-8", "--format", "csv")
    assert code == 0, err
    rows = list(csv.DictReader(io.StringIO(out)))
    assert [r["name"] for r in rows] == list(JOINT_NAMES)


@pytest.mark.parametrize("command", ["drive-torques", "traction", "fit"])
def test_a_rolling_design_is_refused_by_name(capsys, command):
    code, out, err = _run(capsys, command, "sqr-default")
    assert code == 1 and out == ""
    assert err.startswith(f"error: {command}: the sqr family has no ") and err.count("\n") == 1


def test_drive_flags_go_over_the_designs_drive_setup(tmp_path, capsys):
    """drive-torques runs the design's drive set-up (load case, payload, placement, servo);
    a flag replaces its field, a payload the load case does not use is refused."""
    from app.core.designs import new_design
    from app.core.documents import export_file
    from app.core.tracked.design import DriveSetup, drive_torques_for

    design = new_design("tracked", "paper-section-8", name="edge press")
    setup = DriveSetup(load_case="vertical_press", payload=12.0, placement="outer_edge")
    design = design.model_copy(
        update={"tracked": design.tracked.model_copy(update={"drives": setup})}
    )
    path = tmp_path / "d.json"
    path.write_text(json.dumps(export_file(design)))
    code, out, err = _run(capsys, "drive-torques", str(path))
    assert code == 0, err
    assert json.loads(out)["drives"] == json.loads(
        json.dumps(drive_torques_for(M, Joints(), setup).to_dict()["drives"])
    )
    code, out, _ = _run(capsys, "drive-torques", str(path), "--placement", "centre")
    centre = drive_torques_for(M, Joints(), setup.model_copy(update={"placement": "centre"}))
    assert json.loads(out)["drives"] == json.loads(json.dumps(centre.to_dict()["drives"]))
    code, _, err = _run(
        capsys, "drive-torques", str(path), "--load-case", "lift_track", "--payload", "3"
    )
    assert code == 1 and "--payload" in err
