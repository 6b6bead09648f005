"""run_simulation: the one call behind every tracked run (API, viewer, CLI, sweeps)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.core.config import Settings, run_limits
from app.core.errors import FieldError
from app.core.tracked.design import SimulationSetup, TrackedDesign
from app.core.tracked.simulation_run import run_simulation, setup_drive


def _design(**setup) -> TrackedDesign:
    return TrackedDesign(simulation=SimulationSetup(**setup))


def test_hold_on_the_plane_of_an_overridden_slope_holds_with_the_closed_form_torque():
    run = run_simulation(_design(mode="hold", t_end=0.5, dt=0.1, gamma=0.3), in_pipe=False)
    p = TrackedDesign().params
    # eq. 4.20 at rest, printed slope form: M = ½ ((G − F_w) sin γ + P_u) r (1 − s)
    M = 0.5 * ((p.G - p.F_w) * math.sin(0.3) + p.P_u) * p.r * (1 - p.s1)
    np.testing.assert_allclose(run.result.M_n1, M, rtol=1e-12)
    assert (run.gamma, run.gamma_source, run.pipe_run) == (0.3, "override", None)
    report = run.report().model_dump(exclude_none=True)
    assert "contacts" not in report and "clearance" not in run.columns()


def test_in_the_pipe_the_slope_is_the_axis_and_the_wall_is_checked():
    run = run_simulation(_design(torques=(0.1, 0.1), t_end=0.2, dt=0.1))
    assert (run.gamma, run.gamma_source) == (0.0, "pipe")
    data = run.report().model_dump()
    assert data["verdict"].startswith("No wall contact") and data["contacts"] == []
    assert len(run.columns()["clearance"]) == len(data["t"]) == 3


@pytest.mark.parametrize(
    ("setup", "loc", "kind"),
    [
        ({"torques": (0.1, "sin(time")}, ("torques", 1), "motion_syntax"),
        ({"torques": ("1/(time-time)", 0.1)}, ("torques",), "motion_domain"),
        ({"torques": (1e308, 0.0), "t_end": 1.0}, ("torques",), "diverged"),
    ],
)
def test_errors_name_the_setup_field(setup, loc, kind):
    with pytest.raises(FieldError) as info:
        run_simulation(_design(**setup))
    assert info.value.loc[: len(loc)] == loc
    assert info.value.type == kind


def test_a_run_over_its_budget_is_a_timeout_at_t_end():
    with pytest.raises(FieldError) as info:
        run_simulation(
            _design(torques=("0.2*sin(50*time)", 0.2), t_end=3000, dt=1.0), timeout_s=1e-4
        )
    assert info.value.loc == ("t_end",) and info.value.type == "timeout"


def test_the_limits_default_to_the_settings():
    s = Settings()
    assert run_limits(None, None) == (s.max_samples, s.simulation_timeout_s)
    assert run_limits(10, 0) == (10, None)  # a budget of 0 is none


def test_profile_mode_needs_a_profile_and_runs_its_own_duration():
    with pytest.raises(FieldError) as info:
        setup_drive(SimulationSetup.model_construct(mode="profile", profile=None))
    assert info.value.loc == ("profile",)
    profile = {"kind": "straight", "distance": 0.1, "v_max": 0.1, "a_max": 0.2}
    run = run_simulation(_design(mode="profile", profile=profile, t_end=50, dt=0.05))
    assert run.result.t[-1] == pytest.approx(0.1 / 0.1 + 0.1 / 0.2)  # d/v + v/a, not t_end
