"""The design's drive-sizing set-up (``DriveSetup``) and ``design_drive_torques``."""

import math

import pytest
from pydantic import ValidationError

from app.core.tracked.design import DriveSetup, TrackedDesign, design_drive_torques
from app.core.tracked.servos import SERVOS


def test_defaults_are_the_documented_assumptions():
    setup = DriveSetup()
    assert setup.load_case == "lift_track"
    assert setup.payload is None
    assert setup.rated_fraction == 0.5
    assert setup.servo in SERVOS


def test_a_design_without_drives_loads_with_the_defaults():
    doc = TrackedDesign().model_dump(mode="json")
    del doc["drives"]
    assert TrackedDesign.model_validate(doc).drives == DriveSetup()


@pytest.mark.parametrize(
    "field, value",
    [("servo", "no_such_servo"), ("rated_fraction", 0.0), ("payload", -1.0), ("load_case", "x")],
)
def test_bad_values_name_the_field(field, value):
    with pytest.raises(ValidationError) as err:
        DriveSetup(**{field: value})
    assert field in str(err.value)


def test_margins_follow_the_rated_fraction_by_hand():
    # margin = 1 - peak / (fraction * stall): halving the fraction halves the rated torque.
    half = TrackedDesign(drives={"rated_fraction": 0.5})
    quarter = TrackedDesign(drives={"rated_fraction": 0.25})
    a, b = design_drive_torques(half), design_drive_torques(quarter)
    stall = SERVOS[half.drives.servo].stall_torque
    for ra, rb in zip(a.ratings, b.ratings, strict=True):
        assert math.isclose(ra.rated_torque, 0.5 * stall)
        assert math.isclose(1 - ra.margin, 0.5 * (1 - rb.margin), abs_tol=1e-12)


def test_payload_is_ignored_by_lift_track_and_used_by_vertical_press():
    lift = design_drive_torques(TrackedDesign(drives={"payload": 80.0}))
    assert lift.payload is None
    light = design_drive_torques(
        TrackedDesign(drives={"load_case": "vertical_press", "payload": 10.0})
    )
    heavy = design_drive_torques(
        TrackedDesign(drives={"load_case": "vertical_press", "payload": 80.0})
    )
    assert heavy.payload == 80.0
    # the ring drives hold the payload's moment about the body axis: more payload, more torque
    assert abs(heavy.torque[0]) > abs(light.torque[0])
