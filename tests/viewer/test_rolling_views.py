"""The rolling studio's views on a real viser server, driven by a fake browser: the incline
drawn, the four legs of every run, the flag for legs through the shell, the leg torque."""

from __future__ import annotations

import math

import numpy as np
import pytest
import viser.transforms as tf

from app.core.designs import Design, new_design
from app.core.rolling import analyze
from app.core.rolling.design import LegMass, RollingDesign
from app.core.rolling.mass import mass_properties
from app.core.rolling.runs import RollingRun, run_rolling
from app.viewer import rolling_run as rr
from app.viewer import rolling_scene as rs
from app.viewer.rolling_gui import RUN_LABELS
from tests.viewer.fake_browser import wait_for

R1, R2 = 0.12, 0.117


@pytest.fixture
def make_rolling(repo):
    def make(family: str = "sqr", preset: str | None = None, name: str = "Views") -> Design:
        return repo.create(new_design(family, preset, name=name))

    return make


def _run(browser, studio, jobs: int = 1) -> rr.RunResult:
    browser.click(studio.gui.run)
    wait_for(lambda: studio.jobs >= jobs, timeout=30, what="the run")
    return studio.run_result


# ------------------------------------------------------------------------- incline


def test_the_ground_tilts_with_the_incline_and_the_robot_stands_on_it(
    viewer, make_rolling, open_browser
):
    design = make_rolling()
    browser, session = open_browser(design.id)
    studio = session.view
    scene = studio.scene
    assert scene.grid.wxyz == pytest.approx((1.0, 0.0, 0.0, 0.0))  # level: flat
    assert not scene.ground_label.visible

    browser.set_value(studio.gui.gamma, 10.0)
    # the ground rises towards +x by 10°: a turn of −10° about y, (cos 5°, 0, −sin 5°, 0);
    # the closed robot rests on its shell, its centre R1 along the slope's normal
    # (−sin 10°, 0, cos 10°) from the contact point at the origin
    wait_for(lambda: scene.ground_label.visible, what="the incline drawn")
    half = math.radians(5.0)
    assert scene.grid.wxyz == pytest.approx((math.cos(half), 0.0, -math.sin(half), 0.0))
    assert scene.robot.position == pytest.approx((-0.0208378, 0.0, 0.1181769), abs=1e-6)
    assert "incline γ = 10.0°" in scene.ground_label.text
    # the slope patch lies in the tilted ground (its top face through the contact point)
    assert scene.ramp.visible and scene.level.visible
    assert scene.ramp.wxyz == pytest.approx(scene.grid.wxyz)
    n = np.array([-math.sin(2 * half), 0.0, math.cos(2 * half)])
    assert scene.ramp.position == pytest.approx(-rs.RAMP_SIZE[2] / 2 * n)
    assert session.errors == []

    # a run is on level ground in the core: the ground is drawn flat while it plays
    browser.set_value(studio.gui.t_end, 2.0)
    wait_for(lambda: studio.gui.t_end.value == 2.0, what="t_end")
    _run(browser, studio)
    studio.playback.seek(1.0)
    wait_for(lambda: scene.mode == "run", what="the run frame")
    assert scene.grid.wxyz == pytest.approx((1.0, 0.0, 0.0, 0.0))
    assert not scene.ground_label.visible and not scene.ramp.visible
    assert scene.robot.position[2] == pytest.approx(R1)
    assert "Runs are on level ground" in studio.gui.run_message.content

    browser.set_value(studio.gui.gamma, 0.0)  # back to level: flat, robot upright on it
    browser.set_value(studio.gui.hips[0], 31.0)  # an edit leaves the run: the design view
    wait_for(lambda: scene.mode == "design", what="the design view")
    wait_for(lambda: scene.robot.position == pytest.approx((0.0, 0.0, R1)), what="flat")
    assert scene.grid.wxyz == pytest.approx((1.0, 0.0, 0.0, 0.0))
    assert not scene.ground_label.visible


# ----------------------------------------------------------------------- four legs


