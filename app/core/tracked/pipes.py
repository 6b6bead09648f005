"""Pipes and ducts the tracked robot works in (paper section 6, Figs 7, 8).

Pipe frame: x along the pipe axis, y lateral (the robot's left), z the "up" of the
cross-section.  In the world (z up):

* horizontal: x = world x, z = world z;
* inclined by γ (``inclination``, the axis climbs towards +x): x = (cos γ, 0, sin γ),
  y = world y, z = (−sin γ, 0, cos γ);
* vertical: γ = 90°, the axis is world z.

A rectangular section has its ``width`` along y and its ``height`` along z.  Elbows
(:class:`Elbow`) are a straight run, a 90° arc of centreline radius ``bend_radius`` and a
straight run; ``plane="horizontal"`` turns towards the pipe frame's +y (for a horizontal
pipe: in the horizontal plane, to the left), ``plane="vertical"`` towards +z (for a
horizontal pipe: upwards, the floor becomes the outer wall).

Wall functions are vectorized: cross-section points ``(..., 2)`` = (y, z) → signed
clearance (m, negative = beyond the wall).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, model_validator

from app.core.errors import FieldError
from app.core.fields import si_field, word_field

__all__ = [
    "SURFACES",
    "Elbow",
    "Pipe",
    "PipeShape",
    "Surface",
    "circle_clearance",
    "check_pipe_for_track",
    "elbow_local",
    "elbow_mesh",
    "pipe_frame",
    "pipe_mesh",
    "point_clearance",
]

PipeShape = Literal["circular", "rectangular"]
Orientation = Literal["horizontal", "vertical", "inclined"]
BendPlane = Literal["horizontal", "vertical"]

Surface = Literal[
    "steel",
    "steel_wet",
    "steel_oily",
    "pvc",
    "pvc_wet",
    "pvc_oily",
    "concrete",
    "concrete_wet",
    "concrete_oily",
]
SURFACES: dict[str, str] = {
    "steel": "Bare or lightly rusted carbon steel, dry.",
    "steel_wet": "Steel with a water film.",
    "steel_oily": "Steel with an oil film (oil and gas lines).",
    "pvc": "PVC / plastic pipe, dry.",
    "pvc_wet": "PVC with a water film (sewer, storm drain).",
    "pvc_oily": "PVC with an oil film.",
    "concrete": "Concrete or mortar lining, dry.",
    "concrete_wet": "Concrete with a water film or sediment slime.",
    "concrete_oily": "Concrete with an oil film.",
}
"""Wall surface materials; the friction data for them are the traction analysis' (later)."""

MAX_SIZE = 10.0  # m
MICROTRAC_SECTION = (0.050, 0.060)
"""Cross-section (width, height) of the Inuktun Microtrac module (section 2): a pipe must
hold at least one of them (Ø ≥ its diagonal, 78.1 mm; a duct ≥ 50 mm each way)."""


