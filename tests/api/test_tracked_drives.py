"""HTTP tests of drive torques, traction and robot export against hand statics and parsers."""

import io
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import trimesh
from fastapi.testclient import TestClient

from app.api.main import create_app
from app.core.config import Settings
from app.core.tracked.geometry import combine_inertia
from app.core.tracked.mechanism import (
    JOINT_NAMES,
    Joints,
    Mechanism,
    joints_for_track_pose,
    robot_parts,
)
from tests.api.conftest import field_of

M = Mechanism()
G = 9.81
HS_STALL = 35 * 0.0980665  # Hitec HS-7950TH at 7.4 V, N·m
VERTICAL = {"shape": "circular", "diameter": 0.25, "orientation": "vertical"}


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """An app whose sample bound is small enough to hit."""
    settings = Settings(
        viewer_enabled=False, max_samples=500, data_dir=tmp_path_factory.mktemp("d")
    )
    with TestClient(create_app(settings)) as c:
        yield c


def rho_prime(delta):
    rp, la = M.ring_pivot_radius, M.arm_length
    h = rp * math.sin(delta)
    return -rp * math.sin(delta) - rp * h * math.cos(delta) / math.sqrt(la**2 - h**2)


def test_lift_track_static_holding_torques(client):
    r = client.post("/api/tracked/drive-torques", json={"load_case": "lift_track"})
    assert r.status_code == 200, r.text
    out = r.json()
    drives = {d["name"]: d for d in out["drives"]}
    assert list(drives) == list(JOINT_NAMES)
    assert out["total_mass"] == pytest.approx(5.14)
    assert out["time_series"] is None
    # both rings of a side turned together swing the side rigidly: τ_f + τ_r = s m g y_com
    parts = robot_parts(M, Joints())
    for side, s in (("left", 1.0), ("right", -1.0)):
        m, com, _ = combine_inertia(p for p in parts if p.link.startswith(side))
        total = drives[f"{side}_front_ring"]["torque"] + drives[f"{side}_rear_ring"]["torque"]
        assert total == pytest.approx(s * m * G * com[1], rel=1e-12)
        assert abs(drives[f"{side}_arm"]["torque"]) < 1e-12  # pivot through the track centre
    for d in drives.values():
        assert d["peak_torque"] == pytest.approx(abs(d["torque"]))
        assert d["rated_torque"] == pytest.approx(0.5 * HS_STALL)
        assert d["stall_torque"] == pytest.approx(HS_STALL)
        assert d["margin"] == pytest.approx(1 - d["peak_torque"] / d["rated_torque"])
        assert d["ok"] == (d["peak_torque"] <= d["rated_torque"])
    assert out["limiting_drive"] == min(drives.values(), key=lambda d: d["margin"])["name"]
    assert {p["kind"]: p["paper_peak"] for p in out["paper"]} == {"arm": 3.6, "ring": 2.0}


def test_vertical_press_in_the_parallel_pose(client):
    fr, rr, arm = (float(x) for x in joints_for_track_pose(M, math.pi / 2, 0.0925, math.pi / 2))
    joints = Joints.symmetric(fr, rr, arm).model_dump()
    N = 60.0
    r = client.post(
        "/api/tracked/drive-torques",
        json={
            "load_case": "vertical_press",
            "joints": joints,
            "payload": N,
            "servo": "dynamixel_mx64",
        },
    )
    assert r.status_code == 200, r.text
    drives = {d["name"]: d for d in r.json()["drives"]}
    hand = N * rho_prime(0.5 * (fr - rr)) / 2  # τ_f δφ_f + τ_r δφ_r = N δρ
    assert drives["left_front_ring"]["torque"] == pytest.approx(hand, rel=1e-12)
    assert drives["right_rear_ring"]["torque"] == pytest.approx(-hand, rel=1e-12)
    assert drives["left_arm"]["servo"] == "dynamixel_mx64"
    assert r.json()["payload"] == N


