"""A session's worker thread: the studio's runs, outside the session lock, one at a time.

A run can take seconds; holding the session lock that long would freeze every widget of the
tab. So a request only records what to do and wakes the worker; the worker reads the design
under the lock, computes without it and shows the result under it again. Requests are
coalesced: while a run is going on, new requests of a kind replace each other, and the next
pass does the latest one with the design as it is then. Kinds (the rolling studio's runs and
gaits) are served in a fixed order, one job each per pass.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

from app.viewer.callbacks import named


class RunWorker:
    """Runs the jobs a studio requests on one daemon thread (started by the first request).

    ``read(kind, request)`` runs under the session lock and returns the job's inputs (a copy
    of the design; ``None``: nothing to do); ``work(kind, inputs)`` runs outside it and shows
    its outcome through ``session.call``; ``on_busy(busy)`` (under the lock) is told when a
    job starts and ends. ``completed`` counts the jobs done, ``done`` is notified after each.
    """

    def __init__(
        self,
        session: Any,
        *,
        name: str,
        kinds: tuple[str, ...],
        read: Callable[[str, Any], Any],
        work: Callable[[str, Any], None],
        on_busy: Callable[[bool], None],
    ) -> None:
        self.session = session
        self.name = name
        self.kinds = kinds
        self._read = read
        self._work = work
        self._on_busy = on_busy
        self._pending: dict[str, Any] = {}  # kind → the latest request not yet started
        self._wanted = threading.Event()
        self.thread: threading.Thread | None = None
        self.busy = False
        self.completed = 0
        self.done = threading.Condition()

    def submit(self, kind: str, request: Any = None) -> bool:
        """Ask for a job (call it under the session lock); False if the session is closed."""
        if self.session.closed.is_set():
            return False
        self._pending[kind] = request
        self._wanted.set()
        if self.thread is None:
            self.thread = threading.Thread(target=self._loop, name=self.name, daemon=True)
            self.thread.start()
        return True

    def wake(self) -> None:
        """Wake the thread so that it sees the session closed and ends."""
        self._wanted.set()

    def _loop(self) -> None:
        closed = self.session.closed
        while not closed.is_set():
            if not self._wanted.wait(timeout=0.5):
                continue
            self._wanted.clear()
            if closed.is_set():
                break
            for kind in self.kinds:
                if closed.is_set():
                    break
                self._do(kind)

    def _take(self, kind: str) -> Any:
        if kind not in self._pending:
            return None
        return self._read(kind, self._pending.pop(kind))

    def _do(self, kind: str) -> None:
        session = self.session
        inputs = session.call(named("reading the design", lambda: self._take(kind)))
        if inputs is None:
            return
        self.busy = True
        session.call(self._on_busy, True)
        try:
            self._work(kind, inputs)
        finally:
            self.busy = False
            session.call(self._on_busy, False)
            with self.done:
                self.completed += 1
                self.done.notify_all()
