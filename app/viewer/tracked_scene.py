"""The tracked robot's 3D scene of one browser client: pipe, ground, robot, path of C.

Everything is added to the client's own scene (``client.scene``), never to the server's.
The meshes are created once; moving the robot, changing H or the pipe diameter only
updates handle properties (position, orientation, dimensions), so playback and re-solves
never rebuild geometry.

World frame = the paper's frame (section 3): y is the direction of motion (the pipe's
axis), x lateral, z up, heading β positive towards x. The robot's node ``/robot`` sits at C;
its local y axis is the heading, so its orientation is a rotation by −β about z (that takes
+y to (sin β, cos β, 0)). Track 1 (centre F) is at +H/2 on the local x axis and track 2
(centre G) at −H/2, as in ``app.core.tracked.kinematics`` (eqs 3.5-3.6).

Placement in the pipe (drawing only, not part of the dynamic model, which is planar): the
pipe's lowest line is z = 0, and the flat-bottomed tracks rest on the pipe wall with their
outer lower edges; C is at the tracks' mid-height. The simulated (x_C, y_C, z_C) are
displacements of C from that rest position.
"""

from __future__ import annotations

import math

import numpy as np
import viser
import viser.transforms as tf

# Inuktun Microtrac module, paper section 2: 60 × 50 × 170 mm (height × width × length).
TRACK_HEIGHT = 0.060
TRACK_WIDTH = 0.050
TRACK_LENGTH = 0.170
BODY_LENGTH = 0.200
BODY_HEIGHT = 0.045
DEFAULT_PIPE_DIAMETER = 0.350
PIPE_MARGIN = 0.5  # m of pipe shown beyond the path of C at each end

NODE_PIPE = "/pipe"
NODE_GRID = "/ground"
NODE_ROBOT = "/robot"
NODE_BODY = "/robot/body"
NODE_TRACK_1 = "/robot/track_1"
NODE_TRACK_2 = "/robot/track_2"
NODE_C = "/robot/C"
NODE_HEADING = "/robot/heading"
NODE_PATH = "/path_of_C"
NODE_PIPE_EDGES = "/pipe_edges"
NODE_SKY_LIGHT = "/lights/sky"
NODE_SUN_LIGHT = "/lights/sun"
ROBOT_NODES = (NODE_ROBOT, NODE_BODY, NODE_TRACK_1, NODE_TRACK_2, NODE_C)

_PIPE_COLOR = (120, 150, 180)
_PIPE_EDGE_COLOR = (90, 110, 135)
_TRACK_COLOR = (45, 45, 52)
_BODY_COLOR = (232, 160, 40)
_C_COLOR = (220, 30, 60)
_PATH_COLOR = (220, 30, 60)

# Only the pipe's inner faces are drawn: the near wall never hides the robot, the far wall
# and the outline show the pipe around it.
PIPE_OPACITY = 0.35
PIPE_SIDE = "back"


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


def body_width(H: float) -> float:
    """Width of the body box drawn between the tracks (at least 20 mm)."""
    return max(H - TRACK_WIDTH - 0.01, 0.02)


