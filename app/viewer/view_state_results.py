"""The rolling studio's last results, kept in this process so that a reload shows them at once.

A reload restores the run or gait the user was looking at (:mod:`app.viewer.view_state`).
The tracked robot's run takes tens of milliseconds and is simply run again; a rolling run
takes up to about a second on a loaded machine (a square or circular path) and its arrays
are far too large for the browser's storage (hundreds of kB each). So each session hands
its shown result to :data:`RESULTS`, keyed by the design, the request and the robot (the
design without its studio set-up): a reload in the same server process takes it from
there — it is exactly what running the request again would give, the runs being
deterministic — and only after a restart does the request run again.

Bounded: at most :data:`MAX_RESULTS` results and :data:`MAX_BYTES` of arrays, the least
recently used going first. A deleted design's results go when its studio is next opened
and finds it gone (:meth:`ResultCache.drop`), or when the bound pushes them out.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import threading
from collections import OrderedDict
from typing import Any

import numpy as np

MAX_RESULTS = 16
MAX_BYTES = 64 * 2**20


def result_key(design_id: str, kind: str, request: dict[str, Any], robot: Any) -> str:
    """A result's key: the design, the kind, the request and the robot (``RollingDesign``
    without its set-up: a set-up edit leaves the results alone, a robot edit does not)."""
    parts = (
        design_id,
        kind,
        json.dumps(request, sort_keys=True),
        json.dumps(robot.model_dump(mode="json", exclude={"setup"}), sort_keys=True),
    )
    return hashlib.sha256("\0".join(parts).encode()).hexdigest()


def nbytes(result: Any) -> int:
    """The bytes of a result's arrays (its fields, and lists of arrays such as polygons)."""
    total = 0
    for field in dataclasses.fields(result):
        value = getattr(result, field.name)
        values = value if isinstance(value, list | tuple) else (value,)
        total += sum(v.nbytes for v in values if isinstance(v, np.ndarray))
    return total


class ResultCache:
    """Least recently used results, bounded by count and bytes; thread-safe."""

    def __init__(self, max_results: int = MAX_RESULTS, max_bytes: int = MAX_BYTES) -> None:
        self.max_results = max_results
        self.max_bytes = max_bytes
        self._items: OrderedDict[str, tuple[str, Any, int]] = OrderedDict()
        self._bytes = 0
        self._lock = threading.Lock()

    def __len__(self) -> int:
        return len(self._items)

    @property
    def bytes(self) -> int:
        return self._bytes

    def put(self, design_id: str, key: str, result: Any) -> None:
        size = nbytes(result)
        if size > self.max_bytes:
            return
        with self._lock:
            old = self._items.pop(key, None)
            if old is not None:
                self._bytes -= old[2]
            self._items[key] = (design_id, result, size)
            self._bytes += size
            while len(self._items) > self.max_results or self._bytes > self.max_bytes:
                _, (_, _, freed) = self._items.popitem(last=False)
                self._bytes -= freed

    def get(self, key: str) -> Any:
        with self._lock:
            item = self._items.get(key)
            if item is None:
                return None
            self._items.move_to_end(key)
            return item[1]

    def drop(self, design_id: str) -> None:
        """Forget a design's results (it was deleted)."""
        with self._lock:
            for key in [k for k, item in self._items.items() if item[0] == design_id]:
                self._bytes -= self._items.pop(key)[2]


RESULTS = ResultCache()
