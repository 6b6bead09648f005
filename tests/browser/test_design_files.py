"""Designs in the browser: autosave and reload, upload (import) on the landing page, fork and
restore from the studio page."""

from __future__ import annotations

import json
import re

import pytest

from app.viewer import tracked_scene as ts
from tests.browser.conftest import screenshot, viewer_frame, wait_for_scene
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser


def _h_input(frame):
    return frame.get_by_label("H [mm]")


def test_autosave_and_reload_restore_the_edit(live, open_studio, artifacts):
    studio = open_studio("Autosave test")
    page, frame, design = studio.page, studio.frame, studio.design
    frame.get_by_text("Saved · revision 1").wait_for()

    h = _h_input(frame)
    h.fill("143")
    h.press("Tab")
    frame.get_by_text("Saved · revision 2").wait_for()
    status, stored = live.request("GET", f"/api/designs/{design['id']}")
    assert status == 200 and stored["tracked"]["params"]["H"] == pytest.approx(0.143)
    screenshot(page, artifacts, "10-autosaved")

    page.reload()
    frame = viewer_frame(page)
    wait_for_scene(frame, ts.ROBOT_NODES)
    # the panel's widgets are made, then set from the stored design (messages of their own)
    wait_for(
        lambda: float(_h_input(frame).input_value()) == pytest.approx(143.0),
        what="H showing the stored 143 mm",
    )
    frame.get_by_text("Saved · revision 2").wait_for()


def test_upload_a_design_file_on_the_landing_page(live, new_page, artifacts, tmp_path):
    design = live.create_design("Uploaded original")
    status, file = live.request("GET", f"/api/designs/{design['id']}/export")
    assert status == 200
    file["design"]["name"] = "Uploaded copy"
    path = tmp_path / "copy.design.json"
    path.write_text(json.dumps(file))
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "something else"}')

    page = new_page()
    page.goto(live.base_url + "/")
    page.locator("#designs tbody tr").first.wait_for()
    page.set_input_files("#import-file", str(path))
    page.get_by_text("Imported “Uploaded copy” as a new design.").wait_for()
    row = page.locator("tr", has_text="Uploaded copy")
    row.wait_for()
    new_id = row.get_attribute("data-design-id")
    assert new_id and new_id != design["id"]
    status, imported = live.request("GET", f"/api/designs/{new_id}")
    assert imported["tracked"] == design["tracked"] and imported["revision"] == 1
    assert (
        row.get_by_role("link", name="Download").get_attribute("href")
        == f"/api/designs/{new_id}/export"
    )
    screenshot(page, artifacts, "11-imported")

    page.set_input_files("#import-file", str(bad))
    message = page.locator("#import-status.error")
    message.wait_for()
    assert "422" in message.inner_text() and "not a design file" in message.inner_text()


def test_fork_and_restore_from_the_studio_page(live, open_studio, artifacts):
    studio = open_studio("Fork me")
    page, frame, design = studio.page, studio.frame, studio.design
    h = _h_input(frame)
    h.fill("150")
    h.press("Tab")
    frame.get_by_text("Saved · revision 2").wait_for()

    # restore revision 1: a new revision 3 with H = 120 mm, and the viewer shows it
    page.get_by_role("button", name="Revisions").click()
    page.locator("#revisions-list li[data-revision='1']").get_by_role(
        "button", name="Restore"
    ).click()
    page.get_by_text("revision 1 restored as revision 3").wait_for()
    wait_for(
        lambda: live.request("GET", f"/api/designs/{design['id']}")[1]["revision"] == 3,
        what="the restore",
    )
    frame = viewer_frame(page)
    frame.get_by_text("Saved · revision 3").wait_for()
    wait_for(
        lambda: float(_h_input(frame).input_value()) == pytest.approx(120.0),
        what="H showing the restored 120 mm",
    )
    screenshot(page, artifacts, "12-restored")

    page.get_by_role("button", name="Fork").click()
    page.wait_for_url(re.compile(rf"/studio/(?!{design['id']})[0-9a-f]{{32}}$"))
    fork_id = page.url.rsplit("/", 1)[1]
    assert fork_id != design["id"]
    assert page.locator("#design-name").inner_text() == "Fork me (fork)"
    status, fork = live.request("GET", f"/api/designs/{fork_id}")
    assert fork["forked_from"] == design["id"] and fork["tracked"]["params"]["H"] == pytest.approx(
        0.12
    )


def test_download_the_scene_as_glb_from_the_studio_page(live, new_page, artifacts):
    status, sqr = live.request("POST", "/api/designs", {"name": "Scene ball", "family": "sqr"})
    assert status == 201, sqr
    tracked = live.create_design("Scene pipe")
    for design, filename, node in (
        # the browser takes the name from filename*= (UTF-8), as for the design file
        (sqr, "Scene ball.glb", b"shell_upper"),
        (tracked, "Scene pipe.glb", b"left_track"),
    ):
        page = new_page()
        page.goto(f"{live.base_url}/studio/{design['id']}")
        link = page.get_by_role("link", name="Scene (GLB)")
        assert link.get_attribute("href") == f"/api/designs/{design['id']}/scene.glb"
        # the tooltip names what the file holds for the family (studio.js)
        page.wait_for_function(
            "() => document.querySelector('#download-scene').title.includes(':')"
        )
        with page.expect_download() as info:
            link.click()
        download = info.value
        assert download.suggested_filename == filename
        data = open(download.path(), "rb").read()
        assert data[:4] == b"glTF"  # GLB magic bytes
        assert node in data  # the node names are in the JSON chunk
    screenshot(page, artifacts, "13-scene-download")


def test_the_revisions_list_reaches_every_kept_revision(live, new_page, artifacts):
    design = live.create_design("Many revisions")
    revision = design["revision"]
    for i in range(54):  # 55 revisions: more than one page of 50
        status, body = live.request(
            "PUT",
            f"/api/designs/{design['id']}",
            {"revision": revision, "notes": f"edit {i}"},
        )
        assert status == 200, body
        revision = body["revision"]
    page = new_page()
    page.goto(f"{live.base_url}/studio/{design['id']}")
    page.get_by_role("button", name="Revisions").click()
    items = page.locator("#revisions-list li")
    page.get_by_text("latest 50 of 55").wait_for()
    assert items.count() == 50 and items.first.get_attribute("data-revision") == "55"
    assert items.first.inner_text().endswith("current")
    page.get_by_role("button", name="Older revisions").click()
    page.locator("#revisions-list li[data-revision='1']").wait_for()
    assert items.count() == 55
    assert page.locator("#revisions-older").is_hidden()
    assert page.locator("#revisions-status").inner_text() == ""
    screenshot(page, artifacts, "13-all-revisions")
