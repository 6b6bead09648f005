"""The tracked robot's mechanism and pipe in one client's scene.

What is drawn is what the core checks: the robot is ``robot_parts(mech, joints)`` (boxes and
cylinders, meshes from the core's ``part_mesh``), placed by the fit check's
``body_transform``; the pipe is the core's ``pipe_mesh`` / ``elbow_mesh``; the contact
markers are the fit check's ``contact_points``. The viewer only applies those transforms
(composes 4×4 matrices and turns them into wxyz/position); it computes no geometry.

Frames. The core's world has x along the pipe axis, y to the robot's left and z up; the
studio's scene keeps the dynamics' paper frame (section 3: y along the direction of motion,
x lateral towards track 1 on the right, z up). :data:`CORE_TO_SCENE` (a rotation by +90°
about z) takes the first to the second; every core pose is drawn as ``CORE_TO_SCENE @ T``.

Nodes (all on the client's own scene):

* ``/pipe`` (straight run) and ``/elbow`` (the 90° bend, hidden until the elbow is shown):
  semi-transparent so that the robot inside stays visible, and by default cut open - only
  the lower half of every cross-section is drawn (View tab: *Cut the pipe open*);
* ``<robot>/mech`` - the body frame; one mesh per part below it,
  ``<robot>/mech/<part name>``, posed by ``Part.transform`` (body frame). A joint move
  updates poses and colours only; meshes are rebuilt only when a part's shape or size
  changes (another mechanism);
* ``<robot>/contacts/<k>`` - markers on the touching running-surface edges.

``<robot>`` is the dynamics' robot node (``/robot``), so a playback moves the very same
mechanism model.

Colours (:func:`part_colours`), from the core's verdict per part (``FitResult.verdicts``, the
list the headline and the reasons come from): red - it interferes (beyond the wall, a running
surface beyond the tread allowance, or an overlap with another part), amber - it clears by
less than 2 mm, then a green scale over the clearance (:data:`CLEARANCE_SHADES`: light
yellow-green for 2-5 mm to dark green for 50 mm or more), so that parts with little room stand
out from parts with plenty. The scale is stepped: a slider move recolours only the parts that
cross a step (fewer messages than a continuous ramp). The single-step
:func:`clearance_colour` (green ≥ 2 mm) stays for the run's and the elbow's worst part.
Clicking a part names it (:mod:`app.viewer.part_labels`). By drive margin
(:func:`drive_colours`): every part of the link a positioning drive turns takes
that drive's colour - green a margin of 20 % or more of the rated torque, amber under 20 %,
red over the rated torque; parts no drive turns (body, arms) are grey.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import numpy as np
import trimesh
import viser
import viser.transforms as tf

from app.viewer.tracked_run import EPS, elbow_geometry, part_geometry, pipe_geometry

NODE_PIPE = "/pipe"
NODE_ELBOW = "/elbow"

GREEN = (46, 170, 88)
AMBER = (245, 166, 35)
RED = (220, 45, 45)
AMBER_BELOW = 0.002  # m: clearances under 2 mm are shown amber
GREY = (150, 156, 163)  # parts no positioning drive turns (drive-margin colours)
CLEARANCE_SHADES: tuple[tuple[float, tuple[int, int, int]], ...] = (
    (0.005, (150, 200, 60)),
    (0.010, (100, 190, 70)),
    (0.020, GREEN),
    (0.050, (30, 150, 90)),
    (math.inf, (20, 125, 80)),
)
"""The green scale of clearances of 2 mm or more: (upper bound in m, colour), lightest (least
room) first; a clearance takes the first step whose bound it is under."""
MARGIN_AMBER_BELOW = 0.2  # margins under 20 % of the rated torque are shown amber
CONTACT_COLOR = (30, 110, 255)
CONTACT_RADIUS = 0.007
MAX_CONTACTS = 4  # two running-surface edges per track

PIPE_COLOR = (120, 150, 180)
PIPE_OPACITY = 0.28  # whole pipe: the near wall is in front of the robot
CUT_PIPE_OPACITY = 0.6  # cut open: nothing is in front of the robot
ELBOW_COLOR = (130, 160, 190)

CORE_TO_SCENE = np.array(
    [[0.0, -1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)
"""Core world (x along the pipe, y left, z up) → scene (paper frame: y along the pipe, x right,
z up): a rotation by +90° about z."""


def wxyz_position(T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Quaternion (w, x, y, z) and position of a rigid 4×4 transform."""
    T = np.asarray(T, dtype=float)
    return tf.SO3.from_matrix(T[:3, :3]).wxyz, T[:3, 3].copy()


