"""The bounded process pool: a full queue refuses at once, a task past its budget is stopped
(its worker killed), errors come back as the caller's exceptions, shutdown leaves no process."""

from __future__ import annotations

import os
import time

import pytest

from app.core.bounded_pool import (
    BoundedPool,
    PoolBusy,
    PoolClosed,
    TaskAbandoned,
    TaskTimeout,
)
from tests.support.processes import process_gone


def _pid() -> int:
    return os.getpid()


def _sleep(seconds: float) -> float:
    time.sleep(seconds)
    return seconds


def _fail(message: str) -> None:
    raise ValueError(message)


class _Unpicklable(Exception):
    def __init__(self, a, b):  # pickle calls cls(*args) with one arg: cannot come back
        super().__init__(f"{a}-{b}")


def _fail_oddly() -> None:
    raise _Unpicklable(1, 2)


@pytest.fixture
def pool():
    p = BoundedPool(1, 1, queue_timeout_s=60)
    yield p
    p.shutdown()


def test_runs_in_another_process_and_returns_the_result(pool):
    worker = pool.submit(_pid, timeout_s=60).result(60)
    assert worker != os.getpid() and worker in pool.pids()
    assert pool.submit(_sleep, 0.01, timeout_s=60).result(60) == 0.01


def test_a_full_queue_refuses_at_once_with_a_retry_estimate(pool):
    pool.submit(_pid, timeout_s=60).result(60)  # the worker is up
    running = pool.submit(_sleep, 3.0, timeout_s=60)
    waiting = pool.submit(_sleep, 0.0, timeout_s=60)  # workers + max_queue = 2 in flight
    with pytest.raises(PoolBusy) as busy:
        pool.submit(_sleep, 0.0, timeout_s=60)
    assert busy.value.retry_after >= 1
    assert running.result(60) == 3.0 and waiting.result(60) == 0.0
    assert pool.submit(_sleep, 0.0, timeout_s=60).result(60) == 0.0  # room again


def test_a_task_past_its_budget_is_stopped_and_its_worker_replaced(pool):
    first = pool.submit(_pid, timeout_s=60).result(60)
    with pytest.raises(TaskTimeout) as timeout:
        pool.submit(_sleep, 30.0, timeout_s=0.5).result(60)
    assert timeout.value.budget_s == 0.5 and "0.5 s" in str(timeout.value)
    assert process_gone(first)
    second = pool.submit(_pid, timeout_s=60).result(60)
    assert second != first


def test_errors_arrive_as_exceptions(pool):
    with pytest.raises(ValueError, match="bad input"):
        pool.submit(_fail, "bad input", timeout_s=60).result(60)
    with pytest.raises(RuntimeError, match="_Unpicklable: 1-2"):
        pool.submit(_fail_oddly, timeout_s=60).result(60)
    with pytest.raises(RuntimeError, match="could not be sent"):
        pool.submit(_sleep, lambda: 0, timeout_s=60).result(60)  # a lambda cannot be pickled
    assert pool.submit(_sleep, 0.0, timeout_s=60).result(60) == 0.0  # the worker survived


def test_shutdown_kills_the_workers_and_fails_what_waits():
    pool = BoundedPool(1, 4)
    pid = pool.submit(_pid, timeout_s=60).result(60)
    running = pool.submit(_sleep, 30.0, timeout_s=60)
    waiting = pool.submit(_sleep, 0.0, timeout_s=60)
    time.sleep(0.2)
    started = time.monotonic()
    pool.shutdown()
    assert time.monotonic() - started < 10
    for f in (running, waiting):
        with pytest.raises(PoolClosed):
            f.result(10)
    assert process_gone(pid)
    with pytest.raises(PoolClosed):
        pool.submit(_pid, timeout_s=60)


def test_close_refuses_new_work_and_stops_the_running_after_the_grace():
    pool = BoundedPool(1, 4)
    try:
        pid = pool.submit(_pid, timeout_s=60).result(60)
        running = pool.submit(_sleep, 30.0, timeout_s=60)
        waiting = pool.submit(_sleep, 0.0, timeout_s=60)
        time.sleep(0.2)
        pool.close(grace_s=0.5)
        with pytest.raises(PoolClosed):
            pool.submit(_pid, timeout_s=60)
        with pytest.raises(PoolClosed):
            waiting.result(10)
        with pytest.raises(PoolClosed):
            running.result(20)  # stopped after the grace, not after its 30 s
        assert process_gone(pid)
    finally:
        pool.shutdown()


def test_an_abandoned_task_frees_its_worker(pool):
    first = pool.submit(_pid, timeout_s=60).result(60)
    running = pool.submit(_sleep, 60.0, timeout_s=120)
    waiting = pool.submit(_sleep, 0.0, timeout_s=60)
    deadline = time.monotonic() + 30
    while not running.running():  # the worker has it
        assert time.monotonic() < deadline
        time.sleep(0.02)
    pool.abandon(waiting)  # waiting: dropped, never run
    assert waiting.cancelled()
    pool.abandon(running)  # running: its worker killed (as past a budget) and replaced
    with pytest.raises(TaskAbandoned):
        running.result(30)
    assert process_gone(first)
    assert pool.in_flight == 0
    assert pool.submit(_pid, timeout_s=60).result(60) not in (first, os.getpid())
    pool.abandon(running)  # already over: nothing happens
