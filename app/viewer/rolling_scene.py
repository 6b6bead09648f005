"""The rolling quadrupeds' 3D scene of one browser client: shell, legs, CM marker, path, gait.

Everything goes to the client's own scene (``client.scene``). The meshes are unit meshes
created once (a unit hemisphere or hemi-cylinder, a unit rod, unit spheres) and drawn with
``scale``/``position``/``wxyz``: a slider move, a playback frame or a gait frame only
updates handle properties; nothing is rebuilt.

World frame = the core's shell frame at rest: x forward (rolling direction), y along the
rolling axis (left), z up; the ground is z = 0. Nodes::

    /robot                 the shell centre (x, y, height)
    /robot/shell           the shell's orientation (rolling)
    /robot/shell/lower     lower half (frame, carries the hips); z ≤ 0 in the design pose
    /robot/shell/hinge     rear hinge line (−R1, ·, 0); turned by the opening angle
    /robot/shell/hinge/upper  upper half (lid)
    /robot/legs            the legs (the core's joint positions, shell frame)
    /robot/legs/leg<i>     leg i, turned about the centre by its own rotation in a run
    /robot/cm              the legs' mass centre; /robot/cm_arm its arm r_mc from the centre
    /ground                the ground grid, tilted by the set-up's incline γ (design view)
    /ground_label          the incline in words (hidden on level ground)
    /ground_ramp, /ground_level  a slope patch under the robot and the level line beside it
    /path, /trace          a run's whole path on the ground and the part travelled so far
    /walk/...              support polygon and the ground projection of the mass centre

The scene draws what ``app.viewer.rolling_run`` gives it (the core's positions and angles);
it computes no physics.
"""

from __future__ import annotations

import math

import numpy as np
import viser
import viser.transforms as tf

from app.viewer.rolling_run import Geometry

NODE_GRID = "/ground"
NODE_GROUND_LABEL = "/ground_label"
NODE_RAMP = "/ground_ramp"
NODE_LEVEL = "/ground_level"
RAMP_SIZE = (0.5, 0.36, 0.006)  # the slope patch drawn under the robot on an incline (m)
RAMP_COLOR = (196, 176, 138)
GROUND_Z = 0.0  # the ground plane the robot rolls and walks on
NODE_ROBOT = "/robot"
NODE_SHELL = "/robot/shell"
NODE_LOWER = "/robot/shell/lower"
NODE_LOWER_LINES = "/robot/shell/lower_lines"
NODE_HINGE = "/robot/shell/hinge"
NODE_UPPER = "/robot/shell/hinge/upper"
NODE_UPPER_LINES = "/robot/shell/hinge/upper_lines"
NODE_AXLE = "/robot/shell/axle"
NODE_LEGS = "/robot/legs"
NODE_CENTRE = "/robot/centre"
NODE_CM = "/robot/cm"
NODE_CM_ARM = "/robot/cm_arm"
NODE_CM_LABEL = "/robot/cm_label"
NODE_PATH = "/path"
NODE_TRACE = "/trace"
NODE_SUPPORT = "/walk/support"
NODE_CM_GROUND = "/walk/cm_ground"
NODE_CM_DROP = "/walk/cm_drop"
NODE_SKY_LIGHT = "/lights/sky"
NODE_SUN_LIGHT = "/lights/sun"
ROBOT_NODES = (NODE_ROBOT, NODE_SHELL, NODE_LOWER, NODE_UPPER, NODE_LEGS, NODE_CM)

SHELL_COLOR = (70, 130, 190)
SHELL_LINE_COLOR = (40, 80, 130)
SHELL_OPACITY = 0.16
LEG_COLOR = (232, 140, 30)
CLASH_COLOR = (230, 20, 20)  # a leg that passes through a half-shell
JOINT_COLOR = (60, 60, 70)
END_COLOR = (90, 90, 100)
CM_COLOR = (220, 30, 60)
PATH_COLOR = (150, 150, 160)
TRACE_COLOR = (220, 30, 60)
SUPPORT_COLOR = (30, 160, 80)
ARM_COLOR = (160, 60, 200)

