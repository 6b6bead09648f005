"""Checking the Dask scheduler the settings name, before the studio starts serving.

A studio configured with ``STUDIO_DASK_SCHEDULER`` would otherwise start, accept sweeps and
fail each of them after the client's connect timeout; :func:`check_scheduler` makes that a
refusal to start, with one line naming the address and the cause.
"""

from __future__ import annotations

CONNECT_TIMEOUT_S = 10.0


class SchedulerUnreachable(RuntimeError):
    pass


def check_scheduler(address: str, timeout_s: float = CONNECT_TIMEOUT_S) -> int:
    """Connect to the scheduler at ``address``; the number of its workers now. Raises
    :class:`SchedulerUnreachable` (one-line message) when it cannot be reached."""
    from dask.distributed import Client

    try:
        client = Client(address, timeout=f"{timeout_s}s", set_as_default=False)
    except Exception as exc:  # noqa: BLE001 - OSError, TimeoutError, ValueError (bad address)
        cause = " ".join(str(exc).split()) or type(exc).__name__
        raise SchedulerUnreachable(
            f"cannot reach the Dask scheduler at {address!r} (STUDIO_DASK_SCHEDULER) within "
            f"{timeout_s:g} s: {cause}"
        ) from None
    try:
        return len(client.scheduler_info().get("workers", {}))
    finally:
        client.close()
