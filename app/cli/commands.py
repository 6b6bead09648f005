"""The commands of ``python -m app`` (besides ``serve``). One function each; see ``registry``.

Commands of analyses that are not in the studio yet (fit, autofit, envelope, elbow, sqr)
are added here with their core modules.
"""

from __future__ import annotations

import argparse
import shlex
import sys
import typing
from functools import partial

from pydantic import ValidationError

from app.cli.control_options import CONTROL_ARGS, apply_control_options, number_or_text
from app.cli.files import (
    DESIGN,
    FORMAT,
    OUTPUT,
    PROGRESS,
    dump_json,
    output_format,
    read_design,
    tracked_of,
    validation_message,
    warn,
    write_bytes,
    write_result,
    write_text,
)
from app.cli.progress import enabled, run_with_progress
from app.cli.registry import CliError, arg, command, field_arg
from app.core.tracked.design import DriveSetup, SimulationSetup, TrackedDesign
from app.core.tracked.drives import Trajectory
from app.core.tracked.environment import FORCES, FluidName, NormalLoad
from app.core.tracked.export import FORMATS, PIPE_FORMATS
from app.core.tracked.fit import FitMode

#: ``simulate``'s environment options: (flag, Environment field, argparse options).
_ENVIRONMENT_OPTIONS = (
    ("--fluid", "fluid", {"choices": typing.get_args(FluidName)}),
    ("--density", "density", {"type": float, "metavar": "KG_M3"}),
    ("--gravity", "g", {"type": float, "metavar": "M_S2"}),
    ("--volume", "displaced_volume", {"type": float, "metavar": "M3"}),
    ("--drag-coefficient", "drag_coefficient", {"type": float, "metavar": "C_D"}),
    ("--frontal-area", "frontal_area", {"type": float, "metavar": "M2"}),
    ("--speed", "speed", {"type": float, "metavar": "M_S"}),
    ("--rolling-coefficient", "rolling_coefficient", {"type": float, "metavar": "F"}),
    ("--transverse-coefficient", "transverse_coefficient", {"type": float, "metavar": "MU_T"}),
    ("--contact-length", "contact_length", {"type": float, "metavar": "M"}),
    ("--normal-load", "normal_load", {"choices": typing.get_args(NormalLoad)}),
)


#: The rolling families' runs are ``sqr DESIGN --run ...`` (the CQR has constant-speed runs only).
_ROLLING_RUNS = {"sqr": "constant|square|circle", "cqr": "constant"}


def _environment_help(name: str) -> str:
    """A flag's help: the environment field's own description and unit."""
    from app.core.tracked.environment import Environment

    info = Environment.model_fields[name]
    extra = info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}
    unit = extra.get("unit")
    return (info.description or name) + (f" ({unit})" if unit else "")


def _environment_args():
    return tuple(
        arg(flag, dest=f"env_{name}", help=_environment_help(name), **options)
        for flag, name, options in _ENVIRONMENT_OPTIONS
    ) + (
        arg(
            "--force",
            nargs=2,
            action="append",
            metavar=("NAME", "VALUE"),
            help="an environment force as a number, winning over the computed one: "
            + ", ".join(FORCES)
            + " (N; M_p N·m); repeatable",
        ),
    )


def _environment_of(args: argparse.Namespace, tracked):
    """The environment the options describe, on top of the design's (``None``: no option).

    A design's ``tracked.environment`` is what its params' forces were computed from; the
    options replace its entries (``--fluid`` also its ``density``), so a force whose inputs
    the options change is computed anew and the others come out as the params hold them."""
    from app.core.tracked.environment import Environment

    given = {
        name: getattr(args, f"env_{name}")
        for _, name, _ in _ENVIRONMENT_OPTIONS
        if getattr(args, f"env_{name}") is not None
    }
    for name, value in args.force or ():
        if name not in FORCES:
            raise CliError(f"--force: unknown force {name!r}; known: {', '.join(FORCES)}")
        try:
            given[name] = float(value)
        except ValueError:
            raise CliError(f"--force {name}: not a number: {value!r}") from None
    if not given:
        return None
    flags = {name: flag for flag, name, _ in _ENVIRONMENT_OPTIONS}
    try:
        return Environment.merged(tracked.environment, given)
    except ValidationError as exc:
        err = exc.errors()[0]
        name = str(err["loc"][0]) if err.get("loc") else "environment"
        where = flags.get(name, f"--force {name}" if name in FORCES else name)
        msg = str(err.get("msg", "invalid")).removeprefix("Value error, ")
        raise CliError(f"invalid environment: {where}: {msg}") from None


