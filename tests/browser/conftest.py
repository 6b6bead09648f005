"""Browser tests: the real studio app in a thread, driven by Debian's Chromium via Playwright.

Chromium comes from Debian (``apt-get install chromium``), not from Playwright's downloads
(they fail on this network). Without it these tests are skipped - or fail, when
``STUDIO_REQUIRE_BROWSER=1`` (what ``make test`` sets after installing it). Screenshots go to
``test-artifacts/browser/`` (git-ignored): look at them, a green test with a black canvas is
a failed test.
"""

from __future__ import annotations

import os
import shutil
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from tests.viewer.live_app import LiveApp, serve_app

CHROMIUM = os.environ.get("STUDIO_CHROMIUM", "")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    # Chromium's own calls home are refused on this closed network; keep it on localhost.
    "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
]
ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts" / "browser"
VIEWPORT = {"width": 1280, "height": 800}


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
    path = CHROMIUM or ("/usr/bin/chromium" if os.path.isfile("/usr/bin/chromium") else None)
    path = path or shutil.which("chromium")
    if not path or not (os.path.isfile(path) and os.access(path, os.X_OK)):
        _unavailable(
            f"Chromium is not installed ({path or '/usr/bin/chromium'} not found; install it "
            "with: apt-get update && apt-get install -y chromium)"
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
        b = p.chromium.launch(executable_path=chromium_executable, args=CHROMIUM_ARGS)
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


def viewer_frame(page: Any, timeout: float = 20.0) -> Any:
    """The iframe running viser's client, once its scene tree exists."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        for frame in page.frames:
            if "/viewer/" in frame.url:
                try:
                    if frame.evaluate("() => !!window.__viserSceneTree"):
                        return frame
                except Exception:  # navigating
                    pass
        time.sleep(0.1)
    raise AssertionError("the viewer frame did not come up")


def wait_js(frame: Any, expression: str, timeout: float = 20.0, what: str = "") -> Any:
    deadline = time.monotonic() + timeout
    last: Any = None
    while time.monotonic() < deadline:
        try:
            last = frame.evaluate(expression)
        except Exception as exc:  # page still loading
            last = exc
        if last and not isinstance(last, Exception):
            return last
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what or expression!r} (last: {last!r})")


def scene_names(frame: Any) -> list[str]:
    return frame.evaluate("() => Object.keys(window.__viserSceneTree.getState())")


def wait_for_scene(frame: Any, names: tuple[str, ...], frames: int = 2) -> None:
    """Robot nodes in the tree, then ``frames`` more frames rendered with them."""
    js_names = "[" + ",".join(f"'{n}'" for n in names) + "]"
    wait_js(
        frame,
        f"() => {{ const s = window.__viserSceneTree.getState();"
        f" return {js_names}.every((n) => n in s && window.__viserMutable.nodeRefFromName[n]); }}",
        what="the robot's scene nodes",
    )
    start = frame.evaluate("() => window.__viserTestpoints.rendererInfo.render.frame")
    wait_js(
        frame,
        f"() => window.__viserTestpoints.rendererInfo.render.frame >= {start + frames}",
        what=f"{frames} rendered frames",
    )


def node_position(frame: Any, name: str) -> list[float]:
    return frame.evaluate(
        f"() => Array.from(window.__viserMutable.nodeRefFromName['{name}'].position.toArray())"
    )


def close_webgl_notice(frame: Any) -> None:
    """Close viser's "Software WebGL rendering detected" notification, if it is shown."""
    frame.evaluate(
        """() => document.querySelectorAll('.mantine-Notification-root').forEach((n) => {
            if (!n.textContent.includes('Software WebGL')) return;
            n.querySelector('button')?.click();
            n.style.display = 'none';  // skip the closing animation
        })"""
    )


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
