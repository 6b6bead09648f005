"""Design model of the rolling quadrupeds: schema, validation, kinematics, presets."""

import math

import numpy as np
import pytest
from pydantic import ValidationError

from app.core.rolling.design import (
    DEFAULT_PRESET,
    PRESET_DESCRIPTIONS,
    PRESETS,
    AnalysisSetup,
    GaitSetup,
    Leg,
    LegMass,
    RollingDesign,
    RollingSetup,
    RunSetup,
    Shell,
    get_preset,
    leg_joint_positions,
)

ALLOWED_UNITS = {"m", "kg", "rad"}


def _errors(exc: ValidationError) -> str:
    return " | ".join(f"{'.'.join(map(str, e['loc']))}: {e['msg']}" for e in exc.errors())


@pytest.mark.parametrize("model", [Shell, Leg, LegMass])
def test_every_field_documented_with_symbol_and_unit(model):
    schema = model.model_json_schema()
    for name, prop in schema["properties"].items():
        if name == "name":
            continue
        assert prop.get("description"), name
        assert prop.get("symbol"), name
        assert prop.get("unit") in ALLOWED_UNITS, name


def test_design_schema_forbids_extra_fields():
    with pytest.raises(ValidationError) as e:
        RollingDesign.model_validate({"family": "sqr", "colour": "red"})
    assert "colour" in _errors(e.value)
    with pytest.raises(ValidationError):
        Shell(R1=0.1, R2=0.05, thickness=1)


def test_defaults_are_the_default_preset():
    assert RollingDesign() == PRESETS[DEFAULT_PRESET]
    d = RollingDesign()
    assert d.family == "sqr" and d.state == "closed"
    assert [leg.name for leg in d.legs] == ["front-left", "front-right", "rear-left", "rear-right"]
    assert (
        set(PRESETS) == set(PRESET_DESCRIPTIONS) >= {"sqr-default", "sqr-prototype", "cqr-default"}
    )


def test_get_preset_returns_a_copy_and_names_unknown():
    a = get_preset("sqr-prototype")
    a.shell.M_ball = 9.0
    assert PRESETS["sqr-prototype"].shell.M_ball != 9.0
    with pytest.raises(KeyError, match="sqr-default"):
        get_preset("nope")


@pytest.mark.parametrize(
    ("data", "field"),
    [
        ({"shell": {"R1": 0.1, "R2": 0.1}}, "R2"),
        ({"shell": {"R1": 0.1, "R2": 0.2}}, "R2"),
        ({"shell": {"M_ball": -1.0}}, "M_ball"),
        ({"shell": {"R1": float("nan")}}, "R1"),
        ({"shell": {"R2": float("inf")}}, "R2"),
        ({"legs": [{"m1": -0.1}, {}, {}, {}]}, "m1"),
        ({"legs": [{"hip_angle": float("nan")}, {}, {}, {}]}, "hip_angle"),
        ({"legs": [{"hip": [0, float("nan"), 0]}, {}, {}, {}]}, "hip"),
        ({"legs": [{}, {}, {}]}, "legs"),
        ({"leg_masses": [{"mass": -1, "position": [0, 0, -0.05]}] + [{}] * 3}, "mass"),
        ({"leg_masses": [{"position": [0, 0, float("nan")]}] + [{}] * 3}, "position"),
    ],
)
def test_bad_input_names_the_field(data, field):
    with pytest.raises(ValidationError) as e:
        RollingDesign.model_validate(data)
    assert field in _errors(e.value)


