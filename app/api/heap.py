"""The server's start-up heap, kept out of the garbage collector's way.

Once started, the server holds about 300 000 objects that live as long as it does: the
imported libraries (numpy, scipy, sympy, SQLAlchemy, pydantic's schemas), numba's compiled
kernels, the app and its routes. CPython's full (generation 2) collection visits every one of
them, with the event loop stopped: under load, one took 60-300 ms every two seconds, and each
request in flight then waited that long (the tail of every route's latency). After the
kernels' warm-up they are collected once and frozen (``gc.freeze``: a permanent generation
that collections skip); the objects requests allocate are collected as before.

The youngest generation is then collected after :data:`YOUNG_THRESHOLD` more objects than
were freed, not CPython's 700: a request validating a design holds a few hundred objects at
once, so 32 requests in flight set off about 55 young collections a second (and a tenth
as many of the middle generation), 4-6 % of the server's time; almost every object of a
request is freed when it ends, so with the wider threshold a young collection is rare (two in
a 14 s run). Cyclic garbage waits at most that many allocations to be collected.
"""

from __future__ import annotations

import gc
import logging
import threading

log = logging.getLogger(__name__)

#: Allocations (net of those freed) that set off a collection of the youngest generation.
YOUNG_THRESHOLD = 10_000


def freeze_startup_heap() -> int:
    """Collect the garbage of start-up, then freeze what lives on; how many objects are frozen."""
    gc.collect()
    gc.freeze()
    return gc.get_freeze_count()


def widen_young_generation() -> None:
    """Collect the youngest generation after :data:`YOUNG_THRESHOLD` allocations."""
    _, middle, old = gc.get_threshold()
    gc.set_threshold(YOUNG_THRESHOLD, middle, old)


def freeze_after(warm_up: threading.Thread) -> threading.Thread:
    """:func:`freeze_startup_heap` and :func:`widen_young_generation` in a daemon thread once
    ``warm_up`` (the kernels' warm-up, whose compiler leaves thousands of objects behind) has
    finished."""

    def run() -> None:
        warm_up.join()
        log.info("start-up heap frozen: %d objects", freeze_startup_heap())
        widen_young_generation()

    thread = threading.Thread(target=run, name="heap-freeze", daemon=True)
    thread.start()
    return thread
