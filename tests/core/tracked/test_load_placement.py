"""Where the track force acts and the arm drives: along the track nothing changes (all joint
axes are parallel to the body axis), at an edge the arm drive holds P·w/2."""

from __future__ import annotations

import typing

import numpy as np
import pytest

from app.core.tracked.design import DriveSetup, TrackedDesign, design_drive_torques
from app.core.tracked.drives import default_payload
from app.core.tracked.load_placement import PLACEMENTS, Placement
from app.core.tracked.mechanism import JOINT_NAMES, Joints, Mechanism
from app.core.tracked.placement_study import placement_study

MECH = Mechanism()
ARMS = [JOINT_NAMES.index(n) for n in ("left_arm", "right_arm")]


def test_placements_are_declared_once():
    assert tuple(PLACEMENTS) == typing.get_args(Placement)
    assert typing.get_args(DriveSetup.model_fields["placement"].annotation) == typing.get_args(
        Placement
    )


@pytest.mark.parametrize("case", ["vertical_press", "axial_gravity"])
def test_along_the_track_nothing_changes_at_an_edge_the_arm_holds_p_w_half(case):
    study = placement_study(MECH, Joints(), case)
    rows = {r.placement: r for r in study.rows}
    centre = np.array(list(rows["centre"].torques.values()))
    for name in ("front_end", "rear_end", "distributed"):
        np.testing.assert_allclose(list(rows[name].torques.values()), centre, atol=1e-12)
    assert rows["centre"].arm == pytest.approx(0.0, abs=1e-12)
    P = default_payload(MECH)
    for name in ("outer_edge", "inner_edge"):
        assert rows[name].arm == pytest.approx(P * MECH.track_width / 2, rel=1e-9)
    assert study.worst_arm in ("outer_edge", "inner_edge")
    assert "3.6" in study.text() and "N per track" in study.text()
    # the paper's 3.6 N·m at an edge: P = 3.6 / (w/2) = 144 N per track
    assert f"{3.6 / (MECH.track_width / 2):.4g} N per track" in study.text()


def test_lift_track_has_no_track_force_to_move():
    study = placement_study(MECH, Joints(), "lift_track")
    rings = {r.ring for r in study.rows}
    assert len({round(v, 12) for v in rings}) == 1 and all(r.arm < 1e-12 for r in study.rows)


def test_the_design_drive_setup_places_the_force():
    design = TrackedDesign(
        drives=DriveSetup(load_case="vertical_press", payload=100.0, placement="outer_edge")
    )
    tau = design_drive_torques(design).torque
    assert np.abs(tau[ARMS]) == pytest.approx([100.0 * MECH.track_width / 2] * 2, rel=1e-9)
    centre = design.model_copy(
        update={"drives": design.drives.model_copy(update={"placement": "centre"})}
    )
    assert np.max(np.abs(design_drive_torques(centre).torque[ARMS])) < 1e-12