def test_legs_outside_the_shell_when_closed_are_rejected():
    # a hip at 0.1 m with a 0.07 m link pointing forwards reaches 0.17 m > R2 = 0.117 m
    legs = [Leg(hip=(0.1, 0.0, 0.0), hip_angle=math.pi / 2), Leg(), Leg(), Leg()]
    with pytest.raises(ValidationError) as e:
        RollingDesign(legs=legs)
    msg = _errors(e.value)
    assert "legs[0]" in msg and "outside" in msg and "closed" in msg
    # the same legs are allowed in the open state (walking), but cannot be closed
    d = RollingDesign(legs=legs, state="open")
    with pytest.raises(ValidationError, match=r"legs\[0\]"):
        d.closed()
    with pytest.raises(ValidationError) as e:
        RollingDesign(leg_masses=[LegMass(position=(0.0, 0.0, -0.2))] + [LegMass()] * 3)
    assert "leg_masses[0].position" in _errors(e.value)


def test_cqr_inside_check_uses_radius_and_length():
    # (0, 0.09, -0.05) is 0.103 m from the centre (inside the sphere R2 = 0.117 m) and
    # within the cylinder radius, but beyond the cylinder's half length 0.08 m
    lm = [LegMass(position=(0.0, 0.09, -0.05))] + [LegMass()] * 3
    RollingDesign(family="sqr", leg_masses=lm)
    with pytest.raises(ValidationError, match="half length"):
        RollingDesign(family="cqr", shell=Shell(length=0.16), leg_masses=lm)
    # (0.1, 0.0, -0.05): 0.112 m from the axis — inside both
    RollingDesign(family="cqr", leg_masses=[LegMass(position=(0.1, 0.0, -0.05))] + [LegMass()] * 3)


def test_either_legs_or_leg_masses():
    d = RollingDesign(leg_masses=[LegMass()] * 4)
    assert d.legs is None
    with pytest.raises(ValidationError, match="legs, leg_masses"):
        RollingDesign(legs=[Leg()] * 4, leg_masses=[LegMass()] * 4)
    with pytest.raises(ValidationError, match="total leg mass"):
        RollingDesign(leg_masses=[LegMass(mass=0.0)] * 4)


def test_leg_kinematics_by_hand():
    # hip at the origin, q_h = 90° (link 1 forwards), straight knee: foot at (l1 + l2, 0, 0)
    hip, knee, foot = leg_joint_positions([0, 0, 0], 0.07, 0.06, math.pi / 2, 0.0)
    np.testing.assert_allclose(knee, [0.07, 0, 0], atol=1e-15)
    np.testing.assert_allclose(foot, [0.13, 0, 0], atol=1e-15)
    # q_h = 0 (hanging), knee folded (π): foot back up at l1 − l2 below the hip
    _, knee, foot = leg_joint_positions([0.01, 0.02, 0.03], 0.07, 0.06, 0.0, math.pi)
    np.testing.assert_allclose(knee, [0.01, 0.02, 0.03 - 0.07], atol=1e-15)
    np.testing.assert_allclose(foot, [0.01, 0.02, 0.03 - 0.01], atol=1e-15)
    # vectorized over angles
    q = np.linspace(-1, 1, 5)
    _, knee, _ = leg_joint_positions([0, 0, 0], 1.0, 1.0, q, 0.0)
    np.testing.assert_allclose(knee[:, 0], np.sin(q))
    np.testing.assert_allclose(knee[:, 2], -np.cos(q))


def test_closed_state_folds_the_second_link():
    d = RollingDesign()
    j_closed = d.joint_positions()
    j_open = d.opened().joint_positions()
    leg = d.legs[0]
    # closed: foot = hip + (l1 − l2) u1
    u1 = np.array([math.sin(leg.hip_angle), 0.0, -math.cos(leg.hip_angle)])
    np.testing.assert_allclose(j_closed[0, 2], np.array(leg.hip) + (leg.l1 - leg.l2) * u1)
    # open: knee at its own angle
    q2 = leg.hip_angle + leg.knee_angle
    u2 = np.array([math.sin(q2), 0.0, -math.cos(q2)])
    np.testing.assert_allclose(j_open[0, 2], np.array(leg.hip) + leg.l1 * u1 + leg.l2 * u2)
    np.testing.assert_allclose(j_open[:, :2], j_closed[:, :2])  # hips and knees unchanged


