"""The committed report (``docs/validation/report.json``, written by ``make validate``),
read once per change of the file so that serving it stays cheap."""

from __future__ import annotations

import threading
from pathlib import Path

from .html import report_html, svg_plot
from .report import read_report
from .rows import Report

STORED_REPORT = Path(__file__).resolve().parents[3] / "docs" / "validation" / "report.json"
"""The repository's report (the project runs as an editable install from its clone)."""

_lock = threading.Lock()
_cache: dict[Path, tuple[float, Report, str]] = {}


def _load(path: Path | None) -> tuple[Report, str] | None:
    path = STORED_REPORT if path is None else path
    try:
        mtime = path.stat().st_mtime
    except FileNotFoundError:
        return None
    with _lock:
        hit = _cache.get(path)
        if hit is not None and hit[0] == mtime:
            return hit[1], hit[2]
        report = read_report(path)
        html = report_html(report)
        _cache[path] = (mtime, report, html)
        return report, html


def stored_report(path: Path | None = None) -> Report | None:
    """The stored report, or None if there is none yet."""
    got = _load(path)
    return None if got is None else got[0]


def stored_html(path: Path | None = None) -> str | None:
    """The stored report as the self-contained HTML page."""
    got = _load(path)
    return None if got is None else got[1]


def stored_plot_svg(row_id: str, path: Path | None = None) -> str | None:
    """The SVG of one row's plot, or None if the row or its plot does not exist."""
    report = stored_report(path)
    if report is None:
        return None
    row = next((r for r in report.rows if r.id == row_id), None)
    if row is None or row.plot is None:
        return None
    return svg_plot(row.plot)
