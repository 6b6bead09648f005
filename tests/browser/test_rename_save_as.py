"""The studio page's Rename and "Save as…": the stored design changes, nothing is lost."""

from __future__ import annotations

import re

import pytest

from tests.browser.conftest import screenshot
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser


def test_rename_then_save_as(live, new_page, artifacts):
    design = live.create_design("Before rename")
    page = new_page()
    page.goto(f"{live.base_url}/studio/{design['id']}")
    page.locator("#design-name").wait_for()

    page.once("dialog", lambda d: d.accept("Sewer DN250"))
    page.get_by_role("button", name="Rename").click()
    page.get_by_role("heading", name="Sewer DN250").wait_for()
    wait_for(
        lambda: live.request("GET", f"/api/designs/{design['id']}")[1]["name"] == "Sewer DN250",
        what="the rename",
    )
    status, renamed = live.request("GET", f"/api/designs/{design['id']}")
    assert renamed["revision"] == design["revision"] + 1
    assert renamed["tracked"] == design["tracked"]
    screenshot(page, artifacts, "13-renamed")

    page.once("dialog", lambda d: d.accept("Sewer DN250 wide stance"))
    page.get_by_role("button", name="Save as…").click()
    page.wait_for_url(re.compile(rf"/studio/(?!{design['id']})[0-9a-f]{{32}}$"))
    copy_id = page.url.rsplit("/", 1)[1]
    status, copy = live.request("GET", f"/api/designs/{copy_id}")
    assert copy["name"] == "Sewer DN250 wide stance" and copy["forked_from"] == design["id"]
    assert copy["tracked"] == renamed["tracked"]
    # The original is still there, unchanged by the copy.
    assert live.request("GET", f"/api/designs/{design['id']}")[1]["name"] == "Sewer DN250"