LINK_RADIUS = 0.005
JOINT_RADIUS = 0.006
CM_RADIUS = 0.016
MAX_TRACE_POINTS = 400


# ------------------------------------------------------------------------- unit meshes


def unit_hemisphere(lon: int = 48, lat: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """Lower unit hemisphere (radius 1, z ≤ 0), no cap; faces wound outwards."""
    theta = np.linspace(0.0, 2 * np.pi, lon, endpoint=False)
    rings = []
    for k in range(lat):  # from the rim (k = 0) towards the pole
        polar = (math.pi / 2) * k / lat
        r, z = math.cos(polar), -math.sin(polar)
        rings.append(np.stack([r * np.cos(theta), r * np.sin(theta), np.full(lon, z)], -1))
    vertices = np.concatenate(rings + [np.array([[0.0, 0.0, -1.0]])]).astype(np.float32)
    faces = []
    for k in range(lat - 1):
        a = k * lon + np.arange(lon)
        b = k * lon + (np.arange(lon) + 1) % lon
        c, d = a + lon, b + lon
        faces += [np.stack([a, c, b], -1), np.stack([b, c, d], -1)]
    pole = lat * lon
    a = (lat - 1) * lon + np.arange(lon)
    b = (lat - 1) * lon + (np.arange(lon) + 1) % lon
    faces.append(np.stack([a, np.full(lon, pole), b], -1))
    return vertices, np.concatenate(faces).astype(np.uint32)


def unit_hemicylinder(segments: int = 32) -> tuple[np.ndarray, np.ndarray]:
    """Lower unit hemi-cylinder about the y axis (radius 1, y ∈ [−½, ½], z ≤ 0) with its
    two half-disc end walls."""
    phi = np.linspace(np.pi, 2 * np.pi, segments + 1)
    ring = np.stack([np.cos(phi), np.zeros_like(phi), np.sin(phi)], -1)
    front = ring + [0.0, -0.5, 0.0]
    back = ring + [0.0, 0.5, 0.0]
    n = segments + 1
    vertices = np.concatenate([front, back, [[0.0, -0.5, 0.0]], [[0.0, 0.5, 0.0]]]).astype(
        np.float32
    )
    i = np.arange(segments)
    side = [np.stack([i, i + 1, n + i], -1), np.stack([i + 1, n + i + 1, n + i], -1)]
    cap_a = np.stack([np.full(segments, 2 * n), i + 1, i], -1)
    cap_b = np.stack([np.full(segments, 2 * n + 1), n + i, n + i + 1], -1)
    return vertices, np.concatenate(side + [cap_a, cap_b]).astype(np.uint32)


def mirrored_up(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The upper half: the lower one mirrored in z = 0 (winding reversed)."""
    v = vertices.copy()
    v[:, 2] *= -1
    return v, faces[:, ::-1].copy()


def unit_rod(segments: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """Unit rod along +z from z = 0 to 1, radius 1 (drawn with scale (r, r, length))."""
    theta = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    ring = np.stack([np.cos(theta), np.sin(theta), np.zeros_like(theta)], -1)
    vertices = np.concatenate([ring, ring + [0.0, 0.0, 1.0]]).astype(np.float32)
    i = np.arange(segments)
    j = (i + 1) % segments
    faces = np.concatenate(
        [np.stack([i, j, i + segments], -1), np.stack([j, j + segments, i + segments], -1)]
    )
    return vertices, faces.astype(np.uint32)


def sphere_lines(half: str, meridians: int = 4, segments: int = 48) -> np.ndarray:
    """Line segments (N, 2, 3) on a unit hemisphere: its rim and ``meridians`` half arcs."""
    sign = -1.0 if half == "lower" else 1.0
    theta = np.linspace(0.0, 2 * np.pi, segments + 1)
    rim = np.stack([np.cos(theta), np.sin(theta), np.zeros_like(theta)], -1)
    segs = [np.stack([rim[:-1], rim[1:]], 1)]
    polar = np.linspace(0.0, np.pi / 2, segments // 4 + 1)
    for m in range(meridians):
        az = math.pi * m / meridians
        for a in (az, az + math.pi):
            arc = np.stack(
                [np.cos(polar) * math.cos(a), np.cos(polar) * math.sin(a), sign * np.sin(polar)], -1
            )
            segs.append(np.stack([arc[:-1], arc[1:]], 1))
    return np.concatenate(segs).astype(np.float32)


def cylinder_lines(half: str, generatrices: int = 5, segments: int = 24) -> np.ndarray:
    """Line segments on a unit hemi-cylinder: both half rims and ``generatrices`` lines."""
    sign = -1.0 if half == "lower" else 1.0
    phi = np.linspace(0.0, np.pi, segments + 1)
    segs = []
    for y in (-0.5, 0.5):
        ring = np.stack([np.cos(phi), np.full_like(phi, y), sign * np.sin(phi)], -1)
        segs.append(np.stack([ring[:-1], ring[1:]], 1))
    for a in np.linspace(0.0, np.pi, generatrices):
        p = np.array([math.cos(a), -0.5, sign * math.sin(a)])
        segs.append(np.stack([p, p + [0.0, 1.0, 0.0]])[None])
    return np.concatenate(segs).astype(np.float32)


def rotation_z_to(direction: np.ndarray) -> np.ndarray:
    """wxyz of the rotation taking +z to ``direction`` (any length > 0)."""
    d = np.asarray(direction, dtype=float)
    n = float(np.linalg.norm(d))
    if n < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0])
    d = d / n
    c = float(d[2])
    if c < -1 + 1e-12:
        return np.array([0.0, 1.0, 0.0, 0.0])
    axis = np.array([-d[1], d[0], 0.0])  # z × d
    q = np.array([1.0 + c, axis[0], axis[1], axis[2]])
    return q / np.linalg.norm(q)


def _segments_of(points: np.ndarray) -> np.ndarray:
    pts = np.asarray(points, dtype=np.float32)
    return np.stack([pts[:-1], pts[1:]], axis=1)


def _screen_lines(
    scene: viser.SceneApi, node: str, points: np.ndarray, colour: tuple, thickness: float, **kw
) -> viser.LineSegmentsHandle:
    """Line segments (N, 2, 3) ``thickness`` pixels wide at any distance."""
    return scene.add_line_segments(
        node, points=points, colors=colour, thickness=thickness, thickness_units="screen", **kw
    )


class _Rod:
    """A drawn link between two points (a unit rod mesh scaled and turned)."""

    def __init__(self, scene: viser.SceneApi, name: str, color, radius: float = LINK_RADIUS):
        v, f = unit_rod()
        self.radius = radius
        self.handle = scene.add_mesh_simple(name, v, f, color=color, flat_shading=False)
        self.handle.scale = (radius, radius, 1e-6)

    def set(self, a: np.ndarray, b: np.ndarray) -> None:
        d = np.asarray(b, float) - np.asarray(a, float)
        length = float(np.linalg.norm(d))
        self.handle.position = tuple(float(v) for v in a)
        self.handle.wxyz = rotation_z_to(d) if length > 1e-12 else (1.0, 0.0, 0.0, 0.0)
        self.handle.scale = (self.radius, self.radius, max(length, 1e-6))
        self.handle.visible = length > 1e-9


class RollingScene:
    """Scene nodes of one client's rolling studio and the operations that change them."""

    def __init__(self, scene: viser.SceneApi, geometry: Geometry) -> None:
        self._scene = scene
        self.geometry = geometry
        self._height = geometry.R1
        self._path: viser.LineSegmentsHandle | None = None
        self._trace: viser.LineSegmentsHandle | None = None
        self._trace_xy: np.ndarray | None = None
        self._support: viser.LineSegmentsHandle | None = None
        self._path_visible = True
        self.mode = "design"  # design | run | walk
        self._on_legs_built: list = []  # called after the legs' nodes were replaced

        scene.configure_environment_map(None)  # plain lights: faster first frame
        scene.add_light_hemisphere(
            NODE_SKY_LIGHT, sky_color=(255, 255, 255), ground_color=(110, 110, 120), intensity=1.1
        )
        scene.add_light_directional(
            NODE_SUN_LIGHT, intensity=1.6, wxyz=tf.SO3.from_rpy_radians(0.6, 0.4, 0.2).wxyz
        )
        self.incline = 0.0  # the set-up's γ (rad) the design view stands on
        self.grid = scene.add_grid(
            NODE_GRID,
            cell_size=0.1,
            section_size=0.5,
            infinite_grid=True,
            fade_distance=10.0,
            position=(0.0, 0.0, GROUND_Z - 0.0005),
            shadow_opacity=0.2,
        )
        self.ground_label = scene.add_label(
            NODE_GROUND_LABEL, "", font_screen_scale=1.0, anchor="top-left", visible=False
        )
        self.ramp = scene.add_box(
            NODE_RAMP, RAMP_COLOR, RAMP_SIZE, opacity=0.8, cast_shadow=False, visible=False
        )
        half_x, half_y = RAMP_SIZE[0] / 2, RAMP_SIZE[1] / 2
        self.level = _screen_lines(
            scene,
            NODE_LEVEL,
            np.array([[[-half_x, -half_y, 0.0], [half_x, -half_y, 0.0]]], np.float32),
            (90, 90, 100),
            2.0,
            visible=False,
        )
        self.robot = scene.add_frame(NODE_ROBOT, show_axes=False)
        self.shell = scene.add_frame(NODE_SHELL, show_axes=False)
        if geometry.family == "sqr":
            lower_v, lower_f = unit_hemisphere()
            lines_lower, lines_upper = sphere_lines("lower"), sphere_lines("upper")
        else:
            lower_v, lower_f = unit_hemicylinder()
            lines_lower, lines_upper = cylinder_lines("lower"), cylinder_lines("upper")
        upper_v, upper_f = mirrored_up(lower_v, lower_f)
        common = dict(
            color=SHELL_COLOR,
            opacity=SHELL_OPACITY,
            side="double",
            cast_shadow=False,
            receive_shadow=False,
        )
        self.lower = scene.add_mesh_simple(NODE_LOWER, lower_v, lower_f, **common)
        self.lower_lines = _screen_lines(
            scene, NODE_LOWER_LINES, lines_lower, SHELL_LINE_COLOR, 1.5
        )
        self.hinge = scene.add_frame(NODE_HINGE, show_axes=False)
        self.upper = scene.add_mesh_simple(NODE_UPPER, upper_v, upper_f, **common)
        self.upper_lines = _screen_lines(
            scene, NODE_UPPER_LINES, lines_upper, SHELL_LINE_COLOR, 1.5
        )
        self.axle = _screen_lines(
            scene,
            NODE_AXLE,
            np.array([[[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]]], np.float32),
            (120, 120, 130),
            1.0,
        )
        self.legs = scene.add_frame(NODE_LEGS, show_axes=False)
        self.centre = scene.add_icosphere(NODE_CENTRE, radius=0.006, color=(40, 40, 40))
        self._build_legs(geometry)
        self.cm = scene.add_icosphere(NODE_CM, radius=CM_RADIUS, color=CM_COLOR, subdivisions=3)
        self.cm_arm = _screen_lines(
            scene, NODE_CM_ARM, np.zeros((2, 2, 3), np.float32), CM_COLOR, 3.0
        )
        self.cm_label = scene.add_label(
            NODE_CM_LABEL, "CM", font_screen_scale=0.9, anchor="bottom-left", depth_test=False
        )
        self.arms: list[_Rod] = []
        self.arm_ends: list[viser.IcosphereHandle] = []
        self.cm_ground = scene.add_icosphere(
            NODE_CM_GROUND, radius=0.008, color=CM_COLOR, visible=False
        )
        self.cm_drop = _screen_lines(
            scene, NODE_CM_DROP, np.zeros((1, 2, 3), np.float32), CM_COLOR, 1.5, visible=False
        )
        self.set_geometry(geometry)

    # -- design ----------------------------------------------------------------------------

    def _build_legs(self, g: Geometry) -> None:
        s = self._scene
        self.links: list[tuple[_Rod, _Rod]] = []
        self.joints: list[tuple[viser.IcosphereHandle, ...]] = []
        self.leg_frames: list[viser.FrameHandle] = []
        self.clashing: tuple[bool, ...] = ()
        n = len(g.leg_names)
        for i in range(n):
            base = f"{NODE_LEGS}/leg{i}"
            self.leg_frames.append(s.add_frame(base, show_axes=False))
            if g.joints is not None:
                self.links.append(
                    (_Rod(s, base + "/link1", LEG_COLOR), _Rod(s, base + "/link2", LEG_COLOR))
                )
                # end weight drawn as a steel ball of its mass (at least 5 mm)
                end_r = max(0.005, (3 * float(g.end_masses[i]) / (4 * math.pi * 7850)) ** (1 / 3))
                self.joints.append(
                    (
                        s.add_icosphere(base + "/hip", radius=JOINT_RADIUS, color=JOINT_COLOR),
                        s.add_icosphere(
                            base + "/knee", radius=JOINT_RADIUS * 0.9, color=JOINT_COLOR
                        ),
                        s.add_icosphere(base + "/foot", radius=end_r, color=END_COLOR),
                    )
                )
            else:
                self.joints.append(
                    (s.add_icosphere(base + "/mass", radius=0.012, color=LEG_COLOR),)
                )

    def set_geometry(self, g: Geometry) -> None:
        """Show a (new) design: shell size and opening, legs, CM marker. No mesh rebuilt
        unless the number or kind of legs changed."""
        kind_changed = (g.joints is None) != (self.geometry.joints is None) or len(
            g.leg_names
        ) != len(self.geometry.leg_names)
        if kind_changed:
            for rods in self.links:
                for rod in rods:
                    rod.handle.remove()
            for spheres in self.joints:
                for sphere in spheres:
                    sphere.remove()
            for frame in self.leg_frames:
                frame.remove()
            self._build_legs(g)
            for fn in self._on_legs_built:
                fn()
        self.geometry = g
        R1 = g.R1
        if g.family == "sqr":
            scale = (R1, R1, R1)
            lines_scale = R1
        else:
            scale = (R1, g.length, R1)
            lines_scale = (R1, g.length, R1)
        self.lower.scale = scale
        self.upper.scale = scale
        self.lower_lines.scale = lines_scale
        self.upper_lines.scale = lines_scale
        half_axle = (g.length / 2 if g.family == "cqr" else R1) * 1.15
        self.axle.scale = half_axle
        self.set_opening(g.open_angle)
        self.show_design_legs()
        self.set_cm(g.mc, label=True)

    def on_legs_built(self, fn) -> None:
        """Call ``fn`` after the legs' nodes were replaced (another number or kind of legs):
        what hung from them went too, and the new ones are not clickable yet."""
        self._on_legs_built.append(fn)

    def set_opening(self, angle: float) -> None:
        """Turn the lid about the rear hinge line (−R1, ·, 0) by ``angle`` (front edge up)."""
        R1 = self.geometry.R1
        self.hinge.position = (-R1, 0.0, 0.0)
        self.hinge.wxyz = tf.SO3.from_y_radians(-float(angle)).wxyz
        self.upper.position = (R1, 0.0, 0.0)
        self.upper_lines.position = (R1, 0.0, 0.0)

    def show_design_legs(self) -> None:
        g = self.geometry
        if g.joints is not None:
            self.set_leg_joints(g.joints)
        else:
            for (sphere,), p in zip(self.joints, g.leg_points, strict=True):
                sphere.position = tuple(float(v) for v in p)
        self.set_leg_rotations(None)
        self.legs.visible = True

    def set_leg_rotations(self, wxyz: np.ndarray | None) -> None:
        """Turn each leg about the centre by its own rotation (k, 4); None: the design pose."""
        for i, frame in enumerate(self.leg_frames):
            q = (1.0, 0.0, 0.0, 0.0) if wxyz is None else tuple(float(v) for v in wxyz[i])
            frame.wxyz = q

    def set_leg_clashes(self, clashing: tuple[bool, ...]) -> None:
        """Colour the links of the legs that pass through a half-shell (``CLASH_COLOR``)."""
        clashing = tuple(bool(c) for c in clashing)
        if clashing == self.clashing:
            return
        self.clashing = clashing
        for i, rods in enumerate(self.links):
            colour = CLASH_COLOR if i < len(clashing) and clashing[i] else LEG_COLOR
            for rod in rods:
                rod.handle.color = colour

    def set_leg_joints(self, joints: np.ndarray) -> None:
        """Draw the legs at joint positions (4, 3, 3): hip, knee, foot (legs frame)."""
        for (link1, link2), spheres, (hip, knee, foot) in zip(
            self.links, self.joints, joints, strict=False
        ):
            link1.set(hip, knee)
            link2.set(knee, foot)
            for sphere, p in zip(spheres, (hip, knee, foot), strict=True):
                sphere.position = tuple(float(v) for v in p)

    def set_cm(self, mc: np.ndarray, *, label: bool = False) -> None:
        """The legs' mass centre relative to the shell centre (robot axes)."""
        p = np.asarray(mc, dtype=float)
        self.cm.position = tuple(p)
        self.cm_arm.points = np.array(
            [[[0.0, 0.0, 0.0], p], [[0.0, 0.0, 0.0], [0.0, 0.0, -self.geometry.R1 * 0.9]]],
            np.float32,
        )
        self.cm_label.position = tuple(p + np.array([0.02, 0.0, 0.01]))
        if label:
            g = self.geometry
            self.cm_label.text = (
                f"CM  r_mc = {g.r_axis * 1e3:.1f} mm  θ_mc = {math.degrees(g.theta_mc):.1f}°"
            )

    def ground_normal(self) -> np.ndarray:
        """The ground's upward normal on the incline γ (rising towards +x)."""
        return self._normal(self.incline)

    def stand_height(self) -> float:
        """Distance of the centre from the (tilted) ground in the design view: resting on the
        shell, or on the point of the legs lowest along the ground's normal."""
        g = self.geometry
        n = self.ground_normal()
        lowest = 0.0
        for points in (g.joints, g.leg_points):
            if points is not None and np.size(points):
                lowest = min(lowest, float(np.min(np.asarray(points) @ n)))
        return max(g.R1, -lowest + JOINT_RADIUS)

    def set_ground(self, incline: float) -> None:
        """Tilt the ground grid by ``incline`` (rad) about y, rising towards +x; 0 is flat."""
        turn = tf.SO3.from_y_radians(-float(incline)).wxyz
        self.grid.wxyz = turn
        tilted = abs(incline) > 1e-12
        for handle in (self.ground_label, self.ramp, self.level):
            handle.visible = tilted
        if tilted:
            up = "uphill" if incline > 0 else "downhill"
            self.ground_label.text = f"incline γ = {math.degrees(incline):.1f}° ({up} towards +x)"
            # the label at the slope patch's near rear corner (clear of the CM's label)
            x = -0.45 * RAMP_SIZE[0]
            self.ground_label.position = (
                x * math.cos(incline),
                -RAMP_SIZE[1] / 2,
                x * math.sin(incline),
            )
            self.ramp.wxyz = turn
            self.ramp.position = tuple(-RAMP_SIZE[2] / 2 * self._normal(incline))

    @staticmethod
    def _normal(incline: float) -> np.ndarray:
        return np.array([-math.sin(incline), 0.0, math.cos(incline)])

    def set_incline(self, incline: float) -> None:
        """The set-up's incline γ (rad): the design view stands on it (runs and gaits are on
        level ground in the core, so they show the ground flat)."""
        self.incline = float(incline)
        if self.mode == "design":
            self._place_on_ground()

    def _place_on_ground(self) -> None:
        self.set_ground(self.incline)
        self._height = self.stand_height()
        # the contact point at the origin, the centre along the slope's normal
        self.robot.position = tuple(float(v) for v in self._height * self.ground_normal())

    def show_design(self) -> None:
        """The design pose on the set-up's incline, contact point at the origin (edits, after
        a run or gait is left)."""
        self.mode = "design"
        self.set_geometry(self.geometry)
        self._place_on_ground()
        self.shell.wxyz = (1.0, 0.0, 0.0, 0.0)
        self._show_arms(None)
        self.set_walk_visible(False)

    # -- runs ------------------------------------------------------------------------------

    def show_run_path(self, x: np.ndarray, y: np.ndarray) -> None:
        """Draw a run's path of the centre on the ground (replaces the previous one)."""
        self.clear_path()
        xy = np.stack([x, y], -1)
        xy = xy[:: max(1, len(xy) // 2000)]
        pts = np.concatenate([xy, np.full((len(xy), 1), 0.001)], -1)
        if len(pts) >= 2:
            self._path = _screen_lines(
                self._scene,
                NODE_PATH,
                _segments_of(pts),
                PATH_COLOR,
                2.0,
                visible=self._path_visible,
            )
        self._trace_xy = np.stack([x, y], -1)

    def clear_path(self) -> None:
        for handle in (self._path, self._trace):
            if handle is not None:
                handle.remove()
        self._path = self._trace = None
        self._trace_xy = None

    def set_path_visible(self, visible: bool) -> None:
        self._path_visible = bool(visible)
        for handle in (self._path, self._trace):
            if handle is not None:
                handle.visible = self._path_visible

    def set_trace(self, upto: int) -> None:
        """Show the path travelled up to sample ``upto`` (at most MAX_TRACE_POINTS points)."""
        if self._trace_xy is None:
            return
        upto = int(max(1, min(upto, len(self._trace_xy) - 1)))
        idx = np.unique(np.linspace(0, upto, min(upto + 1, MAX_TRACE_POINTS)).round().astype(int))
        xy = self._trace_xy[idx]
        pts = np.concatenate([xy, np.full((len(xy), 1), 0.002)], -1).astype(np.float32)
        if len(pts) < 2:
            pts = np.concatenate([pts, pts])
        segments = _segments_of(pts)
        if self._trace is None:
            self._trace = _screen_lines(
                self._scene, NODE_TRACE, segments, TRACE_COLOR, 4.0, visible=self._path_visible
            )
        else:
            self._trace.points = segments

    def enter_run(self, joints: np.ndarray | None) -> None:
        """Show the robot as a run moves it: closed (lid shut, legs at the closed robot's
        joints ``(k, 3, 3)``; None: the design's mass points) on level ground."""
        self.mode = "run"
        self.set_ground(0.0)
        self.set_opening(0.0)
        self.set_leg_clashes(())
        if joints is not None and self.geometry.joints is not None:
            self.set_leg_joints(joints)
        else:
            self.show_design_legs()
        self.legs.visible = True

    def set_run_pose(
        self,
        x: float,
        y: float,
        shell_wxyz: np.ndarray,
        leg_wxyz: np.ndarray,
        com: np.ndarray,
        arms: np.ndarray | None,
    ) -> None:
        """A run frame (after :meth:`enter_run`): centre at (x, y, R1), each leg turned by its
        own rotation ``leg_wxyz (k, 4)``, the legs' mass centre, the rig's arms if any."""
        self.mode = "run"
        self._height = self.geometry.R1
        self.robot.position = (float(x), float(y), self._height)
        self.shell.wxyz = tuple(float(v) for v in shell_wxyz)
        self.legs.visible = True
        self.set_leg_rotations(leg_wxyz)
        self._show_arms(arms)
        self.set_cm(com)
        self.cm_label.text = "CM of the legs"

    def _show_arms(self, arms: np.ndarray | None) -> None:
        if arms is None:
            for rod, end in zip(self.arms, self.arm_ends, strict=True):
                rod.handle.visible = False
                end.visible = False
            return
        while len(self.arms) < len(arms):
            k = len(self.arms)
            self.arms.append(_Rod(self._scene, f"{NODE_ROBOT}/arm{k}", ARM_COLOR, 0.004))
            self.arm_ends.append(
                self._scene.add_icosphere(f"{NODE_ROBOT}/arm{k}_mass", radius=0.01, color=ARM_COLOR)
            )
        for rod, end, p in zip(self.arms, self.arm_ends, arms, strict=False):
            rod.set(np.zeros(3), p)
            end.position = tuple(float(v) for v in p)
            end.visible = True

    def robot_position(self) -> np.ndarray:
        return np.array(self.robot.position, dtype=float)  # a copy, not the handle's array

    def view_sphere(self) -> tuple[np.ndarray, float]:
        """Centre and radius of what the camera frames: the shell and the legs."""
        g = self.geometry
        reach = g.R1 if g.family == "sqr" else float(np.hypot(g.R1, g.length / 2))
        for points in (g.joints, g.leg_points):
            if points is not None and np.size(points):
                reach = max(reach, float(np.max(np.linalg.norm(np.asarray(points), axis=-1))))
        return self.robot_position(), reach

    def ground_z(self) -> float:
        """Height of the ground grid."""
        return GROUND_Z

    # -- walking ---------------------------------------------------------------------------

    def set_walk_visible(self, visible: bool) -> None:
        self.cm_ground.visible = visible
        self.cm_drop.visible = visible
        if self._support is not None:
            self._support.visible = visible

    def set_walk_pose(
        self,
        body: np.ndarray,
        hips: np.ndarray,
        knees: np.ndarray,
        feet: np.ndarray,
        cm: np.ndarray,
        polygon: np.ndarray,
        open_angle: float,
    ) -> None:
        """A gait frame: body (the shell centre, world), joint positions (4, 3) each and
        the whole robot's mass centre (world), the support polygon (k, 2)."""
        if self.mode != "walk":
            self.set_ground(0.0)
        self.mode = "walk"
        body = np.asarray(body, float)
        self.robot.position = tuple(body)
        self.shell.wxyz = (1.0, 0.0, 0.0, 0.0)
        self.set_leg_rotations(None)
        self.legs.visible = True
        self._show_arms(None)
        self.set_opening(open_angle)
        joints = np.stack([hips - body, knees - body, feet - body], axis=1)
        self.set_leg_joints(joints)
        self.set_cm(np.asarray(cm, float) - body)
        self.cm_ground.position = (float(cm[0]), float(cm[1]), 0.003)
        self.cm_drop.points = np.array([[[cm[0], cm[1], cm[2]], [cm[0], cm[1], 0.003]]], np.float32)
        self.cm_ground.visible = self.cm_drop.visible = True
        poly = np.asarray(polygon, float)
        if len(poly) >= 2:
            ring = np.concatenate([poly, poly[:1]])
            pts = np.concatenate([ring, np.full((len(ring), 1), 0.002)], -1).astype(np.float32)
            segments = _segments_of(pts)
        else:
            segments = np.zeros((1, 2, 3), np.float32)
        if self._support is None:
            self._support = _screen_lines(self._scene, NODE_SUPPORT, segments, SUPPORT_COLOR, 4.0)
        else:
            self._support.points = segments
            self._support.visible = True

    def release(self) -> None:
        """Drop the references to the handles (the client's scene goes with its connection)."""
        self._path = self._trace = self._support = None
        self._trace_xy = None
        self.links = []
        self.joints = []
        self.leg_frames = []
        self.arms = []
        self.arm_ends = []
