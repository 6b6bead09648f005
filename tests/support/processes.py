"""Waiting for a process to end, for the tests of the worker pools (a killed worker must not
be left computing)."""

from __future__ import annotations

import time

import psutil


def process_gone(pid: int, timeout: float = 30.0) -> bool:
    """Whether process ``pid`` has ended (gone, or a zombie its parent has not reaped yet)
    within ``timeout`` seconds: a bound a loaded machine may take, not a timing check."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if psutil.Process(pid).status() == psutil.STATUS_ZOMBIE:
                return True
        except psutil.NoSuchProcess:
            return True
        time.sleep(0.05)
    return False
