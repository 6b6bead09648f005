"""The tracked robot's 3D scene of one browser client: pipe, ground, robot, path of C.

Everything is added to the client's own scene (``client.scene``), never to the server's.
The robot is the positioning mechanism of ``app.core.tracked.mechanism`` (``robot_parts``)
and the pipe the design's pipe, both drawn by :class:`~app.viewer.tracked_fit_scene.FitScene`
from the core's geometry: the model the fit checker tests is the model the dynamics playback
moves. Meshes are created once; moving the robot (playback, joint sliders) only updates
handle properties (poses, colours).

World frame = the paper's frame (section 3): y is the direction of motion (the pipe's
axis), x lateral (towards track 1, the right track), z up, heading β positive towards x. The
core's frame (x along the pipe) is drawn rotated by
:data:`~app.viewer.tracked_fit_scene.CORE_TO_SCENE`.

The robot's node ``/robot`` sits at C, which the studio takes as the body centre of the
fit check's resting pose in the straight pipe (``rest``); its local y axis is the heading,
so its orientation is a rotation by −β about the normal of the plane of motion (z for a
horizontal pipe, where it takes +y to (sin β, cos β, 0); the pipe frame's z for an inclined
or vertical one: the plane of the equations is the pipe's plane of motion). The
simulated (x_C, y_C, z_C) are displacements of C from that rest position; the dynamics
model's track distance H is a parameter of the planar model and does not move the
mechanism (its track positions follow from the joints).
"""

from __future__ import annotations

import math

import numpy as np
import viser
import viser.transforms as tf

from app.core.tracked.fit import EPS, PART_NAMES
from app.viewer.tracked_fit_scene import (
    AMBER_BELOW,
    CORE_TO_SCENE,
    FitScene,
    clearance_colour,
    translation,
)

# Inuktun Microtrac module, paper section 2: 60 × 50 × 170 mm (height × width × length).
TRACK_HEIGHT = 0.060
TRACK_WIDTH = 0.050
PIPE_MARGIN = 0.5  # m of pipe shown beyond the path of C at each end
PIPE_SPAN = (-PIPE_MARGIN, 2.0)  # m along the pipe axis drawn before any run

NODE_PIPE = "/pipe"
NODE_GRID = "/ground"
NODE_ROBOT = "/robot"
NODE_MECH = "/robot/mech"
NODE_BODY = "/robot/mech/body"
NODE_TRACK_1 = "/robot/mech/right_track"  # track 1 (F) at +x: the right track
NODE_TRACK_2 = "/robot/mech/left_track"  # track 2 (G) at −x: the left track
NODE_PATH = "/path_of_C"
NODE_SKY_LIGHT = "/lights/sky"
NODE_SUN_LIGHT = "/lights/sun"
ROBOT_NODES = (NODE_ROBOT, NODE_MECH, NODE_BODY, NODE_TRACK_1, NODE_TRACK_2)

_PATH_COLOR = (220, 30, 60)


# The three helpers below drew the simple boxes-and-tube scene before the mechanism model;
# they are kept for their unit tests (tests/viewer/test_playback_and_scene.py).


