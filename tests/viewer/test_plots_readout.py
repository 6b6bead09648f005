"""The rolling studio's readout shows a balanced robot's φ̈ as 0, not its rounding noise."""

from __future__ import annotations

from app.core.designs import new_design
from app.core.rolling import analyze
from tests.viewer.fake_browser import wait_for


def test_balanced_robot_rolls_with_phi_ddot_zero_not_noise(viewer, repo, open_browser):
    base = new_design("sqr", None, name="Balanced")
    # hips and knees at 0: the legs' mass centre on the rolling axis, φ̈ = 0 exactly in theory
    legs = [
        leg.model_copy(update={"hip_angle": 0.0, "knee_angle": 0.0}) for leg in base.rolling.legs
    ]
    design = repo.create(
        base.model_copy(update={"rolling": base.rolling.model_copy(update={"legs": legs})})
    )
    raw = analyze(design.rolling, model="rigorous")["phi_ddot"]
    assert raw != 0 and abs(raw) < 1e-12  # the core's number is rounding noise (8.97e-16)
    _browser, session = open_browser(design.id)
    studio = session.view
    readout = wait_for(lambda: "φ̈ = " in studio.gui.readout.content and studio.gui.readout.content)
    assert "φ̈ = **0** rad/s² (paper 0)" in readout, readout
    assert "e-1" not in studio.gui.analysis.content  # the table: no 1e-16 either
