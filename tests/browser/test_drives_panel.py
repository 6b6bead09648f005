"""The studio's "Drives & export" panel in a real browser: a load case gives the
six drives' table with the limiting drive, a trajectory preset plots six torque series with the
servo limits, a 422 is shown inline naming the field, traction answers, URDF downloads."""

from __future__ import annotations

import pytest

from app.viewer import tracked_scene as ts
from tests.browser.conftest import capture_scene, screenshot, viewer_frame, wait_for_scene

pytestmark = pytest.mark.browser

DRIVES = {
    "left_front_ring",
    "left_rear_ring",
    "left_arm",
    "right_front_ring",
    "right_rear_ring",
    "right_arm",
}
SCENE_BOX = (0, 60, 420, 790)  # the 3D view, left of the viewer's GUI and of the panel


def test_drives_panel_load_case_trajectory_traction_and_export(live, new_page, artifacts):
    design = live.create_design("Drives panel")
    page = new_page()
    page.goto(f"{live.base_url}/studio/{design['id']}")

    toggle = page.get_by_role("button", name="Drives & export")
    toggle.click()
    panel = page.locator("#drives-panel")
    panel.wait_for(state="visible")
    assert toggle.get_attribute("aria-expanded") == "true"

    # the lift_track load case (static holding torques): six drives, one limiting
    page.get_by_label("Load case").select_option("lift_track")
    page.get_by_role("button", name="Run load case").click()
    rows = page.locator("#dp-drives-table tbody tr")
    rows.first.wait_for()
    assert rows.count() == 6
    names = set(rows.evaluate_all("rs => rs.map(r => r.dataset.drive)"))
    assert names == DRIVES
    limiting = page.locator("#dp-drives-table tr.dp-limiting")
    assert limiting.count() == 1
    limiting_name = limiting.get_attribute("data-drive")
    assert limiting_name in DRIVES
    assert page.locator("#dp-limiting").inner_text() == limiting_name
    assert "limiting" in limiting.inner_text().lower()
    assert page.locator("#dp-total-mass").inner_text().endswith("kg")
    assert page.locator("#dp-paper tbody tr").count() >= 1  # the paper's peaks beside ours
    assert page.locator("#dp-torque-plot").count() == 0  # no trajectory, no plot
    # the table agrees with the API for the stored design
    status, stored = live.request("GET", f"/api/designs/{design['id']}")
    status, api = live.request(
        "POST",
        "/api/tracked/drive-torques",
        {
            "mechanism": stored["tracked"]["mechanism"],
            "joints": stored["tracked"]["joints"],
            "load_case": "lift_track",
        },
    )
    assert status == 200 and api["limiting_drive"] == limiting_name

    # bad input: the 422 is shown inline with the field and the message
    page.get_by_label("Payload per track (N)").fill("-5")
    page.get_by_role("button", name="Run load case").click()
    error = page.locator("#dp-drives-error")
    error.wait_for(state="visible")
    assert "422" in error.inner_text() and "payload" in error.inner_text()
    assert "greater than or equal to 0" in error.inner_text()
    page.get_by_label("Payload per track (N)").fill("")

    # a trajectory preset: six torque series over time and the dashed servo limits
    page.get_by_role("button", name="Lift & orient left track").click()
    plot = page.locator("#dp-torque-plot")
    plot.wait_for()
    assert not error.is_visible()
    series = plot.locator("polyline.dp-series")
    assert series.count() == 6
    assert set(series.evaluate_all("ps => ps.map(p => p.dataset.series)")) == DRIVES
    assert all(
        len(p.split()) > 50
        for p in series.evaluate_all("ps => ps.map(p => p.getAttribute('points'))")
    )
    assert plot.locator("line.dp-limit").count() >= 2
    assert page.get_by_label("left_arm").input_value().startswith("STEP(time")
    assert page.locator("#dp-drives-table tbody tr").count() == 6

    # traction in the design's pipe, on wet PVC
    page.get_by_label("Surface").select_option("pvc_wet")
    page.get_by_role("button", name="Check traction").click()
    page.locator("#dp-traction-table").wait_for()
    assert page.locator("#dp-can-hold").inner_text() in ("yes", "no")
    assert page.locator("#dp-can-climb").inner_text() in ("yes", "no")
    assert "pvc_wet" in page.locator("#dp-traction-table").inner_text()

    # export: URDF as a file download
    with page.expect_download() as info:
        page.get_by_role("button", name="URDF").click()
    download = info.value
    assert download.suggested_filename == "Drives panel.urdf"  # named after the design
    path = download.path()
    head = open(path, "rb").read(200).lstrip()
    assert head.startswith(b"<?xml") or head.startswith(b"<robot")
    page.get_by_text("downloaded Drives panel.urdf").wait_for()

    # screenshots: the results (table, paper peaks, plot), then traction and export; the
    # viewer (narrowed by the panel, its GUI over the robot here) must still show the scene
    frame = viewer_frame(page)
    wait_for_scene(frame, ts.ROBOT_NODES)
    page.locator("#dp-result").evaluate("el => el.scrollIntoView({block: 'start'})")
    capture_scene(page, frame, artifacts, "40-drives-panel", SCENE_BOX, robot=False)
    page.locator("#dp-traction-table").evaluate("el => el.scrollIntoView({block: 'start'})")
    capture_scene(page, frame, artifacts, "41-drives-traction-export", SCENE_BOX, robot=False)