@command(
    "simulate",
    "run a design's simulation set-up (or the one given by flags); JSON or CSV",
    DESIGN,
    OUTPUT,
    FORMAT,
    *(  # the set-up's own fields, bounds and words; omitted: the design's value
        field_arg(SimulationSetup, name, default=None) for name in ("mode", "contacts")
    ),
    arg(
        "--torques",
        nargs=2,
        metavar=("M_N1", "M_N2"),
        help="sprocket torques: numbers (N·m) or motion functions of time, e.g. '0.2*sin(time)'",
    ),
    *(field_arg(SimulationSetup, name, default=None) for name in ("t_end", "dt", "gamma")),
    *(field_arg(TrackedDesign, name, default=None) for name in ("variant", "slope_form")),
    arg(
        "--max-samples",
        type=int,
        metavar="N",
        help="bound on output samples (default: the settings')",
    ),
    arg("--timeout", type=float, metavar="S", help="wall-clock budget (s; default: the settings')"),
    *_environment_args(),
    *CONTROL_ARGS,
    PROGRESS,
)
def simulate(args: argparse.Namespace) -> None:
    """Forward dynamics under the design's sprocket torques, or its motion profile with the
    torques from inverse dynamics. The output has the columns of POST /api/tracked/simulate
    (SI units); warnings go to stderr.

    The environment options (--fluid, --volume, --drag-coefficient, ..., --force NAME VALUE)
    set the params' forces F_w, F_D, W_t1, W_t2, M_p as POST /api/tracked/environment does,
    before the run.  A design's params already hold the forces of its own environment
    (tracked.environment); the options apply on top of it: they replace its inputs, a force
    whose inputs are incomplete keeps the params' value.  The forces used and how they were
    set are the JSON's "environment" entry (CSV: one line each on stderr)."""
    from app.core.results import result_csv
    from app.core.tracked.environment import apply_environment, environment_used

    design = read_design(args.design)
    if design.family in _ROLLING_RUNS:
        raise CliError(
            f"simulate: the {design.family} family runs with "
            f"`sqr {shlex.quote(args.design)} --run {_ROLLING_RUNS[design.family]}` "
            "(simulate runs the tracked robot)"
        )
    tracked = tracked_of(design, "simulate", "simulation")
    setup = tracked.simulation.model_dump()
    for key in ("mode", "t_end", "dt", "contacts", "gamma"):
        if getattr(args, key) is not None:
            setup[key] = getattr(args, key)
    if args.torques is not None:
        setup["torques"] = tuple(number_or_text(v) for v in args.torques)
        if args.mode is None:
            setup["mode"] = "torques"
    apply_control_options(args, setup)
    changes = {"simulation": setup}
    if args.variant:
        changes["variant"] = args.variant
    if args.slope_form:
        changes["slope_form"] = args.slope_form
    try:
        tracked = TrackedDesign.model_validate({**tracked.model_dump(), **changes})
    except ValidationError as exc:
        raise CliError(f"invalid simulation set-up: {validation_message(exc)}") from None
    env = _environment_of(args, tracked)
    used = None
    if env is not None:
        try:
            params, how = apply_environment(tracked.params, env)
        except ValueError as exc:
            raise CliError(f"invalid environment: {_validation_or_text(exc)}") from None
        tracked = tracked.model_copy(update={"params": params})
        used = environment_used(params, how)

    from app.core.tracked.simulation_run import run_simulation

    def go():  # in the design's pipe: γ from its axis, the wall check, the traction verdict
        return run_simulation(tracked, max_samples=args.max_samples, timeout_s=args.timeout)

    try:
        run = run_with_progress(go, f"simulating {design.name}", show=enabled(args.progress))
    except ValueError as exc:
        raise CliError(_run_error(exc)) from None
    for w in run.warnings:
        warn(str(w))
    csv_out = output_format(args) == "csv"  # the columns only; the verdict is JSON's
    if csv_out and used is not None:
        for k, v in used.how.items():
            print(f"environment: {k} = {getattr(used.forces, k):.6g}: {v}", file=sys.stderr)
    report = run.report(environment=used).model_dump(mode="json")
    for key in ("environment", "control"):  # present when the run has them
        if report[key] is None:
            del report[key]
    data = run.columns() if csv_out else report
    text = result_csv(data) if csv_out else dump_json(data)
    write_text(text, args.output)