def test_trajectory_time_series_and_peaks(client):
    traj = {
        "t_end": 2.0,
        "dt": 0.02,
        "drives": {
            "left_arm": {"expression": "0.6723 + 0.5*sin(pi*time)"},
            "left_front_ring": {"table": [[0, 1.7777], [1, 1.68], [2, 1.7777]]},
        },
    }
    r = client.post(
        "/api/tracked/drive-torques", json={"load_case": "lift_track", "trajectory": traj}
    )
    assert r.status_code == 200, r.text
    out = r.json()
    ts = out["time_series"]
    assert len(ts["t"]) == 101 and ts["t"][-1] == pytest.approx(2.0)
    assert set(ts["torques"]) == set(JOINT_NAMES)
    for d in out["drives"]:
        series = np.abs(ts["torques"][d["name"]])
        assert d["peak_torque"] == pytest.approx(series.max())
    assert ts["positions"]["left_arm"][25] == pytest.approx(0.6723 + 0.5 * math.sin(math.pi * 0.5))
    without = client.post(
        "/api/tracked/drive-torques", json={"trajectory": traj, "include_series": False}
    ).json()
    assert without["time_series"] is None
    assert [d["peak_torque"] for d in without["drives"]] == [
        d["peak_torque"] for d in out["drives"]
    ]


def test_traction_vertical_closed_form(client):
    r = client.post(
        "/api/tracked/traction",
        json={"pipe": VERTICAL, "mu": 0.6, "safety_factor": 1.5, "servo": "dynamixel_xh540_w270"},
    )
    assert r.status_code == 200, r.text
    out = r.json()
    W = 5.14 * G
    assert out["required_press_force"] == pytest.approx(1.5 * W / (2 * 0.6), rel=1e-12)
    assert out["can_hold"] and out["can_climb"] and out["limited_by"] is None
    assert out["sprocket_torque"] == pytest.approx(0.02794 * (1 - 0.011) * W / 2, rel=1e-12)
    assert out["required_drive_torque"] == pytest.approx(
        max(abs(v) for v in out["drive_torques"].values())
    )
    # the paper's servo (rated = 50 % of stall) is the limit of this design in this pipe
    paper = client.post("/api/tracked/traction", json={"pipe": VERTICAL, "surface": "steel"}).json()
    assert paper["limited_by"] == "servo" and paper["mu"] == 0.6


def test_export_files(client):
    mujoco = pytest.importorskip("mujoco")
    expected = {
        "urdf": ("application/xml", "tracked_robot.urdf"),
        "mjcf": ("application/xml", "tracked_robot.mjcf.xml"),
        "stl": ("model/stl", "tracked_robot.stl"),
        "glb": ("model/gltf-binary", "tracked_robot.glb"),
    }
    joints = Joints(left_arm=0.3).model_dump()
    files = {}
    for fmt, (media, name) in expected.items():
        r = client.post(f"/api/tracked/export/{fmt}", json={"joints": joints})
        assert r.status_code == 200, r.text
        assert r.headers["content-type"].startswith(media)
        assert r.headers["content-disposition"] == f'attachment; filename="{name}"'
        files[fmt] = r.content
    m = mujoco.MjModel.from_xml_string(files["mjcf"].decode())
    key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "configured")
    left_arm = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "left_arm")
    assert m.key_qpos[key][m.jnt_qposadr[left_arm]] == 0.3
    root = ET.fromstring(files["urdf"].decode().split("\n", 1)[1])
    assert {j.get("name") for j in root.findall("joint")} >= set(JOINT_NAMES)
    assert trimesh.load(io.BytesIO(files["stl"]), file_type="stl").volume > 0
    assert (
        "left_track" in trimesh.load(io.BytesIO(files["glb"]), file_type="glb").graph.nodes_geometry
    )
    r = client.post(
        "/api/tracked/export/pipe", json={"pipe": {"diameter": 0.3}, "format": "stl", "length": 0.4}
    )
    assert r.status_code == 200 and r.headers["content-disposition"].endswith('"pipe.stl"')
    bounds = trimesh.load(io.BytesIO(r.content), file_type="stl").bounds
    assert bounds[1][0] - bounds[0][0] == pytest.approx(0.4)


