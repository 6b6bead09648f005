"""A design's 3D scene as one binary glTF file, whatever its family.

The tracked robot is drawn at its stored joints, placed in its pipe as the fit check places
it, with the pipe (:func:`app.core.tracked.export.robot_glb`); a rolling quadruped in its
shell frame at rest (:func:`app.core.rolling.meshes.scene_glb`).  Both are the meshes the
studio's viewer and exports use.
"""

from __future__ import annotations

from .designs import Design

__all__ = ["SCENE_CONTENTS", "design_scene_glb"]

_ROLLING_SCENE = "the shell halves, the legs and their mass centre"
SCENE_CONTENTS: dict[str, str] = {
    "tracked": "the robot at its joints in its pipe",
    "sqr": _ROLLING_SCENE,
    "cqr": _ROLLING_SCENE,
}
"""What a family's scene file holds, for people (the studio's download tooltip)."""


def design_scene_glb(design: Design) -> bytes:
    """The design's scene as GLB (z up, metres), one node per part."""
    if design.family == "tracked":
        from .tracked.export import robot_glb

        t = design.tracked
        return robot_glb(t.mechanism, t.joints, t.pipe)
    from .rolling.meshes import scene_glb

    return scene_glb(design.rolling)
