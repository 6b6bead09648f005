"""Default names of new designs, kept unique, and file names made from design names."""

from __future__ import annotations

from app.core.design_names import FILE_STEM_MAX, default_name, file_name, unique_name
from app.core.designs import NAME_MAX


def test_default_name_from_the_preset():
    assert default_name("sqr", "sqr-default") == "SQR default"
    assert default_name("cqr", "cqr-default") == "CQR default"
    assert default_name("sqr", "sqr-prototype") == "SQR prototype"
    assert default_name("tracked", "paper-section-8") == "Tracked paper section 8"


def test_unique_name_counts_up_past_the_names_taken_ignoring_case():
    assert unique_name("SQR default", []) == "SQR default"
    assert unique_name("SQR default", ["SQR defaulted"]) == "SQR default"
    assert unique_name("SQR default", ["sqr DEFAULT"]) == "SQR default (2)"
    taken = ["SQR default", "SQR default (2)", "SQR default (4)"]
    assert unique_name("SQR default", taken) == "SQR default (3)"


def test_unique_name_stays_a_valid_name():
    long = "x" * NAME_MAX
    name = unique_name(long, [long])
    assert len(name) == NAME_MAX and name.endswith(" (2)")


def test_file_name_is_safe_and_named_after_the_design():
    assert file_name("SQR default (2)", ".urdf") == "SQR-default-2.urdf"
    assert file_name("Röhre Ø200/…", ".csv") == "R-hre-200.csv"
    assert file_name("../../etc/passwd", ".glb") == "etc-passwd.glb"
    assert file_name("…", ".csv", fallback="tracked_robot") == "tracked_robot.csv"
    assert file_name("a" * 300, ".stl") == "a" * FILE_STEM_MAX + ".stl"


def test_result_file_names_carry_the_design_and_the_analysis():
    from app.core.design_names import result_file_name, result_stem

    assert result_stem("Line 4", "simulate") == "Line 4 - simulate"
    assert result_file_name("Line 4", "simulate", ".csv") == "Line-4-simulate.csv"
    # no design (or a blank name): the analysis' name alone
    assert result_file_name(None, "simulate", ".json") == "simulate.json"
    assert result_file_name("   ", "fit", ".csv") == "fit.csv"
    # a name of nothing but unsafe characters still keeps the analysis
    assert result_file_name("Ø / ü", "gait", ".csv") == "gait.csv"
