"""A process pool with a bounded queue and a hard time budget per task.

``concurrent.futures.ProcessPoolExecutor`` queues without limit and cannot stop one task
that runs too long. :class:`BoundedPool` can:

* ``submit`` refuses with :class:`PoolBusy` (and a ``retry_after`` estimate in seconds) when
  ``workers + max_queue`` tasks are already waiting or running;
* a task that waited longer than ``queue_timeout_s`` for a worker fails with ``PoolBusy`` too;
* a task that runs longer than its ``timeout_s`` fails with :class:`TaskTimeout` and its
  worker process is killed (SIGKILL) and replaced, so the core is free again at once;
* ``abandon(future)`` gives a task up (its client went away): dropped if it waits, its
  worker killed and replaced if it runs (:class:`TaskAbandoned`);
* ``close(grace_s)`` refuses new tasks and fails the waiting ones at once, and stops the
  running ones after ``grace_s``; ``shutdown`` kills every worker: no child process outlives
  the pool.

One dispatcher thread per worker process feeds it one task at a time through a pipe and waits
for the answer; each worker also watches a second pipe and exits when the pool's end of it
closes (the parent died), so a killed server leaves no orphan computing on. Workers run at a
lower CPU priority (``nice``), so that on a busy machine the server answering the cheap
requests comes first. Workers start with
the ``forkserver`` method (forking a threaded server is unsafe) and ignore SIGINT/SIGTERM: the
pool stops them. Tasks are ``(function, args, kwargs)`` of importable functions; results and
exceptions travel by pickle (an exception that cannot be pickled arrives as a
``RuntimeError`` naming it).
"""

from __future__ import annotations

import importlib
import logging
import math
import multiprocessing
import os
import pickle
import queue
import signal
import threading
import time
from collections.abc import Callable, Iterable
from concurrent.futures import Future
from dataclasses import dataclass, field
from multiprocessing.connection import Connection
from multiprocessing.reduction import ForkingPickler
from typing import Any

log = logging.getLogger(__name__)

#: How often a dispatcher waiting on a task looks whether the pool is shutting down (s).
POLL_S = 0.1
#: Longest a new worker may take to import its modules and say it is ready (s).
START_TIMEOUT_S = 120.0


class PoolBusy(RuntimeError):
    """Every worker is busy and the queue is full (or the task waited too long)."""

    def __init__(self, message: str, retry_after: int) -> None:
        super().__init__(message, retry_after)
        self.message = message
        self.retry_after = retry_after

    def __str__(self) -> str:
        return self.message


class TaskTimeout(RuntimeError):
    """The task ran past its time budget and its worker was killed."""

    def __init__(self, budget_s: float) -> None:
        super().__init__(budget_s)
        self.budget_s = budget_s

    def __str__(self) -> str:
        return f"the computation took longer than its budget of {self.budget_s:g} s and was stopped"


class PoolClosed(RuntimeError):
    """The pool was shut down before the task finished."""


class TaskAbandoned(RuntimeError):
    """The caller gave the task up (``abandon``) before it finished."""


class WorkerDied(RuntimeError):
    """The worker process running the task ended without an answer."""


def _portable(exc: BaseException) -> BaseException:
    """``exc`` if it survives a pickle round trip, else a ``RuntimeError`` naming it."""
    try:
        pickle.loads(pickle.dumps(exc))
        return exc
    except Exception:  # noqa: BLE001 - any failure to pickle
        return RuntimeError(f"{type(exc).__name__}: {exc}")


def _watch_parent(alive: Connection) -> None:
    try:
        alive.recv()
    except (EOFError, OSError):
        pass
    os._exit(0)


