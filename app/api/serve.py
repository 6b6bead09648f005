"""uvicorn serving the studio app, stopping in order.

Told to stop (SIGTERM, Ctrl-C), uvicorn lets the requests in flight finish for
``shutdown_timeout_s``, cancels the rest (a bare 500) and then runs the app's lifespan
shutdown, which stops every worker process. :class:`StudioServer` first closes the heavy
pools: waiting heavy requests answer 503 at once and running ones are stopped within the
grace period, with a 503 and before uvicorn's cancel.

Once the app has started and its kernels are warm, the start-up heap is frozen
(:mod:`app.api.heap`): full garbage collections then skip it.
"""

from __future__ import annotations

import math

import uvicorn

from app.api.heap import freeze_after
from app.api.heavy import close_pools
from app.api.limits import server_limits
from app.core.config import Settings
from app.core.tracked.warmup import warm_in_background


class StudioServer(uvicorn.Server):
    def __init__(self, config: uvicorn.Config, grace_s: float) -> None:
        super().__init__(config)
        self.grace_s = grace_s

    async def startup(self, sockets: list | None = None) -> None:
        await super().startup(sockets)
        freeze_after(warm_in_background())  # the lifespan started the warm-up: this waits for it

    def handle_exit(self, sig: int, frame: object) -> None:
        close_pools(self.grace_s)
        super().handle_exit(sig, frame)  # type: ignore[arg-type]


def serve(settings: Settings) -> None:
    grace = math.ceil(settings.shutdown_timeout_s)
    config = uvicorn.Config(
        "app.api.main:create_app",
        factory=True,
        host=settings.host,
        port=settings.port,
        workers=1,  # one only: each worker would start its own viser server
        log_level="info",
        timeout_graceful_shutdown=grace,
        **server_limits(settings),
    )
    StudioServer(config, grace_s=max(0.0, grace - 1.0)).run()
