"""The server's start-up heap, kept out of the garbage collector's way.

Once started, the server holds about 300 000 objects that live as long as it does: the
imported libraries (numpy, scipy, sympy, SQLAlchemy, pydantic's schemas), numba's compiled
kernels, the app and its routes. CPython's full (generation 2) collection visits every one of
them, with the event loop stopped: under load, one took 60-300 ms every two seconds, and each
request in flight then waited that long (the tail of every route's latency). After the
kernels' warm-up they are collected once and frozen (``gc.freeze``: a permanent generation
that collections skip); the objects requests allocate are collected as before.
"""

from __future__ import annotations

import gc
import logging
import threading

log = logging.getLogger(__name__)


def freeze_startup_heap() -> int:
    """Collect the garbage of start-up, then freeze what lives on; how many objects are frozen."""
    gc.collect()
    gc.freeze()
    return gc.get_freeze_count()


def freeze_after(warm_up: threading.Thread) -> threading.Thread:
    """:func:`freeze_startup_heap` in a daemon thread once ``warm_up`` (the kernels' warm-up,
    whose compiler leaves thousands of objects behind) has finished."""

    def run() -> None:
        warm_up.join()
        log.info("start-up heap frozen: %d objects", freeze_startup_heap())

    thread = threading.Thread(target=run, name="heap-freeze", daemon=True)
    thread.start()
    return thread