def _run_error(exc: ValueError) -> str:
    """A run's error as one line: the set-up field the core names, and what to do about a
    run over its budget."""
    from app.core.errors import error_loc, error_message

    loc = error_loc(exc) or ()
    where = ".".join(str(p) for p in loc)
    msg = error_message(exc)
    kind = getattr(exc, "type", None)
    if kind == "timeout":
        msg += " (raise --timeout)"
    elif kind in ("motion_syntax", "motion_domain"):
        msg = f"motion function: {msg}"
    return f"{where}: {msg}" if where and not msg.startswith(where) else msg


_DRIVE_FLAGS = ("load_case", "placement", "payload", "servo", "rated_fraction", "safety_factor")


def _drive_setup(args: argparse.Namespace, tracked) -> DriveSetup:
    """The design's drive set-up with the flags given over its fields."""
    given = {k: getattr(args, k) for k in _DRIVE_FLAGS if getattr(args, k, None) is not None}
    try:
        setup = DriveSetup.model_validate({**tracked.drives.model_dump(), **given})
    except ValidationError as exc:
        raise CliError(f"invalid drive set-up: {validation_message(exc)}") from None
    if "payload" in given and not setup.uses_payload(setup.load_case):
        raise CliError(f"--payload: not used by load case {setup.load_case}")
    return setup


def _validation_or_text(exc: ValueError) -> str:
    return validation_message(exc) if isinstance(exc, ValidationError) else str(exc)


_ROBOT_FORMATS = ("design", *FORMATS, *(f"pipe-{f}" for f in PIPE_FORMATS))
_SUFFIX_FORMAT = {".urdf": "urdf", ".xml": "mjcf", ".mjcf": "mjcf", ".stl": "stl", ".glb": "glb"}


