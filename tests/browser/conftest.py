"""Browser tests: the real studio app in a thread, driven by Debian's Chromium via Playwright.

Chromium comes from Debian (``apt-get install chromium``), not from Playwright's downloads
(they fail on this network). Without it these tests are skipped - or fail, when
``STUDIO_REQUIRE_BROWSER=1`` (what ``make test`` sets after installing it). Screenshots go to
``test-artifacts/browser/`` (git-ignored): look at them, a green test with a black canvas is
a failed test.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from app.viewer import rolling_scene as rs
from app.viewer import tracked_fit_scene as fs
from app.viewer import tracked_scene as ts
from tests.support.browser_support import (  # noqa: F401 - the tests import them from here
    VIEWPORT,
    chromium_path,
    close_webgl_notice,
    launch,
    node_position,
    viewer_frame,
    wait_for_scene,
    wait_js,
)
from tests.support.live import LiveApp, serve_app
from tests.viewer.fake_browser import wait_for

CHROMIUM = os.environ.get("STUDIO_CHROMIUM", "")
ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts" / "browser"


def _unavailable(reason: str) -> None:
    if os.environ.get("STUDIO_REQUIRE_BROWSER") == "1":
        pytest.fail(
            f"browser tests required (STUDIO_REQUIRE_BROWSER=1) but {reason}", pytrace=False
        )
    pytest.skip(
        f"browser tests skipped: {reason} (set STUDIO_REQUIRE_BROWSER=1 to make this an error)"
    )


@pytest.fixture(scope="session")
def chromium_executable() -> str:
    # STUDIO_CHROMIUM names the binary explicitly; otherwise Debian's package.
    path = chromium_path()
    if path is None:
        _unavailable(
            f"Chromium is not installed ({CHROMIUM or '/usr/bin/chromium'} not found; install "
            "it with: apt-get update && apt-get install -y chromium)"
        )
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        _unavailable("the Python package 'playwright' is not installed")
    return path


@pytest.fixture(scope="session")
def live(chromium_executable: str) -> Iterator[LiveApp]:
    with serve_app() as app:
        yield app


@pytest.fixture(scope="session")
def browser(chromium_executable: str) -> Iterator[Any]:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = launch(p, chromium_executable)
        try:
            yield b
        finally:
            b.close()


#: Playwright's default wait (ms) on a page: what the studio may take on a loaded machine (the
#: page shares two cores with the server, the suite and software WebGL), not a timing check.
PAGE_TIMEOUT_MS = 60_000


@pytest.fixture
def new_page(browser: Any) -> Iterator[Callable[[], Any]]:
    """Pages in fresh browser contexts (separate storage: like separate browsers)."""
    contexts = []

    def make() -> Any:
        context = browser.new_context(viewport=VIEWPORT)
        contexts.append(context)
        page = context.new_page()
        page.set_default_timeout(PAGE_TIMEOUT_MS)
        return page

    yield make
    for c in contexts:
        c.close()


@pytest.fixture(scope="session")
def artifacts() -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS


# -- a design open in the studio -------------------------------------------------------------

#: The scene nodes that say a family's robot is drawn: the tracked robot in its pipe, the
#: rolling quadrupeds' shell and legs.
ROBOT_DRAWN = {
    "tracked": ts.ROBOT_NODES + (fs.NODE_PIPE,),
    "sqr": (rs.NODE_LOWER, rs.NODE_LEGS),
    "cqr": (rs.NODE_LOWER, rs.NODE_LEGS),
}
#: The preset a new design of each family starts from.
DEFAULT_PRESET = {"tracked": "paper-section-8", "sqr": "sqr-default", "cqr": "cqr-default"}


@dataclass
class Studio:
    """A design open in the studio: the design as the API gave it, the page, the viewer's
    frame (the robot drawn in it) and the server's session of that page (its view built)."""

    design: dict[str, Any]
    page: Any
    frame: Any
    session: Any


