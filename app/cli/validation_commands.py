"""``validate``: the validation report (both papers beside the studio and independent
engines) without the browser.

``python -m app validate`` runs every case and prints one line per row;
``--out report.html`` / ``--out report.json`` (repeatable) write the self-contained HTML
report or its JSON; ``--subset fast`` runs only the fast checks.  Exit code 1 when a row
fails (the studio disagrees with its independent check).
"""

from __future__ import annotations

import argparse
import sys
import typing
from pathlib import Path

from app.cli.registry import CliError, arg, command
from app.core.validation.rows import Subset

FORMATS = {".html": "html", ".htm": "html", ".json": "json"}


@command(
    "validate",
    "validation report: the papers' figures beside the studio and MuJoCo/closed forms/sympy",
    arg(
        "--out",
        action="append",
        default=[],
        metavar="FILE",
        help="write the report here (.html: self-contained page, .json: data); repeatable",
    ),
    arg(
        "--subset",
        choices=typing.get_args(Subset),
        default="full",
        help="fast: point checks, closed forms and short MuJoCo runs; full: also the long runs",
    ),
    arg("--quiet", action="store_true", help="no progress on stderr"),
)
def validate(args: argparse.Namespace) -> int:
    """Run the validation cases and write the report (see ``docs/validation/``)."""
    outs = [Path(o) for o in args.out]
    for out in outs:
        if out.suffix.lower() not in FORMATS:
            raise CliError(f"--out: {out}: the name must end in .html or .json")
        if not out.parent.exists():
            raise CliError(f"--out: {out}: directory {out.parent} does not exist")
    from app.core.validation import build_report, report_html, report_json

    def progress(case) -> None:
        if not args.quiet:
            print(f"validate: {case.name}{' (slow)' if case.slow else ''}", file=sys.stderr)

    report = build_report(args.subset, progress)
    for out in outs:
        fmt = FORMATS[out.suffix.lower()]
        out.write_text(report_html(report) if fmt == "html" else report_json(report), "utf-8")
    for row in report.rows:
        rel = "" if row.rel_diff is None else f"{row.rel_diff:+.1e}"
        print(f"{row.verdict:8s} {rel:>9s}  {row.id}  {row.reason}".rstrip())
    counts = report.counts()
    times = ", ".join(f"{k} {v:.1f} s" for k, v in report.seconds.items())
    summary = ", ".join(f"{n} {v}" for v, n in counts.items())
    print(f"{len(report.rows)} rows: {summary} ({times})")
    return 1 if counts["fails"] else 0
