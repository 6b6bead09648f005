"""Names in the rolling studio's scene: click a half-shell or a part of a leg for its name and
its numbers (the same picking as the tracked studio's, :class:`~app.viewer.part_labels.PartPicker`).

The words are the design's and the core's: a leg's name, its hip and knee motor angles (the
knee folded to π in the closed state, ``effective_knee_angles``), its link lengths and masses,
its hip motor's holding torque at rest (``leg_parameters`` + ``leg_torques``, the Rolling tab's
complete derivation beside eq. 18 as printed) and the core's shell check (``pose_crossings``:
"front-left (leg 1) passes through the lower half-shell …"); a half-shell's radii and the lid's
opening. The numbers are of the design pose, also while a run or a gait plays.

The half-shells enclose the legs and are drawn see-through, so a click on a leg seen through a
shell reaches the shell first (the browser names the nearest clickable object): a click on a
half-shell whose ray passes within :data:`LEG_PICK` of a leg's link names that leg's link
instead. That ray test is the viewer's picking (scene poses of the drawn links), not a figure
shown.
"""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np
import viser.transforms as tf

from app.core.rolling.cqr import leg_parameters, leg_torques
from app.core.rolling.design import RollingDesign
from app.core.rolling.shell_check import HALVES, pose_crossings
from app.viewer.callbacks import named
from app.viewer.markdown import set_message
from app.viewer.part_labels import PartPicker, PartText, mm
from app.viewer.rolling_scene import NODE_LEGS, NODE_LOWER, NODE_UPPER

LEG_PICK = 0.012  # m: a shell click whose ray passes this close to a link names the link
AT_REST = dict(alpha_s=0.0, alpha_1=0.0, omega_s=0.0, omega_1=0.0, beta=0.0)
_LEG_NODE = re.compile(rf"^{re.escape(NODE_LEGS)}/leg(\d+)/(link1|link2|hip|knee|foot|mass)$")
_WHAT = {
    "link1": "link 1 (hip to knee)",
    "link2": "link 2 (knee to foot)",
    "hip": "hip motor",
    "knee": "knee motor",
    "foot": "foot (end weight)",
}


def _deg(x: float) -> str:
    return f"{math.degrees(x):.1f}°"


def _grams(kg: float) -> str:
    return f"{kg * 1e3:.0f} g"


def rolling_part_text(node: str, design: RollingDesign) -> PartText | None:
    """The words of the drawn part at scene node ``node`` of ``design`` (None: not a part)."""
    if node in (NODE_LOWER, NODE_UPPER):
        return _shell_text("lower" if node == NODE_LOWER else "upper", design)
    m = _LEG_NODE.match(node)
    if m is None:
        return None
    i, what = int(m.group(1)), m.group(2)
    if design.legs is None:
        if what != "mass" or i >= len(design.leg_masses):
            return None
        lm = design.leg_masses[i]
        where = ", ".join(f"{v * 1e3:.1f}" for v in lm.position)
        return PartText(f"mass {i + 1}", (f"{_grams(lm.mass)} at ({where}) mm",))
    if what == "mass" or i >= len(design.legs):
        return None
    leg = design.legs[i]
    knee = float(design.effective_knee_angles()[i])
    facts = [f"hip {_deg(leg.hip_angle)}", f"knee {_deg(knee)}" + _folded(design)]
    if what == "link1":
        facts.append(f"l1 {mm(leg.l1)}, {_grams(leg.m1)}")
    elif what == "link2":
        facts.append(f"l2 {mm(leg.l2)}, {_grams(leg.m2)}")
    elif what == "knee":
        facts.append(f"{_grams(leg.m_knee)} at the knee")
    elif what == "foot":
        facts.append(f"end weight {_grams(leg.m_end)}")
    torque = leg_torques(leg_parameters(design, i, 0.0), **AT_REST)
    facts.append(
        f"hip holding torque at rest {torque['complete'] * 1e3:.4g} mN·m "
        f"(eq. 18 as printed: {torque['eq18'] * 1e3:.4g})"
    )
    facts += [c.words() for c in pose_crossings(design) if c.leg == i]
    return PartText(f"{leg.name} (leg {i + 1}): {_WHAT[what]}", tuple(facts))


def _folded(design: RollingDesign) -> str:
    return " (folded: closed)" if design.state == "closed" else ""