def _worker_main(tasks: Connection, alive: Connection, preload: tuple[str, ...], nice: int) -> None:
    """Runs in the worker process: answer tasks until the pipe closes."""
    if nice:
        os.nice(nice)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    threading.Thread(target=_watch_parent, args=(alive,), daemon=True).start()
    for name in preload:  # imports paid once at start, not by the first request
        importlib.import_module(name)
    tasks.send(("ready", None))
    while True:
        try:
            fn, args, kwargs = tasks.recv()
        except (EOFError, OSError):
            return
        try:
            answer = ("ok", fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 - sent back to the caller
            answer = ("error", _portable(exc))
        try:
            tasks.send(answer)
        except (pickle.PicklingError, TypeError, AttributeError) as exc:
            tasks.send(("error", RuntimeError(f"the result could not be sent back: {exc}")))
        except (BrokenPipeError, OSError):
            return


@dataclass
class _Task:
    fn: Callable[..., Any]
    args: tuple
    kwargs: dict
    timeout_s: float
    future: Future = field(default_factory=Future)
    queued_at: float = field(default_factory=time.monotonic)
    abandoned: threading.Event = field(default_factory=threading.Event)


class _Worker:
    """One worker process and the pipes to it (started on first use, replaced when killed)."""

    def __init__(self, ctx: Any, preload: tuple[str, ...], nice: int) -> None:
        self._ctx = ctx
        self._preload = preload
        self._nice = nice
        self.process: Any = None
        self._tasks: Connection | None = None
        self._alive: Connection | None = None

    def ensure(self, stop_at: Callable[[], float]) -> None:
        """A running, ready worker (``PoolClosed`` if the pool closes while it starts)."""
        if self.process is not None and self.process.is_alive():
            return
        self.stop()
        ours, theirs = self._ctx.Pipe(duplex=True)
        alive_r, alive_w = self._ctx.Pipe(duplex=False)
        self.process = self._ctx.Process(
            target=_worker_main, args=(theirs, alive_r, self._preload, self._nice), daemon=True
        )
        self.process.start()
        theirs.close()
        alive_r.close()
        self._tasks, self._alive = ours, alive_w
        deadline = time.monotonic() + START_TIMEOUT_S
        while not ours.poll(POLL_S):
            if time.monotonic() >= min(deadline, stop_at()):
                self.stop()
                if time.monotonic() >= stop_at():
                    raise PoolClosed("the server is shutting down")
                raise WorkerDied("a worker process did not start")
        if ours.recv()[0] != "ready":
            self.stop()
            raise WorkerDied("a worker process did not start")

    def run(self, task: _Task, stop_at: Callable[[], float]) -> tuple[str, Any]:
        """Send ``task`` and wait for its answer; kill the process past the budget."""
        assert self._tasks is not None
        try:
            payload = ForkingPickler.dumps((task.fn, task.args, task.kwargs))
        except Exception as exc:  # noqa: BLE001 - the worker is untouched
            return "error", RuntimeError(f"the task could not be sent to a worker: {exc}")
        self._tasks.send_bytes(payload)
        deadline = time.monotonic() + task.timeout_s
        while True:
            left = deadline - time.monotonic()
            if time.monotonic() >= stop_at():
                self.stop()
                return "error", PoolClosed("the server is shutting down")
            if left <= 0:
                self.stop()
                return "error", TaskTimeout(task.timeout_s)
            if task.abandoned.is_set():
                self.stop()
                return "error", TaskAbandoned("the task was given up before it finished")
            try:
                if self._tasks.poll(min(left, POLL_S)):
                    return self._tasks.recv()
            except (EOFError, OSError):
                self.stop()
                return "error", WorkerDied("the worker process ended without an answer")

    def stop(self) -> None:
        """Kill the process (if any) and close the pipes."""
        if self.process is not None:
            if self.process.pid is not None:  # started
                if self.process.is_alive():
                    self.process.kill()
                self.process.join(5)
            self.process = None
        for conn in (self._tasks, self._alive):
            if conn is not None:
                conn.close()
        self._tasks = self._alive = None


class BoundedPool:
    """``workers`` processes, at most ``max_queue`` tasks waiting, each task bounded in time."""

    def __init__(
        self,
        workers: int,
        max_queue: int,
        *,
        queue_timeout_s: float = 60.0,
        preload: Iterable[str] = (),
        start_method: str = "forkserver",
        nice: int = 10,
    ) -> None:
        if workers < 1 or max_queue < 0:
            raise ValueError("workers must be >= 1 and max_queue >= 0")
        self.workers = workers
        self.max_queue = max_queue
        self.queue_timeout_s = queue_timeout_s
        self._ctx = multiprocessing.get_context(start_method)
        self._preload = tuple(preload)
        self._nice = nice
        self._queue: queue.SimpleQueue[_Task | None] = queue.SimpleQueue()
        self._lock = threading.Lock()
        self._in_flight = 0
        self._mean_s = 1.0  # running mean of task durations, for Retry-After
        self._stopping = threading.Event()
        self._stop_at = math.inf  # when running tasks are stopped (set by close)
        self._threads: list[threading.Thread] = []
        self._slots: list[_Worker] = []
        self._tasks: dict[Future, _Task] = {}  # waiting or running, for abandon

    # -- use ------------------------------------------------------------------------------

    @property
    def in_flight(self) -> int:
        """Tasks waiting or running."""
        return self._in_flight

    def retry_after(self) -> int:
        """Seconds until a worker is likely free for a new task (1 at least)."""
        waves = max(1, math.ceil(self._in_flight / self.workers))
        return max(1, min(3600, math.ceil(waves * self._mean_s)))

    def submit(self, fn: Callable[..., Any], *args: Any, timeout_s: float, **kwargs: Any) -> Future:
        """Queue ``fn(*args, **kwargs)``; ``PoolBusy`` at once when the queue is full."""
        with self._lock:
            if self._stopping.is_set():
                raise PoolClosed("the pool is shut down")
            if self._in_flight >= self.workers + self.max_queue:
                raise PoolBusy(
                    f"all {self.workers} workers are busy and {self.max_queue} requests wait",
                    self.retry_after(),
                )
            self._in_flight += 1
            self._start()
            # queued under the lock: a close() cannot put its stop markers ahead of it
            task = _Task(fn, args, kwargs, timeout_s)
            self._tasks[task.future] = task
            task.future.add_done_callback(self._finished)
            self._queue.put(task)
        return task.future

    def abandon(self, future: Future) -> None:
        """The caller no longer wants ``future``'s result (its client went away): a waiting
        task is dropped, a running one is stopped within ``POLL_S`` (its worker killed and
        replaced, as past its budget), so that the core is free for the next request."""
        if future.cancel():  # still waiting
            return
        with self._lock:
            task = self._tasks.get(future)
        if task is not None:
            task.abandoned.set()

    def close(self, grace_s: float = 0.0) -> None:
        """Refuse new tasks and fail the waiting ones (``PoolClosed``) now; stop the running
        ones (killing their workers) ``grace_s`` from now. Does not wait."""
        with self._lock:
            self._stopping.set()
            self._stop_at = min(self._stop_at, time.monotonic() + grace_s)
            for _ in self._threads:
                self._queue.put(None)

    def shutdown(self) -> None:
        """Fail the waiting and running tasks, kill every worker and stop the dispatchers."""
        self.close(0.0)
        with self._lock:
            threads, self._threads = self._threads, []
        for t in threads:
            t.join(10)
        while True:  # tasks queued after the dispatchers left
            try:
                task = self._queue.get_nowait()
            except queue.Empty:
                break
            if task is not None and task.future.set_running_or_notify_cancel():
                task.future.set_exception(PoolClosed("the pool is shut down"))
        for slot in self._slots:
            slot.stop()

    def pids(self) -> list[int]:
        """Process ids of the running workers."""
        return [s.process.pid for s in self._slots if s.process is not None]

    # -- inside ---------------------------------------------------------------------------

    def _finished(self, future: Future) -> None:
        with self._lock:
            self._in_flight -= 1
            self._tasks.pop(future, None)

    def _start(self) -> None:
        """Start the dispatchers (and their workers) on first use; called under the lock."""
        if self._threads:
            return
        self._slots = [_Worker(self._ctx, self._preload, self._nice) for _ in range(self.workers)]
        for i, slot in enumerate(self._slots):
            t = threading.Thread(target=self._dispatch, args=(slot,), name=f"pool-{i}", daemon=True)
            t.start()
            self._threads.append(t)

    def _dispatch(self, slot: _Worker) -> None:
        while True:
            task = self._queue.get()
            if task is None:
                break
            if not task.future.set_running_or_notify_cancel():
                continue
            if self._stopping.is_set():
                task.future.set_exception(PoolClosed("the server is shutting down"))
                continue
            if time.monotonic() - task.queued_at > self.queue_timeout_s:
                task.future.set_exception(
                    PoolBusy(
                        f"the request waited over {self.queue_timeout_s:g} s for a worker",
                        self.retry_after(),
                    )
                )
                continue
            try:
                slot.ensure(lambda: self._stop_at)
                started = time.monotonic()
                status, value = slot.run(task, lambda: self._stop_at)
                self._mean_s = 0.8 * self._mean_s + 0.2 * (time.monotonic() - started)
            except Exception as exc:  # noqa: BLE001 - starting the worker or sending failed
                slot.stop()
                status, value = "error", _portable(exc)
            if status == "ok":
                task.future.set_result(value)
            else:
                task.future.set_exception(value)
        slot.stop()
