"""The command registry: a command is one function with its arguments in a decorator.

::

    @command("envelope", "the design's reachable pipe diameters", DESIGN, OUTPUT, FORMAT,
             arg("--steps", type=int, default=50, help="..."))
    def envelope(args: argparse.Namespace) -> None:
        design = read_design(args.design)
        ...
        write_result(result_dict, args, tables.envelope_table)  # JSON or --format csv

Raise :class:`CliError` for anything the user can fix: ``python -m app`` prints it as one
line on stderr and exits with 1 (usage errors: argparse, exit 2).
"""

from __future__ import annotations

import argparse
import typing
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Annotated, Any

from pydantic import BaseModel, TypeAdapter, ValidationError


class CliError(Exception):
    """A failure the user can act on; its message is printed as one line."""


@dataclass(frozen=True)
class Arg:
    flags: tuple[str, ...]
    options: dict[str, Any] = field(default_factory=dict)

    def add_to(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument(*self.flags, **self.options)


def arg(*flags: str, **options: Any) -> Arg:
    return Arg(flags, options)


def field_arg(model: type[BaseModel], name: str, *flags: str, **options: Any) -> Arg:
    """A flag that sets the field ``name`` of a set-up model: the field's own default, its
    description (and unit) as the help, its type and bounds checked by the field itself
    (``--gamma 2`` is refused as the API and a design refuse it), a ``Literal``'s words as
    its choices."""
    info = model.model_fields[name]
    kind = TypeAdapter(Annotated[info.annotation, info])

    def parse(text: str) -> Any:
        try:
            return kind.validate_strings(text)
        except ValidationError as exc:
            raise argparse.ArgumentTypeError(exc.errors(include_url=False)[0]["msg"]) from None

    parse.__name__ = name  # argparse names the type in its "invalid ... value" message
    unit = (
        (info.json_schema_extra or {}).get("unit")
        if isinstance(info.json_schema_extra, dict)
        else None
    )
    help_text = (info.description or name).split(". Default")[0]
    words = _words(info.annotation)
    given = options
    options = {
        "dest": name,
        "type": parse,
        **({"choices": words} if words else {}),
        "default": info.get_default(call_default_factory=True),
        "metavar": str(unit).upper() if unit else None,
        "help": help_text + " (default %(default)s)",
        **options,
    }
    if "default" in given and given["default"] is None and "help" not in given:  # the design's
        options["help"] = help_text + " (default: the design's)"
    return Arg(flags or (f"--{name.replace('_', '-')}",), options)


def _words(annotation: Any) -> tuple[str, ...] | None:
    """The words of a ``Literal`` field (also an optional one): the flag's choices."""
    if typing.get_origin(annotation) is typing.Literal:
        return typing.get_args(annotation)
    for arg_type in typing.get_args(annotation):  # X | None
        if typing.get_origin(arg_type) is typing.Literal:
            return typing.get_args(arg_type)
    return None


Run = Callable[[argparse.Namespace], int | None]


@dataclass(frozen=True)
class Command:
    name: str
    help: str
    run: Run
    args: tuple[Arg, ...]
    description: str = ""


COMMANDS: dict[str, Command] = {}


def command(name: str, help: str, *args: Arg) -> Callable[[Run], Run]:
    """Register ``fn`` as ``python -m app NAME``; its docstring is the command's description."""

    def register(fn: Run) -> Run:
        if name in COMMANDS or name == "serve":
            raise RuntimeError(f"command {name!r} registered twice")
        COMMANDS[name] = Command(name, help, fn, args, (fn.__doc__ or "").strip())
        return fn

    return register
