"""The API docs render in Chromium with every request outside the server refused (no
internet, as on many plant networks)."""

from __future__ import annotations

from urllib.parse import urlsplit

import pytest

from tests.browser.conftest import screenshot

pytestmark = pytest.mark.browser
LOAD_MS = 90_000  # how long the pages may take to render (not a timing assertion: a bound)


def _offline(page, base_url: str) -> list[str]:
    """Refuse every request that does not go to the studio; returns the refused requests
    that the page needs (scripts, styles, fonts, data). ReDoc's bundle asks for its maker's
    logo from the internet: a decorative image, refused here and not missed."""
    server = urlsplit(base_url).netloc
    refused: list[str] = []

    def route(r):
        if urlsplit(r.request.url).netloc == server:
            r.continue_()
        else:
            if r.request.resource_type != "image":
                refused.append(r.request.url)
            r.abort()

    page.route("**/*", route)
    return refused


def test_swagger_ui_renders_with_no_network(live, new_page, artifacts):
    page = new_page()
    refused = _offline(page, live.base_url)
    page.goto(live.base_url + "/docs")
    # a 1.5 MB script and the whole schema: slow on a loaded machine with software rendering
    fit = page.locator(".opblock-summary-path[data-path='/api/tracked/fit']").first
    fit.wait_for(timeout=LOAD_MS)
    assert "Locomotion Studio" in page.locator(".swagger-ui .info .title").inner_text()
    screenshot(page, artifacts, "api-docs-swagger")
    assert page.locator(".opblock").count() > 30  # the operations, not only the title
    assert refused == []


def test_redoc_renders_with_no_network(live, new_page, artifacts):
    page = new_page()
    refused = _offline(page, live.base_url)
    page.goto(live.base_url + "/redoc")
    page.get_by_role("heading", name="Locomotion Studio").first.wait_for(timeout=LOAD_MS)
    page.get_by_text("/api/tracked/fit").first.wait_for()
    screenshot(page, artifacts, "api-docs-redoc")
    assert refused == []
