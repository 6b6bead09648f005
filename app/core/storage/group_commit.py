"""Group commit: one writer thread runs every write of the process, many per transaction.

SQLite has one writer at a time and, with ``synchronous=FULL``, a commit costs an fsync.
Thirty-two request threads each opening its own ``BEGIN IMMEDIATE`` took turns through
SQLite's busy handler, which sleeps and retries with growing waits and no fairness: 170
saves/s with p99 ≈ 3 s.  Here the requests queue their write (a function of a connection);
the writer thread takes all that are waiting (up to ``max_batch``), runs them in one
transaction and commits once.  Each write's own failure (a revision conflict, a full store)
reaches its caller only: the batch is then rolled back and run again with each write in its
own SAVEPOINT, whose rollback undoes that write alone, and the others are committed
together (writes rarely fail, and a savepoint per write costs the writer a third of its
time), so a write may run twice: it must depend on the database only.  A caller's call
returns only after the commit that holds its write (durability unchanged: nothing
acknowledged can be lost), in the order queued (no starvation).  SAVEPOINT is standard SQL, so the writer works on any dialect.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable
from concurrent.futures import Future
from typing import Any, TypeVar

import sqlalchemy as sa
from sqlalchemy.engine import Engine

from app.core.storage.engine import WRITE

T = TypeVar("T")

#: Most writes committed together (bounds one transaction's length and the WAL's growth).
MAX_BATCH = 64


class StoreClosed(RuntimeError):
    """The store was closed before the write ran."""


class GroupCommitWriter:
    """``run(op)`` runs ``op(connection)`` in the writer thread inside a write transaction
    (its own savepoint) and returns its result once that transaction is committed;
    ``submit(op)`` queues it and returns a future of that result."""

    def __init__(self, engine: Engine, *, max_batch: int = MAX_BATCH) -> None:
        self._engine = engine
        self._max_batch = max_batch
        self._queue: queue.SimpleQueue[tuple[Callable[[sa.Connection], Any], Future] | None] = (
            queue.SimpleQueue()
        )
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self._closed = False

    def run(self, op: Callable[[sa.Connection], T]) -> T:
        return self.submit(op).result()

    def submit(self, op: Callable[[sa.Connection], T]) -> Future[T]:
        """Queue ``op``; the future holds its result (or exception) once its transaction is
        committed. The caller does not wait: an event loop awaits the future instead of
        holding a worker thread for the length of the commit."""
        future: Future[T] = Future()
        with self._lock:
            if self._closed:
                raise StoreClosed("the design store is closed")
            if self._thread is None:
                self._thread = threading.Thread(
                    target=self._loop, name="design-writer", daemon=True
                )
                self._thread.start()
            self._queue.put((op, future))
        return future

    def close(self) -> None:
        """Write what is queued, then stop the thread."""
        with self._lock:
            self._closed = True
            thread = self._thread
            if thread is not None:
                self._queue.put(None)
        if thread is not None:
            thread.join()

    def _loop(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            batch = [item]
            last = False
            while len(batch) < self._max_batch:
                try:
                    item = self._queue.get_nowait()
                except queue.Empty:
                    break
                if item is None:
                    last = True
                    break
                batch.append(item)
            self._commit(batch)
            if last:
                return

    def _commit(self, batch: list[tuple[Callable[[sa.Connection], Any], Future]]) -> None:
        ops, futures = [], []
        for op, future in batch:
            if future.set_running_or_notify_cancel():  # not cancelled while it waited
                ops.append(op)
                futures.append(future)
        outcomes: list[tuple[Any, BaseException | None]] = []
        try:
            if not self._run(ops, outcomes, careful=len(ops) == 1):
                outcomes.clear()  # a write failed: none of the batch was kept; again, carefully
                self._run(ops, outcomes, careful=True)
        except Exception as exc:  # noqa: BLE001 - connect, BEGIN or COMMIT failed: nothing written
            for i, future in enumerate(futures):
                own = outcomes[i][1] if i < len(outcomes) else None
                future.set_exception(own or exc)
            return
        for future, (result, exc) in zip(futures, outcomes, strict=True):
            if exc is None:
                future.set_result(result)
            else:
                future.set_exception(exc)

    def _run(
        self,
        ops: list[Callable[[sa.Connection], Any]],
        outcomes: list[tuple[Any, BaseException | None]],
        *,
        careful: bool,
    ) -> bool:
        """Run ``ops`` in one transaction and commit, their outcomes in ``outcomes``.

        ``careful``: each op in its own savepoint (its failure rolls back its writes only).
        Otherwise no savepoints (two statements and their compilation less per write, about
        a third of the writer's time): the first failure rolls the whole transaction back and
        this returns False, for the caller to run the batch again carefully. A lone op needs
        no savepoint: its failure is the transaction's."""
        with self._engine.connect().execution_options(**WRITE) as conn, conn.begin() as tx:
            for op in ops:
                if careful and len(ops) > 1:
                    try:
                        with conn.begin_nested():
                            outcomes.append((op(conn), None))
                    except Exception as exc:  # noqa: BLE001 - this write's own failure
                        outcomes.append((None, exc))
                    continue
                try:
                    outcomes.append((op(conn), None))
                except Exception as exc:  # noqa: BLE001 - handed back below
                    tx.rollback()
                    if len(ops) > 1:
                        return False
                    outcomes.append((None, exc))
        return True
