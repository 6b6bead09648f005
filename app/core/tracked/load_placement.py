"""Where on the track the payload / wall force acts, and what it does to the arm drives.

The paper reports positioning-drive torques up to 3.6 N·m for the arm drives and 2 N·m for
the body (ring) drives (section 5) from multibody simulations whose geometry it does not give.
The load cases of :mod:`.drives` put the press force at the running-surface centre; in the
studio's mechanism that point lies straight below the track's pivot axis Q, so the normal
force passes through the arm drive's axis and the arm drive carries nothing.  This module
moves that force (and the friction share of ``vertical_press``) over the running surface:

* ``centre`` — the running-surface centre (the load cases' default);
* ``front_end`` / ``rear_end`` — the end of the flat running surface (± half the length
  between the roller axes): the track's end on a bump or an elbow's inner corner;
* ``distributed`` — the same total force spread evenly along the running length (9 points);
* ``outer_edge`` / ``inner_edge`` — the edge of the running surface farther from / nearer to
  the body axis: how a flat track touches a round wall (``docs/mechanism.md``, conflict A).

All joint axes of the studio's mechanism are parallel to the body axis, so moving a force
*along* the track (x) changes no drive torque: it only adds moments about axes the bearings
carry.  Moving it *across* the track (the edges) gives the arm drive the moment
``P · w/2`` about Q and changes the ring drives' lever arms.
:func:`.placement_study.placement_study` computes every placement with the core's
virtual-work holding torques and reports which gives the largest arm-drive torque, beside the
paper's figures.  This module knows no drive: :mod:`.drives` applies :func:`place_loads`.
"""

from __future__ import annotations

from typing import Literal, TypeVar

import numpy as np
from pydantic import BaseModel

from .mechanism import Joints, Mechanism, link_transforms

__all__ = ["PLACEMENTS", "Placement", "place_loads"]

L = TypeVar("L", bound=BaseModel)  # the drives' Loads (gravity and track forces)

Placement = Literal["centre", "front_end", "rear_end", "distributed", "outer_edge", "inner_edge"]

PLACEMENTS: dict[str, str] = {
    "centre": "running-surface centre (below the pivot axis)",
    "front_end": "front end of the running surface",
    "rear_end": "rear end of the running surface",
    "distributed": "spread evenly along the running length",
    "outer_edge": "running-surface edge farther from the body axis",
    "inner_edge": "running-surface edge nearer to the body axis",
}
_SPREAD = 9  # point loads of the distributed placement


def _points(mech: Mechanism, joints: Joints, side: str, placement: str) -> list[tuple]:
    """Points of application (track frame) of one track's force for ``placement``."""
    h = mech.pivot_height
    half = (mech.track_length - 2 * mech.roller_radius) / 2  # flat belt between the rollers
    if placement == "centre":
        return [(0.0, 0.0, -h)]
    if placement in ("front_end", "rear_end"):
        return [((half if placement == "front_end" else -half), 0.0, -h)]
    if placement == "distributed":
        return [(float(x), 0.0, -h) for x in np.linspace(-half, half, _SPREAD)]
    T = link_transforms(mech, joints)[f"{side}_track"]
    w = mech.track_width / 2
    radial = [float(np.hypot(*(T @ np.array([0.0, y, -h, 1.0]))[1:3])) for y in (-w, w)]
    outer = w if radial[1] >= radial[0] else -w
    return [(0.0, outer if placement == "outer_edge" else -outer, -h)]


def place_loads(loads: L, mech: Mechanism, joints: Joints, placement: str = "centre") -> L:
    """``loads`` with every track force moved to ``placement`` (split evenly over its
    points for ``distributed``)."""
    if placement not in PLACEMENTS:
        raise ValueError(f"placement: {placement!r} is not one of {', '.join(PLACEMENTS)}")
    if placement == "centre":
        return loads
    forces = []
    for f in loads.track_forces:
        pts = _points(mech, joints, f.side, placement)
        share = tuple(c / len(pts) for c in f.force)
        forces += [f.model_copy(update={"force": share, "point": p}) for p in pts]
    return loads.model_copy(update={"track_forces": tuple(forces)})
