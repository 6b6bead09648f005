"""Servo catalog, margins per drive, the limiting drive and the paper's peaks."""

import numpy as np
import pytest

from app.core.tracked.drives import drive_torques
from app.core.tracked.mechanism import JOINT_NAMES, Joints, Mechanism
from app.core.tracked.servos import (
    DEFAULT_SERVO,
    KGF_CM,
    PAPER_PEAKS,
    SERVOS,
    paper_comparison,
    rate_drives,
)


def test_the_papers_servo_is_in_the_catalog_with_voltage_and_source():
    hs = SERVOS["hitec_hs7950th"]
    assert DEFAULT_SERVO == "hitec_hs7950th"
    # Hitec datasheet (as recalled): 35 kg·cm at 7.4 V = 3.432 N·m; 68 g (docs/mechanism.md)
    assert hs.voltage == 7.4
    assert hs.stall_torque == pytest.approx(35 * 0.0980665, rel=1e-12)
    assert KGF_CM == pytest.approx(9.80665 / 100)
    assert hs.rated_torque == pytest.approx(0.5 * hs.stall_torque)
    assert hs.mass == 0.068
    assert "as recalled" in hs.source and "to be checked" in hs.source
    assert "assumption" in hs.rated_source
    assert SERVOS["hitec_hs7950th_6v"].stall_torque < hs.stall_torque  # lower voltage
    assert len(SERVOS) >= 4
    for s in SERVOS.values():
        assert 0 < s.rated_torque <= s.stall_torque and s.speed > 0 and s.source


def test_margin_ok_and_limiting_drive():
    rated = SERVOS[DEFAULT_SERVO].rated_torque
    peaks = np.array([0.5, -1.0, 0.0, 1.2, 0.2, 2.0]) * rated
    ratings = rate_drives(peaks)
    assert [r.name for r in ratings] == list(JOINT_NAMES)
    for r, p in zip(ratings, np.abs(peaks), strict=True):
        assert r.margin == pytest.approx(1 - p / rated)
        assert r.ok == (p <= rated)
        assert r.stall_ok == (p <= SERVOS[DEFAULT_SERVO].stall_torque)
    assert [r.ok for r in ratings] == [True, True, True, False, True, False]
    assert min(ratings, key=lambda r: r.margin).name == "right_arm"
    # a stronger servo on one drive only
    mixed = rate_drives(peaks, servos={"right_arm": "dynamixel_xh540_w270"})
    assert mixed[5].servo == "dynamixel_xh540_w270" and mixed[5].ok
    assert mixed[0].servo == DEFAULT_SERVO
    # rated as a fraction of stall
    full = rate_drives(peaks, rated_fraction=1.0)
    assert full[3].rated_torque == SERVOS[DEFAULT_SERVO].stall_torque and full[3].ok


def test_bad_servo_names():
    with pytest.raises(ValueError, match="servo: unknown"):
        rate_drives(np.zeros(6), "hitec_hs0000")
    with pytest.raises(ValueError, match="servos: 'left_leg'"):
        rate_drives(np.zeros(6), servos={"left_leg": DEFAULT_SERVO})
    with pytest.raises(ValueError, match="rated_fraction"):
        rate_drives(np.zeros(6), rated_fraction=1.5)


def test_paper_peaks_beside_the_studios():
    assert PAPER_PEAKS["arm"] == 3.6 and PAPER_PEAKS["ring"] == 2.0
    peaks = np.array([1.0, 0.5, 0.1, 0.9, 1.5, 0.3])
    rows = {r["kind"]: r for r in paper_comparison(peaks, "lift_track")}
    assert rows["arm"]["studio_peak"] == pytest.approx(0.3)
    assert rows["ring"]["studio_peak"] == pytest.approx(1.5)
    assert rows["arm"]["paper_peak"] == 3.6 and rows["ring"]["paper_peak"] == 2.0
    assert "section 5" in rows["arm"]["note"]
    result = drive_torques(Mechanism(), Joints(), "vertical_press").to_dict()
    assert {r["kind"] for r in result["paper"]} == {"arm", "ring"}
    assert any("payload" in a for a in result["assumptions"])