class TrackedScene:
    """Scene nodes of one client and the few operations that change them."""

    def __init__(
        self, scene: viser.SceneApi, *, H: float, pipe_diameter: float = DEFAULT_PIPE_DIAMETER
    ):
        self._scene = scene
        self._H = H
        self._pipe_diameter = pipe_diameter
        self._pipe_span = (-PIPE_MARGIN, 2.0)  # y range of the pipe
        self._offset = np.zeros(3)  # last displacement of C shown
        self._beta = 0.0
        self._path: viser.LineSegmentsHandle | None = None
        self._path_visible = True

        # Plain lights, no HDRI environment map: with software WebGL the first lit frame
        # comes ~5 s sooner, and no HDRI image travels over the websocket.
        scene.configure_environment_map(None)
        scene.add_light_hemisphere(
            NODE_SKY_LIGHT, sky_color=(255, 255, 255), ground_color=(110, 110, 120), intensity=1.1
        )
        scene.add_light_directional(
            NODE_SUN_LIGHT, intensity=1.6, wxyz=tf.SO3.from_rpy_radians(0.6, 0.4, 0.2).wxyz
        )
        scene.add_grid(
            NODE_GRID,
            cell_size=0.1,
            section_size=0.5,
            infinite_grid=True,  # runs go tens of metres along y
            fade_distance=12.0,
            position=(0.0, 0.0, -0.001),
            shadow_opacity=0.2,
        )
        vertices, faces = open_tube(64)
        self.pipe = scene.add_mesh_simple(
            NODE_PIPE,
            vertices,
            faces,
            color=_PIPE_COLOR,
            opacity=PIPE_OPACITY,
            side=PIPE_SIDE,
            cast_shadow=False,
            receive_shadow=False,
        )
        self.pipe_edges = scene.add_line_segments(
            NODE_PIPE_EDGES,
            points=tube_edges(64),
            colors=_PIPE_EDGE_COLOR,
            thickness=1.5,
            thickness_units="screen",
        )
        self.robot = scene.add_frame(NODE_ROBOT, show_axes=False)
        self.body = scene.add_box(
            NODE_BODY,
            color=_BODY_COLOR,
            dimensions=(body_width(H), BODY_LENGTH, BODY_HEIGHT),
            position=(0.0, 0.0, 0.005),
        )
        self.track_1 = scene.add_box(
            NODE_TRACK_1,
            color=_TRACK_COLOR,
            dimensions=(TRACK_WIDTH, TRACK_LENGTH, TRACK_HEIGHT),
            position=(H / 2, 0.0, 0.0),
        )
        self.track_2 = scene.add_box(
            NODE_TRACK_2,
            color=_TRACK_COLOR,
            dimensions=(TRACK_WIDTH, TRACK_LENGTH, TRACK_HEIGHT),
            position=(-H / 2, 0.0, 0.0),
        )
        self.c_marker = scene.add_icosphere(
            NODE_C, radius=0.012, color=_C_COLOR, position=(0.0, 0.0, BODY_HEIGHT / 2 + 0.01)
        )
        # A flat arrow-ish marker at the front of the body shows the heading.
        self.heading = scene.add_box(
            NODE_HEADING,
            color=(250, 250, 250),
            dimensions=(0.02, 0.03, 0.004),
            position=(0.0, BODY_LENGTH / 2 - 0.02, BODY_HEIGHT / 2 + 0.008),
        )
        self._fit_pipe()
        self.set_pose(0.0, 0.0, 0.0, 0.0)

    # -- geometry ----------------------------------------------------------------------

    @property
    def H(self) -> float:
        return self._H

    @property
    def pipe_diameter(self) -> float:
        return self._pipe_diameter

    def rest_height(self) -> float:
        return rest_height_of_c(self._H, self._pipe_diameter)

    def set_track_distance(self, H: float) -> None:
        """Move the tracks to ±H/2 and resize the body; no mesh is rebuilt."""
        self._H = H
        self.track_1.position = (H / 2, 0.0, 0.0)
        self.track_2.position = (-H / 2, 0.0, 0.0)
        self.body.dimensions = (body_width(H), BODY_LENGTH, BODY_HEIGHT)
        self._apply_pose()
        self._refresh_path_height()

    def set_pipe_diameter(self, diameter: float) -> None:
        self._pipe_diameter = diameter
        self._fit_pipe()
        self._apply_pose()
        self._refresh_path_height()

    # -- motion ------------------------------------------------------------------------

    def set_pose(self, x: float, y: float, z: float, beta: float) -> None:
        """Put C at displacement (x, y, z) from its rest position, heading β."""
        self._offset = np.array([x, y, z], dtype=float)
        self._beta = float(beta)
        self._apply_pose()

    def robot_position(self) -> np.ndarray:
        return self._offset + np.array([0.0, 0.0, self.rest_height()])

    def _apply_pose(self) -> None:
        self.robot.position = tuple(self.robot_position())
        self.robot.wxyz = heading_wxyz(self._beta)

    def show_path(self, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> None:
        """Draw the path of C (replaces the previous one) and make the pipe cover it."""
        self._path_xyz = np.stack([x, y, z], axis=-1).astype(np.float32)
        self._redraw_path()
        self._pipe_span = (float(np.min(y)) - PIPE_MARGIN, float(np.max(y)) + PIPE_MARGIN)
        self._fit_pipe()

    def set_path_visible(self, visible: bool) -> None:
        self._path_visible = visible
        if self._path is not None:
            self._path.visible = visible

    def _redraw_path(self) -> None:
        if self._path is not None:
            self._path.remove()
            self._path = None
        pts = getattr(self, "_path_xyz", None)
        if pts is None or len(pts) < 2:
            return
        pts = pts[:: max(1, len(pts) // 2000)]  # a drawn polyline needs no more points
        pts = pts + np.array([0.0, 0.0, self.rest_height()], dtype=np.float32)
        segments = np.stack([pts[:-1], pts[1:]], axis=1)
        self._path = self._scene.add_line_segments(
            NODE_PATH, points=segments, colors=_PATH_COLOR, thickness=3.0, thickness_units="screen"
        )
        self._path.visible = self._path_visible

    def _refresh_path_height(self) -> None:
        if self._path is not None:
            self._redraw_path()

    def _fit_pipe(self) -> None:
        y0, y1 = self._pipe_span
        y0 = min(y0, -PIPE_MARGIN)
        y1 = max(y1, 2.0)
        R = self._pipe_diameter / 2
        for handle in (self.pipe, self.pipe_edges):
            handle.scale = (R, y1 - y0, R)
            handle.position = (0.0, (y0 + y1) / 2, R)

    def release(self) -> None:
        """Drop the references to the handles (the client's scene goes with its connection)."""
        self._path = None
        self._path_xyz = None
        for name in (
            "pipe",
            "pipe_edges",
            "robot",
            "body",
            "track_1",
            "track_2",
            "c_marker",
            "heading",
        ):
            setattr(self, name, None)
