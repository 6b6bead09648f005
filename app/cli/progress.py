"""Progress on stderr (tqdm) for long runs; off when stderr is not a terminal unless asked.

* :func:`progress` - a bar to update (``total`` steps), for commands that know their steps.
* :func:`run_with_progress` - run one long call on a worker thread while the bar shows the
  elapsed time, for calls that report no steps (e.g. one simulation).
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TypeVar

from tqdm import tqdm

T = TypeVar("T")
DELAY_S = 0.5  # shorter runs show no bar


def enabled(choice: bool | None) -> bool:
    """``--progress`` / ``--no-progress``, else on when stderr is a terminal."""
    if choice is not None:
        return choice
    return sys.stderr.isatty()


@contextmanager
def progress(
    desc: str, total: float | None = None, *, show: bool = True, unit: str = "it"
) -> Iterator[tqdm]:
    bar = tqdm(
        total=total,
        desc=desc,
        unit=unit,
        file=sys.stderr,
        disable=not show,
        delay=0 if show else DELAY_S,
        leave=False,
        dynamic_ncols=True,
    )
    try:
        yield bar
    finally:
        bar.close()


def run_with_progress(fn: Callable[[], T], desc: str, *, show: bool) -> T:
    """``fn()``, with an elapsed-time indicator on stderr while it runs (if ``show``)."""
    if not show:
        return fn()
    outcome: dict[str, object] = {}

    def work() -> None:
        try:
            outcome["value"] = fn()
        except BaseException as exc:  # noqa: BLE001 - re-raised on the caller's thread
            outcome["error"] = exc

    worker = threading.Thread(target=work, name="cli-work", daemon=True)
    with progress(desc, show=True, unit="s") as bar:
        bar.bar_format = "{desc}: {elapsed}"
        worker.start()
        while worker.is_alive():
            worker.join(0.1)
            bar.refresh()
    if "error" in outcome:
        raise outcome["error"]  # type: ignore[misc]
    return outcome["value"]  # type: ignore[return-value]
