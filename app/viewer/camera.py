"""The studios' camera: framing the robot, following it during playback, staying above ground.

Shared by the tracked and the rolling studio.

*Framing* (:func:`framing`, :meth:`CameraFollower.frame`): the camera looks at the centre of a
sphere holding what must be seen (the robot, the pipe around it) from the studio's default
direction, at the distance at which that sphere fills the narrower field of view with a
margin. The studios frame after whatever moves the robot or the pipe out of the old view: a
pipe change, a run, an elbow animation, a reload, the "Frame robot" button.

*Following* (:meth:`CameraFollower.follow`): the offsets camera − robot are read from the
browser's camera only when the studio has not moved the camera for a moment and the browser
shows a view the studio never set (an orbit the user made is kept; a report the browser sent
before the studio's last move is not mistaken for one), and are otherwise applied
absolutely: adding increments to the camera state would drift, because the browser reports
its camera with a lag.

*Above ground* (:meth:`CameraFollower.keep_above`): a camera the user orbits below the
ground plane is lifted back above it, looking at the same point.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable
from typing import Any

import numpy as np

SETTLE_S = 0.5  # after this long without studio camera moves, the user owns the camera
PLACED_KEPT = 64  # camera states the studio set that a late browser report may still show
FRAME_MARGIN = 1.25  # the framed sphere's diameter fills 1 / FRAME_MARGIN of the view
GROUND_CLEARANCE = 0.02  # m: the lowest the camera goes above the ground plane
DEFAULT_FOV = math.radians(75.0)  # viser's, until the browser reports its camera
ASPECT = 16 / 10  # width / height of the view until the browser reports its own


def framing(
    centre: np.ndarray, radius: float, direction: np.ndarray, fov: float, aspect: float = ASPECT
) -> tuple[np.ndarray, np.ndarray]:
    """(camera position, look-at point) that show the sphere (``centre``, ``radius``) whole,
    seen from ``direction`` (camera − target) with the vertical field of view ``fov`` [rad].

    A sphere of radius r is inside a cone of half angle a when the apex is r / sin(a) away;
    the narrower of the vertical and the horizontal half angle decides."""
    half = fov / 2
    half = min(half, math.atan(math.tan(half) * aspect))
    distance = FRAME_MARGIN * max(float(radius), 1e-3) / math.sin(half)
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    centre = np.asarray(centre, dtype=float)
    return centre + d * distance, centre


def lifted(position: np.ndarray, ground_z: float) -> np.ndarray | None:
    """``position`` raised to :data:`GROUND_CLEARANCE` above ``ground_z``, or ``None`` if it
    is high enough already."""
    floor = ground_z + GROUND_CLEARANCE
    if position[2] >= floor:
        return None
    return np.array([position[0], position[1], floor])


def _lens(camera: Any) -> tuple[float, float]:
    """(vertical field of view [rad], width / height) of the browser's view, as it last
    reported them (defaults before its first report)."""
    fov = float(getattr(camera, "fov", 0.0) or DEFAULT_FOV)
    try:
        aspect = float(camera.aspect)
    except (AssertionError, AttributeError, ZeroDivisionError):
        aspect = 0.0
    return fov, aspect if math.isfinite(aspect) and aspect > 0 else ASPECT


class CameraFollower:
    def __init__(self, client: Any, offset: np.ndarray, target: np.ndarray) -> None:
        self.client = client
        self.offset = np.asarray(offset, dtype=float)
        self.target = np.asarray(target, dtype=float)
        self._offsets: tuple[np.ndarray, np.ndarray] | None = None
        self._last_robot = np.zeros(3)
        self._placed_robot = np.zeros(3)  # the robot where the studio last set the camera
        self._placed: deque[tuple[np.ndarray, np.ndarray]] = deque(maxlen=PLACED_KEPT)
        self._moved_at = 0.0
        self.framed = 0  # times the studio framed the view (tests wait on it)
        self.lifts = 0  # times a camera below ground was lifted

    def forget_offsets(self) -> None:
        """Re-read the offsets from the browser at the next follow (e.g. follow toggled)."""
        self._offsets = None

    def place(self, robot: np.ndarray, position: np.ndarray, look_at: np.ndarray) -> None:
        """Put the camera at ``position`` looking at ``look_at`` and follow from there."""
        camera = self.client.camera
        with self.client.atomic():
            camera.position = tuple(float(v) for v in position)
            camera.look_at = tuple(float(v) for v in look_at)
        self._offsets = (np.asarray(position) - robot, np.asarray(look_at) - robot)
        self._last_robot = self._placed_robot = np.array(robot, dtype=float)
        self._placed.append((np.asarray(position, dtype=float), np.asarray(look_at, dtype=float)))
        self._moved_at = time.monotonic()

    def reset(self, robot: np.ndarray) -> None:
        """The studio's default view of the robot."""
        self.place(robot, robot + self.offset, robot + self.target)

    def frame(
        self, robot: np.ndarray, centre: np.ndarray, radius: float, ground_z: float | None = None
    ) -> None:
        """Show the sphere (``centre``, ``radius``) whole from the default direction (above
        ``ground_z`` if given), and follow the robot at ``robot`` from there."""
        fov, aspect = _lens(self.client.camera)
        position, look_at = framing(centre, radius, self.offset, fov, aspect)
        if ground_z is not None:
            up = lifted(position, ground_z)
            position = position if up is None else up
        self.place(np.asarray(robot, dtype=float), position, look_at)
        self.framed += 1

    def sees(self, centre: np.ndarray, radius: float) -> bool:
        """Whether the browser's camera shows the sphere whole and not as a speck: inside the
        field of view and at most a few framing distances away."""
        camera = self.client.camera
        try:
            position = np.asarray(camera.position, dtype=float)
            look = np.asarray(camera.look_at, dtype=float) - position
        except AssertionError:  # no camera message yet
            return False
        fov, aspect = _lens(camera)
        to_centre = np.asarray(centre, dtype=float) - position
        distance = float(np.linalg.norm(to_centre))
        if distance <= radius or np.linalg.norm(look) == 0.0:
            return False
        half = min(fov / 2, math.atan(math.tan(fov / 2) * aspect))
        cos = float(look @ to_centre) / (np.linalg.norm(look) * distance)
        off_axis = math.acos(max(-1.0, min(1.0, cos)))
        framed = FRAME_MARGIN * radius / math.sin(half)
        return off_axis + math.asin(radius / distance) <= half and distance <= 3 * framed

    def keep_above(self, ground_z: Callable[[], float | None]) -> None:
        """Lift the browser's camera whenever it reports a position below ``ground_z()``
        (``None``: no ground to keep above)."""

        def on_camera(camera: Any) -> None:
            z = ground_z()
            if z is None:
                return
            up = lifted(np.asarray(camera.position, dtype=float), z)
            if up is None:
                return
            look_at = tuple(float(v) for v in camera.look_at)
            with self.client.atomic():
                camera.position = tuple(float(v) for v in up)  # (moves look_at along)
                camera.look_at = look_at
            self.lifts += 1

        self.client.camera.on_update(on_camera)

    def follow(self, robot: np.ndarray, enabled: bool) -> None:
        """Keep the camera where it is relative to the robot, which is now at ``robot``."""
        # a copy: a scene handle's position array may change in place with the next pose
        previous, self._last_robot = self._last_robot, np.array(robot, dtype=float)
        if not enabled:
            return
        camera = self.client.camera
        seen = (np.asarray(camera.position, dtype=float), np.asarray(camera.look_at, dtype=float))
        if self._offsets is None:
            self._offsets = (seen[0] - previous, seen[1] - previous)
        elif time.monotonic() - self._moved_at > SETTLE_S and not self._placed_by_us(seen):
            # a view the studio never set: the user's orbit, kept relative to the robot
            # where the studio last placed the camera
            self._offsets = (seen[0] - self._placed_robot, seen[1] - self._placed_robot)
        to_position, to_target = self._offsets
        target = (self._last_robot + to_position, self._last_robot + to_target)
        self._placed_robot = self._last_robot
        if np.allclose(seen[0], target[0]) and np.allclose(seen[1], target[1]):
            return
        with self.client.atomic():
            camera.position = tuple(float(v) for v in target[0])
            camera.look_at = tuple(float(v) for v in target[1])
        self._placed.append(target)
        self._moved_at = time.monotonic()

    def _placed_by_us(self, seen: tuple[np.ndarray, np.ndarray]) -> bool:
        """Whether the browser's camera is one the studio set (the latest, or an earlier one
        that a report sent before the latest move still describes)."""
        return any(
            np.allclose(seen[0], p, atol=1e-4) and np.allclose(seen[1], t, atol=1e-4)
            for p, t in self._placed
        )
