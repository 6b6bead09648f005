"""Driving the studio in Debian's Chromium (Playwright): for the browser tests and benchmarks.

The launch flags and the helpers that read viser 1.1.1's client state in the page. Playwright is a test dependency: nothing here
imports it; the helpers take Playwright's page and frame objects, and :func:`launch` imports
it when called.
"""

from __future__ import annotations

import os
import shutil
import time
from typing import Any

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
VIEWPORT = {"width": 1280, "height": 800}


def chromium_path() -> str | None:
    """The Chromium binary: ``STUDIO_CHROMIUM`` if set, else Debian's package; ``None`` when
    it is not an executable file."""
    path = os.environ.get("STUDIO_CHROMIUM", "")
    path = path or ("/usr/bin/chromium" if os.path.isfile("/usr/bin/chromium") else None)
    path = path or shutil.which("chromium")
    if path and os.path.isfile(path) and os.access(path, os.X_OK):
        return path
    return None


def launch(playwright: Any, executable: str | None = None) -> Any:
    """Chromium (headless, the flags above) from a started ``sync_playwright()``."""
    executable = executable or chromium_path()
    if executable is None:
        raise RuntimeError(
            "Chromium is not installed (apt-get update && apt-get install -y chromium)"
        )
    return playwright.chromium.launch(executable_path=executable, args=CHROMIUM_ARGS)


def viewer_frame(page: Any, timeout: float = 60.0) -> Any:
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


def wait_js(frame: Any, expression: str, timeout: float = 60.0, what: str = "") -> Any:
    """Evaluate ``expression`` in ``frame`` until it is truthy and return that value (the
    bound is what a loaded machine with software WebGL may take, not a timing check)."""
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
