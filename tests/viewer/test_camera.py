"""The studio camera's framing, its "is the robot in view" test and the ground guard, on a
stand-in for viser's client (plain attributes: what the follower reads and writes)."""

from __future__ import annotations

import contextlib
import math

import numpy as np
import pytest

from app.viewer import camera as cam


class _Camera:
    def __init__(self) -> None:
        self.position = np.array([1.0, 1.0, 1.0])
        self.look_at = np.zeros(3)
        self.fov = math.radians(60.0)
        self.callbacks: list = []

    def on_update(self, fn) -> None:
        self.callbacks.append(fn)


class _Client:
    def __init__(self) -> None:
        self.camera = _Camera()

    def atomic(self):
        return contextlib.nullcontext()


def test_framing_puts_the_sphere_tangent_to_the_narrower_half_angle():
    # vertical fov 60° on a wide view: the vertical half angle (30°) decides, and a sphere of
    # radius r is tangent to a 30° cone at r / sin 30° = 2 r; the margin scales that
    position, look_at = cam.framing(
        np.array([1.0, 2.0, 3.0]), 0.2, np.array([0.0, -3.0, 4.0]), math.radians(60.0), 2.0
    )
    assert look_at == pytest.approx([1.0, 2.0, 3.0])
    assert np.linalg.norm(position - look_at) == pytest.approx(cam.FRAME_MARGIN * 0.4)
    assert (position - look_at) / np.linalg.norm(position - look_at) == pytest.approx(
        [0.0, -0.6, 0.8]
    )
    # a tall view (aspect 0.5): tan(h) = tan 30° · 0.5, so the horizontal half angle decides
    position, _ = cam.framing(np.zeros(3), 0.2, np.array([1.0, 0.0, 0.0]), math.radians(60.0), 0.5)
    h = math.atan(math.tan(math.radians(30.0)) * 0.5)
    assert position[0] == pytest.approx(cam.FRAME_MARGIN * 0.2 / math.sin(h))


def test_frame_shows_the_sphere_and_sees_tells_when_it_is_lost():
    client = _Client()
    follower = cam.CameraFollower(client, np.array([0.4, -0.42, 0.33]), np.zeros(3))
    centre = np.array([0.0, 5.0, 0.1])
    follower.frame(centre, centre, 0.15, ground_z=-0.2)
    assert follower.framed == 1
    assert client.camera.look_at == pytest.approx(centre)
    assert follower.sees(centre, 0.15)
    # the robot drove 3 m on: out of the field of view
    assert not follower.sees(centre + [0.0, 3.0, 0.0], 0.15)
    # the camera zoomed far out: the robot is a speck
    client.camera.position = centre + 40 * (client.camera.position - centre)
    assert not follower.sees(centre, 0.15)


def test_frame_and_orbit_stay_above_the_ground():
    client = _Client()
    follower = cam.CameraFollower(client, np.array([0.4, -0.4, -0.3]), np.zeros(3))
    # the default direction points below ground: the framed camera is lifted
    follower.frame(np.zeros(3), np.zeros(3), 0.2, ground_z=-0.1)
    assert client.camera.position[2] == pytest.approx(-0.1 + cam.GROUND_CLEARANCE)
    follower.keep_above(lambda: -0.1)
    (on_camera,) = client.camera.callbacks
    client.camera.position = np.array([0.3, -0.3, -0.5])  # the user orbited below ground
    client.camera.look_at = np.array([0.0, 0.0, 0.05])
    on_camera(client.camera)
    assert client.camera.position == pytest.approx([0.3, -0.3, -0.1 + cam.GROUND_CLEARANCE])
    assert client.camera.look_at == pytest.approx([0.0, 0.0, 0.05])  # same point looked at
    assert follower.lifts == 1
    on_camera(client.camera)  # above ground now: left alone
    assert follower.lifts == 1
    assert cam.lifted(np.array([0.0, 0.0, 1.0]), 0.0) is None


def test_follow_moves_the_camera_with_a_robot_whose_position_array_changes_in_place():
    client = _Client()
    follower = cam.CameraFollower(client, np.array([0.3, -0.4, 0.2]), np.zeros(3))
    robot = np.array([0.0, 0.0, 0.1])  # a scene handle's array, updated in place below
    follower.reset(robot)
    offset = client.camera.position - robot
    robot[:] = [1.0, 3.0, 0.1]  # the next pose, written into the same array
    follower.follow(robot, True)
    assert client.camera.position == pytest.approx(robot + offset)
    assert client.camera.look_at == pytest.approx(robot)
    # a report the browser sent before that move (the old view) is not taken for an orbit
    follower._moved_at -= 10 * cam.SETTLE_S
    client.camera.position = np.array([0.3, -0.4, 0.3])  # = the first reset's view
    client.camera.look_at = np.array([0.0, 0.0, 0.1])
    robot[:] = [2.0, 3.0, 0.1]
    follower.follow(robot, True)
    assert client.camera.look_at == pytest.approx(robot)
    # a view the studio never set is the user's: kept relative to the robot
    follower._moved_at -= 10 * cam.SETTLE_S
    client.camera.position = robot + [0.0, -0.5, 0.5]
    robot[:] = [2.0, 4.0, 0.1]
    follower.follow(robot, True)
    assert client.camera.position == pytest.approx(robot + [0.0, -0.5, 0.5])