def test_a_cross_rig_run_draws_each_leg_by_its_own_motor(viewer, make_rolling, open_browser):
    design = make_rolling()
    browser, session = open_browser(design.id)
    studio = session.view
    gui = studio.gui
    browser.set_value(gui.run_kind, RUN_LABELS[rr.KIND_FUNCTIONS])
    wait_for(lambda: gui.functions_folder.visible, what="the function editor")
    for i, text in enumerate(("1", "1", "-1", "-1")):
        browser.set_value(gui.function_texts[i], text)
    browser.set_value(gui.t_end, 3.0)
    wait_for(lambda: gui.t_end.value == 3.0, what="t_end")
    wait_for(lambda: gui.function_texts[3].value == "-1", what="the motor functions")
    r = _run(browser, studio)
    assert r.kind == "functions" and r.leg_wxyz.shape == (len(r.t), 4, 4)
    k = int(np.argmin(np.abs(r.t - 2.0)))
    studio.playback.seek(float(r.t[k]))
    frames = studio.scene.leg_frames
    wait_for(
        lambda: np.asarray(frames[0].wxyz) == pytest.approx(r.leg_wxyz[k, 0], abs=1e-9),
        what="leg 1 drawn at its own rotation",
    )
    mp = mass_properties(design.rolling)
    # the motor angles θ_m of the same run (the core's dynamics, tested on their own)
    core = run_rolling(
        design.rolling,
        RollingRun(kind="functions", functions=("1", "1", "-1", "-1"), t_end=3.0, dt=gui.dt.value),
    )
    assert core.t == pytest.approx(r.t)
    angles = np.asarray(core.motor_angles)
    # each leg carries the rig's mass of the motor on its side: ρ_m = r (sin θ_m e_m − cos θ_m ẑ)
    # with e_m = a_m × ẑ, a_m at 45° + 90° m (front-left 1, rear-left 2, rear-right 3,
    # front-right 4)
    for leg, m in {0: 0, 1: 3, 2: 1, 3: 2}.items():
        az = math.radians(45 + 90 * m)
        e = np.array([math.sin(az), -math.cos(az), 0.0])
        th = float(angles[m, k])
        rho = mp.r_axis * (math.sin(th) * e - math.cos(th) * np.array([0.0, 0.0, 1.0]))
        drawn = tf.SO3(np.asarray(frames[leg].wxyz)).apply(mp.mc)
        assert drawn == pytest.approx(rho, abs=1e-9), leg
    # four legs, not one pendulum: the front legs have parted
    assert not np.allclose(frames[0].wxyz, frames[1].wxyz, atol=1e-3)
    assert studio.scene.legs.visible
    assert session.errors == []


def test_a_constant_run_turns_every_leg_onto_the_run_mass_centre(
    viewer, make_rolling, open_browser
):
    design = make_rolling()
    browser, session = open_browser(design.id)
    studio = session.view
    browser.set_value(studio.gui.t_end, 3.0)
    wait_for(lambda: studio.gui.t_end.value == 3.0, what="t_end")
    r = _run(browser, studio)
    k = int(np.argmin(np.abs(r.t - 2.0)))
    studio.playback.seek(float(r.t[k]))
    frames = studio.scene.leg_frames
    mc = mass_properties(design.rolling).mc
    wait_for(
        lambda: tf.SO3(np.asarray(frames[3].wxyz)).apply(mc) == pytest.approx(r.com[k], abs=1e-9),
        what="the legs at the run's pose",
    )
    for frame in frames:
        assert tf.SO3(np.asarray(frame.wxyz)).apply(mc) == pytest.approx(r.com[k], abs=1e-9)


# --------------------------------------------------------------- legs through the shell


def _front_left_entry() -> tuple[float, float, float]:
    """Hand: the default open front-left leg, hip (0.03, 0.04, −0.02), q_h = 30°,
    q_k = −60°: knee = hip + 0.07 (sin 30°, 0, −cos 30°), foot = knee + 0.06 (sin(−30°), 0,
    −cos(−30°)). Link 2 enters the wall where |knee + s (foot − knee)| = R2."""
    hip = np.array([0.03, 0.04, -0.02])
    knee = hip + 0.07 * np.array([0.5, 0.0, -math.sqrt(3) / 2])
    foot = knee + 0.06 * np.array([-0.5, 0.0, -math.sqrt(3) / 2])
    d = foot - knee
    a, b, c = d @ d, 2 * knee @ d, knee @ knee - R2**2
    s = (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)
    return tuple(knee + s * d)