def test_drives_panel_starts_from_the_designs_drive_set_up(live, new_page):
    design = live.create_design("Stored drive set-up")
    tracked = dict(design["tracked"])
    tracked["drives"] = {
        **tracked["drives"],
        "load_case": "vertical_press",
        "payload": 30.0,
        "rated_fraction": 0.25,
        "safety_factor": 2.0,
    }
    status, body = live.request(
        "PUT", f"/api/designs/{design['id']}", {"revision": design["revision"], "tracked": tracked}
    )
    assert status == 200, body
    page = new_page()
    page.goto(f"{live.base_url}/studio/{design['id']}")
    page.get_by_role("button", name="Drives & export").click()
    page.locator("#drives-panel").wait_for(state="visible")
    load_case = page.get_by_label("Load case")
    page.wait_for_function("() => document.querySelector('#dp-safety').value === '2'")
    assert load_case.input_value() == "vertical_press"
    assert page.get_by_label("Payload per track (N)").input_value() == "30"
    page.get_by_role("button", name="Run load case").click()
    page.locator("#dp-drives-table tbody tr").first.wait_for()
    # rated = 0.25 × stall of the HS-7950TH at 7.4 V (35 kg·cm × 0.0980665 N·m per kg·cm)
    rated = page.locator("#dp-drives-table tbody tr").first.locator("td").nth(3).inner_text()
    assert float(rated) == pytest.approx(0.25 * 35.0 * 0.0980665, abs=1e-3)


def test_the_panels_number_inputs_have_the_cores_bounds(live, new_page, artifacts):
    """The inputs' min/max are the core's bounds (the vocabulary's fields), shown in the
    inputs' units: the rated share in %, the inclination in degrees."""
    from app.core.tracked.design import DriveSetup
    from app.core.tracked.servos import MIN_RATED_FRACTION
    from app.core.tracked.traction import MIN_MU

    design = live.create_design("Drive panel bounds")
    page = new_page()
    page.goto(f"{live.base_url}/studio/{design['id']}")
    page.get_by_role("button", name="Drives & export").click()
    page.locator("#drives-panel").wait_for(state="visible")

    def attrs(sel: str) -> tuple:
        el = page.locator(sel)
        return el.get_attribute("min"), el.get_attribute("max")

    safety = DriveSetup.model_json_schema()["properties"]["safety_factor"]
    assert attrs("#dp-rated") == (f"{100 * MIN_RATED_FRACTION:g}", "100")
    assert attrs("#dp-safety") == (f"{safety['minimum']:g}", f"{safety['maximum']:g}")
    assert attrs("#dp-mu")[0] == f"{MIN_MU:g}"
    assert attrs("#dp-inclination") == ("-90", "90")
    assert attrs("#dp-payload")[0] == "0"
    screenshot(page, artifacts, "42-drives-panel-bounds")
