"""run_rolling and run_gait: the one call behind every rolling run (API, studio, CLI)."""

from __future__ import annotations

import math

import pytest

from app.core.errors import FieldError
from app.core.rolling.design import RUN_DEFAULTS, GaitSetup, RunSetup, get_preset
from app.core.rolling.runs import GaitRun, RollingRun, run_gait, run_rolling

SQR = get_preset("sqr-default")


def test_an_omitted_duration_and_step_are_the_kinds():
    for kind, d in RUN_DEFAULTS.items():
        run = RollingRun(kind=kind)
        assert (run.t_end, run.dt) == (d.t_end, d.dt)
    assert RollingRun(kind="square", t_end=3.0).t_end == 3.0
    assert RollingRun().t_end == RunSetup().t_end  # the stored set-up's default


def test_a_constant_run_rolls_at_omega_r1():
    traj = run_rolling(SQR, RunSetup(kind="constant", omega=2.0, t_end=30.0))
    # steady rolling without slip: v = ω R1 once the motors are at speed
    assert traj.speed[-1] == pytest.approx(2.0 * SQR.shell.R1, rel=0.02)


def test_errors_are_at_the_setups_fields():
    with pytest.raises(FieldError) as info:
        run_rolling(SQR, RunSetup(kind="functions", functions=("1", "1", "IF(", "1"), t_end=1))
    assert info.value.loc[:2] == ("functions", 2)
    with pytest.raises(FieldError) as info:
        run_rolling(SQR, RunSetup(kind="constant", t_end=600), timeout_s=1e-4)
    assert info.value.loc == ("t_end",) and info.value.type == "timeout"


def test_an_open_design_runs_closed():
    open_sqr = SQR.model_copy(update={"state": "open"})
    a = run_rolling(open_sqr, RunSetup(t_end=1.0))
    b = run_rolling(SQR.closed(), RunSetup(t_end=1.0))
    assert list(a.x) == list(b.x)


def test_the_circle_ramp_defaults_to_a_quarter_of_the_run_at_most_a_second():
    slow = run_rolling(SQR, RollingRun(kind="circle", t_end=2.0, lam=math.radians(12.1)))
    step = run_rolling(
        SQR, RollingRun(kind="circle", t_end=2.0, lam=math.radians(12.1), t_ramp=0.5)
    )
    assert slow.summary["lam"] == step.summary["lam"]
    assert list(slow.x) == list(step.x)  # min(1 s, 2 s / 4) = 0.5 s


def test_a_gait_is_its_setup():
    g = run_gait(SQR, GaitSetup(cycles=1))
    assert g.params["stride"] == GaitSetup().stride
    assert g.min_margin == run_gait(SQR, GaitRun(cycles=1)).min_margin
    with pytest.raises(ValueError, match="stride"):
        GaitRun(stride=2.0)