def translation(p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


# -- colouring ------------------------------------------------------------------------------


def clearance_colour(clearance: float) -> tuple[int, int, int]:
    """Green ≥ 2 mm, amber under 2 mm, red when the part interferes (< −1e-7 m, the core's
    allowance)."""
    if not np.isfinite(clearance) or clearance < -EPS:
        return RED
    if clearance < AMBER_BELOW - 1e-9:
        return AMBER
    return GREEN


def clearance_shade(clearance: float) -> tuple[int, int, int]:
    """Red when the part interferes, amber under 2 mm, else its step of
    :data:`CLEARANCE_SHADES`."""
    if not np.isfinite(clearance) or clearance < -EPS:
        return RED
    if clearance < AMBER_BELOW - 1e-9:
        return AMBER
    return next(colour for upper, colour in CLEARANCE_SHADES if clearance < upper - 1e-9)


def shade_words() -> list[tuple[tuple[int, int, int], str]]:
    """The clearance scale in words, for the legend: (colour, "2–5 mm"), …, lightest first."""
    out = [(RED, "interferes"), (AMBER, f"under {AMBER_BELOW * 1e3:g} mm")]
    lower = AMBER_BELOW
    for upper, colour in CLEARANCE_SHADES:
        if math.isinf(upper):
            out.append((colour, f"{lower * 1e3:g} mm or more"))
        else:
            out.append((colour, f"{lower * 1e3:g}–{upper * 1e3:g} mm"))
        lower = upper
    return out


def verdict_colour(verdict) -> tuple[int, int, int]:
    """Colour of a part from the core's verdict for it (``FitResult.verdicts``): red when it
    interferes, else its smallest clearance's step of the scale (:func:`clearance_shade`)."""
    return RED if verdict.interferes else clearance_shade(verdict.clearance)


def part_verdicts(fit, parts: Iterable) -> dict[str, object]:
    """The core's verdict per drawn part (``FitResult.verdicts``: the smallest of its wall
    clearance, the parts it is checked against and, for a track, its running surface beyond
    the tread allowance).  Parts the check does not list separately (the track rollers)
    take their link's verdict."""
    own = {v.name: v for v in fit.verdicts}
    out = {}
    for part in parts:
        verdict = own.get(part.name, own.get(part.link))
        if verdict is not None:
            out[part.name] = verdict
    return out


def part_clearances(fit, parts: Iterable) -> dict[str, float]:
    """Smallest clearance (m) per drawn part, from :func:`part_verdicts`."""
    return {name: float(v.clearance) for name, v in part_verdicts(fit, parts).items()}


def part_colours(fit, parts: Iterable, *, by_clearance: bool = True) -> dict[str, tuple]:
    """Colour per part: by the core's verdict (:func:`verdict_colour`) or the core's own
    colours."""
    parts = list(parts)
    if not by_clearance:
        return {p.name: tuple(int(c) for c in p.color) for p in parts}
    verdicts = part_verdicts(fit, parts)
    return {
        p.name: verdict_colour(verdicts[p.name]) if p.name in verdicts else tuple(p.color)
        for p in parts
    }


def margin_colour(margin: float) -> tuple[int, int, int]:
    """Green: margin ≥ 20 % of the rated torque; amber: 0-20 %; red: over the rated torque
    (margin = 1 − peak / rated, the core's ``rate_drives``)."""
    if not np.isfinite(margin) or margin < 0.0:
        return RED
    if margin < MARGIN_AMBER_BELOW:
        return AMBER
    return GREEN


def drive_colours(
    margins: Mapping[str, float], driven_links: Mapping[str, str], parts: Iterable
) -> dict[str, tuple]:
    """Colour per part by the margin of the drive that turns its link (``driven_links``:
    drive → link, from the core's kinematic tree); grey for the parts no drive turns."""
    by_link = {link: margin_colour(margins[drive]) for drive, link in driven_links.items()}
    return {p.name: by_link.get(p.link, GREY) for p in parts}


# -- scene ----------------------------------------------------------------------------------


class FitScene:
    """Mechanism, pipe, elbow and contact markers of one client (see the module docstring)."""

    def __init__(self, scene: viser.SceneApi, robot_node: str) -> None:
        self._scene = scene
        self.node_mech = f"{robot_node}/mech"
        self.node_contacts = f"{robot_node}/contacts"
        self.mech = scene.add_frame(self.node_mech, show_axes=False)
        self.parts: dict[str, viser.MeshHandle] = {}
        self._signature: tuple | None = None
        self._colours: dict[str, tuple] = {}
        # small spheres drawn like the parts (flat shading): one shader program for both,
        # which a browser without a GPU compiles in the frame that first shows the robot
        marker = trimesh.creation.icosphere(subdivisions=2, radius=CONTACT_RADIUS)
        self.contacts = [
            scene.add_mesh_simple(
                f"{self.node_contacts}/{k}",
                np.asarray(marker.vertices, dtype=np.float32),
                np.asarray(marker.faces, dtype=np.uint32),
                color=CONTACT_COLOR,
                flat_shading=True,
                visible=False,
                cast_shadow=False,
            )
            for k in range(MAX_CONTACTS)
        ]
        self.pipe: viser.MeshHandle | None = None
        self.elbow: viser.MeshHandle | None = None
        self._pipe_key: tuple | None = None
        self._elbow_key: tuple | None = None
        self.pipe_bottom = 0.0  # lowest z of the drawn straight pipe (scene frame)
        self.elbow_shown = False
        self.cut = True  # draw the lower half of the wall only
        self.mesh_builds = 0  # part meshes (re)built (tests: a joint move builds none)
        self.reach = 0.0  # m: radius about the body frame's origin that holds every part
        self.elbow_sphere: tuple[np.ndarray, float] | None = None  # (centre, radius), scene
        self._click_of: Callable[[str], Callable[[Any], None]] | None = None
        self._on_rebuild: list[Callable[[], None]] = []

    # -- robot ---------------------------------------------------------------------------

    def node_of(self, part_name: str) -> str:
        return f"{self.node_mech}/{part_name}"

    def set_click(self, click_of: Callable[[str], Callable[[Any], None]]) -> None:
        """Make every part clickable: ``click_of(part name)`` is the callback of that part's
        mesh (given the viser click event), on the meshes drawn now and on those rebuilt."""
        self._click_of = click_of
        for name, handle in self.parts.items():
            handle.on_click(click_of(name))

    def on_rebuild(self, fn: Callable[[], None]) -> None:
        """Call ``fn`` after the part meshes were replaced (what hung from them went too)."""
        self._on_rebuild.append(fn)

    def set_parts(self, parts: list) -> None:
        """Pose every part in the body frame; (re)build the meshes only if a shape or size
        changed."""
        signature = tuple((p.name, p.shape, tuple(round(s, 12) for s in p.size)) for p in parts)
        self.reach = max(
            (
                float(np.linalg.norm(np.asarray(p.transform)[:3, 3]))
                + float(np.linalg.norm(p.size)) / 2
                for p in parts
            ),
            default=0.0,
        )
        if signature != self._signature:
            for handle in self.parts.values():
                handle.remove()
            self.parts = {}
            self._colours = {}
            for p in parts:
                vertices, faces = part_geometry(p)
                wxyz, position = wxyz_position(p.transform)
                self.parts[p.name] = self._scene.add_mesh_simple(
                    self.node_of(p.name),
                    vertices,
                    faces,
                    color=tuple(p.color),
                    flat_shading=True,
                    wxyz=wxyz,
                    position=position,
                )
                self._colours[p.name] = tuple(p.color)
                self.mesh_builds += 1
                if self._click_of is not None:
                    self.parts[p.name].on_click(self._click_of(p.name))
            self._signature = signature
            for fn in self._on_rebuild:
                fn()
            return
        for p in parts:
            wxyz, position = wxyz_position(p.transform)
            handle = self.parts[p.name]
            handle.wxyz = wxyz
            handle.position = position

    def set_body_pose(self, T: np.ndarray) -> None:
        """Pose of the body frame relative to the robot node."""
        wxyz, position = wxyz_position(T)
        self.mech.wxyz = wxyz
        self.mech.position = position

    def set_colours(self, colours: Mapping[str, tuple]) -> None:
        for name, colour in colours.items():
            handle = self.parts.get(name)
            if handle is not None and self._colours.get(name) != tuple(colour):
                handle.color = tuple(int(c) for c in colour)
                self._colours[name] = tuple(colour)

    def colour_of(self, part_name: str) -> tuple:
        return self._colours.get(part_name, ())

    def set_contacts(self, points: np.ndarray) -> None:
        """Markers at ``points`` (K, 3) in the robot node's frame (K ≤ 4; more are ignored)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        for k, handle in enumerate(self.contacts):
            if k < len(pts):
                handle.position = pts[k]
                handle.visible = True
            else:
                handle.visible = False

    def contact_count(self) -> int:
        return sum(1 for h in self.contacts if h.visible)

    # -- pipe ----------------------------------------------------------------------------

    def _look(self) -> dict:
        if self.cut:  # inner faces towards the camera: one layer, cheap to draw
            return {"opacity": CUT_PIPE_OPACITY, "side": "front"}
        return {"opacity": PIPE_OPACITY, "side": "front"}

    def _add_wall(self, node: str, vertices, faces, color, visible: bool) -> viser.MeshHandle:
        """A pipe wall mesh (core world coordinates, drawn in the scene frame)."""
        wxyz, position = wxyz_position(CORE_TO_SCENE)
        return self._scene.add_mesh_simple(
            node,
            vertices,
            faces,
            color=color,
            **self._look(),
            cast_shadow=False,
            receive_shadow=False,
            wxyz=wxyz,
            position=position,
            visible=visible,
        )

    def set_cut(self, cut: bool) -> None:
        """Cut the pipe and the elbow open (lower half of the wall) or draw them whole."""
        if bool(cut) == self.cut:
            return
        self.cut = bool(cut)
        for key_name, redraw in (("_pipe_key", self.set_pipe), ("_elbow_key", self.set_elbow)):
            key = getattr(self, key_name)
            if key is not None:
                args = key[-1]
                setattr(self, key_name, None)
                redraw(*args)

    def set_pipe(self, pipe, start: float, end: float) -> None:
        """Draw the straight ``pipe`` from ``start`` to ``end`` (m along its axis); the mesh is
        replaced only when the pipe, the span or the cut changed."""
        key = (pipe.model_dump_json(), round(start, 6), round(end, 6), self.cut, (pipe, start, end))
        if self._pipe_key is not None and key[:4] == self._pipe_key[:4]:
            return
        vertices, faces = pipe_geometry(pipe, start, end, cut=self.cut)
        self.pipe = self._add_wall(NODE_PIPE, vertices, faces, PIPE_COLOR, not self.elbow_shown)
        self._pipe_key = key
        self.pipe_bottom = float(vertices[:, 2].min())

    def set_elbow(self, pipe, setup, straight: float) -> None:
        """Draw the elbow of ``pipe`` (``setup``: bend radius and plane), hidden until
        :meth:`show_elbow`."""
        key = (
            pipe.model_dump_json(),
            setup.model_dump_json(),
            round(straight, 6),
            self.cut,
            (pipe, setup, straight),
        )
        if self._elbow_key is not None and key[:4] == self._elbow_key[:4]:
            return
        vertices, faces = elbow_geometry(pipe, setup, straight, cut=self.cut)
        self.elbow = self._add_wall(NODE_ELBOW, vertices, faces, ELBOW_COLOR, self.elbow_shown)
        self._elbow_key = key
        scene_v = np.asarray(vertices, dtype=float) @ CORE_TO_SCENE[:3, :3].T + CORE_TO_SCENE[:3, 3]
        lo, hi = scene_v.min(axis=0), scene_v.max(axis=0)
        self.elbow_sphere = ((lo + hi) / 2, float(np.linalg.norm(hi - lo)) / 2)

    def show_elbow(self, shown: bool) -> None:
        """Show the elbow instead of the straight pipe (or back); contacts belong to the
        straight pipe and are hidden with it."""
        self.elbow_shown = bool(shown)
        if self.pipe is not None:
            self.pipe.visible = not shown
        if self.elbow is not None:
            self.elbow.visible = shown
        if shown:
            for handle in self.contacts:
                handle.visible = False

    def release(self) -> None:
        self._click_of = None
        self._on_rebuild = []
        self.parts = {}
        self.contacts = []
        self.pipe = None
        self.elbow = None
        self.mech = None  # type: ignore[assignment]