@command(
    "export",
    "write a design as a normalized design file, or its robot as URDF, MJCF, STL or GLB",
    DESIGN,
    OUTPUT,
    arg(
        "--bare",
        action="store_true",
        help="write the design document alone, without the file header",
    ),
    arg(
        "--format",
        choices=_ROBOT_FORMATS,
        default=None,
        help="design (default), the robot in the design's configuration as urdf, mjcf, stl or "
        "glb, or the design's pipe as pipe-stl / pipe-glb (default: from the output file's "
        "suffix: .urdf, .xml/.mjcf, .stl, .glb; else design)",
    ),
    arg("--in-pipe", action="store_true", help="stl/glb: place the robot in the design's pipe"),
    arg("--floating", action="store_true", help="mjcf: give the body a free joint"),
    arg(
        "--servo", default=None, help="servo of the drives' limits (catalog key, see drive-torques)"
    ),
    arg("--pipe-length", type=float, default=1.0, metavar="M", help="pipe-stl/pipe-glb length (m)"),
)
def export(args: argparse.Namespace) -> None:
    """The design upgraded to the current schema, validated, every default filled in; the
    file that POST /api/designs/import reads (or, with --bare, the design document).  With a
    robot format: the tracked robot's mechanism in the design's joints, the files of
    POST /api/tracked/export/{urdf|mjcf|stl|glb} (and /export/pipe)."""
    from pathlib import Path

    fmt = args.format
    if fmt is None:
        suffix = Path(args.output).suffix.lower() if args.output else ""
        fmt = _SUFFIX_FORMAT.get(suffix, "design")
    design = read_design(args.design)
    if fmt == "design":
        from app.core.documents import export_file

        value = design.model_dump(mode="json") if args.bare else export_file(design)
        write_text(dump_json(value, indent=2), args.output)
        return
    from app.core.tracked.export import pipe_file, robot_file
    from app.core.tracked.servos import DEFAULT_SERVO

    tracked = tracked_of(design, "export", "robot export")
    try:
        if fmt.startswith("pipe-"):
            data = pipe_file(tracked.pipe, fmt.removeprefix("pipe-"), args.pipe_length)
        else:
            data = robot_file(
                fmt,
                tracked.mechanism,
                tracked.joints,
                pipe=tracked.pipe if args.in_pipe else None,
                servo=args.servo or DEFAULT_SERVO,
                floating=args.floating,
            )
    except ValueError as exc:
        raise CliError(str(exc)) from None
    write_bytes(data, args.output)


@command(
    "drive-torques",
    "positioning-drive torques of a design for a load case (paper section 5); JSON or CSV",
    DESIGN,
    OUTPUT,
    FORMAT,
    *(  # the design's drive set-up, each flag over its field (omitted: the design's)
        field_arg(DriveSetup, name, default=None) for name in ("load_case", "placement")
    ),
    field_arg(DriveSetup, "payload", default=None),
    arg(
        "--drive",
        nargs=2,
        action="append",
        metavar=("NAME", "EXPR"),
        help="impose a motion function of time (rad) on a drive; repeatable; with --t-end",
    ),
    arg(
        "--trajectory",
        metavar="FILE",
        help="a trajectory as JSON: {t_end, dt, drives: {NAME: {expression|table}}}",
    ),
    arg(
        "--demo", action="store_true", help="the studio's Fig. 4-like trajectory of the left track"
    ),
    field_arg(
        Trajectory, "t_end", default=None, metavar="S", help="trajectory duration (s), with --drive"
    ),
    field_arg(
        Trajectory,
        "dt",
        metavar="S",
        help="trajectory step (s), with --drive (default %(default)s)",
    ),
    *(field_arg(DriveSetup, name, default=None) for name in ("servo", "rated_fraction")),
    arg(
        "--max-samples",
        type=int,
        metavar="N",
        help="bound on trajectory samples (default: the settings')",
    ),
    arg(
        "--table",
        choices=("time_series", "drives"),
        default=None,
        help="CSV: t and the six torques per sample (the default with a trajectory), or one "
        "row per drive with its peak, rated torque and margin (the default without)",
    ),
)
def drive_torques(args: argparse.Namespace) -> None:
    """Holding torques of the six positioning drives in the design's joints, and with a
    trajectory the torques over time, peaks, servo margins and the limiting drive - the
    result of POST /api/tracked/drive-torques.  CSV as the API's: with a trajectory t and the
    six torques (N·m) per sample, without one a row per drive; --table chooses."""
    import json
    from pathlib import Path

    from app.core import tables
    from app.core.config import Settings
    from app.core.tracked.design import drive_torques_for
    from app.core.tracked.drives import DriveMotion, demo_trajectory

    tracked = tracked_of(read_design(args.design), "drive-torques", "positioning drives")
    given = sum(
        x is not None and x is not False for x in (args.drive, args.trajectory, args.demo or None)
    )
    if given > 1:
        raise CliError("give one of --drive, --trajectory or --demo")
    traj = None
    try:
        if args.drive:
            if args.t_end is None:
                raise CliError("--drive needs --t-end")
            traj = Trajectory(
                t_end=args.t_end,
                dt=args.dt,
                drives={name: DriveMotion(expression=expr) for name, expr in args.drive},
            )
        elif args.trajectory:
            try:
                raw = Path(args.trajectory).read_text(encoding="utf-8")
            except OSError as exc:
                raise CliError(f"{args.trajectory}: {exc.strerror or exc}") from None
            try:
                traj = Trajectory.model_validate(json.loads(raw))
            except json.JSONDecodeError as exc:
                raise CliError(f"{args.trajectory}: not JSON ({exc.msg})") from None
        elif args.demo:
            traj = demo_trajectory(tracked.mechanism, tracked.joints)
    except ValidationError as exc:
        raise CliError(f"invalid trajectory: {validation_message(exc)}") from None
    max_samples = args.max_samples or Settings().max_samples
    setup = _drive_setup(args, tracked)
    try:
        result = drive_torques_for(
            tracked.mechanism, tracked.joints, setup, trajectory=traj, max_samples=max_samples
        )
    except ValueError as exc:
        raise CliError(str(exc)) from None
    if result.series is not None:
        for w in result.series.warnings:
            warn(w)
    write_result(result.to_dict(), args, partial(tables.drive_torques_table, table=args.table))


