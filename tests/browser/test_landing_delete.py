"""Deleting a design from the landing page: a confirmation first, then an undo that brings it
back with its revisions."""

from __future__ import annotations

import pytest

from tests.browser.conftest import screenshot
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser


def test_delete_asks_first_and_can_be_undone(live, new_page, artifacts):
    d = live.create_design("Delete me softly")
    status, _ = live.request("PUT", f"/api/designs/{d['id']}", {"revision": 1, "notes": "v2"})
    assert status == 200
    page = new_page()
    page.goto(live.base_url + "/")
    page.fill("#design-search", "delete me softly")
    # the unfiltered list may draw the row first; wait for the rows that answer the search
    row = page.locator(
        f"#designs[data-query='delete me softly'] tbody tr[data-design-id='{d['id']}']"
    )
    row.wait_for()
    row.scroll_into_view_if_needed()
    screenshot(page, artifacts, "70-landing-delete-before")

    asked: list[str] = []

    def answer(accept: bool):
        def on_dialog(dialog):
            asked.append(dialog.message)
            dialog.accept() if accept else dialog.dismiss()

        return on_dialog

    # cancelled: nothing happens
    page.once("dialog", answer(False))
    row.get_by_role("button", name="Delete").click()
    # Playwright runs the dialog handler while it waits on the page
    wait_for(lambda: page.wait_for_timeout(20) or asked, what="the confirmation asked")
    assert "Delete me softly" in asked[0]
    assert row.is_visible()
    assert live.request("GET", f"/api/designs/{d['id']}")[0] == 200

    # confirmed: the row goes, the status offers an undo
    page.once("dialog", answer(True))
    row.get_by_role("button", name="Delete").click()
    page.get_by_text("Deleted “Delete me softly”.").wait_for()
    page.get_by_text("No design matches.").wait_for()
    assert live.request("GET", f"/api/designs/{d['id']}")[0] == 404
    screenshot(page, artifacts, "71-landing-deleted-undo-offered")

    page.click("#undo-delete")
    page.get_by_text("Restored “Delete me softly”.").wait_for()
    row.wait_for()
    status, back = live.request("GET", f"/api/designs/{d['id']}")
    assert status == 200 and back["revision"] == 2 and back["notes"] == "v2"
    status, revisions = live.request("GET", f"/api/designs/{d['id']}/revisions")
    assert revisions["total"] == 2
    assert page.locator("#undo-delete").count() == 0
    screenshot(page, artifacts, "72-landing-restored")


def test_a_deleted_design_can_be_restored_after_the_page_was_left(live, new_page, artifacts):
    d = live.create_design("Restore me later")
    assert live.request("DELETE", f"/api/designs/{d['id']}")[0] == 204
    page = new_page()
    page.goto(live.base_url + "/")
    deleted = page.locator("#deleted-designs")
    deleted.locator("summary").click()
    item = page.locator(f"#deleted-list li[data-design-id='{d['id']}']")
    item.wait_for()
    assert "Restore me later" in item.inner_text()
    item.scroll_into_view_if_needed()
    screenshot(page, artifacts, "73-landing-recently-deleted")
    item.get_by_role("button", name="Restore").click()
    page.get_by_text("Restored “Restore me later”.").wait_for()
    assert live.request("GET", f"/api/designs/{d['id']}")[0] == 200
    page.wait_for_function(
        f"!document.querySelector(\"#deleted-list li[data-design-id='{d['id']}']\")"
    )