def test_default_legs_fit_inside_at_every_hip_angle():
    """The field descriptions promise that the folded default legs fit at any hip angle."""
    d = RollingDesign()
    for q in np.linspace(-math.pi, math.pi, 73):
        d.with_hip_angles(q)  # validates (raises if outside)
    p = get_preset("sqr-prototype")
    for q in np.linspace(-math.pi, math.pi, 73):
        p.with_hip_angles(q)


def test_prototype_is_four_pendulums_on_the_rolling_axis():
    p = get_preset("sqr-prototype")
    assert len(p.legs) == 4
    for leg in p.legs:
        assert leg.hip[0] == 0.0 and leg.hip[2] == 0.0  # on the y axis
        assert leg.l2 == 0.0 and leg.m2 == 0.0 and leg.m_knee == 0.0 and leg.m_end > 0


def test_shell_wall_default_matches_the_stated_material_mass():
    """Description: a 3 mm ABS sphere of R1 = 0.12 m weighs 0.56 kg at 1050 kg/m³."""
    s = Shell()
    mass = 1050 * 4 / 3 * math.pi * (s.R1**3 - s.R2**3)
    assert mass == pytest.approx(0.56, abs=0.005)
    assert s.M_ball >= mass


def test_validate_assignment():
    d = RollingDesign()
    with pytest.raises(ValidationError):
        d.shell.R2 = 0.2


def test_assignment_validates_the_whole_design_and_is_atomic():
    legs = [Leg(hip=(0.1, 0.0, 0.0), hip_angle=math.pi / 2), Leg(), Leg(), Leg()]
    d = RollingDesign(legs=legs, state="open")
    with pytest.raises(ValidationError, match=r"legs\[0\]"):
        d.state = "closed"
    assert d.state == "open"
    d = RollingDesign()
    d.shell = {"R1": 0.2, "R2": 0.19}
    assert isinstance(d.shell, Shell) and d.shell.R1 == 0.2
    with pytest.raises(ValidationError):
        d.family = "tracked"
    assert d.family == "sqr"


def test_default_inner_radius_is_checked_against_a_smaller_outer_radius():
    # R2 defaults to 0.117 m; a shell of R1 = 0.05 m with that default cannot exist.
    import pytest
    from pydantic import ValidationError

    from app.core.rolling.design import Shell

    with pytest.raises(ValidationError, match="R2"):
        Shell(R1=0.05)


# ------------------------------------------------------------------ set-up
def test_setup_defaults_are_what_the_studio_showed_and_the_cores():
    from app.core.rolling import trajectories

    s = RollingSetup()
    assert s.analysis == AnalysisSetup(gamma=0.0, T_c=0.0, gamma_v=0.0, omega=0.0)
    run = s.run
    assert (run.kind, run.t_end, run.dt, run.drive) == ("constant", 20.0, 0.02, 2.0)
    assert run.omega == trajectories.SPEED_LEVELS["medium"]
    assert run.lam == pytest.approx(math.radians(trajectories.PAPER_TILTS_DEG[0]))
    assert run.functions == tuple(trajectories.PAPER_SQUARE_MOTORS)
    assert (run.T_c, run.gamma_v) == (0.0, trajectories.DEFAULT_GAMMA_V)
    assert s.gait == GaitSetup(
        state="open", stride=0.06, step_height=0.02, t_shift=0.5, t_swing=0.5, cycles=2
    )
    assert RollingDesign().setup == s
    assert all(p.setup == s for p in PRESETS.values())


