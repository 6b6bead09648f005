"""The remembered fit report is the fit check's report, per configuration."""

import pytest

from app.core.tracked.fit import check_fit
from app.core.tracked.fit_cache import fit_report
from app.core.tracked.mechanism import Joints, Mechanism
from app.core.tracked.pipes import Pipe
from app.core.tracked.reports import FitReport

M = Mechanism()


def test_a_repeated_configuration_is_answered_from_memory():
    pipe = Pipe(diameter=0.23)
    first = fit_report(M, Joints(), pipe, None)
    again = fit_report(Mechanism(), Joints(), Pipe(diameter=0.23), None)  # equal, new objects
    assert again is first
    assert first == FitReport.model_validate(check_fit(M, Joints(), pipe))


def test_each_input_is_part_of_the_key():
    pipe = Pipe(diameter=0.23)
    base = fit_report(M, Joints(), pipe, None)
    cases = [
        (M, Joints(), Pipe(diameter=0.2), None),
        (M, Joints(left_arm=0.2), pipe, None),
        (Mechanism(body_radius=0.045), Joints(), pipe, None),
        (M, Joints(), pipe, "pressing"),
    ]
    for mech, joints, p, mode in cases:
        got = fit_report(mech, joints, p, mode)
        assert got is not base
        assert got == FitReport.model_validate(check_fit(mech, joints, p, mode=mode))
    assert fit_report(*cases[3]).mode == "pressing" and base.mode == "resting"


def test_errors_are_raised_every_time():
    vertical = Pipe(diameter=0.25, orientation="vertical")
    for _ in range(2):
        with pytest.raises(ValueError, match="vertical"):
            fit_report(M, Joints(), vertical, "resting")
