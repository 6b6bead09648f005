"""How a browser client draws the 3D view: cheaper where the browser has no GPU.

viser's client redraws the scene after every update (for a quarter of a second) and once a
second when idle, and it applies updates at the start of a frame: the cost of one frame is
the unit of the studio's latency. With software WebGL (SwiftShader, llvmpipe: headless
Chromium, machines without a GPU driver) that cost is paid by the CPU, per pixel drawn, and
the page's main thread waits for it (Chromium reads every WebGL frame back for its software
compositor): an update that arrives while a frame is drawn waits for it, is applied at the
start of the next frame and is on screen in the one after, so it takes two to three frames.
Measured on the tracked studio's default view (2 cores, headless Chromium), browser CPU
per frame, nearly all of it in the GPU process where SwiftShader draws:

* at half resolution with viser's defaults: ~165 ms, of which ~85 ms for the shadows of
  viser's default lights (three cascaded 1024² shadow maps drawn every frame, sampled with
  PCF by every lit pixel);
* without those shadows: ~75 ms; at 0.4 of the CSS resolution (the studio page's setting
  under software WebGL, :file:`static/studio.html`): ~55-60 ms. What is left is shading per
  pixel: the robot's parts ~25 ms (it fills a third of the framed view), the pipe wall
  ~19 ms, ground grid, background and lights ~14 ms. Neither the triangle count (~3000) nor
  the pipe's transparency matters; a cheaper material (toon) would save ~8 ms per surface
  but draws the pipe as a flat band, and without viser's default lights ~3 ms.

The studio page tells the server (``?webgl=software`` on the viewer's websocket, see
:mod:`app.viewer.routing`); such a client gets its default lights without shadows. With a
GPU, nothing changes.
"""

from __future__ import annotations

from typing import Any


def configure_client_rendering(client: Any, *, software_webgl: bool) -> None:
    """Set up what ``client`` draws before its scene is built."""
    if software_webgl:
        client.scene.configure_default_lights(enabled=True, cast_shadow=False)
