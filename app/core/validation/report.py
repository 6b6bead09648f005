"""Run the validation cases and assemble the report (provenance, rows, timings).

A case that raises does not stop the report: it becomes one ``fails`` row naming the case
and the error, so a core change that breaks a check shows up in the report and its test.
"""

from __future__ import annotations

import json
import time
import traceback
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path

from app import __version__

from . import rolling_cases as _rolling  # noqa: F401 - registers the cases
from . import tracked_cases as _tracked  # noqa: F401 - registers the cases
from .cases import Case, selected
from .engines import versions
from .rows import Report, Row, Value


def _failed(case: Case, exc: BaseException, seconds: float) -> Row:
    where = traceback.extract_tb(exc.__traceback__)[-1]
    return Row(
        id=f"{case.family}/{case.name}/error",
        family=case.family,
        source=case.name,
        quantity=f"case {case.name}",
        paper=Value(label="paper", text=""),
        studio=[Value(label="studio", text=f"{type(exc).__name__}: {exc}")],
        check=Value(label="check", text="not reached"),
        check_method="",
        tolerance=0.0,
        verdict="fails",
        reason=f"the case raised {type(exc).__name__}: {exc} ({Path(where.filename).name}:{where.lineno})",
        slow=case.slow,
        seconds=seconds,
    )


def run_cases(
    cases: list[Case], progress: Callable[[Case], None] | None = None
) -> tuple[list[Row], dict[str, float]]:
    rows: list[Row] = []
    seconds = {"fast": 0.0, "slow": 0.0}
    for c in cases:
        if progress is not None:
            progress(c)
        t0 = time.perf_counter()
        try:
            made = c.run()
        except Exception as exc:  # noqa: BLE001 - reported as a failing row
            made = [_failed(c, exc, time.perf_counter() - t0)]
        dt = time.perf_counter() - t0
        seconds["slow" if c.slow else "fast"] += dt
        for row in made:
            row.slow = c.slow
            row.seconds = dt
        rows += made
    return rows, seconds


def build_report(subset: str = "full", progress: Callable[[Case], None] | None = None) -> Report:
    """Run the ``fast`` subset or the ``full`` report (fast + slow cases); ``progress`` is
    called with each case before it runs."""
    cases = selected(subset)
    rows, seconds = run_cases(cases, progress)
    if subset == "fast":
        seconds.pop("slow")
    return Report(
        studio_version=__version__,
        created=datetime.now(UTC).replace(microsecond=0).isoformat(),
        engines=versions(),
        subset=subset,  # type: ignore[arg-type]
        seconds={k: round(v, 2) for k, v in seconds.items()},
        rows=rows,
    )


def report_json(report: Report) -> str:
    """Stable JSON text (indented, one key order) so that a diff of two reports is readable."""
    return json.dumps(report.model_dump(mode="json"), indent=1, ensure_ascii=False) + "\n"


def read_report(path: str | Path) -> Report:
    return Report.model_validate_json(Path(path).read_text(encoding="utf-8"))