class Pipe(BaseModel):
    """A straight pipe or duct.  ``diameter`` for circular, ``width``/``height`` for
    rectangular sections (the other fields must be left out)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    shape: PipeShape = word_field("circular", "Cross-section shape.")
    diameter: float | None = si_field(None, "Inner diameter (circular).", "m", gt=0, le=MAX_SIZE)
    width: float | None = si_field(
        None, "Inner width along the lateral y axis (rectangular).", "m", gt=0, le=MAX_SIZE
    )
    height: float | None = si_field(
        None, "Inner height along z (rectangular).", "m", gt=0, le=MAX_SIZE
    )
    orientation: Orientation = word_field("horizontal", "Orientation of the pipe axis.")
    inclination: float = si_field(
        0.0,
        "Inclination γ of the axis above the horizontal (inclined pipes; 0 for horizontal, "
        "π/2 for vertical is implied).",
        "rad",
        ge=-math.pi / 2,
        le=math.pi / 2,
    )
    surface: Surface = word_field("steel", "Wall surface material: " + ", ".join(SURFACES) + ".")

    @model_validator(mode="after")
    def _fields_per_shape(self) -> Pipe:
        if self.shape == "circular":
            if self.diameter is None:
                raise FieldError(("diameter",), "diameter: required for a circular pipe")
            for name in ("width", "height"):
                if getattr(self, name) is not None:
                    raise FieldError(
                        (name,), f"{name}: not used by a circular pipe (give diameter)"
                    )
        else:
            for name in ("width", "height"):
                if getattr(self, name) is None:
                    raise FieldError((name,), f"{name}: required for a rectangular pipe")
            if self.diameter is not None:
                raise FieldError(
                    ("diameter",), "diameter: not used by a rectangular pipe (give width, height)"
                )
        if self.orientation != "inclined" and self.inclination != 0.0:
            raise FieldError(("inclination",), "inclination: only used with orientation 'inclined'")
        try:
            check_pipe_for_track(self, *MICROTRAC_SECTION)
        except FieldError as exc:  # at ("pipe", <field>): here the pipe is the model itself
            raise FieldError(exc.loc[1:], exc.msg) from None
        return self

    # ------------------------------------------------------------ derived
    @property
    def gamma(self) -> float:
        """Axis inclination above the horizontal (rad)."""
        if self.orientation == "vertical":
            return math.pi / 2
        if self.orientation == "inclined":
            return self.inclination
        return 0.0

    @property
    def half_extents(self) -> tuple[float, float]:
        """(half width along y, half height along z); a circle gives (R, R)."""
        if self.shape == "circular":
            r = self.diameter / 2
            return r, r
        return self.width / 2, self.height / 2

    @property
    def default_mode(self) -> str:
        """``resting`` (tracks on the lower wall) unless the pipe is vertical (``pressing``:
        tracks pressed on opposite walls)."""
        return "pressing" if self.orientation == "vertical" else "resting"

    def label(self) -> str:
        if self.shape == "circular":
            s = f"Ø{self.diameter * 1e3:.1f} mm pipe"
        else:
            s = f"{self.width * 1e3:.1f} × {self.height * 1e3:.1f} mm duct"
        return f"{self.orientation} {s}"


def check_pipe_for_track(pipe: Pipe, track_width: float, track_height: float) -> None:
    """:class:`FieldError` at ``("pipe", <field>)`` if the section cannot hold one track module's
    cross-section (``track_width × track_height``) at all."""
    if pipe.shape == "circular":
        need = math.hypot(track_width, track_height)
        if pipe.diameter < need:
            raise FieldError(
                ("pipe", "diameter"),
                f"diameter: {pipe.diameter * 1e3:.1f} mm is smaller than one track module "
                f"({track_width * 1e3:.0f} × {track_height * 1e3:.0f} mm needs Ø{need * 1e3:.1f} mm)",
            )
    else:
        small = min(track_width, track_height)
        for name in ("width", "height"):
            if getattr(pipe, name) < small:
                raise FieldError(
                    ("pipe", name),
                    f"{name}: {getattr(pipe, name) * 1e3:.1f} mm is smaller than a track module "
                    f"({small * 1e3:.0f} mm)",
                )


def pipe_frame(pipe: Pipe) -> np.ndarray:
    """4×4 pose of the pipe frame in the world (z up)."""
    g = pipe.gamma
    T = np.eye(4)
    T[:3, 0] = (math.cos(g), 0.0, math.sin(g))
    T[:3, 1] = (0.0, 1.0, 0.0)
    T[:3, 2] = (-math.sin(g), 0.0, math.cos(g))
    return T


# ----------------------------------------------------------------------------- 2D walls
def circle_clearance(radius: float, yz) -> np.ndarray:
    """Clearance of cross-section points to a circular wall of ``radius`` centred at 0."""
    yz = np.asarray(yz, dtype=float)
    return radius - np.hypot(yz[..., 0], yz[..., 1])


def point_clearance(pipe: Pipe, yz) -> np.ndarray:
    """Signed clearance of cross-section points ``(..., 2)`` to the wall of ``pipe``."""
    yz = np.asarray(yz, dtype=float)
    if pipe.shape == "circular":
        return circle_clearance(pipe.diameter / 2, yz)
    hw, hh = pipe.half_extents
    return np.minimum(hw - np.abs(yz[..., 0]), hh - np.abs(yz[..., 1]))


WALLS = ("lower", "upper", "left", "right")
"""Wall names: the pipe frame's −z, +z, +y, −y sides."""


