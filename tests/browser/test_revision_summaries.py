"""The studio's revisions list says what changed in each revision."""

from __future__ import annotations

import pytest

from tests.browser.conftest import screenshot

pytestmark = pytest.mark.browser


def test_the_revisions_list_says_what_changed(live, new_page, artifacts):
    design = live.create_design("Summarised")
    tracked = design["tracked"]
    tracked["pipe"]["diameter"] = 0.3
    status, body = live.request(
        "PUT", f"/api/designs/{design['id']}", {"revision": 1, "tracked": tracked}
    )
    assert status == 200, body
    page = new_page()
    page.goto(f"{live.base_url}/studio/{design['id']}")
    page.get_by_role("button", name="Revisions").click()
    second = page.locator("#revisions-list li[data-revision='2'] .summary")
    second.wait_for()
    assert second.inner_text() == "pipe.diameter 250 → 300 mm"
    first = page.locator("#revisions-list li[data-revision='1'] .summary")
    assert first.inner_text() == "created"
    screenshot(page, artifacts, "75-revision-summaries")
