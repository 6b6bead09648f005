"""The landing page's design list: search, family filter and pages (every design reachable)."""

from __future__ import annotations

import pytest

from tests.browser.conftest import screenshot

pytestmark = pytest.mark.browser


def test_search_filter_and_page_through_the_designs(live, new_page, artifacts):
    for i in range(53):  # more than one page of 50
        live.create_design(f"Pager design {i:02d}")
    status, body = live.request(
        "POST", "/api/designs", {"name": "Pager ball", "family": "sqr", "preset": "sqr-default"}
    )
    assert status == 201, body

    page = new_page()
    page.goto(live.base_url + "/")
    page.locator("#designs tbody tr").first.wait_for()
    page.fill("#design-search", "pager design")  # case-insensitive, the name's part
    page.get_by_text("Designs 1–50 of 53.").wait_for()
    rows = page.locator("#designs tbody tr")
    assert rows.count() == 50
    # newest first: the last one created heads the first page
    assert rows.first.locator("td").first.inner_text() == "Pager design 52"
    assert page.locator("#designs-prev").is_disabled()
    screenshot(page, artifacts, "40-designs-page-1")

    page.click("#designs-next")
    page.get_by_text("Designs 51–53 of 53.").wait_for()
    assert rows.count() == 3
    assert rows.last.locator("td").first.inner_text() == "Pager design 00"
    assert page.locator("#designs-next").is_disabled()
    assert page.locator("#designs-page").inner_text() == "page 2 of 2"

    page.fill("#design-search", "pager")
    page.select_option("#design-family", "sqr")
    page.locator("#designs tbody tr", has_text="Pager ball").wait_for()
    page.wait_for_function("document.querySelectorAll('#designs tbody tr').length === 1")
    assert page.locator("#designs-pager").is_hidden()
    page.fill("#design-search", "no such design anywhere")
    page.get_by_text("No design matches.").wait_for()
    assert page.locator("#designs").is_hidden()
