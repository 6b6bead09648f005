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
``P · w/2`` about Q and changes the ring drives' lever arms.  :func:`placement_study` computes
every placement with the core's virtual-work holding torques (:func:`.drives.holding_torques`)
and reports which gives the largest arm-drive torque, beside the paper's figures.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from .drives import LOAD_CASES, Loads, TrackForce, default_payload, holding_torques, load_case
from .mechanism import JOINT_NAMES, Joints, Mechanism, check_joints, link_transforms
from .servos import PAPER_PEAKS

__all__ = [
    "PLACEMENTS",
    "Placement",
    "PlacementRow",
    "PlacementStudy",
    "place_loads",
    "placement_study",
]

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
_ARMS = [k for k, n in enumerate(JOINT_NAMES) if n.endswith("_arm")]
_RINGS = [k for k, n in enumerate(JOINT_NAMES) if n.endswith("_ring")]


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


def place_loads(loads: Loads, mech: Mechanism, joints: Joints, placement: str = "centre") -> Loads:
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
        forces += [TrackForce(side=f.side, force=share, point=p, frame=f.frame) for p in pts]
    return loads.model_copy(update={"track_forces": tuple(forces)})


@dataclass(frozen=True)
class PlacementRow:
    placement: str
    description: str
    arm: float  # largest |τ| of the two arm drives (N·m)
    ring: float  # largest |τ| of the four ring drives (N·m)
    torques: dict[str, float]


@dataclass(frozen=True)
class PlacementStudy:
    load_case: str
    payload: float | None
    rows: list[PlacementRow]
    worst_arm: str  # the placement with the largest arm-drive torque
    paper_arm: float
    paper_ring: float

    def text(self) -> str:
        """The comparison with the paper in words."""
        w = next(r for r in self.rows if r.placement == self.worst_arm)
        return (
            f"worst arm-drive load: {PLACEMENTS[w.placement]}, {w.arm:.3f} N·m "
            f"(paper ≤ {self.paper_arm:g} N·m); ring drives up to {w.ring:.3f} N·m there "
            f"(paper ≤ {self.paper_ring:g} N·m); along the track the force changes no drive "
            "torque (all joint axes are parallel to the body axis)"
            + (
                f"; the paper's {self.paper_arm:g} N·m at an edge needs "
                f"{self.paper_arm / (w.arm / self.payload):.4g} N per track"
                if self.payload and w.arm > 1e-12
                else ""
            )
        )


def placement_study(
    mech: Mechanism, joints: Joints, load_case_name: str, payload: float | None = None
) -> PlacementStudy:
    """Holding torques of ``load_case_name`` with its track forces at every placement."""
    if load_case_name not in LOAD_CASES:
        raise ValueError(f"load_case: {load_case_name!r} is not one of {', '.join(LOAD_CASES)}")
    check_joints(mech, joints)
    pressing = load_case_name in ("vertical_press", "axial_gravity")
    pay = payload if pressing else None
    base = load_case(load_case_name, mech, pay)
    if pressing and pay is None:
        pay = default_payload(mech)
    q = joints.as_array()
    rows = []
    for name, words in PLACEMENTS.items():
        tau = holding_torques(mech, q, place_loads(base, mech, joints, name))
        rows.append(
            PlacementRow(
                placement=name,
                description=words,
                arm=float(np.max(np.abs(tau[_ARMS]))),
                ring=float(np.max(np.abs(tau[_RINGS]))),
                torques={n: float(v) for n, v in zip(JOINT_NAMES, tau, strict=True)},
            )
        )
    worst = max(rows, key=lambda r: (round(r.arm, 9), r.ring)).placement
    return PlacementStudy(
        load_case=load_case_name,
        payload=pay,
        rows=rows,
        worst_arm=worst,
        paper_arm=float(PAPER_PEAKS["arm"]),
        paper_ring=float(PAPER_PEAKS["ring"]),
    )
