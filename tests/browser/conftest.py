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
from pathlib import Path
from typing import Any

import pytest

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


@pytest.fixture
def new_page(browser: Any) -> Iterator[Callable[[], Any]]:
    """Pages in fresh browser contexts (separate storage: like separate browsers)."""
    contexts = []

    def make() -> Any:
        context = browser.new_context(viewport=VIEWPORT)
        contexts.append(context)
        page = context.new_page()
        page.set_default_timeout(20_000)
        return page

    yield make
    for c in contexts:
        c.close()


@pytest.fixture(scope="session")
def artifacts() -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS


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
