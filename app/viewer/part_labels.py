"""Names in the scene: click a part to see its name and its numbers; click it again, or
anywhere else, to clear them.

The words and numbers are the core's: a tracked part is named as the fit check names it
(``part_label``) with the check's own figures (its wall clearance from ``FitResult.parts``, its
smallest clearance and what it is against from ``FitResult.verdicts``, a track's running
surface from ``FitResult.tracks``) and the margin of the positioning drive that turns its link
(``DriveTorqueResult.ratings``); the viewer only writes them in mm and %. The rolling
studio's words are in :mod:`app.viewer.part_labels_rolling`.

One label at a time, a child of the picked part's scene node, so it moves with the part at
no cost; a click sends that label (and removes the previous one) and one panel line, nothing
else. viser 1.1.1 reports clicks, not hovers, on scene nodes: the browser outlines a clickable
part under the pointer (viser's own hover highlight), the name comes on a click.

A click on a part reaches the server twice: the part's own click and the scene's click (any
click in the 3D view, also on the background), both with the same screen position and in
either order once they run on viser's thread pool. :class:`ClickGesture` pairs them, so that a
click on a part picks it (or, picked already, clears it) and a click on the background clears.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

import viser

from app.core.tracked.fit import EPS, GAP_TOL, PART_NAMES, TREADS, FitResult, part_label
from app.viewer.markdown import md_escape

LABEL_SUFFIX = "name_label"  # the label node: <part node>/name_label
SAME_CLICK = 1e-6  # screen positions (0..1) of the two events of one click are equal


def _same(a: tuple[float, ...], b: tuple[float, ...]) -> bool:
    return len(a) == len(b) and all(abs(x - y) <= SAME_CLICK for x, y in zip(a, b, strict=True))


class ClickGesture:
    """Which part is picked, from the click events as they arrive (see the module docstring).

    Each click on a part brings a part event and a scene event at one screen position; a click
    on the background brings a scene event only. The first event of a click decides; the
    second, if it comes, completes it (a part event after its scene event still picks, or
    toggles, from the pick before the click)."""

    def __init__(self) -> None:
        self.picked: str | None = None
        self._open: tuple[str, tuple[float, ...], str | None] | None = None  # kind, pos, before

    def on_part(self, name: str, pos: tuple[float, ...]) -> str | None:
        if self._open is not None and self._open[0] == "scene" and _same(self._open[1], pos):
            before = self._open[2]
            self._open = None
        else:
            before = self.picked
            self._open = ("part", tuple(pos), before)
        self.picked = None if before == name else name
        return self.picked

    def on_scene(self, pos: tuple[float, ...]) -> str | None:
        if self._open is not None and self._open[0] == "part" and _same(self._open[1], pos):
            self._open = None  # the scene event of a part click: already decided
            return self.picked
        self._open = ("scene", tuple(pos), self.picked)
        self.picked = None
        return None

    def forget(self) -> None:
        self.picked = None
        self._open = None


@dataclass(frozen=True)
class PartText:
    """What a picked part shows: its name and a few facts, each a short phrase."""

    title: str
    facts: tuple[str, ...]

    def label(self) -> str:
        """The label in the scene: the name over the facts, one a line."""
        return "\n".join((self.title, *self.facts))

    def markdown(self) -> str:
        """The panel line (escaped: names and numbers only)."""
        facts = " · ".join(md_escape(f) for f in self.facts)
        return (
            f"**{md_escape(self.title)}** · {facts} <small>(click it again or elsewhere "
            "to clear)</small>"
        )


# -- tracked robot ------------------------------------------------------------------------


def mm(x: float) -> str:
    """A length in mm as the studio shows clearances (0.1 mm; 0.01 mm under 0.1 mm)."""
    return f"{x * 1e3:.1f} mm" if abs(x) >= 1e-4 else f"{x * 1e3:.2f} mm"


def clearance_words(clearance: float, against: str) -> str:
    """ "57.7 mm to the lower wall", or "overlaps the body by 0.6 mm" when it interferes
    (clearance < −EPS, the core's allowance)."""
    if not math.isfinite(clearance):
        return f"no clearance to {against}"
    if clearance < -EPS:
        if against == TREADS:
            return f"running surface {mm(-clearance)} beyond {against}"
        return f"overlaps {against} by {mm(-clearance)}"
    return f"{mm(max(clearance, 0.0))} to {against}"


def tracked_part_text(
    part: str,
    link: str,
    fit: FitResult,
    margins: Any = None,
    driven: Mapping[str, str] | None = None,
) -> PartText | None:
    """The name and figures of drawn part ``part`` (of link ``link``) from the fit check
    ``fit`` and, if given, the drive margins ``margins`` (``DriveTorqueResult``) of the drives
    ``driven`` (drive → link it turns). Parts the check does not list (the track rollers) show
    their link's figures. None for a part the check does not know."""
    checked = part if part in PART_NAMES else link
    wall = {p.name: p.clearance for p in fit.parts}
    verdict = next((v for v in fit.verdicts if v.name == checked), None)
    if checked not in wall or verdict is None:
        return None
    title = part_label(part) + ("" if checked == part else f" (on the {part_label(checked)})")
    facts: list[str] = []
    track = next((t for t in fit.tracks if checked == f"{t.side}_track"), None)
    if track is not None:  # its running surface first: the check measures it by its gap
        facts.append(_running_surface(track))
    against = verdict.against if verdict.against.endswith(" wall") else "the wall"
    words = clearance_words(wall[checked], against)
    facts.append(words if track is None else "the rest of it: " + words)
    if against != verdict.against:  # the closest is another part or the treads' allowance
        facts.append("closest: " + clearance_words(verdict.clearance, verdict.against))
    if margins is not None and driven:
        ratings = getattr(margins, "ratings", None) or []
        for rating, torque in zip(ratings, margins.torque, strict=False):
            if driven.get(rating.name) != checked:
                continue
            drive = part_label(rating.name) + " drive"
            if rating.margin >= 0:
                margin = f"margin {rating.margin:.0%}"
            else:
                margin = f"{-rating.margin:.0%} over its rated torque"
            facts.append(
                f"{drive}: {margin} ({abs(float(torque)):.2f} of {rating.rated_torque:.2f} N·m)"
            )
    return PartText(title, tuple(facts))


def with_elbow(text: PartText, part: str, link: str, elbow: Any) -> PartText:
    """``text`` of a part while the elbow is shown (``elbow``: the core's ``ElbowResult``):
    its figures are the straight pipe's, so say where the elbow's worst clearance is."""
    worst = elbow.where.get("part")
    if not worst:
        return text
    if worst in (part, link):
        fact = f"in the elbow: the worst part, {mm(elbow.worst_clearance)} at its worst"
    else:
        fact = f"in the elbow: the worst part is the {part_label(worst)}"
    return PartText(text.title, (*text.facts, fact))


def _running_surface(track: Any) -> str:
    """A track's running surface on its wall (the check's ``TrackContact``): on it, off it by
    its gap, or tilted from it (in contact within the gap but not flat)."""
    if track.in_contact:
        return f"running surface on the {track.wall} wall (gap {mm(track.gap)})"
    if track.gap > GAP_TOL:
        return f"running surface {mm(track.gap)} off the {track.wall} wall"
    if track.gap < -GAP_TOL:
        return f"running surface {mm(-track.gap)} beyond the {track.wall} wall"
    tilt = math.degrees(abs(track.angle_error))
    return f"running surface tilted {tilt:.1f}° from the {track.wall} wall"


# -- the picked part of one scene ---------------------------------------------------------


class PartPicker:
    """The picked part of one client's scene, its label and its panel line.

    ``text_of(name)`` gives the words of a part (None: it cannot be named now, e.g. no check
    yet), ``node_of(name)`` its scene node; ``show_line(markdown)`` writes the panel line ("" to
    clear it); ``flush()`` sends what a click changed at once; ``anchor`` is the label's
    corner at the part (viser's anchors)."""

    def __init__(
        self,
        scene: viser.SceneApi,
        text_of: Callable[[str], PartText | None],
        node_of: Callable[[str], str],
        show_line: Callable[[str], None] | None = None,
        flush: Callable[[], None] | None = None,
        anchor: Literal["bottom-left", "bottom-right"] = "bottom-left",
    ) -> None:
        self._scene = scene
        self._text_of = text_of
        self._node_of = node_of
        self._show_line = show_line or (lambda _text: None)
        self._flush = flush or (lambda: None)  # send a click's answer now, not in 1/60 s
        self._anchor = anchor  # where the label's corner sits at the part's origin
        self.gesture = ClickGesture()
        self.label: viser.LabelHandle | None = None
        self.text: PartText | None = None
        self._labelled: str | None = None  # the part the label hangs from
        self.labels_sent = 0  # labels added (tests: a click adds one label, nothing else)

    @property
    def picked(self) -> str | None:
        return self.gesture.picked

    def part_clicked(self, name: str, screen_pos: tuple[float, ...]) -> None:
        self._show(self.gesture.on_part(name, tuple(screen_pos)))
        self._flush()

    def scene_clicked(self, screen_pos: tuple[float, ...]) -> None:
        before = self.picked
        self._show(self.gesture.on_scene(tuple(screen_pos)))
        if before != self.picked:
            self._flush()

    def refresh(self, *, rebuilt: bool = False) -> None:
        """The figures changed (a new check): write the picked part's anew; ``rebuilt``: the
        part meshes were replaced, and the label with them."""
        if rebuilt:
            self.label = None
            self._labelled = None
        if self.picked is not None:
            self._show(self.picked)

    def clear(self) -> None:
        self.gesture.forget()
        self._show(None)

    def _show(self, name: str | None) -> None:
        text = self._text_of(name) if name is not None else None
        if text is None:
            if name is not None:
                self.gesture.forget()
            self._remove_label()
            if self.text is not None:
                self._show_line("")
            self.text = None
            return
        if self.label is None or self._labelled != name:
            self._remove_label()
            self.label = self._scene.add_label(
                f"{self._node_of(name)}/{LABEL_SUFFIX}",
                text.label(),
                font_screen_scale=1.0,
                anchor=self._anchor,
                depth_test=False,
            )
            self._labelled = name
            self.labels_sent += 1
        elif text != self.text:
            self.label.text = text.label()
        if text != self.text:
            self._show_line(text.markdown())
        self.text = text

    def _remove_label(self) -> None:
        if self.label is not None:
            self.label.remove()
        self.label = None
        self._labelled = None