@pytest.mark.parametrize("model", [AnalysisSetup, RunSetup, GaitSetup])
def test_every_setup_number_is_bounded_and_documented(model):
    schema = model.model_json_schema()
    for name, prop in schema["properties"].items():
        assert prop.get("description"), name
        if prop.get("type") in ("number", "integer"):
            lo = prop.get("minimum", prop.get("exclusiveMinimum"))
            hi = prop.get("maximum", prop.get("exclusiveMaximum"))
            assert lo is not None and hi is not None, name
            if prop["type"] == "number":
                assert prop.get("unit") in {"rad", "rad/s", "N·m", "N·m·s", "s", "m"}, name


def test_setup_round_trips_through_json():
    setup = RollingSetup.model_validate(
        {
            "analysis": {"gamma": 0.1, "T_c": 0.002, "gamma_v": 0.001, "omega": 1.5},
            "run": {
                "kind": "functions",
                "omega": 3.5,
                "lam": math.radians(8.3),
                "drive": 1.5,
                "functions": ["2*sin(time)", "1", "-1", "STEP(time, 0, 0, 2, 1)"],
                "t_end": 12.0,
                "dt": 0.04,
                "T_c": 0.001,
                "gamma_v": 0.02,
            },
            "gait": {"state": "closed", "stride": 0.08, "cycles": 3},
        }
    )
    d = RollingDesign(setup=setup)
    back = RollingDesign.model_validate_json(d.model_dump_json())
    assert back == d and back.setup == setup
    assert back.setup.gait.step_height == 0.02  # omitted: the default
    # the design's copies keep it
    assert d.opened().setup == setup and d.with_hip_angles(0.2).setup == setup


def test_a_design_without_setup_loads_with_the_defaults():
    data = RollingDesign().model_dump(mode="json")
    del data["setup"]  # stored before the set-up existed
    assert RollingDesign.model_validate(data).setup == RollingSetup()
    from app.core.designs import new_design
    from app.core.documents import load_design

    doc = new_design("cqr", "cqr-default").model_dump(mode="json")
    del doc["rolling"]["setup"]
    assert load_design(doc).rolling.setup == RollingSetup()


@pytest.mark.parametrize(
    ("setup", "field"),
    [
        ({"analysis": {"gamma": 1.0}}, "setup.analysis.gamma"),
        ({"analysis": {"T_c": -1}}, "setup.analysis.T_c"),
        ({"run": {"kind": "zigzag"}}, "setup.run.kind"),
        ({"run": {"t_end": 0}}, "setup.run.t_end"),
        ({"run": {"t_end": 601}}, "setup.run.t_end"),
        ({"run": {"dt": float("nan")}}, "setup.run.dt"),
        ({"run": {"functions": ["1", "1", "1"]}}, "setup.run.functions"),
        ({"run": {"functions": ["1", "1", "1", ""]}}, "setup.run.functions.3"),
        ({"gait": {"cycles": 0}}, "setup.gait.cycles"),
        ({"gait": {"state": "half"}}, "setup.gait.state"),
        ({"gait": {"colour": 1}}, "setup.gait.colour"),
    ],
)
def test_bad_setup_names_the_field(setup, field):
    with pytest.raises(ValidationError) as e:
        RollingDesign.model_validate({"setup": setup})
    assert field in _errors(e.value)


def test_the_cqr_runs_only_at_constant_speed():
    with pytest.raises(ValidationError, match="setup.run.kind: the CQR"):
        RollingDesign.model_validate({"family": "cqr", "setup": {"run": {"kind": "square"}}})
    d = RollingDesign.model_validate({"family": "cqr", "setup": {"run": {"t_end": 5}}})
    assert d.setup.run.t_end == 5


def test_same_robot_ignores_the_set_up_only():
    a = get_preset("sqr-default")
    setup = a.setup.model_copy(update={"run": a.setup.run.model_copy(update={"t_end": 7.0})})
    assert a.same_robot(a.model_copy(update={"setup": setup}))
    assert not a.same_robot(a.with_state("open" if a.state == "closed" else "closed"))
    assert not a.same_robot(get_preset("cqr-default"))
