"""The compiled kernels (numba: the fit check, the wall check of a run) made ready before the
first request needs them.

A kernel is compiled on its first call, or loaded from numba's cache (about half a second
in a fresh process; several seconds to compile on a fresh clone).  The first Run in the
studio would pay it; :func:`warm_in_background` pays it at start-up instead, once per
process, in a daemon thread (a request that comes sooner waits on numba's compiler lock,
as it would have anyway).
"""

from __future__ import annotations

import logging
import threading
import time

log = logging.getLogger(__name__)
_lock = threading.Lock()
_thread: threading.Thread | None = None


def warm_kernels() -> float:
    """Run a short simulation of the default design in its pipe (the wall check's kernel)
    and compile the batch fit kernel; the seconds it took."""
    from app.core.designs import Design

    from . import fit_compiled
    from .simulation_run import run_simulation

    t0 = time.perf_counter()
    tracked = Design(family="tracked").tracked
    short = tracked.model_copy(
        update={"simulation": tracked.simulation.model_copy(update={"t_end": 0.05})}
    )
    run_simulation(short)
    fit_compiled.warm(wait=True)
    return time.perf_counter() - t0


def warm_in_background() -> threading.Thread:
    """Start :func:`warm_kernels` in a daemon thread, once per process."""
    global _thread
    with _lock:
        if _thread is None:
            _thread = threading.Thread(target=_warm, name="kernel-warmup", daemon=True)
            _thread.start()
        return _thread


def _warm() -> None:
    try:
        log.info("compiled kernels ready in %.1f s", warm_kernels())
    except Exception as exc:  # noqa: BLE001 - the kernels then compile on first use
        log.warning("compiled kernels not warmed: %s", exc)
