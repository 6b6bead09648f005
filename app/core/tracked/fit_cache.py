"""The fit check's report of a configuration, remembered: a pure function of the mechanism,
the joints, the pipe and the mode (frozen, hashable models), so a configuration asked for
again - a page polling, a slider let go where it was, several viewers of one design - is
answered from memory instead of by the kernel (about a millisecond a check)."""

from __future__ import annotations

from functools import lru_cache

from .fit import check_fit
from .mechanism import Joints, Mechanism
from .pipes import Pipe
from .reports import FitReport

__all__ = ["CACHE_SIZE", "fit_report"]

CACHE_SIZE = 256
"""Reports kept (least recently used dropped first): a few MB at most."""


@lru_cache(maxsize=CACHE_SIZE)
def fit_report(mechanism: Mechanism, joints: Joints, pipe: Pipe, mode: str | None) -> FitReport:
    """:class:`FitReport` of :func:`.fit.check_fit`; equal inputs share one report, which
    callers must not modify.  Errors (``ValueError``) are raised each time, not kept."""
    return FitReport.model_validate(check_fit(mechanism, joints, pipe, mode=mode))