# ----------------------------------------------------------------------------- elbows
class Elbow(BaseModel):
    """A 90° elbow of ``pipe``'s section with centreline radius ``bend_radius``."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    pipe: Pipe
    bend_radius: float = si_field(0.5, "Centreline bend radius.", "m", gt=0, le=100)
    plane: BendPlane = word_field(
        "horizontal",
        "Bend plane: 'horizontal' turns towards the pipe's +y (left), 'vertical' towards +z (up).",
    )

    @model_validator(mode="after")
    def _radius(self) -> Elbow:
        half = half_in_plane(self.pipe, self.plane)
        if self.bend_radius <= half:
            raise FieldError(
                ("bend_radius",),
                f"bend_radius: {self.bend_radius * 1e3:.1f} mm must exceed half the section "
                f"in the bend plane ({half * 1e3:.1f} mm)",
            )
        return self


def half_in_plane(pipe: Pipe, plane: str) -> float:
    hw, hh = pipe.half_extents
    return hw if plane == "horizontal" else hh


def elbow_local(points: np.ndarray, bend_radius: float, plane: str):
    """Local coordinates of 3D points (pipe frame of the incoming run, ``(..., 3)``) in an
    elbow: returns ``(y_loc, z_loc, s)`` - the cross-section coordinates relative to the
    nearest centreline point (y_loc to the left of the travel direction, z_loc up) and the
    arc length ``s`` of that point (s < 0: incoming run, 0…πR/2: the arc, beyond: outgoing).

    A point is assigned by its angle about the bend centre, except behind the centre
    (x < 0 and c > Rb, c the in-plane coordinate towards the centre): there both straight
    runs are candidates and the nearer centreline wins (distance c to the incoming one,
    Rb − x to the outgoing one) — the bore is their union, so a track end poking 1 mm
    through the inner corner of a tight bend is 1 mm out, not 50 mm beyond the incoming wall.
    """
    p = np.asarray(points, dtype=float)
    Rb = float(bend_radius)
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    # c: in-plane coordinate towards the bend centre, (0, c = Rb) is the centre
    c = y if plane == "horizontal" else z
    alpha = np.arctan2(x, Rb - c)  # angle turned, 0 at the start of the arc
    arc_len = Rb * math.pi / 2
    behind = (x < 0) & (c > Rb) & (Rb - x < c)  # nearer to the outgoing run
    before = (alpha < 0) & ~behind
    after = (alpha > math.pi / 2) | behind
    inward = np.where(before, c, np.where(after, Rb - x, Rb - np.hypot(x, Rb - c)))
    s = np.where(before, x, np.where(after, arc_len + (c - Rb), Rb * alpha))
    if plane == "horizontal":  # the centre is to the left: inward = y_loc
        return inward, z, s
    return y, inward, s  # the centre is above: inward = z_loc


def elbow_centreline(s, bend_radius: float, plane: str):
    """Point, tangent, left and up unit vectors of the centreline at arc length ``s``
    (arrays ``(..., 3)``), in the incoming pipe frame."""
    s = np.asarray(s, dtype=float)
    Rb = float(bend_radius)
    arc = Rb * math.pi / 2
    a = np.clip(s / Rb, 0.0, math.pi / 2)
    # in the bend plane (t along x, c towards the centre) coordinates
    px = np.where(s < 0, s, np.where(s > arc, Rb, Rb * np.sin(a)))
    pc = np.where(s < 0, 0.0, np.where(s > arc, Rb + (s - arc), Rb * (1 - np.cos(a))))
    tx, tc = np.cos(a), np.sin(a)
    zeros = np.zeros_like(s)
    ones = np.ones_like(s)
    if plane == "horizontal":
        point = np.stack([px, pc, zeros], -1)
        tangent = np.stack([tx, tc, zeros], -1)
        left = np.stack([-tc, tx, zeros], -1)
        up = np.stack([zeros, zeros, ones], -1)
    else:
        point = np.stack([px, zeros, pc], -1)
        tangent = np.stack([tx, zeros, tc], -1)
        up = np.stack([-tc, zeros, tx], -1)
        left = np.stack([zeros, ones, zeros], -1)
    return point, tangent, left, up


def elbow_clearance(pipe: Pipe, points: np.ndarray, bend_radius: float, plane: str):
    """Signed clearance of 3D points to the elbow wall and their local coordinates."""
    yl, zl, s = elbow_local(points, bend_radius, plane)
    return point_clearance(pipe, np.stack([yl, zl], -1)), yl, zl, s


# ----------------------------------------------------------------------------- meshes
def _section_ring(pipe: Pipe, n: int, grow: float = 0.0) -> np.ndarray:
    """Closed outline (n, 2) of the section, offset outwards by ``grow``."""
    if pipe.shape == "circular":
        r = pipe.diameter / 2 + grow
        a = np.linspace(0, 2 * math.pi, n, endpoint=False)
        return np.stack([r * np.cos(a), r * np.sin(a)], -1)
    hw, hh = pipe.half_extents
    hw, hh = hw + grow, hh + grow
    k = max(n // 4, 1)
    t = np.linspace(-1, 1, k, endpoint=False)
    sides = [
        np.stack([np.full(k, hw), t * hh], -1),
        np.stack([-t * hw, np.full(k, hh)], -1),
        np.stack([np.full(k, -hw), -t * hh], -1),
        np.stack([t * hw, np.full(k, -hh)], -1),
    ]
    return np.concatenate(sides)


def _tube(frames, outline_in, outline_out):
    """Mesh of a tube swept through ``frames`` = (points, left, up) arrays (M, 3)."""
    import trimesh

    pts, left, up = frames
    m, n = len(pts), len(outline_in)
    verts = []
    for outline in (outline_in, outline_out):
        v = pts[:, None, :] + outline[None, :, 0, None] * left[:, None, :]
        v = v + outline[None, :, 1, None] * up[:, None, :]
        verts.append(v.reshape(-1, 3))
    verts = np.concatenate(verts)
    faces = []
    off = m * n
    for i in range(m - 1):
        for j in range(n):
            a, b = i * n + j, i * n + (j + 1) % n
            c, d = a + n, b + n
            faces += [[a, c, b], [b, c, d]]  # inner surface (normals inwards)
            faces += [[off + a, off + b, off + c], [off + b, off + d, off + c]]
    for i in (0, m - 1):  # annular end faces
        for j in range(n):
            a, b = i * n + j, i * n + (j + 1) % n
            faces += [[a, b, off + a], [b, off + b, off + a]]
    return trimesh.Trimesh(verts, np.array(faces), process=False)


def pipe_mesh(pipe: Pipe, length: float = 1.0, *, sections: int = 64, wall: float = 0.004):
    """Mesh of a straight piece of ``pipe``, centred at the origin, in world coordinates
    (:func:`pipe_frame` applied).  ``length`` is capped at 100 m."""
    length = float(min(max(length, 1e-3), 100.0))
    sections = int(min(max(sections, 8), 256))
    x = np.array([-length / 2, length / 2])
    pts = np.stack([x, np.zeros(2), np.zeros(2)], -1)
    left = np.tile([0.0, 1.0, 0.0], (2, 1))
    up = np.tile([0.0, 0.0, 1.0], (2, 1))
    mesh = _tube(
        (pts, left, up), _section_ring(pipe, sections), _section_ring(pipe, sections, wall)
    )
    mesh.apply_transform(pipe_frame(pipe))
    return mesh


def elbow_mesh(
    pipe: Pipe,
    bend_radius: float,
    plane: str = "horizontal",
    *,
    straight: float = 0.5,
    sections: int = 48,
    segments: int = 32,
    wall: float = 0.004,
):
    """Mesh of an elbow: a straight run of ``straight`` m before and after the 90° arc.  In
    world coordinates: the incoming run ends at the origin of the pipe frame."""
    Elbow(pipe=pipe, bend_radius=bend_radius, plane=plane)  # validates
    segments = int(min(max(segments, 4), 256))
    straight = float(min(max(straight, 0.0), 100.0))
    arc = bend_radius * math.pi / 2
    s = np.concatenate([[-straight], np.linspace(0.0, arc, segments + 1), [arc + straight]])
    p, _, left, up = elbow_centreline(s, bend_radius, plane)
    sections = int(min(max(sections, 8), 256))
    mesh = _tube((p, left, up), _section_ring(pipe, sections), _section_ring(pipe, sections, wall))
    mesh.apply_transform(pipe_frame(pipe))
    return mesh
