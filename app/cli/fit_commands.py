"""``fit``, ``autofit``, ``envelope``, ``elbow``: the tracked robot in its pipe.

Each reads a tracked design (its mechanism, joints, pipe and elbow set-up) and writes the
same JSON as the matching ``POST /api/tracked/...`` endpoint; ``--format csv`` writes the
per-part clearances (fit, autofit; ``--table`` for the other tables) or the result's scalar
entries (envelope, elbow): the tables of ``app.core.tables``, as ``?format=csv`` does.
"""

from __future__ import annotations

import argparse
import typing
from functools import partial

from app.cli.files import DESIGN, FORMAT, OUTPUT, read_design, tracked_of, write_result
from app.cli.registry import CliError, arg, command, field_arg
from app.core import tables
from app.core.errors import error_message
from app.core.tracked.design import ElbowSetup
from app.core.tracked.fit import FitMode

MODE = arg(
    "--mode",
    choices=typing.get_args(FitMode),
    default="auto",
    help="resting on the lower wall, pressing opposite walls; auto: pressing when vertical",
)


FIT_TABLE = arg(
    "--table",
    choices=tables.FIT_TABLES,
    default="parts",
    help="CSV: one row per part (default), per track, per pair of parts, or the scalar entries",
)


def _tracked(source: str, command: str):
    return tracked_of(read_design(source), command, "pipe fit")


def _call(fn, *a, **kw):
    try:
        return fn(*a, **kw)
    except ValueError as exc:
        raise CliError(error_message(exc)) from None


@command(
    "fit",
    "check the design's joints in its pipe: clearances, contacts, reasons",
    DESIGN,
    OUTPUT,
    FORMAT,
    MODE,
    FIT_TABLE,
)
def fit(args: argparse.Namespace) -> None:
    """Per-part clearance (m, negative = interference), track contacts and the reasons of a
    misfit, as POST /api/tracked/fit."""
    from app.core.tracked.pipe_checks import fit_of

    result = _call(fit_of, _tracked(args.design, "fit"), args.mode).to_dict()
    write_result(result, args, partial(tables.fit_table, table=args.table))


@command(
    "autofit",
    "find the joints that put both tracks on the design's pipe wall",
    DESIGN,
    OUTPUT,
    FORMAT,
    MODE,
    FIT_TABLE,
)
def autofit(args: argparse.Namespace) -> None:
    """The widest resting stance (horizontal) or the parallel extension pressing opposite
    walls (vertical), as POST /api/tracked/autofit; `joints` is null if none exists."""
    from app.core.tracked.pipe_checks import autofit_of

    result = _call(autofit_of, _tracked(args.design, "autofit"), args.mode).to_dict()
    write_result(result, args, partial(tables.fit_table, table=args.table))


@command(
    "envelope",
    "smallest pipe and duct, vertical and parallel-extension ranges",
    DESIGN,
    OUTPUT,
    FORMAT,
)
def envelope(args: argparse.Namespace) -> None:
    """The mechanism's envelope beside the paper's figures, as POST /api/tracked/envelope."""
    from app.core.tracked.pipe_checks import envelope_of

    result = _call(envelope_of, _tracked(args.design, "envelope")).to_dict()
    write_result(result, args, tables.envelope_table)


@command(
    "elbow",
    "can the robot pass a 90° elbow of the design's pipe",
    DESIGN,
    OUTPUT,
    FORMAT,
    MODE,
    field_arg(
        ElbowSetup, "bend_radius", default=None, help="centreline radius (m; default: the design's)"
    ),
    field_arg(ElbowSetup, "plane", default=None, help="bend plane (default: the design's)"),
    arg(
        "--fixed",
        action="store_true",
        help="keep the design's joints (default: auto-fit along the bend)",
    ),
)
def elbow(args: argparse.Namespace) -> None:
    """Worst clearance along the bend and where, and the smallest bend radius passed, as
    POST /api/tracked/elbow."""
    from app.core.tracked.pipe_checks import elbow_of

    t = _tracked(args.design, "elbow")
    given = {k: getattr(args, k) for k in ("bend_radius", "plane") if getattr(args, k) is not None}
    setup = _call(ElbowSetup.model_validate, {**t.elbow.model_dump(), **given})
    result = _call(elbow_of, t, setup, fixed=args.fixed, mode=args.mode).to_dict()
    write_result(result, args, tables.elbow_table)