def test_legs_through_the_lower_shell_are_flagged_in_words_and_colour(
    viewer, repo, make_rolling, open_browser
):
    design = make_rolling()
    browser, session = open_browser(design.id)
    studio = session.view
    flag, scene = studio.shell_flag, studio.scene
    assert flag.text == "" and not flag.html.visible  # closed: every link inside R2
    assert all(rods[0].handle.color == rs.LEG_COLOR for rods in scene.links)

    browser.set_value(studio.gui.state, "open")
    wait_for(lambda: flag.html.visible, what="the flag")
    # the hand's values (mm in the wall) of the core's test: 6.4 front, 3.5 rear
    assert flag.text == (
        "front-left (leg 1, link 2: 6.4 mm), front-right (leg 2, link 2: 6.4 mm), rear-left "
        "(leg 3, link 2: 3.5 mm) and rear-right (leg 4, link 2: 3.5 mm) pass through the lower "
        "half-shell at the design pose"
    )
    assert "pass through the lower half-shell" in flag.html.content
    assert all(rods[1].handle.color == rs.CLASH_COLOR for rods in scene.links)
    assert flag.label.visible and "front-left" in flag.label.text
    assert flag.label.position == pytest.approx(_front_left_entry(), abs=1e-9)

    browser.set_value(studio.gui.state, "closed")
    wait_for(lambda: not flag.html.visible, what="the flag cleared")
    assert all(rods[1].handle.color == rs.LEG_COLOR for rods in scene.links)
    assert not flag.label.visible

    # the gait (open) walks with its legs through the lower half: said per frame
    browser.click(studio.gui.walk)
    wait_for(lambda: studio.jobs >= 1, what="the gait")
    w = studio.walk_result
    assert "passes through the lower half-shell at t = 0.00 s" in studio.gui.walk_summary.content
    assert w.clash.shape == (len(w.t), 4) and w.clash.all()
    studio.playback.seek(1.0)
    wait_for(lambda: "at t = 1.00 s" in flag.text, what="the gait frame's flag")
    assert all(rods[1].handle.color == rs.CLASH_COLOR for rods in scene.links)
    assert session.errors == []


# ---------------------------------------------------------------------- leg torque


def _front_left_leg() -> dict[str, float]:
    """Hand: the default closed leg, hip (0.03, 0.04, −0.02), q_h = 30°, folded. Masses along
    u(30°) from the hip: link 1 0.04 kg at 0.035 m, knee motor 0.03 at 0.07, link 2 (folded
    back) 0.03 at 0.04, end weight 0.05 at 0.01: l = 0.0052 / 0.15 m. The hip is
    R = √(0.03² + 0.02²) from the axis at φ = atan2(0.02, 0.03) below the forward
    horizontal; the leg points ψ = ϑ = 90° − 30° = 60° below it, θ_1 = ψ − φ."""
    phi = math.atan2(0.02, 0.03)
    return dict(
        m=0.15, l=0.0052 / 0.15, R=math.hypot(0.03, 0.02), phi=phi, theta1=math.radians(60.0) - phi
    )


