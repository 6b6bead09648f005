"""Running sweep analyses point by point: :func:`evaluate_point` (the single calls of the
studio, the reference of the vectorized forms) and :func:`run_chunk` (an executor task).

The analyses themselves are the families' (:mod:`app.core.sweeps.registry`): **vectorized**
ones (the tracked ``fit``, ``drives``) are computed in-process over all points at once;
**per point** ones run in chunks on an executor (:mod:`app.core.sweeps.executor`) by
:func:`run_chunk`, which applies each point to the design (invalid points become row errors)
and lets analyses cache results that depend only on part of the design within a chunk.
"""

from __future__ import annotations

from typing import Any

from app.core.designs import Design
from app.core.sweeps.registry import (
    ANALYSES,
    BOOL,
    FLOAT,
    Analysis,
    check_analyses,
    output_columns,
    row_error,
)
from app.core.sweeps.spec import apply_point

__all__ = [
    "ANALYSES",
    "BOOL",
    "FLOAT",
    "Analysis",
    "check_analyses",
    "evaluate_point",
    "output_columns",
    "run_chunk",
]


def evaluate_point(
    design: Design, names: list[str], cache: dict | None = None
) -> tuple[dict, str | None]:
    """Outputs of the analyses ``names`` for one design (single calls) and the errors."""
    cache = {} if cache is None else cache
    out: dict[str, Any] = {}
    errors = []
    for n in names:
        a = ANALYSES[n]
        try:
            for k, v in a.point(design, cache).items():
                out[f"{n}.{k}"] = v
        except Exception as exc:  # noqa: BLE001 - a failing point is a row error
            errors.append(f"{n}: {row_error(exc)}")
    return out, ("; ".join(errors) or None)


def run_chunk(
    base_doc: dict, paths: dict, names: list[str], indices: list[int], points: dict[str, list]
) -> list[tuple[int, dict, str | None]]:
    """Executor task: the per-point analyses ``names`` of the points ``indices``
    (``points``: user path → values, aligned with ``indices``)."""
    cache: dict = {}
    rows = []
    for k, i in enumerate(indices):
        point = {p: v[k] for p, v in points.items()}
        try:
            design = apply_point(base_doc, paths, point)
        except ValueError as exc:
            rows.append((int(i), {}, str(exc)))
            continue
        out, err = evaluate_point(design, names, cache)
        rows.append((int(i), out, err))
    return rows
