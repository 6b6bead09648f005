"""Analysis results as CSV: one column per quantity, one row per sample.

Numbers are written with Python's shortest round-trip ``repr`` (``float(text) == value``
exactly), so a CSV carries the same values as the JSON of the same result. The header row
names the columns (SI units, as in the JSON); non-numeric entries (e.g. a result's
``warnings``) are not columns and travel separately.  The tables of the other analyses
(scalar results, per-part and per-drive lists, series of vectors) are in :mod:`app.core.tables`.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Mapping, Sequence


def _cell(value: float) -> str:
    value = float(value)
    return repr(value) if math.isfinite(value) else ("nan" if math.isnan(value) else repr(value))


def columns_csv(columns: Mapping[str, Sequence[float]]) -> str:
    """CSV text of equally long numeric columns (``ValueError`` if their lengths differ)."""
    names = list(columns)
    lengths = {len(columns[n]) for n in names}
    if len(lengths) > 1:
        raise ValueError(f"columns of different lengths: {sorted(lengths)}")
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(names)
    for row in zip(*(columns[n] for n in names), strict=True):
        writer.writerow([_cell(v) for v in row])
    return buffer.getvalue()


def numeric_columns(
    result: Mapping[str, object], skip: Iterable[str] = ("warnings",)
) -> dict[str, Sequence[float]]:
    """The list-of-number entries of a result dict (e.g. ``SimulationResult.as_dict()``)."""
    skipped = set(skip)
    return {k: v for k, v in result.items() if k not in skipped and isinstance(v, list | tuple)}  # type: ignore[misc]


def result_csv(result: Mapping[str, object]) -> str:
    return columns_csv(numeric_columns(result))
