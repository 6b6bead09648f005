"""Playback clock and scene geometry, without a browser."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest
import viser.transforms as tf

from app.viewer import tracked_scene as ts
from app.viewer.markdown import expression_message
from app.viewer.playback import ClockGroup, Playback, Trajectory
from app.viewer.plots import decimate
from app.viewer.tracked_gui import param_display, pretty_symbol
from tests.viewer.fake_browser import wait_for


def _trajectory(t_end: float = 1.0) -> Trajectory:
    t = np.linspace(0.0, t_end, 11)
    return Trajectory(t=t, x=0 * t, y=2 * t, z=0 * t, beta=0.5 * t)


def test_trajectory_pose_is_read_off_the_samples():
    traj = _trajectory()
    pose = traj.pose_at(0.25)
    assert (pose.x, pose.y, pose.beta) == pytest.approx((0.0, 0.5, 0.125))
    assert traj.pose_at(5.0).y == pytest.approx(2.0)  # clamped at the end
    with pytest.raises(ValueError):
        Trajectory(t=np.zeros(2), x=np.zeros(3), y=np.zeros(2), z=np.zeros(2), beta=np.zeros(2))


def test_playback_plays_to_the_end_and_stops_its_thread():
    frames: list[float] = []
    stopped = threading.Event()
    pb = Playback(frames.append, on_stopped=stopped.set, rate_hz=100)
    pb.load(_trajectory(0.2))
    assert frames == [0.0] and pb.thread is None  # no thread before the first play
    pb.set_speed(2.0)
    pb.play()
    assert stopped.wait(3)
    assert not pb.playing and pb.time == pytest.approx(0.2) and frames[-1] == pytest.approx(0.2)
    assert frames == sorted(frames)
    pb.seek(0.05)
    assert frames[-1] == pytest.approx(0.05)
    pb.close(join_timeout=2)
    assert not pb.thread.is_alive()
    pb.play()  # closed: ignored
    assert not pb.playing


def test_playback_pause_and_loop():
    frames: list[float] = []
    pb = Playback(frames.append, rate_hz=100)
    pb.load(_trajectory(0.1))
    pb.set_loop(True)
    pb.play()
    wait_for(lambda: len(frames) > 30, what="looping frames")
    assert pb.playing  # a loop never ends by itself
    pb.pause()
    count = len(frames)
    threading.Event().wait(0.1)
    assert len(frames) <= count + 1
    pb.close(join_timeout=2)
    with pytest.raises(ValueError):
        pb.set_speed(0)


def test_clocks_of_a_group_take_turns():
    group = ClockGroup()
    yields: list[str] = []
    run_frames: list[float] = []
    run = Playback(
        run_frames.append, rate_hz=100, group=group, on_yield=lambda: yields.append("run")
    )
    other = Playback(lambda t: None, rate_hz=100, group=group, on_yield=lambda: yields.append("o"))
    try:
        run.load(_trajectory(5.0))
        run.play()
        assert group.holder is run and yields == []
        other.load(_trajectory(5.0))  # a new trajectory on the other clock: the run pauses
        assert not run.playing and yields == ["run"] and group.holder is other
        other.play()
        other.seek(0.5)  # the holder's own commands yield nothing
        assert other.playing and yields == ["run"]
        n = len(run_frames)
        run.seek(1.0)  # scrubbing the run takes the robot back
        assert not other.playing and yields == ["run", "o"] and run_frames[n:] == [1.0]
        run.play()
        wait_for(lambda: run.time > 1.05, what="the run plays on")
        assert not other.playing and yields == ["run", "o"]
        Playback(lambda t: None, group=group).play()  # nothing loaded: takes nothing
        assert group.holder is run
    finally:
        run.close(1.0)
        other.close(1.0)


def test_scene_geometry_helpers():
    # heading β turns local +y (the robot's forward axis) to (sin β, cos β, 0)
    for beta in (0.0, 0.3, -1.2, math.pi / 2):
        forward = tf.SO3(ts.heading_wxyz(beta)).apply(np.array([0.0, 1.0, 0.0]))
        assert forward == pytest.approx([math.sin(beta), math.cos(beta), 0.0], abs=1e-12)
    # tracks rest on the pipe wall with their outer lower edges; C at mid-height of the tracks
    R = 0.175
    half_span = 0.06 + 0.025
    expected = R - math.sqrt(R * R - half_span**2) + 0.03
    assert ts.rest_height_of_c(0.12, 0.35) == pytest.approx(expected)
    assert ts.rest_height_of_c(0.5, 0.35) == pytest.approx(R + 0.03)  # wider than the pipe
    vertices, faces = ts.open_tube(16)
    assert vertices.shape == (32, 3) and faces.shape == (32, 3)
    assert np.allclose(np.hypot(vertices[:, 0], vertices[:, 2]), 1.0)
    edges = ts.tube_edges(16, lines=4)
    assert edges.shape == (2 * 16 + 4, 2, 3)


def test_gui_formatting_helpers():
    assert pretty_symbol("W_{t1}") == "W_t1" and pretty_symbol("\\gamma") == "γ"
    h = param_display("H")
    assert h.unit == "mm" and h.store(h.show(0.12)) == pytest.approx(0.12)
    g = param_display("gamma")
    assert g.show(math.pi / 2) == pytest.approx(90.0)
    assert decimate(10) == slice(None)
    idx = decimate(100_001, limit=2000)
    assert len(idx) == 2000 and idx[0] == 0 and idx[-1] == 100_000
    msg = expression_message("1 +", 4, "unexpected end of input")
    assert "column 4" in msg and "1 +\n   ^" in msg


def test_no_stale_frame_after_pause_under_the_owners_lock():
    lock = threading.RLock()
    frames: list[float] = []
    pb = Playback(frames.append, rate_hz=200, lock=lock)
    pb.load(_trajectory(100.0))
    pb.play()
    wait_for(lambda: len(frames) > 5, what="frames")
    for _ in range(20):
        with lock:  # what a session callback does: pause + seek under the session lock
            pb.pause()
            pb.seek(0.0)
        threading.Event().wait(0.02)
        assert frames[-1] == 0.0
        pb.play()
        threading.Event().wait(0.01)
    pb.close(join_timeout=2)
