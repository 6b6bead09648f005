"""The arm and ring drives' holding torques with the track force at every placement of
:mod:`.load_placement`, beside the paper's section-5 figures (arm ≤ 3.6 N·m, ring ≤ 2 N·m)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .drives import LOAD_CASES, default_payload, holding_torques, load_case
from .load_placement import PLACEMENTS, place_loads
from .mechanism import JOINT_NAMES, Joints, Mechanism, check_joints
from .servos import PAPER_PEAKS

__all__ = ["PlacementRow", "PlacementStudy", "placement_study"]

_ARMS = [k for k, n in enumerate(JOINT_NAMES) if n.endswith("_arm")]
_RINGS = [k for k, n in enumerate(JOINT_NAMES) if n.endswith("_ring")]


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
