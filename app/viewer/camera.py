"""A camera that follows the robot during playback while leaving the user's orbit alone.

Shared by the tracked and the rolling studio. The offsets camera − robot are read from the
browser's camera only when the studio has not moved the camera for a moment (so an orbit the
user made is kept), and are otherwise applied absolutely: adding increments to the camera
state would drift, because the browser reports its camera with a lag.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

SETTLE_S = 0.5  # after this long without studio camera moves, the user owns the camera


class CameraFollower:
    def __init__(self, client: Any, offset: np.ndarray, target: np.ndarray) -> None:
        self.client = client
        self.offset = np.asarray(offset, dtype=float)
        self.target = np.asarray(target, dtype=float)
        self._offsets: tuple[np.ndarray, np.ndarray] | None = None
        self._last_robot = np.zeros(3)
        self._moved_at = 0.0

    def forget_offsets(self) -> None:
        """Re-read the offsets from the browser at the next follow (e.g. follow toggled)."""
        self._offsets = None

    def place(self, robot: np.ndarray, position: np.ndarray, look_at: np.ndarray) -> None:
        """Put the camera at ``position`` looking at ``look_at`` and follow from there."""
        camera = self.client.camera
        with self.client.atomic():
            camera.position = position
            camera.look_at = look_at
        self._offsets = (np.asarray(position) - robot, np.asarray(look_at) - robot)
        self._last_robot = robot
        self._moved_at = time.monotonic()

    def reset(self, robot: np.ndarray) -> None:
        """The studio's default view of the robot."""
        self.place(robot, robot + self.offset, robot + self.target)

    def follow(self, robot: np.ndarray, enabled: bool) -> None:
        """Keep the camera where it is relative to the robot, which is now at ``robot``."""
        previous, self._last_robot = self._last_robot, robot
        if not enabled:
            return
        camera = self.client.camera
        settled = time.monotonic() - self._moved_at > SETTLE_S
        if self._offsets is None or settled:
            self._offsets = (
                np.asarray(camera.position) - previous,
                np.asarray(camera.look_at) - previous,
            )
        to_position, to_target = self._offsets
        if np.allclose(camera.position, robot + to_position) and np.allclose(
            camera.look_at, robot + to_target
        ):
            return
        with self.client.atomic():
            camera.position = robot + to_position
            camera.look_at = robot + to_target
        self._moved_at = time.monotonic()
