"""The rolling studio's flag for legs that pass through a half-shell, for one session.

The core finds the links inside a half-shell's wall (:mod:`app.core.rolling.shell_check`);
this shows it in words above the tabs (red), in a label at the point where the first such
link enters the wall, and in colour: the links of those legs turn red
(:meth:`RollingScene.set_leg_clashes`). Shown for the design pose (Design tab edits) and for
every frame of a gait; a rolling run (closed: every joint inside R2, legs turned about the
centre) never has one.
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from typing import Any

import numpy as np

from app.core.rolling.design import RollingDesign
from app.core.rolling.shell_check import HALVES, ShellCrossing, pose_crossings

NODE_FLAG_LABEL = "/robot/shell_flag"
FLAG_COLOR = "#d01010"


def crossing_text(crossings: Sequence[ShellCrossing], when: str) -> str:
    """The crossings in words, one sentence per half-shell: "front-right (leg 2) passes
    through the lower half-shell (link 2, 6.4 mm in the wall) at t = 1.20 s", or for several
    legs "front-left (leg 1, link 2: 6.4 mm), … and rear-right (leg 4, link 2: 3.5 mm) pass
    through the lower half-shell at the design pose"."""
    sentences = []
    for half in HALVES:
        here = [c for c in crossings if c.half == half]
        if len(here) == 1:
            sentences.append(f"{here[0].words()} {when}")
        elif here:
            parts = [
                f"{c.name} (leg {c.leg + 1}, link {c.link}: {c.inside * 1e3:.1f} mm)" for c in here
            ]
            legs = ", ".join(parts[:-1]) + " and " + parts[-1]
            sentences.append(f"{legs} pass through {HALVES[half]} {when}")
    return "; ".join(sentences)


class ShellFlag:
    """The flag's widget (above the tabs) and scene label of one client."""

    def __init__(self, gui: Any, scene: Any, after_order: float) -> None:
        self.html = gui.add_html("", order=after_order + 0.25, visible=False)
        self.label = scene.add_label(
            NODE_FLAG_LABEL, "", font_screen_scale=0.9, anchor="top-right", visible=False
        )
        self.text = ""  # what the flag says now (tests and the browser read it)

    def show(self, text: str, entry: np.ndarray | None, label: str = "") -> None:
        """Show ``text`` (empty: hide the flag) and the label at ``entry`` (robot frame)."""
        self.text = text
        self.html.content = (
            f'<div style="color:{FLAG_COLOR};font-size:0.85em">⚠ {html.escape(text)}</div>'
            if text
            else ""
        )
        self.html.visible = bool(text)
        self.label.visible = bool(text) and entry is not None
        if text and entry is not None:
            self.label.text = label
            self.label.position = tuple(float(v) for v in entry)

    def show_pose(self, design: RollingDesign, scene: Any) -> list[ShellCrossing]:
        """The design pose: the core's crossings in words, a label, the legs coloured."""
        crossings = pose_crossings(design)
        scene.set_leg_clashes(_flags(crossings, len(scene.links)))
        first = crossings[0] if crossings else None
        self.show(
            crossing_text(crossings, "at the design pose"),
            None if first is None else np.asarray(first.entry),
            "" if first is None else f"⚠ {first.name} through {_half_words(first)}",
        )
        return crossings

    def show_gait_frame(self, design: RollingDesign, scene: Any, joints, open_angle, t) -> None:
        """A gait frame: the core's crossings of the pose drawn at ``t`` (``joints (4, 3, 3)``
        relative to the shell centre, the lid at ``open_angle``), in words and colour."""
        crossings = pose_crossings(design, joints, open_angle)
        scene.set_leg_clashes(_flags(crossings, len(scene.links)))
        first = crossings[0] if crossings else None
        self.show(
            crossing_text(crossings, f"at t = {t:.2f} s"),
            None if first is None else np.asarray(first.entry),
            "" if first is None else f"⚠ {first.name} through {_half_words(first)}",
        )

    def clear(self, scene: Any) -> None:
        scene.set_leg_clashes(())
        self.show("", None)


def _flags(crossings: Sequence[ShellCrossing], n: int) -> tuple[bool, ...]:
    legs = {c.leg for c in crossings}
    return tuple(i in legs for i in range(n))


def _half_words(c: ShellCrossing) -> str:
    return "the lower half-shell" if c.half == "lower" else "the lid"
