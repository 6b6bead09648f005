"""The validation report: every figure and number of the two papers that the studio
implements, beside the studio's value(s) and an independent engine.

``build_report("fast" | "full")`` runs the cases (:mod:`.tracked_cases`,
:mod:`.rolling_cases`) and returns a typed :class:`Report`; ``report_json`` and
``report_html`` write it (JSON for diffs and the regression test, one self-contained HTML
file for people).  MuJoCo is optional (a test extra): without it its rows say ``not run``.
The committed report lives in ``docs/validation/report.json`` (``make validate``).
"""

from .html import report_html
from .report import build_report, read_report, report_json
from .rows import VERDICTS, Curve, Engine, Plot, Report, Row, Value, Verdict

__all__ = [
    "VERDICTS",
    "Curve",
    "Engine",
    "Plot",
    "Report",
    "Row",
    "Value",
    "Verdict",
    "build_report",
    "read_report",
    "report_html",
    "report_json",
]