def open_tube(segments: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit tube without end caps: radius 1 about the y axis, y from -1/2 to 1/2.

    Drawn with ``scale = (R, L, R)``, so a new diameter or length is a property update, not a
    new mesh. Faces are wound so that their normals point outwards.
    """
    theta = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    ring = np.stack([np.cos(theta), np.zeros_like(theta), np.sin(theta)], axis=-1)
    vertices = np.concatenate([ring + [0.0, -0.5, 0.0], ring + [0.0, 0.5, 0.0]]).astype(np.float32)
    i = np.arange(segments)
    j = (i + 1) % segments
    a, b, c, d = i, j, i + segments, j + segments
    faces = np.concatenate([np.stack([a, c, b], -1), np.stack([b, c, d], -1)]).astype(np.uint32)
    return vertices, faces


def tube_edges(segments: int, lines: int = 8) -> np.ndarray:
    """Line segments (N, 2, 3) outlining the unit tube: both rims and ``lines`` generatrices."""
    theta = np.linspace(0.0, 2 * np.pi, segments + 1)
    ring = np.stack([np.cos(theta), np.zeros_like(theta), np.sin(theta)], axis=-1)
    rims = [np.stack([ring[:-1], ring[1:]], axis=1) + [0.0, y, 0.0] for y in (-0.5, 0.5)]
    phi = np.linspace(0.0, 2 * np.pi, lines, endpoint=False)
    starts = np.stack([np.cos(phi), np.full_like(phi, -0.5), np.sin(phi)], axis=-1)
    generatrices = np.stack([starts, starts + [0.0, 1.0, 0.0]], axis=1)
    return np.concatenate(rims + [generatrices]).astype(np.float32)


def heading_wxyz(beta: float) -> np.ndarray:
    """Orientation of the robot node for heading β (local +y → (sin β, cos β, 0))."""
    return tf.SO3.from_z_radians(-beta).wxyz


def rest_height_of_c(H: float, pipe_diameter: float) -> float:
    """Height of C above the pipe's lowest line when the robot stands in the pipe."""
    R = pipe_diameter / 2
    half_span = H / 2 + TRACK_WIDTH / 2  # lateral distance of the tracks' outer edges
    if half_span < R:
        contact = R - math.sqrt(R * R - half_span * half_span)
    else:  # wider than the pipe: draw it standing at the pipe's axis height
        contact = R
    return contact + TRACK_HEIGHT / 2


def wall_colours(parts, clearance: np.ndarray, tol: float) -> dict[str, tuple]:
    """Colour per drawn part from the core's per-sample wall clearance of its fit part
    (``clearance`` ordered as ``PART_NAMES``; the rollers take their track's): red where it
    touches the wall (< −1e-7 m), amber within 2 mm, green beyond.  A track's running half
    carries the tread allowance ``tol`` in the core's figure, so a track resting on its treads
    (clearance ``tol``) is green and amber means it is pressed into them."""
    out = {}
    for part in parts:
        name = part.name if part.name in PART_NAMES else part.link
        if name not in PART_NAMES:
            continue
        c = float(clearance[PART_NAMES.index(name)])
        if name.endswith("_track") and c >= -EPS:
            c = AMBER_BELOW if c >= tol - 1e-12 else 0.0
        out[part.name] = clearance_colour(c)
    return out


class TrackedScene:
    """Scene nodes of one client and the few operations that change them."""

    def __init__(self, scene: viser.SceneApi) -> None:
        self._scene = scene
        self._rest = np.zeros(3)  # C (body centre) at rest in the straight pipe, scene frame
        self._offset = np.zeros(3)  # last displacement of C shown
        self._beta = 0.0
        self._normal = np.array([0.0, 0.0, 1.0])  # of the plane of motion, scene frame
        self._path: viser.LineSegmentsHandle | None = None
        self._path_xyz: np.ndarray | None = None
        self._path_visible = True
        self._pipe_span = PIPE_SPAN
        self._pipe = None
        self._contacts = np.zeros((0, 3))
        self._straight_local = np.eye(4)  # body pose relative to /robot in the straight pipe
        self._elbow_pose: np.ndarray | None = None
        self._path_rest: np.ndarray | None = None  # rest position the path was drawn from

        # Plain lights, no HDRI environment map: with software WebGL the first lit frame
        # comes ~5 s sooner, and no HDRI image travels over the websocket.
        scene.configure_environment_map(None)
        scene.add_light_hemisphere(
            NODE_SKY_LIGHT, sky_color=(255, 255, 255), ground_color=(110, 110, 120), intensity=1.1
        )
        scene.add_light_directional(
            NODE_SUN_LIGHT, intensity=1.6, wxyz=tf.SO3.from_rpy_radians(0.6, 0.4, 0.2).wxyz
        )
        self.grid = scene.add_grid(
            NODE_GRID,
            cell_size=0.1,
            section_size=0.5,
            infinite_grid=True,  # runs go tens of metres along y
            fade_distance=12.0,
            position=(0.0, 0.0, -0.001),
            shadow_opacity=0.2,
        )
        self.robot = scene.add_frame(NODE_ROBOT, show_axes=False)
        self.fit = FitScene(scene, NODE_ROBOT)
        self._apply_pose()

    # -- the mechanism in the pipe -------------------------------------------------------

    def set_pipe(self, pipe) -> None:
        """Draw the design's straight pipe (covering the path of C, if any)."""
        self._pipe = pipe
        self._fit_pipe()

    @property
    def pipe(self):
        """The pipe drawn (the design's, or tilted to an overridden γ)."""
        return self._pipe

    def set_cut(self, cut: bool) -> None:
        """Cut the pipe open (lower half of the wall) or draw it whole."""
        self.fit.set_cut(cut)

    def set_elbow(self, pipe, setup, straight: float) -> None:
        self.fit.set_elbow(pipe, setup, straight)

    def show_fit(self, parts, body_transform, contact_points, colours) -> None:
        """The robot of ``parts`` (body frame) at ``body_transform`` (the fit check's body
        pose, core world) with ``colours`` per part and markers at ``contact_points`` (core
        world). C's rest position is the body centre of that pose."""
        B = CORE_TO_SCENE @ np.asarray(body_transform, dtype=float)
        self._rest = B[:3, 3].copy()
        self.fit.set_parts(parts)
        self.fit.set_colours(colours)
        self._contacts = self._to_robot(np.asarray(contact_points, dtype=float).reshape(-1, 3))
        self._straight_local = translation(-self._rest) @ B
        if self._elbow_pose is None:
            self.fit.set_body_pose(self._straight_local)
            self.fit.set_contacts(self._contacts)
        else:
            self.show_body_pose(self._elbow_pose)
        self._apply_pose()
        self._refresh_path_height()

    def set_colours(self, colours) -> None:
        self.fit.set_colours(colours)

    def show_body_pose(self, body_transform: np.ndarray) -> None:
        """Put the body at ``body_transform`` (core world, e.g. a pose along the elbow), the
        robot node at rest (no dynamics displacement); contacts hidden."""
        self._elbow_pose = np.asarray(body_transform, dtype=float)
        self._offset = np.zeros(3)
        self._beta = 0.0
        self._apply_pose()
        B = CORE_TO_SCENE @ self._elbow_pose
        self.fit.set_body_pose(translation(-self._rest) @ B)
        self.fit.set_contacts(np.zeros((0, 3)))

    def show_elbow(self, shown: bool) -> None:
        """Elbow instead of the straight pipe; back to the straight pipe restores the fit
        pose and the contact markers."""
        self.fit.show_elbow(shown)
        if not shown:
            self._elbow_pose = None
            self.fit.set_body_pose(self._straight_local)
            self.fit.set_contacts(self._contacts)

    @property
    def elbow_shown(self) -> bool:
        return self.fit.elbow_shown

    def _to_robot(self, points_core: np.ndarray) -> np.ndarray:
        """Core-world points in the robot node's frame at rest."""
        if len(points_core) == 0:
            return np.zeros((0, 3))
        R = CORE_TO_SCENE[:3, :3]
        return points_core @ R.T - self._rest

    # -- motion ------------------------------------------------------------------------

    def set_pose(self, x: float, y: float, z: float, beta: float, lift: float = 0.0) -> None:
        """Put C at displacement (x, y, z) from its rest position, heading β (a turn about
        the normal of the plane of motion), lifted by ``lift`` along that normal (the seat on
        the tracks the core's wall check found at that sample)."""
        self._offset = np.array([x, y, z], dtype=float) + float(lift) * self._normal
        self._beta = float(beta)
        self._apply_pose()

    def set_plane_normal(self, normal_core: np.ndarray) -> None:
        """Normal of the plane of motion in the core world (the pipe frame's z: world z for a
        horizontal pipe, tilted with an inclined or vertical one)."""
        n = CORE_TO_SCENE[:3, :3] @ np.asarray(normal_core, dtype=float)
        self._normal = n / np.linalg.norm(n)
        self._apply_pose()

    def robot_position(self) -> np.ndarray:
        return self._rest + self._offset

    def _apply_pose(self) -> None:
        self.robot.position = tuple(self.robot_position())
        self.robot.wxyz = tf.SO3.exp(-self._beta * self._normal).wxyz

    def show_path(self, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> None:
        """Draw the path of C (replaces the previous one) and make the pipe cover it."""
        self._path_xyz = np.stack([x, y, z], axis=-1).astype(np.float32)
        self._redraw_path()
        self._pipe_span = (float(np.min(y)) - PIPE_MARGIN, float(np.max(y)) + PIPE_MARGIN)
        self._fit_pipe()

    def clear_path(self) -> None:
        """No path of C (the run it belonged to is stale, e.g. after a pipe change); the
        next :meth:`set_pipe` draws the pipe's span before any run."""
        if self._path is not None:
            self._path.remove()
            self._path = None
        self._path_xyz = None
        self._pipe_span = PIPE_SPAN

    def view_sphere(self) -> tuple[np.ndarray, float]:
        """Centre and radius (scene frame) of what the camera frames: the robot and the pipe's
        cross-section around it, or the whole elbow while it is shown."""
        if self.elbow_shown and self.fit.elbow_sphere is not None:
            return self.fit.elbow_sphere
        pipe = self._pipe
        radius = 0.0
        if pipe is not None:
            if pipe.diameter is not None:
                radius = pipe.diameter / 2
            else:
                radius = math.hypot(pipe.width or 0.0, pipe.height or 0.0) / 2
        return self.robot_position(), max(self.fit.reach, radius, 0.05)

    def ground_z(self) -> float:
        """Height of the ground grid (just below the pipe)."""
        return float(self.grid.position[2])

    def set_path_visible(self, visible: bool) -> None:
        self._path_visible = visible
        if self._path is not None:
            self._path.visible = visible

    def _redraw_path(self) -> None:
        if self._path is not None:
            self._path.remove()
            self._path = None
        pts = self._path_xyz
        if pts is None or len(pts) < 2:
            return
        pts = pts[:: max(1, len(pts) // 2000)]  # a drawn polyline needs no more points
        self._path_rest = self._rest.copy()
        pts = pts + self._rest.astype(np.float32)
        segments = np.stack([pts[:-1], pts[1:]], axis=1)
        self._path = self._scene.add_line_segments(
            NODE_PATH, points=segments, colors=_PATH_COLOR, thickness=3.0, thickness_units="screen"
        )
        self._path.visible = self._path_visible

    def _refresh_path_height(self) -> None:
        """Redraw the path of C if C's rest position moved (the body settled elsewhere)."""
        if self._path is None or (
            self._path_rest is not None and np.allclose(self._path_rest, self._rest)
        ):
            return
        self._redraw_path()

    def _fit_pipe(self) -> None:
        if self._pipe is None:
            return
        y0, y1 = self._pipe_span
        y0 = min(y0, PIPE_SPAN[0])
        y1 = max(y1, PIPE_SPAN[1])
        self.fit.set_pipe(self._pipe, y0, y1)
        self.grid.position = (0.0, 0.0, self.fit.pipe_bottom - 0.001)

    def release(self) -> None:
        """Drop the references to the handles (the client's scene goes with its connection)."""
        self._path = None
        self._path_xyz = None
        self.fit.release()
        self.robot = None  # type: ignore[assignment]
        self.grid = None  # type: ignore[assignment]
