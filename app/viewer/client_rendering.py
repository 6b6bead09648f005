"""How a browser client draws the 3D view: cheaper where the browser has no GPU.

viser's client redraws the scene after every update (for a quarter of a second) and once a
second when idle, and it applies updates at the start of a frame: the cost of one frame is
the unit of the studio's latency. With software WebGL (SwiftShader, llvmpipe: headless
Chromium, machines without a GPU driver) that cost is paid by the CPU, per pixel drawn.
Measured on the tracked studio's default view (half resolution, 2 cores), CPU per frame:

* viser's default lights cast shadows from three cascaded 1024² shadow maps, re-drawn every
  frame and sampled (PCF) by every lit pixel: ~85 of ~160 ms;
* what is left: the pipe wall (transparent, large on screen), the robot's parts, the ground
  grid, each shaded per pixel.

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
