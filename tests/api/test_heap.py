"""The start-up heap is frozen once the warm-up is over: garbage first collected, live objects
skipped by later collections, new garbage still collected; the youngest generation's
threshold is then widened."""

from __future__ import annotations

import gc
import threading
import weakref

from app.api.heap import YOUNG_THRESHOLD, freeze_after


class Node:
    def __init__(self) -> None:
        self.me = self  # a cycle: only the collector frees it


def test_the_heap_is_frozen_after_the_warm_up_with_its_garbage_collected_first():
    release = threading.Event()
    warm_up = threading.Thread(target=release.wait, daemon=True)
    warm_up.start()
    live = [Node() for _ in range(1000)]
    dead = weakref.ref(Node())  # garbage of start-up
    frozen_before = gc.get_freeze_count()
    thresholds = gc.get_threshold()
    freezing = freeze_after(warm_up)
    try:
        freezing.join(0.2)
        assert freezing.is_alive()  # still warming up: nothing frozen yet
        assert gc.get_freeze_count() == frozen_before
        assert gc.get_threshold() == thresholds
        release.set()
        freezing.join(30)
        assert not freezing.is_alive()
        assert dead() is None  # collected, not frozen
        assert gc.get_freeze_count() >= frozen_before + len(live)
        later = weakref.ref(Node())
        gc.collect()
        assert later() is None  # garbage made after the freeze is collected as before
        assert gc.get_threshold() == (YOUNG_THRESHOLD, *thresholds[1:])
    finally:
        gc.unfreeze()
        gc.set_threshold(*thresholds)
