"""``sqr``: the rolling quadrupeds without the browser (paper ``rolling-quadrupeds-sqr-cqr``).

``python -m app sqr DESIGN`` prints the analysis of POST /api/rolling/sqr/analyze (``--format
csv``: ``quantity,value`` rows);
``--run constant|square|circle`` runs a trajectory instead (the arrays of
POST /api/rolling/sqr/simulate; ``--format csv`` writes one row per sample).
"""

from __future__ import annotations

import argparse
import math

from app.cli.files import (
    DESIGN,
    FORMAT,
    OUTPUT,
    PROGRESS,
    read_design,
    warn,
    write_result,
)
from app.cli.progress import enabled, run_with_progress
from app.cli.registry import CliError, arg, command, field_arg
from app.core.errors import error_message
from app.core.rolling.design import AnalysisSetup


@command(
    "sqr",
    "rolling quadruped: mass properties, φ̈ and slope limit, or a constant/square/circle run",
    DESIGN,
    OUTPUT,
    FORMAT,
    arg("--model", choices=("rigorous", "paper"), default="rigorous", help="rolling model"),
    *(field_arg(AnalysisSetup, name) for name in ("gamma", "T_c", "gamma_v", "omega")),
    arg(
        "--run",
        dest="trajectory",
        choices=("constant", "square", "circle"),
        help="run a trajectory instead of analyze",
    ),
    arg("--speed", default="medium", help="constant run: motor speed (rad/s) or low|medium|fast"),
    arg(
        "--lam",
        type=float,
        default=math.radians(15.3),
        metavar="RAD",
        help="circle run: lateral tilt λ",
    ),
    arg("--t-end", type=float, metavar="S", help="run duration (s)"),
    arg("--dt", type=float, default=0.02, metavar="S", help="run output step (s)"),
    PROGRESS,
)
def sqr(args: argparse.Namespace) -> None:
    """Eqs 26–39 (`paper`) or the derived rigorous model; runs use the 3-D rolling model."""
    from app.core.designs import ROLLING_FAMILIES
    from app.core.rolling import analyze
    from app.core.rolling import trajectories as traj
    from app.core.tables import sqr_analysis_table, sqr_run_table

    design = read_design(args.design)
    if design.family not in ROLLING_FAMILIES:
        raise CliError(f"sqr: a {design.family} design is not a rolling quadruped")
    rolling = design.rolling
    try:
        if args.trajectory is None:
            result = analyze(
                rolling,
                model=args.model,
                gamma=args.gamma,
                T_c=args.T_c,
                gamma_v=args.gamma_v,
                omega=args.omega,
            )
            write_result(result, args, sqr_analysis_table)
            return
        kw = {"dt": args.dt, "T_c": args.T_c}
        if args.t_end is not None:
            kw["t_end"] = args.t_end
        if args.trajectory == "constant":
            speed = args.speed if args.speed in traj.SPEED_LEVELS else float(args.speed)

            def go():
                return traj.constant_speed(rolling, speed, **kw)
        elif args.trajectory == "square":

            def go():
                return traj.square_path(rolling, **kw)
        else:

            def go():
                return traj.circle_path(rolling, args.lam, **kw)

        run = run_with_progress(
            go, f"{args.trajectory} run of {design.name}", show=enabled(args.progress)
        )
    except ValueError as exc:
        raise CliError(error_message(exc)) from None
    data = run.as_dict()
    for w in data.get("warnings", []):
        warn(str(w))
    # CSV: one row per sample, the per-sample scalar series and a column per motor series.
    write_result(data, args, sqr_run_table)