def test_the_leg_torque_view_shows_eqs_15_18_beside_the_complete_derivation(
    viewer, make_rolling, open_browser
):
    design = make_rolling("cqr", "cqr-default")
    browser, session = open_browser(design.id)
    studio = session.view
    panel = studio.torque_panel
    browser.set_value(panel.inputs["omega_s"], 2.0)
    browser.set_value(panel.inputs["omega_1"], 1.0)
    wait_for(lambda: panel.state()["omega_1"] == 1.0, what="the inputs")
    wait_for(lambda: "| front-left |" in panel.table.content, what="the table")
    g, R1 = 9.81, 0.12
    p = _front_left_leg()
    m, l, R, phi, th1 = p["m"], p["l"], p["R"], p["phi"], p["theta1"]  # noqa: E741
    v = th1 + phi
    ws, w1 = 2.0, 1.0
    # eq. 18 as printed, α_s = α_1 = 0
    eq18 = (
        m
        * l
        * (
            g * math.cos(v)
            - ws
            * w1
            * (R1 * math.cos(v) - R * math.sin(phi) * math.cos(v) + R * math.cos(phi) * math.sin(v))
        )
    )
    # eq. 15 at β = 0: the repeated − R Cβ² Sφ Cϑ adds m l R ω_s ω_1 sin φ cos ϑ (C1)
    eq15 = eq18 + m * l * R * ws * w1 * math.sin(phi) * math.cos(v)
    # complete: m l [R ω_s² sin θ_1 − g cos ϑ] (no α terms, no ω_s ω_1 term)
    complete = m * l * (R * ws**2 * math.sin(th1) - g * math.cos(v))
    wait_for(lambda: panel.rows[0]["eq18"] == pytest.approx(eq18, rel=1e-9), what="eq. 18")
    row = panel.rows[0]
    assert row["eq15"] == pytest.approx(eq15, rel=1e-9)
    assert row["complete"] == pytest.approx(complete, rel=1e-9)
    assert row["complete_point_mass"] == pytest.approx(complete, rel=1e-9)
    for value in (eq15, eq18, complete):
        assert f"{value * 1e3:.4g}" in panel.table.content
    assert "eq. 15 | eq. 18 | complete" in panel.table.content
    # at rest: ± m g l cos ϑ, opposite signs (C5)
    assert f"{m * g * l * math.cos(v) * 1e3:.4g}" in panel.notes.content
    assert f"{-m * g * l * math.cos(v) * 1e3:.4g}" in panel.notes.content

    # from the set-up: ω_s the set-up's, α_s the rigorous φ̈, legs held (ω_1 = −ω_s, α_1 = −α_s)
    browser.set_value(studio.gui.setup_inputs[("analysis", "omega")], 1.5)
    wait_for(lambda: studio.rolling.setup.analysis.omega == 1.5, what="the set-up's ω")
    browser.click(panel.from_setup)
    wait_for(lambda: panel.state()["omega_s"] == 1.5, what="the state from the set-up")
    a_s = analyze(design.rolling, model="rigorous")["phi_ddot"]
    assert panel.state()["omega_1"] == -1.5
    assert panel.state()["alpha_s"] == pytest.approx(a_s, abs=1e-9)
    assert panel.state()["alpha_1"] == pytest.approx(-a_s, abs=1e-9)
    ws = 1.5
    held = (
        m
        * l
        * (
            -R1 * a_s * math.sin(v)
            + R * a_s * math.cos(th1)
            + R * ws**2 * math.sin(th1)
            - g * math.cos(v)
        )
    )
    wait_for(lambda: panel.rows[0]["complete"] == pytest.approx(held, rel=1e-6), what="held")
    assert session.errors == []


def test_the_leg_torque_view_of_a_leg_mass_design_says_why_it_is_empty(viewer, repo, open_browser):
    masses = [LegMass(mass=0.15, position=(0.02, y, -0.06)) for y in (0.04, -0.04, 0.03, -0.03)]
    rolling = RollingDesign(leg_masses=masses)
    d = repo.create(Design(name="Masses", family="sqr", rolling=rolling))
    _, session = open_browser(d.id)
    panel = session.view.torque_panel
    assert panel.rows == [] and "joint angles" in panel.table.content


def test_an_open_design_runs_closed_and_is_drawn_closed(viewer, repo, make_rolling, open_browser):
    design = make_rolling()
    browser, session = open_browser(design.id)
    studio = session.view
    scene = studio.scene
    browser.set_value(studio.gui.state, "open")
    wait_for(lambda: studio.shell_flag.html.visible, what="the open design's flag")
    browser.set_value(studio.gui.t_end, 1.0)
    wait_for(lambda: studio.gui.t_end.value == 1.0, what="t_end")
    _run(browser, studio)
    studio.playback.seek(0.5)
    wait_for(lambda: scene.mode == "run", what="the run frame")
    # the run is of the closed robot (only it rolls): lid shut, legs folded, no flag
    closed = studio.rolling.closed().joint_positions()
    joints = np.array([[np.asarray(h.position) for h in leg] for leg in scene.joints])
    assert joints == pytest.approx(closed)
    assert np.asarray(scene.hinge.wxyz) == pytest.approx((1.0, 0.0, 0.0, 0.0))
    assert not studio.shell_flag.html.visible
    assert all(rods[1].handle.color == rs.LEG_COLOR for rods in scene.links)
    assert session.errors == []
