"""``simulate``'s closed-loop options: the controller and the disturbance of the design's
simulation set-up, as JSON or by the two shortcuts (``--heading-hold``, ``--speed-control``).

The flags' help and checks are the core models' own (:class:`TrackedController`,
:class:`TrackedDisturbance`): a bad value is refused as the API refuses it.
"""

from __future__ import annotations

import argparse
from typing import Any

from pydantic import BaseModel, TypeAdapter, ValidationError

from app.cli.registry import Arg, arg
from app.core.control.tracked import TrackedController, TrackedDisturbance

__all__ = ["CONTROL_ARGS", "apply_control_options", "number_or_text"]


def _json_of(model: type[BaseModel]):
    adapter = TypeAdapter(model)

    def parse(text: str) -> dict[str, Any]:
        try:
            return adapter.validate_json(text).model_dump(exclude_unset=True)
        except ValidationError as exc:
            first = exc.errors(include_url=False)[0]
            where = ".".join(str(p) for p in first["loc"])
            msg = f"{where}: {first['msg']}" if where else first["msg"]
            raise argparse.ArgumentTypeError(msg) from None

    parse.__name__ = model.__name__
    return parse


def _help(name: str) -> str:
    return TrackedController.model_fields[name].description or name


CONTROL_ARGS: tuple[Arg, ...] = (
    arg(
        "--controller",
        type=_json_of(TrackedController),
        metavar="JSON",
        help="closed-loop controller of the run as JSON, e.g. '{\"heading_hold\": true}' "
        "(replaces the design's)",
    ),
    arg("--heading-hold", action="store_true", help=_help("heading_hold")),
    arg(
        "--speed-control",
        metavar="M/S",
        help=_help("speed_control") + " Its value: " + _help("speed"),
    ),
    arg("--compare-open-loop", action="store_true", help=_help("compare_open_loop")),
    arg(
        "--disturbance",
        type=_json_of(TrackedDisturbance),
        metavar="JSON",
        help="what the plant does differently from the design, e.g. '{\"s2\": 0.021}' or "
        '\'{"pull_step": 5, "pull_step_time": 2}\'',
    ),
)


def number_or_text(value: str) -> float | str:
    """A flag's value as a number if it is one, else as text (a motion function)."""
    try:
        return float(value)
    except ValueError:
        return value


def apply_control_options(args: argparse.Namespace, setup: dict[str, Any]) -> None:
    """Put the options' controller and disturbance into ``setup`` (a set-up's dump): the
    JSON replaces the design's, the shortcuts switch loops on in it."""
    ctl = setup.get("controller")
    if args.controller is not None:
        ctl = args.controller
    shortcuts: dict[str, Any] = {}
    if args.heading_hold:
        shortcuts["heading_hold"] = True
    if args.speed_control is not None:
        shortcuts.update(speed_control=True, speed=number_or_text(args.speed_control))
    if args.compare_open_loop:
        shortcuts["compare_open_loop"] = True
    if shortcuts:
        ctl = {**(ctl or {}), **shortcuts}
    setup["controller"] = ctl
    if args.disturbance is not None:
        setup["disturbance"] = args.disturbance
