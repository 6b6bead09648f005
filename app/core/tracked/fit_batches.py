"""Several pose searches' fit checks in one vectorized pass (used by :mod:`.autofit`).

A search (e.g. auto-fit's resting-pose search for one pipe size) is written as a generator
that yields each fit check it needs as a request ``(pipe, joint rows, mode)`` and receives
the kernel's arrays for those rows.  :func:`run_search` answers one search's requests
(the same path); :func:`run_searches` runs many searches in lockstep and answers the
requests of a round in one kernel pass over all their rows, each row with its own pipe size
(:class:`PipeRows`).  The arrays are the kernel's (those of :func:`.fit.check_fit_batch`
without the name lists).

The kernel computes every row independently of the others (elementwise over the rows), so a
search gets exactly the arrays it would get alone: the batch changes the cost (one pass
instead of one per search - the numpy-call overhead of a pass is paid once), not a number.
"""

from __future__ import annotations

from collections.abc import Generator, Sequence
from typing import Any

import numpy as np

from .fit import _check_tols, resolve_mode
from .fit_compiled import batch_kernel
from .fit_kernel import CHUNK
from .mechanism import Mechanism
from .pipes import Pipe, check_pipe_for_track

__all__ = ["PipeRows", "Request", "Search", "run_search", "run_searches"]

Request = tuple[Pipe, np.ndarray, str]
"""A fit check a search needs: the pipe, the joint rows (N, 6) and the mode."""
Search = Generator[Request, dict, Any]
"""A search: yields requests, is sent each request's kernel arrays, returns its answer."""


class PipeRows:
    """Pipes of one shape with a size per row: the kernel's ``pipe`` for a pass over the rows
    of several pipes (the kernel reads ``shape``, ``diameter`` and ``half_extents`` only, in
    arithmetic that broadcasts over the rows).  ``half_width``, ``half_height``: (N,) [m]."""

    def __init__(self, shape: str, half_width, half_height) -> None:
        self.shape = shape
        self.half_extents = (np.asarray(half_width, float), np.asarray(half_height, float))
        self.diameter = 2.0 * self.half_extents[0] if shape == "circular" else 0.0

    @classmethod
    def repeat(cls, pipes: Sequence[Pipe], counts: Sequence[int]) -> PipeRows:
        """``counts[k]`` rows of ``pipes[k]`` for each k (pipes of one shape)."""
        hw = np.array([p.half_extents[0] for p in pipes], dtype=float)
        hh = np.array([p.half_extents[1] for p in pipes], dtype=float)
        return cls(pipes[0].shape, np.repeat(hw, counts), np.repeat(hh, counts))


def run_search(mech: Mechanism, search: Search, tol: float, angle_tol: float) -> Any:
    """The answer of one search (:func:`run_searches` of one)."""
    return run_searches(mech, [search], tol, angle_tol)[0]


def run_searches(
    mech: Mechanism, searches: Sequence[Search], tol: float, angle_tol: float
) -> list[Any]:
    """The answers of ``searches``, run in lockstep: each round's requests of one pipe shape
    and mode go through the kernel together (in passes of at most ``CHUNK`` rows)."""
    _check_tols(tol, angle_tol)
    answers: list[Any] = [None] * len(searches)
    pending: dict[int, Request] = {}

    def advance(i: int, sent: dict | None) -> None:
        try:
            pending[i] = next(searches[i]) if sent is None else searches[i].send(sent)
        except StopIteration as done:
            answers[i] = done.value

    for i in range(len(searches)):
        advance(i, None)
    while pending:
        round_, groups = dict(pending), {}
        pending.clear()
        for i, (pipe, _, mode) in round_.items():
            check_pipe_for_track(pipe, mech.track_width, mech.track_height)
            groups.setdefault((pipe.shape, resolve_mode(pipe, mode)), []).append(i)
        for (_, mode), members in groups.items():
            for i, res in _checked(mech, [round_[i] for i in members], mode, tol, angle_tol):
                advance(members[i], res)
    return answers


def _checked(mech, requests: list[Request], mode: str, tol: float, angle_tol: float):
    """(index, arrays) per request: the requests packed into passes of at most CHUNK rows."""
    start = 0
    while start < len(requests):
        stop, rows = start, 0
        while stop < len(requests) and (stop == start or rows + len(requests[stop][1]) <= CHUNK):
            rows += len(requests[stop][1])
            stop += 1
        part = requests[start:stop]
        counts = [len(q) for _, q, _ in part]
        pipes = PipeRows.repeat([p for p, _, _ in part], counts)
        rows = np.concatenate([q for _, q, _ in part])
        res = batch_kernel(mech, rows, pipes, mode, tol, angle_tol)
        lo = 0
        for k, n in enumerate(counts):
            yield start + k, {key: value[lo : lo + n] for key, value in res.items()}
            lo += n
        start = stop