def _shell_text(half: str, design: RollingDesign) -> PartText:
    sh = design.shell
    facts = [f"R1 {mm(sh.R1)} outside, R2 {mm(sh.R2)} inside"]
    if design.family == "cqr":
        facts.append(f"length {mm(sh.length)}")
    if half == "upper":
        opened = design.state == "open"
        facts.append(f"opened {_deg(sh.open_angle)} about the rear hinge" if opened else "closed")
    facts += [c.words() for c in pose_crossings(design) if c.half == half]
    return PartText(HALVES[half].removeprefix("the "), tuple(facts))


# -- picking ----------------------------------------------------------------------------------


def _pose(handle: Any) -> np.ndarray:
    return tf.SE3.from_rotation_and_translation(
        tf.SO3(np.asarray(handle.wxyz, dtype=float)), np.asarray(handle.position, dtype=float)
    ).as_matrix()


def ray_segment_distance(origin, direction, a, b) -> tuple[float, float]:
    """Smallest distance between the ray ``origin + t·direction`` (t ≥ 0) and the segment
    ``a``-``b``, and the ray's t there (sampled along the segment: picking, not geometry
    shown)."""
    o, d = np.asarray(origin, float), np.asarray(direction, float)
    d = d / max(float(np.linalg.norm(d)), 1e-12)
    s = np.linspace(0.0, 1.0, 33)[:, None]
    p = np.asarray(a, float) + s * (np.asarray(b, float) - np.asarray(a, float))
    t = np.clip((p - o) @ d, 0.0, None)
    dist = np.linalg.norm(o + t[:, None] * d - p, axis=1)
    k = int(np.argmin(dist))
    return float(dist[k]), float(t[k])


class RollingPartNames:
    """The picked part of one rolling studio (its label and the line below the readout)."""

    def __init__(self, studio: Any) -> None:
        self.studio = studio
        self.design: RollingDesign | None = None  # the design drawn (set by refresh)
        gui = studio.client.gui
        self.line = gui.add_markdown("", order=studio.gui.readout.order + 0.3, visible=False)
        self.picker = PartPicker(
            studio.client.scene,
            lambda node: rolling_part_text(node, self.design or studio.rolling),
            lambda node: node,
            lambda text: set_message(self.line, text),
            studio.client.flush,
            anchor="bottom-right",  # to the left: the CM's label and the panel are to the right
        )
        guard = studio.session.guard
        self._click_of = lambda node: guard(
            named("naming a part", lambda e: self._clicked(node, e))
        )
        self._attach([studio.scene.lower, studio.scene.upper, *self._leg_parts()])
        studio.scene.on_legs_built(self._rebuilt)
        studio.client.scene.on_click()(
            guard(named("naming a part", lambda e: self.picker.scene_clicked(e.screen_pos)))
        )

    def refresh(self, design: RollingDesign) -> None:
        """``design`` is drawn now: the picked part's words anew."""
        self.design = design
        self.picker.refresh()

    def _leg_parts(self) -> list[Any]:
        scene = self.studio.scene
        handles = [rod.handle for rods in scene.links for rod in rods]
        return handles + [sphere for spheres in scene.joints for sphere in spheres]

    def _attach(self, handles: list[Any]) -> None:
        for handle in handles:
            handle.on_click(self._click_of(handle.name))

    def _rebuilt(self) -> None:
        """New legs (the half-shells stay, with their click)."""
        self._attach(self._leg_parts())
        self.picker.refresh(rebuilt=True)

    def _clicked(self, node: str, event: Any) -> None:
        if node in (NODE_LOWER, NODE_UPPER):
            node = self._leg_behind(event.ray_origin, event.ray_direction) or node
        self.picker.part_clicked(node, event.screen_pos)

    def _leg_behind(self, origin, direction) -> str | None:
        """The link (node name) a shell click's ray passes within :data:`LEG_PICK` of, the
        nearest along the ray; None if none."""
        scene = self.studio.scene
        legs = _pose(scene.robot) @ _pose(scene.legs)
        best: tuple[float, str] | None = None
        for frame, rods in zip(scene.leg_frames, scene.links, strict=False):
            T = legs @ _pose(frame)
            for rod in rods:
                if not rod.handle.visible:
                    continue
                R = _pose(rod.handle)
                a = (T @ R @ np.array([0.0, 0.0, 0.0, 1.0]))[:3]
                b = (T @ R @ np.array([0.0, 0.0, float(rod.handle.scale[2]), 1.0]))[:3]
                dist, t = ray_segment_distance(origin, direction, a, b)
                if dist <= LEG_PICK and (best is None or t < best[0]):
                    best = (t, rod.handle.name)
        return None if best is None else best[1]
