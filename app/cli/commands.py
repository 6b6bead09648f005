"""The commands of ``python -m app`` (besides ``serve``). One function each; see ``registry``.

Commands of analyses that are not in the studio yet (fit, autofit, envelope, elbow,
drive-torques, traction, sqr) are added here with their core modules.
"""

from __future__ import annotations

import argparse
import sys

from pydantic import ValidationError

from app.cli.files import (
    DESIGN,
    FORMAT,
    OUTPUT,
    PROGRESS,
    dump_json,
    output_format,
    read_design,
    validation_message,
    warn,
    write_text,
)
from app.cli.progress import enabled, run_with_progress
from app.cli.registry import CliError, arg, command


@command(
    "simulate",
    "run a design's simulation set-up (or the one given by flags); JSON or CSV",
    DESIGN,
    OUTPUT,
    FORMAT,
    arg("--mode", choices=("torques", "profile"), help="override the set-up's mode"),
    arg(
        "--torques",
        nargs=2,
        metavar=("M_N1", "M_N2"),
        help="sprocket torques: numbers (N·m) or motion functions of time, e.g. '0.2*sin(time)'",
    ),
    arg("--t-end", type=float, metavar="S", help="duration (s), torque mode"),
    arg("--dt", type=float, metavar="S", help="output step (s)"),
    arg("--variant", choices=("consistent", "published"), help="equations of motion"),
    arg("--slope-form", choices=("printed", "corrected"), help="eq. 3.2 as printed or corrected"),
    arg("--max-samples", type=int, metavar="N", help="bound on output samples (default: the settings')"),
    arg("--timeout", type=float, metavar="S", help="wall-clock budget (s; default: the settings')"),
    PROGRESS,
)
def simulate(args: argparse.Namespace) -> None:
    """Forward dynamics under the design's sprocket torques, or its motion profile with the
    torques from inverse dynamics. The output has the columns of POST /api/tracked/simulate
    (SI units); warnings go to stderr."""
    from app.core.config import Settings
    from app.core.motion import MotionEvaluationError, MotionSyntaxError
    from app.core.results import result_csv
    from app.core.tracked.design import SimulationSetup, TrackedDesign
    from app.core.tracked.dynamics import TrackedModel
    from app.core.tracked.simulate import SimulationDiverged, SimulationTimeout
    from app.core.tracked.simulate import simulate as run

    design = read_design(args.design)
    if design.family != "tracked":
        raise CliError(f"simulate: the {design.family} family has no simulation yet")
    tracked = design.tracked
    setup = tracked.simulation.model_dump()
    for key in ("mode", "t_end", "dt"):
        if getattr(args, key) is not None:
            setup[key] = getattr(args, key)
    if args.torques is not None:
        setup["torques"] = tuple(_number_or_text(v) for v in args.torques)
        if args.mode is None:
            setup["mode"] = "torques"
    changes = {"simulation": setup}
    if args.variant:
        changes["variant"] = args.variant
    if args.slope_form:
        changes["slope_form"] = args.slope_form
    try:
        tracked = TrackedDesign.model_validate({**tracked.model_dump(), **changes})
    except ValidationError as exc:
        raise CliError(f"invalid simulation set-up: {validation_message(exc)}") from None
    sim: SimulationSetup = tracked.simulation

    settings = Settings()
    max_samples = args.max_samples or settings.max_samples
    timeout = settings.simulation_timeout_s if args.timeout is None else args.timeout
    model = TrackedModel(tracked.params, variant=tracked.variant, slope_form=tracked.slope_form)

    def go():
        if sim.mode == "profile":
            return run(model, profile=sim.profile, dt=sim.dt, max_samples=max_samples, timeout_s=timeout or None)
        return run(
            model,
            torques=tuple(sim.torques),
            t_end=sim.t_end,
            dt=sim.dt,
            max_samples=max_samples,
            timeout_s=timeout or None,
        )

    try:
        result = run_with_progress(go, f"simulating {design.name}", show=enabled(args.progress))
    except (MotionSyntaxError, MotionEvaluationError) as exc:
        raise CliError(f"motion function: {exc}") from None
    except SimulationDiverged as exc:
        raise CliError(f"the simulation diverged: {exc}") from None
    except SimulationTimeout as exc:
        raise CliError(f"the simulation took too long: {exc} (raise --timeout)") from None
    except ValueError as exc:
        raise CliError(str(exc)) from None
    data = result.as_dict()
    for w in data["warnings"]:
        warn(str(w))
    text = result_csv(data) if output_format(args) == "csv" else dump_json(data)
    write_text(text, args.output)


def _number_or_text(value: str) -> float | str:
    try:
        return float(value)
    except ValueError:
        return value


@command(
    "export",
    "read a design (any schema version) and write it as a normalized design file",
    DESIGN,
    OUTPUT,
    arg("--bare", action="store_true", help="write the design document alone, without the file header"),
)
def export(args: argparse.Namespace) -> None:
    """The design upgraded to the current schema, validated, every default filled in; the
    file that POST /api/designs/import reads (or, with --bare, the design document)."""
    from app.core.documents import export_file

    design = read_design(args.design)
    value = design.model_dump(mode="json") if args.bare else export_file(design)
    write_text(dump_json(value, indent=2), args.output)


@command("presets", "list the presets a design can start from")
def presets(args: argparse.Namespace) -> None:
    """Name and description of each preset (usable wherever a DESIGN is asked for)."""
    from app.core.tracked.params import PRESET_DESCRIPTIONS, PRESETS

    for name in PRESETS:
        sys.stdout.write(f"{name}\t{PRESET_DESCRIPTIONS.get(name, '')}\n")
