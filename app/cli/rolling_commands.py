"""``sqr``: the rolling quadrupeds without the browser (paper ``rolling-quadrupeds-sqr-cqr``).

``python -m app sqr DESIGN`` prints the analysis of POST /api/rolling/sqr/analyze (``--format
csv``: ``quantity,value`` rows);
``--run constant|square|circle|functions`` runs the design's run set-up instead (the arrays of
POST /api/rolling/sqr/simulate; ``--format csv`` writes one row per sample);
``--closed-loop`` (or any of ``--path``, ``--radius``, ``--period``, ``--motor-limit``) runs its
controller: the SQR's path follower on the encoders (the JSON's ``control`` block: set-point vs
measured, gains, the measures of the closed and the open loop).
"""

from __future__ import annotations

import argparse
import typing

from pydantic import ValidationError

from app.cli.files import (
    DESIGN,
    FORMAT,
    OUTPUT,
    PROGRESS,
    read_design,
    validation_message,
    warn,
    write_result,
)
from app.cli.progress import enabled, run_with_progress
from app.cli.registry import CliError, arg, command, field_arg
from app.core.control.sqr_setup import SqrController
from app.core.errors import error_message
from app.core.rolling.design import AnalysisSetup, RunKind
from app.core.rolling.dynamics import Model
from app.core.rolling.runs import RollingRun
from app.core.rolling.trajectories import SPEED_LEVELS


def _speed_arg():
    """``--speed``: the constant run's motor speed, a number (rad/s, the field's bounds) or a
    level word (low, medium, fast)."""
    flag = field_arg(RollingRun, "omega", "--speed", dest="speed", default=None)
    number = flag.options["type"]

    def speed(text: str) -> float:
        return SPEED_LEVELS[text] if text in SPEED_LEVELS else number(text)

    speed.__name__ = "speed"
    flag.options.update(type=speed, metavar="RAD_S|" + "|".join(SPEED_LEVELS))
    return flag


#: ``--run``'s flags: the run set-up's fields (flag dest → field); omitted: the design's.
_RUN_FLAGS = {"speed": "omega", "lam": "lam", "drive": "drive", "t_end": "t_end", "dt": "dt"}
#: The controller's flags (flag dest → SqrController field); any of them closes the loop.
_CONTROL_FLAGS = {
    "ctrl_path": "path",
    "ctrl_radius": "radius",
    "ctrl_period": "period",
    "ctrl_motor_limit": "motor_limit",
}


def _controller(args: argparse.Namespace, stored: dict | None) -> dict | None:
    """The run's controller: the stored one (or the default) with the flags over it; None
    when neither ``--closed-loop`` nor a controller flag is given."""
    flags = {f: getattr(args, d) for d, f in _CONTROL_FLAGS.items() if getattr(args, d) is not None}
    if not (args.closed_loop or flags):
        return None
    return {**(stored or {}), **flags}


@command(
    "sqr",
    "rolling quadruped: mass properties, φ̈ and slope limit, or a run of its run set-up",
    DESIGN,
    OUTPUT,
    FORMAT,
    arg("--model", choices=typing.get_args(Model), default="rigorous", help="rolling model"),
    *(
        field_arg(AnalysisSetup, name, default=None)
        for name in ("gamma", "T_c", "gamma_v", "omega")
    ),
    arg(
        "--run",
        dest="kind",
        choices=typing.get_args(RunKind),
        help="run instead of analyze (the design's run set-up, this kind)",
    ),
    _speed_arg(),
    *(field_arg(RollingRun, name, default=None) for name in ("lam", "drive", "t_end", "dt")),
    arg(
        "--functions",
        nargs=4,
        metavar=("F1", "F2", "F3", "F4"),
        help="functions run: the four leg motors' speeds as motion functions of time (rad/s)",
    ),
    arg(
        "--closed-loop",
        action="store_true",
        help="run the design's controller (its run set-up's; else the default: the paper's "
        "square on the encoders); implies a run",
    ),
    *(
        field_arg(SqrController, field, f"--{field.replace('_', '-')}", dest=dest, default=None)
        for dest, field in _CONTROL_FLAGS.items()
    ),
    PROGRESS,
)
def sqr(args: argparse.Namespace) -> None:
    """Eqs 26–39 (`paper`) or the derived rigorous model, with the design's analysis set-up
    (flags override it); runs (``--run``) use the design's run set-up (flags override it; a
    kind other than the stored one starts from that kind's duration and step) and the 3-D
    rolling model.  --T-c and --gamma-v set the run's friction too."""
    from app.core.designs import ROLLING_FAMILIES
    from app.core.rolling import analyze
    from app.core.rolling.runs import run_rolling
    from app.core.tables import sqr_analysis_table, sqr_run_table

    design = read_design(args.design)
    if design.family not in ROLLING_FAMILIES:
        raise CliError(f"sqr: a {design.family} design is not a rolling quadruped")
    rolling = design.rolling
    friction = {k: getattr(args, k) for k in ("T_c", "gamma_v") if getattr(args, k) is not None}
    controller = _controller(args, rolling.setup.run.model_dump()["controller"])
    if controller is not None and args.kind is None:
        args.kind = "square"  # a closed loop is a run (the square's duration unless given)
    try:
        if args.kind is None:
            setup = rolling.setup.analysis.model_dump()
            given = {
                k: getattr(args, k) for k in ("gamma", "omega") if getattr(args, k) is not None
            }
            result = analyze(rolling, model=args.model, **{**setup, **given, **friction})
            write_result(result, args, sqr_analysis_table)
            return
        stored = rolling.setup.run.model_dump()
        if stored["kind"] != args.kind:  # the kind's own duration and step
            stored = {k: v for k, v in stored.items() if k not in ("t_end", "dt")}
        flags = {f: getattr(args, d) for d, f in _RUN_FLAGS.items() if getattr(args, d) is not None}
        if args.functions:
            flags["functions"] = tuple(args.functions)
        if controller is not None:
            flags["controller"] = controller
        run_setup = RollingRun.model_validate({**stored, **flags, **friction, "kind": args.kind})
        run = run_with_progress(
            lambda: run_rolling(rolling, run_setup),
            f"{args.kind} run of {design.name}",
            show=enabled(args.progress),
        )
    except ValidationError as exc:
        raise CliError(f"invalid run set-up: {validation_message(exc)}") from None
    except ValueError as exc:
        raise CliError(error_message(exc)) from None
    data = run.as_dict()
    for w in data.get("warnings", []):
        warn(str(w))
    # CSV: one row per sample, the per-sample scalar series and a column per motor series.
    write_result(data, args, sqr_run_table)