@pytest.mark.parametrize(
    ("path", "body", "loc"),
    [
        ("drive-torques", {"load_case": "hanging"}, ["body", "load_case"]),
        ("drive-torques", {"joints": {"left_arm": 2.0}}, ["body", "joints", "left_arm"]),
        ("drive-torques", {"load_case": "lift_track", "payload": 20}, ["body", "payload"]),
        ("drive-torques", {"load_case": "vertical_press", "payload": -1}, ["body", "payload"]),
        ("drive-torques", {"servo": "hitec_hs0"}, ["body", "servo"]),
        ("drive-torques", {"servos": {"left_leg": "hitec_hs7950th"}}, ["body", "servos"]),
        ("drive-torques", {"mechanism": {"arm_mass": -1}}, ["body", "mechanism", "arm_mass"]),
        (
            "drive-torques",
            {"trajectory": {"t_end": 2, "drives": {"left_arm": {"expression": "2*time"}}}},
            ["body", "trajectory", "drives", "left_arm"],
        ),
        (
            "drive-torques",
            {"trajectory": {"t_end": 2, "drives": {"right_arm": {"expression": "sin("}}}},
            ["body", "trajectory", "drives", "right_arm"],
        ),
        (
            "drive-torques",
            {"trajectory": {"t_end": 2, "drives": {"left_leg": {"expression": "0"}}}},
            ["body", "trajectory", "drives", "left_leg"],
        ),
        (
            "drive-torques",
            {"trajectory": {"t_end": 2, "drives": {"left_arm": {"table": [[0, 0], [0, 1]]}}}},
            ["body", "trajectory", "drives", "left_arm", "table"],
        ),
        ("traction", {"pipe": VERTICAL, "surface": "glass"}, ["body", "surface"]),
        ("traction", {"pipe": VERTICAL, "surface": "pvc", "mu": 0.5}, ["body", "mu"]),
        ("traction", {"pipe": VERTICAL, "safety_factor": 0.5}, ["body", "safety_factor"]),
        ("traction", {"pipe": {"diameter": 0.05}}, ["body", "pipe", "diameter"]),
        (
            "traction",
            {"pipe": VERTICAL, "joints": {"right_arm": 3}},
            ["body", "joints", "right_arm"],
        ),
        ("export/mjcf", {"joints": {"left_arm": 1.8}}, ["body", "joints", "left_arm"]),
        ("export/urdf", {"servo": "x"}, ["body", "servo"]),
        ("export/obj", {}, ["path", "fmt"]),
        ("export/pipe", {"pipe": {"diameter": 0.25}, "length": 0}, ["body", "length"]),
    ],
)
def test_bad_input_422(client, path, body, loc):
    r = client.post(f"/api/tracked/{path}", json=body)
    assert r.status_code == 422, r.text
    assert field_of(r)[: len(loc)] == loc


def test_trajectory_samples_are_bounded(small):
    body = {"trajectory": {"t_end": 10, "dt": 0.01, "drives": {"left_arm": {"expression": "0.1"}}}}
    r = small.post("/api/tracked/drive-torques", json=body)
    assert r.status_code == 422 and field_of(r) == ["body", "trajectory", "dt"]
    assert "at most 500" in r.json()["detail"][0]["msg"]
    body["trajectory"]["dt"] = 0.02  # 501 samples
    assert small.post("/api/tracked/drive-torques", json=body).status_code == 422
    body["trajectory"]["dt"] = 0.025  # 401 samples
    assert small.post("/api/tracked/drive-torques", json=body).status_code == 200


def test_drive_torques_take_the_load_placement(client):
    """The design's drive set-up's ``placement`` reaches the torques: the wall force P of
    vertical_press at the track's outer edge instead of below the pivot turns the arm (its
    axis along the track) by P·w/2 more (the force normal to the running surface, half the
    track width w off the axis), and equals the design's own call."""
    from app.core.tracked.design import DriveSetup, TrackedDesign, design_drive_torques

    P = 10.0

    def arms(placement):
        body = {"load_case": "vertical_press", "payload": P, "placement": placement}
        r = client.post("/api/tracked/drive-torques", json=body)
        assert r.status_code == 200, r.text
        return {d["name"]: d["torque"] for d in r.json()["drives"]}

    centre, edge = arms("centre"), arms("outer_edge")
    for side in ("left", "right"):
        turn = edge[f"{side}_arm"] - centre[f"{side}_arm"]
        assert abs(turn) == pytest.approx(P * M.track_width / 2, rel=1e-9)
    setup = DriveSetup(load_case="vertical_press", payload=P, placement="outer_edge")
    own = design_drive_torques(TrackedDesign(drives=setup))
    assert dict(zip(JOINT_NAMES, own.torque.tolist(), strict=True)) == pytest.approx(edge)
    bad = client.post("/api/tracked/drive-torques", json={"placement": "middle"})
    assert bad.status_code == 422 and bad.json()["detail"][0]["loc"] == ["body", "placement"]
