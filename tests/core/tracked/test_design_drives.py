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


@pytest.mark.parametrize("front, rear, arm", [(1.2, 0.3, 0.6), (1.4, 0.5, 0.9), (1.1, 0.2, 0.2)])
def test_track_spacing_by_the_five_bar_in_closed_form(front, rear, arm):
    """a = ρ sin μ + h sin τ per side (docs/mechanism.md: μ = (φ_f+φ_r)/2, Δ = (φ_f−φ_r)/2,
    ρ = r_p cos Δ + √(L_a² − r_p² sin² Δ), sin β = r_p sin Δ / L_a, τ = μ − β + θ; the
    running-surface centre is h = pivot_height out from Q along the normal u(τ))."""
    from app.core.tracked.design import track_spacing
    from app.core.tracked.mechanism import Joints, Mechanism

    mech = Mechanism()
    rp, la, h = mech.ring_pivot_radius, mech.arm_length, mech.pivot_height
    mu, delta = (front + rear) / 2, (front - rear) / 2
    rho = rp * math.cos(delta) + math.sqrt(la**2 - (rp * math.sin(delta)) ** 2)
    beta = math.asin(rp * math.sin(delta) / la)
    a = rho * math.sin(mu) + h * math.sin(mu - beta + arm)
    joints = Joints.symmetric(front, rear, arm)
    assert track_spacing(mech, joints) == pytest.approx(2 * a, rel=1e-12)