@command(
    "traction",
    "can the design hold / climb its pipe: press force, drive and sprocket torques, the limit",
    DESIGN,
    OUTPUT,
    FORMAT,
    arg("--surface", default=None, help="wall surface preset (default: the pipe's surface)"),
    arg("--mu", type=float, default=None, help="friction coefficient (instead of --surface)"),
    field_arg(DriveSetup, "safety_factor", default=None),
    arg(
        "--mode",
        choices=typing.get_args(FitMode),
        default="auto",
        help="placement in the pipe",
    ),
    arg(
        "--autofit", action="store_true", help="use auto-fit's pose instead of the design's joints"
    ),
    arg(
        "--design-params",
        action="store_true",
        help="use the design's dynamics parameters (default: its masses, dry)",
    ),
    *(field_arg(DriveSetup, name, default=None) for name in ("servo", "rated_fraction")),
    arg("--sprocket-torque-limit", type=float, metavar="NM", help="track motor torque (N·m)"),
)
def traction(args: argparse.Namespace) -> None:
    """Wall-press force to hold and to climb the design's pipe, the positioning-drive torque
    that produces it, the sprocket torque to climb, and what limits the design - the result
    of POST /api/tracked/traction (JSON; CSV: quantity,value rows, the notes left out)."""
    from app.core.tracked.traction import traction as run

    tracked = tracked_of(read_design(args.design), "traction", "positioning drives")
    setup = _drive_setup(args, tracked)
    try:
        result = run(
            tracked.mechanism,
            tracked.pipe,
            joints=None if args.autofit else tracked.joints,
            surface=args.surface,
            mu=args.mu,
            safety_factor=setup.safety_factor,
            params=tracked.params if args.design_params else None,
            servo=setup.servo,
            rated_fraction=setup.rated_fraction,
            sprocket_torque_limit=args.sprocket_torque_limit,
            mode=None if args.mode == "auto" else args.mode,
        )
    except ValueError as exc:
        raise CliError(str(exc)) from None
    from app.core.tables import traction_table
    from app.core.tracked.reports import TractionReport

    write_result(TractionReport.model_validate(result).model_dump(), args, traction_table)


@command("presets", "list the presets a design can start from")
def presets(args: argparse.Namespace) -> None:
    """Name and description of each preset (usable wherever a DESIGN is asked for)."""
    from app.core.tracked.params import PRESET_DESCRIPTIONS, PRESETS

    for name in PRESETS:
        sys.stdout.write(f"{name}\t{PRESET_DESCRIPTIONS.get(name, '')}\n")
