"""The studio page offers a family's panels only on designs of that family, and the drive
set-up is one: the page header's "Drives & export" panel and the viewer's Fit tab ("Drive
margins") read and write the same stored ``tracked.drives``."""

from __future__ import annotations

import pytest

from app.viewer import tracked_fit_scene as fs
from app.viewer import tracked_scene as ts
from tests.browser.conftest import (
    close_webgl_notice,
    screenshot,
    studio_session,
    viewer_frame,
    wait_for_scene,
    wait_js,
)
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser
SLOW_PAGE_MS = 60_000  # the studio page shares its thread with the software-rendered viewer


def _page(new_page):
    page = new_page()
    page.set_default_timeout(SLOW_PAGE_MS)
    return page


@pytest.mark.parametrize("family", ["sqr", "cqr"])
def test_a_rolling_design_has_no_tracked_panel_nor_tracked_downloads(
    live, new_page, artifacts, family
):
    status, design = live.request("POST", "/api/designs", {"name": "Ball", "family": family})
    assert status == 201, design
    page = _page(new_page)
    page.goto(f"{live.base_url}/studio/{design['id']}")
    wait_js(
        page, f"() => document.getElementById('tagline').textContent.includes('{family.upper()}')"
    )
    # studio.js has run (it set the tagline): the family's panels would exist by now
    wait_js(page, "() => document.getElementById('download-scene').title.includes(':')")
    assert page.get_by_role("button", name="Drives & export").count() == 0
    assert page.locator("#drives-panel, #show-drives, .dp-export").count() == 0
    assert "tracked_robot" not in page.content()
    assert [a.get_attribute("href") for a in page.locator("a[download]").all()] == [
        f"/api/designs/{design['id']}/export",
        f"/api/designs/{design['id']}/scene.glb",
    ]
    status, stored = live.request("GET", f"/api/designs/{design['id']}")
    assert "tracked" not in stored
    screenshot(page, artifacts, f"50-{family}-studio-no-tracked-panel")


def _stored_setup(live, design_id: str) -> dict:
    return live.request("GET", f"/api/designs/{design_id}")[1]["tracked"]["drives"]


def test_the_header_panel_and_the_fit_tab_share_the_drive_set_up(live, open_studio, artifacts):
    studio = open_studio("One drive set-up", timeout_ms=SLOW_PAGE_MS)
    page, frame, design = studio.page, studio.frame, studio.design
    assert design["tracked"]["drives"]["load_case"] == "lift_track"

    # the Fit tab's drive margins: vertical_press, saved to the design
    frame.get_by_role("tab", name="Fit").click()
    close_webgl_notice(frame)
    frame.get_by_label("Load case").click()
    frame.get_by_role("option", name="vertical_press").click()
    wait_for(
        lambda: _stored_setup(live, design["id"])["load_case"] == "vertical_press",
        what="the Fit tab's load case saved",
    )
    # ... is what the header's panel shows when it opens
    page.get_by_role("button", name="Drives & export").click()
    page.locator("#drives-panel").wait_for(state="visible")
    page.wait_for_function(
        "() => document.querySelector('#dp-load-case').value === 'vertical_press'"
    )
    screenshot(page, artifacts, "51-drive-set-up-from-the-fit-tab")

    # the header's change is saved, and the viewer (reloaded) shows it in the Fit tab
    page.get_by_label("Load case").select_option("axial_gravity")
    page.get_by_label("Payload per track (N)").fill("12.5")
    page.get_by_label("Payload per track (N)").press("Tab")
    wait_for(
        lambda: _stored_setup(live, design["id"])["payload"] == 12.5,
        what="the header's set-up saved",
    )
    status, body = live.request("GET", f"/api/designs/{design['id']}")
    stored = body["tracked"]["drives"]
    assert stored["load_case"] == "axial_gravity" and stored["payload"] == 12.5
    # each of the two saves reloads the viewer: the Fit tab to read is the one built from the
    # last revision (a session built between the saves has the old payload, and goes)
    page.locator("#dp-setup-status").filter(
        has_text=f"Saved · revision {body['revision']}"
    ).wait_for()
    fresh = studio_session(live, design["id"], lambda s: s.design.revision == body["revision"])
    fit = fresh.view.gui.fit
    wait_for(lambda: fit.load_case.value == "axial_gravity", what="the Fit tab's load case")
    assert fit.payload.value == "12.5"
    frame = viewer_frame(page)
    wait_for_scene(frame, ts.ROBOT_NODES + (fs.NODE_PIPE,))
    frame.get_by_role("tab", name="Fit").click()
    close_webgl_notice(frame)
    wait_js(
        frame,
        "() => [...document.querySelectorAll('input')].some((i) => i.value === 'axial_gravity')",
        what="the Fit tab's dropdown showing axial_gravity",
    )

    # a run uses the stored set-up: the load case and the payload
    page.get_by_role("button", name="Run load case").click()
    page.locator("#dp-drives-table tbody tr").first.wait_for()
    assert page.locator("#dp-status").inner_text() == "axial_gravity"
    assert "payload 12.5 N per track" in page.locator("#dp-result").inner_text()
    screenshot(page, artifacts, "52-drive-set-up-from-the-header")
    assert fresh.errors == []
