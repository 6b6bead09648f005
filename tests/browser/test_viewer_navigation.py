"""The studio page's viewer frame navigates once per open: the page gives the iframe its
address (with the resolution of the renderer) a single time, so the browser neither fetches
viser's client twice nor throws away the first, half-loaded one.  (viser's client then
rewrites its own address with ``history.replaceState`` to name its websocket: no request.)"""

from __future__ import annotations

import pytest

from app.viewer import tracked_scene as ts
from tests.browser.conftest import capture_scene, viewer_frame, wait_for_scene

pytestmark = pytest.mark.browser

SCENE_BOX = (0, 60, 820, 790)


def _viewer_documents(page) -> list[str]:
    """Every document request of the page's frames for viser's client, as they start."""
    seen: list[str] = []
    page.on(
        "request",
        lambda r: (
            seen.append(r.url) if r.resource_type == "document" and "/viewer/" in r.url else None
        ),
    )
    return seen


def test_the_viewer_frame_is_navigated_once_per_open(live, new_page, artifacts):
    design = live.create_design("Navigated once")
    page = new_page()
    requests = _viewer_documents(page)
    page.goto(f"{live.base_url}/studio/{design['id']}")
    frame = viewer_frame(page)
    wait_for_scene(frame, ts.ROBOT_NODES)
    capture_scene(page, frame, artifacts, "navigation-01-open", SCENE_BOX, robot=False)
    assert len(requests) == 1, requests
    # the one address is the one with the software renderer's resolution (headless, no GPU)
    assert f"/viewer/{design['id']}/?fixedDpr=" in requests[0]
    assert "fixedDpr=" in frame.url

    # a reload (the renderer's name already known) opens it once again
    page.reload()
    frame = viewer_frame(page)
    wait_for_scene(frame, ts.ROBOT_NODES)
    assert len(requests) == 2, requests
    assert requests[1] == requests[0]
    capture_scene(page, frame, artifacts, "navigation-02-reload", SCENE_BOX, robot=False)