def studio_session(
    live: LiveApp, design_id: str, where: Callable[[Any], bool] | None = None
) -> Any:
    """The newest of the design's viewer sessions whose view is built (and, with ``where``,
    that satisfies it), once there is one. ``session.view`` is set before its GUI is built:
    ``built`` says the build has ended."""
    return wait_for(
        lambda: next(
            (
                s
                for s in reversed(list(live.viewer.sessions().values()))
                if s.design_id == design_id
                and s.built.is_set()
                and s.view
                and (where is None or where(s))
            ),
            None,
        ),
        what="the design's session",
    )


def create_design(live: LiveApp, name: str, family: str = "tracked", preset: str | None = None):
    """A new stored design of ``family`` from ``preset`` (the family's default preset)."""
    body = {"name": name, "family": family, "preset": preset or DEFAULT_PRESET[family]}
    status, design = live.request("POST", "/api/designs", body)
    assert status == 201, design
    return design


@pytest.fixture
def open_studio(live: LiveApp, new_page: Callable[[], Any]) -> Callable[..., Studio]:
    """``open_studio(name, family=..., preset=...)``: a new design opened in the studio of a
    fresh browser context, once its robot is drawn (the family's :data:`ROBOT_DRAWN`, or
    ``nodes``) and the server's session is built; ``design=`` opens a stored one instead.
    ``timeout_ms`` is the page's default timeout for tests that wait on long runs."""

    def open_(
        name: str = "Test design",
        *,
        family: str = "tracked",
        preset: str | None = None,
        design: dict[str, Any] | None = None,
        nodes: tuple[str, ...] | None = None,
        timeout_ms: float | None = None,
    ) -> Studio:
        if design is None:
            design = create_design(live, name, family, preset)
        page = new_page()
        if timeout_ms is not None:
            page.set_default_timeout(timeout_ms)
        page.goto(f"{live.base_url}/studio/{design['id']}")
        frame = viewer_frame(page)
        wait_for_scene(frame, nodes or ROBOT_DRAWN[design["family"]])
        return Studio(design, page, frame, studio_session(live, design["id"]))

    return open_


# -- helpers used by the tests -------------------------------------------------------------


def _scene_problem(path: Path, box: tuple[int, int, int, int], robot: bool) -> str | None:
    """Why the 3D area of a screenshot does not show the scene (``None``: it does)."""
    from PIL import Image

    with Image.open(path) as img:
        region = img.convert("RGB").crop(box)
        pixels = list(region.get_flattened_data())
    black = sum(1 for r, g, b in pixels if r + g + b < 40) / len(pixels)
    colours = len({(r >> 4, g >> 4, b >> 4) for r, g, b in pixels})
    orange = sum(1 for r, g, b in pixels if r > 170 and 100 < g < 200 and b < 110)
    if black > 0.5:
        return f"{black:.0%} of the scene area is black"
    if colours < 20:
        return f"only {colours} colours in the scene area (blank canvas?)"
    if robot and orange < 300:
        return f"the robot's body is not visible ({orange} body-coloured pixels)"
    return None


def capture_scene(
    page: Any,
    frame: Any,
    artifacts: Path,
    name: str,
    box: tuple[int, int, int, int],
    *,
    robot: bool = True,
    timeout: float = 15.0,
) -> Path:
    """Screenshot ``name`` once the 3D area shows the scene (software WebGL draws on demand
    and the first lit frames take a few seconds); fail with the reason otherwise."""
    path = artifacts / f"{name}.png"
    deadline = time.monotonic() + timeout
    while True:
        close_webgl_notice(frame)
        page.screenshot(path=str(path))
        problem = _scene_problem(path, box, robot)
        if problem is None:
            return path
        if time.monotonic() > deadline:
            raise AssertionError(f"{path.name}: {problem}")
        time.sleep(0.3)


def screenshot(page: Any, artifacts: Path, name: str) -> Path:
    path = artifacts / f"{name}.png"
    page.screenshot(path=str(path))
    return path
